//! Rotations as rotation vectors ω (axis · angle), so that a rotation is interpolated by
//! angle, `R(t) = exp(t ω)`, and angles beyond π can be represented.
//!
//! A rotation matrix only determines its angle modulo 2π: the vectors `ω + 2πk·ω̂`, k ∈ ℤ,
//! all give the same matrix. [`nearest_turn`] picks, among them, the one closest to a
//! neighbour's vector, which is how a twist of more than 180° across a shape is followed
//! instead of being undone the short way.

use nalgebra::{Matrix3, Rotation3, UnitQuaternion, Vector3};
use std::f64::consts::PI;

use crate::mesh::{FaceId, Topology};

/// The rotation vector of a proper rotation matrix, with angle in [0, π].
///
/// Goes through the unit quaternion (robust at every angle, unlike the trace formula).
pub fn log(r: &Matrix3<f64>) -> Vector3<f64> {
    let q = UnitQuaternion::from_rotation_matrix(&Rotation3::from_matrix_unchecked(*r));
    let (mut w, mut v) = (q.w, q.imag());
    if w < 0.0 {
        w = -w;
        v = -v;
    }
    let s = v.norm();
    if s == 0.0 {
        return Vector3::zeros();
    }
    // θ = 2 atan2(|v|, w) is accurate near 0 and near π alike.
    v * (2.0 * s.atan2(w) / s)
}

/// The rotation matrix `exp([ω]×)` (Rodrigues), for any angle.
pub fn exp(omega: &Vector3<f64>) -> Matrix3<f64> {
    Rotation3::from_scaled_axis(*omega).into_inner()
}

/// Among the rotation vectors of the same rotation as `omega` (`omega + 2πk·ω̂`), the one
/// nearest to `reference`. The identity (ω = 0) takes its turns about `reference`'s axis.
pub fn nearest_turn(omega: &Vector3<f64>, reference: &Vector3<f64>) -> Vector3<f64> {
    let theta = omega.norm();
    let (axis, theta) = if theta > 0.0 {
        (omega / theta, theta)
    } else {
        let r = reference.norm();
        if r == 0.0 {
            return *omega;
        }
        (reference / r, 0.0)
    };
    // Candidates lie on the line through ω along its axis, spaced 2π: the best k rounds
    // the reference's coordinate on that line.
    let along = reference.dot(&axis);
    let k = ((along - theta) / (2.0 * PI)).round();
    axis * (theta + 2.0 * PI * k)
}

/// Moves each face's rotation vector (`omega` of its item) by whole turns to lie nearest
/// its parent's, in breadth-first order over the dual graph from the least rotated face of
/// each component: a twist beyond 180° across a shape is then followed, not undone.
pub fn make_turns_consistent<T>(
    topology: &Topology,
    faces: &mut [T],
    omega: impl Fn(&mut T) -> &mut Vector3<f64>,
) {
    let norms: Vec<f64> = faces.iter_mut().map(|f| omega(f).norm()).collect();
    let mut order: Vec<usize> = (0..faces.len()).collect();
    order.sort_by(|&a, &b| norms[a].total_cmp(&norms[b]));
    let mut seen = vec![false; faces.len()];
    let mut queue = std::collections::VecDeque::new();
    for seed in order {
        if seen[seed] {
            continue;
        }
        seen[seed] = true;
        queue.push_back(seed);
        while let Some(f) = queue.pop_front() {
            let reference = *omega(&mut faces[f]);
            for h in topology.face_halfedges(FaceId(f as u32)) {
                let g = topology.face(h.twin());
                if g.is_some() && !seen[g.index()] {
                    seen[g.index()] = true;
                    let w = omega(&mut faces[g.index()]);
                    *w = nearest_turn(w, &reference);
                    queue.push_back(g.index());
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_inverts_exp_up_to_pi() {
        for &(theta, axis) in &[
            (0.0, [1.0, 0.0, 0.0]),
            (1e-9, [0.0, 1.0, 0.0]),
            (0.7, [1.0, 2.0, -2.0]),
            (PI - 1e-9, [0.0, 0.0, 1.0]),
            (3.0, [-1.0, 1.0, 1.0]),
        ] {
            let a = Vector3::from(axis).normalize();
            let w = a * theta;
            let back = log(&exp(&w));
            assert!(
                (back - w).norm() < 1e-12 * (1.0 + theta),
                "{theta}: {back} vs {w}"
            );
        }
    }

    #[test]
    fn log_of_a_matrix_matches_the_closed_form_angle() {
        // Rotation by 2π/3 about (1,1,1) permutes the axes: x → y → z → x.
        let r = Matrix3::new(0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0);
        let w = log(&r);
        let expected = Vector3::new(1.0, 1.0, 1.0).normalize() * (2.0 * PI / 3.0);
        assert!((w - expected).norm() < 1e-14, "{w}");
    }

    #[test]
    fn nearest_turn_follows_a_twist_past_half_a_turn() {
        let z = Vector3::z();
        // 190° is represented as 170° about −z; next to 180° about +z it becomes 190° about +z.
        let rep = log(&exp(&(z * (190f64).to_radians())));
        assert!((rep + z * (170f64).to_radians()).norm() < 1e-12, "{rep}");
        let chosen = nearest_turn(&rep, &(z * PI));
        assert!((chosen - z * (190f64).to_radians()).norm() < 1e-12, "{chosen}");
        // Same matrix either way.
        assert!((exp(&chosen) - exp(&rep)).norm() < 1e-12);
        // Next to the identity nothing changes.
        assert_eq!(nearest_turn(&rep, &Vector3::zeros()), rep);
        // The identity next to a full turn about x is a full turn about x.
        let full = nearest_turn(&Vector3::zeros(), &(Vector3::x() * 6.0));
        assert!((full - Vector3::x() * (2.0 * PI)).norm() < 1e-15);
    }
}
