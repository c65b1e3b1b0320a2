//! The rigidity distortion `‖J − R‖_F` of a 3×3 map J, R the rotation of its polar
//! decomposition ([`crate::kernel::linalg::polar3`]'s convention), from J's singular
//! values alone.
//!
//! With J = U Σ Vᵀ, polar3 takes R = U D Vᵀ where D = I, except that for det J < 0 the
//! entry of the smallest singular value is −1. Then J − R = U (Σ − D) Vᵀ and, the
//! Frobenius norm being invariant under rotations, `‖J − R‖²_F = Σᵢ (σᵢ − dᵢ)²`: no
//! rotation needs to be formed. The singular values come from one-sided (Hestenes) Jacobi
//! on J's columns, which gives every σᵢ to a few ulps of ‖J‖ (a near-rigid map measures
//! near 0, not the √ε that `‖J‖² − 2 tr S + 3` would leave), in a few hundred flops
//! and without allocating: a frame of a 600k-vertex morph has over a million of them.
//! Entries are scaled by a power of two first (exact), so squares neither overflow nor
//! lose the small columns.

use crate::kernel::linalg::Matrix3;
use crate::kernel::vec::{cross, dot};
use crate::kernel::Point3;

/// Jacobi sweeps after which the columns are taken as they are (3×3 converges in about
/// five; the cap only bounds the work on pathological input).
const MAX_SWEEPS: usize = 32;

/// `(2ε)²`: a pair of columns counts as orthogonal when `γ² ≤ (2ε)² α β`.
const ORTHOGONAL: f64 = 4.0 * f64::EPSILON * f64::EPSILON;

/// `‖J − R‖_F` with R the polar rotation of `j` (see the module doc); NaN when `j` has a
/// non-finite entry.
pub fn rigidity_distortion(j: &Matrix3<f64>) -> f64 {
    if j.iter().any(|x| !x.is_finite()) {
        return f64::NAN;
    }
    let max_abs = j.iter().fold(0.0f64, |acc, x| acc.max(x.abs()));
    if max_abs == 0.0 {
        // Σ = 0 and R = I: ‖0 − I‖ = √3.
        return 3f64.sqrt();
    }
    let scale = power_of_two_below(max_abs);
    let mut columns: [Point3; 3] = std::array::from_fn(|c| std::array::from_fn(|r| j[(r, c)] / scale));
    orthogonalize(&mut columns);
    let mut sigma = columns.map(|c| dot(c, c).sqrt() * scale);
    // The columns are orthogonal now, so their triple product is ±σ₁σ₂σ₃ to a few ulps of
    // itself and its sign is that of det J (the rotations applied have det +1).
    if dot(columns[0], cross(columns[1], columns[2])) < 0.0 {
        let smallest = (0..3).fold(0, |best, i| if sigma[i] < sigma[best] { i } else { best });
        sigma[smallest] = -sigma[smallest];
    }
    sigma.iter().map(|s| (s - 1.0) * (s - 1.0)).sum::<f64>().sqrt()
}

/// The power of two at or below `x > 0` (its exponent bits; subnormals clamp to 2^-1022).
fn power_of_two_below(x: f64) -> f64 {
    let exp = ((x.to_bits() >> 52) & 0x7ff).max(1);
    f64::from_bits(exp << 52)
}

/// Rotates pairs of columns until every pair is orthogonal to rounding (one-sided Jacobi:
/// each rotation zeroes the pair's inner product).
fn orthogonalize(columns: &mut [Point3; 3]) {
    for _ in 0..MAX_SWEEPS {
        let mut rotated = false;
        for (p, q) in [(0, 1), (0, 2), (1, 2)] {
            let (a, b) = (columns[p], columns[q]);
            let (alpha, beta, gamma) = (dot(a, a), dot(b, b), dot(a, b));
            // Orthogonal to 2 ulps (|γ| ≤ 2ε √(αβ), squared): at 1 ulp rounding kept about
            // one matrix in 10⁵ rotating until the cap.
            if gamma * gamma <= ORTHOGONAL * alpha * beta {
                continue;
            }
            rotated = true;
            // tan θ of the rotation that diagonalises [[α, γ], [γ, β]] (the smaller root);
            // √(1 + ζ²) without `hypot` (libm's took half of this function's time in a
            // profile of armadillo → horse): ζ² cannot overflow below 10^150, and beyond
            // it √(1 + ζ²) rounds to |ζ|.
            let zeta = (beta - alpha) / (2.0 * gamma);
            let root = if zeta.abs() < 1e150 {
                (1.0 + zeta * zeta).sqrt()
            } else {
                zeta.abs()
            };
            let t = zeta.signum() / (zeta.abs() + root);
            // |t| ≤ 1.
            let c = 1.0 / (1.0 + t * t).sqrt();
            let s = c * t;
            columns[p] = std::array::from_fn(|i| c * a[i] - s * b[i]);
            columns[q] = std::array::from_fn(|i| s * a[i] + c * b[i]);
        }
        if !rotated {
            return;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::linalg::polar3;
    use rand::{Rng, SeedableRng};

    /// What the distortion was before this file: polar3 (faer's SVD, polished), then the
    /// norm of the difference. An independent computation of the same quantity.
    fn by_polar(j: &Matrix3<f64>) -> f64 {
        let pd = polar3(j).expect("decomposable");
        (j - pd.rotation).norm()
    }

    fn rotation(seed: u64) -> Matrix3<f64> {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
        nalgebra::Rotation3::from_euler_angles(
            rng.random_range(-3.0..3.0),
            rng.random_range(-1.5..1.5),
            rng.random_range(-3.0..3.0),
        )
        .into_inner()
    }

    #[test]
    fn closed_forms() {
        // A rotation: 0. A rotation times diag(2, 3, 0.5): √(1 + 4 + 0.25). A reflection
        // (a rotation times diag(1, 1, −1)): the nearest proper rotation turns one σ = 1
        // into −1, so 2. Zero: √3.
        for seed in 0..20 {
            let r = rotation(seed);
            assert!(rigidity_distortion(&r) < 1e-15);
            let s = r * Matrix3::from_diagonal(&nalgebra::Vector3::new(2.0, 3.0, 0.5));
            assert!((rigidity_distortion(&s) - 5.25f64.sqrt()).abs() < 1e-14);
            let m = r * Matrix3::from_diagonal(&nalgebra::Vector3::new(1.0, 1.0, -1.0));
            assert!((rigidity_distortion(&m) - 2.0).abs() < 1e-15);
            // det < 0 with distinct σ: diag(3, 2, −0.25): (3−1)² + (2−1)² + (0.25+1)².
            let n = r * Matrix3::from_diagonal(&nalgebra::Vector3::new(3.0, 2.0, -0.25));
            let expected = (4.0f64 + 1.0 + 1.25 * 1.25).sqrt();
            assert!((rigidity_distortion(&n) - expected).abs() < 1e-14);
        }
        assert_eq!(rigidity_distortion(&Matrix3::zeros()), 3f64.sqrt());
        let mut nan = Matrix3::identity();
        nan[(1, 2)] = f64::NAN;
        assert!(rigidity_distortion(&nan).is_nan());
    }

    #[test]
    fn agrees_with_the_polar_decomposition() {
        let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(17);
        for k in 0..20_000 {
            // Random entries over many magnitudes, some near-singular and some near-rigid.
            let mut j = Matrix3::from_fn(|_, _| rng.random_range(-1.0..1.0));
            match k % 4 {
                0 => j *= 2f64.powi(rng.random_range(-40..40)),
                // Nearly singular, with a determinant far above its rounding.
                1 => {
                    let r = nalgebra::Vector3::from_fn(|_, _| rng.random_range(-1.0..1.0));
                    j.set_column(2, &(j.column(0) * 0.5 + j.column(1) * 0.25 + r * 1e-9));
                }
                2 => j = rotation(k) + j * 1e-7,
                _ => {}
            }
            let (ours, theirs) = (rigidity_distortion(&j), by_polar(&j));
            let norm = j.norm().max(1.0);
            assert!(
                (ours - theirs).abs() <= 64.0 * f64::EPSILON * norm,
                "{j:?}: {ours} against {theirs}"
            );
        }
    }
}
