//! Exact map overlay of two embedded triangulations (thesis §3.2–3.6).
//!
//! Given two triangle meshes embedded in the same domain — the plane (z = 0) or the
//! sphere (vertex coordinates are directions) — [`overlay_plane`] and
//! [`overlay_sphere`] compute the subdivision whose faces are the non-empty
//! intersections of a face of A and a face of B, with the [`Provenance`] of every vertex
//! in both inputs. [`Overlay::common_mesh`] triangulates the faces inside both inputs:
//! the common mesh K of a morph, whose geometries V0, V1 come from A's and B's 3-D
//! positions through the provenance.
//!
//! # Algorithm
//! Coherent traversal (Alexa 2000): every edge of A is traced through B starting from
//! a location already known, reporting its crossings in order along the edge; then B
//! through A likewise. A's vertices are visited in id order, which for spatially
//! numbered inputs (both are renumbered in Z-order when their ids are scattered) is one
//! common spatial order: A's and B's walks then sweep both meshes, and the pieces they
//! create, in step, which keeps large overlays cache-friendly. A vertex with no located
//! neighbour is found by walking to it from the one located last (jump and walk); these
//! walks share a budget of two steps per vertex, and once it is spent such a vertex
//! waits until an edge reaches it, so no numbering can make the traversal slow. Every
//! decision is an exact orientation predicate on input points ([`Domain::orient`]), so
//! degeneracies (shared vertices, vertices on edges, overlapping edges, identical
//! meshes) are resolved exactly and consistently. Total work is O(n + k) for n input
//! elements and k crossings, with no search structure. The traversal is written once,
//! generic over [`Domain`].
//!
//! # Example
//! ```
//! use shapespace::mesh::Mesh;
//! use shapespace::overlay::overlay_plane;
//! // Two triangulations of the unit square, split along different diagonals.
//! let p = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
//! let a = Mesh::from_triangles(p.clone(), &[[0, 1, 2], [0, 2, 3]]).unwrap();
//! let b = Mesh::from_triangles(p, &[[0, 1, 3], [1, 2, 3]]).unwrap();
//! let o = overlay_plane(&a, &b).unwrap();
//! // The diagonals cross once: 5 vertices, 8 edges, 4 bounded faces + the outer one.
//! assert_eq!((o.stats.vertices, o.stats.edges, o.stats.faces), (5, 8, 5));
//! assert_eq!(o.common_mesh().unwrap().topology.face_count(), 4);
//! ```

use crate::embed::{EmbeddingDefect, SphereEmbedding};
use crate::mesh::Input;
mod build;
mod common;
pub(crate) mod domain;
mod error;
mod frame;
mod provenance;
mod walk;

pub use common::CommonMesh;
pub use domain::{Domain, Plane, Sphere};
pub use error::{FaceDefect, OverlayError, Subdivision};
pub use provenance::{Location, Provenance};

use crate::kernel::Point3;
use crate::mesh::{FaceData, FaceId, Mesh, Topology, VertexData, VertexId};
use walk::{Loc, Walker};

/// Counts and costs of one overlay (the `--stats` JSON of `shapespace overlay`).
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct OverlayStats {
    /// Vertices of the subdivision.
    pub vertices: usize,
    /// Edges of the subdivision.
    pub edges: usize,
    /// Faces of the subdivision; in the plane the unbounded face counts once (as in an
    /// arrangement), uncovered holes count as faces.
    pub faces: usize,
    /// Proper crossings of an edge of A with an edge of B.
    pub crossings: usize,
    /// Predicate evaluations that needed the exact path.
    pub exact_fallbacks: u64,
    /// Predicate evaluations in total.
    pub predicate_calls: u64,
    /// Wall time of the overlay (no I/O).
    pub seconds: f64,
}

/// The overlay subdivision of two embeddings.
#[derive(Clone, Debug)]
pub struct Overlay {
    /// The subdivision. Every half-edge has a face: in the plane the uncovered regions
    /// (holes and the unbounded face) are faces too, labelled [`FaceId::NONE`] in both
    /// inputs, so the topology has no boundary. Faces inside both inputs are convex.
    pub topology: Topology,
    /// Vertex positions in the domain (plane: z = 0; sphere: unit directions),
    /// constructed in floating point after every decision was made exactly.
    pub positions: VertexData<Point3>,
    /// Where each vertex lies in A and in B.
    pub provenance: VertexData<Provenance>,
    /// The face of A each face lies in ([`FaceId::NONE`] outside A, plane only).
    pub face_a: FaceData<FaceId>,
    /// The face of B each face lies in ([`FaceId::NONE`] outside B, plane only).
    pub face_b: FaceData<FaceId>,
    /// The unbounded face (plane; its boundary runs clockwise around everything), or
    /// [`FaceId::NONE`] on the sphere.
    pub unbounded: FaceId,
    /// When two planar inputs do not touch at all, one lies inside a face of the other
    /// (or beside it, in the unbounded face) and that face has two boundary cycles: the
    /// pair `(hole, face)` says the face `hole` (the clockwise outer cycle of one input)
    /// is a second boundary of `face`, and both are one face of the subdivision
    /// (`stats.faces` counts it once). `None` whenever the inputs touch, and on the sphere.
    pub hole: Option<(FaceId, FaceId)>,
    /// Counts and timing.
    pub stats: OverlayStats,
}

impl Overlay {
    /// Vertex positions (plane: z = 0; sphere: unit directions).
    pub fn vertex_positions(&self) -> Vec<Point3> {
        self.positions.values().to_vec()
    }

    /// Counts and timing.
    pub fn stats(&self) -> OverlayStats {
        self.stats
    }

    /// The bounded faces, each by its (counterclockwise) boundary cycle: every face but
    /// the unbounded one and the second cycle of a face with a hole. In the plane there
    /// are `stats.faces − 1` of them (covered or not), on the sphere `stats.faces`.
    pub fn bounded_faces(&self) -> impl Iterator<Item = FaceId> + '_ {
        let hole = self.hole.map_or(FaceId::NONE, |h| h.0);
        self.topology
            .faces()
            .filter(move |&f| f != self.unbounded && f != hole)
    }

    /// Writes the subdivision as a polygonal OFF: every vertex, and the bounded faces
    /// ([`Self::bounded_faces`]) as polygons.
    ///
    /// # Errors
    /// Any write error.
    pub fn write_off_to<W: std::io::Write>(&self, w: &mut W) -> std::io::Result<()> {
        let t = &self.topology;
        let faces: Vec<FaceId> = self.bounded_faces().collect();
        writeln!(w, "OFF")?;
        writeln!(w, "{} {} {}", t.vertex_count(), faces.len(), t.edge_count())?;
        for p in self.positions.values() {
            writeln!(w, "{:?} {:?} {:?}", p[0], p[1], p[2])?;
        }
        for f in faces {
            write!(w, "{}", t.face_halfedges(f).count())?;
            for v in t.face_vertices(f) {
                write!(w, " {}", v.index())?;
            }
            writeln!(w)?;
        }
        Ok(())
    }
}

/// Overlays two triangulations embedded in the plane (every z exactly 0).
///
/// # Errors
/// [`OverlayError`] when an input is not an embedding (a flipped or degenerate
/// triangle, a boundary that is not simple, not connected) or has a non-finite or
/// non-planar coordinate. Inputs may overlap, touch at single points, or not meet at
/// all: the result is the full subdivision either way (see [`Overlay::hole`]).
///
/// # Complexity
/// O(n + k) for n input elements and k crossings (the jump walks of the module doc take
/// at most 2n steps), plus O(b log b) for closing each input's b boundary edges against
/// a common frame.
pub fn overlay_plane(a: &Mesh, b: &Mesh) -> Result<Overlay, OverlayError> {
    let frame = frame::plane_frame(a, b);
    let (pa, pb) = rayon::join(
        || frame::prepare_plane(a, Input::A, frame),
        || frame::prepare_plane(b, Input::B, frame),
    );
    let (pa, pb) = (pa?, pb?);
    // Both closed meshes end with the same three frame corners: seed there.
    let fa = VertexId(pa.real_vertices as u32);
    let fb = VertexId(pb.real_vertices as u32);
    build::overlay(&pa, &pb, (fa, Loc::Vertex(fb)), (fb, Loc::Vertex(fa)))
}

/// Overlays two triangulations embedded on the sphere (coordinates are directions).
///
/// # Errors
/// [`OverlayError::NotASphereEmbedding`] when an input is not an embedding on the sphere
/// (not closed genus 0, a flipped or degenerate triangle, an edge with antipodal ends,
/// not covering the sphere exactly once), [`OverlayError::BadCoordinate`] for a zero or
/// non-finite direction.
///
/// # Complexity
/// O(n + k) for n input elements and k crossings (one O(n) point location per input
/// seeds the walks; the jump walks of the module doc take at most 2n steps, on random
/// 1M-vertex pairs about 0.2n).
pub fn overlay_sphere(a: &Mesh, b: &Mesh) -> Result<Overlay, OverlayError> {
    overlay_sphere_with(a, b, false)
}

/// [`overlay_sphere`] of two embeddings checked already: the inputs are not checked again.
///
/// # Errors
/// None in practice for valid embeddings; the same errors as [`overlay_sphere`] are kept for
/// the impossible cases (e.g. an [`OverlayError::NonManifoldResult`] from a kernel fault).
pub fn overlay_sphere_embeddings(a: &SphereEmbedding, b: &SphereEmbedding) -> Result<Overlay, OverlayError> {
    overlay_sphere_with(a.as_mesh(), b.as_mesh(), true)
}

fn overlay_sphere_with(a: &Mesh, b: &Mesh, checked: bool) -> Result<Overlay, OverlayError> {
    let (pa, pb) = rayon::join(
        || frame::prepare_sphere(a, Input::A, checked),
        || frame::prepare_sphere(b, Input::B, checked),
    );
    let (pa, pb) = (pa?, pb?);
    let seed = |x: &frame::Prepared<'_, Sphere>, y: &frame::Prepared<'_, Sphere>, name: Input| {
        let w = Walker::<Sphere> {
            topo: &y.topo,
            pos: &y.pos,
            name,
        };
        w.locate_brute_force(x.pos[0])
            .map(|l| (VertexId(0), l))
            .ok_or(OverlayError::NotASphereEmbedding {
                mesh: name,
                defect: EmbeddingDefect::CoverCount {
                    count: 0,
                    point: x.pos[0],
                },
            })
    };
    let (sa, sb) = rayon::join(|| seed(&pa, &pb, Input::B), || seed(&pb, &pa, Input::A));
    let (sa, sb) = (sa?, sb?);
    build::overlay(&pa, &pb, sa, sb)
}
