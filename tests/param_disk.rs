//! Disk parameterization and the exact embedding checks, on the shared meshes, generated
//! disks and hand-made defects.

mod common;

use rand::{Rng, SeedableRng};
use shapespace::embed::{check_disk, check_sphere, EmbeddingDefect};
use shapespace::kernel::{plane::orient2d, Point2, Point3, Sign};
use shapespace::mesh::{io, FaceId, Mesh, VertexData, VertexId};
use shapespace::param::disk::{parameterize_disk, solve_fixed, DiskOptions, FlipPolicy, Spacing, Weights};
use shapespace::param::distortion::disk_distortion;
use shapespace::param::{ParamError, TopologySummary};

/// A grid disk (see [`shapespace::gen::grid_disk`]) with the tests' bump.
fn grid_disk(r: i64, seed: u64, jitter: f64, bump: f64, shuffle: bool) -> Mesh {
    shapespace::gen::grid_disk(r, seed, jitter, [bump, 3.0, 4.0], shuffle).expect("grid disk is a valid mesh")
}

fn shared_disks() -> Vec<(String, Mesh)> {
    common::shared_meshes()
        .into_iter()
        .filter_map(|p| {
            let mesh = io::load(&p).ok()?;
            TopologySummary::of(&mesh.topology).is_disk().then(|| {
                (
                    p.file_name()
                        .map(|n| n.to_string_lossy().into_owned())
                        .unwrap_or_default(),
                    mesh,
                )
            })
        })
        .collect()
}

fn opts(weights: Weights, spacing: Spacing, on_flip: FlipPolicy) -> DiskOptions {
    DiskOptions {
        weights,
        spacing,
        on_flip,
    }
}

/// Asserts an exact, independent recount: the faces not positively oriented.
fn recount_flips(mesh: &Mesh, uv: &VertexData<Point2>) -> Vec<FaceId> {
    mesh.topology
        .faces()
        .filter(|&f| {
            let [a, b, c] = mesh.topology.triangle(f);
            orient2d(uv[a], uv[b], uv[c]) != Sign::Positive
        })
        .collect()
}

fn assert_embeds(name: &str, mesh: &Mesh, weights: Weights, spacing: Spacing) {
    let p = parameterize_disk(mesh, &opts(weights, spacing, FlipPolicy::Error))
        .unwrap_or_else(|e| panic!("{name} {weights:?} {spacing:?}: {e}"));
    assert!(p.flipped.is_empty(), "{name}: {:?}", p.flipped);
    assert_eq!(
        check_disk(&mesh.topology, &p.uv),
        Ok(()),
        "{name} {weights:?} {spacing:?}"
    );
    // Every point lies in the closed unit disk (interior points are convex combinations).
    for (v, q) in p.uv.iter() {
        assert!(q[0] * q[0] + q[1] * q[1] <= 1.0 + 1e-12, "{name}: {v} at {q:?}");
    }
    let d = disk_distortion(mesh, &p.uv);
    assert!(
        d.area_summary.min > 0.0 && d.area_summary.max.is_finite(),
        "{name}: {:?}",
        d.area_summary
    );
    assert!(
        d.angle_summary.min >= 1.0 - 1e-12 && d.angle_summary.max.is_finite(),
        "{name}"
    );
}

#[test]
fn tutte_and_mean_value_embed_every_shared_disk() {
    let disks = shared_disks();
    if common::shared_meshes().is_empty() {
        return;
    }
    let names: Vec<&str> = disks.iter().map(|(n, _)| n.as_str()).collect();
    assert!(
        names.contains(&"camelhead.off") && names.contains(&"alligator.obj"),
        "{names:?}"
    );
    for (name, mesh) in &disks {
        for weights in [Weights::Uniform, Weights::MeanValue] {
            for spacing in [Spacing::Uniform, Spacing::Chord] {
                assert_embeds(name, mesh, weights, spacing);
            }
        }
    }
}

#[test]
fn tutte_and_mean_value_embed_generated_disks() {
    for (r, seed, shuffle) in [(3, 1, false), (6, 2, true), (20, 3, true), (45, 4, false)] {
        let mesh = grid_disk(r, seed, 0.4, 2.0, shuffle);
        let name = format!("grid r={r} seed={seed}");
        for weights in [Weights::Uniform, Weights::MeanValue] {
            for spacing in [Spacing::Uniform, Spacing::Chord] {
                assert_embeds(&name, &mesh, weights, spacing);
            }
        }
    }
}

#[test]
fn boundary_starts_at_smallest_boundary_vertex_and_runs_clockwise() {
    let mesh = grid_disk(6, 9, 0.3, 1.0, true);
    let p = parameterize_disk(&mesh, &DiskOptions::default()).expect("disk");
    let first = mesh
        .topology
        .vertices()
        .find(|&v| mesh.topology.is_boundary_vertex(v))
        .expect("boundary");
    assert_eq!(p.boundary[0], first);
    assert_eq!(p.uv[first], [1.0, 0.0]);
    // Angles decrease along the walk (clockwise), wrapping once.
    let angle = |v: VertexId| {
        let q = p.uv[v];
        let a = q[1].atan2(q[0]);
        if a > 0.0 {
            a - 2.0 * std::f64::consts::PI
        } else {
            a
        }
    };
    for w in p.boundary.windows(2) {
        assert!(angle(w[1]) < angle(w[0]));
    }
}

#[test]
fn flat_alligator_tutte_does_not_reproduce_but_mean_value_does_with_its_own_boundary() {
    let Some((_, mesh)) = shared_disks().into_iter().find(|(n, _)| n == "alligator.obj") else {
        return;
    };
    assert!(
        mesh.positions.values().iter().all(|p| p[2] == 0.0),
        "alligator is flat"
    );
    let own: VertexData<Point2> = mesh.positions.map(|p| [p[0], p[1]]);
    // The flat mesh, as drawn, is itself a planar embedding (exact check) …
    assert_eq!(check_disk(&mesh.topology, &own), Ok(()));
    // … but its boundary is not a circle: the disk parameterization distorts it, and the
    // distortion measure sees that (area ratios spread away from 1).
    for weights in [Weights::Uniform, Weights::MeanValue] {
        let p = parameterize_disk(&mesh, &opts(weights, Spacing::Chord, FlipPolicy::Error)).expect("disk");
        assert_eq!(check_disk(&mesh.topology, &p.uv), Ok(()));
        let d = disk_distortion(&mesh, &p.uv);
        assert!(
            d.area_summary.max / d.area_summary.min > 2.0,
            "{weights:?}: {:?}",
            d.area_summary
        );
        assert!(d.angle_summary.max > 1.1, "{weights:?}: {:?}", d.angle_summary);
    }
    // With the true boundary fixed, mean value weights have linear precision (Floater):
    // the interior is reproduced; Tutte's uniform weights do not reproduce it.
    let mut fixed = VertexData::filled(mesh.topology.vertex_count(), None);
    for v in mesh
        .topology
        .vertices()
        .filter(|&v| mesh.topology.is_boundary_vertex(v))
    {
        fixed[v] = Some(own[v]);
    }
    let scale = own
        .values()
        .iter()
        .fold(0.0f64, |m, q| m.max(q[0].abs()).max(q[1].abs()));
    let dev = |uv: &VertexData<Point2>| {
        uv.iter()
            .map(|(v, q)| (q[0] - own[v][0]).abs().max((q[1] - own[v][1]).abs()))
            .fold(0.0f64, f64::max)
            / scale
    };
    let (mv, _) = solve_fixed(&mesh.topology, Some(&mesh.positions), Weights::MeanValue, &fixed).expect("mv");
    let (tu, _) =
        solve_fixed(&mesh.topology, Some(&mesh.positions), Weights::Uniform, &fixed).expect("tutte");
    assert!(dev(&mv) < 1e-9, "mean value deviation {}", dev(&mv));
    assert!(dev(&tu) > 1e-3, "Tutte deviation {}", dev(&tu));
}

#[test]
fn wrong_topology_error_names_euler_characteristic_and_boundary_count() {
    let tetra = Mesh::from_triangles(
        vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]],
        &[[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]],
    )
    .expect("tetrahedron");
    let e = parameterize_disk(&tetra, &DiskOptions::default()).expect_err("closed");
    assert!(matches!(
        e,
        ParamError::WrongTopology {
            euler: 2,
            boundary_loops: 0,
            components: 1,
            ..
        }
    ));
    let msg = e.to_string();
    assert!(
        msg.contains("Euler characteristic 2") && msg.contains("0 boundary loop"),
        "{msg}"
    );

    // An annulus: 4 outer + 4 inner vertices, 8 triangles. χ = 0, two boundary loops.
    let mut p = Vec::new();
    for k in 0..4 {
        let a = k as f64 * std::f64::consts::FRAC_PI_2;
        p.push([2.0 * a.cos(), 2.0 * a.sin(), 0.0]);
    }
    for k in 0..4 {
        let a = k as f64 * std::f64::consts::FRAC_PI_2;
        p.push([a.cos(), a.sin(), 0.0]);
    }
    let mut tris = Vec::new();
    for k in 0..4u32 {
        let (o0, o1, i0, i1) = (k, (k + 1) % 4, 4 + k, 4 + (k + 1) % 4);
        tris.push([o0, o1, i1]);
        tris.push([o0, i1, i0]);
    }
    let annulus = Mesh::from_triangles(p, &tris).expect("annulus");
    let e = parameterize_disk(&annulus, &DiskOptions::default()).expect_err("annulus");
    assert!(
        matches!(
            e,
            ParamError::WrongTopology {
                euler: 0,
                boundary_loops: 2,
                ..
            }
        ),
        "{e}"
    );

    // Two separate triangles: each a disk, together two components.
    let two = Mesh::from_triangles(
        vec![
            [0.0; 3],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [5.0, 0.0, 0.0],
            [6.0, 0.0, 0.0],
            [5.0, 1.0, 0.0],
        ],
        &[[0, 1, 2], [3, 4, 5]],
    )
    .expect("two triangles");
    let e = parameterize_disk(&two, &DiskOptions::default()).expect_err("two components");
    assert!(
        matches!(
            e,
            ParamError::WrongTopology {
                euler: 2,
                boundary_loops: 2,
                components: 2,
                ..
            }
        ),
        "{e}"
    );
}

/// A disk with strongly obtuse triangles: a fine grid squashed in y and lifted into
/// spikes, which makes many cotangent weights negative.
fn obtuse_disk() -> Mesh {
    let mut m = grid_disk(5, 11, 0.9, 0.0, false);
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(77);
    for p in m.positions.values_mut() {
        p[1] *= 0.15;
        p[2] = 3.0 * rng.random::<f64>();
    }
    m
}

#[test]
fn cotangent_reports_flips_exactly_and_the_policies_do_what_they_say() {
    let mesh = obtuse_disk();
    let kept =
        parameterize_disk(&mesh, &opts(Weights::Cotangent, Spacing::Chord, FlipPolicy::Keep)).expect("keep");
    // The reported list is exactly the exact recount.
    assert_eq!(kept.flipped, recount_flips(&mesh, &kept.uv));
    assert!(
        !kept.flipped.is_empty(),
        "this mesh was built to fold under cotangent weights"
    );
    match check_disk(&mesh.topology, &kept.uv) {
        Err(EmbeddingDefect::Flipped { count, faces }) => {
            assert_eq!(count, kept.flipped.len());
            assert_eq!(faces[0], kept.flipped[0]);
        }
        other => panic!("expected Flipped, got {other:?}"),
    }
    match parameterize_disk(
        &mesh,
        &opts(Weights::Cotangent, Spacing::Chord, FlipPolicy::Error),
    ) {
        Err(ParamError::Flipped { count, first, .. }) => {
            assert_eq!(count, kept.flipped.len());
            assert_eq!(first[0], kept.flipped[0]);
        }
        other => panic!("expected Flipped, got {other:?}"),
    }
    let fb = parameterize_disk(
        &mesh,
        &opts(
            Weights::Cotangent,
            Spacing::Chord,
            FlipPolicy::FallBackToMeanValue,
        ),
    )
    .expect("fallback");
    assert_eq!(fb.weights_used, Weights::MeanValue);
    assert_eq!(fb.fallback_from_flips, Some(kept.flipped.len()));
    assert_eq!(check_disk(&mesh.topology, &fb.uv), Ok(()));
}

#[test]
fn cotangent_on_right_triangles_is_an_embedding() {
    let mesh = grid_disk(8, 5, 0.0, 0.0, false); // right triangles only: cot weights ≥ 0
    let p = parameterize_disk(
        &mesh,
        &opts(Weights::Cotangent, Spacing::Chord, FlipPolicy::Error),
    );
    // Right angles give zero weights on the diagonals, so LU is used; still an embedding.
    let p = p.expect("no flips");
    assert_eq!(check_disk(&mesh.topology, &p.uv), Ok(()));
}

fn fan(n: usize) -> (Mesh, VertexData<Point2>) {
    let mut p = vec![[0.0, 0.0, 0.0]];
    for k in 0..n {
        let a = 2.0 * std::f64::consts::PI * k as f64 / n as f64;
        p.push([a.cos(), a.sin(), 0.0]);
    }
    let tris: Vec<[u32; 3]> = (0..n as u32)
        .map(|k| [0, 1 + k, 1 + (k + 1) % n as u32])
        .collect();
    let mesh = Mesh::from_triangles(p, &tris).expect("fan");
    let uv = mesh.positions.map(|q| [q[0], q[1]]);
    (mesh, uv)
}

#[test]
fn check_disk_rejects_a_flipped_triangle_and_names_it() {
    let (mesh, mut uv) = fan(6);
    assert_eq!(check_disk(&mesh.topology, &uv), Ok(()));
    // Push the centre out past edge 1–2: faces 0–1–2 flips.
    uv[VertexId(0)] = [1.2, 0.6];
    match check_disk(&mesh.topology, &uv) {
        Err(EmbeddingDefect::Flipped { faces, .. }) => assert_eq!(faces[0], FaceId(0)),
        other => panic!("expected Flipped, got {other:?}"),
    }
    // A centre exactly on an edge: degenerate, also rejected.
    let square = Mesh::from_triangles(
        vec![
            [0.0; 3],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [-1.0, 0.0, 0.0],
            [0.0, -1.0, 0.0],
        ],
        &[[0, 1, 2], [0, 2, 3], [0, 3, 4], [0, 4, 1]],
    )
    .expect("square fan");
    let mut uv2 = square.positions.map(|q| [q[0], q[1]]);
    assert_eq!(check_disk(&square.topology, &uv2), Ok(()));
    uv2[VertexId(0)] = [0.5, 0.5]; // on the segment (1, 0)–(0, 1)
    assert_eq!(
        check_disk(&square.topology, &uv2),
        Err(EmbeddingDefect::Flipped {
            count: 1,
            faces: vec![FaceId(0)]
        })
    );
}

#[test]
fn check_disk_rejects_an_overlapping_strip_with_all_triangles_positive() {
    // A strip between radii 1 and 2 wound through 1.25 turns: every triangle is
    // counterclockwise, but the strip overlaps itself, so the boundary is not simple.
    let k = 20;
    let mut p = Vec::new();
    for i in 0..=k {
        let a = 2.5 * std::f64::consts::PI * i as f64 / k as f64;
        p.push([a.cos(), a.sin(), 0.0]);
        p.push([2.0 * a.cos(), 2.0 * a.sin(), 0.0]);
    }
    let mut tris = Vec::new();
    for i in 0..k as u32 {
        let (i0, o0, i1, o1) = (2 * i, 2 * i + 1, 2 * i + 2, 2 * i + 3);
        tris.push([i0, o0, o1]);
        tris.push([i0, o1, i1]);
    }
    let mesh = Mesh::from_triangles(p, &tris).expect("strip");
    let uv = mesh.positions.map(|q| [q[0], q[1]]);
    assert!(recount_flips(&mesh, &uv).is_empty());
    assert!(
        matches!(
            check_disk(&mesh.topology, &uv),
            Err(EmbeddingDefect::BoundaryNotSimple { .. })
        ),
        "{:?}",
        check_disk(&mesh.topology, &uv)
    );
    // One full turn minus a gap is fine.
    let k2 = 16;
    let mut p = Vec::new();
    for i in 0..=k2 {
        let a = 1.8 * std::f64::consts::PI * i as f64 / k2 as f64;
        p.push([a.cos(), a.sin(), 0.0]);
        p.push([2.0 * a.cos(), 2.0 * a.sin(), 0.0]);
    }
    let tris: Vec<[u32; 3]> = (0..k2 as u32)
        .flat_map(|i| [[2 * i, 2 * i + 1, 2 * i + 3], [2 * i, 2 * i + 3, 2 * i + 2]])
        .collect();
    let mesh = Mesh::from_triangles(p, &tris).expect("strip");
    let uv = mesh.positions.map(|q| [q[0], q[1]]);
    assert_eq!(check_disk(&mesh.topology, &uv), Ok(()));
}

/// Bipyramid over `n` equator vertices placed at angles `turns · 2πk / n`.
fn bipyramid(n: usize, turns: f64) -> Mesh {
    let mut p = vec![[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]];
    for k in 0..n {
        let a = turns * 2.0 * std::f64::consts::PI * k as f64 / n as f64;
        p.push([a.cos(), a.sin(), 0.0]);
    }
    let mut tris = Vec::new();
    for k in 0..n as u32 {
        let (e0, e1) = (2 + k, 2 + (k + 1) % n as u32);
        tris.push([0, e0, e1]);
        tris.push([1, e1, e0]);
    }
    Mesh::from_triangles(p, &tris).expect("bipyramid")
}

#[test]
fn check_sphere_accepts_a_bipyramid_and_rejects_flips_and_a_double_cover() {
    let once = bipyramid(5, 1.0);
    assert_eq!(check_sphere(&once.topology, &once.positions), Ok(()));
    // Unnormalised directions are fine: scale each differently.
    let scaled = once.positions.iter().map(|(v, q)| {
        let s = 1.0 + v.index() as f64;
        [q[0] * s, q[1] * s, q[2] * s]
    });
    let scaled: VertexData<Point3> = scaled.collect();
    assert_eq!(check_sphere(&once.topology, &scaled), Ok(()));

    // Two turns of the equator: every triangle positive (each spans 144°), cover count 2.
    let twice = bipyramid(5, 2.0);
    match check_sphere(&twice.topology, &twice.positions) {
        Err(EmbeddingDefect::CoverCount { count, .. }) => assert_eq!(count, 2),
        other => panic!("expected CoverCount, got {other:?}"),
    }

    // Move the north pole below the equator: the northern triangles flip.
    let mut flipped = once.positions.clone();
    flipped[VertexId(0)] = [0.1, 0.0, -0.5];
    match check_sphere(&once.topology, &flipped) {
        Err(EmbeddingDefect::Flipped { faces, .. }) => {
            assert!(
                faces.iter().all(|f| once.topology.triangle(*f)[0] == VertexId(0)),
                "{faces:?}"
            )
        }
        other => panic!("expected Flipped, got {other:?}"),
    }

    // A disk is not a sphere.
    let (disk, _) = fan(5);
    assert!(matches!(
        check_sphere(&disk.topology, &disk.positions),
        Err(EmbeddingDefect::WrongTopology {
            boundary_loops: 1,
            ..
        })
    ));
}

/// Exactly collinear, by exact rational arithmetic on the cross product (independent of
/// the kernel's predicates).
fn exactly_collinear(p: Point3, q: Point3, r: Point3) -> bool {
    use rug::Rational;
    let d = |x: f64, y: f64| Rational::from_f64(x).expect("finite") - Rational::from_f64(y).expect("finite");
    let u: Vec<Rational> = (0..3).map(|i| d(q[i], p[i])).collect();
    let v: Vec<Rational> = (0..3).map(|i| d(r[i], p[i])).collect();
    (0..3).all(|i| {
        let (j, k) = ((i + 1) % 3, (i + 2) % 3);
        Rational::from(&u[j] * &v[k]) == Rational::from(&u[k] * &v[j])
    })
}

#[test]
fn mean_value_embeds_disks_with_zero_area_triangles_exactly() {
    use common::zero_area::{cases, lifted_grid, split_flat};
    // An interior edge split once, a border edge (the new vertex is interior but lies on
    // the border segment), and repeated splits of both (three points on one edge).
    for (name, a, b, k) in cases() {
        let (mut positions, mut triangles) = lifted_grid(4);
        split_flat(&mut positions, &mut triangles, a, b, k);
        let flat = triangles
            .iter()
            .filter(|t| {
                exactly_collinear(
                    positions[t[0] as usize],
                    positions[t[1] as usize],
                    positions[t[2] as usize],
                )
            })
            .count();
        assert_eq!(
            flat, k as usize,
            "{name}: the construction has k zero-area triangles"
        );
        let mesh = Mesh::from_triangles(positions, &triangles).expect("a valid disk");
        assert!(TopologySummary::of(&mesh.topology).is_disk(), "{name}");
        for weights in [Weights::MeanValue, Weights::Uniform] {
            for spacing in [Spacing::Chord, Spacing::Uniform] {
                let p = parameterize_disk(&mesh, &opts(weights, spacing, FlipPolicy::Error))
                    .unwrap_or_else(|e| panic!("{name} {weights:?} {spacing:?}: {e}"));
                assert_eq!(p.weights_used, weights, "{name}");
                // Exactly checked, independently of the solver's own flip count.
                assert!(recount_flips(&mesh, &p.uv).is_empty(), "{name} {weights:?}");
                assert_eq!(
                    check_disk(&mesh.topology, &p.uv),
                    Ok(()),
                    "{name} {weights:?} {spacing:?}"
                );
            }
        }
    }
}
