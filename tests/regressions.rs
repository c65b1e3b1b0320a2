//! Reproductions of overlay bugs and limitations found by the property tests and the fuzz
//! targets, as minimal inputs written as Rust constructors (the fuzz targets' `Debug`
//! prints this form). A test that pins a behaviour not fixed yet is `#[ignore]`d with the
//! reason, so the suite stays green while the bug is open: run them with
//! `cargo test --test regressions -- --ignored`.

mod common;

use shapespace::kernel::Point3;
use shapespace::mesh::{FaceId, Mesh};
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
/// that touch at a single point made the engine fail with `NonManifoldResult`, because
/// the uncovered region, kept as a boundary, pinched there. Uncovered regions are faces
/// now: the full subdivision, as CGAL's arrangement overlay gives it.
#[test]
fn plane_inputs_touching_at_a_vertex() {
    let a = tri([[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]);
    let b = tri([[1.0, 0.0], [2.0, 0.0], [2.0, 1.0]]);
    let o = overlay_plane(&a, &b).expect("touching triangles are a valid overlay");
    // Two triangles and the unbounded face.
    assert_eq!((o.stats.vertices, o.stats.edges, o.stats.faces), (5, 6, 3));
    assert_eq!(o.topology.face_count(), 3);
    assert_eq!(o.bounded_faces().count(), 2);
    assert!(o.hole.is_none());
    assert_eq!(o.common_mesh().err(), Some(OverlayError::NothingInCommon));
}

/// The same pinch with a vertex of B on an edge of A (not at a vertex of A).
#[test]
fn plane_vertex_of_b_touching_an_edge_of_a() {
    let a = tri([[0.0, 0.0], [2.0, 0.0], [0.0, 2.0]]);
    let b = tri([[1.0, 1.0], [3.0, 1.0], [3.0, 3.0]]);
    let o = overlay_plane(&a, &b).expect("touching triangles are a valid overlay");
    // A's hypotenuse is split at (1, 1): 6 vertices, 7 edges, 3 faces.
    assert_eq!((o.stats.vertices, o.stats.edges, o.stats.faces), (6, 7, 3));
}

/// Two fans of three quarter-discs about the origin, A over quadrants 1–3 and B over
/// 3, 4, 1: they share quadrants 1 and 3, which touch only at the origin. The common
/// mesh used to be refused as non-manifold; it now has the origin once per fan.
#[test]
fn plane_common_part_pinched_at_a_vertex() {
    let p = vec![
        [0.0, 0.0, 0.0],
        [1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, -1.0, 0.0],
    ];
    let a = Mesh::from_triangles(p.clone(), &[[0, 1, 2], [0, 2, 3], [0, 3, 4]]).expect("fan A");
    let b = Mesh::from_triangles(p, &[[0, 3, 4], [0, 4, 1], [0, 1, 2]]).expect("fan B");
    let o = overlay_plane(&a, &b).expect("overlay of two fans");
    assert_eq!((o.stats.vertices, o.stats.edges, o.stats.faces), (5, 8, 5));
    let c = o.common_mesh().expect("a pinched common part is still a mesh");
    assert_eq!((c.topology.vertex_count(), c.topology.face_count()), (6, 2));
    assert_eq!(c.topology.components().count, 2);
    let origin = c
        .overlay_vertex
        .values()
        .iter()
        .filter(|v| o.positions[**v] == [0.0; 3])
        .count();
    assert_eq!(origin, 2, "the origin once per fan");
}

/// B inside one triangle of A, not touching it: the overlay has A's triangle with B's
/// outline as a second boundary (one face, two cycles), and the common mesh is B. The
/// faces of B used to be labelled outside A, so the common mesh came out empty.
#[test]
fn plane_input_nested_inside_a_triangle() {
    let a = tri([[0.0, 0.0], [10.0, 0.0], [0.0, 10.0]]);
    let b = tri([[1.0, 1.0], [2.0, 1.0], [1.0, 2.0]]);
    for (a, b, inner_is_b) in [(&a, &b, true), (&b, &a, false)] {
        let o = overlay_plane(a, b).expect("nested overlay");
        // Vertices 6, edges 6; faces: B's triangle, A's triangle with a hole, unbounded.
        assert_eq!((o.stats.vertices, o.stats.edges, o.stats.faces), (6, 6, 3));
        assert_eq!(o.topology.face_count(), 4);
        let (hole, face) = o.hole.expect("one face has two boundary cycles");
        let big = FaceId(0);
        let labels = |f: FaceId| (o.face_a[f], o.face_b[f]);
        if inner_is_b {
            assert_eq!(labels(face), (big, FaceId::NONE));
            assert_eq!(labels(hole), (big, FaceId::NONE));
        } else {
            assert_eq!(labels(face), (FaceId::NONE, big));
        }
        let c = o.common_mesh().expect("the small triangle is in common");
        assert_eq!((c.topology.vertex_count(), c.topology.face_count()), (3, 1));
        let mut got: Vec<Point3> = c.domain_positions.values().to_vec();
        got.sort_by(|x, y| x.partial_cmp(y).unwrap());
        assert_eq!(got, vec![[1.0, 1.0, 0.0], [1.0, 2.0, 0.0], [2.0, 1.0, 0.0]]);
    }
}

/// B inside the hole of an annulus A: B's outline is a second boundary of the hole,
/// which is covered by neither; nothing in common.
#[test]
fn plane_input_inside_a_hole() {
    // A: the square ring between [-3, 3]² and [-1, 1]², eight triangles.
    let p = vec![
        [-3.0, -3.0, 0.0],
        [3.0, -3.0, 0.0],
        [3.0, 3.0, 0.0],
        [-3.0, 3.0, 0.0],
        [-1.0, -1.0, 0.0],
        [1.0, -1.0, 0.0],
        [1.0, 1.0, 0.0],
        [-1.0, 1.0, 0.0],
    ];
    let mut faces = Vec::new();
    for i in 0..4u32 {
        let j = (i + 1) % 4;
        faces.push([i, j, 4 + j]);
        faces.push([i, 4 + j, 4 + i]);
    }
    let a = Mesh::from_triangles(p, &faces).expect("annulus");
    let b = tri([[-0.5, -0.5], [0.5, -0.5], [0.0, 0.5]]);
    let o = overlay_plane(&a, &b).expect("B in A's hole");
    // 11 vertices, 16 + 3 edges; faces: 8 + 1 (B) + hole + unbounded.
    assert_eq!((o.stats.vertices, o.stats.edges, o.stats.faces), (11, 19, 11));
    let (hole, face) = o.hole.expect("the hole of A has B's outline inside");
    assert_ne!(face, o.unbounded);
    for f in [hole, face, o.unbounded] {
        assert_eq!((o.face_a[f], o.face_b[f]), (FaceId::NONE, FaceId::NONE));
    }
    // The bounded faces: A's 8, B's 1, A's hole: each written once by `-o`.
    assert_eq!(o.bounded_faces().count(), 10);
    assert_eq!(o.common_mesh().err(), Some(OverlayError::NothingInCommon));
}

/// A flipped triangle on the sphere is rejected with a typed error.
#[test]
fn sphere_flipped_face_is_rejected() {
    let (p, good) = (common::AXES.to_vec(), common::OCTAHEDRON_FACES);
    let a = common::octahedron();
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
