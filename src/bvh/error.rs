//! Why a BVH could not be built or queried.

use crate::kernel::Point3;
use crate::mesh::{FaceId, MeshError};

/// Errors of [`super::TriangleBvh`] and the queries built on it.
#[derive(Debug, thiserror::Error)]
pub enum BvhError {
    /// The positions do not fit the topology, or a coordinate is not finite.
    #[error("invalid geometry")]
    Mesh(#[from] MeshError),
    /// A face is not a triangle.
    #[error("face {face} has {corners} corners; a BVH needs triangles")]
    NotTriangle {
        /// The offending face.
        face: FaceId,
        /// Its corner count.
        corners: usize,
    },
    /// Some axis spans more than the largest finite `f64` (its extent overflows), so
    /// coordinate differences cannot be formed.
    #[error("coordinates along axis {axis} span more than the f64 range")]
    CoordinateRange {
        /// The axis (0 = x, 1 = y, 2 = z).
        axis: usize,
    },
    /// A query point has a coordinate that is not finite.
    #[error("query point {point:?} is not finite")]
    QueryNotFinite {
        /// The query.
        point: Point3,
    },
    /// A query point is so far from the mesh that its coordinate differences overflow.
    #[error("query point {point:?} is too far from the mesh for f64 differences")]
    QueryOutOfRange {
        /// The query.
        point: Point3,
    },
}
