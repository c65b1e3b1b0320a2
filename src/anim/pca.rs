//! PCA of an animation by thin SVD (faer), in one of two layouts.
//!
//! The data is a matrix X of `n` samples (rows) × `d` dimensions:
//! - [`Layout::Shapes`] (Alexa & Müller 2000): a sample is a frame, its `3V` coordinates
//!   `x₀ y₀ z₀ x₁ …`; bases are shapes, coefficients are per frame.
//! - [`Layout::Trajectories`]: a sample is a vertex, its `3F` coordinates over time
//!   (`x(0) … x(F−1) y(0) … z(F−1)`); bases are trajectories, coefficients are per vertex.
//!   An affine motion of the whole mesh has rank 4 here, so global motion costs 4 bases.
//!
//! With X − 1·meanᵀ = U·Σ·Wᵀ, basis j is the unit vector w_j, its singular value σ_j and its
//! per-sample coefficients u_j (unit); bases come sorted by decreasing σ.

use faer::Mat;

use super::error::AnimError;
use super::normalize::{normalize, Affine};
use crate::kernel::Point3;
use crate::mesh::{ShapeSet, VertexData};

/// How frames are laid out as samples (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Layout {
    /// Samples are frames, bases are shapes.
    Shapes,
    /// Samples are vertices, bases are trajectories.
    Trajectories,
}

/// A sequence as samples × dimensions, with the maps of an optional normalization.
#[derive(Clone, Debug)]
pub struct DataMatrix {
    /// The layout.
    pub layout: Layout,
    /// Number of frames F.
    pub frames: usize,
    /// Number of vertices V.
    pub vertices: usize,
    /// Row-major `n × d` values.
    pub values: Vec<f64>,
    /// Per-frame maps from normalized to original coordinates, or empty (not normalized).
    pub maps: Vec<Affine>,
}

impl DataMatrix {
    /// Lays out `set` in `layout`, normalized first (see [`normalize`]) when `normalized`.
    pub fn new(set: &ShapeSet, layout: Layout, normalized: bool) -> DataMatrix {
        let (frames, maps) = if normalized {
            let n = normalize(set);
            (n.frames, n.maps)
        } else {
            (set.geometries().to_vec(), Vec::new())
        };
        let f = frames.len();
        let v = set.vertex_count();
        let mut values = vec![0.0; 3 * f * v];
        for (t, g) in frames.iter().enumerate() {
            for (i, p) in g.values().iter().enumerate() {
                for c in 0..3 {
                    values[index(layout, f, v, t, i, c)] = p[c];
                }
            }
        }
        DataMatrix {
            layout,
            frames: f,
            vertices: v,
            values,
            maps,
        }
    }

    /// Number of samples n.
    pub fn samples(&self) -> usize {
        samples(self.layout, self.frames, self.vertices)
    }

    /// Number of dimensions d.
    pub fn dims(&self) -> usize {
        3 * self.frames * self.vertices / self.samples().max(1)
    }

    /// The frames of a matrix `values` laid out like this one (maps applied).
    pub fn frames_of(&self, values: &[f64]) -> Vec<VertexData<Point3>> {
        to_frames(self.layout, self.frames, self.vertices, values, &self.maps)
    }
}

/// Number of samples of `layout` for `f` frames of `v` vertices.
pub fn samples(layout: Layout, f: usize, v: usize) -> usize {
    match layout {
        Layout::Shapes => f,
        Layout::Trajectories => v,
    }
}

/// Position in the row-major matrix of frame `t`, vertex `i`, coordinate `c`.
pub fn index(layout: Layout, f: usize, v: usize, t: usize, i: usize, c: usize) -> usize {
    match layout {
        Layout::Shapes => t * 3 * v + 3 * i + c,
        Layout::Trajectories => i * 3 * f + c * f + t,
    }
}

/// The frames of the row-major matrix `values` (layout, `f` frames, `v` vertices), each
/// mapped back by its affine map when `maps` is not empty.
pub fn to_frames(
    layout: Layout,
    f: usize,
    v: usize,
    values: &[f64],
    maps: &[Affine],
) -> Vec<VertexData<Point3>> {
    (0..f)
        .map(|t| {
            VertexData::from_vec(
                (0..v)
                    .map(|i| {
                        let p = std::array::from_fn(|c| values[index(layout, f, v, t, i, c)]);
                        maps.get(t).map_or(p, |m| m.apply(p))
                    })
                    .collect(),
            )
        })
        .collect()
}

/// A PCA of a [`DataMatrix`]: mean sample and bases sorted by importance.
#[derive(Clone, Debug)]
pub struct Decomposition {
    /// The mean sample (length d).
    pub mean: Vec<f64>,
    /// Singular values σ_j, decreasing.
    pub singular: Vec<f64>,
    /// Unit bases w_j (length d each).
    pub bases: Vec<Vec<f64>>,
    /// Unit coefficient vectors u_j (length n each).
    pub coefficients: Vec<Vec<f64>>,
}

impl Decomposition {
    /// The thin SVD of `data` minus its mean sample.
    ///
    /// # Errors
    /// [`AnimError::Svd`] if the SVD does not converge.
    pub fn new(data: &DataMatrix) -> Result<Decomposition, AnimError> {
        let n = data.samples();
        let d = data.dims();
        let mut mean = vec![0.0; d];
        for row in data.values.chunks_exact(d.max(1)) {
            for (m, x) in mean.iter_mut().zip(row) {
                *m += x / n as f64;
            }
        }
        let centred = Mat::<f64>::from_fn(n, d, |i, j| data.values[i * d + j] - mean[j]);
        let svd = centred.thin_svd().map_err(|_| AnimError::Svd)?;
        let s = svd.S().column_vector();
        let r = n.min(d);
        let mut order: Vec<usize> = (0..r).collect();
        order.sort_by(|&a, &b| s[b].total_cmp(&s[a]));
        let (u, w) = (svd.U(), svd.V());
        Ok(Decomposition {
            mean,
            singular: order.iter().map(|&j| s[j]).collect(),
            bases: order
                .iter()
                .map(|&j| (0..d).map(|i| w[(i, j)]).collect())
                .collect(),
            coefficients: order
                .iter()
                .map(|&j| (0..n).map(|i| u[(i, j)]).collect())
                .collect(),
        })
    }

    /// Number of bases (min(n, d)).
    pub fn len(&self) -> usize {
        self.bases.len()
    }

    /// Whether there are no bases.
    pub fn is_empty(&self) -> bool {
        self.bases.is_empty()
    }

    /// The row-major `n × d` matrix rebuilt from the mean and the first `k` bases.
    pub fn reconstruct(&self, k: usize) -> Vec<f64> {
        let d = self.mean.len();
        let n = self.coefficients.first().map_or(0, Vec::len);
        let mut out = Vec::with_capacity(n * d);
        for _ in 0..n {
            out.extend_from_slice(&self.mean);
        }
        for j in 0..k.min(self.len()) {
            add_outer(&mut out, &self.coefficients[j], &self.bases[j], self.singular[j]);
        }
        out
    }
}

/// `out += scale · u·wᵀ` for the row-major `len(u) × len(w)` matrix `out`.
pub fn add_outer(out: &mut [f64], u: &[f64], w: &[f64], scale: f64) {
    use rayon::prelude::*;
    out.par_chunks_mut(w.len().max(1)).zip(u).for_each(|(row, &ui)| {
        let a = scale * ui;
        if a != 0.0 {
            for (o, wj) in row.iter_mut().zip(w) {
                *o += a * wj;
            }
        }
    });
}
