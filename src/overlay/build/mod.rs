//! The overlay itself: trace both inputs through each other, then assemble the
//! half-edge subdivision from the ordered events (OVERLAY-NOTES steps 1–4).
//!
//! Vertices are A's, B's (merged where a walk found them coincident), and one per proper
//! crossing, keyed by the pair of edges. Each input edge is cut at its ordered events
//! into pieces; a piece lying on both an A-edge and a B-edge appears once. Around every
//! vertex the pieces are put in counterclockwise order by exact orientation tests on
//! input points: each piece leaves its vertex towards an input endpoint of the edge it
//! lies on (its *witness*), and at a crossing the two signs of the edges decide the
//! order. Faces then fall out of the `next` pointers. Coordinates are computed last.
//!
//! The two traces are independent and run in parallel; pieces are created in trace
//! order, so that consecutive overlay elements are near each other in the domain.
//!
//! One file per phase: `trace` (every edge of one input through the other), `vertices`
//! (the overlay's vertices, crossings numbered), `assemble` (pieces, rotation systems,
//! `next`, face cycles), `faces` (the plane's special faces, input face labels), `place`
//! (coordinates and provenance); this one drives them.

mod assemble;
mod faces;
mod place;
mod trace;
mod vertices;

use super::domain::Domain;
use super::frame::Prepared;
use super::walk::Loc;
use super::{Overlay, OverlayError, OverlayStats};
use crate::kernel::stats;
use crate::mesh::Input;
use crate::mesh::{FaceData, VertexData, VertexId};
use assemble::{assemble, Assembled};
use place::place;
use trace::trace_all;
use vertices::Vertices;

/// Computes the overlay of two prepared inputs, seeded with one location of each in
/// the other.
pub(crate) fn overlay<D: Domain>(
    a: &Prepared<'_, D>,
    b: &Prepared<'_, D>,
    seed_a: (VertexId, Loc),
    seed_b: (VertexId, Loc),
) -> Result<Overlay, OverlayError> {
    let clock = std::time::Instant::now();
    let before = stats::snapshot();
    let (ta, tb) = rayon::join(
        || trace_all(a, b, Input::B, seed_a),
        || trace_all(b, a, Input::A, seed_b),
    );
    let (ta, tb) = (ta?, tb?);

    let v = Vertices::number(a, b, &ta);
    let crossings = v.by_b.len();
    // Floating-point placement needs only the vertices: it runs beside the assembly.
    let ((positions, provenance), assembled) =
        rayon::join(|| place(a, b, &ta, &tb, &v), || assemble(a, b, &ta, &tb, &v));
    let Assembled {
        topology,
        face_a,
        face_b,
        faces,
    } = assembled?;

    // ---- counts -------------------------------------------------------------------------------
    let pred = stats::snapshot().since(before);
    let stats = OverlayStats {
        vertices: topology.vertex_count(),
        edges: topology.edge_count(),
        // Two planar inputs that do not touch leave one face with two boundary cycles.
        faces: topology.face_count() - usize::from(faces.hole.is_some()),
        crossings,
        exact_fallbacks: pred.exact_fallbacks,
        predicate_calls: pred.calls,
        seconds: clock.elapsed().as_secs_f64(),
    };
    Ok(Overlay {
        topology,
        positions: VertexData::from_vec(positions),
        provenance: VertexData::from_vec(provenance),
        face_a: FaceData::from_vec(face_a),
        face_b: FaceData::from_vec(face_b),
        unbounded: faces.unbounded,
        hole: faces.hole,
        stats,
    })
}
