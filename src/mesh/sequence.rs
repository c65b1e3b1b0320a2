//! Reading several mesh files that share one connectivity (key frames, the bases of a
//! space) as one [`ShapeSet`]: the first file's faces are validated as a mesh, and every
//! other file must have the same vertex count and the same face list, face by face, so
//! that a mismatch names the file and its first differing face.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use rayon::prelude::*;

use super::io::{read_soup_with, LoadError, ReadOptions, ReadReport};
use super::{ShapeSet, ShapeSetError, Topology, VertexData};

/// Why files do not make one shape set.
#[derive(Debug, thiserror::Error)]
pub enum SequenceError {
    /// No files were given.
    #[error("no files given")]
    Empty,
    /// A file could not be read, or (the first) its faces are not a valid mesh.
    #[error("file {index}: {source}")]
    Load {
        /// Position of the file in the list.
        index: usize,
        /// The cause (names the path).
        #[source]
        source: LoadError,
    },
    /// A file has another vertex count than the first.
    #[error("{}: {vertices} vertices, the first file has {expected}", path.display())]
    VertexCount {
        /// Position of the file in the list.
        index: usize,
        /// The file.
        path: PathBuf,
        /// Its vertex count.
        vertices: usize,
        /// The first file's.
        expected: usize,
    },
    /// A file's faces differ from the first file's.
    #[error("{}: face {face} differs from the first file's", path.display())]
    Connectivity {
        /// Position of the file in the list.
        index: usize,
        /// The file.
        path: PathBuf,
        /// The first differing face (0-based).
        face: usize,
        /// That face in this file (`None` past its end).
        found: Option<[u32; 3]>,
        /// That face in the first file (`None` past its end).
        expected: Option<[u32; 3]>,
    },
    /// The geometries do not form a shape set.
    #[error(transparent)]
    Shapes(#[from] ShapeSetError),
}

/// Where two face lists first differ: the face index, the other list's face and the
/// first list's face there (`None` past the end of a list).
pub type FaceDifference = (usize, Option<[u32; 3]>, Option<[u32; 3]>);

/// The first face at which two face lists differ; `None` when they are equal.
pub fn first_difference(first: &[[u32; 3]], other: &[[u32; 3]]) -> Option<FaceDifference> {
    let n = first.len().max(other.len());
    (0..n)
        .find(|&f| first.get(f) != other.get(f))
        .map(|f| (f, other.get(f).copied(), first.get(f).copied()))
}

/// Reads `paths` (OBJ, OFF or PLY, in parallel) as one shape set named by the file stems.
///
/// # Errors
/// [`SequenceError::Empty`]; [`SequenceError::Load`]; [`SequenceError::VertexCount`] or
/// [`SequenceError::Connectivity`] for the first file that differs from the first one.
pub fn read_same_connectivity<P: AsRef<Path> + Sync>(paths: &[P]) -> Result<ShapeSet, SequenceError> {
    read_same_connectivity_with(paths, &ReadOptions::default()).map(|(shapes, _)| shapes)
}

/// [`read_same_connectivity`] with explicit [`ReadOptions`], also returning each file's
/// [`ReadReport`] (in the order of `paths`).
///
/// # Errors
/// As [`read_same_connectivity`].
pub fn read_same_connectivity_with<P: AsRef<Path> + Sync>(
    paths: &[P],
    options: &ReadOptions,
) -> Result<(ShapeSet, Vec<ReadReport>), SequenceError> {
    if paths.is_empty() {
        return Err(SequenceError::Empty);
    }
    let (soups, reports): (Vec<_>, Vec<_>) = paths
        .par_iter()
        .enumerate()
        .map(|(index, p)| {
            read_soup_with(p.as_ref(), options).map_err(|source| SequenceError::Load { index, source })
        })
        .collect::<Result<Vec<_>, _>>()?
        .into_iter()
        .unzip();
    let first = &soups[0];
    let topology = Topology::from_triangles(first.positions.len(), &first.triangles).map_err(|source| {
        SequenceError::Load {
            index: 0,
            source: LoadError::Mesh {
                path: paths[0].as_ref().to_path_buf(),
                source,
            },
        }
    })?;
    for (index, (soup, p)) in soups.iter().zip(paths).enumerate().skip(1) {
        let path = || p.as_ref().to_path_buf();
        if soup.positions.len() != first.positions.len() {
            return Err(SequenceError::VertexCount {
                index,
                path: path(),
                vertices: soup.positions.len(),
                expected: first.positions.len(),
            });
        }
        if let Some((face, found, expected)) = first_difference(&first.triangles, &soup.triangles) {
            return Err(SequenceError::Connectivity {
                index,
                path: path(),
                face,
                found,
                expected,
            });
        }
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
    Ok((ShapeSet::new(Arc::new(topology), names, geometries)?, reports))
}

/// A face as the messages print it: `[a, b, c]`, or `missing` past the end of a list.
pub fn show_face(face: Option<[u32; 3]>) -> String {
    face.map_or_else(|| "missing".to_string(), |t| format!("{t:?}"))
}
