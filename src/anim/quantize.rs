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

/// A dequantized decomposition, laid out for playing one frame fast.
#[derive(Clone, Debug)]
pub struct Model {
    layout: Layout,
    frames: usize,
    vertices: usize,
    k: usize,
    maps: Vec<Affine>,
    mean: Vec<f64>,
    /// n × k, sample-major: Δ²·q_u / σ.
    coefficients: Vec<f64>,
    /// d × k, dimension-major: q_w.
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
        let (f, v, k) = (self.frames, self.vertices, self.k);
        let map = self.maps.get(t);
        let mut out = vec![[0.0; 3]; v];
        out.par_chunks_mut(4096).enumerate().for_each(|(chunk, slice)| {
            for (o, p) in slice.iter_mut().enumerate() {
                let i = chunk * 4096 + o;
                let q: Point3 = std::array::from_fn(|c| {
                    let (sample, dim) = match self.layout {
                        Layout::Shapes => (t, 3 * i + c),
                        Layout::Trajectories => (i, c * f + t),
                    };
                    self.mean[dim]
                        + dot(
                            &self.coefficients[sample * k..sample * k + k],
                            &self.bases[dim * k..dim * k + k],
                        )
                });
                *p = map.map_or(q, |m| m.apply(q));
            }
        });
        VertexData::from_vec(out)
    }

    /// All frames.
    pub fn play(&self) -> Vec<VertexData<Point3>> {
        (0..self.frames).map(|t| self.frame(t)).collect()
    }
}

/// `a · b` with four independent accumulators, so that the compiler can vectorize it.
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
