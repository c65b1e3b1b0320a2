//! Norms and constructions that stay finite and accurate over the whole `f64` range:
//! vectors are scaled by a power of two (exact) before anything is squared.

use crate::kernel::vec::{add, dot, scale, sub};
use crate::kernel::Point3;

/// The power of two 2^e with 2^e ≤ m < 2^(e+1), e clamped to [−1000, 1000] (1 for
/// m = 0), so both it and its reciprocal are normal numbers.
pub(crate) fn pow2_below(m: f64) -> f64 {
    if m.is_nan() || m <= 0.0 {
        return 1.0;
    }
    let e = (((m.to_bits() >> 52) & 0x7ff) as i64 - 1023).clamp(-1000, 1000);
    f64::from_bits(((e + 1023) as u64) << 52)
}

fn max_abs(v: Point3) -> f64 {
    v[0].abs().max(v[1].abs()).max(v[2].abs())
}

/// |v| without overflow or underflow of the squares.
pub(crate) fn norm(v: Point3) -> f64 {
    let m = max_abs(v);
    if m == 0.0 {
        return 0.0;
    }
    let k = pow2_below(m);
    let u = scale(v, 1.0 / k);
    dot(u, u).sqrt() * k
}

/// The point of segment a b nearest to p, in coordinates relative to a (all inputs
/// already scaled to unit size).
fn on_segment(ab: Point3, ap: Point3) -> Point3 {
    let len2 = dot(ab, ab);
    if len2 == 0.0 {
        return [0.0; 3];
    }
    let t = (dot(ap, ab) / len2).clamp(0.0, 1.0);
    scale(ab, t)
}

/// The point of the closed triangle a b c nearest to p, by the Voronoi regions of its
/// corners and edges (Ericson, *Real-Time Collision Detection* §5.1.5). The three
/// difference vectors are scaled by one power of two to unit size first, so nothing
/// overflows; a zero-area triangle falls back to its nearest edge.
pub(crate) fn closest_on_triangle(p: Point3, [a, b, c]: [Point3; 3]) -> Point3 {
    let (ab, ac, ap) = (sub(b, a), sub(c, a), sub(p, a));
    let m = max_abs(ab).max(max_abs(ac)).max(max_abs(ap));
    if m == 0.0 {
        return a;
    }
    let k = pow2_below(m);
    let (ab, ac, ap) = (scale(ab, 1.0 / k), scale(ac, 1.0 / k), scale(ap, 1.0 / k));
    match local_closest(ab, ac, ap) {
        Near::Corner(i) => [a, b, c][i],
        Near::Local(q) => add(a, scale(q, k)),
    }
}

/// A corner is returned as itself (so a vertex is at distance exactly 0 from its own
/// faces), any other point relative to corner a.
enum Near {
    Corner(usize),
    Local(Point3),
}

fn local_closest(ab: Point3, ac: Point3, ap: Point3) -> Near {
    let d1 = dot(ab, ap);
    let d2 = dot(ac, ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return Near::Corner(0);
    }
    let bp = sub(ap, ab);
    let d3 = dot(ab, bp);
    let d4 = dot(ac, bp);
    if d3 >= 0.0 && d4 <= d3 {
        return Near::Corner(1);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        return Near::Local(scale(ab, d1 / (d1 - d3)));
    }
    let cp = sub(ap, ac);
    let d5 = dot(ab, cp);
    let d6 = dot(ac, cp);
    if d6 >= 0.0 && d5 <= d6 {
        return Near::Corner(2);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        return Near::Local(scale(ac, d2 / (d2 - d6)));
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && d4 - d3 >= 0.0 && d5 - d6 >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        return Near::Local(add(ab, scale(sub(ac, ab), w)));
    }
    let sum = va + vb + vc;
    if sum > 0.0 {
        let (v, w) = (vb / sum, vc / sum);
        return Near::Local(add(scale(ab, v), scale(ac, w)));
    }
    // Zero area (up to rounding): the nearest of the three edges.
    let bc = sub(ac, ab);
    let candidates = [
        on_segment(ab, ap),
        on_segment(ac, ap),
        add(ab, on_segment(bc, bp)),
    ];
    let mut best = candidates[0];
    for q in candidates {
        if dot(sub(ap, q), sub(ap, q)) < dot(sub(ap, best), sub(ap, best)) {
            best = q;
        }
    }
    Near::Local(best)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn norm_survives_the_extremes() {
        assert_eq!(norm([3.0e300, 4.0e300, 0.0]), 5.0e300);
        assert_eq!(norm([3.0e-310, 4.0e-310, 0.0]) / 5.0e-310, 1.0);
        assert_eq!(norm([0.0; 3]), 0.0);
    }

    #[test]
    fn pow2_below_brackets() {
        for m in [1.0, 1.5, 3.0, 1e-300, 7e200] {
            let k = pow2_below(m);
            assert!(k <= m && m < 2.0 * k, "{m} {k}");
        }
        // Clamped so that the reciprocal stays normal.
        assert_eq!(pow2_below(f64::MAX), 2f64.powi(1000));
        assert_eq!(pow2_below(f64::MIN_POSITIVE / 4.0), 2f64.powi(-1000));
    }

    #[test]
    fn closest_point_regions() {
        let t = [[0.0, 0.0, 0.0], [2.0, 0.0, 0.0], [0.0, 2.0, 0.0]];
        // Above the interior: the foot of the perpendicular.
        assert_eq!(closest_on_triangle([0.5, 0.5, 3.0], t), [0.5, 0.5, 0.0]);
        // Beyond a corner.
        assert_eq!(closest_on_triangle([-1.0, -1.0, 1.0], t), [0.0, 0.0, 0.0]);
        // Beyond the hypotenuse: its midpoint.
        assert_eq!(closest_on_triangle([2.0, 2.0, 0.0], t), [1.0, 1.0, 0.0]);
        // A degenerate (collinear) triangle is its longest edge.
        let flat = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [2.0, 0.0, 0.0]];
        assert_eq!(closest_on_triangle([1.5, 1.0, 0.0], flat), [1.5, 0.0, 0.0]);
        // Huge coordinates do not overflow.
        let big = t.map(|p| scale(p, 1e300));
        assert_eq!(
            closest_on_triangle([0.5e300, 0.5e300, 3e300], big),
            [0.5e300, 0.5e300, 0.0]
        );
    }
}
