//! Stanford PLY reader: ASCII, binary little endian and binary big endian.
//!
//! From the `vertex` element the scalar properties `x`, `y`, `z` are read (any scalar type,
//! in any position among the other properties); from the `face` element the list property
//! `vertex_indices` (or `vertex_index`) with any integer count and index types. Every
//! other element and property is skipped by its declared type, so elements may come in
//! any order (faces before vertices too). ASCII bodies are read one record per line (as
//! every writer produces them); an ASCII value of a `float` property is rounded to `f32`,
//! as its declaration says, so ASCII and binary files of the same data read the same.
//!
//! # Why hand-written
//! The crate `ply-rs-bw` (4.0.1) was evaluated on a 1M-face torus (500k vertices with
//! `float` x y z, `uchar int` face lists), release build, on this 2-core machine, with a
//! custom `PropertyAccess` element per vertex and per face. Idle machine: binary little
//! endian 85 ms, ASCII 405 ms wall. Under the same background load as the figures below
//! (load average ≈ 8), CPU time: binary 150–160 ms, ASCII 790–830 ms. This reader, same
//! load, CPU time (`IO_BENCH_SUMMARY_ONLY=1 cargo bench --bench io`): binary big endian
//! `float` 60 ms, binary little endian `double` 50 ms, ASCII `float` 250 ms — 3× faster
//! on both. Beyond speed, this reader gives the record index and byte offset of every
//! binary error (`ply-rs-bw` reports binary errors without a position), allocates
//! nothing per face (`ply-rs-bw` builds a `Vec` per list), never allocates by a header
//! count, and shares the exact convex-polygon check with the OFF and OBJ readers.

use super::lex::{parse_f64, parse_i64, parse_u64, show, Lines, Tokens};
use super::polygon::FaceSink;
use super::{capped_capacity, IoError, Location, ReadOptions, ReadReport, Soup};
use std::io::{BufRead, ErrorKind, Read};

/// A PLY scalar type.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(name: &[u8]) -> Option<Scalar> {
        Some(match name {
            b"char" | b"int8" => Scalar::I8,
            b"uchar" | b"uint8" => Scalar::U8,
            b"short" | b"int16" => Scalar::I16,
            b"ushort" | b"uint16" => Scalar::U16,
            b"int" | b"int32" => Scalar::I32,
            b"uint" | b"uint32" => Scalar::U32,
            b"float" | b"float32" => Scalar::F32,
            b"double" | b"float64" => Scalar::F64,
            _ => return None,
        })
    }

    fn size(self) -> usize {
        match self {
            Scalar::I8 | Scalar::U8 => 1,
            Scalar::I16 | Scalar::U16 => 2,
            Scalar::I32 | Scalar::U32 | Scalar::F32 => 4,
            Scalar::F64 => 8,
        }
    }

    fn is_integer(self) -> bool {
        !matches!(self, Scalar::F32 | Scalar::F64)
    }

    /// Decodes a value of this type from exactly `self.size()` bytes.
    #[inline]
    fn decode_f64(self, b: &[u8], big: bool) -> f64 {
        macro_rules! num {
            ($t:ty, $n:literal) => {{
                let mut a = [0u8; $n];
                a.copy_from_slice(&b[..$n]);
                if big {
                    <$t>::from_be_bytes(a)
                } else {
                    <$t>::from_le_bytes(a)
                }
            }};
        }
        match self {
            Scalar::I8 => f64::from(num!(i8, 1)),
            Scalar::U8 => f64::from(num!(u8, 1)),
            Scalar::I16 => f64::from(num!(i16, 2)),
            Scalar::U16 => f64::from(num!(u16, 2)),
            Scalar::I32 => f64::from(num!(i32, 4)),
            Scalar::U32 => f64::from(num!(u32, 4)),
            Scalar::F32 => f64::from(num!(f32, 4)),
            Scalar::F64 => num!(f64, 8),
        }
    }

    /// Decodes an integer of this (integer) type from exactly `self.size()` bytes.
    #[inline]
    fn decode_int(self, b: &[u8], big: bool) -> i64 {
        macro_rules! num {
            ($t:ty, $n:literal) => {{
                let mut a = [0u8; $n];
                a.copy_from_slice(&b[..$n]);
                i64::from(if big {
                    <$t>::from_be_bytes(a)
                } else {
                    <$t>::from_le_bytes(a)
                })
            }};
        }
        match self {
            Scalar::I8 => num!(i8, 1),
            Scalar::U8 => num!(u8, 1),
            Scalar::I16 => num!(i16, 2),
            Scalar::U16 => num!(u16, 2),
            Scalar::I32 => num!(i32, 4),
            Scalar::U32 => num!(u32, 4),
            // Not reachable: the header refuses float counts and indices.
            Scalar::F32 | Scalar::F64 => 0,
        }
    }
}

/// What a property is used for.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Role {
    Coord(usize),
    Indices,
    Skip,
}

#[derive(Clone, Debug)]
struct Property {
    /// `None` for a scalar, `Some(count type)` for a list.
    list: Option<Scalar>,
    ty: Scalar,
    name: Vec<u8>,
    role: Role,
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Kind {
    Vertex,
    Face,
    Other,
}

#[derive(Clone, Debug)]
struct Element {
    name: String,
    count: u64,
    props: Vec<Property>,
    kind: Kind,
    /// Header line of the `element` statement.
    line: usize,
}

impl Element {
    /// Bytes per record when every property is a scalar.
    fn fixed_size(&self) -> Option<usize> {
        self.props
            .iter()
            .map(|p| if p.list.is_none() { Some(p.ty.size()) } else { None })
            .sum()
    }
}

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Encoding {
    Ascii,
    Binary { big: bool },
}

/// Reads a PLY file. `size` (the input length, if known) caps preallocation.
///
/// # Errors
/// [`IoError::Parse`] for the header and ASCII bodies, [`IoError::Binary`] for binary
/// bodies, [`IoError::Polygon`], or [`IoError::Io`].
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
    let (encoding, elements) = read_header(&mut lines, &mut buf)?;
    let mut positions: Vec<[f64; 3]> = Vec::new();
    let mut faces = FaceSink::with_capacity(0, options.faces);
    match encoding {
        Encoding::Ascii => {
            for el in &elements {
                read_ascii_element(&mut lines, &mut buf, el, size, &mut positions, &mut faces)?;
            }
        }
        Encoding::Binary { big } => {
            let offset = lines.offset;
            let mut body = Body {
                r: lines.into_inner(),
                offset,
                big,
            };
            for el in &elements {
                read_binary_element(&mut body, el, size, &mut positions, &mut faces)?;
            }
        }
    }
    let (triangles, ear_clipped_faces) = faces.finish(&positions)?;
    Ok((Soup { positions, triangles }, ReadReport { ear_clipped_faces }))
}

fn read_header<R: BufRead>(
    lines: &mut Lines<R>,
    buf: &mut Vec<u8>,
) -> Result<(Encoding, Vec<Element>), IoError> {
    let magic = lines.next_line(buf)?;
    if magic.map(|l| l.trim_ascii_end()) != Some(b"ply") {
        return Err(lines.error("not a PLY file: the first line must be 'ply'"));
    }
    let mut encoding = None;
    let mut elements: Vec<Element> = Vec::new();
    loop {
        let Some(line) = lines.next_line(buf)? else {
            return Err(lines.error("unexpected end of file in the PLY header (no 'end_header')"));
        };
        let mut toks = Tokens::new(line);
        let Some(kw) = toks.next() else { continue };
        match kw {
            b"format" => {
                let f = toks.next().unwrap_or_default();
                encoding = Some(match f {
                    b"ascii" => Encoding::Ascii,
                    b"binary_little_endian" => Encoding::Binary { big: false },
                    b"binary_big_endian" => Encoding::Binary { big: true },
                    _ => return Err(lines.error(format!("unknown PLY format {:?}", show(f)))),
                });
                let v = toks.next().unwrap_or_default();
                if v != b"1.0" {
                    return Err(lines.error(format!("unsupported PLY version {:?}", show(v))));
                }
            }
            b"comment" | b"obj_info" => {}
            b"element" => {
                let name = toks.next().ok_or_else(|| lines.error("element without a name"))?;
                let tok = toks.next().unwrap_or_default();
                let count = parse_u64(tok).ok_or_else(|| {
                    lines.error(format!("element {:?}: bad count {:?}", show(name), show(tok)))
                })?;
                let kind = match name {
                    b"vertex" => Kind::Vertex,
                    b"face" => Kind::Face,
                    _ => Kind::Other,
                };
                if kind != Kind::Other && elements.iter().any(|e| e.kind == kind) {
                    return Err(lines.error(format!("duplicate element {:?}", show(name))));
                }
                if kind == Kind::Vertex && count >= u64::from(u32::MAX) {
                    return Err(lines.error(format!(
                        "{count} vertices: at most {} are supported",
                        u32::MAX - 1
                    )));
                }
                elements.push(Element {
                    name: show(name),
                    count,
                    props: Vec::new(),
                    kind,
                    line: lines.line,
                });
            }
            b"property" => {
                let line_no = lines.line;
                let Some(el) = elements.last_mut() else {
                    return Err(IoError::Parse {
                        line: line_no,
                        message: "property before any element".into(),
                    });
                };
                let bad = |message: String| IoError::Parse {
                    line: line_no,
                    message,
                };
                let t = toks.next().unwrap_or_default();
                let (list, ty) = if t == b"list" {
                    let ct = toks.next().unwrap_or_default();
                    let count_ty = Scalar::parse(ct)
                        .ok_or_else(|| bad(format!("unknown PLY list count type {:?}", show(ct))))?;
                    if !count_ty.is_integer() {
                        return Err(bad(format!(
                            "list count type {:?} is not an integer type",
                            show(ct)
                        )));
                    }
                    let it = toks.next().unwrap_or_default();
                    let ty = Scalar::parse(it)
                        .ok_or_else(|| bad(format!("unknown PLY list item type {:?}", show(it))))?;
                    (Some(count_ty), ty)
                } else {
                    let ty = Scalar::parse(t)
                        .ok_or_else(|| bad(format!("unknown PLY property type {:?}", show(t))))?;
                    (None, ty)
                };
                let name = toks
                    .next()
                    .ok_or_else(|| bad("property without a name".into()))?
                    .to_vec();
                let role = match (el.kind, list.is_some(), name.as_slice()) {
                    (Kind::Vertex, false, b"x") => Role::Coord(0),
                    (Kind::Vertex, false, b"y") => Role::Coord(1),
                    (Kind::Vertex, false, b"z") => Role::Coord(2),
                    (Kind::Face, true, b"vertex_indices" | b"vertex_index") => {
                        if !ty.is_integer() {
                            return Err(bad(format!(
                                "face index type {:?} is not an integer type",
                                show(&name)
                            )));
                        }
                        Role::Indices
                    }
                    _ => Role::Skip,
                };
                if role != Role::Skip && el.props.iter().any(|p| p.role == role) {
                    return Err(bad(format!("duplicate property {:?}", show(&name))));
                }
                el.props.push(Property { list, ty, name, role });
            }
            b"end_header" => break,
            _ => return Err(lines.error(format!("unknown PLY header statement {:?}", show(kw)))),
        }
    }
    let encoding = encoding.ok_or_else(|| lines.error("the PLY header has no 'format' line"))?;
    for el in &elements {
        let missing = |what: &str| IoError::Parse {
            line: el.line,
            message: format!("element {:?} has no {what}", el.name),
        };
        match el.kind {
            Kind::Vertex => {
                for (axis, name) in ["x", "y", "z"].iter().enumerate() {
                    if !el.props.iter().any(|p| p.role == Role::Coord(axis)) {
                        return Err(missing(&format!("scalar property {name:?}")));
                    }
                }
            }
            Kind::Face => {
                if !el.props.iter().any(|p| p.role == Role::Indices) {
                    return Err(missing("list property \"vertex_indices\""));
                }
            }
            Kind::Other => {}
        }
    }
    Ok((encoding, elements))
}

fn read_ascii_element<R: BufRead>(
    lines: &mut Lines<R>,
    buf: &mut Vec<u8>,
    el: &Element,
    size: Option<u64>,
    positions: &mut Vec<[f64; 3]>,
    faces: &mut FaceSink,
) -> Result<(), IoError> {
    if el.props.is_empty() {
        return Ok(());
    }
    match el.kind {
        Kind::Vertex => positions.reserve(capped_capacity(el.count, 6, size)),
        Kind::Face => faces.triangles.reserve(capped_capacity(el.count, 8, size)),
        Kind::Other => {}
    }
    let mut corners: Vec<u32> = Vec::new();
    let mut record: u64 = 0;
    while record < el.count {
        let Some(line) = lines.next_line(buf)? else {
            return Err(lines.error(format!(
                "unexpected end of file: expected {} {} records, found {record}",
                el.count, el.name
            )));
        };
        let mut toks = Tokens::new(line);
        if toks.clone().next().is_none() {
            continue;
        }
        let mut p = [0.0f64; 3];
        corners.clear();
        for prop in &el.props {
            let mut next = |what: &str| {
                toks.next().ok_or_else(|| {
                    lines.error(format!(
                        "{} {record}: missing {what} of property {:?}",
                        el.name,
                        show(&prop.name)
                    ))
                })
            };
            match prop.list {
                None => {
                    let tok = next("the value")?;
                    if let Role::Coord(axis) = prop.role {
                        let v = parse_f64(tok).ok_or_else(|| {
                            lines.error(format!("{} {record}: bad number {:?}", el.name, show(tok)))
                        })?;
                        p[axis] = if prop.ty == Scalar::F32 {
                            f64::from(v as f32)
                        } else {
                            v
                        };
                    }
                }
                Some(_) => {
                    let tok = next("the count")?;
                    let n = parse_u64(tok).ok_or_else(|| {
                        lines.error(format!("{} {record}: bad list count {:?}", el.name, show(tok)))
                    })?;
                    for _ in 0..n {
                        let tok = next("an item")?;
                        if prop.role == Role::Indices {
                            corners.push(ascii_index(tok).ok_or_else(|| {
                                lines.error(format!("{} {record}: bad vertex index {:?}", el.name, show(tok)))
                            })?);
                        }
                    }
                }
            }
        }
        match el.kind {
            Kind::Vertex => positions.push(p),
            Kind::Face => {
                if corners.len() < 3 {
                    return Err(lines.error(format!(
                        "face {record} has {} corners; a face needs at least 3",
                        corners.len()
                    )));
                }
                faces.push(&corners, Location::Line(lines.line))?;
            }
            Kind::Other => {}
        }
        record += 1;
    }
    Ok(())
}

/// A vertex index written in ASCII: a non-negative integer below 2³², also accepted in a
/// float spelling (`12.0`) as some writers produce for float-typed lists.
fn ascii_index(tok: &[u8]) -> Option<u32> {
    match parse_i64(tok) {
        Some(i) => u32::try_from(i).ok(),
        None => {
            let v = parse_f64(tok)?;
            // Exact: an integer-valued float in range converts without rounding.
            (v.fract() == 0.0 && (0.0..=f64::from(u32::MAX)).contains(&v)).then_some(v as u32)
        }
    }
}

/// A binary PLY body with its byte offset.
struct Body<R> {
    r: R,
    offset: u64,
    big: bool,
}

impl<R: Read> Body<R> {
    /// Fills `out`, or reports where the file ended.
    #[inline]
    fn fill(&mut self, out: &mut [u8], el: &Element, index: u64) -> Result<(), IoError> {
        match self.r.read_exact(out) {
            Ok(()) => {
                self.offset += out.len() as u64;
                Ok(())
            }
            Err(e) if e.kind() == ErrorKind::UnexpectedEof => {
                Err(self.error(el, index, "unexpected end of file"))
            }
            Err(e) => Err(e.into()),
        }
    }

    fn error(&self, el: &Element, index: u64, message: impl Into<String>) -> IoError {
        IoError::Binary {
            element: el.name.clone(),
            index,
            offset: self.offset,
            message: message.into(),
        }
    }

    /// Skips `n` bytes.
    fn skip(&mut self, n: u64, el: &Element, index: u64) -> Result<(), IoError> {
        let copied = std::io::copy(&mut self.r.by_ref().take(n), &mut std::io::sink())?;
        self.offset += copied;
        if copied < n {
            return Err(self.error(el, index, "unexpected end of file"));
        }
        Ok(())
    }
}

fn read_binary_element<R: Read>(
    body: &mut Body<R>,
    el: &Element,
    size: Option<u64>,
    positions: &mut Vec<[f64; 3]>,
    faces: &mut FaceSink,
) -> Result<(), IoError> {
    let big = body.big;
    let fixed = el.fixed_size();
    if fixed == Some(0) {
        return Ok(());
    }
    if el.kind == Kind::Other {
        if let Some(stride) = fixed {
            let total = el.count.checked_mul(stride as u64).ok_or_else(|| {
                body.error(el, 0, format!("{} records of {stride} bytes overflow", el.count))
            })?;
            return body.skip(total, el, 0);
        }
    }
    if let (Kind::Vertex, Some(stride)) = (el.kind, fixed) {
        // Fast path: fixed-size vertex records, coordinates at known offsets.
        let mut coords = [(0usize, Scalar::F32); 3];
        let mut at = 0;
        for p in &el.props {
            if let Role::Coord(axis) = p.role {
                coords[axis] = (at, p.ty);
            }
            at += p.ty.size();
        }
        positions.reserve(capped_capacity(el.count, stride as u64, size));
        let mut rec = vec![0u8; stride];
        for index in 0..el.count {
            body.fill(&mut rec, el, index)?;
            let mut p = [0.0f64; 3];
            for (slot, &(off, ty)) in p.iter_mut().zip(&coords) {
                *slot = ty.decode_f64(&rec[off..off + ty.size()], big);
            }
            positions.push(p);
        }
        return Ok(());
    }
    if el.kind == Kind::Face {
        // At least one count byte and three indices of one byte.
        faces.triangles.reserve(capped_capacity(el.count, 4, size));
    }
    let mut corners: Vec<u32> = Vec::new();
    let mut scratch = [0u8; 8];
    let mut items: Vec<u8> = Vec::new();
    // Lists are read in bounded chunks so that a lying count allocates nothing.
    const CHUNK_ITEMS: u64 = 4096;
    for index in 0..el.count {
        let record_start = body.offset;
        let mut p = [0.0f64; 3];
        corners.clear();
        for prop in &el.props {
            let size = prop.ty.size();
            match prop.list {
                None => {
                    body.fill(&mut scratch[..size], el, index)?;
                    if let Role::Coord(axis) = prop.role {
                        p[axis] = prop.ty.decode_f64(&scratch[..size], big);
                    }
                }
                Some(count_ty) => {
                    let cs = count_ty.size();
                    body.fill(&mut scratch[..cs], el, index)?;
                    let n = count_ty.decode_int(&scratch[..cs], big);
                    let start = body.offset;
                    let n = u64::try_from(n).map_err(|_| {
                        body.error(
                            el,
                            index,
                            format!("negative list length {n} of property {:?}", show(&prop.name)),
                        )
                    })?;
                    if prop.role != Role::Indices {
                        let bytes = n.saturating_mul(size as u64);
                        body.skip(bytes, el, index)?;
                        continue;
                    }
                    let mut left = n;
                    while left > 0 {
                        let k = left.min(CHUNK_ITEMS);
                        items.resize(k as usize * size, 0);
                        body.fill(&mut items, el, index)?;
                        for (j, b) in items.chunks_exact(size).enumerate() {
                            let i = prop.ty.decode_int(b, big);
                            let v = u32::try_from(i).map_err(|_| IoError::Binary {
                                element: el.name.clone(),
                                index,
                                offset: start + (n - left + j as u64) * size as u64,
                                message: format!("vertex index {i} is out of range"),
                            })?;
                            corners.push(v);
                        }
                        left -= k;
                    }
                }
            }
        }
        match el.kind {
            Kind::Vertex => positions.push(p),
            Kind::Face => {
                if corners.len() < 3 {
                    return Err(body.error(
                        el,
                        index,
                        format!("face has {} corners; a face needs at least 3", corners.len()),
                    ));
                }
                faces.push(&corners, Location::Byte(record_start))?;
            }
            Kind::Other => {}
        }
    }
    Ok(())
}
