//! Sphere embeddings by simplification and around an axis (issue 21, item 3): `simplify`
//! is an exact embedding on every shared genus-0 mesh and on random genus-0 meshes;
//! `axis` embeds surfaces of revolution whose profile rises monotonically (capsules) and
//! refuses an overhanging one naming exactly the faces that the closed form says face the
//! axis from outside.

mod common;

use proptest::prelude::*;
use shapespace::embed::check_sphere;
use shapespace::gen;
use shapespace::mesh::{io, Mesh};
use shapespace::param::sphere::{embed_sphere, SphereError, SphereMap, SphereMethod, SphereOptions};
use shapespace::param::TopologySummary;

fn name(p: &std::path::Path) -> String {
    p.file_name()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

#[test]
fn simplify_is_an_exact_embedding_on_every_shared_genus0_mesh() {
    let mut seen = 0;
    for path in common::shared_meshes() {
        let mesh = io::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        if !TopologySummary::of(&mesh.topology).is_sphere() {
            continue;
        }
        seen += 1;
        let file = name(&path);
        let t = std::time::Instant::now();
        let emb = embed_sphere(
            &mesh,
            SphereMethod::Simplify,
            &SphereOptions::default(),
            &mut |_, _| {},
        )
        .unwrap_or_else(|e| panic!("{file}: {e}"));
        let secs = t.elapsed().as_secs_f64();
        // Independent of the method's own final check: the exact check again.
        check_sphere(&mesh.topology, emb.embedding.directions()).unwrap_or_else(|e| panic!("{file}: {e}"));
        let SphereMap::Simplified { report } = emb.map else {
            panic!("{file}: map {:?}", emb.map);
        };
        assert_eq!(report.collapses, mesh.topology.vertex_count() - 4, "{file}");
        assert!(
            emb.embedding
                .directions()
                .values()
                .iter()
                .all(|d| (shapespace::kernel::vec::norm(*d) - 1.0).abs() < 1e-12),
            "{file}: unit directions"
        );
        eprintln!(
            "{file:>18} simplify: {secs:.2} s, {report:?}, mean |ln r| {:.3}, angle mean {:.3}",
            emb.distortion.area_log.mean, emb.distortion.angle_summary.mean
        );
    }
    if !common::shared_meshes().is_empty() {
        assert!(seen >= 10, "expected the 10 shared genus-0 meshes, saw {seen}");
    }
}

#[test]
fn simplify_rejects_other_topologies() {
    let path = common::shared_meshes_dir().join("fertility.off");
    if !path.is_file() {
        assert!(!common::oracles_required(), "fertility.off missing");
        return;
    }
    let mesh = io::load(&path).expect("load");
    let err = embed_sphere(
        &mesh,
        SphereMethod::Simplify,
        &SphereOptions::default(),
        &mut |_, _| {},
    )
    .expect_err("genus 4");
    assert!(err.to_string().contains("Euler characteristic -6"), "{err}");
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 32, .. ProptestConfig::default() })]

    /// Random Delaunay spheres (any vertex count down to the tetrahedron), optionally with
    /// the vertices scattered in space (the 3-D geometry only steers the collapses).
    #[test]
    fn simplify_embeds_random_spheres(n in 4usize..300, seed in any::<u64>(), scatter in any::<bool>()) {
        let mut mesh = gen::random_sphere(n, seed).expect("generator");
        if scatter {
            let mut x = seed | 1;
            for p in mesh.positions.values_mut() {
                for c in p.iter_mut() {
                    x ^= x << 13; x ^= x >> 7; x ^= x << 17;
                    *c *= 0.2 + (x % 1000) as f64 / 250.0;
                }
            }
        }
        let emb = embed_sphere(&mesh, SphereMethod::Simplify, &SphereOptions::default(), &mut |_, _| {});
        let emb = emb.map_err(|e| TestCaseError::fail(e.to_string()))?;
        prop_assert!(check_sphere(&mesh.topology, emb.embedding.directions()).is_ok());
    }
}

// ---- axis ----------------------------------------------------------------------------

/// A surface of revolution around the z axis: `profile` lists `(radius, height)` from the
/// bottom pole to the top pole (radius 0 at both ends), `sectors` vertices per ring.
/// Faces: the bottom fan, then two triangles per sector for each band between consecutive
/// rings (band `i` between rings `i` and `i + 1`, in order), then the top fan; outward.
fn revolution(profile: &[(f64, f64)], sectors: usize) -> Mesh {
    let rings = profile.len() - 2;
    let mut pos = vec![[0.0, 0.0, profile[0].1]];
    for &(r, z) in &profile[1..=rings] {
        for j in 0..sectors {
            let t = std::f64::consts::TAU * j as f64 / sectors as f64;
            pos.push([r * t.cos(), r * t.sin(), z]);
        }
    }
    pos.push([0.0, 0.0, profile[rings + 1].1]);
    let top = (pos.len() - 1) as u32;
    let v = |i: usize, j: usize| (1 + i * sectors + j % sectors) as u32;
    let mut faces = Vec::new();
    for j in 0..sectors {
        faces.push([0, v(0, j + 1), v(0, j)]);
    }
    for i in 0..rings - 1 {
        for j in 0..sectors {
            faces.push([v(i, j), v(i, j + 1), v(i + 1, j + 1)]);
            faces.push([v(i, j), v(i + 1, j + 1), v(i + 1, j)]);
        }
    }
    for j in 0..sectors {
        faces.push([top, v(rings - 1, j), v(rings - 1, j + 1)]);
    }
    Mesh::from_triangles(pos, &faces).expect("closed surface of revolution")
}

/// A capsule of radius 1: a cylinder of height 4 between two hemispheres, along z.
fn capsule() -> Vec<(f64, f64)> {
    let mut p = Vec::new();
    let cap = 8;
    for k in 0..=cap {
        let a = std::f64::consts::FRAC_PI_2 * k as f64 / cap as f64;
        p.push((a.sin(), -2.0 - a.cos()));
    }
    for k in 1..8 {
        p.push((1.0, -2.0 + 4.0 * k as f64 / 8.0));
    }
    for k in (0..=cap).rev() {
        let a = std::f64::consts::FRAC_PI_2 * k as f64 / cap as f64;
        p.push((a.sin(), 2.0 + a.cos()));
    }
    p
}

fn signed_volume(mesh: &Mesh) -> f64 {
    use shapespace::kernel::vec::{cross, dot};
    mesh.topology
        .faces()
        .map(|f| {
            let [a, b, c] = mesh.topology.triangle(f).map(|v| mesh.positions[v]);
            dot(a, cross(b, c)) / 6.0
        })
        .sum()
}

#[test]
fn axis_embeds_a_capsule_around_its_principal_axis_and_a_given_one() {
    let mesh = revolution(&capsule(), 24);
    assert!(signed_volume(&mesh) > 0.0, "the generator faces outward");
    for axis in [None, Some([0.0, 0.0, 1.0]), Some([0.0, 0.0, -3.0])] {
        let opts = SphereOptions {
            axis,
            ..SphereOptions::default()
        };
        let emb = embed_sphere(&mesh, SphereMethod::Axis, &opts, &mut |_, _| {})
            .unwrap_or_else(|e| panic!("{axis:?}: {e}"));
        check_sphere(&mesh.topology, emb.embedding.directions()).expect("exact embedding");
        let SphereMap::Cylindrical {
            axis: e,
            principal,
            mirrored,
            ..
        } = emb.map
        else {
            panic!("map {:?}", emb.map);
        };
        assert_eq!(principal, axis.is_none());
        assert!(!mirrored);
        // The capsule's principal axis is its length: ±z.
        assert!((e[2].abs() - 1.0).abs() < 1e-9, "{e:?}");
    }
    // Turned inside out: the mirrored projection, still exact.
    let inward = Mesh::from_triangles(
        mesh.positions.values().to_vec(),
        &mesh
            .topology
            .triangles()
            .iter()
            .map(|t| [t[0], t[2], t[1]])
            .collect::<Vec<_>>(),
    )
    .expect("reversed");
    let emb = embed_sphere(
        &inward,
        SphereMethod::Axis,
        &SphereOptions::default(),
        &mut |_, _| {},
    )
    .expect("inward capsule");
    check_sphere(&inward.topology, emb.embedding.directions()).expect("exact embedding");
    assert!(matches!(emb.map, SphereMap::Cylindrical { mirrored: true, .. }));
}

#[test]
fn axis_refuses_an_overhang_naming_the_faces_that_face_the_axis_from_outside() {
    // Profile rising, then falling for two bands (an overhang: z decreases while the
    // radius grows), then rising again. A face's radial component of the outward normal
    // has the sign of dz, so exactly the faces of the falling bands violate.
    let profile = [
        (0.0, -3.0),
        (1.0, -2.5),
        (1.0, -1.0),
        (1.5, -0.5),
        (2.0, -0.8), // ring 3: band 2 (rings 2 → 3) falls
        (2.5, -1.1), // ring 4: band 3 (rings 3 → 4) falls
        (2.6, 1.0),
        (1.0, 2.0),
        (0.0, 2.5),
    ];
    let sectors = 16;
    let mesh = revolution(&profile, sectors);
    let opts = SphereOptions {
        axis: Some([0.0, 0.0, 1.0]),
        ..SphereOptions::default()
    };
    let err = embed_sphere(&mesh, SphereMethod::Axis, &opts, &mut |_, _| {}).expect_err("overhang");
    let SphereError::NotStarShapedAroundAxis {
        face, count, total, ..
    } = err
    else {
        panic!("unexpected {err:?}");
    };
    // Faces: `sectors` in the bottom fan, then 2·sectors per band; the first falling band
    // is band 2 (between profile points 3 and 4, i.e. rings 2 and 3).
    let first_falling_band = 2;
    assert_eq!(face.index(), sectors + 2 * sectors * first_falling_band);
    assert_eq!(count, 2 * 2 * sectors, "two falling bands");
    assert_eq!(total, mesh.topology.face_count());
    let msg = err.to_string();
    assert!(msg.contains(&format!("face {face}")), "{msg}");
}

/// On every shared genus-0 mesh `axis` either gives an exact embedding or refuses naming a
/// face; the armadillo (limbs in every direction) must be refused.
#[test]
fn axis_embeds_or_refuses_every_shared_genus0_mesh() {
    let mut refused = Vec::new();
    for path in common::shared_meshes() {
        let mesh = io::load(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
        if !TopologySummary::of(&mesh.topology).is_sphere() {
            continue;
        }
        let file = name(&path);
        match embed_sphere(
            &mesh,
            SphereMethod::Axis,
            &SphereOptions::default(),
            &mut |_, _| {},
        ) {
            Ok(emb) => {
                check_sphere(&mesh.topology, emb.embedding.directions())
                    .unwrap_or_else(|e| panic!("{file}: {e}"));
                eprintln!("{file:>18} axis: embedded");
            }
            Err(SphereError::NotStarShapedAroundAxis {
                face, count, total, ..
            }) => {
                assert!(face.index() < total && count > 0 && count <= total, "{file}");
                eprintln!("{file:>18} axis: refused, {count} of {total} faces, first {face}");
                refused.push(file);
            }
            Err(e) => panic!("{file}: {e}"),
        }
    }
    if !common::shared_meshes().is_empty() {
        assert!(refused.iter().any(|f| f == "armadillo.obj"), "{refused:?}");
    }
}

// ---- distortion on the sphere ----------------------------------------------------------

/// The octahedron embedded by its own (unit) vertices, the mesh being the same octahedron
/// scaled by 3: an isometry up to scale onto the chordal triangles, and all eight spherical
/// triangles are equal (π/2 each) as the faces' areas are: stretch 1, log area ratio 0,
/// conformal ratio 1.
#[test]
fn sphere_distortion_of_the_octahedron_matches_closed_forms() {
    let unit = gen::octahedron();
    let scaled = Mesh::from_triangles(
        unit.positions
            .values()
            .iter()
            .map(|p| p.map(|x| 3.0 * x))
            .collect(),
        &unit.topology.triangles(),
    )
    .expect("octahedron");
    let d = shapespace::param::distortion::sphere_distortion(&scaled, &unit.positions);
    assert!((d.stretch - 1.0).abs() < 1e-12, "{}", d.stretch);
    assert!(d.area_log_rms < 1e-12 && d.area_log.max < 1e-12);
    assert!((d.angle_summary.max - 1.0).abs() < 1e-12);
}
