//! Planar overlay at every scale (issue 22): spade, which proposes the fill between a
//! mesh's boundary and the frame, accepts magnitudes in about [2^-142, 2^201] only, and
//! the overlay refused valid embeddings outside it, blaming "mesh A, vertex vNONE" even
//! when B was at fault. A power-of-two scaling is an exact similarity, so the overlay of
//! scaled inputs must have the unscaled overlay's combinatorics and scaled positions.

use shapespace::gen;
use shapespace::mesh::Input;
use shapespace::mesh::{Mesh, VertexId};
use shapespace::overlay::{overlay_plane, OverlayError};

fn scaled(m: &Mesh, k: i32) -> Mesh {
    let (a, b) = (2f64.powi(k / 2), 2f64.powi(k - k / 2));
    let mut m = m.clone();
    for p in m.positions.values_mut() {
        *p = p.map(|x| x * a * b);
    }
    m
}

#[test]
fn overlays_of_scaled_inputs_are_the_scaled_overlay() {
    for seed in 0..6u64 {
        let a = gen::random_plane(30, seed).expect("random plane");
        let b = gen::random_plane(25, 100 + seed).expect("random plane");
        let base = overlay_plane(&a, &b).expect("unit-scale overlay");
        for k in [-1000, -600, -143, -142, 0, 198, 199, 202, 600, 1000] {
            let o = overlay_plane(&scaled(&a, k), &scaled(&b, k))
                .unwrap_or_else(|e| panic!("seed {seed}, 2^{k}: {e}"));
            let (s, t) = (&o.stats, &base.stats);
            assert_eq!(
                (s.vertices, s.edges, s.faces, s.crossings),
                (t.vertices, t.edges, t.faces, t.crossings),
                "seed {seed}, 2^{k}: counts differ from the unscaled overlay"
            );
            assert_eq!(o.provenance.len(), base.provenance.len());
            for (v, p) in base.positions.iter() {
                let want = p.map(|x| x * 2f64.powi(k / 2) * 2f64.powi(k - k / 2));
                let got = o.positions[v];
                for i in 0..2 {
                    let tol = 1e-12 * 2f64.powi(k / 2) * 2f64.powi(k - k / 2);
                    assert!(
                        (got[i] - want[i]).abs() <= tol,
                        "seed {seed}, 2^{k}: {v} at {got:?}, want {want:?}"
                    );
                }
            }
        }
    }
}

#[test]
fn a_coordinate_the_fill_cannot_place_names_its_mesh_and_vertex() {
    // B's boundary vertex 0 sits 2^-300 from the origin while B reaches 1: beyond the
    // fill's range (spade sees boundary vertices only).
    let a = gen::random_plane(10, 3).expect("random plane");
    let tiny = 2f64.powi(-300);
    let b = Mesh::from_triangles(
        vec![[tiny, tiny, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]],
        &[[0, 1, 2]],
    )
    .expect("valid mesh");
    match overlay_plane(&a, &b) {
        Err(OverlayError::BadCoordinate { mesh, vertex, .. }) => {
            assert_eq!((mesh, vertex), (Input::B, VertexId(0)));
        }
        other => panic!("expected B's vertex 0 to be refused, got {other:?}"),
    }
}
