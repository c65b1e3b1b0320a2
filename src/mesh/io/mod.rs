//! Mesh file I/O: streaming readers for OFF, OBJ and PLY (ASCII and binary, both byte
//! orders), and atomic writers for OFF, OBJ, binary PLY and glTF 2.0 (with morph targets).
//!
//! # Reading
//! Every reader produces a [`Soup`] (positions and triangles, not yet validated as a
//! manifold); [`load`] then builds a [`Mesh`] with [`Mesh::from_triangles`], whose
//! validation is the single place that judges topology (index out of range, degenerate
//! faces, non-manifold edges, NaN coordinates, …). The readers only judge syntax, so each
//! error has one owner: a [`IoError`] carries a line number (text) or a byte offset
//! (binary PLY), a [`MeshError`] names the offending face or vertex.
//!
//! Readers work line by line (or record by record) on any [`BufRead`], so memory is the
//! size of the result, not of the file. The exception is OFF read from a path or from
//! bytes ([`read_soup`], [`load`], [`from_bytes`]): the file is read whole and parsed in
//! parallel chunks when it has the common layout, with the streaming reader as the
//! fallback that gives the same result or error ([`off::read_bytes`]); memory is then the
//! file plus the result. A header that announces more elements than the file can hold
//! never causes a large allocation: preallocation is capped by the input size (or by a
//! small constant when the size is unknown) and vectors grow only with data actually
//! read.
//!
//! Polygons with more than three corners are triangulated by a fan from their first
//! corner. That is only correct for convex planar polygons, so after all positions are
//! known each such polygon is checked with the exact kernel (planarity by
//! [`orient3d`](crate::kernel::space::orient3d), convexity by
//! [`orient2d`](crate::kernel::plane::orient2d) on an axis projection chosen so that the
//! polygon's plane projects bijectively). Any other polygon (a non-planar quad, a
//! non-convex face) is triangulated by exact ear clipping in the first axis projection
//! where it is simple, the one dropping the largest component of its Newell normal
//! first; its triangles take the places of its fan, and [`ReadReport::ear_clipped_faces`]
//! counts such faces. A polygon simple in no axis projection (a bow-tie) is refused with
//! [`IoError::NotSimplePolygon`]; with [`FacePolicy::Strict`] every polygon that is not
//! convex and planar is refused with [`IoError::Polygon`]. Both name the face and its
//! line.
//!
//! # Writing
//! Writers go through a temporary file in the target's directory that is renamed over the
//! target only after everything was written, so a failed write never leaves a
//! partial file behind (see [`mod@write`]).

mod ear_clip;
pub mod gltf;
mod lex;
pub mod obj;
pub mod off;
pub mod ply;
mod polygon;
mod unreferenced;
pub mod write;

use crate::kernel::Point3;
use crate::mesh::{Mesh, MeshError};
use std::fmt;
use std::io::BufRead;
use std::path::{Path, PathBuf};

pub use gltf::{
    write_gltf, write_gltf_instances, write_gltf_with, GltfInstance, GltfMesh, Interpolation, WeightAnimation,
};
pub use polygon::{FacePolicy, PolygonDefect};
pub use unreferenced::VertexRemap;
pub use write::{
    save, save_in_input_numbering, save_polygons, save_positions, write_obj, write_off, write_off_with_faces,
    write_ply, OffFaces, WriteError,
};

/// Positions and triangles as read from a file, before topological validation.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Soup {
    /// One position per vertex, in file order. Values are exactly as parsed (NaN and
    /// infinities included; [`Mesh::from_triangles`] rejects them).
    pub positions: Vec<Point3>,
    /// Triangles with 0-based vertex indices (not checked against `positions`). A
    /// polygon of `n` corners `c0 … c(n−1)` becomes `n − 2` triangles in place of the
    /// polygon in file order: the fan `(c0, ci, ci+1)` when it is convex and planar, else
    /// its ear clipping (see the module doc). (So when a file has
    /// polygons, a [`MeshError`] from the mesh builder counts triangles, not file faces.)
    pub triangles: Vec<[u32; 3]>,
}

/// How to read a mesh file: the choices a caller has beyond the format.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ReadOptions {
    /// What to do with polygon faces that are not convex and planar.
    pub faces: FacePolicy,
    /// [`load_with`] only: drop vertices that no face uses (see [`VertexRemap`]) instead
    /// of refusing the mesh as not a manifold. Soups always keep every vertex.
    pub drop_unreferenced_vertices: bool,
}

/// What reading did to the file's faces besides parsing them, for callers that tell
/// their users (the command line warns).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct ReadReport {
    /// Polygon faces that were not convex and planar and were triangulated by ear
    /// clipping instead of a fan.
    pub ear_clipped_faces: usize,
}

/// Where in the input something was found: a line of a text file, or a byte offset into
/// a binary one.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Location {
    /// 1-based line number.
    Line(usize),
    /// 0-based byte offset from the start of the input.
    Byte(u64),
}

impl fmt::Display for Location {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Location::Line(l) => write!(f, "line {l}"),
            Location::Byte(b) => write!(f, "byte {b}"),
        }
    }
}

/// Why a mesh file could not be parsed.
#[derive(Debug, thiserror::Error)]
pub enum IoError {
    /// The operating system failed to read.
    #[error(transparent)]
    Io(#[from] std::io::Error),
    /// A text file (or the text header of a PLY file) is malformed at `line`.
    #[error("line {line}: {message}")]
    Parse {
        /// 1-based line number (for an unexpected end of file: the number of lines read).
        line: usize,
        /// What is wrong.
        message: String,
    },
    /// A binary PLY body is malformed.
    #[error("{element} {index} at byte {offset}: {message}")]
    Binary {
        /// The PLY element being read (e.g. `face`).
        element: String,
        /// 0-based index of the record within its element.
        index: u64,
        /// Byte offset from the start of the file where the problem was found.
        offset: u64,
        /// What is wrong.
        message: String,
    },
    /// A polygon that fan triangulation cannot represent faithfully.
    #[error(
        "{at}: face {face} ({corners} corners) is {defect}; only convex planar polygons are \
         triangulated (by a fan from their first corner)"
    )]
    Polygon {
        /// 0-based face index in the file.
        face: usize,
        /// Where the face is.
        at: Location,
        /// Its number of corners.
        corners: usize,
        /// What is wrong with it.
        defect: PolygonDefect,
    },
    /// A polygon that is not simple in any axis projection, so no triangulation of it
    /// can be decided on reading.
    #[error(
        "{at}: face {face} ({corners} corners) is not a simple polygon in any axis-plane \
         projection (its edges cross or touch), so it cannot be triangulated"
    )]
    NotSimplePolygon {
        /// 0-based face index in the file.
        face: usize,
        /// Where the face is.
        at: Location,
        /// Its number of corners.
        corners: usize,
    },
    /// A face lists the same vertex more than once.
    #[error("{at}: face {face} lists vertex {vertex} more than once")]
    RepeatedCorner {
        /// 0-based face index in the file.
        face: usize,
        /// Where the face is.
        at: Location,
        /// The repeated 0-based vertex index.
        vertex: u32,
    },
    /// The file name has no extension that names a supported format.
    #[error("unknown mesh format {extension:?}: expected .off, .obj or .ply")]
    UnknownFormat {
        /// The extension found (empty if none).
        extension: String,
    },
}

/// Why [`load`] failed: reading (with the path) or building the mesh (with the path).
#[derive(Debug, thiserror::Error)]
pub enum LoadError {
    /// The file could not be read or parsed.
    #[error("{}: {source}", path.display())]
    Io {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: IoError,
    },
    /// The file parsed, but its faces do not form a valid mesh.
    #[error("{}: {source}", path.display())]
    Mesh {
        /// The file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: MeshError,
    },
}

/// A readable mesh file format.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Format {
    /// Object File Format (`.off`), including the `C`/`N`/`ST` variants.
    Off,
    /// Wavefront OBJ (`.obj`).
    Obj,
    /// Stanford PLY (`.ply`), ASCII or binary.
    Ply,
}

impl Format {
    /// The format named by the extension of `path` (case-insensitive).
    ///
    /// # Errors
    /// [`IoError::UnknownFormat`] for any other extension.
    pub fn from_path(path: &Path) -> Result<Format, IoError> {
        let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("");
        match ext.to_ascii_lowercase().as_str() {
            "off" => Ok(Format::Off),
            "obj" => Ok(Format::Obj),
            "ply" => Ok(Format::Ply),
            _ => Err(IoError::UnknownFormat {
                extension: ext.to_string(),
            }),
        }
    }
}

/// Reads a mesh file of `format` from a buffered reader.
///
/// # Errors
/// [`IoError`] for malformed input or a failed read.
pub fn read_from<R: BufRead>(format: Format, reader: R) -> Result<Soup, IoError> {
    read_hinted(format, reader, None, &ReadOptions::default()).map(|(soup, _)| soup)
}

/// Reads a mesh file of `format` held in memory (used by the fuzz targets).
///
/// # Errors
/// [`IoError`] for malformed input.
pub fn from_bytes(format: Format, bytes: &[u8]) -> Result<Soup, IoError> {
    from_bytes_with(format, bytes, &ReadOptions::default()).map(|(soup, _)| soup)
}

/// [`from_bytes`] with explicit [`ReadOptions`], also returning the [`ReadReport`].
///
/// # Errors
/// [`IoError`] for malformed input.
pub fn from_bytes_with(
    format: Format,
    bytes: &[u8],
    options: &ReadOptions,
) -> Result<(Soup, ReadReport), IoError> {
    match format {
        Format::Off => off::read_bytes_with(bytes, options),
        _ => read_hinted(format, bytes, Some(bytes.len() as u64), options),
    }
}

/// Reads an OFF file from a buffered reader; see [`off`].
///
/// # Errors
/// [`IoError`] for malformed input or a failed read.
pub fn read_off_from<R: BufRead>(reader: R) -> Result<Soup, IoError> {
    off::read(reader, None)
}

/// Reads an OBJ file from a buffered reader; see [`obj`].
///
/// # Errors
/// [`IoError`] for malformed input or a failed read.
pub fn read_obj_from<R: BufRead>(reader: R) -> Result<Soup, IoError> {
    obj::read(reader, None)
}

/// Reads a PLY file (ASCII or binary) from a buffered reader; see [`ply`].
///
/// # Errors
/// [`IoError`] for malformed input or a failed read.
pub fn read_ply_from<R: BufRead>(reader: R) -> Result<Soup, IoError> {
    ply::read(reader, None)
}

fn read_hinted<R: BufRead>(
    format: Format,
    reader: R,
    size: Option<u64>,
    options: &ReadOptions,
) -> Result<(Soup, ReadReport), IoError> {
    match format {
        Format::Off => off::read_with(reader, size, options),
        Format::Obj => obj::read_with(reader, size, options),
        Format::Ply => ply::read_with(reader, size, options),
    }
}

/// Reads the mesh file at `path` (format by extension, case-insensitive) into a soup.
///
/// # Errors
/// [`LoadError::Io`] with the path.
pub fn read_soup(path: impl AsRef<Path>) -> Result<Soup, LoadError> {
    read_soup_with(path, &ReadOptions::default()).map(|(soup, _)| soup)
}

/// [`read_soup`] with explicit [`ReadOptions`], also returning the [`ReadReport`].
///
/// # Errors
/// [`LoadError::Io`] with the path.
pub fn read_soup_with(
    path: impl AsRef<Path>,
    options: &ReadOptions,
) -> Result<(Soup, ReadReport), LoadError> {
    let path = path.as_ref();
    let wrap = |source: IoError| LoadError::Io {
        path: path.to_path_buf(),
        source,
    };
    let format = Format::from_path(path).map_err(wrap)?;
    if format == Format::Off {
        let bytes = std::fs::read(path).map_err(|e| wrap(e.into()))?;
        return off::read_bytes_with(&bytes, options).map_err(wrap);
    }
    let file = std::fs::File::open(path).map_err(|e| wrap(e.into()))?;
    let size = file.metadata().ok().map(|m| m.len());
    let reader = std::io::BufReader::with_capacity(1 << 16, file);
    read_hinted(format, reader, size, options).map_err(wrap)
}

/// Reads the mesh file at `path` and builds a validated [`Mesh`] from it.
///
/// # Errors
/// [`LoadError::Io`] when the file cannot be read or parsed, [`LoadError::Mesh`] when its
/// faces do not form a valid oriented manifold (both name the path).
pub fn load(path: impl AsRef<Path>) -> Result<Mesh, LoadError> {
    let path = path.as_ref();
    let soup = read_soup(path)?;
    Mesh::from_triangles(soup.positions, &soup.triangles).map_err(|source| LoadError::Mesh {
        path: path.to_path_buf(),
        source,
    })
}

/// A mesh read by [`load_with`], with what reading did to the file.
#[derive(Clone, Debug)]
pub struct Loaded {
    /// The validated mesh.
    pub mesh: Mesh,
    /// What happened to the faces.
    pub report: ReadReport,
    /// When unreferenced vertices were dropped: the map from mesh vertices back to the
    /// file's numbering. `None` when the mesh has the file's vertices unchanged.
    pub remap: Option<VertexRemap>,
}

/// [`load`] with explicit [`ReadOptions`]: how polygon faces are read and whether
/// unreferenced vertices are dropped.
///
/// # Errors
/// As [`load`]. A triangle referring past the vertex list is reported in the file's
/// numbering (nothing is dropped then).
pub fn load_with(path: impl AsRef<Path>, options: &ReadOptions) -> Result<Loaded, LoadError> {
    let path = path.as_ref();
    let (mut soup, report) = read_soup_with(path, options)?;
    let remap = if options.drop_unreferenced_vertices {
        soup.drop_unreferenced_vertices()
    } else {
        None
    };
    let mesh = Mesh::from_triangles(soup.positions, &soup.triangles).map_err(|source| LoadError::Mesh {
        path: path.to_path_buf(),
        source,
    })?;
    Ok(Loaded { mesh, report, remap })
}

/// How many elements to reserve for `count` announced items of at least `min_bytes`
/// each: never more than the input could hold, and a small constant when the input size
/// is unknown, so that a lying header cannot force a huge allocation.
pub(crate) fn capped_capacity(count: u64, min_bytes: u64, size: Option<u64>) -> usize {
    const UNKNOWN_SIZE_CAP: u64 = 1 << 16;
    let limit = match size {
        Some(s) => s / min_bytes.max(1),
        None => UNKNOWN_SIZE_CAP,
    };
    usize::try_from(count.min(limit)).unwrap_or(0)
}
