//! Why a drawing is not an embedding, as a value a caller can match on and an error that
//! names the first offending elements.

use crate::kernel::Point3;
use crate::mesh::{FaceId, VertexId};

/// How many offending faces a defect lists at most.
pub const MAX_LISTED: usize = 8;

/// Why a drawing is not an embedding. Names the first offending elements.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum EmbeddingDefect {
    /// Coordinates and topology disagree on the vertex count.
    #[error("{given} coordinates for a topology of {vertices} vertices")]
    CountMismatch {
        /// Number of coordinates.
        given: usize,
        /// Number of vertices.
        vertices: usize,
    },
    /// A face is not a triangle.
    #[error("face {face} is not a triangle")]
    NotTriangle {
        /// The face.
        face: FaceId,
    },
    /// A coordinate is NaN or infinite.
    #[error("vertex {vertex} has a non-finite coordinate")]
    NonFinite {
        /// The vertex.
        vertex: VertexId,
    },
    /// The mesh is not a disk (resp. sphere).
    #[error(
        "wrong topology for this domain: Euler characteristic {euler}, {boundary_loops} boundary loop(s), \
         {components} component(s)"
    )]
    WrongTopology {
        /// χ.
        euler: i64,
        /// Boundary loops.
        boundary_loops: usize,
        /// Components.
        components: usize,
    },
    /// Triangles that are clockwise or degenerate.
    #[error("{count} triangle(s) not positively oriented, first {faces:?}")]
    Flipped {
        /// How many.
        count: usize,
        /// The first [`MAX_LISTED`] of them, in face order.
        faces: Vec<FaceId>,
    },
    /// Two boundary edges meet other than at a shared endpoint (or an edge has length 0).
    #[error("boundary is not a simple polygon: edges {}–{} and {}–{} intersect", .edges[0].0, .edges[0].1, .edges[1].0, .edges[1].1)]
    BoundaryNotSimple {
        /// The two boundary edges (as vertex pairs in walk order).
        edges: [(VertexId, VertexId); 2],
    },
    /// A generic direction is covered by `count` ≠ 1 triangles.
    #[error("direction {point:?} is covered by {count} triangles (an embedding covers it once)")]
    CoverCount {
        /// Number of triangles containing `point`.
        count: usize,
        /// The direction.
        point: Point3,
    },
    /// No generic direction was found (every try lay on an arc's great circle).
    #[error("no generic test direction found in {tries} tries")]
    NoGenericPoint {
        /// Tries made.
        tries: usize,
    },
}
