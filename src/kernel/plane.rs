//! Exact planar predicates.

use super::{stats, Point2, Sign, EPSILON};

/// Shewchuk's `ccwerrboundA`: a forward error bound for the float orient2d.
const CCW_ERRBOUND_A: f64 = (3.0 + 16.0 * EPSILON) * EPSILON;

/// Orientation of the triangle `a b c`: `Positive` if counterclockwise, `Zero` if the
/// three points are collinear. Exact for all finite inputs.
#[inline]
pub fn orient2d(a: Point2, b: Point2, c: Point2) -> Sign {
    stats::count_call();
    let detleft = (a[0] - c[0]) * (b[1] - c[1]);
    let detright = (a[1] - c[1]) * (b[0] - c[0]);
    let det = detleft - detright;
    let detsum = detleft.abs() + detright.abs();
    let bound = CCW_ERRBOUND_A * detsum;
    if det > bound {
        return Sign::Positive;
    }
    if -det > bound {
        return Sign::Negative;
    }
    stats::count_exact();
    Sign::of(robust::orient2d(
        robust::Coord { x: a[0], y: a[1] },
        robust::Coord { x: b[0], y: b[1] },
        robust::Coord { x: c[0], y: c[1] },
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn orientation_of_unit_triangle() {
        assert_eq!(orient2d([0.0, 0.0], [1.0, 0.0], [0.0, 1.0]), Sign::Positive);
        assert_eq!(orient2d([0.0, 0.0], [0.0, 1.0], [1.0, 0.0]), Sign::Negative);
        assert_eq!(orient2d([0.0, 0.0], [1.0, 1.0], [2.0, 2.0]), Sign::Zero);
    }

    #[test]
    fn near_collinear_is_decided_exactly() {
        // c is one ulp off the line through a and b.
        let a = [0.5, 0.5];
        let b = [12.0, 12.0];
        let c = [24.0, f64::from_bits(24.0f64.to_bits() + 1)];
        assert_eq!(orient2d(a, b, c), Sign::Positive);
        assert_eq!(orient2d(a, b, [24.0, 24.0]), Sign::Zero);
    }
}
