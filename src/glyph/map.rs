//! Maps from data to shape-space weights, fitted to the examples (thesis §6.3).
//!
//! Both kinds work in the *affine hull of the examples*: with the examples' centroid x̄
//! and an orthonormal basis `Vr` of the directions the centred examples span (rank `r`,
//! from a singular value decomposition, singular values below [`HULL_TOLERANCE`] · σ_max
//! counting as zero), a data point `x` has hull coordinates `z = Vrᵀ (x − x̄)`.
//!
//! - **Affine** (§6.3.1): `w(x) = ȳ + Aᵀ z`, `A` the least-squares fit of the centred
//!   example weights on `z`. With `k ≥ d + 1` examples in general position `r = d` and this
//!   is the ordinary least-squares affine map; with fewer it is the minimum-norm
//!   least-squares one: directions of the data that no two examples differ in do not
//!   change the weights. One example gives the constant map (every glyph is that shape).
//! - **Radial basis** (§6.3.2): `w(x) = Σⱼ cⱼ φ(‖x − xⱼ‖) + a₀ + aᵀ z`, with `φ` the
//!   thin-plate spline `r² ln r` or the Gaussian `exp(−(r / width)²)`, solved from the
//!   saddle-point system `[Φ P; Pᵀ 0] [c; a] = [Y; 0]`, `P = [1 Z]`. It meets every
//!   example exactly. Because the affine part lives in the hull, `P` always has full
//!   column rank, so the system is regular for any set of distinct examples (the
//!   thin-plate kernel is conditionally positive definite of order 2, the Gaussian
//!   positive definite); coincident examples are a typed error, and so is a system whose
//!   condition number exceeds 10¹² (e.g. a Gaussian far narrower or wider than the
//!   examples' spacing).
//!
//! Distances are measured in the normalised columns ([`Normalization`], z-scores by
//! default), which the affine map does not depend on but the radial one does.

use nalgebra::{DMatrix, DVector};

use super::error::GlyphError;
use super::examples::Examples;
use super::table::{Normalization, Scaling, Table};

/// The radial function of a radial basis map.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Kernel {
    /// `φ(r) = r² ln r` (φ(0) = 0): the smoothest interpolant (least bending energy in
    /// the plane), no parameter to choose.
    ThinPlate,
    /// `φ(r) = exp(−(r / width)²)`, `width` in normalised units: each example's influence
    /// fades over about `width`, beyond which the affine part takes over.
    Gaussian {
        /// Finite and positive.
        width: f64,
    },
}

impl Kernel {
    fn eval(self, r2: f64) -> f64 {
        match self {
            Kernel::ThinPlate => {
                if r2 > 0.0 {
                    0.5 * r2 * r2.ln()
                } else {
                    0.0
                }
            }
            Kernel::Gaussian { width } => (-r2 / (width * width)).exp(),
        }
    }
}

/// Singular values of the centred examples below this fraction of the largest are
/// taken as zero: directions the examples span only to rounding (e.g. examples on a line
/// up to the digits of a CSV file). Kept, such a direction would make the affine part
/// huge along it and the radial basis system singular.
pub const HULL_TOLERANCE: f64 = 1e-9;

/// Largest accepted condition number of the radial basis system.
const MAX_CONDITION: f64 = 1e12;

/// The radial part of a map: centres and their coefficients.
#[derive(Clone, Debug, PartialEq)]
struct Radial {
    kernel: Kernel,
    /// `k × d`, the examples' normalised points.
    centres: DMatrix<f64>,
    /// `k × m`.
    coefficients: DMatrix<f64>,
}

/// A map from the rows of a table to shape-space weights (see the module documentation).
#[derive(Clone, Debug, PartialEq)]
pub struct Map {
    scaling: Scaling,
    /// `n × d`, every row of the table, normalised.
    points: DMatrix<f64>,
    /// The examples' centroid (normalised), length `d`.
    centroid: DVector<f64>,
    /// `d × r`, orthonormal directions of the examples' hull.
    hull: DMatrix<f64>,
    /// `(r + 1) × m`: the constant row, then the linear part in hull coordinates.
    affine: DMatrix<f64>,
    radial: Option<Radial>,
}

/// Normalised table rows, examples' points and weights, and the hull.
struct Setup {
    scaling: Scaling,
    points: DMatrix<f64>,
    centres: DMatrix<f64>,
    weights: DMatrix<f64>,
    centroid: DVector<f64>,
    hull: DMatrix<f64>,
    /// `k × r` hull coordinates of the examples.
    z: DMatrix<f64>,
}

fn setup(table: &Table, examples: &Examples, normalization: Normalization) -> Result<Setup, GlyphError> {
    let (n, d) = (table.row_count(), table.column_count());
    let (k, m) = (examples.len(), examples.base_count());
    let scaling = table.scaling(normalization);
    let mut points = DMatrix::zeros(n, d);
    for i in 0..n {
        let row = table.row(i).ok_or(GlyphError::NoSuchRow { row: i, rows: n })?;
        for (c, x) in scaling.apply(row).into_iter().enumerate() {
            points[(i, c)] = x;
        }
    }
    let mut centres = DMatrix::zeros(k, d);
    let mut weights = DMatrix::zeros(k, m);
    for (j, (&row, w)) in examples.rows().iter().zip(examples.weights()).enumerate() {
        if row >= n {
            return Err(GlyphError::NoSuchRow { row, rows: n });
        }
        centres.set_row(j, &points.row(row));
        for (b, &x) in w.iter().enumerate() {
            weights[(j, b)] = x;
        }
    }
    let centroid: DVector<f64> = centres.row_mean().transpose();
    let mut centred = centres.clone();
    for j in 0..k {
        for c in 0..d {
            centred[(j, c)] -= centroid[c];
        }
    }
    let svd = centred.clone().svd(false, true);
    let sigma_max = svd.singular_values.max();
    let tol = HULL_TOLERANCE * sigma_max;
    let v_t = svd.v_t.ok_or(GlyphError::Singular {
        condition: f64::INFINITY,
    })?;
    let keep: Vec<usize> = (0..svd.singular_values.len())
        .filter(|&i| sigma_max > 0.0 && svd.singular_values[i] > tol)
        .collect();
    let mut hull = DMatrix::zeros(d, keep.len());
    for (col, &i) in keep.iter().enumerate() {
        for c in 0..d {
            hull[(c, col)] = v_t[(i, c)];
        }
    }
    let z = &centred * &hull;
    Ok(Setup {
        scaling,
        points,
        centres,
        weights,
        centroid,
        hull,
        z,
    })
}

impl Map {
    /// The least-squares affine map on z-scored columns (see the module documentation).
    ///
    /// # Errors
    /// As [`Map::affine_with`].
    pub fn affine(table: &Table, examples: &Examples) -> Result<Map, GlyphError> {
        Map::affine_with(table, examples, Normalization::ZScore)
    }

    /// The least-squares affine map (minimum-norm when the examples span fewer than `d`
    /// directions), columns scaled by `normalization`.
    ///
    /// # Errors
    /// [`GlyphError::NoSuchRow`] when `examples` were matched to a larger table.
    ///
    /// # Complexity
    /// O(n·d + k·d·min(k, d)) for n rows, d columns, k examples.
    pub fn affine_with(
        table: &Table,
        examples: &Examples,
        normalization: Normalization,
    ) -> Result<Map, GlyphError> {
        let s = setup(table, examples, normalization)?;
        let (k, m, r) = (s.weights.nrows(), s.weights.ncols(), s.z.ncols());
        let mean: DVector<f64> = s.weights.row_mean().transpose();
        let mut centred = s.weights.clone();
        for j in 0..k {
            for b in 0..m {
                centred[(j, b)] -= mean[b];
            }
        }
        let mut affine = DMatrix::zeros(r + 1, m);
        affine.set_row(0, &mean.transpose());
        if r > 0 {
            // z has full column rank r by construction: solve the normal equations by SVD.
            let svd = s.z.clone().svd(true, true);
            let linear = svd.solve(&centred, 0.0).map_err(|_| GlyphError::Singular {
                condition: f64::INFINITY,
            })?;
            affine.view_mut((1, 0), (r, m)).copy_from(&linear);
        }
        Ok(Map {
            scaling: s.scaling,
            points: s.points,
            centroid: s.centroid,
            hull: s.hull,
            affine,
            radial: None,
        })
    }

    /// The radial basis map with `kernel` on z-scored columns (see the module
    /// documentation).
    ///
    /// # Errors
    /// As [`Map::rbf_with`].
    pub fn rbf(table: &Table, examples: &Examples, kernel: Kernel) -> Result<Map, GlyphError> {
        Map::rbf_with(table, examples, kernel, Normalization::ZScore)
    }

    /// The radial basis map with `kernel` and an affine part, meeting every example
    /// exactly, columns scaled by `normalization`.
    ///
    /// # Errors
    /// [`GlyphError::BadWidth`] for a Gaussian width that is not finite and positive,
    /// [`GlyphError::CoincidentExamples`] when two examples have the same normalised
    /// values, [`GlyphError::Singular`] when the system's condition number exceeds 10¹².
    ///
    /// # Complexity
    /// O(n·d + k²·d + (k + r)³).
    pub fn rbf_with(
        table: &Table,
        examples: &Examples,
        kernel: Kernel,
        normalization: Normalization,
    ) -> Result<Map, GlyphError> {
        if let Kernel::Gaussian { width } = kernel {
            if !(width.is_finite() && width > 0.0) {
                return Err(GlyphError::BadWidth { width });
            }
        }
        let s = setup(table, examples, normalization)?;
        let (k, m, r) = (s.weights.nrows(), s.weights.ncols(), s.z.ncols());
        for a in 0..k {
            for b in a + 1..k {
                if s.centres.row(a) == s.centres.row(b) {
                    let label = |j: usize| table.labels()[examples.rows()[j]].clone();
                    return Err(GlyphError::CoincidentExamples {
                        first: label(a),
                        second: label(b),
                    });
                }
            }
        }
        let size = k + r + 1;
        let mut system = DMatrix::zeros(size, size);
        for a in 0..k {
            for b in 0..k {
                let r2 = (s.centres.row(a) - s.centres.row(b)).norm_squared();
                system[(a, b)] = kernel.eval(r2);
            }
            system[(a, k)] = 1.0;
            system[(k, a)] = 1.0;
            for i in 0..r {
                system[(a, k + 1 + i)] = s.z[(a, i)];
                system[(k + 1 + i, a)] = s.z[(a, i)];
            }
        }
        let mut rhs = DMatrix::zeros(size, m);
        rhs.view_mut((0, 0), (k, m)).copy_from(&s.weights);
        let svd = system.svd(true, true);
        let (hi, lo) = (svd.singular_values.max(), svd.singular_values.min());
        let condition = hi / lo;
        if !(condition.is_finite() && condition <= MAX_CONDITION) {
            return Err(GlyphError::Singular { condition });
        }
        let solution = svd
            .solve(&rhs, 0.0)
            .map_err(|_| GlyphError::Singular { condition })?;
        let coefficients = solution.rows(0, k).into_owned();
        let affine = solution.rows(k, r + 1).into_owned();
        Ok(Map {
            scaling: s.scaling,
            points: s.points,
            centroid: s.centroid,
            hull: s.hull,
            affine,
            radial: Some(Radial {
                kernel,
                centres: s.centres,
                coefficients,
            }),
        })
    }

    /// The number of bases `m` (length of every weight vector).
    pub fn base_count(&self) -> usize {
        self.affine.ncols()
    }

    /// The number of data rows the map was built over.
    pub fn row_count(&self) -> usize {
        self.points.nrows()
    }

    /// The dimension `r` of the examples' affine hull in the data space (at most
    /// `min(k − 1, d)`): how many independent directions of the data the map sees.
    pub fn hull_dimension(&self) -> usize {
        self.hull.ncols()
    }

    /// The scaling applied to raw rows before mapping.
    pub fn scaling(&self) -> &Scaling {
        &self.scaling
    }

    fn eval(&self, x: &[f64]) -> Vec<f64> {
        let m = self.base_count();
        let r = self.hull.ncols();
        let mut w: Vec<f64> = (0..m).map(|b| self.affine[(0, b)]).collect();
        for i in 0..r {
            let z: f64 = (0..x.len())
                .map(|c| (x[c] - self.centroid[c]) * self.hull[(c, i)])
                .sum();
            for (b, wb) in w.iter_mut().enumerate() {
                *wb += z * self.affine[(1 + i, b)];
            }
        }
        if let Some(radial) = &self.radial {
            for j in 0..radial.centres.nrows() {
                let r2: f64 = (0..x.len())
                    .map(|c| {
                        let t = x[c] - radial.centres[(j, c)];
                        t * t
                    })
                    .sum();
                let phi = radial.kernel.eval(r2);
                for (b, wb) in w.iter_mut().enumerate() {
                    *wb += phi * radial.coefficients[(j, b)];
                }
            }
        }
        w
    }

    /// The weights of table row `row` (the glyph of that item is `Σ wᵢ Vᵢ`).
    ///
    /// # Panics
    /// When `row ≥ self.row_count()` (rows come from the table the map was built on).
    pub fn weights(&self, row: usize) -> Vec<f64> {
        let x: Vec<f64> = self.points.row(row).iter().copied().collect();
        self.eval(&x)
    }

    /// The weights of every table row, in order.
    pub fn all_weights(&self) -> Vec<Vec<f64>> {
        (0..self.row_count()).map(|i| self.weights(i)).collect()
    }

    /// The weights of a new item with raw (unnormalised) attribute values `values`, one
    /// per column of the table.
    ///
    /// # Errors
    /// [`GlyphError::Dimension`] for the wrong number of values; [`GlyphError::NotFinite`]
    /// for a non-finite one.
    pub fn weights_at(&self, values: &[f64]) -> Result<Vec<f64>, GlyphError> {
        let d = self.points.ncols();
        if values.len() != d {
            return Err(GlyphError::Dimension {
                found: values.len(),
                expected: d,
            });
        }
        if let Some((c, x)) = values.iter().enumerate().find(|(_, x)| !x.is_finite()) {
            return Err(GlyphError::NotFinite {
                line: 0,
                column: c.to_string(),
                value: x.to_string(),
            });
        }
        Ok(self.eval(&self.scaling.apply(values)))
    }
}

/// The mean distance between the examples in the normalised columns: a Gaussian width
/// that lets each example's influence reach its neighbours (the CLI's default width).
/// Zero for a single example.
pub fn mean_example_distance(table: &Table, examples: &Examples, normalization: Normalization) -> f64 {
    let scaling = table.scaling(normalization);
    let points: Vec<Vec<f64>> = examples
        .rows()
        .iter()
        .filter_map(|&r| table.row(r).map(|row| scaling.apply(row)))
        .collect();
    let (mut sum, mut count) = (0.0, 0usize);
    for a in 0..points.len() {
        for b in a + 1..points.len() {
            let d2: f64 = points[a]
                .iter()
                .zip(&points[b])
                .map(|(x, y)| (x - y) * (x - y))
                .sum();
            sum += d2.sqrt();
            count += 1;
        }
    }
    if count == 0 {
        0.0
    } else {
        sum / count as f64
    }
}
