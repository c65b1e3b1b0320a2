//! Errors of the overlay.

use crate::mesh::{FaceId, VertexId};

/// Why two inputs could not be overlaid.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum OverlayError {
    /// A coordinate the domain cannot take (NaN, z ≠ 0 in the plane, the zero direction).
    #[error("mesh {mesh}, vertex {vertex}: {reason}")]
    BadCoordinate {
        /// 'A' or 'B'.
        mesh: char,
        /// The vertex.
        vertex: VertexId,
        /// What is wrong.
        reason: &'static str,
    },
    /// Input that is not a triangle mesh.
    #[error("mesh {mesh} is not a triangle mesh (face {face} has more than 3 corners)")]
    NotTriangles {
        /// 'A' or 'B'.
        mesh: char,
        /// The face.
        face: FaceId,
    },
    /// A triangle that is not positively oriented in the domain (flipped or degenerate).
    #[error("mesh {mesh} is not an embedding in the {domain}: face {face} is {what}")]
    Flipped {
        /// 'A' or 'B'.
        mesh: char,
        /// "plane" or "sphere".
        domain: &'static str,
        /// The face.
        face: FaceId,
        /// "flipped" or "degenerate".
        what: &'static str,
    },
    /// An edge whose endpoints are antipodal (no unique minor arc).
    #[error("mesh {mesh}: edge {from}–{to} joins antipodal points")]
    AntipodalEdge {
        /// 'A' or 'B'.
        mesh: char,
        /// One endpoint.
        from: VertexId,
        /// The other.
        to: VertexId,
    },
    /// On the sphere: the triangles do not cover it exactly once.
    #[error("mesh {mesh} is not an embedding on the sphere: it covers the sphere {count} times")]
    CoverCount {
        /// 'A' or 'B'.
        mesh: char,
        /// How many faces contain a generic point.
        count: usize,
    },
    /// On the sphere: the mesh is not closed.
    #[error("mesh {mesh} is not closed: a sphere embedding needs a closed mesh")]
    NotClosed {
        /// 'A' or 'B'.
        mesh: char,
    },
    /// In the plane: the boundary is not a set of simple, disjoint polygons.
    #[error(
        "mesh {mesh} is not an embedding in the plane: its boundary edges {first} and {second} intersect"
    )]
    BoundaryNotSimple {
        /// 'A' or 'B'.
        mesh: char,
        /// One boundary edge, as its start vertex.
        first: VertexId,
        /// The other.
        second: VertexId,
    },
    /// The traversal met a configuration that a valid embedding cannot have (overlapping
    /// triangles the validation did not catch).
    #[error(
        "mesh {mesh} is not an embedding: the walk along an edge of the other mesh got lost near face {face}"
    )]
    Lost {
        /// 'A' or 'B' (the mesh walked through).
        mesh: char,
        /// Where the walk was.
        face: FaceId,
    },
    /// No face lies inside both inputs (planar inputs that do not overlap): there is no
    /// common mesh.
    #[error("the inputs have no face in common: their common mesh would be empty")]
    NothingInCommon,
    /// The result could not be formed as a subdivision: an input has a vertex on no edge,
    /// or a planar input could not be closed against the frame (never expected for valid
    /// embeddings; reported rather than returning a wrong mesh).
    #[error("the overlay is not a manifold subdivision: {0}")]
    NonManifoldResult(String),
}
