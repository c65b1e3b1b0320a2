//! Reading a key-frame sequence: frame files (OBJ/OFF/PLY) that share one connectivity,
//! or one glTF file with morph targets, as a [`ShapeSet`].
//!
//! Frames are taken in the order given (a shell glob sorts names, so `0001.obj …` works).
//! The first frame's faces are validated as a mesh; every other frame must have the same
//! face list, face by face, so a mismatch names the frame and its first differing face.

use std::path::Path;
use std::sync::Arc;

use super::error::AnimError;
use crate::kernel::Point3;
use crate::mesh::io::{ReadOptions, ReadReport};
use crate::mesh::sequence::show_face;
use crate::mesh::{read_same_connectivity_with, SequenceError, ShapeSet, Topology, VertexData};

/// Reads `paths` as the frames of one animation (names: the file stems). One path ending
/// in `.glb`/`.gltf` is read with [`super::gltf::read_gltf`].
///
/// # Errors
/// [`AnimError::NoFrames`]; [`AnimError::Load`] for a frame that cannot be read or (first
/// frame) whose faces are not a valid mesh; [`AnimError::VertexCount`] and
/// [`AnimError::Connectivity`] for a frame that does not match the first.
pub fn read_frames<P: AsRef<Path> + Sync>(paths: &[P]) -> Result<ShapeSet, AnimError> {
    read_frames_with(paths, &ReadOptions::default()).map(|(frames, _)| frames)
}

/// [`read_frames`] with explicit [`ReadOptions`] for mesh files, also returning each
/// file's [`ReadReport`] (none for a glTF file).
///
/// # Errors
/// As [`read_frames`].
pub fn read_frames_with<P: AsRef<Path> + Sync>(
    paths: &[P],
    options: &ReadOptions,
) -> Result<(ShapeSet, Vec<ReadReport>), AnimError> {
    if let [one] = paths {
        if super::gltf::is_gltf(one.as_ref()) {
            return super::gltf::read_gltf(one.as_ref()).map(|frames| (frames, Vec::new()));
        }
    }
    read_same_connectivity_with(paths, options).map_err(|e| match e {
        SequenceError::Empty => AnimError::NoFrames,
        SequenceError::Load { index, source } => AnimError::Load { frame: index, source },
        SequenceError::VertexCount {
            index,
            path,
            vertices,
            expected,
        } => AnimError::VertexCount {
            frame: index,
            path,
            vertices,
            expected,
        },
        SequenceError::Connectivity {
            index,
            path,
            face,
            found,
            expected,
        } => AnimError::Connectivity {
            frame: index,
            path,
            face,
            found: show_face(found),
            expected: show_face(expected),
        },
        SequenceError::Shapes(e) => AnimError::from(e),
    })
}

/// The frames of `set` as one `PathBuf`-free list of positions, for callers that build
/// frames in memory: a set of `frames` on `topology`, named `0001`, `0002`, ….
///
/// # Errors
/// As [`ShapeSet::new`].
pub fn from_frames(topology: Arc<Topology>, frames: Vec<Vec<Point3>>) -> Result<ShapeSet, AnimError> {
    let names = (1..=frames.len()).map(|i| format!("{i:04}")).collect();
    let geometries = frames.into_iter().map(VertexData::from_vec).collect();
    Ok(ShapeSet::new(topology, names, geometries)?)
}
