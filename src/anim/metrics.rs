//! Error and rate measures of a coded animation.
//!
//! - KG error (Karni & Gotsman 2004): `100·‖A − Ã‖_F / ‖A − E(A)‖_F`, with A the `3V × F`
//!   matrix of frames and E(A) each frame's vertex centroid at every vertex.
//! - Maximum error: the largest vertex distance between original and decoded frames,
//!   relative to the diagonal of the bounding box of all original frames.
//! - bpvf: bits of the file per vertex and frame, `8·bytes / (V·F)`.
//!
//! Norms are taken on values scaled by a power of two so that no square overflows or
//! underflows over the whole finite range.

use crate::kernel::Point3;
use crate::mesh::VertexData;

/// `sqrt(Σ xᵢ²)` of the values produced by `values` (called twice), without overflow.
fn norm<I: Iterator<Item = f64>>(values: impl Fn() -> I) -> f64 {
    let m = values().fold(0.0f64, |m, x| m.max(x.abs()));
    if m == 0.0 || !m.is_finite() {
        return m;
    }
    let e = m.log2().ceil() as i32;
    let s = 2f64.powi(-e);
    values().map(|x| (x * s) * (x * s)).sum::<f64>().sqrt() * 2f64.powi(e)
}

/// KG error in percent of `decoded` against `original` (same frame and vertex counts).
/// A sequence that is its own centroid everywhere has KG error 0 if decoded exactly and
/// infinity otherwise.
pub fn kg_error(original: &[VertexData<Point3>], decoded: &[VertexData<Point3>]) -> f64 {
    let diff = norm(|| {
        original
            .iter()
            .zip(decoded)
            .flat_map(|(a, b)| a.values().iter().zip(b.values()))
            .flat_map(|(p, q)| (0..3).map(move |c| p[c] - q[c]))
    });
    let centroids: Vec<Point3> = original.iter().map(|g| centroid(g.values())).collect();
    let spread = norm(|| {
        original.iter().zip(&centroids).flat_map(|(g, c)| {
            g.values()
                .iter()
                .flat_map(move |p| (0..3).map(move |k| p[k] - c[k]))
        })
    });
    if diff == 0.0 {
        0.0
    } else {
        100.0 * diff / spread
    }
}

/// Centroid of `points` (mean of values divided first, so no sum overflows).
pub fn centroid(points: &[Point3]) -> Point3 {
    let n = points.len().max(1) as f64;
    let mut c = [0.0; 3];
    for p in points {
        for k in 0..3 {
            c[k] += p[k] / n;
        }
    }
    c
}

/// Largest vertex distance between `original` and `decoded`, relative to the diagonal of
/// the bounding box of all of `original` (0 for a point-like animation decoded exactly).
pub fn max_error(original: &[VertexData<Point3>], decoded: &[VertexData<Point3>]) -> f64 {
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    let mut worst = 0.0f64;
    for (a, b) in original.iter().zip(decoded) {
        for (p, q) in a.values().iter().zip(b.values()) {
            for k in 0..3 {
                lo[k] = lo[k].min(p[k]);
                hi[k] = hi[k].max(p[k]);
            }
            worst = worst.max(norm(|| (0..3).map(|k| p[k] - q[k])));
        }
    }
    let diagonal = norm(|| (0..3).map(|k| hi[k] - lo[k]));
    if worst == 0.0 {
        0.0
    } else {
        worst / diagonal
    }
}

/// Bits per vertex and frame of a file of `bytes` bytes.
pub fn bpvf(bytes: usize, vertices: usize, frames: usize) -> f64 {
    8.0 * bytes as f64 / (vertices as f64 * frames as f64)
}
