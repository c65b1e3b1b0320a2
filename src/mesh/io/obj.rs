//! Wavefront OBJ reader: positions (`v`) and faces (`f`).
//!
//! Face corners may be `v`, `v/vt`, `v/vt/vn` or `v//vn`; only the position index is used.
//! Indices are 1-based, and negative indices are relative (`-1` is the last `v` read so
//! far). `v` lines may carry a fourth (`w`) or color columns, which are ignored. Texture,
//! normal and parameter vertices, groups, objects, smoothing groups, materials, lines,
//! points and free-form statements are skipped. An unknown statement, a bad number, a zero
//! index, a relative index before the first vertex, or a face of fewer than three corners
//! is refused with its line. Line continuations (`\` at the end of a line) are not
//! supported.

use super::lex::{is_blank, parse_i64, parse_point, show, strip_comment, Lines, Tokens};
use super::polygon::FaceSink;
use super::{capped_capacity, IoError, Location, ReadOptions, ReadReport, Soup};
use std::io::BufRead;

/// Statements that carry no positions or faces and are skipped.
const IGNORED: &[&[u8]] = &[
    b"vt",
    b"vn",
    b"vp",
    b"g",
    b"o",
    b"s",
    b"usemtl",
    b"mtllib",
    b"l",
    b"p",
    b"mg",
    b"cstype",
    b"deg",
    b"bmat",
    b"step",
    b"curv",
    b"curv2",
    b"surf",
    b"parm",
    b"trim",
    b"hole",
    b"scrv",
    b"sp",
    b"end",
    b"con",
    b"bevel",
    b"c_interp",
    b"d_interp",
    b"lod",
    b"shadow_obj",
    b"trace_obj",
    b"ctech",
    b"stech",
    b"maplib",
    b"usemap",
];

/// Reads an OBJ file. `size` (the input length, if known) sizes the first allocation.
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
    // A typical OBJ has about twice as many faces as vertices and ~30 bytes per line.
    let guess = size.map_or(0, |s| s / 90);
    let mut positions = Vec::with_capacity(capped_capacity(guess, 1, size));
    let mut faces = FaceSink::with_capacity(capped_capacity(2 * guess, 1, size), options.faces);
    let mut corners: Vec<u32> = Vec::new();
    while let Some(line) = lines.next_line(&mut buf)? {
        let line = strip_comment(line);
        let mut toks = Tokens::new(line);
        let Some(kw) = toks.next() else { continue };
        match kw {
            b"v" => {
                let p = parse_point(&mut toks, &lines, positions.len())?;
                positions.push(p);
            }
            b"f" => {
                let face = faces.face_count();
                corners.clear();
                let count = positions.len() as i64;
                for tok in toks {
                    let v = tok.split(|&b| b == b'/').next().unwrap_or_default();
                    let i = parse_i64(v).ok_or_else(|| {
                        lines.error(format!("face {face}: bad vertex index {:?}", show(tok)))
                    })?;
                    let index = match i {
                        0 => return Err(lines.error(format!("face {face}: vertex index 0 (OBJ is 1-based)"))),
                        i if i > 0 => i - 1,
                        i => {
                            let abs = count + i;
                            if abs < 0 {
                                return Err(lines.error(format!(
                                    "face {face}: relative index {i} reaches before the first vertex \
                                     ({count} read so far)"
                                )));
                            }
                            abs
                        }
                    };
                    let index = u32::try_from(index)
                        .map_err(|_| lines.error(format!("face {face}: vertex index {i} is too large")))?;
                    corners.push(index);
                }
                if corners.len() < 3 {
                    return Err(lines.error(format!(
                        "face {face} has {} corners; a face needs at least 3",
                        corners.len()
                    )));
                }
                faces.push(&corners, Location::Line(lines.line))?;
            }
            _ if IGNORED.contains(&kw) => {}
            _ if is_blank(kw) => {}
            _ => return Err(lines.error(format!("unknown OBJ statement {:?}", show(kw)))),
        }
    }
    if faces.face_count() == 0 {
        return Err(lines.error("no faces: a mesh needs at least one `f` statement".to_string()));
    }
    let (triangles, ear_clipped_faces) = faces.finish(&positions)?;
    Ok((Soup { positions, triangles }, ReadReport { ear_clipped_faces }))
}
