//! Compression choices: the decomposition, the quantization step from a bit budget or
//! an error target, and the stream; and decompression back to frames.

use std::sync::Arc;

use super::error::AnimError;
use super::metrics::kg_error;
use super::pca::{DataMatrix, Decomposition, Layout};
use super::quantize::Quantized;
use super::stream::{read, write};
use crate::mesh::{ShapeSet, Topology};

/// How fine to quantize.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Quality {
    /// The step is 2⁻ᴮ of the largest value of the most important basis, so that basis
    /// gets about B + 1 bits per value and the others fewer, by importance.
    Bits(u32),
    /// The largest step whose KG error is at most this (percent), found by search; the
    /// result is within 5 % below the target when the error is continuous enough there.
    KgError(f64),
}

/// Options of [`compress`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Options {
    /// Samples are frames or vertices (see [`Layout`]).
    pub layout: Layout,
    /// Normalize frames to centroid and principal axes first.
    pub normalized: bool,
    /// At most this many bases (all that quantize to something otherwise).
    pub max_bases: Option<usize>,
    /// Quantization.
    pub quality: Quality,
}

impl Default for Options {
    /// Trajectory PCA without normalization (measured best on the shared sequences; the
    /// affine motion it would remove costs trajectory PCA only 4 bases), 12 bits.
    fn default() -> Options {
        Options {
            layout: Layout::Trajectories,
            normalized: false,
            max_bases: None,
            quality: Quality::Bits(12),
        }
    }
}

/// A decomposed animation, ready to be quantized at any step.
#[derive(Clone, Debug)]
pub struct Analysis {
    set: ShapeSet,
    data: DataMatrix,
    /// The PCA.
    pub decomposition: Decomposition,
}

/// The result of [`compress`].
#[derive(Clone, Debug)]
pub struct Compressed {
    /// The `.ssa` stream.
    pub bytes: Vec<u8>,
    /// What it stores.
    pub quantized: Quantized,
    /// KG error of the full stream against the input, in percent.
    pub kg_error: f64,
}

impl Analysis {
    /// Lays out and decomposes `set`.
    ///
    /// # Errors
    /// [`AnimError::Svd`].
    pub fn new(set: &ShapeSet, layout: Layout, normalized: bool) -> Result<Analysis, AnimError> {
        let data = DataMatrix::new(set, layout, normalized);
        let decomposition = Decomposition::new(&data)?;
        Ok(Analysis {
            set: set.clone(),
            data,
            decomposition,
        })
    }

    /// The input frames.
    pub fn set(&self) -> &ShapeSet {
        &self.set
    }

    /// The step of [`Quality::Bits`]`(bits)`.
    pub fn step_for_bits(&self, bits: u32) -> f64 {
        let d = &self.decomposition;
        let top = match (d.singular.first(), d.coefficients.first(), d.bases.first()) {
            (Some(&s), Some(u), Some(w)) if s > 0.0 => {
                u.iter().chain(w).fold(0.0f64, |m, x| m.max((s * x).abs()))
            }
            _ => d.mean.iter().fold(0.0f64, |m, x| m.max(x.abs())),
        };
        let top = if top > 0.0 { top } else { 1.0 };
        top * 2f64.powi(-(bits.min(1000) as i32))
    }

    /// The quantization at `step` with at most `max_bases` bases.
    ///
    /// # Errors
    /// [`AnimError::Parameter`] if the step is too small for the values.
    pub fn quantize(&self, step: f64, max_bases: Option<usize>) -> Result<Quantized, AnimError> {
        Quantized::new(
            &self.decomposition,
            self.data.layout,
            self.data.frames,
            self.data.vertices,
            &self.data.maps,
            step,
            max_bases.unwrap_or(usize::MAX),
        )
        .ok_or_else(|| AnimError::Parameter(format!("quantization step {step:e} is too small for the data")))
    }

    /// KG error of `q` (all its bases) against the input.
    pub fn kg_error_of(&self, q: &Quantized) -> f64 {
        kg_error(self.set.geometries(), &q.model(usize::MAX).play())
    }

    /// The largest step (found by a secant search in log step, then bisection) whose KG
    /// error is at most `target`, stopping as soon as it is within 5 % below it.
    ///
    /// # Errors
    /// [`AnimError::Parameter`] if `target` is not positive or is out of reach with
    /// `max_bases` bases.
    pub fn step_for_kg(&self, target: f64, max_bases: Option<usize>) -> Result<(Quantized, f64), AnimError> {
        if !(target.is_finite() && target > 0.0) {
            return Err(AnimError::Parameter(format!(
                "KG error target {target} is not positive"
            )));
        }
        let mut step = self.step_for_bits(8);
        let mut below: Option<(f64, Quantized, f64)> = None; // largest step with kg ≤ target
        let mut above: Option<f64> = None; // smallest step with kg > target
        for _ in 0..60 {
            let (q, kg) = match self.quantize(step, max_bases) {
                Ok(q) => {
                    let kg = self.kg_error_of(&q);
                    (Some(q), kg)
                }
                Err(_) => (None, 0.0),
            };
            if kg <= target {
                if let Some(q) = q {
                    if kg >= 0.95 * target {
                        return Ok((q, kg));
                    }
                    if below.as_ref().is_none_or(|b| step > b.0) {
                        below = Some((step, q, kg));
                    }
                }
            } else if above.is_none_or(|a| step < a) {
                above = Some(step);
            }
            // Error grows about linearly with the step: aim at 97.5 % of the target,
            // kept strictly inside the bracket.
            let guess = if kg > 0.0 {
                step * (0.975 * target / kg)
            } else {
                step * 4.0
            };
            let lo = below.as_ref().map(|b| b.0);
            step = match (lo, above) {
                (Some(l), Some(h)) if guess <= l || guess >= h => (l * h).sqrt(),
                (Some(l), None) if guess <= l => l * 2.0,
                (None, Some(h)) if guess >= h => h / 2.0,
                _ => guess,
            };
            if let (Some(l), Some(h)) = (lo, above) {
                if h / l < 1.0 + 1e-9 {
                    break;
                }
            }
        }
        match below {
            Some((_, q, kg)) => Ok((q, kg)),
            None => Err(AnimError::Parameter(format!(
                "KG error {target} % is out of reach{}",
                max_bases.map_or(String::new(), |k| format!(" with {k} bases"))
            ))),
        }
    }
}

/// Compresses `set` into an `.ssa` stream.
///
/// # Errors
/// [`AnimError::Svd`], [`AnimError::Parameter`] (step too small, target out of reach).
pub fn compress(set: &ShapeSet, options: &Options) -> Result<Compressed, AnimError> {
    let analysis = Analysis::new(set, options.layout, options.normalized)?;
    let (quantized, kg) = match options.quality {
        Quality::Bits(b) => {
            let q = analysis.quantize(analysis.step_for_bits(b), options.max_bases)?;
            let kg = analysis.kg_error_of(&q);
            (q, kg)
        }
        Quality::KgError(e) => analysis.step_for_kg(e, options.max_bases)?,
    };
    Ok(Compressed {
        bytes: write(&quantized, set.topology()),
        quantized,
        kg_error: kg,
    })
}

/// Decodes an `.ssa` stream (strictly) with at most `max_bases` bases into frames named
/// `0001`, `0002`, ….
///
/// # Errors
/// [`AnimError::Stream`] naming the bad chunk.
pub fn decompress(bytes: &[u8], max_bases: Option<usize>) -> Result<ShapeSet, AnimError> {
    let (q, topology): (Quantized, Arc<Topology>) = read(bytes, max_bases)?;
    let frames = q.model(usize::MAX).play();
    super::sequence::from_frames(
        topology,
        frames.into_iter().map(|g| g.values().to_vec()).collect(),
    )
    .map_err(|e| AnimError::stream("file", 0, format!("decoded frames: {e}")))
}
