//! Errors of the overlay.

use crate::embed::EmbeddingDefect;
use crate::mesh::{FaceId, Input, MeshError, VertexId};

/// Why two inputs could not be overlaid.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum OverlayError {
    /// A coordinate the domain cannot take (NaN, z ≠ 0 in the plane, the zero direction).
    #[error("mesh {mesh}, vertex {vertex}: {reason}")]
    BadCoordinate {
        /// Which input.
        mesh: Input,
        /// The vertex.
        vertex: VertexId,
        /// What is wrong.
        reason: &'static str,
    },
    /// Input that is not a triangle mesh.
    #[error("mesh {mesh} is not a triangle mesh (face {face} has more than 3 corners)")]
    NotTriangles {
        /// Which input.
        mesh: Input,
        /// The face.
        face: FaceId,
    },
    /// A triangle that is not positively oriented in the domain (flipped or degenerate).
    #[error("mesh {mesh} is not an embedding in the {domain}: face {face} is {what}")]
    Flipped {
        /// Which input.
        mesh: Input,
        /// "plane" or "sphere".
        domain: &'static str,
        /// The face.
        face: FaceId,
        /// Flipped or degenerate.
        what: FaceDefect,
    },
    /// On the sphere: the directions are not an embedding (not closed genus 0, a flipped
    /// or degenerate triangle — which includes an edge with antipodal ends — or a cover
    /// count other than 1), as [`crate::embed::check_sphere`] found.
    #[error("mesh {mesh} is not an embedding on the sphere: {defect}")]
    NotASphereEmbedding {
        /// Which input.
        mesh: Input,
        /// What the exact check found.
        #[source]
        defect: EmbeddingDefect,
    },
    /// In the plane: the boundary is not a set of simple, disjoint polygons.
    #[error(
        "mesh {mesh} is not an embedding in the plane: its boundary edges {first} and {second} intersect"
    )]
    BoundaryNotSimple {
        /// Which input.
        mesh: Input,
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
        /// A or B (the mesh walked through).
        mesh: Input,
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
    NonManifoldResult(#[source] Subdivision),
}

/// What is wrong with a triangle that should be positively oriented in the domain.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FaceDefect {
    /// Negatively oriented.
    Flipped,
    /// Its corners are collinear (plane) or on one great circle (sphere).
    Degenerate,
}

impl std::fmt::Display for FaceDefect {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            FaceDefect::Flipped => "flipped",
            FaceDefect::Degenerate => "degenerate",
        })
    }
}

/// Why the pieces of an overlay did not form a manifold subdivision.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum Subdivision {
    /// An input vertex without an edge (the traversal cannot reach it).
    #[error("an input has a vertex on no edge")]
    IsolatedVertex,
    /// A walk had to start from a vertex whose location was never found.
    #[error("a walk started at a vertex not located")]
    VertexNotLocated,
    /// A vertex of the result was never located in the other input.
    #[error("a vertex was not located")]
    Unlocated,
    /// Following next pointers did not return to the start.
    #[error("face cycles do not close")]
    OpenFaceCycle,
    /// A planar input could not be closed against the frame around both.
    #[error("closing mesh {mesh} against the frame failed: {source}")]
    Frame {
        /// Which input.
        mesh: Input,
        /// The topology's complaint.
        #[source]
        source: MeshError,
    },
    /// The common mesh's triangles do not form a valid topology.
    #[error("common mesh: {0}")]
    CommonMesh(#[source] MeshError),
}
