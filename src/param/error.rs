//! Errors of parameterization.

use crate::mesh::operators::Weights;
use crate::mesh::{FaceId, VertexId};
use crate::sparse::SparseError;

/// Why a parameterization could not be computed. Each variant names the offending element
/// or invariant.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ParamError {
    /// The mesh is not of the topological type the domain needs.
    #[error(
        "wrong topology: expected {expected}, but the mesh has Euler characteristic {euler}, \
         {boundary_loops} boundary loop(s) and {components} component(s)"
    )]
    WrongTopology {
        /// χ = V − E + F.
        euler: i64,
        /// Number of boundary loops.
        boundary_loops: usize,
        /// Number of connected components.
        components: usize,
        /// What the domain needs, in words.
        expected: &'static str,
    },
    /// A face is not a triangle.
    #[error("face {face} has {corners} corners; parameterization needs a triangle mesh")]
    NotTriangleMesh {
        /// The face.
        face: FaceId,
        /// Its corner count.
        corners: usize,
    },
    /// Positions or fixed positions do not match the topology's vertex count.
    #[error("{given} values given for a topology of {vertices} vertices")]
    CountMismatch {
        /// Number of values.
        given: usize,
        /// Number of vertices.
        vertices: usize,
    },
    /// The boundary has zero total length, so it cannot be spread over the circle.
    #[error("the boundary loop has zero length")]
    DegenerateBoundary,
    /// A boundary vertex was left free in a fixed-boundary solve.
    #[error("boundary vertex {vertex} has no fixed position")]
    FreeBoundaryVertex {
        /// The vertex.
        vertex: VertexId,
    },
    /// A fixed position or a weight is not finite (a degenerate triangle makes cotangent or
    /// mean-value weights infinite).
    #[error("non-finite weight or position at vertex {vertex} (degenerate triangle nearby?)")]
    NonFinite {
        /// The vertex whose row is affected.
        vertex: VertexId,
    },
    /// The sparse factorization failed (singular system).
    #[error("sparse {solver} factorization failed: {source}")]
    Solver {
        /// "Cholesky" or "LU".
        solver: &'static str,
        /// What the solver found.
        #[source]
        source: SparseError,
    },
    /// The result has triangles that are not positively oriented and the flip policy was
    /// [`FlipPolicy::Error`](super::FlipPolicy::Error).
    #[error("{count} triangle(s) flipped or degenerate with {weights} weights (first: {first:?})")]
    Flipped {
        /// The weights that produced them.
        weights: Weights,
        /// How many faces are not positively oriented.
        count: usize,
        /// The first few of them.
        first: Vec<FaceId>,
    },
}
