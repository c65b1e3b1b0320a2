//! Analysis in a linear shape space (thesis 5.5.3): the weights whose synthesis is nearest
//! to a given geometry on K, in the least-squares sense over all 3V coordinates.
//!
//! With B the 3V × n matrix whose columns are the bases, the general weights minimise
//! `‖B w − g‖`; the affine weights (Σw = 1) are `w = e₀ + (0, u)` with u minimising
//! `‖D u − (g − V₀)‖`, D the 3V × (n − 1) matrix of differences `Vᵢ − V₀`. Both matrices are
//! factored once by a thin Householder QR (faer), `B = Q R`; a shape then costs one pass
//! for `c = Qᵀ x`, a k × k back-substitution `R w = c`, and one pass for the projection
//! `Q c` and its residual. QR rather than the normal equations keeps the weights accurate
//! to rounding even when bases are close (the normal equations square the condition
//! number). A base that is a combination of the earlier ones makes a diagonal entry of R
//! vanish; that is a typed error ([`SpaceError::Dependent`]) rather than a minimum-norm
//! answer, because the weights would not be unique.

use rayon::prelude::*;

use super::{check_geometry, Space, SpaceError};
use crate::kernel::Point3;
use crate::mesh::VertexData;

/// Relative size below which a diagonal entry of R counts as zero: the column is then a
/// combination of the earlier ones to within about 10⁶ roundings.
const RANK_TOLERANCE: f64 = 1e-10;

/// Rows (coordinates) per parallel task of the products with Q.
const ROW_CHUNK: usize = 8192;

/// How far a geometry is from its projection onto the space, per vertex.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Residual {
    /// Root mean square over vertices of the distance to the projection.
    pub rms: f64,
    /// The largest distance.
    pub max: f64,
    /// The vertex where it occurs.
    pub max_vertex: usize,
}

/// The weights of a geometry in a space, and how well they reproduce it.
#[derive(Clone, Debug, PartialEq)]
pub struct Fit {
    /// One weight per base (summing to one for the affine fit).
    pub weights: Vec<f64>,
    /// Distance of the geometry from `projection`.
    pub residual: Residual,
    /// The synthesis of `weights`: the point of the space nearest to the geometry.
    pub projection: VertexData<Point3>,
}

/// A thin QR factorization `M = Q R` of a tall matrix with k columns.
#[derive(Clone, Debug)]
struct ThinQr {
    /// The k orthonormal columns of Q, each of length 3V.
    q: Vec<Vec<f64>>,
    /// R, k × k upper triangular, row-major.
    r: Vec<f64>,
}

impl ThinQr {
    /// Factors the matrix whose columns are `columns` (all of one length); the error
    /// carries the first dependent column.
    fn new(columns: &[Vec<f64>]) -> Result<ThinQr, Option<usize>> {
        let k = columns.len();
        if k == 0 {
            return Ok(ThinQr {
                q: Vec::new(),
                r: Vec::new(),
            });
        }
        // Classical Gram–Schmidt with one reorthogonalisation ("twice is enough"): as
        // accurate as Householder for the few columns of a space, and a handful of
        // streaming passes over 3V rows instead of a general dense factorization.
        let mut q: Vec<Vec<f64>> = Vec::with_capacity(k);
        let mut r = vec![0.0; k * k];
        let scale = columns.iter().map(|c| scaled_norm(c)).fold(0.0, f64::max);
        for (j, c) in columns.iter().enumerate() {
            let mut v = c.clone();
            for _ in 0..2 {
                let coefficients: Vec<f64> = q.par_iter().map(|qi| dot(qi, &v)).collect();
                for (i, (qi, &rij)) in q.iter().zip(&coefficients).enumerate() {
                    r[i * k + j] += rij;
                    v.par_iter_mut()
                        .zip(qi.par_iter())
                        .for_each(|(x, &y)| *x -= rij * y);
                }
            }
            let d = scaled_norm(&v);
            if d.is_nan() || d <= RANK_TOLERANCE * scale {
                return Err(Some(j));
            }
            r[j * k + j] = d;
            v.par_iter_mut().for_each(|x| *x /= d);
            q.push(v);
        }
        Ok(ThinQr { q, r })
    }

    fn k(&self) -> usize {
        self.q.len()
    }

    /// `Qᵀ x`, summed per chunk in parallel and the chunks in order (deterministic).
    fn qt(&self, x: &[f64]) -> Vec<f64> {
        let k = self.k();
        let partial: Vec<Vec<f64>> = x
            .par_chunks(ROW_CHUNK)
            .enumerate()
            .map(|(c, xs)| {
                let start = c * ROW_CHUNK;
                self.q
                    .iter()
                    .map(|q| {
                        q[start..start + xs.len()]
                            .iter()
                            .zip(xs)
                            .map(|(a, b)| a * b)
                            .sum::<f64>()
                    })
                    .collect()
            })
            .collect();
        let mut c = vec![0.0; k];
        for p in partial {
            for (ci, pi) in c.iter_mut().zip(p) {
                *ci += pi;
            }
        }
        c
    }

    /// Solves `R y = c` by back-substitution.
    fn solve_r(&self, c: &[f64]) -> Vec<f64> {
        let k = self.k();
        let mut y = c.to_vec();
        for i in (0..k).rev() {
            let row = &self.r[i * k..(i + 1) * k];
            let s = y[i]
                - row[i + 1..]
                    .iter()
                    .zip(&y[i + 1..])
                    .map(|(a, b)| a * b)
                    .sum::<f64>();
            y[i] = s / row[i];
        }
        y
    }

    /// `offset + Q c` into `out` (flat, 3V).
    fn expand(&self, c: &[f64], offset: Option<&[f64]>, out: &mut [f64]) {
        out.par_chunks_mut(ROW_CHUNK).enumerate().for_each(|(ch, o)| {
            let start = ch * ROW_CHUNK;
            let len = o.len();
            match offset {
                Some(v) => o.copy_from_slice(&v[start..start + o.len()]),
                None => o.fill(0.0),
            }
            for (q, &cj) in self.q.iter().zip(c) {
                for (x, &qv) in o.iter_mut().zip(&q[start..start + len]) {
                    *x += cj * qv;
                }
            }
        });
    }
}

/// The factored analysis of a [`Space`]: both the affine and the general least-squares
/// problems, so that each shape costs two passes over 3V × n numbers.
#[derive(Clone, Debug)]
pub struct Analysis {
    vertex_count: usize,
    /// V₀, flat: the origin of the affine fit.
    base0: Vec<f64>,
    /// QR of the differences `Vᵢ − V₀`, i ≥ 1.
    affine: ThinQr,
    /// QR of the bases.
    general: ThinQr,
}

impl Analysis {
    /// Factors the two least-squares problems of `space`.
    ///
    /// # Errors
    /// [`SpaceError::Dependent`] naming the first dependent base.
    pub fn new(space: &Space) -> Result<Analysis, SpaceError> {
        let shapes = space.shapes();
        let flat = |i: usize| shapes.geometries()[i].values().as_flattened();
        let base0 = flat(0).to_vec();
        let dependent = |base: usize, kind: &'static str| SpaceError::Dependent {
            base,
            name: shapes.name(base).unwrap_or_default().to_string(),
            kind,
        };
        let diffs: Vec<Vec<f64>> = (1..shapes.len())
            .map(|i| flat(i).iter().zip(&base0).map(|(a, b)| a - b).collect())
            .collect();
        let affine = ThinQr::new(&diffs).map_err(|j| dependent(j.map_or(0, |j| j + 1), "affine"))?;
        drop(diffs);
        let columns: Vec<Vec<f64>> = (0..shapes.len()).map(|i| flat(i).to_vec()).collect();
        let general = ThinQr::new(&columns).map_err(|j| dependent(j.unwrap_or(0), "linear"))?;
        Ok(Analysis {
            vertex_count: space.vertex_count(),
            base0,
            affine,
            general,
        })
    }

    /// Number of bases.
    pub fn base_count(&self) -> usize {
        self.general.k()
    }

    /// The affine weights (Σw = 1) of `geometry`: the point of the affine space of the
    /// bases nearest to it, and the residual.
    ///
    /// # Errors
    /// [`SpaceError::PointCount`] unless one point per vertex of K;
    /// [`SpaceError::NonFiniteCoordinate`].
    ///
    /// # Complexity
    /// O(n V): two passes over n columns of length 3V, in parallel.
    pub fn weights(&self, geometry: &VertexData<Point3>) -> Result<Fit, SpaceError> {
        check_geometry(geometry.values(), self.vertex_count)?;
        let g = geometry.values().as_flattened();
        let x: Vec<f64> = g
            .par_iter()
            .zip(self.base0.par_iter())
            .map(|(a, b)| a - b)
            .collect();
        let c = self.affine.qt(&x);
        let u = self.affine.solve_r(&c);
        let mut weights = Vec::with_capacity(u.len() + 1);
        weights.push(1.0 - u.iter().sum::<f64>());
        weights.extend_from_slice(&u);
        let mut projection = vec![0.0; g.len()];
        self.affine.expand(&c, Some(&self.base0), &mut projection);
        Ok(finish(weights, projection, g))
    }

    /// The general weights (any sum) of `geometry`: the point of the linear span of the
    /// bases nearest to it, and the residual.
    ///
    /// # Errors
    /// As [`Analysis::weights`].
    pub fn general_weights(&self, geometry: &VertexData<Point3>) -> Result<Fit, SpaceError> {
        check_geometry(geometry.values(), self.vertex_count)?;
        let g = geometry.values().as_flattened();
        let c = self.general.qt(g);
        let weights = self.general.solve_r(&c);
        let mut projection = vec![0.0; g.len()];
        self.general.expand(&c, None, &mut projection);
        Ok(finish(weights, projection, g))
    }
}

/// Packs a fit: the projection as points and its per-vertex distance to `g`.
fn finish(weights: Vec<f64>, projection: Vec<f64>, g: &[f64]) -> Fit {
    let points: Vec<Point3> = projection.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect();
    let residual = residual(&points, g);
    Fit {
        weights,
        residual,
        projection: VertexData::from_vec(points),
    }
}

/// RMS and largest distance between `points` and the flat coordinates `g`.
pub(crate) fn residual(points: &[Point3], g: &[f64]) -> Residual {
    let (sum, max, max_vertex) =
        points
            .iter()
            .zip(g.chunks_exact(3))
            .enumerate()
            .fold((0.0, 0.0, 0), |(s, m, mv), (v, (p, q))| {
                let d2 = (p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2);
                let d = d2.sqrt();
                if d > m {
                    (s + d2, d, v)
                } else {
                    (s + d2, m, mv)
                }
            });
    Residual {
        rms: (sum / points.len().max(1) as f64).sqrt(),
        max,
        max_vertex,
    }
}

/// `a · b`, in parallel chunks.
fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.par_chunks(4096)
        .zip(b.par_chunks(4096))
        .map(|(x, y)| x.iter().zip(y).map(|(p, q)| p * q).sum::<f64>())
        .sum()
}

/// `|a|`, right over the whole finite range: the entries are scaled by a power of two
/// that brings the largest to [1, 2) before squaring.
fn scaled_norm(a: &[f64]) -> f64 {
    let largest = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
    if largest == 0.0 || !largest.is_finite() {
        return largest;
    }
    let e = largest.log2().floor() as i32;
    let s = 2f64.powi(-e.clamp(-1000, 1000));
    let sum: f64 = a
        .par_chunks(4096)
        .map(|x| x.iter().map(|v| (v * s) * (v * s)).sum::<f64>())
        .sum();
    sum.sqrt() / s
}
