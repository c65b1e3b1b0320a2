//! OFF (Object File Format) reader.
//!
//! Accepted: the keyword `OFF` with any of the prefixes `ST`, `C`, `N` (`COFF`, `NOFF`,
//! `STCNOFF`, …), the counts `V F [E]` on the keyword line or the next content line, one
//! vertex per line (`x y z`, further columns — normals, colors, texture coordinates — are
//! ignored), one face per line (`n i0 … i(n−1)`, 0-based indices, trailing color columns
//! ignored), `#` comments anywhere, blank lines, CRLF line endings. Anything after the
//! last face (e.g. edges) is ignored. Refused with a located error: `4OFF`/`nOFF` (other
//! dimensions), `OFF BINARY`, a missing keyword, short vertex or face lines, bad numbers,
//! negative indices, and a file that ends before the announced counts.

use super::lex::{is_blank, parse_f64, parse_u64, show, strip_comment, Lines, Tokens};
use super::polygon::FaceSink;
use super::{capped_capacity, IoError, Location, Soup};
use std::io::BufRead;

/// Reads an OFF file. `size` (the input length, if known) caps preallocation.
///
/// # Errors
/// [`IoError::Parse`] with the line, [`IoError::Polygon`], or [`IoError::Io`].
pub fn read<R: BufRead>(reader: R, size: Option<u64>) -> Result<Soup, IoError> {
    let mut lines = Lines::new(reader);
    let mut buf = Vec::with_capacity(256);

    // Header keyword, possibly followed by the counts.
    let mut counts: Vec<u64> = Vec::with_capacity(3);
    loop {
        let Some(line) = lines.next_line(&mut buf)? else {
            return Err(lines.error("empty file: expected the OFF keyword"));
        };
        let line = strip_comment(line);
        if is_blank(line) {
            continue;
        }
        let mut toks = Tokens::new(line);
        let kw = toks.next().unwrap_or_default();
        let Some(prefix) = kw.strip_suffix(b"OFF") else {
            return Err(lines.error(format!("expected the OFF keyword, found {:?}", show(kw))));
        };
        if !prefix.iter().all(|b| matches!(b, b'S' | b'T' | b'C' | b'N')) {
            return Err(lines.error(format!(
                "unsupported OFF variant {:?}: only 3-D OFF with ST/C/N prefixes is read",
                show(kw)
            )));
        }
        for tok in toks {
            if tok.eq_ignore_ascii_case(b"BINARY") {
                return Err(lines.error("binary OFF is not supported"));
            }
            counts.push(parse_u64(tok).ok_or_else(|| lines.error(format!("bad count {:?}", show(tok))))?);
        }
        break;
    }
    while counts.is_empty() {
        let Some(line) = lines.next_line(&mut buf)? else {
            return Err(lines.error("unexpected end of file: expected the vertex and face counts"));
        };
        for tok in Tokens::new(strip_comment(line)) {
            counts.push(parse_u64(tok).ok_or_else(|| lines.error(format!("bad count {:?}", show(tok))))?);
        }
    }
    let (nv, nf) = match counts[..] {
        [v, f] | [v, f, _] => (v, f),
        _ => {
            return Err(lines.error(format!(
                "expected the counts 'vertices faces [edges]', found {} numbers",
                counts.len()
            )))
        }
    };
    if nv >= u64::from(u32::MAX) {
        return Err(lines.error(format!("{nv} vertices: at most {} are supported", u32::MAX - 1)));
    }

    // "0 0 0\n" is the shortest vertex line, "3 0 0 0\n" the shortest face line.
    let mut positions = Vec::with_capacity(capped_capacity(nv, 6, size));
    while (positions.len() as u64) < nv {
        let Some(line) = lines.next_line(&mut buf)? else {
            return Err(lines.error(format!(
                "unexpected end of file: expected {nv} vertices, found {}",
                positions.len()
            )));
        };
        let line = strip_comment(line);
        if is_blank(line) {
            continue;
        }
        let mut p = [0.0f64; 3];
        let mut toks = Tokens::new(line);
        for (axis, slot) in p.iter_mut().enumerate() {
            let tok = toks.next().ok_or_else(|| {
                lines.error(format!(
                    "vertex {}: expected 3 coordinates, found {axis}",
                    positions.len()
                ))
            })?;
            *slot = parse_f64(tok).ok_or_else(|| {
                lines.error(format!(
                    "vertex {}: bad coordinate {:?}",
                    positions.len(),
                    show(tok)
                ))
            })?;
        }
        positions.push(p);
    }

    let mut faces = FaceSink::with_capacity(capped_capacity(nf, 8, size));
    let mut corners: Vec<u32> = Vec::new();
    while (faces.face_count() as u64) < nf {
        let face = faces.face_count();
        let Some(line) = lines.next_line(&mut buf)? else {
            return Err(lines.error(format!(
                "unexpected end of file: expected {nf} faces, found {face}"
            )));
        };
        let line = strip_comment(line);
        if is_blank(line) {
            continue;
        }
        let mut toks = Tokens::new(line);
        let Some(tok) = toks.next() else { continue };
        let n = parse_u64(tok)
            .ok_or_else(|| lines.error(format!("face {face}: bad corner count {:?}", show(tok))))?;
        if n < 3 {
            return Err(lines.error(format!("face {face} has {n} corners; a face needs at least 3")));
        }
        corners.clear();
        while (corners.len() as u64) < n {
            let Some(tok) = toks.next() else {
                return Err(lines.error(format!(
                    "face {face} declares {n} corners but lists {}",
                    corners.len()
                )));
            };
            let index = parse_u64(tok)
                .and_then(|i| u32::try_from(i).ok())
                .ok_or_else(|| lines.error(format!("face {face}: bad vertex index {:?}", show(tok))))?;
            corners.push(index);
        }
        faces.push(&corners, Location::Line(lines.line));
    }
    let triangles = faces.finish(&positions)?;
    Ok(Soup { positions, triangles })
}
