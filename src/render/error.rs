//! Why an image could not be drawn or written.

use crate::mesh::io::WriteError;
use crate::mesh::MeshError;

/// Errors of [`super::mesh_png`], [`super::strip_png`] and friends.
#[derive(Debug, thiserror::Error)]
pub enum RenderError {
    /// The positions do not fit the topology, or a coordinate is not finite.
    #[error("invalid geometry")]
    Mesh(#[from] MeshError),
    /// Some axis spans more than the largest finite `f64`, so the camera cannot be fitted.
    #[error("coordinates along axis {axis} span more than the f64 range")]
    CoordinateRange {
        /// The axis (0 = x, 1 = y, 2 = z).
        axis: usize,
    },
    /// A strip needs at least one frame.
    #[error("a strip needs at least one frame")]
    NoFrames,
    /// Width, height or supersampling out of range.
    #[error("bad image size: {message}")]
    BadSize {
        /// What is wrong.
        message: String,
    },
    /// Writing the PNG failed (the target is unchanged).
    #[error("cannot write the image")]
    Write(#[from] WriteError),
    /// Encoding the PNG in memory failed.
    #[error("cannot encode the image as PNG")]
    Encode(#[source] std::io::Error),
}
