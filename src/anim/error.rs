//! Why an animation cannot be read, decomposed, encoded or decoded.

use std::path::PathBuf;

use crate::mesh::io::{LoadError, WriteError};
use crate::mesh::{MeshError, ShapeSetError};

/// Errors of the `anim` module. Each names what it refers to (a frame, a chunk, a file).
#[derive(Debug, thiserror::Error)]
pub enum AnimError {
    /// No frames were given.
    #[error("an animation needs at least one frame")]
    NoFrames,
    /// A frame file could not be read or its faces do not form a mesh.
    #[error("frame {frame}: {source}")]
    Load {
        /// 0-based position of the frame in the sequence.
        frame: usize,
        /// The cause.
        #[source]
        source: LoadError,
    },
    /// A frame has another vertex count than the first.
    #[error("frame {frame} ({}): {vertices} vertices, the first frame has {expected}", path.display())]
    VertexCount {
        /// 0-based position of the frame.
        frame: usize,
        /// Its file.
        path: PathBuf,
        /// Its vertex count.
        vertices: usize,
        /// The first frame's vertex count.
        expected: usize,
    },
    /// A frame has another connectivity than the first.
    #[error(
        "frame {frame} ({}): face {face} is {found}, the first frame has {expected}",
        path.display()
    )]
    Connectivity {
        /// 0-based position of the frame.
        frame: usize,
        /// Its file.
        path: PathBuf,
        /// 0-based index of the first differing face (triangle).
        face: usize,
        /// That face in this frame (`[a, b, c]`, or `missing`).
        found: String,
        /// That face in the first frame (`[a, b, c]`, or `missing`).
        expected: String,
    },
    /// The frames do not form a shape set.
    #[error(transparent)]
    ShapeSet(#[from] ShapeSetError),
    /// The topology is not a valid mesh.
    #[error("connectivity: {0}")]
    Mesh(#[source] MeshError),
    /// A parameter is out of range (bases, bits, error target, key weights, …).
    #[error("{0}")]
    Parameter(String),
    /// The singular value decomposition failed to converge.
    #[error("singular value decomposition did not converge")]
    Svd,
    /// An `.ssa` stream is malformed, truncated or corrupt.
    #[error("chunk {chunk} at byte {offset}: {message}")]
    Stream {
        /// The chunk's tag (`HEAD`, `MEAN`, `BASE 3`, …) or `file` for the file header.
        chunk: String,
        /// Byte offset of the chunk's start in the file.
        offset: usize,
        /// What is wrong.
        message: String,
    },
    /// A glTF file cannot be read as a sequence.
    #[error("{}: {message}", path.display())]
    Gltf {
        /// The file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
    /// Reading a file failed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// Writing a file failed.
    #[error(transparent)]
    Write(#[from] WriteError),
}

impl AnimError {
    /// A [`AnimError::Stream`] error.
    pub(crate) fn stream(chunk: impl Into<String>, offset: usize, message: impl Into<String>) -> Self {
        AnimError::Stream {
            chunk: chunk.into(),
            offset,
            message: message.into(),
        }
    }
}
