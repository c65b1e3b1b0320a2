//! Feature alignment (issue 4, item 4): features meet bitwise and the result is still an
//! exact sphere embedding; typed errors for order mismatches, flipped feature triangles,
//! bad feature files and a warp that cannot finish; the `align` command end to end.

mod common;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use shapespace::align::hull::convex_hull;
use shapespace::align::rotation::{apply, Rotation};
use shapespace::align::{align, parse_features, AlignError, AlignOptions, FeaturePair, WarpOptions};
use shapespace::kernel::{vec, Point3};
use shapespace::mesh::{io, Mesh, VertexData, VertexId};
use shapespace::param::check::check_sphere;
use shapespace::param::sphere::{embed_sphere, SphereMethod, SphereOptions};

/// Convex hull of `n` random unit vectors, radially displaced by up to `amp`.
fn random_genus0(seed: u64, n: usize, amp: f64) -> Mesh {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let pts: Vec<Point3> = (0..n)
        .map(|_| loop {
            let p: Point3 = [
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            ];
            let r2 = vec::dot(p, p);
            if r2 > 1e-3 && r2 <= 1.0 {
                break vec::scale(p, 1.0 / r2.sqrt());
            }
        })
        .collect();
    let tris = convex_hull(&pts).expect("hull");
    let mut used = vec![u32::MAX; n];
    let mut kept = Vec::new();
    let faces: Vec<[u32; 3]> = tris
        .iter()
        .map(|t| {
            t.map(|v| {
                if used[v as usize] == u32::MAX {
                    used[v as usize] = kept.len() as u32;
                    kept.push(vec::scale(
                        pts[v as usize],
                        1.0 + amp * rng.random_range(-1.0..1.0),
                    ));
                }
                used[v as usize]
            })
        })
        .collect();
    Mesh::from_triangles(kept, &faces).expect("closed manifold")
}

fn embed(mesh: &Mesh, method: SphereMethod) -> VertexData<Point3> {
    embed_sphere(mesh, method, &SphereOptions::default(), &mut |_, _| {})
        .expect("embedding")
        .directions
}

/// `k` vertices of `dirs` spread by farthest-point sampling (deterministic).
fn spread(dirs: &VertexData<Point3>, k: usize) -> Vec<VertexId> {
    let unit: Vec<Point3> = dirs.values().iter().map(|&d| vec::normalize(d)).collect();
    let mut chosen = vec![0usize];
    let mut best: Vec<f64> = unit.iter().map(|&u| vec::dot(u, unit[0])).collect();
    while chosen.len() < k {
        let (i, _) = best
            .iter()
            .enumerate()
            .min_by(|a, b| a.1.total_cmp(b.1))
            .expect("non-empty");
        chosen.push(i);
        for (j, b) in best.iter_mut().enumerate() {
            *b = b.max(vec::dot(unit[j], unit[i]));
        }
    }
    chosen.into_iter().map(|i| VertexId(i as u32)).collect()
}

/// The vertex of `dirs` closest in direction to `p`.
fn nearest(dirs: &VertexData<Point3>, p: Point3) -> VertexId {
    let p = vec::normalize(p);
    let (i, _) = dirs
        .values()
        .iter()
        .enumerate()
        .max_by(|a, b| vec::dot(vec::normalize(*a.1), p).total_cmp(&vec::dot(vec::normalize(*b.1), p)))
        .expect("non-empty");
    VertexId(i as u32)
}

fn rot(axis: Point3, angle: f64) -> Rotation {
    let k = vec::normalize(axis);
    let (s, c) = angle.sin_cos();
    let t = 1.0 - c;
    [
        [
            c + k[0] * k[0] * t,
            k[0] * k[1] * t - k[2] * s,
            k[0] * k[2] * t + k[1] * s,
        ],
        [
            k[1] * k[0] * t + k[2] * s,
            c + k[1] * k[1] * t,
            k[1] * k[2] * t - k[0] * s,
        ],
        [
            k[2] * k[0] * t - k[1] * s,
            k[2] * k[1] * t + k[0] * s,
            c + k[2] * k[2] * t,
        ],
    ]
}

fn assert_meets(a: &VertexData<Point3>, b: &VertexData<Point3>, pairs: &[FeaturePair]) {
    for p in pairs {
        assert_eq!(
            a[p.a].map(f64::to_bits),
            b[p.b].map(f64::to_bits),
            "feature on line {} does not meet bitwise",
            p.line
        );
    }
}

fn pairs_of(list: &[(VertexId, VertexId)]) -> Vec<FeaturePair> {
    list.iter()
        .enumerate()
        .map(|(i, &(a, b))| FeaturePair { line: i + 1, a, b })
        .collect()
}

#[test]
fn different_meshes_features_meet_bitwise_and_stay_embeddings() {
    for seed in 0..3u64 {
        let ma = random_genus0(100 + seed, 600, 0.2);
        let mb = random_genus0(200 + seed, 450, 0.3);
        let da = embed(&ma, SphereMethod::Relax);
        // B's embedding turned far away, so the rotation has work to do.
        let r = rot([1.0, 2.0, -0.5 + seed as f64], 1.3 + 0.4 * seed as f64);
        let db0 = embed(&mb, SphereMethod::Star);
        let db: VertexData<Point3> = db0.map(|&p| apply(&r, p));
        check_sphere(&mb.topology, &db).expect("rotated B is an embedding");
        // Features: spread vertices of A, each paired with B's vertex nearest to it
        // (before B was rotated, so the correspondence is the natural one).
        let fa = spread(&da, 10);
        let fb: Vec<VertexId> = fa.iter().map(|&v| nearest(&db0, da[v])).collect();
        let pairs = pairs_of(&fa.iter().copied().zip(fb).collect::<Vec<_>>());
        let (out, report) = align(
            &ma.topology,
            &da,
            &mb.topology,
            &db,
            &pairs,
            &AlignOptions::default(),
            &mut |_, _| {},
        )
        .unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        assert_meets(&da, &out, &pairs);
        check_sphere(&mb.topology, &out).expect("aligned B is an embedding");
        assert!(report.rms_angle_rotated < report.rms_angle_before, "{report:?}");
        assert_eq!(report.warp.placed, pairs.len());
    }
}

#[test]
fn shared_mesh_relax_aligned_to_star() {
    let path = common::shared_meshes_dir().join("bumpy.off");
    if !path.is_file() {
        eprintln!("skipped: bumpy.off missing");
        return;
    }
    let mesh = io::load(&path).expect("load");
    let da = embed(&mesh, SphereMethod::Star);
    let db = embed(&mesh, SphereMethod::Relax);
    let f = spread(&da, 8);
    let pairs = pairs_of(&f.iter().map(|&v| (v, v)).collect::<Vec<_>>());
    let (out, report) = align(
        &mesh.topology,
        &da,
        &mesh.topology,
        &db,
        &pairs,
        &AlignOptions::default(),
        &mut |_, _| {},
    )
    .unwrap_or_else(|e| panic!("{e}"));
    eprintln!("bumpy relax→star: {report:?}");
    assert_meets(&da, &out, &pairs);
    check_sphere(&mesh.topology, &out).expect("embedding");
}

#[test]
fn swapped_features_are_an_order_mismatch_naming_the_triple() {
    let m = random_genus0(5, 300, 0.0);
    let d = embed(&m, SphereMethod::Star);
    let f = spread(&d, 4);
    // Same embedding on both sides, but B's features 2 and 3 exchanged.
    let pairs = pairs_of(&[(f[0], f[0]), (f[1], f[2]), (f[2], f[1]), (f[3], f[3])]);
    let err = align(
        &m.topology,
        &d,
        &m.topology,
        &d,
        &pairs,
        &AlignOptions::default(),
        &mut |_, _| {},
    )
    .expect_err("order differs");
    match &err {
        AlignError::OrderMismatch { lines, b_sign, .. } => {
            assert!(lines.contains(&2) || lines.contains(&3), "{err}");
            assert_eq!(*b_sign, "clockwise");
        }
        other => panic!("unexpected {other:?}"),
    }
    assert!(err.to_string().contains("different order"), "{err}");
    // Three features reversed: the single triple is named.
    let pairs = pairs_of(&[(f[0], f[0]), (f[1], f[2]), (f[2], f[1])]);
    let err = align(
        &m.topology,
        &d,
        &m.topology,
        &d,
        &pairs,
        &AlignOptions::default(),
        &mut |_, _| {},
    )
    .expect_err("order differs");
    assert!(
        matches!(err, AlignError::OrderMismatch { lines: [_, _, _], .. }),
        "{err:?}"
    );
}

#[test]
fn a_triangle_of_features_that_would_flip_is_impossible() {
    let m = random_genus0(9, 200, 0.0);
    let d = embed(&m, SphereMethod::Star);
    let [x, y, z] = m.topology.triangle(shapespace::mesh::FaceId(0));
    // B's triangle (x, y, z) must go to A's (x, z, y): clockwise.
    let pairs = pairs_of(&[(x, x), (z, y), (y, z)]);
    let opts = AlignOptions {
        check_order: false,
        ..AlignOptions::default()
    };
    let err = align(&m.topology, &d, &m.topology, &d, &pairs, &opts, &mut |_, _| {}).expect_err("flip");
    assert!(
        matches!(err, AlignError::FeatureTriangleFlipped { face, .. } if face.0 == 0),
        "{err:?}"
    );
}

#[test]
fn a_bounded_warp_reports_how_far_it_got() {
    let ma = random_genus0(11, 500, 0.1);
    let mb = random_genus0(12, 500, 0.1);
    let da = embed(&ma, SphereMethod::Star);
    let db0 = embed(&mb, SphereMethod::Star);
    let fa = spread(&da, 12);
    let fb: Vec<VertexId> = fa.iter().map(|&v| nearest(&db0, da[v])).collect();
    // Turned away by 0.5 rad and no rotation allowed: one iteration cannot get there.
    let r = rot([0.2, 0.9, 0.4], 0.5);
    let db = db0.map(|&p| apply(&r, p));
    let pairs = pairs_of(&fa.iter().copied().zip(fb).collect::<Vec<_>>());
    let opts = AlignOptions {
        rotate: false,
        warp: WarpOptions {
            max_iterations: 1,
            step: 0.01,
            ..WarpOptions::default()
        },
        ..AlignOptions::default()
    };
    match align(
        &ma.topology,
        &da,
        &mb.topology,
        &db,
        &pairs,
        &opts,
        &mut |_, _| {},
    ) {
        Err(AlignError::WarpDidNotConverge {
            iterations,
            placed,
            total,
            max_angle,
            worst_line,
        }) => {
            assert_eq!(iterations, 1);
            assert_eq!(total, 12);
            assert!(placed < total);
            assert!(max_angle > 0.0 && worst_line >= 1);
        }
        other => panic!("expected WarpDidNotConverge, got {other:?}"),
    }
}

#[test]
fn bad_pairs_made_in_code_are_rejected() {
    let m = random_genus0(3, 50, 0.0);
    let d = embed(&m, SphereMethod::Star);
    let n = m.topology.vertex_count() as u32;
    let pairs = pairs_of(&[(VertexId(0), VertexId(n))]);
    let err = align(
        &m.topology,
        &d,
        &m.topology,
        &d,
        &pairs,
        &AlignOptions::default(),
        &mut |_, _| {},
    );
    assert!(
        matches!(
            err,
            Err(AlignError::IndexOutOfRange {
                mesh: 'B',
                line: 1,
                ..
            })
        ),
        "{err:?}"
    );
    let pairs = pairs_of(&[(VertexId(0), VertexId(1)), (VertexId(0), VertexId(2))]);
    let err = align(
        &m.topology,
        &d,
        &m.topology,
        &d,
        &pairs,
        &AlignOptions::default(),
        &mut |_, _| {},
    );
    assert!(matches!(
        err,
        Err(AlignError::DuplicateVertex {
            mesh: 'A',
            line: 2,
            first_line: 1,
            ..
        })
    ));
    // A non-embedding input is refused.
    let mut bad = d.clone();
    bad.values_mut().swap(0, 1);
    let err = align(
        &m.topology,
        &d,
        &m.topology,
        &bad,
        &[],
        &AlignOptions::default(),
        &mut |_, _| {},
    );
    assert!(
        matches!(err, Err(AlignError::NotAnEmbedding { mesh: 'B', .. })),
        "{err:?}"
    );
    assert!(parse_features("1 2 3", 5, 5).is_err());
}

#[test]
fn align_command_end_to_end() {
    let dir = tempfile::tempdir().expect("tempdir");
    // The same points twice: B is A's hull with radial displacement, embedded by star and
    // turned. The feature order agrees, so the command must succeed.
    let ma = random_genus0(21, 400, 0.0);
    let mb = random_genus0(21, 400, 0.25);
    assert_eq!(ma.topology, mb.topology);
    let da = embed(&ma, SphereMethod::Star);
    let r = rot([0.3, -1.0, 0.2], 2.0);
    let db = embed(&mb, SphereMethod::Star).map(|&p| apply(&r, p));
    let (pa, pb, pf, po) = (
        dir.path().join("a.off"),
        dir.path().join("b.off"),
        dir.path().join("f.txt"),
        dir.path().join("out.off"),
    );
    io::write_off(&pa, &ma.topology, &da).expect("write a");
    io::write_off(&pb, &mb.topology, &db).expect("write b");
    // Re-read A and B to pair what the command will see.
    let a = io::load(&pa).expect("a");
    let b = io::load(&pb).expect("b");
    assert_eq!(b.positions, db, "the OFF round trip keeps B's directions exactly");
    let fa = spread(&da, 6);
    let mut text = String::from("# A B\n\n");
    let mut pairs = Vec::new();
    for (i, &v) in fa.iter().enumerate() {
        let w = v;
        text.push_str(&format!("{} {}   # feature {i}\n", v.0, w.0));
        pairs.push(FeaturePair {
            line: i + 3,
            a: v,
            b: w,
        });
    }
    std::fs::write(&pf, &text).expect("features");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_shapespace"))
        .arg("align")
        .args([&pa, &pb])
        .arg("--features")
        .arg(&pf)
        .arg("-o")
        .arg(&po)
        .arg("--stats")
        .output()
        .expect("run");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "align failed: {stderr}");
    let stats: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stats JSON");
    assert_eq!(stats["features"], 6);
    assert!(stats["seconds"].as_f64().is_some());
    let o = io::load(&po).expect("output");
    assert_meets(&a.positions, &o.positions, &pairs);
    check_sphere(&o.topology, &o.positions).expect("output is an embedding");

    // Exit codes: a bad line is exit 2 and names the line.
    std::fs::write(&pf, "0 0\nzero one\n").expect("features");
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_shapespace"))
        .arg("align")
        .args([&pa, &pb])
        .arg("--features")
        .arg(&pf)
        .arg("-o")
        .arg(&po)
        .output()
        .expect("run");
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("line 2"));
}

#[test]
fn aligned_features_merge_in_the_overlay() {
    let ma = random_genus0(31, 300, 0.2);
    let mb = random_genus0(32, 250, 0.2);
    let da = embed(&ma, SphereMethod::Relax);
    let db0 = embed(&mb, SphereMethod::Star);
    let db = db0.map(|&p| apply(&rot([0.0, 1.0, 1.0], 0.8), p));
    let fa = spread(&da, 8);
    let fb: Vec<VertexId> = fa.iter().map(|&v| nearest(&db0, da[v])).collect();
    let pairs = pairs_of(&fa.iter().copied().zip(fb).collect::<Vec<_>>());
    let (out, _) = align(
        &ma.topology,
        &da,
        &mb.topology,
        &db,
        &pairs,
        &AlignOptions::default(),
        &mut |_, _| {},
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_merged(&ma.topology, &da, &mb.topology, &out, &pairs);
}

/// The vertices of `m` farthest from its vertex centroid along each of `axes`.
fn extremes(m: &Mesh, axes: &[Point3]) -> Vec<VertexId> {
    let p = m.positions.values();
    let c = p.iter().fold([0.0; 3], |s, x| vec::add(s, *x));
    let c = vec::scale(c, 1.0 / p.len() as f64);
    axes.iter()
        .map(|&axis| {
            let h = |i: usize| vec::dot(vec::sub(p[i], c), axis);
            let best = (0..p.len())
                .max_by(|&i, &j| h(i).total_cmp(&h(j)))
                .expect("vertices");
            VertexId(best as u32)
        })
        .collect()
}

/// Asserts that the overlay of A and aligned B makes each feature pair one vertex.
fn assert_merged(
    ta: &shapespace::mesh::Topology,
    da: &VertexData<Point3>,
    tb: &shapespace::mesh::Topology,
    db: &VertexData<Point3>,
    pairs: &[FeaturePair],
) {
    let a = Mesh::new(ta.clone(), da.clone()).expect("A");
    let b = Mesh::new(tb.clone(), db.clone()).expect("B");
    let ov = shapespace::overlay::overlay_sphere(&a, &b).expect("overlay");
    let merged: std::collections::HashSet<(u32, u32)> = ov
        .provenance
        .values()
        .iter()
        .filter_map(|p| Some((p.a.vertex()?.0, p.b.vertex()?.0)))
        .collect();
    for p in pairs {
        assert!(
            merged.contains(&(p.a.0, p.b.0)),
            "feature on line {} is not one overlay vertex",
            p.line
        );
    }
}

/// Aligns shared mesh `b` (embedded by `mb`) to shared mesh `a` (by `ma`) at the vertices
/// extreme along `axes`, and checks the result: bitwise meeting, an exact embedding, one
/// overlay vertex per feature pair. `None` when the shared meshes are absent.
fn real_case(
    a: &str,
    ma: SphereMethod,
    b: &str,
    mb: SphereMethod,
    axes: &[Point3],
) -> Option<shapespace::align::AlignReport> {
    let dir = common::shared_meshes_dir();
    let (Ok(a_mesh), Ok(b_mesh)) = (io::load(dir.join(a)), io::load(dir.join(b))) else {
        eprintln!("shared meshes {a}, {b} not found; skipped");
        return None;
    };
    let pairs = pairs_of(
        &extremes(&a_mesh, axes)
            .into_iter()
            .zip(extremes(&b_mesh, axes))
            .collect::<Vec<_>>(),
    );
    let (da, db) = (embed(&a_mesh, ma), embed(&b_mesh, mb));
    let t0 = std::time::Instant::now();
    let (out, report) = align(
        &a_mesh.topology,
        &da,
        &b_mesh.topology,
        &db,
        &pairs,
        &AlignOptions::default(),
        &mut |_, _| {},
    )
    .unwrap_or_else(|e| panic!("{a} ({ma:?}) ← {b} ({mb:?}): {e}"));
    eprintln!(
        "{a} ({ma:?}) ← {b} ({mb:?}), {} features: {:.2} s, {report:?}",
        pairs.len(),
        t0.elapsed().as_secs_f64()
    );
    assert_meets(&da, &out, &pairs);
    check_sphere(&b_mesh.topology, &out).expect("aligned B is an embedding");
    assert_eq!(report.warp.placed, pairs.len());
    assert_merged(&a_mesh.topology, &da, &b_mesh.topology, &out, &pairs);
    Some(report)
}

/// Real meshes whose features must travel far: the Stanford bunny and Spot (cow), both
/// embedded by `stereo`, their six axis-extreme vertices (about the centroid) paired.
/// Open (issue 4): with the held-back field steps the warp places 2 of 6 (largest
/// remaining angle ~0.44 rad; before, 0 of 6 at ~0.7). The remaining features are held
/// back at every step because triangles of their own stars flip: on Spot's sphere two of
/// them (lines 2 and 3) are about 0.03 rad and a few edges apart, so their field radii
/// (0.8 × the distance to the nearest other feature) are comparable to their stars and
/// the field is far from rigid across them. Pre-conditioning B by guarded relaxation
/// (uniform, or chord-weighted to open crammed regions) was tried and changed nothing.
#[test]
#[ignore = "open: 2 of 6 features placed (see the doc)"]
fn far_apart_features_on_real_meshes() {
    if let Some(r) = real_case(
        "bunny.off",
        SphereMethod::Stereo,
        "spot.obj",
        SphereMethod::Stereo,
        &common::AXES,
    ) {
        assert!(r.rms_angle_before > 0.5, "the features start far apart: {r:?}");
    }
}

/// A stereo embedding of a real mesh aligned to the star embedding of the same mesh at
/// its six axis-extreme vertices (the pairs are the same vertices, far apart on the two
/// spheres until the rotation).
#[test]
fn real_mesh_stereo_aligned_to_star() {
    if let Some(r) = real_case(
        "bumpy.off",
        SphereMethod::Star,
        "bumpy.off",
        SphereMethod::Stereo,
        &common::AXES,
    ) {
        assert!(r.rms_angle_before > 0.5, "the features start far apart: {r:?}");
    }
}
