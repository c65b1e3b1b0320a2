//! The `.ssa` progressive stream: bytes ⇄ [`Quantized`] plus connectivity.
//!
//! Layout (all integers little-endian):
//! - file header: magic `SSANIM\r\n` (8 bytes; the CR LF catches text-mode damage),
//!   version `u16` (= 1), reserved `u16` (= 0);
//! - chunks, each `tag [u8; 4]`, payload length `u32`, payload, CRC-32 of tag and payload:
//!   - `HEAD`: layout `u8` (0 shapes, 1 trajectories), normalized `u8`, frames `u32`,
//!     vertices `u32`, bases in the file `u32`, step Δ `f64`, faces `u32`, then the coded
//!     faces ([`super::faces`]);
//!   - `NORM` (normalized only): per frame 12 `f64` (the map back, [`Affine::to_array`]);
//!   - `MEAN`: predictor `u8`, coded mean ([`super::coder`], [`super::predict`]);
//!   - `BASE` × bases, most important first: σ `f64`, predictor of u `u8`, length `u32`,
//!     coded u, predictor of w `u8`, coded w.
//!
//! Any prefix that ends after `MEAN` and a whole number of `BASE` chunks decodes to the
//! animation of that many bases, so a viewer can start before the file has arrived;
//! [`read`] is strict (every announced chunk present and intact), [`read_prefix`] returns
//! what the complete chunks give and why it stopped.

use std::sync::Arc;

use super::coder::{decode_ints, encode_ints};
use super::error::AnimError;
use super::faces::{decode_faces, encode_faces};
use super::normalize::Affine;
use super::pca::{samples, Layout};
use super::predict::{residuals, restore, Predictor, Structure, VertexOrder};
use super::quantize::{QuantBasis, Quantized};
use crate::mesh::Topology;

/// The magic bytes that open an `.ssa` file.
pub const MAGIC: &[u8; 8] = b"SSANIM\r\n";
/// The format version written and read.
pub const VERSION: u16 = 1;
/// Largest `frames × vertices` accepted when reading (guards allocations).
const MAX_VALUES: u64 = 1 << 28;

/// The structures of the sample vectors (u) and dimension vectors (w, mean) of `layout`.
fn structures(layout: Layout, frames: usize, order: &VertexOrder) -> (Structure<'_>, Structure<'_>) {
    match layout {
        Layout::Shapes => (
            Structure::Series { len: frames },
            Structure::Field { components: 3, order },
        ),
        Layout::Trajectories => (
            Structure::Field { components: 1, order },
            Structure::Series { len: frames },
        ),
    }
}

/// Appends the shortest coding of `values` over the predictors of `structure`:
/// predictor `u8`, length `u32`, coded residuals.
fn put_vector(out: &mut Vec<u8>, values: &[i64], structure: Structure<'_>) {
    let best = structure
        .candidates()
        .iter()
        .map(|&p| (p, encode_ints(&residuals(values, structure, p))))
        .min_by_key(|(_, bytes)| bytes.len());
    if let Some((p, bytes)) = best {
        out.push(p as u8);
        out.extend_from_slice(&(bytes.len() as u32).to_le_bytes());
        out.extend_from_slice(&bytes);
    }
}

/// Appends one chunk.
fn put_chunk(out: &mut Vec<u8>, tag: &[u8; 4], payload: &[u8]) {
    out.extend_from_slice(tag);
    out.extend_from_slice(&(payload.len() as u32).to_le_bytes());
    out.extend_from_slice(payload);
    let mut h = crc32fast::Hasher::new();
    h.update(tag);
    h.update(payload);
    out.extend_from_slice(&h.finalize().to_le_bytes());
}

/// Encodes `q` with the connectivity `topology` as an `.ssa` stream.
pub fn write(q: &Quantized, topology: &Topology) -> Vec<u8> {
    let order = VertexOrder::new(topology);
    let (su, sw) = structures(q.layout, q.frames, &order);
    let mut out = Vec::new();
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&0u16.to_le_bytes());

    let tris = topology.triangles();
    let mut head = vec![
        match q.layout {
            Layout::Shapes => 0,
            Layout::Trajectories => 1,
        },
        u8::from(!q.maps.is_empty()),
    ];
    for x in [q.frames, q.vertices, q.bases.len()] {
        head.extend_from_slice(&(x as u32).to_le_bytes());
    }
    head.extend_from_slice(&q.step.to_le_bytes());
    head.extend_from_slice(&(tris.len() as u32).to_le_bytes());
    head.extend_from_slice(&encode_faces(&tris));
    put_chunk(&mut out, b"HEAD", &head);

    if !q.maps.is_empty() {
        let norm: Vec<u8> = q
            .maps
            .iter()
            .flat_map(|m| m.to_array())
            .flat_map(f64::to_le_bytes)
            .collect();
        put_chunk(&mut out, b"NORM", &norm);
    }
    let mut mean = Vec::new();
    put_vector(&mut mean, &q.mean, sw);
    put_chunk(&mut out, b"MEAN", &mean);
    for b in &q.bases {
        let mut payload = b.sigma.to_le_bytes().to_vec();
        put_vector(&mut payload, &b.u, su);
        put_vector(&mut payload, &b.w, sw);
        put_chunk(&mut out, b"BASE", &payload);
    }
    out
}

/// What [`read_prefix`] found: the decodable part, and why reading stopped early (a
/// truncated or corrupt chunk, named), if it did.
#[derive(Debug)]
pub struct Prefix {
    /// The quantized decomposition with the bases of the complete chunks.
    pub quantized: Quantized,
    /// The connectivity.
    pub topology: Arc<Topology>,
    /// Bases the complete file announces.
    pub announced: usize,
    /// The error that ended reading before all announced bases, if any.
    pub stopped: Option<AnimError>,
}

/// A cursor over one chunk's payload, whose errors name the chunk.
struct Payload<'a> {
    data: &'a [u8],
    at: usize,
    chunk: String,
    offset: usize,
}

impl<'a> Payload<'a> {
    fn err(&self, message: impl Into<String>) -> AnimError {
        AnimError::stream(self.chunk.clone(), self.offset, message)
    }
    fn take(&mut self, n: usize) -> Result<&'a [u8], AnimError> {
        let end = self.at.checked_add(n).filter(|&e| e <= self.data.len());
        let end = end.ok_or_else(|| self.err(format!("payload ends before byte {} of {n} more", self.at)))?;
        let s = &self.data[self.at..end];
        self.at = end;
        Ok(s)
    }
    fn u8(&mut self) -> Result<u8, AnimError> {
        Ok(self.take(1)?[0])
    }
    fn u32(&mut self) -> Result<u32, AnimError> {
        let b = self.take(4)?;
        Ok(u32::from_le_bytes([b[0], b[1], b[2], b[3]]))
    }
    fn f64(&mut self) -> Result<f64, AnimError> {
        let b = self.take(8)?;
        Ok(f64::from_le_bytes(std::array::from_fn(|i| b[i])))
    }
    fn rest(&mut self) -> &'a [u8] {
        let s = &self.data[self.at..];
        self.at = self.data.len();
        s
    }
    fn end(&self) -> Result<(), AnimError> {
        if self.at == self.data.len() {
            Ok(())
        } else {
            Err(self.err(format!("{} bytes left over", self.data.len() - self.at)))
        }
    }
    /// A vector of `count` values coded by [`put_vector`] with `structure`.
    fn vector(&mut self, count: usize, structure: Structure<'_>) -> Result<Vec<i64>, AnimError> {
        let byte = self.u8()?;
        let p = Predictor::from_byte(byte).ok_or_else(|| self.err(format!("unknown predictor {byte}")))?;
        let len = self.u32()? as usize;
        let bytes = self.take(len)?;
        let res = decode_ints(bytes, count).map_err(|m| self.err(m))?;
        restore(&res, structure, p).map_err(|m| self.err(m))
    }
}

/// Reads the next chunk at `*at` of `bytes`, expecting `tag` (named `name` in errors).
fn chunk<'a>(bytes: &'a [u8], at: &mut usize, tag: &[u8; 4], name: &str) -> Result<Payload<'a>, AnimError> {
    let offset = *at;
    let err = |m: String| AnimError::stream(name, offset, m);
    if offset >= bytes.len() {
        return Err(err("missing (the file ends before it)".into()));
    }
    let head = bytes
        .get(offset..offset + 8)
        .ok_or_else(|| err("truncated in its tag and length".into()))?;
    if &head[..4] != tag {
        return Err(err(format!(
            "tag is {:?}, expected {:?}",
            String::from_utf8_lossy(&head[..4]),
            name
        )));
    }
    let len = u32::from_le_bytes([head[4], head[5], head[6], head[7]]) as usize;
    let end = offset + 8 + len;
    let payload = bytes.get(offset + 8..end).ok_or_else(|| {
        err(format!(
            "truncated: {len} payload bytes announced, {} present",
            bytes.len() - offset - 8
        ))
    })?;
    let crc = bytes
        .get(end..end + 4)
        .ok_or_else(|| err("truncated before its checksum".into()))?;
    let mut h = crc32fast::Hasher::new();
    h.update(tag);
    h.update(payload);
    if h.finalize().to_le_bytes() != crc {
        return Err(err("checksum mismatch (corrupt)".into()));
    }
    *at = end + 4;
    Ok(Payload {
        data: payload,
        at: 0,
        chunk: name.to_string(),
        offset,
    })
}

/// Reads an `.ssa` stream strictly: every announced chunk must be present and intact.
///
/// # Errors
/// [`AnimError::Stream`] naming the chunk (`file`, `HEAD`, `NORM`, `MEAN`, `BASE k`) that
/// is truncated, corrupt or malformed.
pub fn read(bytes: &[u8], max_bases: Option<usize>) -> Result<(Quantized, Arc<Topology>), AnimError> {
    let p = read_prefix(bytes, max_bases)?;
    match p.stopped {
        Some(e) => Err(e),
        None => Ok((p.quantized, p.topology)),
    }
}

/// Reads the header, mean and as many complete bases as `bytes` holds (at most
/// `max_bases`); an incomplete or corrupt basis chunk ends reading and is reported in
/// [`Prefix::stopped`].
///
/// # Errors
/// [`AnimError::Stream`] when the file header, `HEAD`, `NORM` or `MEAN` is missing,
/// truncated, corrupt or malformed.
pub fn read_prefix(bytes: &[u8], max_bases: Option<usize>) -> Result<Prefix, AnimError> {
    let file_err = |m: &str| AnimError::stream("file", 0, m);
    if bytes.len() < 12 || &bytes[..8] != MAGIC {
        return Err(file_err("not an .ssa stream (magic SSANIM missing)"));
    }
    let version = u16::from_le_bytes([bytes[8], bytes[9]]);
    if version != VERSION {
        return Err(file_err(&format!(
            "version {version}, this reader knows {VERSION}"
        )));
    }
    let mut at = 12;
    let mut head = chunk(bytes, &mut at, b"HEAD", "HEAD")?;
    let layout = match head.u8()? {
        0 => Layout::Shapes,
        1 => Layout::Trajectories,
        x => return Err(head.err(format!("unknown layout {x}"))),
    };
    let normalized = match head.u8()? {
        0 => false,
        1 => true,
        x => return Err(head.err(format!("normalized flag {x} is not 0 or 1"))),
    };
    let frames = head.u32()? as usize;
    let vertices = head.u32()? as usize;
    let announced = head.u32()? as usize;
    let step = head.f64()?;
    let faces = head.u32()? as usize;
    if frames == 0 || vertices == 0 || (frames as u64) * (vertices as u64) > MAX_VALUES {
        return Err(head.err(format!("{frames} frames × {vertices} vertices is out of range")));
    }
    if !(step.is_finite() && step > 0.0) {
        return Err(head.err(format!("step {step} is not a positive number")));
    }
    if faces == 0 || vertices > 3 * faces {
        return Err(head.err(format!("{faces} faces cannot use {vertices} vertices")));
    }
    let n = samples(layout, frames, vertices);
    let d = 3 * frames * vertices / n;
    if announced > n.min(d) {
        return Err(head.err(format!("{announced} bases for a rank of at most {}", n.min(d))));
    }
    let tris = decode_faces(head.rest(), faces, vertices).map_err(|m| head.err(m))?;
    let topology =
        Topology::from_triangles(vertices, &tris).map_err(|e| head.err(format!("connectivity: {e}")))?;
    let order = VertexOrder::new(&topology);
    let (su, sw) = structures(layout, frames, &order);

    let mut maps = Vec::new();
    if normalized {
        let mut norm = chunk(bytes, &mut at, b"NORM", "NORM")?;
        for _ in 0..frames {
            let a: [f64; 12] = std::array::from_fn(|_| norm.f64().unwrap_or(f64::NAN));
            if a.iter().any(|x| !x.is_finite()) {
                return Err(norm.err("short or not finite"));
            }
            maps.push(Affine::from_array(&a));
        }
        norm.end()?;
    }
    let mut mean_chunk = chunk(bytes, &mut at, b"MEAN", "MEAN")?;
    let mean = mean_chunk.vector(d, sw)?;
    mean_chunk.end()?;

    let wanted = max_bases.unwrap_or(announced).min(announced);
    let mut bases = Vec::with_capacity(wanted);
    let mut stopped = None;
    for j in 0..wanted {
        let name = format!("BASE {}", j + 1);
        let basis = chunk(bytes, &mut at, b"BASE", &name).and_then(|mut c| {
            let sigma = c.f64()?;
            if !(sigma.is_finite() && sigma > 0.0) {
                return Err(c.err(format!("singular value {sigma} is not positive")));
            }
            let u = c.vector(n, su)?;
            let w = c.vector(d, sw)?;
            c.end()?;
            Ok(QuantBasis { sigma, u, w })
        });
        match basis {
            Ok(b) => bases.push(b),
            Err(e) => {
                stopped = Some(e);
                break;
            }
        }
    }
    Ok(Prefix {
        quantized: Quantized {
            layout,
            frames,
            vertices,
            step,
            maps,
            mean,
            bases,
        },
        topology: Arc::new(topology),
        announced,
        stopped,
    })
}
