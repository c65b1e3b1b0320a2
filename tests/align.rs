//! Feature alignment (issue 4, item 4): features meet bitwise and the result is still an
//! exact sphere embedding; typed errors for order mismatches, flipped feature triangles,
//! bad feature files and a warp that cannot finish; the `align` command end to end.

mod common;

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use shapespace::align::hull::convex_hull;
use shapespace::align::rotation::{apply, Rotation};
use shapespace::align::{
    align, align_refining, parse_features, AlignError, AlignOptions, FeaturePair, Guide, Refined, Split,
    WarpOptions,
};
use shapespace::embed::{check_sphere, SphereEmbedding};
use shapespace::kernel::{vec, Point3};
use shapespace::mesh::{io, Facing, Mesh, VertexData, VertexId};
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
        .embedding
        .into_mesh()
        .positions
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
        // With the layout (the default) and with the warp alone.
        for (layout, method) in [(Some(Default::default()), Method::Layout), (None, Method::Warp)] {
            let opts = AlignOptions {
                layout,
                ..AlignOptions::default()
            };
            let (out, report) = align(
                &ma.topology,
                &da,
                &mb.topology,
                &db,
                &pairs,
                &opts,
                &mut |_, _| {},
            )
            .unwrap_or_else(|e| panic!("seed {seed}, {method:?}: {e}"));
            assert_meets(&da, &out, &pairs);
            check_sphere(&mb.topology, &out).expect("aligned B is an embedding");
            assert!(report.rms_angle_rotated < report.rms_angle_before, "{report:?}");
            assert_eq!(report.placed, pairs.len());
            assert_eq!(report.method, method, "{report:?}");
            if method == Method::Warp {
                assert_eq!(report.warp.map(|w| w.placed), Some(pairs.len()));
            }
        }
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
    // A clockwise triple is what a mirrored (inward) mesh gives: the message says so.
    assert!(err.to_string().contains("shapespace orient"), "{err}");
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
        // The warp's bound is under test, not the layout.
        layout: None,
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
            layout,
        }) => {
            assert_eq!(layout, None, "the layout was not tried");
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
                mesh: shapespace::mesh::Input::B,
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
            mesh: shapespace::mesh::Input::A,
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
        matches!(
            err,
            Err(AlignError::NotAnEmbedding {
                mesh: shapespace::mesh::Input::B,
                ..
            })
        ),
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
    assert_eq!(stats["placed"], 6);
    assert!(stats["seconds"].as_f64().is_some());
    assert_eq!(stats["method"], "layout", "{stats}");
    assert!(
        stats["layout"]["paths"].as_u64().is_some_and(|p| p >= 12),
        "{stats}"
    );
    assert!(stats["warp"].is_null() && stats["layout_failure"].is_null());
    assert!(stats.get("splits").is_none(), "no refinement asked for: {stats}");
    let o = io::load(&po).expect("output");
    assert_meets(&a.positions, &o.positions, &pairs);
    check_sphere(&o.topology, &o.positions).expect("output is an embedding");

    // The warp alone.
    let out = std::process::Command::new(env!("CARGO_BIN_EXE_shapespace"))
        .arg("align")
        .args([&pa, &pb])
        .arg("--features")
        .arg(&pf)
        .arg("-o")
        .arg(&po)
        .args(["--stats", "--no-layout"])
        .output()
        .expect("run");
    assert!(
        out.status.success(),
        "align --no-layout failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let stats: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stats JSON");
    assert_eq!(stats["method"], "warp", "{stats}");
    assert!(stats["layout"].is_null() && stats["layout_failure"].is_null());
    assert_eq!(stats["warp"]["placed"], 6);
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
    assert_eq!(report.placed, pairs.len());
    assert_merged(&a_mesh.topology, &da, &b_mesh.topology, &out, &pairs);
    Some(report)
}

/// Real meshes whose features must travel far: the Stanford bunny and Spot (cow), both
/// embedded by `stereo`, their six axis-extreme vertices (about the centroid) paired.
/// The warp alone places only 2 of 6 here (on Spot's sphere two features are about
/// 0.03 rad and a few edges apart, so its local steps flip their own stars; the
/// bunny's features all lie in one hemisphere of its sphere). The patch layout places
/// all six, with auxiliary corners covering the empty hemisphere.
#[test]
fn far_apart_features_on_real_meshes() {
    if let Some(r) = real_case(
        "bunny.off",
        SphereMethod::Stereo,
        "spot.obj",
        SphereMethod::Stereo,
        &common::AXES,
    ) {
        assert!(r.rms_angle_before > 0.5, "the features start far apart: {r:?}");
        assert_eq!(r.method, Method::Layout, "{r:?}");
        assert!(r.layout.is_some_and(|l| l.auxiliary_corners > 0), "{r:?}");
    }
}

/// More pairs of different real meshes (all genus 0, `stereo` on both sides, six
/// axis-extreme vertices paired) that the layout aligns.
#[test]
fn other_real_pairs_align_by_layout() {
    for (a, b) in [
        ("spot.obj", "bunny.off"),
        ("cheburashka.off", "spot.obj"),
        ("decimated-max.obj", "bunny.off"),
        ("bumpy.off", "spot.obj"),
    ] {
        if let Some(r) = real_case(a, SphereMethod::Stereo, b, SphereMethod::Stereo, &common::AXES) {
            assert_eq!(r.method, Method::Layout, "{a} ← {b}: {r:?}");
        }
    }
}

/// Pairs whose six axis-extreme features must travel far and in different directions
/// (the cow is long along x, the others along z, so its extremes pair nose with flank):
/// paths traced in B's own geometry, or under the least-squares linear map, wind around
/// each other and the layout found none. Under the interpolating guide, which puts each
/// feature on its target (the first four), or under B's directions moved part of the way
/// toward it (the last two), it lays all six out.
#[test]
fn features_travelling_far_align_under_the_interpolating_guide() {
    for (a, b, method, partial) in [
        ("cow.off", "spot.obj", SphereMethod::Relax, false),
        ("bunny.off", "cow.off", SphereMethod::Relax, false),
        ("decimated-max.obj", "bunny.off", SphereMethod::Relax, false),
        ("cow.off", "bumpy.off", SphereMethod::Stereo, false),
        ("cheburashka.off", "bumpy.off", SphereMethod::Relax, true),
        ("bunny.off", "cheburashka.off", SphereMethod::Stereo, true),
    ] {
        if let Some(r) = real_case(a, method, b, method, &common::AXES) {
            assert!(
                r.rms_angle_rotated > 0.3,
                "{a} ← {b}: the features start far apart: {r:?}"
            );
            assert_eq!(r.method, Method::Layout, "{a} ← {b}: {r:?}");
            let guide = r.layout.map(|l| l.guide);
            if partial {
                assert!(
                    matches!(guide, Some(Guide::TowardInterpolant { .. })),
                    "{a} ← {b}: {guide:?}"
                );
            } else {
                assert_eq!(guide, Some(Guide::Interpolant), "{a} ← {b}");
            }
        }
    }
}

/// The shared horse faces inward (negative signed volume), so its sphere embedding is the
/// mirror image of an outward mesh's and its features come in the opposite order: an
/// order mismatch whose message names `shapespace orient`. Turned outward by its exact
/// volume sign, it aligns with the bunny by the layout (both `relax`, the six
/// axis-extreme vertices paired), and the pairs merge in the overlay. Under `stereo` it
/// needs B refined at a crowded feature first.
#[test]
fn an_inward_mesh_aligns_once_it_is_turned_outward() {
    let dir = common::shared_meshes_dir();
    let (Ok(horse), Ok(bunny)) = (io::load(dir.join("horse.obj")), io::load(dir.join("bunny.off"))) else {
        eprintln!("shared meshes horse.obj, bunny.off not found; skipped");
        return;
    };
    assert_eq!(horse.facings(), Ok(vec![Facing::Inward]));
    let outward = Mesh::new(horse.topology.reversed(), horse.positions.clone()).expect("same vertices");
    assert_eq!(outward.facings(), Ok(vec![Facing::Outward]));
    let pairs = pairs_of(
        &extremes(&horse, &common::AXES)
            .into_iter()
            .zip(extremes(&bunny, &common::AXES))
            .collect::<Vec<_>>(),
    );
    let db = embed(&bunny, SphereMethod::Relax);
    let run = |a: &Mesh| {
        let da = embed(a, SphereMethod::Relax);
        let result = align(
            &a.topology,
            &da,
            &bunny.topology,
            &db,
            &pairs,
            &AlignOptions::default(),
            &mut |_, _| {},
        );
        (da, result)
    };
    let (_, as_given) = run(&horse);
    let err = as_given.expect_err("a mirrored configuration");
    assert!(matches!(err, AlignError::OrderMismatch { .. }), "{err}");
    assert!(err.to_string().contains("shapespace orient"), "{err}");
    let (da, turned) = run(&outward);
    let (out, report) = turned.unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(report.method, Method::Layout, "{report:?}");
    assert_eq!(report.placed, pairs.len());
    assert_meets(&da, &out, &pairs);
    check_sphere(&bunny.topology, &out).expect("aligned B is an embedding");
    assert_merged(&outward.topology, &da, &bunny.topology, &out, &pairs);

    // Under `stereo` a bunny feature has fewer edges than the layout needs: refining B
    // there (split edges of its link) lets the layout align them.
    let (da, db) = (
        embed(&outward, SphereMethod::Stereo),
        embed(&bunny, SphereMethod::Stereo),
    );
    let short = AlignOptions {
        warp: WarpOptions {
            max_iterations: 5,
            ..WarpOptions::default()
        },
        ..AlignOptions::default()
    };
    let plain = align(
        &outward.topology,
        &da,
        &bunny.topology,
        &db,
        &pairs,
        &short,
        &mut |_, _| {},
    );
    assert!(
        matches!(
            plain,
            Err(AlignError::WarpDidNotConverge {
                layout: Some(LayoutFailure::CrowdedFeature { .. }),
                ..
            })
        ),
        "{plain:?}"
    );
    let (refined, report) = align_refining(
        &SphereEmbedding::new(outward.topology.clone(), da.clone()).expect("an embedding"),
        &SphereEmbedding::new(bunny.topology.clone(), db.clone()).expect("an embedding"),
        &pairs,
        &short,
        &mut |_, _| {},
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(report.method, Method::Layout, "{report:?}");
    assert!(!refined.splits.is_empty());
    assert_refined(&outward, &da, &bunny, &refined, &pairs);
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

// ---- the patch layout -----------------------------------------------------------------

use shapespace::align::layout::{self, Corners, LayoutFailure, Patch, Path};
use shapespace::align::warp::Target;
use shapespace::align::Method;
use shapespace::mesh::Topology;

/// The vertices at most `r` edges from `v`.
fn within(t: &Topology, v: VertexId, r: usize) -> Vec<VertexId> {
    let mut seen = vec![v];
    let mut ring = vec![v];
    for _ in 0..r {
        let mut next = Vec::new();
        for &u in &ring {
            for w in t.neighbors(u) {
                if !seen.contains(&w) {
                    seen.push(w);
                    next.push(w);
                }
            }
        }
        ring = next;
    }
    seen
}

/// Checks a traced layout independently of how it was made: one path of B's edges per
/// edge of T between the right vertices; interior vertices distinct over all paths and
/// never corners; around every corner the paths leave in T's cyclic order; the patches
/// partition B's faces into disks, each bounded by exactly the vertices of its three
/// paths.
fn assert_layout_structure(t: &Topology, c: &Corners, paths: &[Path], patches: &[Patch]) {
    let g = &c.graph;
    assert_eq!(paths.len(), g.edges.len(), "one path per edge of T");
    let corner_of: std::collections::HashMap<VertexId, u32> = c
        .targets
        .iter()
        .enumerate()
        .map(|(i, x)| (x.vertex, i as u32))
        .collect();
    let mut used = std::collections::HashSet::new();
    for (p, e) in paths.iter().zip(&g.edges) {
        let mut ends = p.ends;
        ends.sort_unstable();
        assert_eq!(ends, *e);
        let v = &p.vertices;
        assert_eq!(v[0], c.targets[p.ends[0] as usize].vertex);
        assert_eq!(v[v.len() - 1], c.targets[p.ends[1] as usize].vertex);
        for w in v.windows(2) {
            assert!(
                t.find_halfedge(w[0], w[1]).is_some(),
                "path step {w:?} is no edge"
            );
        }
        for &x in &v[1..v.len() - 1] {
            assert!(!corner_of.contains_key(&x), "path through corner {x:?}");
            assert!(used.insert(x), "vertex {x:?} on two paths");
        }
    }
    // Cyclic order at every corner: the exits, in T's rotation, go counterclockwise
    // around B's vertex.
    for (f, rot) in g.rotation.iter().enumerate() {
        let vf = c.targets[f].vertex;
        let ring: Vec<VertexId> = t.neighbors(vf).collect();
        let pos: Vec<usize> = rot
            .iter()
            .map(|&h| {
                let p = &paths[g.edge(f as u32, h).expect("edge")];
                let exit = if p.ends[0] == f as u32 {
                    p.vertices[1]
                } else {
                    p.vertices[p.vertices.len() - 2]
                };
                ring.iter()
                    .position(|&w| w == exit)
                    .expect("exit next to its corner")
            })
            .collect();
        let start = (0..pos.len()).min_by_key(|&i| pos[i]).expect("paths");
        let turned: Vec<usize> = (0..pos.len()).map(|i| pos[(start + i) % pos.len()]).collect();
        assert!(
            turned.windows(2).all(|w| w[0] < w[1]),
            "corner {f}: exits at ring positions {pos:?} not in T's order"
        );
    }
    assert_eq!(patches.len(), g.faces.len());
    let mut owner = vec![usize::MAX; t.face_count()];
    for (i, patch) in patches.iter().enumerate() {
        for &f in &patch.faces {
            assert_eq!(owner[f.index()], usize::MAX, "face {f:?} in two patches");
            owner[f.index()] = i;
        }
        let sub = t.submesh(&patch.faces).expect("patch is manifold");
        assert!(sub.topology.is_disk(), "patch {i} is not a disk");
        let boundary: std::collections::BTreeSet<VertexId> = sub
            .topology
            .vertices()
            .filter(|&w| sub.topology.is_boundary_vertex(w))
            .map(|w| sub.vertices.to_old(w).expect("old"))
            .collect();
        let [a, b, cc] = patch.corners;
        let sides: std::collections::BTreeSet<VertexId> = [(a, b), (b, cc), (cc, a)]
            .iter()
            .flat_map(|&(x, y)| paths[g.edge(x, y).expect("side")].vertices.clone())
            .collect();
        assert_eq!(boundary, sides, "patch {i} is not bounded by its three paths");
    }
    assert!(owner.iter().all(|&o| o != usize::MAX), "a face in no patch");
}

/// Random genus-0 meshes, random feature sets (4 to 10 vertices of A, each paired with
/// B's vertex nearest in direction, before B is turned): the plan satisfies
/// [`assert_layout_structure`], the result is an exact embedding with the features
/// bitwise on target, and `align` uses it. The correspondences are natural and the
/// features have room (see below), so the layout must succeed on every seed here (on 60
/// seeds it failed once, on seed 57, with no path found).
#[test]
fn layout_on_random_meshes_and_features() {
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    let mut auxiliary = 0;
    for seed in 0..12u64 {
        let ma = random_genus0(400 + seed, 300 + 40 * seed as usize, 0.2);
        let mb = random_genus0(500 + seed, 250 + 30 * seed as usize, 0.3);
        let da = embed(
            &ma,
            if seed % 2 == 0 {
                SphereMethod::Relax
            } else {
                SphereMethod::Star
            },
        );
        let db0 = embed(&mb, SphereMethod::Star);
        let r = rot([0.3, -0.2 + seed as f64, 1.0], 0.2 * seed as f64);
        let db = db0.map(|&p| apply(&r, p));
        let k = rng.random_range(4..=10usize);
        // Random vertices of A whose partners in B are at least 3 edges apart and have
        // at least 5 edges: the layout does not refine B, so it needs room between
        // features and at a feature for its paths.
        let mut pairs: Vec<(VertexId, VertexId)> = Vec::new();
        let mut near = vec![false; mb.topology.vertex_count()];
        while pairs.len() < k {
            let v = VertexId(rng.random_range(0..ma.topology.vertex_count() as u32));
            let w = nearest(&db0, da[v]);
            if !pairs.iter().any(|p| p.0 == v) && !near[w.index()] && mb.topology.degree(w) >= 5 {
                pairs.push((v, w));
                for x in within(&mb.topology, w, 2) {
                    near[x.index()] = true;
                }
            }
        }
        let pairs = pairs_of(&pairs);
        let targets = Target::from_pairs(&pairs, &da);
        let plan = layout::plan(&mb.topology, &db, &targets)
            .unwrap_or_else(|e| panic!("seed {seed}, {k} features: {e}"));
        auxiliary += plan.corners.targets.len() - k;
        assert_eq!(&plan.corners.targets[..k], &targets[..], "features come first");
        assert_layout_structure(&mb.topology, &plan.corners, &plan.paths, &plan.patches);
        check_sphere(&mb.topology, &plan.directions).expect("the plan is an embedding");
        let (out, report) = align(
            &ma.topology,
            &da,
            &mb.topology,
            &db,
            &pairs,
            &AlignOptions {
                rotate: false,
                check_order: false,
                ..AlignOptions::default()
            },
            &mut |_, _| {},
        )
        .unwrap_or_else(|e| panic!("seed {seed}: {e}"));
        assert_eq!(report.method, Method::Layout, "seed {seed}: {report:?}");
        let lr = report.layout.expect("layout report");
        assert_eq!(lr.patches, plan.patches.len());
        assert_eq!(3 * lr.patches, 2 * lr.paths, "T is a closed triangulation");
        check_sphere(&mb.topology, &out).expect("aligned B is an embedding");
        assert_meets(&da, &out, &pairs);
    }
    eprintln!("auxiliary corners over all seeds: {auxiliary}");
}

/// When the layout cannot apply, `align` says why and runs the warp from the rotated
/// state. Three reasons, each certain by construction: three features (no triangulation
/// of the sphere); a feature of B with three edges where T (an octahedron, whose
/// flips would all need a triangle through two antipodal corners) needs four; and two
/// features joined by an edge of B whose targets T does not join (no flip can join them:
/// every triangle through both would be degenerate).
/// A: the octahedron. B: the octahedron with a vertex (6) added in face (+x, +y, +z),
/// which has three edges; it is paired with +x, which has four neighbours in T, and B's
/// own +x is left free. The pairs.
fn crowded_feature() -> (Mesh, Mesh, Vec<FeaturePair>) {
    let a = common::octahedron();
    let mut pts: Vec<Point3> = common::AXES.to_vec();
    pts.push([1.0, 1.0, 1.0]);
    let mut faces: Vec<[u32; 3]> = common::OCTAHEDRON_FACES
        .iter()
        .copied()
        .filter(|f| *f != [0, 2, 4])
        .collect();
    faces.extend([[0, 2, 6], [2, 4, 6], [4, 0, 6]]);
    let b = Mesh::from_triangles(pts, &faces).expect("B");
    check_sphere(&b.topology, &b.positions).expect("B is an embedding");
    let pairs = pairs_of(&[0u32, 1, 2, 3, 4, 5].map(|i| (VertexId(i), VertexId(if i == 0 { 6 } else { i }))));
    (a, b, pairs)
}

/// Checks a refined alignment: a valid, finer B whose old vertices and faces' shape are
/// kept, an exact embedding with the features bitwise on A's, merged in the overlay.
fn assert_refined(a: &Mesh, da: &VertexData<Point3>, b: &Mesh, refined: &Refined, pairs: &[FeaturePair]) {
    let t = refined.embedding.topology();
    let directions = refined.embedding.directions();
    assert_eq!(t.validate(), Ok(()));
    assert_eq!(t.vertex_count(), b.topology.vertex_count() + refined.splits.len());
    assert_eq!(t.face_count(), b.topology.face_count() + 2 * refined.splits.len());
    for (k, s) in refined.splits.iter().enumerate() {
        assert_eq!(s.vertex.index(), b.topology.vertex_count() + k);
        assert!(s.ends.iter().all(|e| t.neighbors(s.vertex).any(|x| x == *e)));
    }
    check_sphere(t, directions).expect("refined B is an embedding");
    assert_meets(da, directions, pairs);
    assert_merged(&a.topology, da, t, directions, pairs);
}

/// `align --refine B_MESH --refined-mesh OUT_MESH`: B's embedding and its 3-D mesh come
/// back with the same splits; a 3-D mesh with other faces is refused (exit 2, no files).
#[test]
fn align_command_refines_b_when_asked() {
    let (a, b, pairs) = crowded_feature();
    let dir = tempfile::tempdir().expect("tempdir");
    let path = |name: &str| dir.path().join(name);
    io::write_off(path("a.off"), &a.topology, &a.positions).expect("write a");
    io::write_off(path("b.off"), &b.topology, &b.positions).expect("write b");
    // B's 3-D shape: its directions stretched, so midpoints there differ from the sphere's.
    let shape = b.positions.map(|p| [3.0 * p[0], p[1], 0.5 * p[2]]);
    io::write_off(path("b-mesh.off"), &b.topology, &shape).expect("write b mesh");
    let text: String = pairs.iter().map(|p| format!("{} {}\n", p.a.0, p.b.0)).collect();
    std::fs::write(path("f.txt"), text).expect("features");
    let run = |mesh: &str| {
        std::process::Command::new(env!("CARGO_BIN_EXE_shapespace"))
            .arg("align")
            .args([path("a.off"), path("b.off")])
            .arg("--features")
            .arg(path("f.txt"))
            .arg("-o")
            .arg(path("out.off"))
            .arg("--refine")
            .arg(path(mesh))
            .arg("--refined-mesh")
            .arg(path("out-mesh.off"))
            .args(["--stats", "--no-rotation"])
            .output()
            .expect("run")
    };
    let out = run("b-mesh.off");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stats: serde_json::Value = serde_json::from_slice(&out.stdout).expect("stats JSON");
    assert_eq!(
        (stats["splits"].as_u64(), stats["placed"].as_u64()),
        (Some(1), Some(6))
    );
    let (emb, mesh) = (
        io::load(path("out.off")).expect("out"),
        io::load(path("out-mesh.off")).expect("mesh"),
    );
    assert_eq!(emb.topology, mesh.topology);
    assert_eq!(emb.topology.vertex_count(), 8);
    check_sphere(&emb.topology, &emb.positions).expect("an embedding");
    assert_meets(&a.positions, &emb.positions, &pairs);
    // Old vertices keep their 3-D positions; the new one is the midpoint of an edge of B
    // that the refined mesh no longer has.
    assert_eq!(&mesh.positions.values()[..7], shape.values());
    let new = VertexId(7);
    let split = b.topology.edges().map(|e| e.halfedge()).find(|&h| {
        let (p, q) = (b.topology.origin(h), b.topology.target(h));
        vec::lerp(shape[p], shape[q], 0.5) == mesh.positions[new]
    });
    let h = split.expect("the new vertex is the midpoint of an edge of B");
    let (p, q) = (b.topology.origin(h), b.topology.target(h));
    assert!(!mesh.topology.neighbors(p).any(|x| x == q));
    // A 3-D mesh with other faces than B's embedding is refused.
    std::fs::remove_file(path("out.off")).expect("rm");
    std::fs::remove_file(path("out-mesh.off")).expect("rm");
    io::write_off(path("other.off"), &a.topology, &a.positions).expect("write other");
    let out = run("other.off");
    assert_eq!(out.status.code(), Some(2));
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{err}");
    assert!(err.contains("faces differ"), "{err}");
    assert!(!path("out.off").exists() && !path("out-mesh.off").exists());
}

/// Where the layout stops at a feature with too few edges, `align_refining` splits edges
/// of its link (one here: 3 edges, 4 paths) and tries again. This B is too small for
/// disjoint paths even then (the layout stops at a missing path instead, and the warp
/// places the features); `an_inward_mesh_aligns_once_it_is_turned_outward` has real
/// meshes that the layout aligns after a split.
#[test]
fn a_crowded_feature_is_refined() {
    let (a, b, pairs) = crowded_feature();
    let opts = AlignOptions {
        rotate: false,
        ..AlignOptions::default()
    };
    let (refined, report) = align_refining(
        &SphereEmbedding::new(a.topology.clone(), a.positions.clone()).expect("an embedding"),
        &SphereEmbedding::new(b.topology.clone(), b.positions.clone()).expect("an embedding"),
        &pairs,
        &opts,
        &mut |_, _| {},
    )
    .unwrap_or_else(|e| panic!("{e}"));
    assert!(
        !matches!(report.layout_failure, Some(LayoutFailure::CrowdedFeature { .. })),
        "{report:?}"
    );
    assert_eq!(report.placed, pairs.len());
    assert_eq!(refined.splits.len(), 1);
    assert_eq!(refined.embedding.topology().degree(VertexId(6)), 4);
    assert_refined(&a, &a.positions, &b, &refined, &pairs);
    // B's 3-D data follows the splits by midpoints.
    let mids = Split::midpoints(&b.positions, &refined.splits);
    let [p, q] = refined.splits[0].ends.map(|v| b.positions[v]);
    assert_eq!(mids[refined.splits[0].vertex], vec::lerp(p, q, 0.5));
    // Without the layout there is nothing to refine for: the same as `align`.
    let warp_only = AlignOptions {
        layout: None,
        ..opts.clone()
    };
    let r = align_refining(
        &SphereEmbedding::new(a.topology.clone(), a.positions.clone()).expect("an embedding"),
        &SphereEmbedding::new(b.topology.clone(), b.positions.clone()).expect("an embedding"),
        &pairs,
        &warp_only,
        &mut |_, _| {},
    );
    assert!(r.map_or(true, |(refined, _)| refined.splits.is_empty()));
}

#[test]
fn layout_falls_back_to_the_warp() {
    let quick = |check_order| AlignOptions {
        rotate: false,
        check_order,
        warp: WarpOptions {
            max_iterations: 60,
            ..WarpOptions::default()
        },
        ..AlignOptions::default()
    };
    // Whatever the warp makes of it: the layout's reason is reported.
    let fell_back = |result: Result<(VertexData<Point3>, shapespace::align::AlignReport), AlignError>,
                     want: LayoutFailure| match result {
        Ok((_, r)) => {
            assert_eq!(r.method, Method::Warp);
            assert_eq!(r.layout_failure, Some(want));
            assert!(r.warp.is_some() && r.layout.is_none());
        }
        Err(AlignError::WarpDidNotConverge { layout, .. }) => assert_eq!(layout, Some(want)),
        Err(e) => panic!("unexpected {e:?}"),
    };

    // Three features.
    let m = random_genus0(41, 300, 0.1);
    let d = embed(&m, SphereMethod::Star);
    let f = spread(&d, 3);
    let pairs = pairs_of(&f.iter().map(|&v| (v, v)).collect::<Vec<_>>());
    let (out, r) = align(
        &m.topology,
        &d,
        &m.topology,
        &d,
        &pairs,
        &quick(true),
        &mut |_, _| {},
    )
    .expect("3 features");
    assert_eq!(r.method, Method::Warp);
    assert_eq!(
        r.layout_failure,
        Some(LayoutFailure::TooFewFeatures { features: 3 })
    );
    assert_meets(&d, &out, &pairs);

    let (a, b, pairs) = crowded_feature();
    let targets = Target::from_pairs(&pairs, &a.positions);
    let crowded = LayoutFailure::CrowdedFeature {
        line: 1,
        vertex: 6,
        degree: 3,
        needed: 4,
    };
    assert_eq!(layout::plan(&b.topology, &b.positions, &targets), Err(crowded));
    fell_back(
        align(
            &a.topology,
            &a.positions,
            &b.topology,
            &b.positions,
            &pairs,
            &quick(false),
            &mut |_, _| {},
        ),
        crowded,
    );

    // A: six corners N, S (not antipodal), and four on the equator with N, S, (±1, 0, 0)
    // on one great circle, so T never joins N and S. B: a random mesh, N and S paired
    // with the ends of one of its edges, the others with vertices far from them.
    let a_pts: Vec<Point3> = vec![
        [0.0, 0.0, 1.0],
        [0.2, 0.0, -1.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, -1.0, 0.0],
    ];
    let a = Mesh::from_triangles(a_pts.clone(), &convex_hull(&a_pts).expect("hull")).expect("A");
    check_sphere(&a.topology, &a.positions).expect("A is an embedding");
    let b = random_genus0(43, 400, 0.0);
    let db = embed(&b, SphereMethod::Star);
    let (u, v) = b
        .topology
        .edges()
        .map(|e| (b.topology.origin(e.halfedge()), b.topology.target(e.halfedge())))
        .find(|&(u, v)| b.topology.degree(u) >= 5 && b.topology.degree(v) >= 5)
        .expect("an edge");
    // Four more far from u and v and each other: farthest-point picks.
    let mut chosen = vec![u, v];
    while chosen.len() < 6 {
        let far = (0..b.topology.vertex_count() as u32)
            .map(VertexId)
            .filter(|&w| b.topology.degree(w) >= 5)
            .max_by(|&x, &y| {
                let gap = |w: VertexId| {
                    chosen
                        .iter()
                        .map(|&c| vec::dot(vec::normalize(db[w]), vec::normalize(db[c])))
                        .fold(f64::NEG_INFINITY, f64::max)
                };
                gap(y).total_cmp(&gap(x))
            })
            .expect("vertices");
        chosen.push(far);
    }
    let pairs = pairs_of(
        &(0..6)
            .map(|i| (VertexId(i as u32), chosen[i]))
            .collect::<Vec<_>>(),
    );
    let targets = Target::from_pairs(&pairs, &a.positions);
    let forbidden = layout::plan(&b.topology, &db, &targets).expect_err("N and S are adjacent in B");
    assert!(
        matches!(forbidden, LayoutFailure::AdjacentNotInT { lines } if lines == [1, 2] || lines == [2, 1]),
        "{forbidden:?}"
    );
    fell_back(
        align(
            &a.topology,
            &a.positions,
            &b.topology,
            &db,
            &pairs,
            &quick(false),
            &mut |_, _| {},
        ),
        forbidden,
    );
}

// ---- moved from the unit tests of `align::layout` and `align::refine` (they use `gen`) --

/// B (a random mesh, directions as positions) with a vertex added inside the face whose
/// corners are nearest `near`: three edges, an exact embedding. Also the new vertex.
fn with_a_vertex_of_degree_three(seed: u64, near: Point3) -> (Mesh, VertexId) {
    let m = random_genus0(seed, 600, 0.0);
    let d = embed(&m, SphereMethod::Star);
    let unit = |v: u32| vec::normalize(d[VertexId(v)]);
    let mut triangles = m.topology.triangles();
    let centroid = |t: [u32; 3]| vec::normalize(vec::add(vec::add(unit(t[0]), unit(t[1])), unit(t[2])));
    let k = (0..triangles.len())
        .max_by(|&x, &y| {
            vec::dot(centroid(triangles[x]), near).total_cmp(&vec::dot(centroid(triangles[y]), near))
        })
        .expect("faces");
    let [p, q, r] = triangles[k];
    let c = d.len() as u32;
    let mut points = d.values().to_vec();
    points.push(centroid([p, q, r]));
    triangles[k] = [p, q, c];
    triangles.extend([[q, r, c], [r, p, c]]);
    let b = Mesh::from_triangles(points, &triangles).expect("B");
    check_sphere(&b.topology, &b.positions).expect("B is an embedding");
    assert_eq!(b.topology.degree(VertexId(c)), 3);
    (b, VertexId(c))
}

/// Pairs of A's `corners` with B's vertices: line 1 with `first`, the others with B's
/// vertex nearest in direction that has at least `degree` edges and is at least 3 edges
/// from the others.
fn pairs_near(b: &Mesh, first: VertexId, corners: &[Point3], degree: usize) -> Vec<FeaturePair> {
    let mut taken = within(&b.topology, first, 2);
    let mut list = vec![(VertexId(0), first)];
    for (i, &c) in corners.iter().enumerate().skip(1) {
        let c = vec::normalize(c);
        let w = (0..b.topology.vertex_count() as u32)
            .map(VertexId)
            .filter(|&w| !taken.contains(&w) && b.topology.degree(w) >= degree)
            .max_by(|&x, &y| {
                let at = |w: VertexId| vec::dot(vec::normalize(b.positions[w]), c);
                at(x).total_cmp(&at(y))
            })
            .expect("a vertex");
        taken.extend(within(&b.topology, w, 2));
        list.push((VertexId(i as u32), w));
    }
    pairs_of(&list)
}

/// The triangles of T containing corner 0.
fn degree_of_first(faces: &[[u32; 3]]) -> usize {
    faces.iter().flatten().filter(|&&v| v == 0).count()
}

/// The flips that bring a feature's degree in T down to its degree in B: on the
/// octahedron every flip would need a triangle through two antipodal corners, so no
/// degree can drop below 4 and a feature with three edges in B is crowded; with one pole
/// tilted, the feature's degree comes down to 3 and T is still an embedding.
#[test]
fn degrees_come_down_by_flips_where_the_targets_allow() {
    let octahedron: Vec<Point3> = common::AXES.to_vec();
    let (b, v) = with_a_vertex_of_degree_three(47, octahedron[0]);
    let plan_for = |q: &[Point3]| {
        let pairs = pairs_near(&b, v, q, 6);
        let targets = Target::from_pairs(&pairs, &VertexData::from_vec(q.to_vec()));
        layout::plan(&b.topology, &b.positions, &targets)
    };
    assert_eq!(
        plan_for(&octahedron),
        Err(LayoutFailure::CrowdedFeature {
            line: 1,
            vertex: v.0,
            degree: 3,
            needed: 4,
        })
    );
    // Tilt one pole: now corner 0 can lose an edge.
    let mut q = octahedron;
    q[4] = [0.3, 0.2, 1.0];
    let before = degree_of_first(&convex_hull(&q).expect("hull"));
    assert!(before >= 4);
    let plan = plan_for(&q).unwrap_or_else(|e| panic!("{e}"));
    let graph = &plan.corners.graph;
    assert_eq!(degree_of_first(&graph.faces), before - 1);
    assert_eq!(graph.rotation[0].len(), 3);
    let t = Topology::from_triangles(plan.corners.targets.len(), &graph.faces).expect("T");
    let corners = VertexData::from_vec(plan.corners.targets.iter().map(|x| x.direction).collect());
    check_sphere(&t, &corners).expect("T is still an embedding");
}

/// A bipyramid over a regular `k`-gon on the equator (exactly in z = 0): the poles
/// first, north then south, each with `k` neighbours, none of which a flip can remove
/// (the equator's corners are coplanar with the centre).
fn bipyramid(k: usize) -> Mesh {
    let mut p: Vec<Point3> = vec![[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]];
    p.extend((0..k).map(|i| {
        let (s, c) = (std::f64::consts::TAU * i as f64 / k as f64).sin_cos();
        [c, s, 0.0]
    }));
    let a = Mesh::from_triangles(p.clone(), &convex_hull(&p).expect("hull")).expect("A");
    check_sphere(&a.topology, &a.positions).expect("A is an embedding");
    a
}

/// Splitting edges of a crowded feature's link (through `align_refining`): two splits
/// where the feature has three edges and five paths to send out; each adds an edge at
/// the feature only (the new vertex joins the feature and both ends of its edge, which
/// no longer join each other), and B's data follows by midpoints. A feature needing
/// more splits than it has link edges is not refined.
#[test]
fn splitting_the_link_adds_edges_only_at_the_vertex() {
    let opts = AlignOptions {
        rotate: false,
        ..AlignOptions::default()
    };
    let a = bipyramid(5);
    let (b, v) = with_a_vertex_of_degree_three(48, a.positions[VertexId(0)]);
    let pairs = pairs_near(&b, v, a.positions.values(), 6);
    let sphere = |m: &Mesh| SphereEmbedding::new(m.topology.clone(), m.positions.clone()).expect("embedding");
    let (refined, report) = align_refining(&sphere(&a), &sphere(&b), &pairs, &opts, &mut |_, _| {})
        .unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(report.method, Method::Layout, "{report:?}");
    assert_eq!(refined.splits.len(), 2);
    assert_refined(&a, &a.positions, &b, &refined, &pairs);
    let t = refined.embedding.topology();
    assert_eq!(t.degree(v), 5);
    for s in &refined.splits {
        let nb: Vec<VertexId> = t.neighbors(s.vertex).collect();
        assert!(nb.contains(&v) && s.ends.iter().all(|e| nb.contains(e)));
        assert!(!t.neighbors(s.ends[0]).any(|x| x == s.ends[1]));
    }
    let mids = Split::midpoints(&b.positions, &refined.splits);
    let s = refined.splits[1];
    assert_eq!(
        mids[s.vertex],
        vec::lerp(b.positions[s.ends[0]], b.positions[s.ends[1]], 0.5)
    );
    // Seven paths from a feature with three edges: four splits, but there are only
    // three link edges. The layout's reason stays, from B as it was.
    let a = bipyramid(7);
    let (b, v) = with_a_vertex_of_degree_three(48, a.positions[VertexId(0)]);
    let pairs = pairs_near(&b, v, a.positions.values(), 6);
    let quick = AlignOptions {
        warp: WarpOptions {
            max_iterations: 60,
            ..WarpOptions::default()
        },
        ..opts
    };
    let crowded = LayoutFailure::CrowdedFeature {
        line: 1,
        vertex: v.0,
        degree: 3,
        needed: 7,
    };
    match align_refining(&sphere(&a), &sphere(&b), &pairs, &quick, &mut |_, _| {}) {
        Ok((refined, report)) => {
            assert!(refined.splits.is_empty());
            assert_eq!(report.layout_failure, Some(crowded));
        }
        Err(AlignError::WarpDidNotConverge { layout, .. }) => assert_eq!(layout, Some(crowded)),
        Err(e) => panic!("unexpected {e:?}"),
    }
}
