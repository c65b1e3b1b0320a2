//! `remesh::refined_shapes` on the shared meshes: one topology with four geometries,
//! every sample on its base's surface, and the resampling error at level 6 as a
//! regression bound (the levels below are printed by `examples/remesh_error.rs`).

mod common;

use shapespace::bvh::{hausdorff, one_sided, TriangleBvh};
use shapespace::mesh::{io, Mesh};
use shapespace::remesh::{refined_shapes, Correspondence, RemeshOptions};

fn shared(name: &str) -> Mesh {
    let p = common::shared_meshes_dir().join(name);
    io::load(&p).unwrap_or_else(|e| panic!("{}: {e} (the shared meshes are required)", p.display()))
}

#[test]
fn four_shared_bases_on_one_level_6_topology_within_their_error_bounds() {
    let files = ["bunny.off", "spot.obj", "cheburashka.off", "fandisk.off"];
    // Relative two-sided Hausdorff bounds at level 6: the measured 13.2 / 4.5 / 4.9 / 1.5 %
    // (`examples/remesh_error.rs`) with a margin, as a regression bound. The target of
    // 0.5 % is not met on any of them: the embeddings' area distortion leaves parts of
    // each surface (ears, horns, the fandisk's sharp edges) with few samples.
    let bounds = [0.15, 0.055, 0.06, 0.02];
    let meshes: Vec<Mesh> = files.iter().map(|f| shared(f)).collect();
    let names: Vec<String> = files.iter().map(|f| f.to_string()).collect();
    let (shapes, report) = refined_shapes(
        &meshes,
        &names,
        6,
        &Correspondence::Automatic,
        &RemeshOptions::default(),
        &mut |_, _, _, _| {},
    )
    .expect("remeshed");
    assert_eq!(shapes.len(), 4);
    assert_eq!(shapes.topology().vertex_count(), 40962);
    assert_eq!(shapes.topology().face_count(), 81920);
    assert_eq!(report.bases.len(), 4);
    for (((g, mesh), bound), name) in shapes.geometries().iter().zip(&meshes).zip(bounds).zip(&names) {
        let original = TriangleBvh::new(&mesh.topology, &mesh.positions).expect("bvh");
        let sampled = TriangleBvh::new(shapes.topology(), g).expect("bvh");
        // Every sample is a convex combination on one base triangle: on the surface.
        let (lo, hi) = original.bounding_box();
        let diagonal = (0..3).map(|i| (hi[i] - lo[i]).powi(2)).sum::<f64>().sqrt();
        let off = one_sided(g.values(), &original).expect("distances");
        assert!(off < 1e-9 * diagonal, "{name}: a sample {off} off the surface");
        let h = hausdorff(&sampled, &original).expect("hausdorff");
        eprintln!("{name}: relative Hausdorff {:.4} %", 100.0 * h.relative);
        assert!(h.relative < bound, "{name}: {} ≥ {bound}", h.relative);
    }
    for b in &report.bases[1..] {
        let a = b.alignment.expect("aligned to base 0");
        assert_eq!(a.placed, a.features, "{}: every feature placed", b.name);
    }
}
