//! `bvh` against independent sources: brute force over all triangles, closed forms, and
//! the self-intersections noted in the shared meshes' README.

mod common;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use shapespace::bvh::{self, faces_intersect, hausdorff, BvhError, TriangleBvh};
use shapespace::gen::random_sphere;
use shapespace::kernel::Point3;
use shapespace::mesh::{io, FaceId, Mesh, MeshError, Topology, VertexData};

/// A shared mesh: `../shared/data/meshes` beside the checkout, or the folder named by
/// `SHAPESPACE_SHARED_MESHES`; `None` (the test skips) when neither has it, unless
/// `SHAPESPACE_REQUIRE_ORACLES` is set (as in CI).
fn shared(name: &str) -> Option<Mesh> {
    let mut dirs = vec![common::shared_meshes_dir()];
    dirs.extend(std::env::var_os("SHAPESPACE_SHARED_MESHES").map(std::path::PathBuf::from));
    match dirs.iter().map(|d| d.join(name)).find(|p| p.exists()) {
        Some(path) => Some(io::load(&path).expect("shared mesh")),
        None if std::env::var_os("SHAPESPACE_REQUIRE_ORACLES").is_some() => {
            panic!("shared mesh {name} missing")
        }
        None => {
            eprintln!("skipped: shared mesh {name} missing");
            None
        }
    }
}

fn bvh_of(m: &Mesh) -> TriangleBvh {
    TriangleBvh::new(&m.topology, &m.positions).expect("bvh")
}

/// A random sphere triangulation with each vertex pushed radially by a random factor and
/// jittered: non-convex, and with `jitter` large, self-intersecting.
fn bumpy(n: usize, seed: u64, jitter: f64) -> Mesh {
    let m = random_sphere(n, seed).expect("sphere");
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    Mesh {
        topology: m.topology.clone(),
        positions: m.positions.map(|&p| {
            let r = rng.random_range(0.6..1.4);
            [0, 1, 2].map(|i| p[i] * r + rng.random_range(-jitter..=jitter))
        }),
    }
}

fn dist(p: Point3, q: Point3) -> f64 {
    ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt()
}

/// Distance from p to triangle abc by another method than the BVH's Voronoi regions: the
/// least of the three edge distances and, when it falls inside, the distance to the foot
/// of the perpendicular (normal equations).
fn brute_distance(p: Point3, [a, b, c]: [Point3; 3]) -> f64 {
    let sub = |u: Point3, v: Point3| [u[0] - v[0], u[1] - v[1], u[2] - v[2]];
    let dot = |u: Point3, v: Point3| u[0] * v[0] + u[1] * v[1] + u[2] * v[2];
    let seg = |u: Point3, v: Point3| {
        let d = sub(v, u);
        let t = (dot(sub(p, u), d) / dot(d, d)).clamp(0.0, 1.0);
        dist(p, [u[0] + t * d[0], u[1] + t * d[1], u[2] + t * d[2]])
    };
    let mut best = seg(a, b).min(seg(b, c)).min(seg(c, a));
    // Foot of the perpendicular, by solving the 2×2 normal equations in (s, t).
    let (e1, e2, w) = (sub(b, a), sub(c, a), sub(p, a));
    let (m11, m12, m22) = (dot(e1, e1), dot(e1, e2), dot(e2, e2));
    let (r1, r2) = (dot(w, e1), dot(w, e2));
    let det = m11 * m22 - m12 * m12;
    let s = (r1 * m22 - r2 * m12) / det;
    let t = (m11 * r2 - m12 * r1) / det;
    if s >= 0.0 && t >= 0.0 && s + t <= 1.0 {
        let foot = [0, 1, 2].map(|i| a[i] + s * e1[i] + t * e2[i]);
        best = best.min(dist(p, foot));
    }
    best
}

#[test]
fn closest_point_matches_brute_force_on_random_meshes() {
    for seed in 0..4 {
        let m = bumpy(300, seed, 0.05);
        let tree = bvh_of(&m);
        let tris: Vec<[Point3; 3]> = m
            .topology
            .faces()
            .map(|f| m.topology.triangle(f).map(|v| m.positions[v]))
            .collect();
        let mut rng = ChaCha8Rng::seed_from_u64(100 + seed);
        for _ in 0..300 {
            let p: Point3 = [0, 1, 2].map(|_| rng.random_range(-2.0..2.0));
            let got = tree.closest_point(p).expect("query");
            let want = tris
                .iter()
                .map(|&t| brute_distance(p, t))
                .fold(f64::INFINITY, f64::min);
            assert!(
                (got.distance - want).abs() <= 1e-12 * (1.0 + want),
                "{p:?}: {} vs {want}",
                got.distance
            );
            // The point lies on the named face, at the reported distance.
            let on_face = brute_distance(got.point, tris[got.face.index()]);
            assert!(on_face <= 1e-12, "point off its face by {on_face}");
            assert!((dist(p, got.point) - got.distance).abs() <= 1e-12 * (1.0 + want));
        }
    }
}

#[test]
fn hausdorff_closed_forms() {
    // Against itself: 0.
    let m = bumpy(200, 7, 0.0);
    let a = bvh_of(&m);
    let h = hausdorff(&a, &a).expect("h");
    assert_eq!((h.a_to_b, h.b_to_a, h.max, h.relative), (0.0, 0.0, 0.0, 0.0));

    // The unit cube [0,1]³ against the same cube moved by d < 1 along x: the farthest
    // vertices (x = 0 of A, x = 1 + d of B) are at distance exactly d from the other
    // cube's x = d (resp. x = 1) face, and no vertex is farther.
    let cube = io::load(common::repo_root().join("tests/assets/cube_tri.off")).expect("cube");
    let (lo, hi) = bvh_of(&cube).bounding_box();
    assert_eq!((lo, hi), ([0.0; 3], [1.0; 3]), "the asset is the unit cube");
    let d = 0.25;
    let shifted = common::moved(&cube, |p| [p[0] + d, p[1], p[2]]);
    let h = hausdorff(&bvh_of(&cube), &bvh_of(&shifted)).expect("h");
    assert_eq!((h.a_to_b, h.b_to_a, h.max), (d, d, d));
    // Union box [0, 1.25] × [0, 1]²: diagonal √(1.5625 + 2).
    assert!((h.relative - d / 3.5625f64.sqrt()).abs() < 1e-15);

    // The cube scaled about its centre by 2, to [−½, 3/2]³: each small-cube vertex is ½
    // from three big faces; each big-cube vertex is √¾ from the small cube's nearest
    // corner.
    let big = common::moved(&cube, |p| p.map(|x| 2.0 * x - 0.5));
    let h = hausdorff(&bvh_of(&cube), &bvh_of(&big)).expect("h");
    assert_eq!(h.a_to_b, 0.5);
    assert!((h.b_to_a - 0.75f64.sqrt()).abs() < 1e-15);
}

#[test]
fn self_intersections_zero_on_convex_and_clean_meshes() {
    for name in ["cube_tri.off", "octahedron.off", "tetrahedron.off"] {
        let m = io::load(common::repo_root().join("tests/assets").join(name)).expect("asset");
        let s = bvh::self_intersections(&m.topology, &m.positions).expect("s");
        assert!(s.is_clean(), "{name}: {s:?}");
    }
    // Star-shaped: every face sees the origin, so only neighbours touch, at their shared
    // vertex or edge.
    for seed in 0..3 {
        let m = random_sphere(2000, seed).expect("sphere");
        assert_eq!(
            bvh::self_intersection_count(&m.topology, &m.positions).expect("s"),
            0
        );
    }
    for name in ["bunny.off", "spot.obj"] {
        let Some(m) = shared(name) else { continue };
        let s = bvh::self_intersections(&m.topology, &m.positions).expect("s");
        assert!(s.is_clean(), "{name}: {:?}", s);
    }
}

/// All pairs, O(n²), with the same exact narrow phase: checks the broad phase.
fn brute_pairs(m: &Mesh) -> Vec<(FaceId, FaceId)> {
    let faces: Vec<FaceId> = m.topology.faces().collect();
    let tri = |f: FaceId| m.topology.triangle(f).map(|v| m.positions[v]);
    let ids = |f: FaceId| m.topology.triangle(f).map(|v| v.0);
    let mut pairs = Vec::new();
    for (i, &f) in faces.iter().enumerate() {
        for &g in &faces[i + 1..] {
            if faces_intersect(tri(f), ids(f), tri(g), ids(g)) {
                pairs.push((f, g));
            }
        }
    }
    pairs
}

#[test]
fn self_intersections_agree_with_brute_force() {
    let mut total = 0;
    for seed in 0..6 {
        let m = bumpy(150, seed, 0.3);
        let s = bvh::self_intersections(&m.topology, &m.positions).expect("s");
        assert!(s.degenerate.is_empty());
        assert_eq!(s.pairs, brute_pairs(&m), "seed {seed}");
        total += s.pairs.len();
    }
    assert!(total > 50, "the jittered meshes do intersect ({total} pairs)");
}

#[test]
fn self_intersections_on_small_integer_grids_agree_with_brute_force() {
    // Coordinates on a 3-step grid force coplanar and touching cases.
    for seed in 0..6 {
        let m = random_sphere(60, seed).expect("sphere");
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        let m = Mesh {
            topology: m.topology.clone(),
            positions: m
                .positions
                .map(|_| [0, 1, 2].map(|_| rng.random_range(0..3) as f64)),
        };
        let s = bvh::self_intersections(&m.topology, &m.positions).expect("s");
        let good: Vec<(FaceId, FaceId)> = brute_pairs(&m);
        assert_eq!(s.pairs, good, "seed {seed}");
        // Zero-area faces are listed, and never appear in a pair.
        let faces = s.faces();
        assert!(s.degenerate.iter().all(|f| faces.binary_search(f).is_err()));
    }
}

/// The README's measure: faces met by an edge that shares no vertex with them (the
/// edge's faces are then in a pair with the face, so the pairs suffice as candidates).
fn crossed_faces(m: &Mesh, pairs: &[(FaceId, FaceId)]) -> Vec<FaceId> {
    let ids = |f: FaceId| m.topology.triangle(f).map(|v| v.0);
    let tri = |f: FaceId| m.topology.triangle(f).map(|v| m.positions[v]);
    let mut crossed: Vec<FaceId> = pairs
        .iter()
        .flat_map(|&(f, g)| [(f, g), (g, f)])
        .filter(|&(f, g)| {
            let (fi, gi) = (ids(f), ids(g));
            (0..3).any(|k| {
                let (a, b) = (gi[k], gi[(k + 1) % 3]);
                !fi.contains(&a)
                    && !fi.contains(&b)
                    && bvh::segment_meets_triangle_closed(
                        m.positions.values()[a as usize],
                        m.positions.values()[b as usize],
                        tri(f),
                    ) == Some(true)
            })
        })
        .map(|(f, _)| f)
        .collect();
    crossed.sort_unstable();
    crossed.dedup();
    crossed
}

/// Pairs whose faces have two distinct vertices at one position.
fn touching_at_coincident_vertices(m: &Mesh, pairs: &[(FaceId, FaceId)]) -> usize {
    let p = |v: shapespace::mesh::VertexId| m.positions[v];
    pairs
        .iter()
        .filter(|&&(f, g)| {
            let (a, b) = (m.topology.triangle(f), m.topology.triangle(g));
            a.iter().any(|&u| b.iter().any(|&w| u != w && p(u) == p(w)))
        })
        .count()
}

#[test]
fn shared_meshes_with_known_self_intersections() {
    let (Some(cow), Some(horse)) = (shared("cow.off"), shared("horse.obj")) else {
        return;
    };
    for (name, m) in [("cow", &cow), ("horse", &horse)] {
        let s = bvh::self_intersections(&m.topology, &m.positions).expect("s");
        let crossed = crossed_faces(m, &s.pairs);
        let apart: Vec<(FaceId, FaceId)> = s
            .pairs
            .iter()
            .copied()
            .filter(|&p| touching_at_coincident_vertices(m, &[p]) == 0)
            .collect();
        eprintln!(
            "{name}: {} pairs, {} faces, crossed {}, coincident-touch pairs {}, crossed without them {}",
            s.pairs.len(),
            s.faces().len(),
            crossed.len(),
            s.pairs.len() - apart.len(),
            crossed_faces(m, &apart).len(),
        );
        if name == "horse" {
            // "One face is crossed by 3 edges": the 3 edges' 4 faces each meet it.
            assert_eq!(crossed, [FaceId(70686)]);
            assert_eq!(s.pairs.len(), 4);
            assert!(s
                .pairs
                .iter()
                .all(|&(f, g)| f == FaceId(70686) || g == FaceId(70686)));
        } else {
            assert!(!s.pairs.is_empty());
        }
    }
}

#[test]
fn bad_input_is_a_typed_error() {
    let t = Topology::from_triangles(4, &[[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]]).expect("tetra");
    let good = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    let mut nan = good.clone();
    nan[2][1] = f64::NAN;
    assert!(matches!(
        TriangleBvh::new(&t, &VertexData::from_vec(nan)),
        Err(BvhError::Mesh(MeshError::NonFiniteCoordinate { .. }))
    ));
    assert!(matches!(
        TriangleBvh::new(&t, &VertexData::from_vec(good[..3].to_vec())),
        Err(BvhError::Mesh(MeshError::VertexCountMismatch { .. }))
    ));
    let mut wide = good.clone();
    wide[0][0] = -f64::MAX;
    wide[1][0] = f64::MAX;
    assert!(matches!(
        TriangleBvh::new(&t, &VertexData::from_vec(wide)),
        Err(BvhError::CoordinateRange { axis: 0 })
    ));
    let tree = TriangleBvh::new(&t, &VertexData::from_vec(good)).expect("tree");
    assert!(matches!(
        tree.closest_point([f64::NAN, 0.0, 0.0]),
        Err(BvhError::QueryNotFinite { .. })
    ));
    assert!(tree.closest_point([-f64::MAX, 0.0, 0.0]).is_ok());
    // All points equal: every face degenerate, distances still exact.
    let same = TriangleBvh::new(&t, &VertexData::from_vec(vec![[1.0, 2.0, 3.0]; 4])).expect("tree");
    assert_eq!(same.closest_point([1.0, 2.0, 7.0]).expect("q").distance, 4.0);
    assert_eq!(same.self_intersections().degenerate.len(), 4);
}

#[test]
fn huge_and_tiny_scales_give_scaled_answers() {
    let cube = io::load(common::repo_root().join("tests/assets/cube_tri.off")).expect("cube");
    for s in [1e-300, 1e300] {
        let m = common::moved(&cube, |p| p.map(|x| x * s));
        let tree = bvh_of(&m);
        let q = tree.closest_point([0.5 * s, 0.5 * s, 3.0 * s]).expect("q");
        let want = [0.5 * s, 0.5 * s, s];
        assert!(
            (0..3).all(|i| (q.point[i] - want[i]).abs() <= 1e-15 * s),
            "{:?}",
            q.point
        );
        assert!((q.distance / s - 2.0).abs() < 1e-15);
    }
}
