//! Atomic writers: OFF, OBJ and binary little-endian PLY (and, in [`super::gltf`], glTF).
//!
//! Each `write_*` checks its input, writes to a temporary file in the target's directory
//! (same file system, so the final rename is atomic), syncs it and renames it over the
//! target. On any error the temporary file is removed and the target is untouched: no
//! reader ever sees a partial file. The `write_*_to` functions write the same bytes to
//! any [`Write`] without the atomic dance.
//!
//! Text formats write coordinates in Rust's shortest round-trip notation, and PLY writes
//! `double`s, so reading a written file gives bit-identical positions. Faces are written
//! as the topology's corner loops (polygons stay polygons).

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
    tmp.as_file().sync_all().map_err(wrap)?;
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
    if positions.len() != topology.vertex_count() {
        return Err(WriteError::invalid(
            path,
            format!(
                "{} positions given for a topology of {} vertices",
                positions.len(),
                topology.vertex_count()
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
    writeln!(w, "OFF")?;
    writeln!(
        w,
        "{} {} {}",
        topology.vertex_count(),
        topology.face_count(),
        topology.edge_count()
    )?;
    for p in positions.values() {
        writeln!(w, "{:?} {:?} {:?}", p[0], p[1], p[2])?;
    }
    for f in topology.faces() {
        write!(w, "{}", topology.face_halfedges(f).count())?;
        for v in topology.face_vertices(f) {
            write!(w, " {}", v.index())?;
        }
        writeln!(w)?;
    }
    Ok(())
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
    for p in positions.values() {
        writeln!(w, "v {:?} {:?} {:?}", p[0], p[1], p[2])?;
    }
    for f in topology.faces() {
        write!(w, "f")?;
        for v in topology.face_vertices(f) {
            write!(w, " {}", v.index() + 1)?;
        }
        writeln!(w)?;
    }
    Ok(())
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
    let max_degree = topology
        .faces()
        .map(|f| topology.face_halfedges(f).count())
        .max()
        .unwrap_or(0);
    let wide = max_degree > usize::from(u8::MAX);
    write!(
        w,
        "ply\nformat binary_little_endian 1.0\ncomment written by shapespace\n\
         element vertex {}\nproperty double x\nproperty double y\nproperty double z\n\
         element face {}\nproperty list {} uint vertex_indices\nend_header\n",
        topology.vertex_count(),
        topology.face_count(),
        if wide { "uint" } else { "uchar" }
    )?;
    for p in positions.values() {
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

/// Writes `mesh` atomically in the format named by the extension of `path`
/// (case-insensitive): `.off`, `.obj`, `.ply` (binary), `.gltf` (embedded buffer) or
/// `.glb`.
///
/// # Errors
/// [`WriteError::Invalid`] for an unknown extension (or a non-triangle mesh to glTF);
/// [`WriteError::Io`].
pub fn save(path: impl AsRef<Path>, mesh: &Mesh) -> Result<(), WriteError> {
    let path = path.as_ref();
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    let (t, p) = (&mesh.topology, &mesh.positions);
    match ext.as_str() {
        "off" => write_off(path, t, p),
        "obj" => write_obj(path, t, p),
        "ply" => write_ply(path, t, p),
        "gltf" | "glb" => super::gltf::write_gltf::<&str>(path, t, p, &[], &[]),
        _ => Err(WriteError::invalid(
            path,
            format!("unknown mesh format {ext:?}: expected .off, .obj, .ply, .gltf or .glb"),
        )),
    }
}
