//! The proper rotation that best aligns B's features to A's (Kabsch, least squares).

use nalgebra::{Matrix3, Rotation3, Vector3};

use crate::kernel::{vec, Point3};

/// A 3×3 rotation matrix, row-major.
pub type Rotation = [[f64; 3]; 3];

/// The identity rotation.
pub const IDENTITY: Rotation = [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];

/// The proper rotation R (det +1) minimising Σ |R b̂ᵢ − âᵢ|² over the unit directions
/// (Kabsch: H = Σ b̂ âᵀ = U Σ Vᵀ, R = V diag(1, 1, sign det(V Uᵀ)) Uᵀ). With fewer than two
/// features the minimiser is not unique; nalgebra's SVD picks one (identity for none).
pub fn best_rotation(a: &[Point3], b: &[Point3]) -> Rotation {
    if a.is_empty() || a.len() != b.len() {
        return IDENTITY;
    }
    let mut h = Matrix3::<f64>::zeros();
    for (pa, pb) in a.iter().zip(b) {
        let (va, vb) = (to_v(vec::normalize(*pa)), to_v(vec::normalize(*pb)));
        h += vb * va.transpose();
    }
    let svd = h.svd(true, true);
    let (Some(u), Some(vt)) = (svd.u, svd.v_t) else {
        return IDENTITY;
    };
    let v = vt.transpose();
    let d = (v * u.transpose()).determinant().signum();
    let r = v * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * u.transpose();
    from_m(&r)
}

/// `R` raised to the power `s` (the rotation about the same axis by `s` times the angle).
pub fn fraction(r: &Rotation, s: f64) -> Rotation {
    let m = to_m(r);
    let rot = Rotation3::from_matrix_unchecked(m);
    match rot.axis_angle() {
        Some((axis, angle)) => from_m(Rotation3::from_axis_angle(&axis, angle * s).matrix()),
        None => IDENTITY,
    }
}

/// `R p`.
#[inline]
pub fn apply(r: &Rotation, p: Point3) -> Point3 {
    [vec::dot(r[0], p), vec::dot(r[1], p), vec::dot(r[2], p)]
}

/// Root mean square of the angles between corresponding directions (radians).
pub fn rms_angle(a: &[Point3], b: &[Point3]) -> f64 {
    if a.is_empty() {
        return 0.0;
    }
    let s: f64 = a.iter().zip(b).map(|(p, q)| angle(*p, *q).powi(2)).sum();
    (s / a.len() as f64).sqrt()
}

/// The angle between two directions (radians), robust near 0 and π.
#[inline]
pub fn angle(a: Point3, b: Point3) -> f64 {
    vec::norm(vec::cross(a, b)).atan2(vec::dot(a, b))
}

fn to_v(p: Point3) -> Vector3<f64> {
    Vector3::new(p[0], p[1], p[2])
}

fn to_m(r: &Rotation) -> Matrix3<f64> {
    Matrix3::new(
        r[0][0], r[0][1], r[0][2], r[1][0], r[1][1], r[1][2], r[2][0], r[2][1], r[2][2],
    )
}

fn from_m(m: &Matrix3<f64>) -> Rotation {
    [
        [m[(0, 0)], m[(0, 1)], m[(0, 2)]],
        [m[(1, 0)], m[(1, 1)], m[(1, 2)]],
        [m[(2, 0)], m[(2, 1)], m[(2, 2)]],
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn recovers_a_known_rotation_and_is_proper() {
        let rot = Rotation3::from_axis_angle(&Vector3::y_axis(), 0.7)
            * Rotation3::from_axis_angle(&Vector3::x_axis(), -1.1);
        let r0 = from_m(rot.matrix());
        let b: Vec<Point3> = vec![
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.3, -0.4, 0.8],
            [-0.5, 0.5, -0.2],
        ];
        let a: Vec<Point3> = b.iter().map(|&p| apply(&r0, p)).collect();
        let r = best_rotation(&a, &b);
        for i in 0..3 {
            for j in 0..3 {
                assert!((r[i][j] - r0[i][j]).abs() < 1e-12);
            }
        }
        assert!((to_m(&r).determinant() - 1.0).abs() < 1e-12);
        let rb: Vec<Point3> = b.iter().map(|&p| apply(&r, p)).collect();
        assert!(rms_angle(&a, &rb) < 1e-12);
        // A mirror configuration still gets a proper rotation.
        let m: Vec<Point3> = a.iter().map(|p| [-p[0], p[1], p[2]]).collect();
        assert!((to_m(&best_rotation(&m, &b)).determinant() - 1.0).abs() < 1e-12);
        let half = fraction(&r0, 0.5);
        let twice = to_m(&half) * to_m(&half);
        assert!((twice - to_m(&r0)).norm() < 1e-12);
    }
}
