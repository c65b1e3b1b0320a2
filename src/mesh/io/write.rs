//! Atomic writers: OFF, OBJ and binary little-endian PLY (and, in [`super::gltf`], glTF).
//!
//! Each `write_*` checks its input, writes to a temporary file in the target's directory
//! (same file system, so the final rename is atomic) and renames it over the target. On
//! any error the temporary file is removed and the target is untouched: no reader ever
//! sees a partial file. The file is not forced to disk first (no `fsync`: on an 8 MB OFF
//! here that took 5–6 ms, more than formatting the text), so what a *system crash* leaves
//! is the file system's choice (ext4, for one, writes a file's data before a rename that
//! replaces another file commits). The `write_*_to` functions write the same bytes to any
//! [`Write`] without the atomic dance.
//!
//! Text formats write coordinates as the shortest decimal that reads back to the same
//! `f64` (the digits of Rust's `{:?}`, by the `zmij` algorithm, which is several times
//! faster than `core::fmt`; large and small magnitudes use `e` notation, e.g. `1e-7`,
//! `1e+20`), and PLY writes `double`s, so reading a written file gives bit-identical
//! positions. Faces are written as the topology's corner loops (polygons stay polygons).
//! The text of large meshes is formatted in parallel chunks (rayon) and then written in
//! order.

use crate::kernel::Point3;
use crate::mesh::{Mesh, Topology, VertexData};
use std::fs::File;
use std::io::{self, BufWriter, Write};
use std::path::{Path, PathBuf};

/// Why a mesh could not be written.
#[derive(Debug, thiserror::Error)]
pub enum WriteError {
    /// The operating system failed (the target is unchanged).
    #[error("{}: {source}", path.display())]
    Io {
        /// The target file.
        path: PathBuf,
        /// The cause.
        #[source]
        source: io::Error,
    },
    /// The data cannot be written in this format (nothing was written).
    #[error("{}: {message}", path.display())]
    Invalid {
        /// The target file.
        path: PathBuf,
        /// What is wrong.
        message: String,
    },
}

impl WriteError {
    pub(crate) fn invalid(path: &Path, message: impl Into<String>) -> WriteError {
        WriteError::Invalid {
            path: path.to_path_buf(),
            message: message.into(),
        }
    }
}

/// Runs `write` on a buffered temporary file beside `path`, then renames it to `path`.
pub(crate) fn atomically(
    path: &Path,
    write: impl FnOnce(&mut BufWriter<&File>) -> io::Result<()>,
) -> Result<(), WriteError> {
    let wrap = |source: io::Error| WriteError::Io {
        path: path.to_path_buf(),
        source,
    };
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let tmp = tempfile::Builder::new()
        .prefix(".shapespace-")
        .suffix(".tmp")
        .tempfile_in(dir)
        .map_err(wrap)?;
    {
        let mut w = BufWriter::with_capacity(1 << 16, tmp.as_file());
        write(&mut w).map_err(wrap)?;
        w.flush().map_err(wrap)?;
    }
    // Temporary files are created private (0600); a mesh file is an ordinary file.
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        tmp.as_file()
            .set_permissions(std::fs::Permissions::from_mode(0o644))
            .map_err(wrap)?;
    }
    tmp.persist(path).map_err(|e| wrap(e.error))?;
    Ok(())
}

/// Checks that `positions` fits `topology`.
/// Checks the counts, then writes `path` atomically with `body`.
fn write_checked(
    path: &Path,
    topology: &Topology,
    positions: &VertexData<Point3>,
    body: impl FnOnce(&mut BufWriter<&File>, &Topology, &VertexData<Point3>) -> io::Result<()>,
) -> Result<(), WriteError> {
    check_counts(path, topology, positions)?;
    atomically(path, |w| body(w, topology, positions))
}

pub(crate) fn check_counts(
    path: &Path,
    topology: &Topology,
    positions: &VertexData<Point3>,
) -> Result<(), WriteError> {
    check_vertex_count(path, topology.vertex_count(), positions)
}

fn check_vertex_count(
    path: &Path,
    vertices: usize,
    positions: &VertexData<Point3>,
) -> Result<(), WriteError> {
    if positions.len() != vertices {
        return Err(WriteError::invalid(
            path,
            format!(
                "{} positions given for a topology of {vertices} vertices",
                positions.len()
            ),
        ));
    }
    Ok(())
}

fn mismatch(topology: &Topology, positions: &VertexData<Point3>) -> io::Result<()> {
    if positions.len() != topology.vertex_count() {
        return Err(io::Error::new(
            io::ErrorKind::InvalidInput,
            format!(
                "{} positions given for a topology of {} vertices",
                positions.len(),
                topology.vertex_count()
            ),
        ));
    }
    Ok(())
}

/// Writes an OFF file atomically: every face as its corner loop.
///
/// # Errors
/// [`WriteError::Invalid`] if `positions` does not fit `topology`; [`WriteError::Io`].
pub fn write_off(
    path: impl AsRef<Path>,
    topology: &Topology,
    positions: &VertexData<Point3>,
) -> Result<(), WriteError> {
    write_checked(path.as_ref(), topology, positions, |w, t, p| {
        write_off_to(w, t, p)
    })
}

/// Writes OFF to `w`.
///
/// # Errors
/// `InvalidInput` if `positions` does not fit `topology`; any write error.
pub fn write_off_to<W: Write>(
    w: &mut W,
    topology: &Topology,
    positions: &VertexData<Point3>,
) -> io::Result<()> {
    mismatch(topology, positions)?;
    write_off_sections(w, &OffFaces::new(topology), positions)
}

/// The face section of an OFF file (and the counts of its header), formatted ahead of
/// time. It depends on the topology only, so a caller that has the topology long before
/// the positions (a parameterization waiting for its solve) can format it in the
/// meantime and then write with [`write_off_with_faces`].
#[derive(Clone, Debug)]
pub struct OffFaces {
    vertices: usize,
    faces: usize,
    edges: usize,
    chunks: Vec<Vec<u8>>,
}

impl OffFaces {
    /// Formats the faces of `topology` (in parallel chunks).
    pub fn new(topology: &Topology) -> OffFaces {
        Self::with_chunks(topology, face_text(topology, FaceStyle::Off))
    }

    /// Formats the faces of `topology` on the calling thread alone: for a caller whose
    /// other threads are busy with work that should not be slowed down.
    pub fn on_this_thread(topology: &Topology) -> OffFaces {
        let chunks = (0..topology.face_count())
            .step_by(CHUNK)
            .map(|start| face_chunk(topology, FaceStyle::Off, start))
            .collect();
        Self::with_chunks(topology, chunks)
    }

    fn with_chunks(topology: &Topology, chunks: Vec<Vec<u8>>) -> OffFaces {
        OffFaces {
            vertices: topology.vertex_count(),
            faces: topology.face_count(),
            edges: topology.edge_count(),
            chunks,
        }
    }
}

/// [`write_off`] with the face section formatted beforehand: the same bytes.
///
/// # Errors
/// [`WriteError::Invalid`] if `positions` does not fit the topology `faces` was made
/// from; [`WriteError::Io`].
pub fn write_off_with_faces(
    path: impl AsRef<Path>,
    faces: &OffFaces,
    positions: &VertexData<Point3>,
) -> Result<(), WriteError> {
    let path = path.as_ref();
    check_vertex_count(path, faces.vertices, positions)?;
    atomically(path, |w| write_off_sections(w, faces, positions))
}

/// [`save`] in the numbering of the file the mesh was read from, when unreferenced
/// vertices were dropped on reading ([`VertexRemap`](super::VertexRemap)): vertex `i` of
/// the output is vertex `i` of that file, at `input_positions[i]`, and faces refer to
/// those numbers. So per-vertex results (an embedding's coordinates, laid out by
/// [`VertexRemap::to_input_numbering`](super::VertexRemap::to_input_numbering)) line up
/// with the user's input, and vertices no face uses are kept where the caller puts them.
/// The format is the extension's: `.off`, `.obj` or `.ply` (glTF has no place for
/// vertices that no face uses).
///
/// # Errors
/// [`WriteError::Invalid`] if `input_positions` is not one position per file vertex,
/// `remap` is not a map of this topology's vertices, or the extension is none of the
/// three; [`WriteError::Io`].
pub fn save_in_input_numbering(
    path: impl AsRef<Path>,
    topology: &Topology,
    input_positions: &[Point3],
    remap: &super::VertexRemap,
) -> Result<(), WriteError> {
    let path = path.as_ref();
    if input_positions.len() != remap.input_count() {
        return Err(WriteError::invalid(
            path,
            format!(
                "{} positions given for a file of {} vertices",
                input_positions.len(),
                remap.input_count()
            ),
        ));
    }
    if remap
        .input_index(topology.vertex_count().saturating_sub(1))
        .is_none()
        || remap.input_index(topology.vertex_count()).is_some()
    {
        return Err(WriteError::invalid(path, "the vertex map does not fit the mesh"));
    }
    if !matches!(extension(path).as_str(), "off" | "obj" | "ply") {
        return Err(WriteError::invalid(
            path,
            format!(
                "{:?} cannot keep the input's numbering (vertices no face uses were dropped): \
                 expected .off, .obj or .ply",
                extension(path)
            ),
        ));
    }
    let faces: Vec<Vec<u32>> = topology
        .faces()
        .map(|f| {
            topology
                .face_vertices(f)
                .map(|v| remap.input_index(v.index()).unwrap_or_default())
                .collect()
        })
        .collect();
    save_polygons(path, input_positions, &faces)
}

/// Header, vertex lines, then the formatted faces.
fn write_off_sections<W: Write>(
    w: &mut W,
    faces: &OffFaces,
    positions: &VertexData<Point3>,
) -> io::Result<()> {
    writeln!(w, "OFF\n{} {} {}", faces.vertices, faces.faces, faces.edges)?;
    write_chunks(w, &vertex_text(positions.values(), b""))?;
    write_chunks(w, &faces.chunks)
}

/// Writes an OBJ file atomically (`v` and `f` lines, 1-based indices).
///
/// # Errors
/// [`WriteError::Invalid`] if `positions` does not fit `topology`; [`WriteError::Io`].
pub fn write_obj(
    path: impl AsRef<Path>,
    topology: &Topology,
    positions: &VertexData<Point3>,
) -> Result<(), WriteError> {
    write_checked(path.as_ref(), topology, positions, |w, t, p| {
        write_obj_to(w, t, p)
    })
}

/// Writes OBJ to `w`.
///
/// # Errors
/// `InvalidInput` if `positions` does not fit `topology`; any write error.
pub fn write_obj_to<W: Write>(
    w: &mut W,
    topology: &Topology,
    positions: &VertexData<Point3>,
) -> io::Result<()> {
    mismatch(topology, positions)?;
    writeln!(w, "# written by shapespace")?;
    write_chunks(w, &vertex_text(positions.values(), b"v "))?;
    write_chunks(w, &face_text(topology, FaceStyle::Obj))
}

/// Elements per formatting chunk: large enough that a chunk's set-up is negligible, small
/// enough to spread a 100k-vertex mesh over the threads.
const CHUNK: usize = 16 * 1024;

fn write_chunks<W: Write>(w: &mut W, chunks: &[Vec<u8>]) -> io::Result<()> {
    chunks.iter().try_for_each(|c| w.write_all(c))
}

/// `prefix x y z\n` per position, in chunks of [`CHUNK`] lines formatted in parallel.
fn vertex_text(positions: &[Point3], prefix: &[u8]) -> Vec<Vec<u8>> {
    use rayon::prelude::*;
    positions
        .par_chunks(CHUNK)
        .map(|chunk| {
            let mut out = Vec::with_capacity(chunk.len() * (prefix.len() + 3 * 21));
            let mut buf = zmij::Buffer::new();
            for p in chunk {
                out.extend_from_slice(prefix);
                for (k, &x) in p.iter().enumerate() {
                    if k > 0 {
                        out.push(b' ');
                    }
                    out.extend_from_slice(buf.format(x).as_bytes());
                }
                out.push(b'\n');
            }
            out
        })
        .collect()
}

#[derive(Clone, Copy, PartialEq, Eq)]
enum FaceStyle {
    /// `n i0 … i(n−1)`, 0-based.
    Off,
    /// `f i0 … i(n−1)`, 1-based.
    Obj,
}

/// One line per face, in chunks of [`CHUNK`] faces formatted in parallel.
fn face_text(topology: &Topology, style: FaceStyle) -> Vec<Vec<u8>> {
    use rayon::prelude::*;
    let starts: Vec<usize> = (0..topology.face_count()).step_by(CHUNK).collect();
    starts
        .par_iter()
        .map(|&start| face_chunk(topology, style, start))
        .collect()
}

/// The lines of the faces from `start` on, at most [`CHUNK`] of them.
fn face_chunk(topology: &Topology, style: FaceStyle, start: usize) -> Vec<u8> {
    let end = (start + CHUNK).min(topology.face_count());
    let mut out = Vec::with_capacity((end - start) * 24);
    for f in start..end {
        let f = crate::mesh::FaceId(f as u32);
        match style {
            FaceStyle::Off => push_uint(&mut out, topology.face_halfedges(f).count() as u64),
            FaceStyle::Obj => out.push(b'f'),
        }
        for v in topology.face_vertices(f) {
            out.push(b' ');
            let base = match style {
                FaceStyle::Off => 0,
                FaceStyle::Obj => 1,
            };
            push_uint(&mut out, v.index() as u64 + base);
        }
        out.push(b'\n');
    }
    out
}

/// Appends the decimal digits of `x`.
#[inline]
fn push_uint(out: &mut Vec<u8>, mut x: u64) {
    let mut digits = [0u8; 20];
    let mut i = digits.len();
    loop {
        i -= 1;
        digits[i] = b'0' + (x % 10) as u8;
        x /= 10;
        if x == 0 {
            break;
        }
    }
    out.extend_from_slice(&digits[i..]);
}

/// Writes a binary little-endian PLY file atomically: `double` x, y, z per vertex and a
/// `vertex_indices` list (`uchar` count, or `uint` if a face has more than 255 corners;
/// `uint` indices) per face.
///
/// # Errors
/// [`WriteError::Invalid`] if `positions` does not fit `topology`; [`WriteError::Io`].
pub fn write_ply(
    path: impl AsRef<Path>,
    topology: &Topology,
    positions: &VertexData<Point3>,
) -> Result<(), WriteError> {
    write_checked(path.as_ref(), topology, positions, |w, t, p| {
        write_ply_to(w, t, p)
    })
}

/// Writes binary little-endian PLY to `w`.
///
/// # Errors
/// `InvalidInput` if `positions` does not fit `topology`; any write error.
pub fn write_ply_to<W: Write>(
    w: &mut W,
    topology: &Topology,
    positions: &VertexData<Point3>,
) -> io::Result<()> {
    mismatch(topology, positions)?;
    let positions = positions.values();
    let max_degree = topology
        .faces()
        .map(|f| topology.face_halfedges(f).count())
        .max()
        .unwrap_or(0);
    let wide = max_degree > usize::from(u8::MAX);
    ply_header(w, positions.len(), topology.face_count(), wide)?;
    for p in positions {
        for c in p {
            w.write_all(&c.to_le_bytes())?;
        }
    }
    for f in topology.faces() {
        let n = topology.face_halfedges(f).count();
        if wide {
            w.write_all(&(n as u32).to_le_bytes())?;
        } else {
            w.write_all(&[n as u8])?;
        }
        for v in topology.face_vertices(f) {
            w.write_all(&v.0.to_le_bytes())?;
        }
    }
    Ok(())
}

/// The binary little-endian PLY header for `double` positions and `uint` corner lists
/// (`uchar` counts, or `uint` where a face is `wide`, over 255 corners).
fn ply_header<W: Write>(w: &mut W, vertices: usize, faces: usize, wide: bool) -> io::Result<()> {
    write!(
        w,
        "ply\nformat binary_little_endian 1.0\ncomment written by shapespace\n\
         element vertex {vertices}\nproperty double x\nproperty double y\nproperty double z\n\
         element face {faces}\nproperty list {} uint vertex_indices\nend_header\n",
        if wide { "uint" } else { "uchar" }
    )
}

/// Writes `mesh` atomically in the format named by the extension of `path`
/// (case-insensitive): `.off`, `.obj`, `.ply` (binary), `.gltf` (embedded buffer) or
/// `.glb`.
///
/// # Errors
/// [`WriteError::Invalid`] for an unknown extension (or a non-triangle mesh to glTF);
/// [`WriteError::Io`].
pub fn save(path: impl AsRef<Path>, mesh: &Mesh) -> Result<(), WriteError> {
    save_positions(path, &mesh.topology, &mesh.positions)
}

/// [`save`] for a topology and positions held apart (an embedding's coordinates for a
/// mesh's connectivity, say), without building a [`Mesh`].
///
/// # Errors
/// As [`save`], and [`WriteError::Invalid`] if `positions` does not fit `topology`.
pub fn save_positions(
    path: impl AsRef<Path>,
    topology: &Topology,
    positions: &VertexData<Point3>,
) -> Result<(), WriteError> {
    let path = path.as_ref();
    let (t, p) = (topology, positions);
    match extension(path).as_str() {
        "off" => write_off(path, t, p),
        "obj" => write_obj(path, t, p),
        "ply" => write_ply(path, t, p),
        "gltf" | "glb" => super::gltf::write_gltf::<&str>(path, t, p, &[], &[]),
        ext => Err(WriteError::invalid(
            path,
            format!("unknown mesh format {ext:?}: expected .off, .obj, .ply, .gltf or .glb"),
        )),
    }
}

/// Writes a polygon soup atomically in the format of the extension of `path` (`.off`,
/// `.obj`, `.ply`): `positions`, and `faces` as corner lists of 0-based indices into
/// them, which need not form a manifold (an overlay's bounded faces that touch at a
/// point, say).
///
/// # Errors
/// [`WriteError::Invalid`] for a corner past the positions or another extension;
/// [`WriteError::Io`].
pub fn save_polygons(
    path: impl AsRef<Path>,
    positions: &[Point3],
    faces: &[Vec<u32>],
) -> Result<(), WriteError> {
    let path = path.as_ref();
    if faces.iter().flatten().any(|&k| k as usize >= positions.len()) {
        return Err(WriteError::invalid(path, "a face corner is past the vertex list"));
    }
    let ext = extension(path);
    if !matches!(ext.as_str(), "off" | "obj" | "ply") {
        return Err(WriteError::invalid(
            path,
            format!("unknown polygon format {ext:?}: expected .off, .obj or .ply"),
        ));
    }
    atomically(path, |w| {
        if ext == "ply" {
            let wide = faces.iter().any(|f| f.len() > usize::from(u8::MAX));
            ply_header(w, positions.len(), faces.len(), wide)?;
            for c in positions.iter().flatten() {
                w.write_all(&c.to_le_bytes())?;
            }
            for f in faces {
                if wide {
                    w.write_all(&(f.len() as u32).to_le_bytes())?;
                } else {
                    w.write_all(&[f.len() as u8])?;
                }
                for k in f {
                    w.write_all(&k.to_le_bytes())?;
                }
            }
            return Ok(());
        }
        let obj = ext == "obj";
        if obj {
            writeln!(w, "# written by shapespace")?;
        } else {
            let edges: std::collections::HashSet<(u32, u32)> = faces
                .iter()
                .flat_map(|f| {
                    f.iter()
                        .zip(f.iter().cycle().skip(1))
                        .map(|(&a, &b)| (a.min(b), a.max(b)))
                })
                .collect();
            let edges = edges.len();
            writeln!(w, "OFF\n{} {} {edges}", positions.len(), faces.len())?;
        }
        write_chunks(w, &vertex_text(positions, if obj { b"v " } else { b"" }))?;
        let mut line = Vec::with_capacity(64);
        for f in faces {
            line.clear();
            if obj {
                line.push(b'f');
            } else {
                push_uint(&mut line, f.len() as u64);
            }
            for &k in f {
                line.push(b' ');
                push_uint(&mut line, u64::from(k) + u64::from(obj));
            }
            line.push(b'\n');
            w.write_all(&line)?;
        }
        Ok(())
    })
}

/// The extension of `path`, lower case (empty if none).
pub(crate) fn extension(path: &Path) -> String {
    path.extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase()
}
