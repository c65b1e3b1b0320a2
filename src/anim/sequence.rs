//! Reading a key-frame sequence: frame files (OBJ/OFF/PLY) that share one connectivity,
//! or one glTF file with morph targets, as a [`ShapeSet`].
//!
//! Frames are taken in the order given (a shell glob sorts names, so `0001.obj …` works).
//! The first frame's faces are validated as a mesh; every other frame must have the same
//! face list, face by face, so a mismatch names the frame and its first differing face.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use rayon::prelude::*;

use super::error::AnimError;
use crate::kernel::Point3;
use crate::mesh::io::{read_soup, Soup};
use crate::mesh::{ShapeSet, Topology, VertexData};

/// Reads `paths` as the frames of one animation (names: the file stems). One path ending
/// in `.glb`/`.gltf` is read with [`super::gltf::read_gltf`].
///
/// # Errors
/// [`AnimError::NoFrames`]; [`AnimError::Load`] for a frame that cannot be read or (first
/// frame) whose faces are not a valid mesh; [`AnimError::VertexCount`] and
/// [`AnimError::Connectivity`] for a frame that does not match the first.
pub fn read_frames<P: AsRef<Path> + Sync>(paths: &[P]) -> Result<ShapeSet, AnimError> {
    if let [one] = paths {
        if super::gltf::is_gltf(one.as_ref()) {
            return super::gltf::read_gltf(one.as_ref());
        }
    }
    if paths.is_empty() {
        return Err(AnimError::NoFrames);
    }
    let soups: Vec<Soup> = paths
        .par_iter()
        .enumerate()
        .map(|(frame, p)| read_soup(p.as_ref()).map_err(|source| AnimError::Load { frame, source }))
        .collect::<Result<_, _>>()?;
    let first = &soups[0];
    let topology = Topology::from_triangles(first.positions.len(), &first.triangles).map_err(|source| {
        AnimError::Load {
            frame: 0,
            source: crate::mesh::io::LoadError::Mesh {
                path: paths[0].as_ref().to_path_buf(),
                source,
            },
        }
    })?;
    for (frame, soup) in soups.iter().enumerate().skip(1) {
        check_frame(frame, paths[frame].as_ref(), first, soup)?;
    }
    let names = paths
        .iter()
        .map(|p| {
            p.as_ref()
                .file_stem()
                .map_or_else(String::new, |s| s.to_string_lossy().into_owned())
        })
        .collect();
    let geometries = soups
        .into_iter()
        .map(|s| VertexData::from_vec(s.positions))
        .collect();
    Ok(ShapeSet::new(Arc::new(topology), names, geometries)?)
}

/// Checks that `soup` (frame `frame`, read from `path`) has the vertex count and the face
/// list of `first`.
fn check_frame(frame: usize, path: &Path, first: &Soup, soup: &Soup) -> Result<(), AnimError> {
    if soup.positions.len() != first.positions.len() {
        return Err(AnimError::VertexCount {
            frame,
            path: path.to_path_buf(),
            vertices: soup.positions.len(),
            expected: first.positions.len(),
        });
    }
    let show = |t: Option<&[u32; 3]>| t.map_or_else(|| "missing".to_string(), |t| format!("{t:?}"));
    let n = first.triangles.len().max(soup.triangles.len());
    if let Some(face) = (0..n).find(|&f| first.triangles.get(f) != soup.triangles.get(f)) {
        return Err(AnimError::Connectivity {
            frame,
            path: path.to_path_buf(),
            face,
            found: show(soup.triangles.get(face)),
            expected: show(first.triangles.get(face)),
        });
    }
    Ok(())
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

/// `PathBuf`s of the frames `DIR/0001.obj …` for `count` frames (the layout
/// `anim decompress` writes).
pub fn frame_paths(dir: &Path, count: usize) -> Vec<PathBuf> {
    (1..=count).map(|i| dir.join(format!("{i:04}.obj"))).collect()
}
