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
//!
//! # Two readers, one result
//! [`read`] streams line by line from any [`BufRead`]. [`read_bytes`] takes a whole file
//! in memory and first tries a parallel parse of the common layout (after the header: one
//! vertex per line, then one *triangle* per line, no blank or comment lines, until the
//! announced counts): the lines are counted per chunk, which tells each chunk which of its
//! lines are vertices and which are faces, and the chunks are parsed on all threads. On
//! anything else — a comment, a blank line, a polygon, a malformed line, a short file — it
//! hands the same bytes to [`read`], so results and error messages are the streaming
//! reader's in every case.

use super::lex::{is_blank, parse_point, parse_u64, show, strip_comment, Cursor, Lines, Tokens};
use super::polygon::FaceSink;
use super::{capped_capacity, IoError, Location, ReadOptions, ReadReport, Soup};
use std::io::BufRead;

/// Reads an OFF file held in memory: the parallel parse when the file has the common
/// layout, else [`read`] (see the module doc). Same result either way.
///
/// # Errors
/// As [`read`].
pub fn read_bytes(bytes: &[u8]) -> Result<Soup, IoError> {
    read_bytes_with(bytes, &ReadOptions::default()).map(|(soup, _)| soup)
}

/// [`read_bytes`] with explicit [`ReadOptions`] (the parallel parse takes triangles only,
/// so the options matter only on the streaming path).
///
/// # Errors
/// As [`read_with`].
pub fn read_bytes_with(bytes: &[u8], options: &ReadOptions) -> Result<(Soup, ReadReport), IoError> {
    match read_parallel(bytes) {
        Some(soup) => Ok((soup, ReadReport::default())),
        None => read_with(bytes, Some(bytes.len() as u64), options),
    }
}

/// Bytes per chunk of the parallel parse.
const CHUNK_BYTES: usize = 256 * 1024;

/// The parallel parse of [`read_bytes`]; `None` whenever the streaming reader has to decide.
fn read_parallel(bytes: &[u8]) -> Option<Soup> {
    use rayon::prelude::*;
    let mut lines = Lines::new(bytes);
    let mut buf = Vec::with_capacity(256);
    let (nv, nf) = read_header(&mut lines, &mut buf).ok()?;
    let body = &bytes[usize::try_from(lines.offset).ok()?..];
    // Chunks end just after a newline (the last one at the end of the input).
    let mut bounds = vec![0usize];
    while let Some(&last) = bounds.last() {
        if last >= body.len() {
            break;
        }
        let target = (last + CHUNK_BYTES).min(body.len());
        let end = match body[target..].iter().position(|&b| b == b'\n') {
            Some(i) => target + i + 1,
            None => body.len(),
        };
        bounds.push(end);
    }
    let chunks: Vec<&[u8]> = bounds.windows(2).map(|w| &body[w[0]..w[1]]).collect();
    // Lines per chunk (a final line without newline counts), hence each chunk's first line.
    let counts: Vec<u64> = chunks
        .par_iter()
        .map(|c| memchr::memchr_iter(b'\n', c).count() as u64 + u64::from(c.last() != Some(&b'\n')))
        .collect();
    let total = nv.checked_add(nf)?;
    // Lines beyond the header's counts (even blank ones) are for the streaming reader to
    // judge: extra face lines are an error there.
    if counts.iter().sum::<u64>() != total {
        return None;
    }
    let mut first = Vec::with_capacity(chunks.len());
    let mut acc = 0u64;
    for &c in &counts {
        first.push(acc);
        acc += c;
    }
    // Each chunk's vertices and faces have known places in the result: parse straight into
    // disjoint slices of it.
    let mut positions = vec![[0.0f64; 3]; usize::try_from(nv).ok()?];
    let mut triangles = vec![[0u32; 3]; usize::try_from(nf).ok()?];
    let mut jobs = Vec::with_capacity(chunks.len());
    let (mut pos_rest, mut tri_rest): (&mut [[f64; 3]], &mut [[u32; 3]]) = (&mut positions, &mut triangles);
    for ((&chunk, &line0), &count) in chunks.iter().zip(&first).zip(&counts) {
        let end = (line0 + count).min(total);
        let vertices = (end.min(nv) - line0.min(nv)) as usize;
        let faces = end.saturating_sub(line0.max(nv)) as usize;
        let (p, rest) = std::mem::take(&mut pos_rest).split_at_mut(vertices);
        pos_rest = rest;
        let (t, rest) = std::mem::take(&mut tri_rest).split_at_mut(faces);
        tri_rest = rest;
        jobs.push((chunk, line0, p, t));
    }
    let ok = jobs
        .into_par_iter()
        .all(|(chunk, line0, p, t)| parse_chunk(chunk, line0, nv, total, p, t).is_some());
    ok.then_some(Soup { positions, triangles })
}

/// Parses the lines of one chunk: body line `i` (counted from `line0`) is vertex `i` for
/// `i < nv`, face `i − nv` for `i < total`, ignored after; the chunk's vertices go to
/// `positions` and its faces to `triangles`, which they must fill exactly. `None` for
/// anything the streaming reader must judge.
fn parse_chunk(
    chunk: &[u8],
    line0: u64,
    nv: u64,
    total: u64,
    positions: &mut [[f64; 3]],
    triangles: &mut [[u32; 3]],
) -> Option<()> {
    // A chunk ends just after a newline (or at the end of the input): no empty last line.
    let chunk = chunk.strip_suffix(b"\n").unwrap_or(chunk);
    // A comment in a counted line is left to the streaming reader. One vectorised scan
    // of the chunk spares the per-line test in the usual chunk without any `#`.
    let has_hash = memchr::memchr(b'#', chunk).is_some();
    let (mut pv, mut pt) = (positions.iter_mut(), triangles.iter_mut());
    let mut start = 0;
    let ends = memchr::memchr_iter(b'\n', chunk).chain(std::iter::once(chunk.len()));
    for (k, end) in ends.enumerate() {
        let line = &chunk[start..end];
        start = end + 1;
        let i = line0 + k as u64;
        if i >= total {
            break;
        }
        if (has_hash && line.contains(&b'#')) || is_blank(line) {
            return None;
        }
        let mut c = Cursor::new(line);
        if i < nv {
            let p = pv.next()?;
            for slot in p.iter_mut() {
                *slot = c.f64()?;
            }
        } else {
            if c.u64()? != 3 {
                return None;
            }
            let t = pt.next()?;
            for slot in t.iter_mut() {
                *slot = u32::try_from(c.u64()?).ok()?;
            }
            if t[0] == t[1] || t[1] == t[2] || t[0] == t[2] {
                return None;
            }
        }
    }
    (pv.next().is_none() && pt.next().is_none()).then_some(())
}

/// Reads the keyword and the counts `(vertices, faces)`, leaving `lines` after them.
fn read_header<R: BufRead>(lines: &mut Lines<R>, buf: &mut Vec<u8>) -> Result<(u64, u64), IoError> {
    // Header keyword, possibly followed by the counts.
    let mut counts: Vec<u64> = Vec::with_capacity(3);
    loop {
        let Some(line) = lines.next_line(buf)? else {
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
        let Some(line) = lines.next_line(buf)? else {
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
    Ok((nv, nf))
}

/// Reads an OFF file. `size` (the input length, if known) caps preallocation.
///
/// # Errors
/// [`IoError::Parse`] with the line, [`IoError::Polygon`], or [`IoError::Io`].
pub fn read<R: BufRead>(reader: R, size: Option<u64>) -> Result<Soup, IoError> {
    read_with(reader, size, &ReadOptions::default()).map(|(soup, _)| soup)
}

/// [`read`] with explicit [`ReadOptions`], also returning what reading did ([`ReadReport`]).
///
/// # Errors
/// As [`read`], and [`IoError::NotSimplePolygon`] or (strict) [`IoError::Polygon`].
pub fn read_with<R: BufRead>(
    reader: R,
    size: Option<u64>,
    options: &ReadOptions,
) -> Result<(Soup, ReadReport), IoError> {
    let mut lines = Lines::new(reader);
    let mut buf = Vec::with_capacity(256);
    let (nv, nf) = read_header(&mut lines, &mut buf)?;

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
        let p = parse_point(&mut Tokens::new(line), &lines, positions.len())?;
        positions.push(p);
    }

    let mut faces = FaceSink::with_capacity(capped_capacity(nf, 8, size), options.faces);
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
        faces.push(&corners, Location::Line(lines.line))?;
    }
    // Anything but blank lines and comments after the declared faces is refused, rather
    // than silently ignored.
    while let Some(line) = lines.next_line(&mut buf)? {
        if !is_blank(strip_comment(line)) {
            return Err(lines.error(format!("more face lines than the {nf} the header declares")));
        }
    }
    let (triangles, ear_clipped_faces) = faces.finish(&positions)?;
    Ok((Soup { positions, triangles }, ReadReport { ear_clipped_faces }))
}

#[cfg(test)]
mod tests {
    use super::*;

    type Key = Result<(Vec<[u64; 3]>, Vec<[u32; 3]>), String>;

    /// Both readers' results, comparable (positions bitwise, errors by message).
    fn both(text: &[u8]) -> [Key; 2] {
        let key = |r: Result<Soup, IoError>| {
            r.map(|s| {
                (
                    s.positions.iter().map(|p| p.map(f64::to_bits)).collect(),
                    s.triangles,
                )
            })
            .map_err(|e| e.to_string())
        };
        [key(read_bytes(text)), key(read(text, None))]
    }

    fn agree(text: &[u8]) {
        let [fast, slow] = both(text);
        assert_eq!(fast, slow, "{:?}", String::from_utf8_lossy(text));
    }

    #[test]
    fn the_parallel_parse_takes_plain_files_and_agrees_with_streaming() {
        let plain: &[&[u8]] = &[
            b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
            b"OFF 3 1\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2",
            b"COFF\r\n3 1 3\r\n0 0 0 1 1 1\r\n1e0 0 0\r\n0 1 nan\r\n3 0 1 2 255 0 0\r\n",
            b"# a comment before the keyword\n\nOFF\n# and before the counts\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
        ];
        for text in plain {
            assert!(
                read_parallel(text).is_some(),
                "{:?}",
                String::from_utf8_lossy(text)
            );
            agree(text);
        }
        let fallback: &[&[u8]] = &[
            b"OFF\n3 1 0\n0 0 0\n\n1 0 0\n0 1 0\n3 0 1 2\n",
            b"OFF\n3 1 0\n0 0 0 # origin\n1 0 0\n0 1 0\n3 0 1 2\n",
            b"OFF\n4 1 0\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n",
            b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1\n3 0 1 2\n",
            b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 -2\n",
            b"OFF\n3 2 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n",
            // Lines after the declared faces: refused by the streaming reader.
            b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n2 0 1\n# edges follow\n\n",
            b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 4294967296\n",
            b"OFF\n3 18446744073709551615 0\n0 0 0\n",
            b"OFF\n",
            b"",
        ];
        for text in fallback {
            assert!(
                read_parallel(text).is_none(),
                "{:?}",
                String::from_utf8_lossy(text)
            );
            agree(text);
        }
    }

    /// A grid of `k × k` vertices, two triangles per cell: large enough for many chunks.
    fn grid_text(k: u32) -> Vec<u8> {
        let mut s = format!("OFF\n{} {} 0\n", k * k, 2 * (k - 1) * (k - 1));
        for y in 0..k {
            for x in 0..k {
                s += &format!(
                    "{} {} {}\n",
                    f64::from(x) * 0.1,
                    f64::from(y) / 3.0,
                    f64::from(x * y).sqrt()
                );
            }
        }
        for y in 0..k - 1 {
            for x in 0..k - 1 {
                let v = y * k + x;
                s += &format!(
                    "3 {} {} {}\n3 {} {} {}\n",
                    v,
                    v + 1,
                    v + k + 1,
                    v,
                    v + k + 1,
                    v + k
                );
            }
        }
        s.into_bytes()
    }

    #[test]
    fn many_chunks_agree_and_mutations_agree() {
        let text = grid_text(300);
        assert!(text.len() > 4 * CHUNK_BYTES);
        assert!(read_parallel(&text).is_some());
        agree(&text);
        // Deterministic single-byte mutations near chunk boundaries and elsewhere: both
        // readers must give the same soup or the same located error.
        let mut state = 0x2545_F491_4F6C_DD1Du64;
        let mut next = move |n: usize| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            (state % n as u64) as usize
        };
        let small = grid_text(12);
        for round in 0..400 {
            let mut t = if round % 40 == 0 {
                text.clone()
            } else {
                small.clone()
            };
            for _ in 0..1 + next(3) {
                let at = next(t.len());
                let b = b"0123456789 -.e#\n\r\t3xn"[next(21)];
                match next(3) {
                    0 => t[at] = b,
                    1 => t.insert(at, b),
                    _ => {
                        t.remove(at);
                    }
                }
            }
            agree(&t);
        }
    }
}
