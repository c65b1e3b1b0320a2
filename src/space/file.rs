//! The `.ssp` file: a shape space on disk, binary, versioned and checksummed.
//!
//! # Layout (version 1, all integers little-endian)
//!
//! ```text
//! offset  size        field
//! 0       8           magic  89 53 53 50 0D 0A 1A 0A   ("\x89SSP\r\n\x1a\n")
//! 8       2           version (u16) = 1
//! 10      2           flags (u16) = 0, reserved
//! 12      4           section count s (u32)
//! 16      24·s        section table, one entry per section:
//!                       tag [u8; 4], offset u64 (from the start of the file),
//!                       length u64, CRC-32 of the section's bytes u32
//! …       …           the sections, in table order, back to back
//! end−4   4           CRC-32 of every byte before it (header, table, sections)
//! ```
//!
//! Sections (each tag at most once; `TOPO`, `GEOM`, `NAME`, `ORIG` required, `FEAT`
//! optional; a reader skips tags it does not know, after checking their CRC, so later
//! versions can add sections without breaking version-1 readers):
//!
//! | tag | contents |
//! |---|---|
//! | `TOPO` | vertex count V (u32), face count F (u32), F × 3 corner indices (u32), counter-clockwise |
//! | `GEOM` | base count n (u32), V (u32), n × V × 3 coordinates (f64, IEEE 754, base by base, x y z per vertex) |
//! | `NAME` | count n (u32), then per base: byte length (u32) and UTF-8 bytes |
//! | `ORIG` | kind (u8: 0 same connectivity, 1 refinement, 2 overlay), level (u32, 0 unless refinement) |
//! | `FEAT` | count (u32), that many vertex indices (u32) |
//!
//! # Reading
//! K is stored as its triangle list and read back as [`Topology::from_triangles`] of it:
//! the same vertices, faces and corners in the same order (a K that was built another way
//! may number its half-edges differently); names, origin, features and every coordinate's
//! bits are kept. Every count is checked against the bytes that remain before anything is allocated, so
//! a corrupted header cannot ask for gigabytes; every error is a [`FileError`] naming the
//! part (header, table, a section by tag, a checksum), never a panic. The order of checks:
//! magic, version, table bounds, each section's CRC, the whole file's CRC, then the
//! contents, then the mesh and shape-set validation of the decoded data.
//!
//! # Why binary and not glTF with extras
//! glTF stores positions (and morph targets) as 32-bit floats, so a space would not
//! survive a round trip bit-exactly, and analysis results would depend on the file. Its
//! JSON header and free-form `extras` carry no checksums and no version of our own. The
//! `.ssp` file keeps f64 coordinates exactly, reads as one pass over the bytes, and says
//! which part is damaged. `shapespace anim gltf` and the OBJ writers remain the way to
//! show a space to other programs.

use std::path::Path;
use std::sync::Arc;

use super::{Origin, Space, SpaceError};
use crate::mesh::io::write::{atomically, WriteError};
use crate::mesh::{MeshError, ShapeSet, ShapeSetError, Topology, VertexData, VertexId};

/// The first eight bytes of every `.ssp` file (a non-ASCII first byte and a CR LF pair,
/// so that text-mode transfers and truncation to 7 bits are caught at once).
pub const MAGIC: [u8; 8] = *b"\x89SSP\r\n\x1a\n";
/// The version this code writes and reads.
pub const VERSION: u16 = 1;

const HEADER: usize = 16;
const ENTRY: usize = 24;

/// Why an `.ssp` file cannot be read or written.
#[derive(Debug, thiserror::Error)]
pub enum FileError {
    /// The file could not be read.
    #[error("{}: {source}", path.display())]
    Read {
        /// The file.
        path: std::path::PathBuf,
        /// The cause.
        #[source]
        source: std::io::Error,
    },
    /// The file could not be written (the target is unchanged).
    #[error(transparent)]
    Write(#[from] WriteError),
    /// The space cannot be stored (e.g. faces that are not triangles, counts past u32).
    #[error("cannot store the space: {0}")]
    Unstorable(String),
    /// The header (magic, version, section count) is missing or wrong.
    #[error("header: {0}")]
    Header(String),
    /// Version not understood by this reader.
    #[error("header: version {found}, this reader understands {VERSION}")]
    Version {
        /// The version in the file.
        found: u16,
    },
    /// The section table is cut off or points outside the file.
    #[error("section table: {0}")]
    Table(String),
    /// A section's bytes do not match its CRC-32.
    #[error("section {section}: checksum mismatch (stored {stored:08x}, computed {computed:08x})")]
    SectionChecksum {
        /// Its tag.
        section: String,
        /// CRC in the table.
        stored: u32,
        /// CRC of the bytes.
        computed: u32,
    },
    /// The file's trailing CRC-32 does not match.
    #[error("file checksum mismatch (stored {stored:08x}, computed {computed:08x})")]
    FileChecksum {
        /// CRC in the trailer.
        stored: u32,
        /// CRC of the bytes.
        computed: u32,
    },
    /// A required section is absent.
    #[error("section {0}: missing")]
    Missing(&'static str),
    /// A section's contents are malformed.
    #[error("section {section}: {message}")]
    Section {
        /// Its tag.
        section: &'static str,
        /// What is wrong.
        message: String,
    },
    /// The faces do not form a valid mesh.
    #[error("section TOPO: {0}")]
    Topology(#[source] MeshError),
    /// The geometries do not fit the topology.
    #[error("section GEOM: {0}")]
    Shapes(#[source] ShapeSetError),
    /// A feature vertex is out of range.
    #[error("section FEAT: {0}")]
    Features(#[source] SpaceError),
}

fn crc(bytes: &[u8]) -> u32 {
    let mut h = crc32fast::Hasher::new();
    h.update(bytes);
    h.finalize()
}

fn count_u32(n: usize, what: &str) -> Result<u32, FileError> {
    u32::try_from(n).map_err(|_| FileError::Unstorable(format!("{n} {what} exceed u32")))
}

impl Space {
    /// The `.ssp` bytes of this space (see the [module doc](self)).
    ///
    /// # Errors
    /// [`FileError::Unstorable`] for faces that are not triangles or counts past u32.
    pub fn to_bytes(&self) -> Result<Vec<u8>, FileError> {
        let shapes = self.shapes();
        let topology = shapes.topology();
        if !topology.is_triangle_mesh() {
            return Err(FileError::Unstorable("the faces are not all triangles".into()));
        }
        let v = count_u32(topology.vertex_count(), "vertices")?;
        let tris = topology.triangles();
        let mut topo = Vec::with_capacity(8 + 12 * tris.len());
        topo.extend_from_slice(&v.to_le_bytes());
        topo.extend_from_slice(&count_u32(tris.len(), "faces")?.to_le_bytes());
        for t in &tris {
            for c in t {
                topo.extend_from_slice(&c.to_le_bytes());
            }
        }
        let mut geom = Vec::with_capacity(8 + 24 * shapes.len() * shapes.vertex_count());
        geom.extend_from_slice(&count_u32(shapes.len(), "bases")?.to_le_bytes());
        geom.extend_from_slice(&v.to_le_bytes());
        for g in shapes.geometries() {
            for x in g.values().as_flattened() {
                geom.extend_from_slice(&x.to_le_bytes());
            }
        }
        let mut name = Vec::new();
        name.extend_from_slice(&count_u32(shapes.len(), "names")?.to_le_bytes());
        for n in shapes.names() {
            name.extend_from_slice(&count_u32(n.len(), "name bytes")?.to_le_bytes());
            name.extend_from_slice(n.as_bytes());
        }
        let (kind, level) = match self.origin() {
            Origin::SameConnectivity => (0u8, 0u32),
            Origin::Refinement { level } => (1, level),
            Origin::Overlay => (2, 0),
        };
        let mut orig = vec![kind];
        orig.extend_from_slice(&level.to_le_bytes());
        let mut sections: Vec<([u8; 4], Vec<u8>)> = vec![
            (*b"TOPO", topo),
            (*b"GEOM", geom),
            (*b"NAME", name),
            (*b"ORIG", orig),
        ];
        if !self.features().is_empty() {
            let mut feat = Vec::with_capacity(4 + 4 * self.features().len());
            feat.extend_from_slice(&count_u32(self.features().len(), "features")?.to_le_bytes());
            for f in self.features() {
                feat.extend_from_slice(&f.0.to_le_bytes());
            }
            sections.push((*b"FEAT", feat));
        }
        let body: usize = sections.iter().map(|(_, b)| b.len()).sum();
        let mut out = Vec::with_capacity(HEADER + ENTRY * sections.len() + body + 4);
        out.extend_from_slice(&MAGIC);
        out.extend_from_slice(&VERSION.to_le_bytes());
        out.extend_from_slice(&0u16.to_le_bytes());
        out.extend_from_slice(&(sections.len() as u32).to_le_bytes());
        let mut offset = (HEADER + ENTRY * sections.len()) as u64;
        for (tag, bytes) in &sections {
            out.extend_from_slice(tag);
            out.extend_from_slice(&offset.to_le_bytes());
            out.extend_from_slice(&(bytes.len() as u64).to_le_bytes());
            out.extend_from_slice(&crc(bytes).to_le_bytes());
            offset += bytes.len() as u64;
        }
        for (_, bytes) in &sections {
            out.extend_from_slice(bytes);
        }
        let total = crc(&out);
        out.extend_from_slice(&total.to_le_bytes());
        Ok(out)
    }

    /// Writes the space to `path` as `.ssp`, through a temporary file renamed over the
    /// target, so a failure leaves no partial file.
    ///
    /// # Errors
    /// [`FileError::Unstorable`], [`FileError::Write`].
    pub fn write(&self, path: impl AsRef<Path>) -> Result<(), FileError> {
        let bytes = self.to_bytes()?;
        atomically(path.as_ref(), |w| std::io::Write::write_all(w, &bytes))?;
        Ok(())
    }

    /// Reads an `.ssp` file.
    ///
    /// # Errors
    /// [`FileError::Read`], or any error of [`Space::from_bytes`].
    pub fn read(path: impl AsRef<Path>) -> Result<Space, FileError> {
        let path = path.as_ref();
        let bytes = std::fs::read(path).map_err(|source| FileError::Read {
            path: path.to_path_buf(),
            source,
        })?;
        Space::from_bytes(&bytes)
    }

    /// Decodes `.ssp` bytes.
    ///
    /// # Errors
    /// A [`FileError`] naming the damaged part; never panics, and allocates no more than
    /// the input's size allows.
    pub fn from_bytes(bytes: &[u8]) -> Result<Space, FileError> {
        let sections = framing(bytes)?;
        let find = |tag: &str| {
            sections
                .iter()
                .find(|(t, _)| t.as_slice() == tag.as_bytes())
                .map(|(_, b)| *b)
        };
        let need = |tag: &'static str| find(tag).ok_or(FileError::Missing(tag));

        // TOPO
        let mut r = Reader::new(need("TOPO")?, "TOPO");
        let vertices = r.u32()? as usize;
        let faces = r.u32()? as usize;
        r.expect_exact(faces, 12, "faces")?;
        let mut tris = Vec::with_capacity(faces);
        for _ in 0..faces {
            tris.push([r.u32()?, r.u32()?, r.u32()?]);
        }
        let topology = Topology::from_triangles(vertices, &tris).map_err(FileError::Topology)?;
        drop(tris);

        // GEOM
        let mut r = Reader::new(need("GEOM")?, "GEOM");
        let n = r.u32()? as usize;
        let gv = r.u32()? as usize;
        if gv != vertices {
            return Err(r.error(format!("{gv} vertices per base, TOPO has {vertices}")));
        }
        let per_base = vertices
            .checked_mul(24)
            .ok_or_else(|| r.error("vertex count overflows".into()))?;
        r.expect_exact(n, per_base, "bases")?;
        let mut geometries = Vec::with_capacity(n);
        for _ in 0..n {
            let mut g = Vec::with_capacity(vertices);
            for _ in 0..vertices {
                g.push([r.f64()?, r.f64()?, r.f64()?]);
            }
            geometries.push(VertexData::from_vec(g));
        }

        // NAME
        let mut r = Reader::new(need("NAME")?, "NAME");
        let count = r.u32()? as usize;
        if count != n {
            return Err(r.error(format!("{count} names for {n} bases")));
        }
        r.expect_at_least(count, 4, "names")?;
        let mut names = Vec::with_capacity(count);
        for i in 0..count {
            let len = r.u32()? as usize;
            let raw = r.take(len)?;
            let s = std::str::from_utf8(raw).map_err(|e| r.error(format!("name {i} is not UTF-8: {e}")))?;
            names.push(s.to_string());
        }
        r.end()?;

        // ORIG
        let mut r = Reader::new(need("ORIG")?, "ORIG");
        let kind = r.u8()?;
        let level = r.u32()?;
        r.end()?;
        let origin = match (kind, level) {
            (0, 0) => Origin::SameConnectivity,
            (1, level) => Origin::Refinement { level },
            (2, 0) => Origin::Overlay,
            _ => return Err(r.error(format!("unknown origin kind {kind} with level {level}"))),
        };

        // FEAT (optional)
        let mut features = Vec::new();
        if let Some(b) = find("FEAT") {
            let mut r = Reader::new(b, "FEAT");
            let count = r.u32()? as usize;
            r.expect_exact(count, 4, "features")?;
            features.reserve(count);
            for _ in 0..count {
                features.push(VertexId(r.u32()?));
            }
        }

        let shapes = ShapeSet::new(Arc::new(topology), names, geometries).map_err(FileError::Shapes)?;
        Space::new(shapes, origin)
            .with_features(features)
            .map_err(FileError::Features)
    }
}

/// A section: its tag and its bytes.
type Section<'a> = ([u8; 4], &'a [u8]);

/// Checks magic, version, table and checksums; returns the sections.
fn framing(bytes: &[u8]) -> Result<Vec<Section<'_>>, FileError> {
    if bytes.len() < HEADER {
        return Err(FileError::Header(format!(
            "{} bytes, a header needs {HEADER}",
            bytes.len()
        )));
    }
    if bytes[..8] != MAGIC {
        return Err(FileError::Header("not an .ssp file (wrong magic bytes)".into()));
    }
    let version = u16::from_le_bytes([bytes[8], bytes[9]]);
    if version != VERSION {
        return Err(FileError::Version { found: version });
    }
    let count = u32::from_le_bytes([bytes[12], bytes[13], bytes[14], bytes[15]]) as usize;
    let table_end = count
        .checked_mul(ENTRY)
        .and_then(|t| t.checked_add(HEADER))
        .filter(|&end| end.checked_add(4).is_some_and(|e| e <= bytes.len()))
        .ok_or_else(|| {
            FileError::Table(format!(
                "{count} sections announced, the file has {} bytes",
                bytes.len()
            ))
        })?;
    let body_end = bytes.len() - 4;
    let mut sections: Vec<Section<'_>> = Vec::with_capacity(count);
    let mut stored_crcs = Vec::with_capacity(count);
    for i in 0..count {
        let e = &bytes[HEADER + i * ENTRY..HEADER + (i + 1) * ENTRY];
        let mut tag = [0u8; 4];
        tag.copy_from_slice(&e[..4]);
        let num = |a: usize| {
            let mut b = [0u8; 8];
            b.copy_from_slice(&e[a..a + 8]);
            u64::from_le_bytes(b)
        };
        let (offset, length) = (num(4), num(12));
        let stored = u32::from_le_bytes([e[20], e[21], e[22], e[23]]);
        let name = tag_name(&tag);
        let range = usize::try_from(offset)
            .ok()
            .zip(usize::try_from(length).ok())
            .and_then(|(o, l)| Some((o, o.checked_add(l)?)))
            .filter(|&(o, end)| o >= table_end && end <= body_end)
            .ok_or_else(|| {
                FileError::Table(format!(
                    "section {name} at {offset}..+{length} lies outside the body {table_end}..{body_end}"
                ))
            })?;
        if sections.iter().any(|(t, _)| *t == tag) {
            return Err(FileError::Table(format!("section {name} appears twice")));
        }
        sections.push((tag, &bytes[range.0..range.1]));
        stored_crcs.push(stored);
    }
    for ((tag, b), stored) in sections.iter().zip(stored_crcs) {
        let computed = crc(b);
        if computed != stored {
            return Err(FileError::SectionChecksum {
                section: tag_name(tag),
                stored,
                computed,
            });
        }
    }
    let stored = u32::from_le_bytes([
        bytes[body_end],
        bytes[body_end + 1],
        bytes[body_end + 2],
        bytes[body_end + 3],
    ]);
    let computed = crc(&bytes[..body_end]);
    if computed != stored {
        return Err(FileError::FileChecksum { stored, computed });
    }
    Ok(sections)
}

/// A tag as text (non-printable bytes escaped).
fn tag_name(tag: &[u8; 4]) -> String {
    tag.iter()
        .flat_map(|b| std::ascii::escape_default(*b))
        .map(char::from)
        .collect()
}

/// A cursor over one section's bytes whose errors name the section.
struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
    section: &'static str,
}

impl<'a> Reader<'a> {
    fn new(bytes: &'a [u8], section: &'static str) -> Reader<'a> {
        Reader {
            bytes,
            at: 0,
            section,
        }
    }

    fn error(&self, message: String) -> FileError {
        FileError::Section {
            section: self.section,
            message,
        }
    }

    fn remaining(&self) -> usize {
        self.bytes.len() - self.at
    }

    fn take(&mut self, n: usize) -> Result<&'a [u8], FileError> {
        if n > self.remaining() {
            return Err(self.error(format!(
                "cut off at byte {} (needs {n} more, {} left)",
                self.at,
                self.remaining()
            )));
        }
        let s = &self.bytes[self.at..self.at + n];
        self.at += n;
        Ok(s)
    }

    fn u8(&mut self) -> Result<u8, FileError> {
        Ok(self.take(1)?[0])
    }

    fn u32(&mut self) -> Result<u32, FileError> {
        let b = self.take(4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }

    fn f64(&mut self) -> Result<f64, FileError> {
        let b = self.take(8)?;
        let mut a = [0u8; 8];
        a.copy_from_slice(b);
        Ok(f64::from_le_bytes(a))
    }

    /// `count` records of `size` bytes must fill the rest of the section exactly.
    fn expect_exact(&self, count: usize, size: usize, what: &str) -> Result<(), FileError> {
        match count.checked_mul(size) {
            Some(b) if b == self.remaining() => Ok(()),
            _ => Err(self.error(format!(
                "{count} {what} of {size} bytes do not fill the {} bytes left",
                self.remaining()
            ))),
        }
    }

    /// `count` records of at least `size` bytes must fit in the rest of the section.
    fn expect_at_least(&self, count: usize, size: usize, what: &str) -> Result<(), FileError> {
        match count.checked_mul(size) {
            Some(b) if b <= self.remaining() => Ok(()),
            _ => Err(self.error(format!(
                "{count} {what} cannot fit in the {} bytes left",
                self.remaining()
            ))),
        }
    }

    fn end(&self) -> Result<(), FileError> {
        if self.remaining() == 0 {
            Ok(())
        } else {
            Err(self.error(format!("{} bytes left over", self.remaining())))
        }
    }
}
