//! The generators of `shapespace::gen`: every mesh is a valid embedding (checked here with
//! the exact kernel, independently of the generator's own check), seeds are deterministic,
//! and each degenerate option produces the degeneracy it promises.

use std::collections::HashSet;
use std::process::Command;

use shapespace::gen::{self, GenError, GenOptions, Relation};
use shapespace::kernel::plane::orient2d;
use shapespace::kernel::space::orient3d;
use shapespace::kernel::sphere::orient;
use shapespace::kernel::{Point3, Sign};
use shapespace::mesh::io::{load, write_off};
use shapespace::mesh::{Mesh, VertexData, VertexId};

fn xy(p: Point3) -> [f64; 2] {
    [p[0], p[1]]
}

fn euler(m: &Mesh) -> i64 {
    let t = &m.topology;
    t.vertex_count() as i64 - t.edge_count() as i64 + t.face_count() as i64
}

/// Faces counterclockwise (exact) and V − E + F = 1: an independent look at plane meshes.
fn assert_plane_valid(m: &Mesh) {
    let t = &m.topology;
    assert!(t.is_triangle_mesh());
    for f in t.faces() {
        let [a, b, c] = t.triangle(f).map(|v| xy(m.position(v)));
        assert_eq!(orient2d(a, b, c), Sign::Positive, "face {f}");
    }
    assert!(m.positions.values().iter().all(|p| p[2] == 0.0));
    assert_eq!(euler(m), 1);
    gen::check_plane(m).expect("check_plane");
}

/// Faces positive (exact), closed, V − E + F = 2.
fn assert_sphere_valid(m: &Mesh) {
    let t = &m.topology;
    assert!(t.is_triangle_mesh());
    assert!(t.halfedges().all(|h| !t.is_boundary_halfedge(h)), "closed");
    for f in t.faces() {
        let [a, b, c] = t.triangle(f).map(|v| m.position(v));
        assert_eq!(orient(a, b, c), Sign::Positive, "face {f}");
    }
    assert_eq!(euler(m), 2);
    gen::check_sphere(m).expect("check_sphere");
}

/// For each interior edge a→b with faces (a, b, c) and (b, a, d): d is not strictly inside
/// the circumcircle of a b c (exact incircle from `robust`).
fn assert_delaunay(m: &Mesh) {
    let t = &m.topology;
    let p = |v: VertexId| {
        let q = m.position(v);
        robust::Coord { x: q[0], y: q[1] }
    };
    let mut checked = 0;
    for h in t.halfedges() {
        if t.is_boundary_halfedge(h) || t.is_boundary_halfedge(h.twin()) {
            continue;
        }
        let (a, b) = (t.origin(h), t.target(h));
        let c = t.target(t.next(h));
        let d = t.target(t.next(h.twin()));
        assert!(
            robust::incircle(p(a), p(b), p(c), p(d)) <= 0.0,
            "edge {a}–{b} is not Delaunay"
        );
        checked += 1;
    }
    assert!(checked > 0 || t.face_count() == 1);
}

/// Each edge is locally convex on the hull of the stored points (exact orient3d): the
/// sphere analogue of the Delaunay property, for random (unsnapped) directions.
fn assert_locally_convex(m: &Mesh) {
    let t = &m.topology;
    for h in t.halfedges() {
        let (a, b) = (t.origin(h), t.target(h));
        let c = t.target(t.next(h));
        let d = t.target(t.next(h.twin()));
        let s = orient3d(m.position(a), m.position(b), m.position(c), m.position(d));
        assert_eq!(s, Sign::Negative, "edge {a}–{b} is a reflex hull edge");
    }
}

fn position_set(m: &Mesh) -> HashSet<[u64; 3]> {
    m.positions.values().iter().map(|p| p.map(f64::to_bits)).collect()
}

fn coincident(a: &Mesh, b: &Mesh) -> usize {
    let sa = position_set(a);
    b.positions
        .values()
        .iter()
        .filter(|p| sa.contains(&p.map(f64::to_bits)))
        .count()
}

fn edge_keys(m: &Mesh) -> HashSet<[[u64; 3]; 2]> {
    let t = &m.topology;
    t.edges()
        .map(|e| {
            let h = e.halfedge();
            let mut k = [m.position(t.origin(h)), m.position(t.target(h))].map(|p| p.map(f64::to_bits));
            k.sort();
            k
        })
        .collect()
}

fn identical_edges(a: &Mesh, b: &Mesh) -> usize {
    let ka = edge_keys(a);
    edge_keys(b).iter().filter(|k| ka.contains(*k)).count()
}

/// Vertices of `b` lying exactly in the open interior of some edge of `a` (brute force).
fn vertices_on_edges_plane(a: &Mesh, b: &Mesh) -> usize {
    let t = &a.topology;
    let edges: Vec<([f64; 2], [f64; 2])> = t
        .edges()
        .map(|e| {
            let h = e.halfedge();
            (xy(a.position(t.origin(h))), xy(a.position(t.target(h))))
        })
        .collect();
    b.positions
        .values()
        .iter()
        .filter(|p| {
            let v = xy(**p);
            edges.iter().any(|&(p0, p1)| {
                orient2d(p0, p1, v) == Sign::Zero && {
                    let axis = if p0[0] != p1[0] { 0 } else { 1 };
                    let (lo, hi) = if p0[axis] < p1[axis] {
                        (p0[axis], p1[axis])
                    } else {
                        (p1[axis], p0[axis])
                    };
                    lo < v[axis] && v[axis] < hi
                }
            })
        })
        .count()
}

/// Vertices of `b` exactly in the open minor arc of some edge a→a' of `a`. With c the third
/// vertex of the face left of a→a' (so det(a, a', c) > 0), a point v on the great circle
/// (det(a, a', v) = 0) is inside the open arc iff det(a, v, c) > 0 and det(v, a', c) > 0:
/// the first says v is less than π past a, the second less than π before a'.
fn vertices_on_edges_sphere(a: &Mesh, b: &Mesh) -> usize {
    let t = &a.topology;
    let edges: Vec<[Point3; 3]> = t
        .halfedges()
        .map(|h| [t.origin(h), t.target(h), t.target(t.next(h))].map(|v| a.position(v)))
        .collect();
    b.positions
        .values()
        .iter()
        .filter(|&&v| {
            edges.iter().any(|&[p, q, c]| {
                orient(p, q, v) == Sign::Zero
                    && orient(p, v, c) == Sign::Positive
                    && orient(v, q, c) == Sign::Positive
            })
        })
        .count()
}

#[test]
fn random_plane_is_a_valid_delaunay_triangulation() {
    for (n, seed) in [(3, 1), (10, 2), (100, 3), (1000, 4)] {
        let m = gen::random_plane(n, seed).expect("generate");
        assert_eq!(m.topology.vertex_count(), n);
        assert_plane_valid(&m);
        assert_delaunay(&m);
        assert!(m
            .positions
            .values()
            .iter()
            .all(|p| (0.0..1.0).contains(&p[0]) && (0.0..1.0).contains(&p[1])));
    }
}

#[test]
fn random_sphere_is_a_valid_convex_hull() {
    for (n, seed) in [(4, 5), (20, 1), (200, 2), (2000, 3)] {
        let m = gen::random_sphere(n, seed).expect("generate");
        assert_eq!(m.topology.vertex_count(), n);
        assert_sphere_valid(&m);
        assert_locally_convex(&m);
        // Stored coordinates are the generated unit vectors, not renormalised.
        assert!(m
            .positions
            .values()
            .iter()
            .all(|p| (p[0] * p[0] + p[1] * p[1] + p[2] * p[2] - 1.0).abs() < 1e-14));
    }
}

#[test]
fn generators_are_deterministic_in_the_seed() {
    assert_eq!(gen::random_plane(300, 42), gen::random_plane(300, 42));
    assert_ne!(gen::random_plane(300, 42), gen::random_plane(300, 43));
    assert_eq!(gen::random_sphere(300, 42), gen::random_sphere(300, 42));
    assert_ne!(gen::random_sphere(300, 42), gen::random_sphere(300, 43));
    let snap = GenOptions {
        snap: Some(16),
        ..GenOptions::default()
    };
    assert_eq!(gen::sphere(300, 9, &snap), gen::sphere(300, 9, &snap));
}

#[test]
fn too_few_points_and_bad_options_are_typed_errors() {
    assert!(matches!(
        gen::random_plane(2, 0),
        Err(GenError::TooFewPoints { .. })
    ));
    assert!(matches!(
        gen::random_sphere(3, 0),
        Err(GenError::TooFewPoints { .. })
    ));
    let zero = GenOptions {
        snap: Some(0),
        ..GenOptions::default()
    };
    assert_eq!(gen::plane(10, 0, &zero), Err(GenError::ZeroGrid));
    let other = gen::random_plane(10, 0).expect("generate");
    let bad = GenOptions {
        snap: None,
        relation: Relation::ShareVertices {
            other: &other,
            fraction: 1.5,
        },
    };
    assert_eq!(gen::plane(10, 0, &bad), Err(GenError::BadFraction(1.5)));
}

#[test]
fn snapped_plane_meshes_share_vertices_and_put_vertices_on_edges() {
    let opts = GenOptions {
        snap: Some(16),
        ..GenOptions::default()
    };
    let a = gen::plane(150, 1, &opts).expect("a");
    let b = gen::plane(150, 2, &opts).expect("b");
    for m in [&a, &b] {
        assert_plane_valid(m);
        assert!(m.topology.vertex_count() < 150, "duplicates were merged");
        assert!(m
            .positions
            .values()
            .iter()
            .all(|p| (p[0] * 16.0).fract() == 0.0 && (p[1] * 16.0).fract() == 0.0));
    }
    assert!(coincident(&a, &b) > 20, "coincident: {}", coincident(&a, &b));
    assert!(
        vertices_on_edges_plane(&a, &b) > 5,
        "on edges: {}",
        vertices_on_edges_plane(&a, &b)
    );
}

#[test]
fn snapped_sphere_meshes_share_vertices_and_put_vertices_on_arcs() {
    let opts = GenOptions {
        snap: Some(8),
        ..GenOptions::default()
    };
    let a = gen::sphere(150, 1, &opts).expect("a");
    let b = gen::sphere(150, 2, &opts).expect("b");
    for m in [&a, &b] {
        assert_sphere_valid(m);
        assert!(m
            .positions
            .values()
            .iter()
            .all(|p| p.iter().all(|c| (c * 8.0).fract() == 0.0)));
    }
    assert!(coincident(&a, &b) > 10, "coincident: {}", coincident(&a, &b));
    assert!(
        vertices_on_edges_sphere(&a, &b) > 5,
        "on arcs: {}",
        vertices_on_edges_sphere(&a, &b)
    );
}

#[test]
fn shared_vertices_are_included_bit_exactly() {
    let other = gen::random_plane(200, 7).expect("other");
    let opts = GenOptions {
        snap: None,
        relation: Relation::ShareVertices {
            other: &other,
            fraction: 0.25,
        },
    };
    let m = gen::plane(100, 8, &opts).expect("plane");
    assert_plane_valid(&m);
    assert_eq!(coincident(&other, &m), 50);
    assert_eq!(m.topology.vertex_count(), 150);

    let other = gen::random_sphere(200, 7).expect("other");
    let opts = GenOptions {
        snap: None,
        relation: Relation::ShareVertices {
            other: &other,
            fraction: 0.5,
        },
    };
    let m = gen::sphere(100, 8, &opts).expect("sphere");
    assert_sphere_valid(&m);
    assert_eq!(coincident(&other, &m), 100);
    assert_eq!(m.topology.vertex_count(), 200);
}

#[test]
fn shared_edges_are_identical_edges() {
    let other = gen::random_plane(200, 11).expect("other");
    let e = other.topology.edge_count();
    let opts = GenOptions {
        snap: None,
        relation: Relation::ShareEdges {
            other: &other,
            fraction: 0.3,
        },
    };
    let m = gen::plane(150, 12, &opts).expect("plane");
    assert_plane_valid(&m);
    let shared = identical_edges(&other, &m);
    assert!(shared >= (0.3 * e as f64).round() as usize, "{shared} of {e}");
    assert!(shared < e);

    let other = gen::random_sphere(200, 11).expect("other");
    let e = other.topology.edge_count();
    let opts = GenOptions {
        snap: None,
        relation: Relation::ShareEdges {
            other: &other,
            fraction: 0.5,
        },
    };
    let m = gen::sphere(60, 12, &opts).expect("sphere");
    assert_sphere_valid(&m);
    let shared = identical_edges(&other, &m);
    assert!(shared >= e / 2, "{shared} of {e}");
    assert!(shared < e - e / 10, "flips happened: {shared} of {e}");
    assert_eq!(coincident(&other, &m), other.topology.vertex_count());
    assert_eq!(m.topology.vertex_count(), 260);
}

#[test]
fn refinement_of_snapped_meshes_is_exact() {
    let opts = GenOptions {
        snap: Some(64),
        ..GenOptions::default()
    };
    let p = gen::plane(80, 3, &opts).expect("plane");
    let rp = gen::refine_plane(&p).expect("refine plane");
    assert_plane_valid(&rp);
    let s = gen::sphere(80, 3, &opts).expect("sphere");
    let rs = gen::refine_sphere(&s).expect("refine sphere");
    assert_sphere_valid(&rs);
    for (m, r, on_edges) in [
        (&p, &rp, vertices_on_edges_plane(&p, &rp)),
        (&s, &rs, vertices_on_edges_sphere(&s, &rs)),
    ] {
        let (v, e, f) = (
            m.topology.vertex_count(),
            m.topology.edge_count(),
            m.topology.face_count(),
        );
        assert_eq!(r.topology.vertex_count(), v + e);
        assert_eq!(r.topology.face_count(), 4 * f);
        // The original vertices keep their indices and bits; every midpoint is exactly on
        // its edge.
        assert_eq!(&r.positions.values()[..v], m.positions.values());
        assert_eq!(on_edges, e);
    }
    // Refining twice stays exact on a power-of-two grid.
    assert_sphere_valid(&gen::refine_sphere(&rs).expect("twice"));
}

#[test]
fn refinement_of_random_meshes_is_refused() {
    let p = gen::random_plane(50, 1).expect("plane");
    assert!(matches!(
        gen::refine_plane(&p),
        Err(GenError::InexactMidpoint { .. })
    ));
    let s = gen::random_sphere(50, 1).expect("sphere");
    assert!(matches!(
        gen::refine_sphere(&s),
        Err(GenError::InexactMidpoint { .. })
    ));
}

#[test]
fn rotations_are_valid_and_move_every_vertex() {
    let s = gen::random_sphere(300, 5).expect("sphere");
    let r = gen::rotate_sphere(&s, 6).expect("rotate");
    assert_sphere_valid(&r);
    assert_eq!(coincident(&s, &r), 0);
    let p = gen::random_plane(300, 5).expect("plane");
    let r = gen::rotate_plane(&p, 6).expect("rotate");
    assert_plane_valid(&r);
}

#[test]
fn checks_reject_folded_meshes() {
    let p = gen::random_plane(30, 2).expect("plane");
    // Move one interior vertex far outside its one-ring: some face flips.
    let t = &p.topology;
    let v = t
        .vertices()
        .find(|&v| !t.is_boundary_vertex(v))
        .expect("interior vertex");
    let mut pos = p.positions.values().to_vec();
    pos[v.index()] = [5.0, 5.0, 0.0];
    let folded = Mesh::new(p.topology.clone(), VertexData::from_vec(pos)).expect("mesh");
    assert!(matches!(
        gen::check_plane(&folded),
        Err(GenError::NotPositive { .. })
    ));

    let s = gen::random_sphere(30, 2).expect("sphere");
    let mut pos = s.positions.values().to_vec();
    pos[0] = pos[0].map(|c| -c);
    let folded = Mesh::new(s.topology.clone(), VertexData::from_vec(pos)).expect("mesh");
    assert!(gen::check_sphere(&folded).is_err());
}

#[test]
fn off_round_trip_and_cli_are_bit_exact() {
    let dir = tempfile::tempdir().expect("tempdir");
    let m = gen::random_sphere(500, 77).expect("sphere");
    let path = dir.path().join("s.off");
    write_off(&path, &m.topology, &m.positions).expect("write");
    let back = load(&path).expect("load");
    assert_eq!(back.positions, m.positions);
    assert_eq!(back.topology.triangles(), m.topology.triangles());

    let out = dir.path().join("cli.off");
    let status = Command::new(env!("CARGO_BIN_EXE_shapespace"))
        .args(["gen", "plane", "400", "31", "-o"])
        .arg(&out)
        .status()
        .expect("run");
    assert!(status.success());
    let cli = load(&out).expect("load");
    let lib = gen::random_plane(400, 31).expect("plane");
    assert_eq!(cli.positions, lib.positions);
    assert_eq!(cli.topology.triangles(), lib.topology.triangles());

    // --refine on a random mesh: a clear error, exit code 2, no file.
    let refused = dir.path().join("refused.off");
    let o = Command::new(env!("CARGO_BIN_EXE_shapespace"))
        .args(["gen", "plane", "0", "0", "--refine"])
        .arg(&out)
        .arg("-o")
        .arg(&refused)
        .output()
        .expect("run");
    assert_eq!(o.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&o.stderr).contains("not exactly representable"));
    assert!(!refused.exists());
}

#[test]
fn absurd_point_counts_are_refused_up_front() {
    // `gen plane 18446744073709551615 1` panicked with a capacity overflow (exit 101).
    for domain in ["plane", "sphere"] {
        for n in [u64::MAX.to_string(), (gen::MAX_POINTS as u64 + 1).to_string()] {
            let dir = tempfile::tempdir().expect("tempdir");
            let out = dir.path().join("x.off");
            let o = Command::new(env!("CARGO_BIN_EXE_shapespace"))
                .args(["gen", domain, &n, "1", "-o"])
                .arg(&out)
                .output()
                .expect("run");
            let err = String::from_utf8_lossy(&o.stderr);
            assert_eq!(o.status.code(), Some(2), "{domain} {n}: {err}");
            assert_eq!(err.lines().count(), 1, "{domain} {n}: {err}");
            assert!(err.starts_with("shapespace: ") && err.contains(&n), "{err}");
            assert!(!out.exists(), "{domain} {n}: output written");
        }
        let too_many = gen::MAX_POINTS + 1;
        let refused = Err(GenError::TooManyPoints {
            n: too_many,
            max: gen::MAX_POINTS,
        });
        let opts = GenOptions::default();
        match domain {
            "plane" => assert_eq!(gen::plane(too_many, 0, &opts).map(|_| ()), refused),
            _ => assert_eq!(gen::sphere(too_many, 0, &opts).map(|_| ()), refused),
        }
    }
}
