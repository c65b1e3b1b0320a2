//! Quantization of a decomposition, with the step allocated by importance, and the
//! dequantized model that plays frames.
//!
//! With X − 1·meanᵀ ≈ Σ σ_j u_j w_jᵀ (unit u_j, w_j), the vectors σ_j·u_j and σ_j·w_j are
//! rounded to multiples of one step Δ, and a basis is played as (Δ·q_u)(Δ·q_w)ᵀ / σ_j. An
//! error of one step in either vector then costs the same distortion Δ²/12 per value for
//! every basis, which is the equal-slope condition of reverse water-filling at high rate:
//! a basis of small σ gets a coarse step relative to its unit vectors (few bits), and one
//! whose values all round to zero is dropped. The mean sample, shared by all n samples,
//! gets the step Δ/√n for the same reason. One number Δ thus sets the whole trade-off.

use rayon::prelude::*;

use super::normalize::Affine;
use super::pca::{samples, Decomposition, Layout};
use crate::kernel::Point3;
use crate::mesh::VertexData;

/// Largest quantized magnitude (so that predictions and residuals stay in range).
pub const MAX_QUANT: f64 = (1u64 << 52) as f64;

/// A quantized basis: σ and the integer vectors of σ·u and σ·w.
#[derive(Clone, Debug, PartialEq)]
pub struct QuantBasis {
    /// The singular value (kept exactly).
    pub sigma: f64,
    /// round(σ·u / Δ), one per sample.
    pub u: Vec<i64>,
    /// round(σ·w / Δ), one per dimension.
    pub w: Vec<i64>,
}

/// A quantized decomposition: everything an `.ssa` stream stores except connectivity.
#[derive(Clone, Debug, PartialEq)]
pub struct Quantized {
    /// The layout of samples.
    pub layout: Layout,
    /// Frames F.
    pub frames: usize,
    /// Vertices V.
    pub vertices: usize,
    /// The step Δ.
    pub step: f64,
    /// Per-frame normalization maps, or empty.
    pub maps: Vec<Affine>,
    /// round(mean / (Δ/√n)).
    pub mean: Vec<i64>,
    /// Bases in order of importance.
    pub bases: Vec<QuantBasis>,
}

/// `round(x / step)`, or None if it is not below [`MAX_QUANT`] in magnitude.
fn quant(x: f64, step: f64) -> Option<i64> {
    let q = (x / step).round();
    (q.abs() < MAX_QUANT).then_some(q as i64)
}

/// Whether σ·u rounds to zero everywhere at `step` and σ·w to values in range, known from
/// the largest magnitudes alone: |σ·x| ≤ σ·max|x| holds after rounding too, so the basis
/// would be dropped by the full quantization, which is skipped.
fn rounds_to_zero(s: f64, u: &[f64], w: &[f64], step: f64) -> bool {
    let largest = |v: &[f64]| {
        v.iter()
            .fold(0.0f64, |m, x| if x.abs() > m || x.is_nan() { x.abs() } else { m })
    };
    if !(s.is_finite() && s > 0.0) {
        return false;
    }
    let (mu, mw) = (largest(u), largest(w));
    mu.is_finite() && mw.is_finite() && s * mu / step < 0.5 && s * mw / step < MAX_QUANT / 2.0
}

/// The step of the mean for `n` samples.
pub fn mean_step(step: f64, n: usize) -> f64 {
    step / (n.max(1) as f64).sqrt()
}

impl Quantized {
    /// Quantizes the first `max_bases` bases of `dec` (for `frames` × `vertices` in
    /// `layout`, with normalization `maps`) with step `step`, dropping bases whose σ·u or
    /// σ·w rounds to zero everywhere. None if a value is too large for the step.
    pub fn new(
        dec: &Decomposition,
        layout: Layout,
        frames: usize,
        vertices: usize,
        maps: &[Affine],
        step: f64,
        max_bases: usize,
    ) -> Option<Quantized> {
        let n = samples(layout, frames, vertices);
        let ms = mean_step(step, n);
        let mean = dec
            .mean
            .iter()
            .map(|&m| quant(m, ms))
            .collect::<Option<Vec<_>>>()?;
        let mut bases = Vec::new();
        for j in 0..dec.len().min(max_bases) {
            let s = dec.singular[j];
            if rounds_to_zero(s, &dec.coefficients[j], &dec.bases[j], step) {
                continue;
            }
            let u = dec.coefficients[j]
                .iter()
                .map(|&x| quant(s * x, step))
                .collect::<Option<Vec<_>>>()?;
            let w = dec.bases[j]
                .iter()
                .map(|&x| quant(s * x, step))
                .collect::<Option<Vec<_>>>()?;
            if s > 0.0 && u.iter().any(|&x| x != 0) && w.iter().any(|&x| x != 0) {
                bases.push(QuantBasis { sigma: s, u, w });
            }
        }
        Some(Quantized {
            layout,
            frames,
            vertices,
            step,
            maps: maps.to_vec(),
            mean,
            bases,
        })
    }

    /// The row-major samples × dimensions matrix of the mean alone.
    pub fn mean_matrix(&self) -> Vec<f64> {
        let n = samples(self.layout, self.frames, self.vertices);
        let ms = mean_step(self.step, n);
        let mean: Vec<f64> = self.mean.iter().map(|&q| ms * q as f64).collect();
        let mut out = Vec::with_capacity(n * mean.len());
        for _ in 0..n {
            out.extend_from_slice(&mean);
        }
        out
    }

    /// Adds basis `j` (dequantized) to the row-major matrix `values`.
    pub fn add_basis(&self, j: usize, values: &mut [f64]) {
        let b = &self.bases[j];
        let u: Vec<f64> = b.u.iter().map(|&q| q as f64).collect();
        let w: Vec<f64> = b.w.iter().map(|&q| q as f64).collect();
        super::pca::add_outer(values, &u, &w, self.step * self.step / b.sigma);
    }

    /// The playable model of the first `k` bases.
    pub fn model(&self, k: usize) -> Model {
        let n = samples(self.layout, self.frames, self.vertices);
        let ms = mean_step(self.step, n);
        let k = k.min(self.bases.len());
        let d = self.mean.len();
        let mut coefficients = vec![0.0; n * k];
        let mut bases = vec![0.0; d * k];
        for (j, b) in self.bases[..k].iter().enumerate() {
            let scale = self.step * self.step / b.sigma;
            for (i, &q) in b.u.iter().enumerate() {
                coefficients[i * k + j] = scale * q as f64;
            }
            for (i, &q) in b.w.iter().enumerate() {
                bases[i * k + j] = q as f64;
            }
        }
        // The side whose vectors a frame reads in full is stored in lane blocks.
        let (coefficients, bases) = match self.layout {
            Layout::Trajectories => (lanes(&coefficients, k), bases),
            Layout::Shapes => (coefficients, lanes(&bases, k)),
        };
        Model {
            layout: self.layout,
            frames: self.frames,
            vertices: self.vertices,
            k,
            maps: self.maps.clone(),
            mean: self.mean.iter().map(|&q| ms * q as f64).collect(),
            coefficients,
            bases,
        }
    }
}

/// Values per lane block of [`Model`]: 4 rows side by side.
const LANES: usize = 4;
/// Rows per parallel task of [`Model::frame`].
const TASK_ROWS: usize = 2048;

/// The row-major `rows × k` matrix `m` in lane blocks: block b holds rows 4b … 4b + 3
/// as `[j][lane]`, rows past the end zero.
fn lanes(m: &[f64], k: usize) -> Vec<f64> {
    let rows = m.len().checked_div(k).unwrap_or(0);
    let mut out = vec![0.0; rows.div_ceil(LANES) * LANES * k];
    for (r, row) in m.chunks_exact(k.max(1)).enumerate() {
        let block = &mut out[(r / LANES) * LANES * k..][..LANES * k];
        for (j, &x) in row.iter().enumerate() {
            block[j * LANES + r % LANES] = x;
        }
    }
    out
}

/// A dequantized decomposition, laid out for playing one frame fast.
///
/// A played value is `mean + Σ_j coefficient_j · basis_j` over the sample's coefficients
/// and the dimension's basis values, summed as four partial sums s₀ … s₃ of the j ≡ 0 … 3
/// (mod 4) below the last multiple of 4, then `(s₀ + s₁) + (s₂ + s₃) + rest`. The vectors
/// a frame reads for every vertex (coefficients for trajectories, bases for shapes) are
/// stored four rows side by side, so that four such sums run in the lanes of one vector.
#[derive(Clone, Debug)]
pub struct Model {
    layout: Layout,
    frames: usize,
    vertices: usize,
    k: usize,
    maps: Vec<Affine>,
    mean: Vec<f64>,
    /// Δ²·q_u / σ: n × k, lane blocks for trajectories, row-major for shapes.
    coefficients: Vec<f64>,
    /// q_w: d × k, row-major for trajectories, lane blocks for shapes.
    bases: Vec<f64>,
}

impl Model {
    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.frames
    }

    /// Number of bases played.
    pub fn bases(&self) -> usize {
        self.k
    }

    /// Frame `t` (`t < frames()`), normalization undone.
    pub fn frame(&self, t: usize) -> VertexData<Point3> {
        let mut out = vec![[0.0; 3]; self.vertices];
        self.frame_into(t, &mut out);
        VertexData::from_vec(out)
    }

    /// Writes frame `t` into `out` (one point per vertex).
    fn frame_into(&self, t: usize, out: &mut [Point3]) {
        let (f, k) = (self.frames, self.k);
        let map = self.maps.get(t);
        let finish = |q: Point3| map.map_or(q, |m| m.apply(q));
        match self.layout {
            Layout::Trajectories => {
                // Vertex i is sample i; its coordinate c is dimension c·F + t.
                let rows: [&[f64]; 3] = std::array::from_fn(|c| &self.bases[(c * f + t) * k..][..k]);
                let mean: [f64; 3] = std::array::from_fn(|c| self.mean[c * f + t]);
                out.par_chunks_mut(TASK_ROWS)
                    .enumerate()
                    .for_each(|(task, points)| {
                        let blocks = &self.coefficients[task * TASK_ROWS * k..];
                        for_lane_dots(&rows, blocks, points.len().div_ceil(LANES), |b, dots| {
                            for (l, p) in points[b * LANES..].iter_mut().take(LANES).enumerate() {
                                *p = finish(std::array::from_fn(|c| mean[c] + dots[c][l]));
                            }
                        });
                    });
            }
            Layout::Shapes => {
                // Frame t is sample t; coordinate c of vertex i is dimension 3i + c.
                let row: [&[f64]; 1] = [&self.coefficients[t * k..][..k]];
                let values = (3 * self.vertices).div_ceil(LANES);
                let mut flat = vec![0.0; values * LANES];
                flat.par_chunks_mut(TASK_ROWS)
                    .enumerate()
                    .for_each(|(task, dims)| {
                        let blocks = &self.bases[task * TASK_ROWS * k..];
                        for_lane_dots(&row, blocks, dims.len() / LANES, |b, dots| {
                            dims[b * LANES..][..LANES].copy_from_slice(&dots[0]);
                        });
                    });
                for (i, p) in out.iter_mut().enumerate() {
                    *p = finish(std::array::from_fn(|c| self.mean[3 * i + c] + flat[3 * i + c]));
                }
            }
        }
    }

    /// All frames.
    pub fn play(&self) -> Vec<VertexData<Point3>> {
        (0..self.frames).map(|t| self.frame(t)).collect()
    }
}

/// Calls `emit(b, dots)` for the first `count` lane blocks b of `blocks` (see [`lanes`]),
/// with `dots[r][lane]` the sum of products of `rows[r]` and the lane in the order of the
/// [`Model`] documentation. Runs with the widest vector instructions of the machine.
fn for_lane_dots<const R: usize, E: FnMut(usize, [[f64; LANES]; R])>(
    rows: &[&[f64]; R],
    blocks: &[f64],
    count: usize,
    emit: E,
) {
    pulp::Arch::new().dispatch(LaneDots {
        rows,
        blocks,
        count,
        emit,
    });
}

/// The loop of [`for_lane_dots`], compiled for each instruction set.
struct LaneDots<'a, const R: usize, E> {
    rows: &'a [&'a [f64]; R],
    blocks: &'a [f64],
    count: usize,
    emit: E,
}

impl<const R: usize, E: FnMut(usize, [[f64; LANES]; R])> pulp::WithSimd for LaneDots<'_, R, E> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(mut self, _: S) {
        let k = self.rows.first().map_or(0, |r| r.len());
        for b in 0..self.count {
            let block = &self.blocks[b * LANES * k..][..LANES * k];
            let mut dots = [[0.0; LANES]; R];
            for (dot, row) in dots.iter_mut().zip(self.rows) {
                *dot = lane_dot(row, block);
            }
            (self.emit)(b, dots);
        }
    }
}

/// Sums of products of `row` with each lane of `block`. (The partial sums start at +0
/// and so are never −0: adding an empty rest, as [`Model`] documents, changes nothing.)
#[inline(always)]
fn lane_dot(row: &[f64], block: &[f64]) -> [f64; LANES] {
    let k = row.len();
    let whole = k / 4 * 4;
    let (mut s0, mut s1, mut s2, mut s3) =
        ([0.0f64; LANES], [0.0f64; LANES], [0.0f64; LANES], [0.0f64; LANES]);
    for (cols, ys) in block[..whole * LANES]
        .chunks_exact(4 * LANES)
        .zip(row[..whole].chunks_exact(4))
    {
        for l in 0..LANES {
            s0[l] += cols[l] * ys[0];
            s1[l] += cols[LANES + l] * ys[1];
            s2[l] += cols[2 * LANES + l] * ys[2];
            s3[l] += cols[3 * LANES + l] * ys[3];
        }
    }
    let mut out = [0.0; LANES];
    for l in 0..LANES {
        out[l] = (s0[l] + s1[l]) + (s2[l] + s3[l]);
    }
    if whole < k {
        for (l, o) in out.iter_mut().enumerate() {
            let rest: f64 = (whole..k).map(|j| block[j * LANES + l] * row[j]).sum();
            *o += rest;
        }
    }
    out
}

/// `a · b` in the order of the [`Model`] documentation, one sum at a time (the reference
/// of the tests).
#[cfg(test)]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let mut acc = [0.0f64; 4];
    let (ca, cb) = (a.chunks_exact(4), b.chunks_exact(4));
    let tail: f64 = ca
        .remainder()
        .iter()
        .zip(cb.remainder())
        .map(|(x, y)| x * y)
        .sum();
    for (x, y) in ca.zip(cb) {
        for l in 0..4 {
            acc[l] += x[l] * y[l];
        }
    }
    (acc[0] + acc[1]) + (acc[2] + acc[3]) + tail
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lane_dots_repeat_dot_bit_for_bit() {
        let mut state = 7u64;
        let mut next = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            // Values of very different magnitudes, so that any change of order shows.
            let m = ((state >> 11) as f64 / (1u64 << 53) as f64) - 0.5;
            m * 2f64.powi(((state >> 3) % 40) as i32 - 20)
        };
        for k in (0..=13).chain([31, 32, 33]) {
            let rows_count = 7;
            let m: Vec<f64> = (0..rows_count * k).map(|_| next()).collect();
            let blocked = lanes(&m, k);
            let r: [Vec<f64>; 3] = std::array::from_fn(|_| (0..k).map(|_| next()).collect());
            let rows: [&[f64]; 3] = std::array::from_fn(|c| r[c].as_slice());
            let mut seen = 0;
            for_lane_dots(&rows, &blocked, rows_count.div_ceil(LANES), |b, dots| {
                for (c, per_lane) in dots.iter().enumerate() {
                    for (l, got) in per_lane.iter().enumerate() {
                        let i = b * LANES + l;
                        if i < rows_count {
                            let want = dot(&m[i * k..][..k], rows[c]);
                            assert_eq!(got.to_bits(), want.to_bits(), "k {k} row {i} c {c}");
                            seen += 1;
                        }
                    }
                }
            });
            assert_eq!(seen, 3 * rows_count);
        }
    }
}
