//! Pictures of planar frames for a person to look at: SVG text and a PNG strip from a
//! small scanline-free rasterizer (per triangle, pixel centres tested against its
//! edges). Flipped triangles are drawn red.

use crate::kernel::Point2;
use crate::render::Image;
#[cfg(feature = "png")]
use crate::render::RenderError;
use std::fmt::Write as _;

/// Pixel size of one frame cell in a strip.
pub const CELL: usize = 192;

fn bounds(frames: &[Vec<Point2>]) -> [f64; 4] {
    let mut b = [f64::INFINITY, f64::INFINITY, f64::NEG_INFINITY, f64::NEG_INFINITY];
    for p in frames.iter().flatten() {
        b = [b[0].min(p[0]), b[1].min(p[1]), b[2].max(p[0]), b[3].max(p[1])];
    }
    if !b.iter().all(|x| x.is_finite()) {
        return [0.0, 0.0, 1.0, 1.0];
    }
    b
}

fn signed_area(p: Point2, q: Point2, r: Point2) -> f64 {
    (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0])
}

/// One SVG with the frames side by side (one frame gives a single picture), all in one
/// scale; y points up as in the input.
pub fn svg_strip(triangles: &[[u32; 3]], frames: &[Vec<Point2>], flipped: &[Vec<bool>]) -> String {
    let [x0, y0, x1, y1] = bounds(frames);
    let span = (x1 - x0).max(y1 - y0).max(f64::MIN_POSITIVE);
    let s = (CELL as f64 - 16.0) / span;
    let w = CELL * frames.len();
    let mut out = String::new();
    let _ = writeln!(
        out,
        r#"<svg xmlns="http://www.w3.org/2000/svg" width="{w}" height="{CELL}" viewBox="0 0 {w} {CELL}">"#
    );
    let _ = writeln!(out, r#"<rect width="{w}" height="{CELL}" fill="white"/>"#);
    for (f, pos) in frames.iter().enumerate() {
        let ox = (f * CELL) as f64 + 8.0;
        let _ = writeln!(
            out,
            r##"<g stroke="#333" stroke-width="0.4" stroke-linejoin="round">"##
        );
        for (k, t) in triangles.iter().enumerate() {
            let bad = flipped.get(f).and_then(|v| v.get(k)).copied().unwrap_or(false);
            let pts: Vec<String> = t
                .iter()
                .map(|&v| {
                    let p = pos[v as usize];
                    format!(
                        "{:.2},{:.2}",
                        ox + (p[0] - x0) * s,
                        CELL as f64 - 8.0 - (p[1] - y0) * s
                    )
                })
                .collect();
            let fill = if bad { "#e33" } else { "#9cf" };
            let _ = writeln!(out, r##"<polygon points="{}" fill="{fill}"/>"##, pts.join(" "));
        }
        let _ = writeln!(out, "</g>");
    }
    out.push_str("</svg>\n");
    out
}

/// The frames side by side as an RGB PNG (encoded bytes), one scale for all.
///
/// # Errors
/// [`RenderError`] for an empty strip, or if the encoder fails (not expected in memory).
#[cfg(feature = "png")]
pub fn png_strip(
    triangles: &[[u32; 3]],
    frames: &[Vec<Point2>],
    flipped: &[Vec<bool>],
) -> Result<Vec<u8>, RenderError> {
    strip_image(triangles, frames, flipped).png_bytes()
}

/// The picture of [`png_strip`]: the frames side by side, one scale for all, flipped
/// triangles red (an empty image for no frames).
pub fn strip_image(triangles: &[[u32; 3]], frames: &[Vec<Point2>], flipped: &[Vec<bool>]) -> Image {
    let [x0, y0, x1, y1] = bounds(frames);
    let span = (x1 - x0).max(y1 - y0).max(f64::MIN_POSITIVE);
    let s = (CELL as f64 - 16.0) / span;
    let (w, h) = (CELL * frames.len(), CELL);
    let mut img = vec![255u8; w * h * 3];
    for (f, pos) in frames.iter().enumerate() {
        let ox = (f * CELL) as f64 + 8.0;
        let px = |p: Point2| [ox + (p[0] - x0) * s, h as f64 - 8.0 - (p[1] - y0) * s];
        for (k, t) in triangles.iter().enumerate() {
            let bad = flipped.get(f).and_then(|v| v.get(k)).copied().unwrap_or(false);
            let q = t.map(|v| px(pos[v as usize]));
            let area = signed_area(q[0], q[1], q[2]);
            if area == 0.0 || !area.is_finite() {
                continue;
            }
            let len = |a: Point2, b: Point2| (b[0] - a[0]).hypot(b[1] - a[1]).max(1e-12);
            let lens = [len(q[1], q[2]), len(q[2], q[0]), len(q[0], q[1])];
            let lo = |i: usize| {
                q.iter()
                    .map(|p| p[i])
                    .fold(f64::INFINITY, f64::min)
                    .floor()
                    .max(0.0) as usize
            };
            let hi = |i: usize, m: usize| {
                (q.iter()
                    .map(|p| p[i])
                    .fold(f64::NEG_INFINITY, f64::max)
                    .ceil()
                    .max(0.0) as usize)
                    .min(m)
            };
            for y in lo(1)..hi(1, h) {
                for x in lo(0)..hi(0, w) {
                    let c = [x as f64 + 0.5, y as f64 + 0.5];
                    let e = [
                        signed_area(q[1], q[2], c),
                        signed_area(q[2], q[0], c),
                        signed_area(q[0], q[1], c),
                    ];
                    let inside = e.iter().all(|&v| v * area >= 0.0);
                    if !inside {
                        continue;
                    }
                    let near_edge = (0..3).any(|i| e[i].abs() / lens[i] < 0.5);
                    let rgb = match (near_edge, bad) {
                        (true, _) => [60, 60, 60],
                        (false, true) => [230, 50, 50],
                        (false, false) => [150, 200, 255],
                    };
                    img[(y * w + x) * 3..(y * w + x) * 3 + 3].copy_from_slice(&rgb);
                }
            }
        }
    }
    Image::from_rgb(w as u32, h as u32, &img).unwrap_or_else(|| Image::filled(0, 0, [255; 3]))
}
