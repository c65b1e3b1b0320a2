//! Byte-level lexing shared by the text readers: a line reader that reuses one buffer and
//! counts lines and bytes, a whitespace tokenizer, and number parsing without allocation.
//!
//! Everything works on bytes, not `str`: a mesh file is ASCII, and skipping UTF-8
//! validation of every line is a measurable part of the load time.

use super::IoError;
use std::io::BufRead;

/// Lines of a [`BufRead`], with the trailing `\n` (and a `\r` before it) removed. The
/// line buffer belongs to the caller, so a line can be held while [`Lines::error`] builds
/// an error.
pub(crate) struct Lines<R> {
    reader: R,
    /// Number of lines returned so far (the 1-based number of the last one).
    pub line: usize,
    /// Bytes consumed so far.
    pub offset: u64,
}

impl<R: BufRead> Lines<R> {
    pub fn new(reader: R) -> Self {
        Lines {
            reader,
            line: 0,
            offset: 0,
        }
    }

    /// The next line, or `None` at the end of the input.
    pub fn next_line<'b>(&mut self, buf: &'b mut Vec<u8>) -> Result<Option<&'b [u8]>, IoError> {
        buf.clear();
        let n = self.reader.read_until(b'\n', buf)?;
        if n == 0 {
            return Ok(None);
        }
        self.line += 1;
        self.offset += n as u64;
        let mut s: &[u8] = buf;
        if let [rest @ .., b'\n'] = s {
            s = rest;
        }
        if let [rest @ .., b'\r'] = s {
            s = rest;
        }
        Ok(Some(s))
    }

    /// The underlying reader, positioned just after the last line returned.
    pub fn into_inner(self) -> R {
        self.reader
    }

    /// A parse error at the current line.
    pub fn error(&self, message: impl Into<String>) -> IoError {
        IoError::Parse {
            line: self.line,
            message: message.into(),
        }
    }
}

#[inline]
pub(crate) fn is_space(b: u8) -> bool {
    matches!(b, b' ' | b'\t' | b'\r' | 0x0b | 0x0c)
}

/// Whitespace-separated tokens of one line.
#[derive(Clone)]
pub(crate) struct Tokens<'a> {
    s: &'a [u8],
}

impl<'a> Tokens<'a> {
    pub fn new(s: &'a [u8]) -> Self {
        Tokens { s }
    }
}

impl<'a> Iterator for Tokens<'a> {
    type Item = &'a [u8];

    #[inline]
    fn next(&mut self) -> Option<&'a [u8]> {
        let start = self.s.iter().position(|&b| !is_space(b))?;
        let s = &self.s[start..];
        let end = s.iter().position(|&b| is_space(b)).unwrap_or(s.len());
        let (tok, rest) = s.split_at(end);
        self.s = rest;
        Some(tok)
    }
}

/// The part of `line` before a `#` comment.
#[inline]
pub(crate) fn strip_comment(line: &[u8]) -> &[u8] {
    match memchr_byte(b'#', line) {
        Some(i) => &line[..i],
        None => line,
    }
}

#[inline]
fn memchr_byte(needle: u8, s: &[u8]) -> Option<usize> {
    s.iter().position(|&b| b == needle)
}

/// True if the line has only whitespace.
#[inline]
pub(crate) fn is_blank(line: &[u8]) -> bool {
    line.iter().all(|&b| is_space(b))
}

/// A decimal floating-point number (the whole token), as `f64`. Accepts what C's
/// `strtod` accepts for decimal input, including `nan` and `inf`.
#[inline]
pub(crate) fn parse_f64(tok: &[u8]) -> Option<f64> {
    fast_float2::parse::<f64, _>(tok).ok()
}

/// A cursor over one line for the fast paths: the same tokens as [`Tokens`], parsed in
/// place.
pub(crate) struct Cursor<'a> {
    s: &'a [u8],
    i: usize,
}

impl<'a> Cursor<'a> {
    pub fn new(s: &'a [u8]) -> Self {
        Cursor { s, i: 0 }
    }

    #[inline]
    fn skip_space(&mut self) {
        while self.i < self.s.len() && is_space(self.s[self.i]) {
            self.i += 1;
        }
    }

    /// The next token as [`parse_f64`] reads it (`None` if there is none or it is not
    /// entirely a number). Parses in place instead of finding the token's end first.
    #[inline]
    pub fn f64(&mut self) -> Option<f64> {
        self.skip_space();
        let rest = self.s.get(self.i..).filter(|r| !r.is_empty())?;
        let (x, used) = fast_float2::parse_partial::<f64, _>(rest).ok()?;
        self.i += used;
        match self.s.get(self.i) {
            Some(&b) if !is_space(b) => None,
            _ => Some(x),
        }
    }

    /// The next token as [`parse_u64`] reads it.
    #[inline]
    pub fn u64(&mut self) -> Option<u64> {
        self.skip_space();
        let start = self.i;
        while self.i < self.s.len() && !is_space(self.s[self.i]) {
            self.i += 1;
        }
        parse_u64(&self.s[start..self.i])
    }
}

/// A decimal integer (optional sign), checked for overflow.
#[inline]
pub(crate) fn parse_i64(tok: &[u8]) -> Option<i64> {
    let (neg, digits) = match tok {
        [b'-', rest @ ..] => (true, rest),
        [b'+', rest @ ..] => (false, rest),
        _ => (false, tok),
    };
    if digits.is_empty() {
        return None;
    }
    let mut v: i64 = 0;
    for &b in digits {
        let d = b.wrapping_sub(b'0');
        if d > 9 {
            return None;
        }
        v = v.checked_mul(10)?.checked_sub(i64::from(d))?;
    }
    if neg {
        Some(v)
    } else {
        v.checked_neg()
    }
}

/// A non-negative decimal integer.
#[inline]
pub(crate) fn parse_u64(tok: &[u8]) -> Option<u64> {
    let digits = match tok {
        [b'+', rest @ ..] => rest,
        _ => tok,
    };
    if digits.is_empty() {
        return None;
    }
    let mut v: u64 = 0;
    for &b in digits {
        let d = b.wrapping_sub(b'0');
        if d > 9 {
            return None;
        }
        v = v.checked_mul(10)?.checked_add(u64::from(d))?;
    }
    Some(v)
}

/// The three coordinates of vertex `vertex` from `toks`, or the parse error naming it
/// and the line `lines` is at.
pub(crate) fn parse_point<R: BufRead>(
    toks: &mut Tokens<'_>,
    lines: &Lines<R>,
    vertex: usize,
) -> Result<[f64; 3], IoError> {
    let mut p = [0.0f64; 3];
    for (axis, slot) in p.iter_mut().enumerate() {
        let tok = toks
            .next()
            .ok_or_else(|| lines.error(format!("vertex {vertex}: expected 3 coordinates, found {axis}")))?;
        *slot = parse_f64(tok)
            .ok_or_else(|| lines.error(format!("vertex {vertex}: bad coordinate {:?}", show(tok))))?;
    }
    Ok(p)
}

/// A token for an error message: lossy UTF-8, shortened if long.
pub(crate) fn show(tok: &[u8]) -> String {
    const MAX: usize = 40;
    let s = String::from_utf8_lossy(&tok[..tok.len().min(MAX)]).into_owned();
    if tok.len() > MAX {
        format!("{s}…")
    } else {
        s
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn integers_parse_with_overflow_checks() {
        assert_eq!(parse_i64(b"-12"), Some(-12));
        assert_eq!(parse_i64(b"+7"), Some(7));
        assert_eq!(parse_i64(b"-9223372036854775808"), Some(i64::MIN));
        assert_eq!(parse_i64(b"9223372036854775808"), None);
        assert_eq!(parse_i64(b"1x"), None);
        assert_eq!(parse_i64(b"-"), None);
        assert_eq!(parse_u64(b"18446744073709551615"), Some(u64::MAX));
        assert_eq!(parse_u64(b"18446744073709551616"), None);
        assert_eq!(parse_u64(b"-1"), None);
    }

    #[test]
    fn the_cursor_reads_what_tokens_and_the_parsers_read() {
        let lines: &[&[u8]] = &[
            b" 1.5\t-2e3  nan 7",
            b"1.5x 2 3",
            b"+4 5 x",
            b"inf -inf 1e400",
            b"0x10 1",
            b"",
            b"   ",
        ];
        for &line in lines {
            let mut c = Cursor::new(line);
            for tok in Tokens::new(line) {
                let want = parse_f64(tok);
                let got = c.f64();
                assert_eq!(got.map(f64::to_bits), want.map(f64::to_bits), "{:?}", show(line));
                if want.is_none() {
                    break;
                }
            }
            let mut c = Cursor::new(line);
            for tok in Tokens::new(line) {
                assert_eq!(c.u64(), parse_u64(tok), "{:?}", show(line));
            }
        }
    }

    #[test]
    fn tokens_split_on_any_ascii_space() {
        let t: Vec<&[u8]> = Tokens::new(b" a\tbb  c\r").collect();
        assert_eq!(t, vec![&b"a"[..], b"bb", b"c"]);
    }

    #[test]
    fn lines_strip_crlf_and_count() {
        let mut l = Lines::new(&b"a\r\nb\nc"[..]);
        let mut buf = Vec::new();
        assert_eq!(l.next_line(&mut buf).ok().flatten(), Some(&b"a"[..]));
        assert_eq!(l.next_line(&mut buf).ok().flatten(), Some(&b"b"[..]));
        assert_eq!(l.next_line(&mut buf).ok().flatten(), Some(&b"c"[..]));
        assert_eq!(l.line, 3);
        assert_eq!(l.offset, 6);
        assert!(matches!(l.next_line(&mut buf), Ok(None)));
    }
}
