//! `remesh`: the refined icosahedron, exact point location against a brute-force exact
//! scan, sampling at coinciding vertices, and the driver's errors.

mod common;

use rug::Rational;
use shapespace::embed::check_sphere;
use shapespace::gen::{self, GenOptions};
use shapespace::kernel::{sphere::orient, vec, Point3, Sign};
use shapespace::mesh::{io, FaceId, Mesh, Topology, VertexData, VertexId};
use shapespace::param::sphere::{embed_sphere, SphereMethod, SphereOptions};
use shapespace::remesh::{
    refined_shapes, sample, Correspondence, Locator, Position, Refinement, RemeshError, RemeshOptions,
};

fn shared(name: &str) -> Mesh {
    let p = common::shared_meshes_dir().join(name);
    io::load(&p).unwrap_or_else(|e| panic!("{}: {e} (the shared meshes are required)", p.display()))
}

#[test]
fn every_level_up_to_six_has_the_closed_form_counts_and_positive_faces() {
    let expected = [12usize, 42, 162, 642, 2562, 10242, 40962];
    let mut r = Refinement::icosahedron();
    for (level, &count) in expected.iter().enumerate() {
        if level > 0 {
            let coarser = r.clone();
            r = r.refine();
            // Old vertices keep ids and positions; each new vertex splits an edge of the
            // coarser level and sits at its normalised midpoint.
            for v in 0..coarser.topology().vertex_count() {
                assert_eq!(r.positions().values()[v], coarser.positions().values()[v]);
            }
            for v in coarser.topology().vertex_count()..count {
                let [a, b] = r.parents(VertexId(v as u32));
                assert!(
                    coarser.topology().find_halfedge(a, b).is_some(),
                    "level {level} vertex {v}"
                );
                let m = vec::normalize(vec::add(r.positions()[a], r.positions()[b]));
                assert_eq!(r.positions().values()[v], m);
            }
        }
        let t = r.topology();
        // 10·4^ℓ + 2 vertices, 30·4^ℓ edges, 20·4^ℓ faces.
        let four = 4usize.pow(level as u32);
        assert_eq!(t.vertex_count(), count, "level {level}");
        assert_eq!(10 * four + 2, count);
        assert_eq!((t.edge_count(), t.face_count()), (30 * four, 20 * four));
        let euler = t.vertex_count() as i64 - t.edge_count() as i64 + t.face_count() as i64;
        assert_eq!(euler, 2);
        assert_eq!(r.depth(), level);
        assert_eq!(r.vertex_count_at(level), Some(count));
        for f in t.faces() {
            let [a, b, c] = t.triangle(f).map(|v| r.positions()[v]);
            assert_eq!(orient(a, b, c), Sign::Positive, "level {level} face {f}");
        }
        for (_, p) in r.positions().iter() {
            assert!((vec::norm(*p) - 1.0).abs() < 4.0 * f64::EPSILON);
        }
        // The exact embedding check (positive faces covering the sphere once).
        check_sphere(t, r.positions()).unwrap_or_else(|e| panic!("level {level}: {e}"));
    }
    assert_eq!(
        Refinement::level(6).expect("level 6").topology().vertex_count(),
        40962
    );
    assert!(matches!(
        Refinement::level(11),
        Err(RemeshError::LevelTooHigh { level: 11, .. })
    ));
}

/// Exact sign of det(a, b, q) in rationals: the reference, independent of the kernel.
fn det_sign(a: Point3, b: Point3, q: Point3) -> i32 {
    let r = |x: f64| Rational::from_f64(x).expect("finite");
    let [a0, a1, a2] = a.map(r);
    let [b0, b1, b2] = b.map(r);
    let [q0, q1, q2] = q.map(r);
    let c0 = Rational::from(&a1 * &b2) - Rational::from(&a2 * &b1);
    let c1 = Rational::from(&a2 * &b0) - Rational::from(&a0 * &b2);
    let c2 = Rational::from(&a0 * &b1) - Rational::from(&a1 * &b0);
    let d = c0 * q0 + c1 * q1 + c2 * q2;
    d.cmp0() as i32
}

/// What a scan of every face in exact rationals says about `q`: the faces whose closed cone
/// contains it.
fn containing_faces(t: &Topology, dirs: &VertexData<Point3>, q: Point3) -> Vec<FaceId> {
    t.faces()
        .filter(|&f| {
            let [a, b, c] = t.triangle(f).map(|v| dirs[v]);
            // Cheap float rejection far from the face, exact signs near it.
            let near = |u: Point3, w: Point3| {
                let n = vec::cross(u, w);
                let d = vec::dot(n, q);
                if d.abs() > 1e-9 * vec::norm(n) * vec::norm(q) {
                    d.signum() as i32
                } else {
                    det_sign(u, w, q)
                }
            };
            near(a, b) >= 0 && near(b, c) >= 0 && near(c, a) >= 0
        })
        .collect()
}

/// Checks the locator's answer for `q` against the brute-force scan; returns the kind.
fn check_against_scan(
    t: &Topology,
    dirs: &VertexData<Point3>,
    loc: &Locator<'_>,
    q: Point3,
    hint: FaceId,
) -> u8 {
    let got = loc.locate(q, hint).expect("located");
    let faces = containing_faces(t, dirs, q);
    assert!(
        faces.contains(&got.face),
        "{q:?}: face {} not in {faces:?}",
        got.face
    );
    match faces.len() {
        1 => {
            assert_eq!(got.position, Position::Face(faces[0]), "{q:?}");
            0
        }
        2 => {
            let mut shared: Vec<VertexId> = t
                .triangle(faces[0])
                .into_iter()
                .filter(|v| t.triangle(faces[1]).contains(v))
                .collect();
            shared.sort();
            let Position::Edge(h) = got.position else {
                panic!("{q:?}: {:?}, expected on the edge {shared:?}", got.position)
            };
            let mut ends = [t.origin(h), t.target(h)];
            ends.sort();
            assert_eq!(ends.to_vec(), shared, "{q:?}");
            assert_eq!(h.0 % 2, 0, "the even half-edge");
            assert_eq!(t.face(h), got.face);
            1
        }
        _ => {
            let common: Vec<VertexId> = t
                .triangle(faces[0])
                .into_iter()
                .filter(|v| faces.iter().all(|&f| t.triangle(f).contains(v)))
                .collect();
            assert_eq!(
                got.position,
                Position::Vertex(common[0]),
                "{q:?}: faces {faces:?}"
            );
            2
        }
    }
}

/// Pseudo-random directions (a fixed linear congruential stream, no dependency on `rand`).
fn directions(n: usize, seed: u64) -> Vec<Point3> {
    let mut s = seed
        .wrapping_mul(6364136223846793005)
        .wrapping_add(1442695040888963407);
    let mut next = move || {
        s = s
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((s >> 11) as f64 / (1u64 << 53) as f64) * 2.0 - 1.0
    };
    (0..n)
        .map(|_| loop {
            let p = [next(), next(), next()];
            let r = vec::norm(p);
            if r > 0.1 && r <= 1.0 {
                break p;
            }
        })
        .collect()
}

/// Random queries, every vertex's direction doubled (exactly the same direction), and
/// edge points `a + b`, each from a few hints; all checked against the scan. Returns the
/// counts of answers in a face, on an edge and at a vertex.
fn check_embedding(t: &Topology, dirs: &VertexData<Point3>, edge_queries: usize) -> [usize; 3] {
    let loc = Locator::new(t, dirs).expect("locator");
    let mut kinds = [0usize; 3];
    let hints = [
        FaceId(0),
        FaceId((t.face_count() / 2) as u32),
        FaceId((t.face_count() - 1) as u32),
    ];
    for (i, q) in directions(60, t.face_count() as u64).into_iter().enumerate() {
        kinds[check_against_scan(t, dirs, &loc, q, hints[i % 3]) as usize] += 1;
    }
    let step = (t.vertex_count() / 40).max(1);
    for v in (0..t.vertex_count()).step_by(step) {
        let q = vec::scale(dirs.values()[v], 2.0);
        let k = check_against_scan(t, dirs, &loc, q, hints[v % 3]);
        assert_eq!(k, 2, "vertex {v}");
        kinds[2] += 1;
    }
    let step = (t.edge_count() / edge_queries.max(1)).max(1);
    for e in t.edges().step_by(step) {
        let h = e.halfedge();
        let q = vec::add(dirs[t.origin(h)], dirs[t.target(h)]);
        kinds[check_against_scan(t, dirs, &loc, q, hints[e.index() % 3]) as usize] += 1;
    }
    kinds
}

#[test]
fn location_agrees_with_an_exact_scan_on_generated_embeddings() {
    // Snapped to a grid of 1/64: a + b is exact, so every edge query lies exactly on its
    // edge's great circle (the scan decides whether another vertex is in the way).
    for seed in 1..4u64 {
        let opts = GenOptions {
            snap: Some(64),
            ..GenOptions::default()
        };
        let m = gen::sphere(300, seed, &opts).expect("generated sphere");
        let kinds = check_embedding(&m.topology, &m.positions, 60);
        assert!(kinds[1] >= 30, "edge queries found on edges: {kinds:?}");
        // And unsnapped random triangulations (Delaunay).
        let m = gen::random_sphere(500, seed).expect("generated sphere");
        check_embedding(&m.topology, &m.positions, 20);
    }
}

#[test]
fn location_agrees_with_an_exact_scan_on_the_shared_meshes() {
    for name in ["bunny.off", "spot.obj", "cheburashka.off"] {
        let m = shared(name);
        // Stereo embeddings are far from Delaunay (long thin triangles near the pole):
        // where visibility walks would cycle.
        let e = embed_sphere(
            &m,
            SphereMethod::Stereo,
            &SphereOptions::default(),
            &mut |_, _| {},
        )
        .expect("embedding");
        let kinds = check_embedding(&m.topology, e.embedding.directions(), 20);
        assert!(kinds[2] >= 40, "{name}: {kinds:?}");
    }
}

#[test]
fn the_walk_terminates_from_every_start_and_says_when_it_scanned() {
    let m = shared("bunny.off");
    let e = embed_sphere(
        &m,
        SphereMethod::Stereo,
        &SphereOptions::default(),
        &mut |_, _| {},
    )
    .expect("embedding");
    let loc = Locator::new(&m.topology, e.embedding.directions()).expect("locator");
    let mut stats = shapespace::remesh::WalkStats::default();
    let q = directions(1, 7)[0];
    let reference = loc.scan(q).expect("scan");
    for f in m.topology.faces().step_by(97) {
        let l = loc.locate_counted(q, f, &mut stats).expect("located");
        assert_eq!(l, reference, "from face {f}");
    }
    assert_eq!(stats.queries, m.topology.faces().step_by(97).count() as u64);
    assert!(stats.steps > 0);
    // Bad input is an error, not a panic.
    assert!(loc.locate([0.0; 3], FaceId(0)).is_err());
    assert!(loc.locate([f64::NAN, 0.0, 1.0], FaceId(0)).is_err());
    assert!(loc.locate([0.0, 0.0, 1.0], FaceId(u32::MAX - 1)).is_err());
}

#[test]
fn sampling_an_icosphere_base_reproduces_it_at_coinciding_vertices() {
    let base = Refinement::level(2).expect("level 2");
    let t = base.topology();
    let dirs = base.positions();
    // A non-trivial geometry on the icosphere's connectivity.
    let positions = dirs.map(|p| vec::scale(*p, 1.0 + 0.3 * p[0] * p[1] + 0.1 * p[2]));
    for level in [2usize, 3, 4] {
        let r = Refinement::level(level).expect("level");
        let s = sample(&r, t, dirs, &positions).expect("sampled");
        assert_eq!(s.len(), r.topology().vertex_count());
        for v in 0..t.vertex_count() {
            assert_eq!(
                s.values()[v],
                positions.values()[v],
                "level {level} vertex {v}: not bitwise"
            );
        }
    }
    // With the unit directions as geometry, every sample is the central projection of its
    // direction onto the base triangle: parallel to the query, inside the unit ball.
    let r = Refinement::level(5).expect("level 5");
    let s = sample(&r, t, dirs, dirs).expect("sampled");
    for (v, p) in s.iter() {
        let q = r.positions()[v];
        let u = vec::normalize(*p);
        assert!(vec::norm(vec::sub(u, q)) < 1e-12, "vertex {v}: {p:?} vs {q:?}");
        assert!(
            vec::norm(*p) <= 1.0 + 1e-12 && vec::norm(*p) > 0.9,
            "vertex {v}: {p:?}"
        );
    }
}

#[test]
fn sample_rejects_directions_that_are_not_an_embedding() {
    let base = Refinement::level(1).expect("level 1");
    let r = Refinement::level(2).expect("level 2");
    let mut dirs = base.positions().clone();
    dirs.values_mut()[0] = vec::scale(dirs.values()[0], -1.0);
    let e = sample(&r, base.topology(), &dirs, base.positions()).unwrap_err();
    assert!(matches!(e, RemeshError::NotAnEmbedding(_)), "{e}");
    let short = VertexData::from_vec(vec![[0.0, 0.0, 1.0]; 3]);
    assert!(matches!(
        sample(&r, base.topology(), &short, base.positions()),
        Err(RemeshError::BadInput(_))
    ));
}

/// A torus of `n × m` quads, split into triangles.
fn torus(n: u32, m: u32) -> Mesh {
    let mut p = Vec::new();
    for i in 0..n {
        for j in 0..m {
            let (u, v) = (
                f64::from(i) / f64::from(n) * std::f64::consts::TAU,
                f64::from(j) / f64::from(m) * std::f64::consts::TAU,
            );
            p.push([(2.0 + v.cos()) * u.cos(), (2.0 + v.cos()) * u.sin(), v.sin()]);
        }
    }
    let id = |i: u32, j: u32| (i % n) * m + (j % m);
    let mut f = Vec::new();
    for i in 0..n {
        for j in 0..m {
            f.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            f.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    Mesh::from_triangles(p, &f).expect("torus")
}

#[test]
fn the_driver_names_the_base_that_is_not_closed_genus_0() {
    let names = |k: usize| (0..k).map(|i| format!("b{i}")).collect::<Vec<_>>();
    let octa = gen::octahedron();
    let bases = vec![octa.clone(), torus(8, 6)];
    let e = refined_shapes(
        &bases,
        &names(2),
        1,
        &Correspondence::Automatic,
        &RemeshOptions::default(),
        &mut |_, _, _, _| {},
    )
    .unwrap_err();
    match &e {
        RemeshError::WrongTopology { index, name, found } => {
            assert_eq!((*index, name.as_str()), (1, "b1"));
            assert_eq!(found.genus(), Some(1), "{found}");
            assert!(e.to_string().contains("genus 1"), "{e}");
        }
        e => panic!("{e}"),
    }
    // An open base (the octahedron without one face).
    let tri = octa.topology.triangles();
    let open = Mesh::from_triangles(octa.positions.values().to_vec(), &tri[1..]).expect("open");
    let e = refined_shapes(
        &[open],
        &names(1),
        1,
        &Correspondence::Automatic,
        &RemeshOptions::default(),
        &mut |_, _, _, _| {},
    )
    .unwrap_err();
    assert!(matches!(e, RemeshError::WrongTopology { index: 0, .. }), "{e}");
    assert!(matches!(
        refined_shapes(
            &[],
            &[],
            1,
            &Correspondence::Automatic,
            &RemeshOptions::default(),
            &mut |_, _, _, _| {}
        ),
        Err(RemeshError::NoBases)
    ));
    assert!(matches!(
        refined_shapes(
            std::slice::from_ref(&octa),
            &names(2),
            1,
            &Correspondence::Automatic,
            &RemeshOptions::default(),
            &mut |_, _, _, _| {}
        ),
        Err(RemeshError::NameCount { .. })
    ));
    assert!(matches!(
        refined_shapes(
            &[octa.clone(), octa],
            &names(2),
            1,
            &Correspondence::Features(vec![]),
            &RemeshOptions::default(),
            &mut |_, _, _, _| {}
        ),
        Err(RemeshError::FeatureListCount { .. })
    ));
}
