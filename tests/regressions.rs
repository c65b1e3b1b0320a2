//! Reproductions of overlay bugs and limitations found by the property tests and the fuzz
//! targets, as minimal inputs written as Rust constructors (the fuzz targets' `Debug`
//! prints this form). A test that pins a behaviour not fixed yet is `#[ignore]`d with the
//! reason, so the suite stays green while the bug is open: run them with
//! `cargo test --test regressions -- --ignored`.

use shapespace::mesh::Mesh;
use shapespace::overlay::{overlay_plane, overlay_sphere, OverlayError};

fn tri(p: [[f64; 2]; 3]) -> Mesh {
    let pos = p.iter().map(|q| [q[0], q[1], 0.0]).collect();
    Mesh::from_triangles(pos, &[[0, 1, 2]]).expect("triangle")
}

/// Found by `plane_random_pairs` (n1 = n2 = 3): two disjoint planar inputs overlay fine,
/// and their common mesh, which would be empty, is the dedicated `NothingInCommon` error
/// (it used to be reported as a non-manifold result).
#[test]
fn plane_disjoint_inputs_have_nothing_in_common() {
    let a = tri([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
    let b = tri([[2.0, 0.0], [3.0, 0.0], [2.0, 1.0]]);
    let o = overlay_plane(&a, &b).expect("overlay of disjoint triangles");
    assert_eq!((o.stats.vertices, o.stats.edges, o.stats.faces), (6, 6, 3));
    assert_eq!(
        o.common_mesh().err(),
        Some(shapespace::overlay::OverlayError::NothingInCommon)
    );
}

/// The disjoint case itself is fine: both faces labelled, the unbounded face counted once.
#[test]
fn plane_disjoint_inputs_overlay() {
    let a = tri([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
    let b = tri([[2.0, 0.0], [3.0, 0.0], [2.0, 1.0]]);
    let o = overlay_plane(&a, &b).expect("overlay of disjoint triangles");
    assert_eq!(
        (o.stats.vertices, o.stats.edges, o.stats.faces, o.stats.crossings),
        (6, 6, 3, 0)
    );
    let covered_a = o.topology.faces().filter(|&f| o.face_a[f].is_some()).count();
    let covered_b = o.topology.faces().filter(|&f| o.face_b[f].is_some()).count();
    assert_eq!((covered_a, covered_b), (1, 1));
}

/// Found by `plane_shared_vertices` (B a triangle sharing one vertex of A): planar inputs
/// that touch at a single point make the engine fail with `NonManifoldResult`. Issue 3
/// asks for the full subdivision of both inputs, as CGAL's arrangement overlay: here 5
/// vertices, 6 edges, 3 faces (two triangles and the unbounded face). The engine's doc
/// lists this as an error case; the spec and CGAL say it is a valid overlay.
#[test]
#[ignore = "open: planar inputs touching at one vertex give NonManifoldResult instead of the overlay"]
fn plane_inputs_touching_at_a_vertex() {
    let a = tri([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
    let b = tri([[1.0, 0.0], [2.0, 0.0], [2.0, 1.0]]);
    let o = overlay_plane(&a, &b).expect("touching triangles are a valid overlay");
    assert_eq!((o.stats.vertices, o.stats.edges, o.stats.faces), (5, 6, 3));
}

/// The same pinch with a vertex of B on an edge of A (not at a vertex of A).
#[test]
#[ignore = "open: planar inputs touching at one point give NonManifoldResult instead of the overlay"]
fn plane_vertex_of_b_touching_an_edge_of_a() {
    let a = tri([[0.0, 0.0], [2.0, 0.0], [0.0, 2.0]]);
    let b = tri([[1.0, 1.0], [3.0, 1.0], [3.0, 3.0]]);
    let o = overlay_plane(&a, &b).expect("touching triangles are a valid overlay");
    // A's hypotenuse is split at (1, 1): 6 vertices, 7 edges, 3 faces.
    assert_eq!((o.stats.vertices, o.stats.edges, o.stats.faces), (6, 7, 3));
}

/// What the engine does today for the pinch: a typed error, never a panic.
#[test]
fn plane_pinch_is_a_typed_error_not_a_panic() {
    let a = tri([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
    let b = tri([[1.0, 0.0], [2.0, 0.0], [2.0, 1.0]]);
    match overlay_plane(&a, &b) {
        Ok(o) => assert_eq!((o.stats.vertices, o.stats.edges, o.stats.faces), (5, 6, 3)),
        Err(e) => assert!(matches!(e, OverlayError::NonManifoldResult(_)), "{e}"),
    }
}

/// A flipped triangle on the sphere is rejected with a typed error.
#[test]
fn sphere_flipped_face_is_rejected() {
    let p = vec![
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
    ];
    let good = [
        [0, 2, 4],
        [2, 1, 4],
        [1, 3, 4],
        [3, 0, 4],
        [2, 0, 5],
        [1, 2, 5],
        [3, 1, 5],
        [0, 3, 5],
    ];
    let a = Mesh::from_triangles(p.clone(), &good).expect("octahedron");
    // Move vertex 4 (the north pole) to the south pole's side: faces around it flip.
    let mut q = p;
    q[4] = [0.0, 0.0, -2.0];
    let b = Mesh::from_triangles(q, &good).expect("same topology");
    assert!(overlay_sphere(&a, &b).is_err());
    assert!(overlay_sphere(&b, &a).is_err());
}

/// Found by the `predicates` fuzz target: entries 2^±540 apart left the SVD's rotation
/// orthogonal only to 4.6e-9; the polar decomposition now restores it.
#[test]
fn polar_decomposition_of_a_badly_scaled_matrix_is_orthonormal() {
    use shapespace::kernel::linalg::{polar3, Matrix3};
    let m = Matrix3::new(
        0.0,
        -0.5,
        491520.0,
        1.3075051467559279e-163,
        1.2216916965270086e161,
        0.0,
        -32.0,
        1.3075098019764822e-163,
        -0.5,
    );
    let p = polar3(&m).expect("finite input");
    let err = (p.rotation.transpose() * p.rotation - Matrix3::identity())
        .abs()
        .max();
    assert!(err < 1e-12, "R not orthonormal: {err}");
    assert!(p.rotation.determinant() > 0.0);
    assert_eq!(p.stretch, p.stretch.transpose());
}
