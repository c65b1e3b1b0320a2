//! Compact coding of the shared connectivity (the triangle list).
//!
//! Each corner is coded as one of: a corner of the previous triangle (0, 1, 2; neighbouring
//! triangles share vertices), the next vertex never seen before (3; files list vertices
//! roughly in the order faces use them), or an explicit index (4), whose difference from
//! the previous corner goes to a second stream. Both streams are entropy-coded with
//! [`super::coder`]; the triangle list comes back exactly.

use super::coder::{decode_ints, encode_ints};

/// Corner kinds (see the module documentation).
const NEW: i64 = 3;
const EXPLICIT: i64 = 4;

/// Codes `triangles` as `[kinds length u32][kinds][deltas]`.
pub fn encode_faces(triangles: &[[u32; 3]]) -> Vec<u8> {
    let mut kinds = Vec::with_capacity(3 * triangles.len());
    let mut deltas = Vec::new();
    let mut prev = [u32::MAX; 3];
    let mut next_new = 0u32;
    for t in triangles {
        let mut last = prev[0];
        for &c in t {
            if let Some(j) = prev.iter().position(|&p| p == c) {
                kinds.push(j as i64);
            } else if c == next_new {
                kinds.push(NEW);
            } else {
                kinds.push(EXPLICIT);
                let base = if last == u32::MAX { 0 } else { i64::from(last) };
                deltas.push(i64::from(c) - base);
            }
            next_new = next_new.max(c.saturating_add(1));
            last = c;
        }
        prev = *t;
    }
    let kinds = encode_ints(&kinds);
    let mut out = Vec::with_capacity(4 + kinds.len());
    out.extend_from_slice(&(kinds.len() as u32).to_le_bytes());
    out.extend_from_slice(&kinds);
    out.extend_from_slice(&encode_ints(&deltas));
    out
}

/// Decodes `count` triangles from `bytes` (as written by [`encode_faces`]) with vertex
/// indices below `vertices`.
///
/// # Errors
/// A message when the bytes do not decode or an index is out of range.
pub fn decode_faces(bytes: &[u8], count: usize, vertices: usize) -> Result<Vec<[u32; 3]>, String> {
    let len = bytes
        .get(..4)
        .map(|b| u32::from_le_bytes([b[0], b[1], b[2], b[3]]) as usize)
        .ok_or("face stream shorter than its length field")?;
    let kinds_bytes = bytes.get(4..4 + len).ok_or("face kinds longer than the chunk")?;
    let kinds = decode_ints(kinds_bytes, 3 * count)?;
    let explicit = kinds.iter().filter(|&&k| k == EXPLICIT).count();
    let deltas = decode_ints(&bytes[4 + len..], explicit)?;
    let mut deltas = deltas.into_iter();
    let mut out = Vec::with_capacity(count);
    let mut prev = [u32::MAX; 3];
    let mut next_new = 0u32;
    for corners in kinds.chunks_exact(3) {
        let mut t = [0u32; 3];
        let mut last = prev[0];
        for (slot, &k) in t.iter_mut().zip(corners) {
            let c = match k {
                0..=2 => prev[k as usize],
                NEW => next_new,
                EXPLICIT => {
                    let base = if last == u32::MAX { 0 } else { i64::from(last) };
                    let d = deltas.next().ok_or("missing explicit index")?;
                    base.checked_add(d)
                        .and_then(|x| u32::try_from(x).ok())
                        .ok_or("vertex index out of range")?
                }
                _ => return Err(format!("corner kind {k} is not 0 … 4")),
            };
            if c as usize >= vertices {
                return Err(format!("vertex index {c} out of range for {vertices} vertices"));
            }
            *slot = c;
            next_new = next_new.max(c + 1);
            last = c;
        }
        out.push(t);
        prev = t;
    }
    Ok(out)
}
