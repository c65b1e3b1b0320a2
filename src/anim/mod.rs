//! Animations in shape space (thesis chapter 7): a key-frame animation on one
//! connectivity is a set of points in a shape space.
//!
//! - `sequence`: frames from files (one connectivity, a mismatch names frame and face);
//! - [`normalize`]: per-frame affine normalization to centroid and principal axes;
//! - [`pca`]: PCA by thin SVD, of shapes or of vertex trajectories, reconstruction from k;
//! - [`quantize`], [`predict`], [`coder`], [`faces`], [`stream`]: the progressive `.ssa`
//!   stream (quantization by importance, prediction where it pays, adaptive arithmetic
//!   coding, per-chunk checksums); [`compress`](fn@compress) makes the choices;
//! - [`metrics`], [`report`]: KG and maximum error, bpvf, curves and their PNG plot;
//! - [`gltf`]: export as morph targets with a weight animation, and import;
//! - [`curve`]: animations as Catmull–Rom curves through a space of base shapes.
//!
//! Layer: uses `mesh` and `kernel` only.

pub mod coder;
pub(crate) mod compress;
pub mod curve;
mod error;
pub mod faces;
pub mod gltf;
pub mod metrics;
pub mod normalize;
pub mod pca;
pub mod predict;
pub mod quantize;
pub mod report;
pub(crate) mod sequence;
pub mod stream;

pub use compress::{compress, decompress, Analysis, Compressed, Options, Quality};
pub use error::AnimError;
pub use pca::Layout;
pub use sequence::{read_frames, read_frames_with};
