//! Sphere embeddings (issue 4, item 2): every method on every shared genus-0 mesh gives an
//! embedding by the exact check; wrong topologies are rejected naming χ; property tests on
//! random genus-0 meshes (convex hulls of random points, radially displaced).

mod common;

use proptest::prelude::*;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use shapespace::align::hull::convex_hull;
use shapespace::embed::{check_sphere, simultaneous_move_keeps_embedding};
use shapespace::kernel::Point3;
use shapespace::mesh::{io, Mesh, VertexData};
use shapespace::param::sphere::{
    embed_sphere, relax_sphere, RelaxOptions, SphereError, SphereMap, SphereMethod, SphereOptions,
};
use shapespace::param::ParamError;

const METHODS: [SphereMethod; 3] = [SphereMethod::Star, SphereMethod::Stereo, SphereMethod::Relax];

/// Meshes whose star method must succeed (star-shaped about their centroid).
const STAR_SHAPED: [&str; 2] = ["bumpy.off", "bumpy-cube.obj"];

fn name(p: &std::path::Path) -> String {
    p.file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

fn closed_genus0(mesh: &Mesh) -> bool {
    shapespace::param::TopologySummary::of(&mesh.topology).is_sphere()
}

fn fast_opts() -> SphereOptions {
    SphereOptions {
        relax: RelaxOptions {
            max_iterations: 60,
            ..RelaxOptions::default()
        },
        ..SphereOptions::default()
    }
}

/// Also: on every shared genus-0 mesh, `relax` (stereo, then the stretch-weighted guarded
/// relaxation) ends with a lower mean area distortion `mean |ln r_f|` than `stereo` alone.
/// (The plain mean of the ratio `r_f` is no distortion measure: its area-weighted mean is
/// 1 whatever the map.)
#[test]
fn every_method_on_every_shared_genus0_mesh_is_an_exact_embedding() {
    let mut seen = 0;
    for path in common::shared_meshes() {
        let mesh = io::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        if !closed_genus0(&mesh) {
            continue;
        }
        seen += 1;
        let file = name(&path);
        let mut stereo_area_log = None;
        for method in METHODS {
            let t = std::time::Instant::now();
            let result = embed_sphere(&mesh, method, &fast_opts(), &mut |_, _| {});
            match result {
                Ok(emb) => {
                    check_sphere(&mesh.topology, emb.embedding.directions())
                        .unwrap_or_else(|e| panic!("{file} {}: not an embedding: {e}", method.name()));
                    assert_eq!(emb.embedding.directions().len(), mesh.positions.len());
                    assert!(emb.distortion.area_summary.mean.is_finite());
                    let area_log = emb.distortion.area_log.mean;
                    match method {
                        SphereMethod::Stereo => stereo_area_log = Some(area_log),
                        SphereMethod::Relax => {
                            let stereo = stereo_area_log.expect("stereo ran first");
                            let report = emb.relax.expect("relax report");
                            assert!(
                                area_log < stereo && !report.reverted,
                                "{file}: relax mean |ln r| {area_log:.4} not below stereo's {stereo:.4} \
                                 ({report:?})"
                            );
                            eprintln!("{file:>18}  relax: mean |ln r| {stereo:.3} -> {area_log:.3}");
                        }
                        SphereMethod::Star | SphereMethod::Axis | SphereMethod::Simplify => {}
                    }
                    eprintln!(
                        "{file:>18} {:>6}: ok in {:.2?}, map {:?}, area {:.3?}, angle {:.3?}",
                        method.name(),
                        t.elapsed(),
                        short_map(&emb.map),
                        emb.distortion.area_summary,
                        emb.distortion.angle_summary
                    );
                    if method == SphereMethod::Star {
                        // The horse faces inward: its star embedding must be the mirrored one.
                        if let SphereMap::Central { mirrored, .. } = emb.map {
                            assert_eq!(mirrored, file == "horse.obj", "{file}");
                        } else {
                            panic!("{file}: star made {:?}", emb.map);
                        }
                    }
                }
                Err(SphereError::NotStarShaped { count, total, .. }) if method == SphereMethod::Star => {
                    assert!(
                        !STAR_SHAPED.contains(&file.as_str()),
                        "{file} is star-shaped but was rejected"
                    );
                    assert!(count > 0 && count <= total);
                    eprintln!(
                        "{file:>18}   star: not star-shaped ({count} of {total} faces at the LP point)"
                    );
                }
                Err(e) => panic!("{file} {}: {e}", method.name()),
            }
        }
    }
    if !common::shared_meshes().is_empty() {
        assert!(seen >= 10, "expected the shared genus-0 meshes, saw {seen}");
    }
}

fn short_map(m: &SphereMap) -> String {
    match m {
        SphereMap::Central {
            from_lp, mirrored, ..
        } => format!("central(lp={from_lp}, mirrored={mirrored})"),
        SphereMap::Stereographic { .. } => "stereographic".into(),
        SphereMap::Gnomonic {
            stereographic_defects,
            ..
        } => format!("gnomonic({stereographic_defects} stereo defects)"),
        SphereMap::Cylindrical { mirrored, .. } => format!("cylindrical(mirrored={mirrored})"),
        SphereMap::Simplified { report } => format!("simplified({report:?})"),
    }
}

#[test]
fn star_shaped_meshes_use_the_centroid() {
    for path in common::shared_meshes() {
        let file = name(&path);
        if !STAR_SHAPED.contains(&file.as_str()) {
            continue;
        }
        let mesh = io::load(&path).expect("load");
        let emb = embed_sphere(&mesh, SphereMethod::Star, &fast_opts(), &mut |_, _| {}).expect("star");
        assert!(
            matches!(
                emb.map,
                SphereMap::Central {
                    from_lp: false,
                    mirrored: false,
                    ..
                }
            ),
            "{file}"
        );
    }
}

#[test]
fn higher_genus_meshes_are_rejected_naming_the_euler_characteristic() {
    for (file, euler) in [("bob_tri.obj", 0i64), ("fertility.off", -6)] {
        let path = common::shared_meshes_dir().join(file);
        if !path.is_file() {
            eprintln!("skipped: {file} missing");
            continue;
        }
        let mesh = io::load(&path).expect("load");
        for method in METHODS {
            let err = embed_sphere(&mesh, method, &fast_opts(), &mut |_, _| {}).expect_err("must reject");
            match &err {
                SphereError::Param(ParamError::WrongTopology {
                    euler: e,
                    boundary_loops: 0,
                    components: 1,
                    ..
                }) => assert_eq!(*e, euler, "{file}"),
                other => panic!("{file}: unexpected {other:?}"),
            }
            let msg = err.to_string();
            assert!(msg.contains(&format!("Euler characteristic {euler}")), "{msg}");
            assert!(msg.contains("0 boundary loop"), "{msg}");
        }
    }
}

#[test]
fn open_meshes_are_rejected_naming_the_boundary_count() {
    let path = common::shared_meshes_dir().join("camelhead.off");
    if !path.is_file() {
        return;
    }
    let mesh = io::load(&path).expect("load");
    let err = embed_sphere(&mesh, SphereMethod::Stereo, &fast_opts(), &mut |_, _| {}).expect_err("open");
    assert!(
        matches!(
            err,
            SphereError::Param(ParamError::WrongTopology {
                euler: 1,
                boundary_loops: 1,
                ..
            })
        ),
        "{err:?}"
    );
}

#[test]
fn two_components_are_rejected() {
    // Two disjoint tetrahedra: χ = 4, two components.
    let mut pos: Vec<Point3> = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
    pos.extend(pos.clone().iter().map(|p| [p[0] + 5.0, p[1], p[2]]));
    let t = [[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]];
    let mut tris: Vec<[u32; 3]> = t.to_vec();
    tris.extend(t.iter().map(|f| f.map(|v| v + 4)));
    let mesh = Mesh::from_triangles(pos, &tris).expect("mesh");
    let err = embed_sphere(&mesh, SphereMethod::Star, &fast_opts(), &mut |_, _| {}).expect_err("two");
    assert!(
        matches!(
            err,
            SphereError::Param(ParamError::WrongTopology {
                euler: 4,
                components: 2,
                ..
            })
        ),
        "{err:?}"
    );
}

/// A closed genus-0 mesh: the convex hull of `n` random points on the unit sphere, each
/// then moved radially by a random factor in `[1 − amp, 1 + amp]`. Unused hull points
/// (none, for points in general position) are dropped.
fn random_genus0(seed: u64, n: usize, amp: f64) -> Mesh {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let pts: Vec<Point3> = (0..n)
        .map(|_| loop {
            let p: Point3 = [
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            ];
            let r2 = p[0] * p[0] + p[1] * p[1] + p[2] * p[2];
            if r2 > 1e-3 && r2 <= 1.0 {
                let r = r2.sqrt();
                break [p[0] / r, p[1] / r, p[2] / r];
            }
        })
        .collect();
    let tris = convex_hull(&pts).expect("hull");
    let mut used = vec![u32::MAX; n];
    let mut kept = Vec::new();
    let mut faces = Vec::with_capacity(tris.len());
    for t in &tris {
        faces.push(t.map(|v| {
            if used[v as usize] == u32::MAX {
                used[v as usize] = kept.len() as u32;
                let s = 1.0 + amp * rng.random_range(-1.0..1.0);
                let p = pts[v as usize];
                kept.push([p[0] * s, p[1] * s, p[2] * s]);
            }
            used[v as usize]
        }));
    }
    Mesh::from_triangles(kept, &faces).expect("hull is a closed manifold")
}

#[test]
fn hull_generator_makes_spheres() {
    for seed in 0..4 {
        let m = random_genus0(seed, 300, 0.0);
        assert!(closed_genus0(&m));
        assert_eq!(m.topology.face_count(), 2 * m.topology.vertex_count() - 4);
        // Undisplaced: convex, so star-shaped about the centroid.
        let e = embed_sphere(&m, SphereMethod::Star, &fast_opts(), &mut |_, _| {}).expect("convex");
        assert!(matches!(e.map, SphereMap::Central { from_lp: false, .. }));
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 24, .. ProptestConfig::default() })]

    /// stereo and relax always embed; star embeds or says not star-shaped, and when it
    /// embeds the result is exact-valid.
    #[test]
    fn random_genus0_meshes_embed(seed in any::<u64>(), n in 8usize..400, amp in 0.0f64..0.9) {
        let mesh = random_genus0(seed, n, amp);
        for method in METHODS {
            match embed_sphere(&mesh, method, &fast_opts(), &mut |_, _| {}) {
                Ok(e) => {
                    prop_assert!(check_sphere(&mesh.topology, e.embedding.directions()).is_ok());
                    // The relaxation never returns a larger mean area distortion than its start.
                    if let Some(r) = e.relax {
                        let (start, end) = (r.area_log_start.expect("geometry"), r.area_log_end.expect("geometry"));
                        prop_assert!(end <= start, "{start} -> {end}");
                    }
                }
                Err(SphereError::NotStarShaped { .. }) if method == SphereMethod::Star => {}
                Err(e) => prop_assert!(false, "{}: {e}", method.name()),
            }
        }
    }

    /// The move guard is sound: whenever it accepts a random global perturbation, the
    /// exact check agrees that the result is an embedding.
    #[test]
    fn accepted_simultaneous_moves_stay_embeddings(seed in any::<u64>(), eps in 1e-4f64..0.5) {
        let mesh = random_genus0(seed, 120, 0.0);
        let (dirs, _) = shapespace::param::sphere::stereo(&mesh.topology, None).expect("stereo");
        let mut rng = ChaCha8Rng::seed_from_u64(seed ^ 0x5eed);
        let moved: Vec<Point3> = dirs.values().iter().map(|d| {
            [d[0] + eps * rng.random_range(-1.0..1.0), d[1] + eps * rng.random_range(-1.0..1.0),
             d[2] + eps * rng.random_range(-1.0..1.0)]
        }).collect();
        if simultaneous_move_keeps_embedding(&mesh.topology, dirs.values(), &moved) {
            prop_assert!(check_sphere(&mesh.topology, &VertexData::from_vec(moved)).is_ok());
        }
    }
}

#[test]
fn relaxation_keeps_pinned_vertices_bitwise() {
    let mesh = random_genus0(7, 500, 0.3);
    let (mut dirs, _) = shapespace::param::sphere::stereo(&mesh.topology, None).expect("stereo");
    let before = dirs.clone();
    let pinned: Vec<bool> = (0..dirs.len()).map(|i| i % 7 == 0).collect();
    let r = relax_sphere(
        &mesh.topology,
        &mut dirs,
        &pinned,
        &RelaxOptions::default(),
        &mut |_, _| {},
    )
    .expect("relax");
    assert!(r.iterations > 0);
    check_sphere(&mesh.topology, &dirs).expect("embedding");
    for (i, p) in pinned.iter().enumerate() {
        if *p {
            assert_eq!(
                dirs.values()[i].map(f64::to_bits),
                before.values()[i].map(f64::to_bits)
            );
        }
    }
    assert_ne!(dirs, before, "the free vertices moved");
}
