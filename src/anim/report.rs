//! Rate–distortion measurements of `.ssa` streams and their plot.
//!
//! Two curves per configuration: over the number of bases k (prefixes of one stream:
//! the rate of a prefix is its real byte length, as a viewer receiving the file sees it),
//! and over the quantization step (whole streams at several bit settings).

#[cfg(feature = "png")]
use std::path::Path;

use super::compress::Analysis;
use super::error::AnimError;
use super::metrics::{bpvf, kg_error, max_error};
use super::pca::to_frames;
use super::quantize::Quantized;
use super::stream::write;
use crate::render::Image;
#[cfg(feature = "png")]
use crate::render::RenderError;

/// One measured point.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Point {
    /// Bases decoded.
    pub bases: usize,
    /// KG error in percent.
    pub kg_error: f64,
    /// Maximum vertex error relative to the bounding-box diagonal.
    pub max_error: f64,
    /// Bits per vertex and frame of the bytes decoded.
    pub bpvf: f64,
    /// Bytes decoded.
    pub bytes: usize,
}

/// A labelled series of points.
#[derive(Clone, Debug, serde::Serialize)]
pub struct Curve {
    /// What was measured.
    pub label: String,
    /// The points, in order.
    pub points: Vec<Point>,
}

/// Byte length of each prefix of `bytes` that ends after `MEAN` and 0, 1, … bases.
pub fn prefix_lengths(bytes: &[u8]) -> Vec<usize> {
    let mut at = 12;
    let mut out = Vec::new();
    while let Some(h) = bytes.get(at..at + 8) {
        let len = u32::from_le_bytes([h[4], h[5], h[6], h[7]]) as usize;
        let tag = [h[0], h[1], h[2], h[3]];
        at += 12 + len;
        if &tag == b"MEAN" || &tag == b"BASE" {
            out.push(at.min(bytes.len()));
        }
    }
    out
}

/// KG and maximum error and rate of every prefix of the stream of `q` up to `max_k`
/// bases (measured against the analysis' input, decoded incrementally).
pub fn prefix_curve(analysis: &Analysis, q: &Quantized, max_k: usize) -> Vec<Point> {
    let set = analysis.set();
    let bytes = write(q, set.topology());
    let lengths = prefix_lengths(&bytes);
    let mut values = q.mean_matrix();
    let mut out = Vec::new();
    for (k, &length) in lengths.iter().enumerate().take(max_k.min(q.bases.len()) + 1) {
        if k > 0 {
            q.add_basis(k - 1, &mut values);
        }
        let frames = to_frames(q.layout, q.frames, q.vertices, &values, &q.maps);
        out.push(Point {
            bases: k,
            kg_error: kg_error(set.geometries(), &frames),
            max_error: max_error(set.geometries(), &frames),
            bpvf: bpvf(length, q.vertices, q.frames),
            bytes: length,
        });
    }
    out
}

/// Whole streams at each of `bits` (see [`super::compress::Quality::Bits`]).
///
/// # Errors
/// [`AnimError::Parameter`] if a step is too small for the data.
pub fn rate_curve(
    analysis: &Analysis,
    bits: &[u32],
    max_bases: Option<usize>,
) -> Result<Vec<Point>, AnimError> {
    bits.iter()
        .map(|&b| {
            let q = analysis.quantize(analysis.step_for_bits(b), max_bases)?;
            Ok(point(analysis, &q))
        })
        .collect::<Result<Vec<_>, AnimError>>()
        .map(|mut v| {
            v.sort_by(|a, b| a.bpvf.total_cmp(&b.bpvf));
            v
        })
}

/// The point of the whole stream of `q`.
pub fn point(analysis: &Analysis, q: &Quantized) -> Point {
    let set = analysis.set();
    let bytes = write(q, set.topology()).len();
    let frames = q.model(usize::MAX).play();
    Point {
        bases: q.bases.len(),
        kg_error: kg_error(set.geometries(), &frames),
        max_error: max_error(set.geometries(), &frames),
        bpvf: bpvf(bytes, q.vertices, q.frames),
        bytes,
    }
}

/// Colours of the curves, in order.
pub const COLOURS: [[u8; 3]; 6] = [
    [200, 30, 30],
    [30, 90, 200],
    [30, 150, 60],
    [200, 130, 0],
    [120, 40, 160],
    [90, 90, 90],
];

/// 3×5 glyphs of `0`–`9` and `.` (rows top to bottom, 3 bits each, high bit left).
const GLYPHS: [[u8; 5]; 11] = [
    [7, 5, 5, 5, 7],
    [2, 6, 2, 2, 7],
    [7, 1, 7, 4, 7],
    [7, 1, 7, 1, 7],
    [5, 5, 7, 1, 1],
    [7, 4, 7, 1, 7],
    [7, 4, 7, 5, 7],
    [7, 1, 1, 1, 1],
    [7, 5, 7, 5, 7],
    [7, 5, 7, 1, 7],
    [0, 0, 0, 0, 2],
];

/// An RGB raster.
struct Canvas {
    w: usize,
    h: usize,
    rgb: Vec<u8>,
}

impl Canvas {
    fn set(&mut self, x: i64, y: i64, c: [u8; 3]) {
        if x >= 0 && y >= 0 && (x as usize) < self.w && (y as usize) < self.h {
            let i = 3 * (y as usize * self.w + x as usize);
            self.rgb[i..i + 3].copy_from_slice(&c);
        }
    }
    fn line(&mut self, (x0, y0): (f64, f64), (x1, y1): (f64, f64), c: [u8; 3]) {
        let steps = (x1 - x0).abs().max((y1 - y0).abs()).ceil().max(1.0) as usize;
        for s in 0..=steps {
            let t = s as f64 / steps as f64;
            let (x, y) = (x0 + t * (x1 - x0), y0 + t * (y1 - y0));
            for (dx, dy) in [(0, 0), (1, 0), (0, 1)] {
                self.set(x.round() as i64 + dx, y.round() as i64 + dy, c);
            }
        }
    }
    fn text(&mut self, x: i64, y: i64, s: &str, c: [u8; 3]) {
        for (k, ch) in s.chars().enumerate() {
            let g = match ch {
                '0'..='9' => GLYPHS[ch as usize - '0' as usize],
                '.' => GLYPHS[10],
                _ => continue,
            };
            for (row, bits) in g.iter().enumerate() {
                for col in 0..3 {
                    if bits >> (2 - col) & 1 == 1 {
                        for (dx, dy) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                            self.set(x + 8 * k as i64 + 2 * col + dx, y + 2 * row as i64 + dy, c);
                        }
                    }
                }
            }
        }
    }
}

/// Plots `curves` as KG error (log scale, decades marked and labelled) against bpvf
/// (labelled ticks) into a PNG at `path`; curve i has colour [`COLOURS`]`[i % 6]`.
///
/// # Errors
/// [`AnimError::Write`]; [`AnimError::Parameter`] when no point has positive error.
#[cfg(feature = "png")]
pub fn plot_png(path: &Path, curves: &[Curve]) -> Result<(), AnimError> {
    plot(curves)?.write_png(path).map_err(|e| match e {
        RenderError::Write(e) => AnimError::Write(e),
        e => AnimError::Parameter(e.to_string()),
    })
}

/// The picture of [`plot_png`], 900 × 600 pixels.
///
/// # Errors
/// [`AnimError::Parameter`] when no point has positive error.
pub fn plot(curves: &[Curve]) -> Result<Image, AnimError> {
    let pts = || {
        curves
            .iter()
            .flat_map(|c| &c.points)
            .filter(|p| p.kg_error > 0.0 && p.bpvf.is_finite())
    };
    let xmax = pts().map(|p| p.bpvf).fold(0.0f64, f64::max);
    let ymin = pts()
        .map(|p| p.kg_error.log10())
        .fold(f64::INFINITY, f64::min)
        .floor();
    let ymax = pts()
        .map(|p| p.kg_error.log10())
        .fold(f64::NEG_INFINITY, f64::max)
        .ceil();
    if !(xmax > 0.0 && ymin.is_finite() && ymax.is_finite()) {
        return Err(AnimError::Parameter(
            "nothing to plot: no point with positive error".into(),
        ));
    }
    let ymax = if ymax <= ymin { ymin + 1.0 } else { ymax };
    let xtick = nice_tick(xmax / 6.0);
    let xmax = (xmax / xtick).ceil() * xtick;
    let (w, h, left, bottom, margin) = (900usize, 600usize, 70.0, 40.0, 20.0);
    let mut cv = Canvas {
        w,
        h,
        rgb: vec![255; 3 * w * h],
    };
    let px = |x: f64| left + (w as f64 - left - margin) * x / xmax;
    let py = |y: f64| margin + (h as f64 - bottom - margin) * (ymax - y) / (ymax - ymin);
    let grey = [200, 200, 200];
    let black = [0, 0, 0];
    for d in ymin as i64..=ymax as i64 {
        cv.line((px(0.0), py(d as f64)), (px(xmax), py(d as f64)), grey);
        let label = format!("{}", 10f64.powi(d as i32));
        cv.text(4, py(d as f64) as i64 - 5, &label, black);
    }
    let mut x = 0.0;
    while x <= xmax + 1e-9 {
        cv.line((px(x), py(ymin)), (px(x), py(ymax)), grey);
        cv.text(px(x) as i64 - 8, h as i64 - bottom as i64 + 10, &trim(x), black);
        x += xtick;
    }
    cv.line((px(0.0), py(ymin)), (px(xmax), py(ymin)), black);
    cv.line((px(0.0), py(ymin)), (px(0.0), py(ymax)), black);
    for (i, c) in curves.iter().enumerate() {
        let col = COLOURS[i % COLOURS.len()];
        let p: Vec<(f64, f64)> = c
            .points
            .iter()
            .filter(|p| p.kg_error > 0.0)
            .map(|p| (px(p.bpvf), py(p.kg_error.log10())))
            .collect();
        for s in p.windows(2) {
            cv.line(s[0], s[1], col);
        }
        for &(x, y) in &p {
            for d in -2..=2 {
                cv.set(x as i64 + d, y as i64, col);
                cv.set(x as i64, y as i64 + d, col);
            }
        }
    }
    Image::from_rgb(w as u32, h as u32, &cv.rgb).ok_or_else(|| AnimError::Parameter("plot size".into()))
}

/// 1, 2 or 5 times a power of ten, at least `x`.
fn nice_tick(x: f64) -> f64 {
    let p = 10f64.powf(x.log10().floor());
    [1.0, 2.0, 5.0, 10.0]
        .into_iter()
        .map(|m| m * p)
        .find(|&t| t >= x)
        .unwrap_or(10.0 * p)
}

/// `x` without trailing zeros.
fn trim(x: f64) -> String {
    let s = format!("{x:.3}");
    s.trim_end_matches('0').trim_end_matches('.').to_string()
}
