//! Shape spaces: synthesis against a direct sum, analysis against known weights and closed
//! forms, the `.ssp` file (round trip, every truncation, every bit flip), typed errors,
//! the non-linear space against the ARAP path and rotations, the held-out face pose, and
//! the command end to end.

use std::path::{Path, PathBuf};
use std::process::Command;
use std::sync::Arc;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use shapespace::gen::random_sphere;
use shapespace::kernel::Point3;
use shapespace::mesh::io::write_obj;
use shapespace::mesh::{ShapeSet, Topology, VertexData, VertexId};
use shapespace::paths::{Arap, VertexPath};
use shapespace::space::file::FileError;
use shapespace::space::{bounding_diagonal, NonLinear, Origin, Space, SpaceError};

fn face_pose_paths() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/anim/face-poses");
    let dir = if dir.exists() {
        dir
    } else {
        PathBuf::from("/work/shared/data/anim/face-poses")
    };
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("face-poses")
        .map(|e| e.expect("entry").path())
        .filter(|p| p.extension().is_some_and(|e| e == "obj"))
        .collect();
    paths.sort();
    assert_eq!(paths.len(), 9);
    paths
}

/// A sphere topology with `n` smooth, independent deformations of it (an affine map and
/// a bump per base), so every base has proper triangles.
fn sphere_space(vertices: usize, n: usize, seed: u64) -> Space {
    let sphere = random_sphere(vertices, seed).expect("sphere");
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let base = sphere.positions.values().to_vec();
    let geometries = (0..n)
        .map(|i| {
            let a: [[f64; 3]; 3] = std::array::from_fn(|r| {
                std::array::from_fn(|c| f64::from(u8::from(r == c)) + rng.random_range(-0.3..0.3))
            });
            let t: Point3 = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
            let dir: Point3 = std::array::from_fn(|_| rng.random_range(-1.0..1.0));
            let amp = 0.2 * (i as f64 + 1.0) / n as f64;
            VertexData::from_vec(
                base.iter()
                    .map(|p| {
                        let bump = amp * (p[0] * dir[0] + p[1] * dir[1] + p[2] * dir[2]).powi(2);
                        std::array::from_fn(|r| {
                            a[r][0] * p[0] + a[r][1] * p[1] + a[r][2] * p[2] + t[r] + bump * p[r]
                        })
                    })
                    .collect(),
            )
        })
        .collect();
    let shapes = ShapeSet::unnamed(Arc::new(sphere.topology), geometries).expect("shape set");
    Space::new(shapes, Origin::SameConnectivity)
}

fn random_affine_weights(rng: &mut ChaCha8Rng, n: usize) -> Vec<f64> {
    let mut w: Vec<f64> = (0..n).map(|_| rng.random_range(-0.5..1.5)).collect();
    let s: f64 = w[1..].iter().sum();
    w[0] = 1.0 - s;
    w
}

#[test]
fn synthesis_is_the_weighted_sum_of_the_bases() {
    let space = sphere_space(300, 4, 1);
    let w = [0.2, -0.7, 1.1, 0.4];
    let got = space.synthesize(&w).expect("synthesis");
    for v in 0..space.vertex_count() {
        for k in 0..3 {
            // Left to right, as a reader would write it.
            let mut s = 0.0;
            for (i, g) in space.shapes().geometries().iter().enumerate() {
                s += w[i] * g.values()[v][k];
            }
            assert!(
                (got.values()[v][k] - s).abs() <= 1e-15 * (1.0 + s.abs()),
                "{v} {k}"
            );
        }
    }
    // Unit weights give the bases bit-exactly.
    for i in 0..4 {
        let mut e = [0.0; 4];
        e[i] = 1.0;
        assert_eq!(
            &space.synthesize_affine(&e).expect("affine"),
            &space.shapes().geometries()[i]
        );
    }
    // The buffer variant agrees.
    let mut out = vec![[0.0; 3]; space.vertex_count()];
    space.synthesize_into(&w, &mut out).expect("into");
    assert_eq!(out, got.values());
}

#[test]
fn affine_analysis_recovers_the_weights_of_any_synthesized_shape() {
    let space = sphere_space(400, 6, 2);
    let analysis = space.analysis().expect("independent bases");
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..20 {
        let w = random_affine_weights(&mut rng, 6);
        let g = space.synthesize_affine(&w).expect("synthesis");
        let fit = analysis.weights(&g).expect("fit");
        for (a, b) in fit.weights.iter().zip(&w) {
            assert!((a - b).abs() < 1e-11, "{:?} vs {w:?}", fit.weights);
        }
        assert!((fit.weights.iter().sum::<f64>() - 1.0).abs() < 1e-13);
        let diag = bounding_diagonal(g.values());
        assert!(
            fit.residual.rms < 1e-13 * diag && fit.residual.max < 1e-12 * diag,
            "{:?}",
            fit.residual
        );
    }
}

#[test]
fn general_analysis_recovers_weights_of_any_sum() {
    let space = sphere_space(400, 5, 3);
    let analysis = space.analysis().expect("independent bases");
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    for _ in 0..20 {
        let w: Vec<f64> = (0..5).map(|_| rng.random_range(-2.0..2.0)).collect();
        let g = space.synthesize(&w).expect("synthesis");
        let fit = analysis.general_weights(&g).expect("fit");
        for (a, b) in fit.weights.iter().zip(&w) {
            assert!((a - b).abs() < 1e-11, "{:?} vs {w:?}", fit.weights);
        }
    }
}

#[test]
fn affine_and_general_fits_match_their_closed_forms_off_the_space() {
    // Two bases: the affine fit is the projection onto the line through V₀ and V₁,
    // u = ⟨g − V₀, V₁ − V₀⟩ / |V₁ − V₀|²; the general fit of one base is ⟨g, V₀⟩ / |V₀|².
    let space = sphere_space(200, 3, 4);
    let g = space.shapes().geometries()[2].clone();
    let two = Space::new(
        ShapeSet::unnamed(
            space.shapes().topology_arc().clone(),
            space.shapes().geometries()[..2].to_vec(),
        )
        .expect("set"),
        Origin::SameConnectivity,
    );
    let flat = |v: &VertexData<Point3>| v.values().as_flattened().to_vec();
    let (v0, v1, gf) = (
        flat(&two.shapes().geometries()[0]),
        flat(&two.shapes().geometries()[1]),
        flat(&g),
    );
    let d: Vec<f64> = v1.iter().zip(&v0).map(|(a, b)| a - b).collect();
    let x: Vec<f64> = gf.iter().zip(&v0).map(|(a, b)| a - b).collect();
    let dot = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(p, q)| p * q).sum::<f64>();
    let u = dot(&x, &d) / dot(&d, &d);
    let analysis = two.analysis().expect("independent");
    let fit = analysis.weights(&g).expect("fit");
    assert!((fit.weights[1] - u).abs() < 1e-12, "{} vs {u}", fit.weights[1]);
    assert!((fit.weights[0] - (1.0 - u)).abs() < 1e-12);
    // The residual is the distance to that point of the line, per vertex.
    let r: f64 = (0..gf.len() / 3)
        .map(|v| {
            (0..3)
                .map(|k| (v0[3 * v + k] + u * d[3 * v + k] - gf[3 * v + k]).powi(2))
                .sum::<f64>()
        })
        .sum::<f64>();
    let rms = (r / (gf.len() / 3) as f64).sqrt();
    assert!((fit.residual.rms - rms).abs() < 1e-12 * (1.0 + rms));
    // The general span contains the affine one: its residual is no larger.
    let general = analysis.general_weights(&g).expect("fit");
    assert!(general.residual.rms <= fit.residual.rms + 1e-15);

    let one = Space::new(
        ShapeSet::unnamed(
            space.shapes().topology_arc().clone(),
            vec![space.shapes().geometries()[0].clone()],
        )
        .expect("set"),
        Origin::SameConnectivity,
    );
    let a1 = one.analysis().expect("one base");
    assert_eq!(a1.weights(&g).expect("fit").weights, vec![1.0]);
    let s = dot(&gf, &v0) / dot(&v0, &v0);
    let gw = a1.general_weights(&g).expect("fit").weights;
    assert!((gw[0] - s).abs() < 1e-12 * s.abs().max(1.0), "{gw:?} vs {s}");
}

#[test]
fn dependent_bases_are_a_typed_error_naming_the_base() {
    let space = sphere_space(100, 3, 5);
    let g = space.shapes().geometries();
    let topo = space.shapes().topology_arc().clone();
    // A base given twice: affinely dependent.
    let twice = Space::new(
        ShapeSet::new(
            topo.clone(),
            vec!["a".into(), "b".into(), "a again".into()],
            vec![g[0].clone(), g[1].clone(), g[0].clone()],
        )
        .expect("set"),
        Origin::SameConnectivity,
    );
    match twice.analysis() {
        Err(SpaceError::Dependent {
            base: 2,
            name,
            kind: "affine",
        }) => assert_eq!(name, "a again"),
        other => panic!("{other:?}"),
    }
    // Twice a base: affinely independent of it, linearly dependent.
    let doubled = g[1].map(|p| p.map(|c| 2.0 * c));
    let scaled = Space::new(
        ShapeSet::unnamed(topo, vec![g[0].clone(), g[1].clone(), doubled]).expect("set"),
        Origin::SameConnectivity,
    );
    assert!(matches!(
        scaled.analysis(),
        Err(SpaceError::Dependent {
            base: 2,
            kind: "linear",
            ..
        })
    ));
}

#[test]
fn bad_weights_and_geometries_are_typed_errors() {
    let space = sphere_space(100, 3, 6);
    assert!(matches!(
        space.synthesize(&[0.5, 0.5]),
        Err(SpaceError::WeightCount { got: 2, expected: 3 })
    ));
    assert!(matches!(
        space.synthesize(&[0.5, f64::NAN, 0.5]),
        Err(SpaceError::NonFiniteWeight { index: 1, .. })
    ));
    assert!(matches!(
        space.synthesize(&[0.5, 0.5, f64::INFINITY]),
        Err(SpaceError::NonFiniteWeight { index: 2, .. })
    ));
    assert!(matches!(
        space.synthesize_affine(&[0.5, 0.5, 0.5]),
        Err(SpaceError::NotAffine { .. })
    ));
    // The same weights are fine for the general variant.
    assert!(space.synthesize(&[0.5, 0.5, 0.5]).is_ok());
    // Decimal weights that sum to 1 only to rounding are accepted.
    assert!(space.synthesize_affine(&[0.1, 0.2, 0.7]).is_ok());
    let mut short = vec![[0.0; 3]; 99];
    assert!(matches!(
        space.synthesize_into(&[1.0, 0.0, 0.0], &mut short),
        Err(SpaceError::PointCount {
            got: 99,
            expected: 100
        })
    ));
    let analysis = space.analysis().expect("independent");
    let mut g = space.shapes().geometries()[0].clone();
    g[VertexId(7)][2] = f64::NAN;
    assert!(matches!(
        analysis.weights(&g),
        Err(SpaceError::NonFiniteCoordinate { vertex: 7, axis: 2 })
    ));
    assert!(matches!(
        analysis.weights(&VertexData::from_vec(vec![[0.0; 3]; 5])),
        Err(SpaceError::PointCount {
            got: 5,
            expected: 100
        })
    ));
    assert!(matches!(
        Space::from_same_connectivity::<&Path>(&[]),
        Err(SpaceError::NoBases)
    ));
    let bad = space.clone().with_features(vec![VertexId(100)]);
    assert!(matches!(
        bad,
        Err(SpaceError::FeatureRange {
            vertex: 100,
            vertices: 100
        })
    ));
}

#[test]
fn bases_on_different_connectivities_name_the_first_differing_file() {
    let space = sphere_space(60, 2, 9);
    let dir = tempfile::tempdir().expect("dir");
    let topo = space.topology();
    let g = &space.shapes().geometries()[0];
    let a = dir.path().join("a.obj");
    write_obj(&a, topo, g).expect("write");
    let b = dir.path().join("b.obj");
    write_obj(&b, topo, &space.shapes().geometries()[1]).expect("write");
    // c: the same surface with faces 5 and 6 listed in the other order — the face list
    // differs, which is what "one connectivity" means here (face data would not match).
    let mut tris = topo.triangles();
    tris.swap(5, 6);
    let c_topo = Topology::from_triangles(topo.vertex_count(), &tris).expect("valid");
    let c = dir.path().join("c.obj");
    write_obj(&c, &c_topo, g).expect("write");
    let d = dir.path().join("d.obj");
    write_obj(&d, &c_topo, g).expect("write");
    match Space::from_same_connectivity(&[&a, &b, &c, &d]) {
        Err(SpaceError::Connectivity { path, face: 5, .. }) => assert_eq!(path, c),
        other => panic!("{other:?}"),
    }
    // Another vertex count.
    let small = random_sphere(30, 1).expect("sphere");
    let e = dir.path().join("e.obj");
    write_obj(&e, &small.topology, &small.positions).expect("write");
    match Space::from_same_connectivity(&[&a, &e]) {
        Err(SpaceError::VertexCount {
            path,
            vertices: 30,
            expected: 60,
        }) => assert_eq!(path, e),
        other => panic!("{other:?}"),
    }
    // An unreadable file names its index.
    assert!(matches!(
        Space::from_same_connectivity(&[a.clone(), dir.path().join("missing.obj")]),
        Err(SpaceError::Load { index: 1, .. })
    ));
    // Meshes in memory: the same check.
    let m0 = shapespace::mesh::Mesh {
        topology: topo.clone(),
        positions: g.clone(),
    };
    let m1 = shapespace::mesh::Mesh {
        topology: c_topo,
        positions: g.clone(),
    };
    assert!(matches!(
        Space::from_meshes(vec!["x".into(), "y".into()], vec![m0.clone(), m1]),
        Err(SpaceError::Connectivity { face: 5, .. })
    ));
    assert_eq!(
        Space::from_meshes(vec!["x".into(), "y".into()], vec![m0.clone(), m0])
            .expect("same")
            .base_count(),
        2
    );
}

/// The same space to the last bit: K as its triangle list (a read space's K is built from
/// it, so half-edge numbers may differ from a K made another way), names, origin,
/// features, and every coordinate's bits.
fn bit_identical(a: &Space, b: &Space) {
    assert_eq!(a.topology().vertex_count(), b.topology().vertex_count());
    assert_eq!(a.topology().triangles(), b.topology().triangles());
    assert_eq!(a.shapes().names(), b.shapes().names());
    assert_eq!(a.origin(), b.origin());
    assert_eq!(a.features(), b.features());
    for (ga, gb) in a.shapes().geometries().iter().zip(b.shapes().geometries()) {
        assert!(ga
            .values()
            .as_flattened()
            .iter()
            .zip(gb.values().as_flattened())
            .all(|(x, y)| x.to_bits() == y.to_bits()));
    }
}

#[test]
fn face_poses_round_trip_through_ssp_bit_exactly_and_reproduce_a_held_out_pose() {
    let paths = face_pose_paths();
    let space = Space::from_same_connectivity(&paths).expect("one connectivity");
    assert_eq!(space.base_count(), 9);
    assert_eq!(space.vertex_count(), 29_299);
    let dir = tempfile::tempdir().expect("dir");
    let file = dir.path().join("faces.ssp");
    space.write(&file).expect("write");
    let back = Space::read(&file).expect("read");
    bit_identical(&space, &back);
    assert_eq!(back.shapes().name(8), Some("0009"));

    // Eight poses as the space, the ninth held out.
    let eight = Space::from_same_connectivity(&paths[..8]).expect("eight");
    let held = space.shapes().geometries()[8].clone();
    let analysis = eight.analysis().expect("independent poses");
    let fit = analysis.weights(&held).expect("fit");
    let diag = bounding_diagonal(held.values());
    let rel = fit.residual.rms / diag;
    // Every single pose is a point of the affine space (a unit weight), so the least
    // squares fit is at least as close as the nearest of them.
    let nearest = eight
        .shapes()
        .geometries()
        .iter()
        .map(|g| {
            let s: f64 = g
                .values()
                .iter()
                .zip(held.values())
                .map(|(p, q)| (0..3).map(|k| (p[k] - q[k]).powi(2)).sum::<f64>())
                .sum();
            (s / held.len() as f64).sqrt()
        })
        .fold(f64::INFINITY, f64::min);
    println!(
        "held-out pose 0009 from 0001..0008: affine weights {:?}, RMS {:.4e} = {:.4e} of the bbox diagonal \
         (max {:.4e}); nearest single pose RMS {:.4e} = {:.4e}",
        fit.weights,
        fit.residual.rms,
        rel,
        fit.residual.max / diag,
        nearest,
        nearest / diag
    );
    assert!(fit.residual.rms <= nearest);
    assert!(rel < 0.05, "{rel}");
    let general = analysis.general_weights(&held).expect("fit");
    println!(
        "general weights: RMS {:.4e} of the diagonal",
        general.residual.rms / diag
    );
    assert!(general.residual.rms <= fit.residual.rms * (1.0 + 1e-12));
}

/// A small space with features and a refinement origin, for the byte-level tests.
fn small_file() -> (Space, Vec<u8>) {
    let mut space = sphere_space(12, 3, 11);
    let (topo, _, g) = space.shapes().clone().into_parts();
    space = Space::new(
        ShapeSet::new(topo, vec!["rest".into(), "μ-pose".into(), "".into()], g).expect("set"),
        Origin::Refinement { level: 3 },
    )
    .with_features(vec![VertexId(0), VertexId(11)])
    .expect("features");
    let bytes = space.to_bytes().expect("bytes");
    (space, bytes)
}

#[test]
fn every_truncation_of_an_ssp_file_is_an_error() {
    let (space, bytes) = small_file();
    bit_identical(&space, &Space::from_bytes(&bytes).expect("whole file"));
    for len in 0..bytes.len() {
        assert!(Space::from_bytes(&bytes[..len]).is_err(), "prefix {len} decoded");
    }
    // Trailing garbage moves the trailer: also an error.
    let mut longer = bytes.clone();
    longer.push(0);
    assert!(Space::from_bytes(&longer).is_err());
    // A few prefixes of the large file, including one inside the geometry.
    let big = Space::from_same_connectivity(&face_pose_paths()[..2])
        .expect("poses")
        .to_bytes()
        .expect("bytes");
    for len in [0, 15, 16, 100, 1000, big.len() / 2, big.len() - 5, big.len() - 1] {
        assert!(Space::from_bytes(&big[..len]).is_err(), "prefix {len}");
    }
}

#[test]
fn every_bit_flip_of_an_ssp_file_is_an_error_and_inside_a_section_a_checksum_error() {
    let (_, bytes) = small_file();
    let count = u32::from_le_bytes(bytes[12..16].try_into().expect("4")) as usize;
    let body_start = 16 + 24 * count;
    let body_end = bytes.len() - 4;
    for i in 0..bytes.len() {
        for bit in 0..8 {
            let mut b = bytes.clone();
            b[i] ^= 1 << bit;
            let r = Space::from_bytes(&b);
            match r {
                Err(FileError::SectionChecksum { .. }) if (body_start..body_end).contains(&i) => {}
                Err(e) if (body_start..body_end).contains(&i) => panic!("byte {i} bit {bit}: {e}"),
                Err(_) => {}
                Ok(_) => panic!("byte {i} bit {bit} decoded"),
            }
        }
    }
    // The section is named: a flip in the first byte of GEOM's payload.
    let geom = (0..count)
        .find(|&s| &bytes[16 + 24 * s..16 + 24 * s + 4] == b"GEOM")
        .expect("GEOM");
    let at = u64::from_le_bytes(
        bytes[16 + 24 * geom + 4..16 + 24 * geom + 12]
            .try_into()
            .expect("8"),
    ) as usize;
    let mut b = bytes.clone();
    b[at + 9] ^= 4;
    match Space::from_bytes(&b) {
        Err(e @ FileError::SectionChecksum { .. }) => {
            assert!(e.to_string().starts_with("section GEOM"), "{e}")
        }
        other => panic!("{other:?}"),
    }
    // The trailer alone.
    let mut b = bytes.clone();
    let last = b.len() - 1;
    b[last] ^= 1;
    assert!(matches!(
        Space::from_bytes(&b),
        Err(FileError::FileChecksum { .. })
    ));
    // Magic and version.
    let mut b = bytes.clone();
    b[1] = b'X';
    assert!(matches!(Space::from_bytes(&b), Err(FileError::Header(_))));
    let mut b = bytes;
    b[8] = 2;
    assert!(matches!(
        Space::from_bytes(&b),
        Err(FileError::Version { found: 2 })
    ));
}

#[test]
fn a_huge_announced_count_is_refused_without_allocating() {
    // A well-framed file whose TOPO claims four billion faces: refused by the bound on
    // the remaining bytes, with valid checksums so the parser is reached.
    let mut topo = Vec::new();
    topo.extend_from_slice(&3u32.to_le_bytes());
    topo.extend_from_slice(&u32::MAX.to_le_bytes());
    let sections: Vec<(&[u8; 4], Vec<u8>)> = vec![
        (b"TOPO", topo),
        (b"GEOM", vec![0; 8]),
        (b"NAME", vec![0; 4]),
        (b"ORIG", vec![0; 5]),
    ];
    let mut out = shapespace::space::file::MAGIC.to_vec();
    out.extend_from_slice(&1u16.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes());
    out.extend_from_slice(&(sections.len() as u32).to_le_bytes());
    let mut offset = (16 + 24 * sections.len()) as u64;
    for (tag, b) in &sections {
        out.extend_from_slice(*tag);
        out.extend_from_slice(&offset.to_le_bytes());
        out.extend_from_slice(&(b.len() as u64).to_le_bytes());
        out.extend_from_slice(&crc32fast::hash(b).to_le_bytes());
        offset += b.len() as u64;
    }
    for (_, b) in &sections {
        out.extend_from_slice(b);
    }
    let c = crc32fast::hash(&out);
    out.extend_from_slice(&c.to_le_bytes());
    match Space::from_bytes(&out) {
        Err(e @ FileError::Section { section: "TOPO", .. }) => {
            assert!(e.to_string().contains("faces"), "{e}")
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn nonlinear_synthesis_meets_the_bases_and_equals_the_arap_path_for_two() {
    let space = sphere_space(500, 3, 12);
    let nl = NonLinear::new(&space).expect("non-linear space");
    for k in 0..3 {
        let mut e = [0.0; 3];
        e[k] = 1.0;
        let g = nl.synthesize(&e).expect("synthesis");
        let base = &space.shapes().geometries()[k];
        let err = g
            .values()
            .iter()
            .zip(base.values())
            .map(|(p, q)| (0..3).map(|c| (p[c] - q[c]).abs()).fold(0.0, f64::max))
            .fold(0.0, f64::max);
        assert!(err < 1e-12, "base {k}: {err}");
    }
    // Two bases: the ARAP path of `paths`, evaluated at t = w₁.
    let two_set = ShapeSet::unnamed(
        space.shapes().topology_arc().clone(),
        space.shapes().geometries()[..2].to_vec(),
    )
    .expect("set");
    let arap = Arap::new(&two_set).expect("arap");
    let two = NonLinear::new(&Space::new(two_set, Origin::SameConnectivity)).expect("space");
    for t in [0.25, 0.5, 0.8] {
        let a = arap.eval(t);
        let b = two.synthesize(&[1.0 - t, t]).expect("synthesis");
        let err = a
            .values()
            .iter()
            .zip(b.values())
            .map(|(p, q)| (0..3).map(|c| (p[c] - q[c]).abs()).fold(0.0, f64::max))
            .fold(0.0, f64::max);
        assert!(err < 1e-9, "t = {t}: {err}");
    }
    assert!(matches!(
        nl.synthesize(&[0.5, 0.5, 0.5]),
        Err(SpaceError::NotAffine { .. })
    ));
    assert!(matches!(
        nl.synthesize(&[1.0, 0.0]),
        Err(SpaceError::WeightCount { .. })
    ));
}

#[test]
fn nonlinear_halfway_between_a_shape_and_its_quarter_turn_is_its_eighth_turn() {
    let sphere = random_sphere(400, 13).expect("sphere");
    let rot = |p: &Point3, a: f64| {
        [
            a.cos() * p[0] - a.sin() * p[1],
            a.sin() * p[0] + a.cos() * p[1],
            p[2],
        ]
    };
    // An ellipsoid, so the rotation is visible in the shape.
    let v0: Vec<Point3> = sphere
        .positions
        .values()
        .iter()
        .map(|p| [2.0 * p[0], p[1], 0.5 * p[2]])
        .collect();
    let quarter = std::f64::consts::FRAC_PI_2;
    let v1: Vec<Point3> = v0.iter().map(|p| rot(p, quarter)).collect();
    // Both centred at the same centroid, so rotation about it is rotation about the origin
    // shifted by the centroid.
    let c = v0
        .iter()
        .fold([0.0; 3], |a, p| [a[0] + p[0], a[1] + p[1], a[2] + p[2]]);
    let c = c.map(|x| x / v0.len() as f64);
    let space = Space::new(
        ShapeSet::unnamed(
            Arc::new(sphere.topology),
            vec![VertexData::from_vec(v0.clone()), VertexData::from_vec(v1)],
        )
        .expect("set"),
        Origin::SameConnectivity,
    );
    let nl = NonLinear::new(&space).expect("space");
    let half = nl.synthesize(&[0.5, 0.5]).expect("synthesis");
    // Expected: v0 rotated by 45° about the z axis through the linear blend of the centroids.
    let c1 = rot(&c, quarter);
    let mid = [(c[0] + c1[0]) / 2.0, (c[1] + c1[1]) / 2.0, (c[2] + c1[2]) / 2.0];
    for (p, q) in v0.iter().zip(half.values()) {
        let d = rot(&[p[0] - c[0], p[1] - c[1], p[2] - c[2]], quarter / 2.0);
        let e = [d[0] + mid[0], d[1] + mid[1], d[2] + mid[2]];
        for k in 0..3 {
            assert!((e[k] - q[k]).abs() < 1e-9, "{e:?} vs {q:?}");
        }
    }
    // The linear blend shrinks instead: the point farthest out along x lies at about
    // 2·cos 45° there.
    let lin = space.synthesize(&[0.5, 0.5]).expect("linear");
    let r_lin = lin
        .values()
        .iter()
        .map(|p| (p[0] * p[0] + p[1] * p[1]).sqrt())
        .fold(0.0, f64::max);
    let r_nl = half
        .values()
        .iter()
        .map(|p| (p[0] * p[0] + p[1] * p[1]).sqrt())
        .fold(0.0, f64::max);
    assert!(r_lin < 0.8 * r_nl, "{r_lin} vs {r_nl}");
}

#[test]
fn nonlinear_analysis_recovers_weights_of_a_nonlinear_synthesis() {
    let space = sphere_space(300, 3, 14);
    let nl = NonLinear::new(&space).expect("space");
    let analysis = space.analysis().expect("independent");
    let w = [0.3, 0.5, 0.2];
    let g = nl.synthesize(&w).expect("synthesis");
    let linear = analysis.weights(&g).expect("linear fit");
    let fit = nl.analyze(&analysis, &g, 20).expect("Gauss–Newton");
    for (a, b) in fit.weights.iter().zip(&w) {
        assert!((a - b).abs() < 1e-6, "{:?} vs {w:?}", fit.weights);
    }
    assert!(fit.residual.rms < 1e-6 * bounding_diagonal(g.values()));
    assert!(fit.residual.rms <= linear.residual.rms);
}

fn shapespace(args: &[&std::ffi::OsStr]) -> std::process::Output {
    Command::new(env!("CARGO_BIN_EXE_shapespace"))
        .args(args)
        .output()
        .expect("run shapespace")
}

#[test]
fn the_command_builds_synthesizes_analyzes_and_describes_a_space() {
    let space = sphere_space(80, 3, 15);
    let dir = tempfile::tempdir().expect("dir");
    let mut bases = Vec::new();
    for (i, g) in space.shapes().geometries().iter().enumerate() {
        let p = dir.path().join(format!("b{i}.obj"));
        write_obj(&p, space.topology(), g).expect("write");
        bases.push(p);
    }
    let ssp = dir.path().join("s.ssp");
    let os = |s: &str| std::ffi::OsString::from(s);
    let mut args = vec![os("space"), os("build")];
    args.extend(bases.iter().map(|p| p.as_os_str().to_owned()));
    args.extend([
        os("--same-connectivity"),
        os("-o"),
        ssp.as_os_str().to_owned(),
        os("--json"),
    ]);
    let refs: Vec<&std::ffi::OsStr> = args.iter().map(|s| s.as_os_str()).collect();
    let out = shapespace(&refs);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(doc["bases"], 3);
    assert_eq!(doc["vertices"], 80);
    bit_identical(&Space::read(&ssp).expect("read").clone(), &{
        // Names are the file stems.
        let (t, _, g) = space.shapes().clone().into_parts();
        Space::new(
            ShapeSet::new(t, vec!["b0".into(), "b1".into(), "b2".into()], g).expect("set"),
            Origin::SameConnectivity,
        )
    });

    // synth, then analyze the result: the weights come back.
    let obj = dir.path().join("mix.obj");
    let out = shapespace(&[
        "space".as_ref(),
        "synth".as_ref(),
        ssp.as_os_str(),
        "--weights".as_ref(),
        "0.2,-0.3,1.1".as_ref(),
        "-o".as_ref(),
        obj.as_os_str(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let out = shapespace(&[
        "space".as_ref(),
        "analyze".as_ref(),
        ssp.as_os_str(),
        obj.as_os_str(),
        "--json".as_ref(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    let w: Vec<f64> = serde_json::from_value(doc["weights"].clone()).expect("weights");
    for (a, b) in w.iter().zip([0.2, -0.3, 1.1]) {
        // The OBJ text keeps shortest round-trip decimals, so only rounding remains.
        assert!((a - b).abs() < 1e-10, "{w:?}");
    }
    assert!(doc["relative_rms"].as_f64().expect("number") < 1e-12);

    // Non-linear synthesis writes a mesh too.
    let nl = dir.path().join("nl.off");
    let out = shapespace(&[
        "space".as_ref(),
        "synth".as_ref(),
        ssp.as_os_str(),
        "--weights".as_ref(),
        "0.2,0.5,0.3".as_ref(),
        "--nonlinear".as_ref(),
        "-o".as_ref(),
        nl.as_os_str(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(nl.exists());

    let out = shapespace(&[
        "space".as_ref(),
        "info".as_ref(),
        ssp.as_os_str(),
        "--json".as_ref(),
    ]);
    assert!(out.status.success());
    let doc: serde_json::Value = serde_json::from_slice(&out.stdout).expect("json");
    assert_eq!(doc["origin"], "same-connectivity");
    assert_eq!(doc["faces"], space.topology().face_count());
    assert_eq!(doc["names"][1], "b1");
}

#[test]
fn the_command_fails_in_one_line_with_exit_code_2_and_no_partial_output() {
    let space = sphere_space(40, 2, 16);
    let dir = tempfile::tempdir().expect("dir");
    let ssp = dir.path().join("s.ssp");
    space.write(&ssp).expect("write");
    let fails = |args: &[&std::ffi::OsStr], output: Option<&Path>, needle: &str| {
        let out = shapespace(args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.trim_end().lines().count(), 1, "{err}");
        assert!(err.contains(needle), "{needle:?} not in {err}");
        if let Some(o) = output {
            assert!(!o.exists(), "{} was written", o.display());
        }
    };
    let o = dir.path().join("out.obj");
    fails(
        &[
            "space".as_ref(),
            "synth".as_ref(),
            ssp.as_os_str(),
            "--weights".as_ref(),
            "1,0,0".as_ref(),
            "-o".as_ref(),
            o.as_os_str(),
        ],
        Some(&o),
        "3 weights for 2 bases",
    );
    fails(
        &[
            "space".as_ref(),
            "synth".as_ref(),
            ssp.as_os_str(),
            "--weights".as_ref(),
            "1,NaN".as_ref(),
            "-o".as_ref(),
            o.as_os_str(),
        ],
        Some(&o),
        "not a finite number",
    );
    fails(
        &[
            "space".as_ref(),
            "synth".as_ref(),
            ssp.as_os_str(),
            "--weights".as_ref(),
            "1,1".as_ref(),
            "--nonlinear".as_ref(),
            "-o".as_ref(),
            o.as_os_str(),
        ],
        Some(&o),
        "not 1",
    );
    // A corrupted space file names the damaged part.
    let mut bytes = std::fs::read(&ssp).expect("read");
    let at = bytes.len() / 2;
    bytes[at] ^= 0x10;
    let bad = dir.path().join("bad.ssp");
    std::fs::write(&bad, &bytes).expect("write");
    fails(
        &[
            "space".as_ref(),
            "synth".as_ref(),
            bad.as_os_str(),
            "--weights".as_ref(),
            "1,0".as_ref(),
            "-o".as_ref(),
            o.as_os_str(),
        ],
        Some(&o),
        "checksum",
    );
    fails(
        &["space".as_ref(), "info".as_ref(), bad.as_os_str()],
        None,
        "checksum",
    );
    // A shape on another topology.
    let other = random_sphere(50, 3).expect("sphere");
    let shape = dir.path().join("other.obj");
    write_obj(&shape, &other.topology, &other.positions).expect("write");
    fails(
        &[
            "space".as_ref(),
            "analyze".as_ref(),
            ssp.as_os_str(),
            shape.as_os_str(),
        ],
        None,
        "bring it onto the space's topology first",
    );
    // Bases that differ, the mode not available, a base the refinement cannot take.
    let a = dir.path().join("a.obj");
    write_obj(&a, space.topology(), &space.shapes().geometries()[0]).expect("write");
    let s2 = dir.path().join("s2.ssp");
    fails(
        &[
            "space".as_ref(),
            "build".as_ref(),
            a.as_os_str(),
            shape.as_os_str(),
            "--same-connectivity".as_ref(),
            "-o".as_ref(),
            s2.as_os_str(),
        ],
        Some(&s2),
        "other.obj",
    );
    fails(
        &[
            "space".as_ref(),
            "build".as_ref(),
            a.as_os_str(),
            shape.as_os_str(),
            "--overlay".as_ref(),
            "-o".as_ref(),
            s2.as_os_str(),
        ],
        Some(&s2),
        "not available",
    );
    // A base that is not closed cannot be refined onto the sphere.
    let disk = shapespace::gen::random_plane(30, 2).expect("plane");
    let open = dir.path().join("open.obj");
    write_obj(&open, &disk.topology, &disk.positions).expect("write");
    fails(
        &[
            "space".as_ref(),
            "build".as_ref(),
            a.as_os_str(),
            open.as_os_str(),
            "--level".as_ref(),
            "2".as_ref(),
            "-o".as_ref(),
            s2.as_os_str(),
        ],
        Some(&s2),
        "genus-0",
    );
    // Only the .ssp we wrote, and the inputs, are in the directory (no temporary files).
    let mut names: Vec<String> = std::fs::read_dir(dir.path())
        .expect("dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(names, ["a.obj", "bad.ssp", "open.obj", "other.obj", "s.ssp"]);
}

#[test]
fn the_command_builds_a_space_on_a_refined_icosahedron() {
    // Two closed genus-0 bases with different connectivities: the common topology is the
    // icosahedron refined twice, 10·4² + 2 vertices and 20·4² faces.
    let dir = tempfile::tempdir().expect("dir");
    let a = dir.path().join("a.obj");
    let b = dir.path().join("b.obj");
    let ma = random_sphere(200, 21).expect("sphere");
    let mb = random_sphere(300, 22).expect("sphere");
    let stretched = mb.positions.map(|p| [1.5 * p[0], p[1], 0.8 * p[2]]);
    write_obj(&a, &ma.topology, &ma.positions).expect("write");
    write_obj(&b, &mb.topology, &stretched).expect("write");
    let ssp = dir.path().join("r.ssp");
    let out = shapespace(&[
        "space".as_ref(),
        "build".as_ref(),
        a.as_os_str(),
        b.as_os_str(),
        "--level".as_ref(),
        "2".as_ref(),
        "-o".as_ref(),
        ssp.as_os_str(),
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let space = Space::read(&ssp).expect("read");
    assert_eq!(space.origin(), Origin::Refinement { level: 2 });
    assert_eq!(space.vertex_count(), 162);
    assert_eq!(space.topology().face_count(), 320);
    // Sampled on the unit sphere, base 0's points lie on it up to the chords' sag.
    for p in space.shapes().geometries()[0].values() {
        let r = (p[0] * p[0] + p[1] * p[1] + p[2] * p[2]).sqrt();
        assert!(r > 0.8 && r <= 1.0 + 1e-12, "{r}");
    }
}
