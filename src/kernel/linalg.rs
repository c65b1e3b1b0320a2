//! Small dense linear algebra for the vertex paths: polar decomposition M = R S of 3×3
//! and 2×2 matrices (R a proper rotation, S symmetric) and rotations between directions.
//!
//! These are *constructions* (floating point), not predicates: nothing combinatorial is
//! decided from them. They never panic; non-finite input is an error.
//!
//! # Convention for det M < 0 and singular M
//! From the SVD M = U Σ Vᵀ, R = U Vᵀ is orthogonal. If det(U Vᵀ) < 0 the column of U
//! belonging to the **smallest** singular value σ_min is negated, and σ_min with it, so
//! R = U' Vᵀ has det +1 and S = V diag(σ₁, …, −σ_min) Vᵀ. Then R S = M still, S is
//! symmetric, and S has one negative eigenvalue exactly when det M < 0 (for det M ≥ 0 it
//! is positive semidefinite: the usual polar decomposition). Flipping the smallest
//! singular direction is the choice that keeps R closest to the orthogonal polar factor.
//! For singular M the rotation is not unique; the SVD's choice is returned (for M = 0,
//! R = I and S = 0).
//!
//! Entries are pre-scaled by a power of two (exact) so that huge or tiny matrices do not
//! overflow inside the SVD, and every result is checked before it is returned: R
//! orthonormal to a few ulps with det +1, and ‖R S − M‖ a few ulps of ‖M‖ (max-norms).

use nalgebra::{DMatrix, Rotation3, SMatrix, Unit, Vector3};

/// The matrix types of this module's API, re-exported so callers need no direct
/// `nalgebra` dependency.
pub use nalgebra::{Matrix2, Matrix3};

use super::error::KernelError;
use super::Point3;

/// A polar decomposition `m = rotation · stretch`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Polar<const N: usize> {
    /// Proper rotation: orthonormal, det = +1.
    pub rotation: SMatrix<f64, N, N>,
    /// Symmetric; positive semidefinite unless det M < 0 (see the module docs).
    pub stretch: SMatrix<f64, N, N>,
}

/// Polar decomposition of a 3×3 matrix.
pub type Polar3 = Polar<3>;
/// Polar decomposition of a 2×2 matrix.
pub type Polar2 = Polar<2>;

/// Polar decomposition of a 3×3 matrix: `m = R S`, R proper rotation, S symmetric.
///
/// # Errors
/// [`KernelError::NonFiniteMatrix`] for a NaN or infinite entry,
/// [`KernelError::NoConvergence`] if the SVD fails (not observed in practice),
/// [`KernelError::InaccurateRotation`] if the computed factor is not orthonormal to
/// rounding or does not reproduce `m` to rounding (it is never returned then),
/// [`KernelError::StretchOverflow`] if S has an entry beyond the finite range (entries
/// of `m` near `f64::MAX`).
pub fn polar3(m: &Matrix3<f64>) -> Result<Polar3, KernelError> {
    polar(m)
}

/// Polar decomposition of a 2×2 matrix: `m = R S`, R proper rotation, S symmetric.
///
/// # Errors
/// As [`polar3`].
pub fn polar2(m: &Matrix2<f64>) -> Result<Polar2, KernelError> {
    polar(m)
}

/// The power of two nearest below the largest |entry| (1 for the zero matrix).
fn scale_of(max_abs: f64) -> f64 {
    if max_abs == 0.0 {
        1.0
    } else {
        // 2^floor(log2(max_abs)) from the exponent bits; subnormals clamp to 2^-1022.
        let exp = ((max_abs.to_bits() >> 52) & 0x7ff).max(1);
        f64::from_bits(exp << 52)
    }
}

/// Largest `‖RᵀR − I‖` (max-norm) accepted for the returned rotation, in ulps of 1.
const ORTH_ULPS: f64 = 8.0;
/// Largest `‖R S − M‖ / ‖M‖` (max-norms) accepted, in ulps of 1.
const RESIDUAL_ULPS: f64 = 32.0;

/// The determinant of a fixed-size matrix (nalgebra offers it only for known sizes).
fn determinant<const N: usize>(m: &SMatrix<f64, N, N>) -> f64 {
    DMatrix::from_iterator(N, N, m.iter().copied()).determinant()
}

fn polar<const N: usize>(m: &SMatrix<f64, N, N>) -> Result<Polar<N>, KernelError> {
    if m.iter().any(|x| !x.is_finite()) {
        return Err(KernelError::NonFiniteMatrix);
    }
    let max_abs = m.iter().fold(0.0f64, |acc, x| acc.max(x.abs()));
    if max_abs == 0.0 {
        return Ok(Polar {
            rotation: SMatrix::identity(),
            stretch: SMatrix::zeros(),
        });
    }
    // Dividing by a power of two is exact (entries far below 2^-1022 · max may round,
    // an error far below the residual bound), and brings the largest entry to [1, 2).
    let scale = scale_of(max_abs);
    let a = m.map(|x| x / scale);
    // faer's SVD computes its norms with scaling; nalgebra's loses orthogonality when
    // squares of entries underflow (U, V orthogonal only to 0.2 on entries 2^-600).
    let svd = faer::Mat::<f64>::from_fn(N, N, |i, j| a[(i, j)])
        .svd()
        .map_err(|_| KernelError::NoConvergence)?;
    let mut u = SMatrix::<f64, N, N>::from_fn(|i, j| svd.U()[(i, j)]);
    let v = SMatrix::<f64, N, N>::from_fn(|i, j| svd.V()[(i, j)]);
    let sigma = svd.S().column_vector();
    // det(U Vᵀ) is ±1 up to rounding, so its float sign is reliable.
    if determinant(&(u * v.transpose())) < 0.0 {
        let smallest = (0..N).fold(0, |best, i| if sigma[i] < sigma[best] { i } else { best });
        u.column_mut(smallest).neg_mut();
    }
    let mut rotation = u * v.transpose();
    // Newton–Schulz steps R ← R (3I − RᵀR) / 2 polish orthogonality to working precision
    // (quadratic convergence near the group; the determinant's sign is kept).
    let identity = SMatrix::<f64, N, N>::identity();
    let orth_error = |r: &SMatrix<f64, N, N>| (r.transpose() * r - identity).abs().max();
    for _ in 0..4 {
        if orth_error(&rotation) <= ORTH_ULPS * f64::EPSILON / 2.0 {
            break;
        }
        rotation = rotation * (identity * 3.0 - rotation.transpose() * rotation) * 0.5;
    }
    // S is the symmetric part of Rᵀ M (exactly symmetric for the exact R), so that R S
    // reproduces M as closely as the rotation allows.
    let s = rotation.transpose() * a;
    let s = (s + s.transpose()) * 0.5;
    // Never hand out a matrix that is not a rotation, nor one that does not reproduce M.
    let residual = (rotation * s - a).abs().max() / a.abs().max();
    if !(orth_error(&rotation) <= ORTH_ULPS * f64::EPSILON
        && determinant(&rotation) > 0.0
        && residual <= RESIDUAL_ULPS * f64::EPSILON)
    {
        return Err(KernelError::InaccurateRotation);
    }
    let stretch = s * scale;
    if stretch.iter().any(|x| !x.is_finite()) {
        return Err(KernelError::StretchOverflow);
    }
    Ok(Polar { rotation, stretch })
}

/// The rotation by the smallest angle taking direction `a` to direction `b` (any
/// non-zero lengths). For opposite directions it is the half-turn about an axis
/// orthogonal to `a` (the cross product with the coordinate axis on which `a` is
/// smallest). `None` for a zero or non-finite vector.
pub fn rotation_between(a: Point3, b: Point3) -> Option<Matrix3<f64>> {
    let a = Vector3::from(a);
    let b = Vector3::from(b);
    if !a.iter().chain(b.iter()).all(|x| x.is_finite()) {
        return None;
    }
    let an = a.try_normalize(0.0)?;
    let bn = b.try_normalize(0.0)?;
    if let Some(r) = Rotation3::rotation_between(&an, &bn) {
        return Some(r.into_inner());
    }
    // Antiparallel (or numerically so): half-turn about an axis orthogonal to a.
    let k = an.iamin();
    let axis = an.cross(&Vector3::ith(k, 1.0));
    let axis = Unit::try_new(axis, 0.0)?;
    Some(Rotation3::from_axis_angle(&axis, std::f64::consts::PI).into_inner())
}

/// The angle θ ∈ (−π, π] of a 2×2 rotation matrix `[[cos θ, −sin θ], [sin θ, cos θ]]`.
pub fn rotation_angle2(r: &Matrix2<f64>) -> f64 {
    r[(1, 0)].atan2(r[(0, 0)])
}

/// The 2×2 rotation by angle `theta` (counterclockwise).
pub fn rotation2(theta: f64) -> Matrix2<f64> {
    let (s, c) = theta.sin_cos();
    Matrix2::new(c, -s, s, c)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rug::Rational;

    fn exact(x: f64) -> Rational {
        Rational::from_f64(x).expect("finite")
    }

    /// `max |(A B − C)_ij|` in exact arithmetic, `Aᵀ` in place of `A` if `transpose_a`.
    fn exact_residual<const N: usize>(
        a: &SMatrix<f64, N, N>,
        transpose_a: bool,
        b: &SMatrix<f64, N, N>,
        c: &SMatrix<f64, N, N>,
    ) -> f64 {
        let mut worst = Rational::new();
        for i in 0..N {
            for j in 0..N {
                let mut sum = -exact(c[(i, j)]);
                for k in 0..N {
                    let aik = if transpose_a { a[(k, i)] } else { a[(i, k)] };
                    sum += exact(aik) * exact(b[(k, j)]);
                }
                sum.abs_mut();
                if sum > worst {
                    worst = sum;
                }
            }
        }
        worst.to_f64()
    }

    /// Checks against exact arithmetic: ‖RᵀR − I‖ and |det R − 1| within a few ulps,
    /// ‖R S − M‖ within a few ulps of ‖M‖ (max-norms), S symmetric.
    fn check_exactly<const N: usize>(m: &SMatrix<f64, N, N>, p: &Polar<N>) {
        let i = SMatrix::<f64, N, N>::identity();
        let orth = exact_residual(&p.rotation, true, &p.rotation, &i);
        assert!(orth <= 16.0 * f64::EPSILON, "RᵀR − I = {orth:e} for {m:e}");
        let r = |i: usize, j: usize| exact(p.rotation[(i, j)]);
        let det = if N == 2 {
            r(0, 0) * r(1, 1) - r(0, 1) * r(1, 0)
        } else {
            r(0, 0) * (r(1, 1) * r(2, 2) - r(1, 2) * r(2, 1))
                - r(0, 1) * (r(1, 0) * r(2, 2) - r(1, 2) * r(2, 0))
                + r(0, 2) * (r(1, 0) * r(2, 1) - r(1, 1) * r(2, 0))
        };
        let det_error = (det - 1u32).abs().to_f64();
        assert!(
            det_error <= 16.0 * f64::EPSILON,
            "det R − 1 = {det_error:e} for {m:e}"
        );
        // Scaled by an exact power of two so that ‖M‖ near 2^±1000 neither over- nor
        // underflows in the comparison.
        let k = scale_of(m.abs().max());
        let residual = exact_residual(&p.rotation, false, &(p.stretch / k), &(m / k));
        let norm = (m / k).abs().max();
        let rel = if norm == 0.0 { residual } else { residual / norm };
        assert!(rel <= 64.0 * f64::EPSILON, "R S − M = {rel:e} ‖M‖ for {m:e}");
        assert_eq!(p.stretch, p.stretch.transpose(), "S symmetric");
    }

    #[test]
    fn issue_matrix_gets_an_exact_rotation() {
        // Found by the predicates fuzz target: the earlier SVD gave R orthogonal to 4.9e-7.
        let m = Matrix3::new(
            0.0,
            5.152867469964976e-56,
            1.796984110492338e-52,
            1.398043286095289e-76,
            1.398043723637684e-76,
            -1.8347992208833163e106,
            1.398043286095289e-76,
            4.000173253e-315,
            0.0,
        );
        check_exactly(&m, &polar3(&m).unwrap_or_else(|e| panic!("{e}")));
    }

    /// A random entry `±[1, 2) · 2^k`, `k` uniform in `exponents`, or zero (one in six).
    fn wild(rng: &mut impl Rng, exponents: std::ops::RangeInclusive<i32>) -> f64 {
        if rng.random_range(0..6) == 0 {
            return 0.0;
        }
        let mantissa: f64 = rng.random_range(1.0..2.0);
        let sign = if rng.random() { 1.0 } else { -1.0 };
        sign * mantissa * 2f64.powi(rng.random_range(exponents))
    }

    #[test]
    fn entries_over_the_whole_finite_range() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(22);
        for round in 0..3000 {
            // Every third matrix spans only 2^±60 around a random scale: near-singular
            // and graded cases that are not mostly underflow after scaling.
            let exponents = if round % 3 == 0 {
                let base = rng.random_range(-900..=900);
                base - 60..=base + 60
            } else {
                -1000..=1000
            };
            let m3 = Matrix3::from_fn(|_, _| wild(&mut rng, exponents.clone()));
            check_exactly(&m3, &polar3(&m3).unwrap_or_else(|e| panic!("{e}: {m3:e}")));
            let m2 = Matrix2::from_fn(|_, _| wild(&mut rng, exponents.clone()));
            check_exactly(&m2, &polar2(&m2).unwrap_or_else(|e| panic!("{e}: {m2:e}")));
        }
    }

    #[test]
    fn stretch_beyond_the_finite_range_is_an_error() {
        // √2·MAX times a 45° rotation: S = √2·MAX·I is not representable.
        let big = f64::MAX;
        let m = Matrix2::new(big, -big, big, big);
        assert_eq!(polar2(&m), Err(KernelError::StretchOverflow));
    }

    fn dyn_of<const N: usize>(m: &SMatrix<f64, N, N>) -> DMatrix<f64> {
        DMatrix::from_iterator(N, N, m.iter().copied())
    }

    fn check<const N: usize>(m: &SMatrix<f64, N, N>, p: &Polar<N>) {
        let tol = 1e-12 * (1.0 + m.abs().max());
        let i = SMatrix::<f64, N, N>::identity();
        assert!(
            (p.rotation.transpose() * p.rotation - i).abs().max() < 1e-12,
            "R orthonormal"
        );
        assert!(
            (dyn_of(&p.rotation).determinant() - 1.0).abs() < 1e-12,
            "det R = 1"
        );
        assert!((p.rotation * p.stretch - m).abs().max() < tol, "R S = M: {m}");
        assert_eq!(p.stretch, p.stretch.transpose(), "S symmetric");
        let m_det = dyn_of(m).determinant();
        let s_min = dyn_of(&p.stretch).symmetric_eigenvalues().min();
        if m_det > 1e-9 {
            assert!(s_min > 0.0, "S positive definite for det M > 0");
        }
        if m_det < -1e-9 {
            assert!(s_min < 0.0, "S has a negative eigenvalue for det M < 0");
        }
    }

    #[test]
    fn random_matrices() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(7);
        for _ in 0..500 {
            let m3 = Matrix3::from_fn(|_, _| rng.random_range(-3.0..3.0));
            check(&m3, &polar3(&m3).unwrap_or_else(|e| panic!("{e}")));
            let m2 = Matrix2::from_fn(|_, _| rng.random_range(-3.0..3.0));
            check(&m2, &polar2(&m2).unwrap_or_else(|e| panic!("{e}")));
        }
    }

    #[test]
    fn degenerate_matrices() {
        let cases3 = [
            Matrix3::zeros(),
            Matrix3::identity(),
            -Matrix3::identity(),
            Matrix3::from_diagonal(&Vector3::new(1.0, 2.0, -3.0)),
            Matrix3::from_diagonal(&Vector3::new(1.0, 0.0, 0.0)),
            Matrix3::new(1.0, 2.0, 3.0, 2.0, 4.0, 6.0, -1.0, -2.0, -3.0), // rank 1
            Matrix3::new(1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0),    // projection
            Matrix3::new(0.0, 0.0, 1.0, 0.0, 1.0, 0.0, 1.0, 0.0, 0.0),    // reflection
            Matrix3::identity() * 1e300,
            Matrix3::identity() * 1e-300,
            Matrix3::new(1e-300, 0.0, 0.0, 0.0, -1e300, 0.0, 0.0, 0.0, 1.0),
        ];
        for m in &cases3 {
            let p = polar3(m).unwrap_or_else(|e| panic!("{e}"));
            let i = Matrix3::identity();
            assert!((p.rotation.transpose() * p.rotation - i).abs().max() < 1e-12);
            assert!((p.rotation.determinant() - 1.0).abs() < 1e-12);
            assert!((p.rotation * p.stretch - m).abs().max() <= 1e-12 * m.abs().max());
            assert_eq!(p.stretch, p.stretch.transpose());
        }
        let refl = Matrix2::new(1.0, 0.0, 0.0, -1.0);
        check(&refl, &polar2(&refl).unwrap_or_else(|e| panic!("{e}")));
        check(
            &Matrix2::zeros(),
            &polar2(&Matrix2::zeros()).unwrap_or_else(|e| panic!("{e}")),
        );
        let rank1 = Matrix2::new(1.0, 2.0, 2.0, 4.0);
        check(&rank1, &polar2(&rank1).unwrap_or_else(|e| panic!("{e}")));
        // A rotation is its own rotation factor with S = I.
        let r = rotation2(0.7);
        let p = polar2(&r).unwrap_or_else(|e| panic!("{e}"));
        assert!((p.rotation - r).abs().max() < 1e-14);
        assert!((rotation_angle2(&p.rotation) - 0.7).abs() < 1e-14);
    }

    #[test]
    fn non_finite_is_an_error() {
        let mut m = Matrix3::identity();
        m[(1, 2)] = f64::NAN;
        assert_eq!(polar3(&m), Err(KernelError::NonFiniteMatrix));
        let m2 = Matrix2::new(f64::INFINITY, 0.0, 0.0, 1.0);
        assert_eq!(polar2(&m2), Err(KernelError::NonFiniteMatrix));
    }

    #[test]
    fn rotations_between_directions() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(3);
        let mut dirs: Vec<(Point3, Point3)> = (0..200)
            .map(|_| {
                let mut p = || {
                    [
                        rng.random_range(-2.0..2.0),
                        rng.random_range(-2.0..2.0),
                        rng.random_range(-2.0..2.0),
                    ]
                };
                (p(), p())
            })
            .collect();
        dirs.push(([1.0, 0.0, 0.0], [-3.0, 0.0, 0.0]));
        dirs.push(([0.0, 0.0, 2.0], [0.0, 0.0, -1.0]));
        dirs.push(([1.0, 2.0, 3.0], [2.0, 4.0, 6.0]));
        for (a, b) in dirs {
            let r = rotation_between(a, b).unwrap_or_else(|| panic!("{a:?} {b:?}"));
            assert!((r.transpose() * r - Matrix3::identity()).abs().max() < 1e-12);
            assert!((r.determinant() - 1.0).abs() < 1e-12);
            let ra = (r * Vector3::from(a)).normalize();
            assert!(
                (ra - Vector3::from(b).normalize()).norm() < 1e-12,
                "{a:?} → {b:?}"
            );
        }
        assert!(rotation_between([0.0; 3], [1.0, 0.0, 0.0]).is_none());
        assert!(rotation_between([f64::NAN, 0.0, 0.0], [1.0, 0.0, 0.0]).is_none());
    }
}
