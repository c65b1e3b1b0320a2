//! Exact predicates on the sphere. Points are directions: any non-zero vector, never
//! normalised (normalising would round, and the predicates must see input coordinates).

use super::space::{coord, O3D_ERRBOUND_A};
use super::{stats, Point3, Sign};

/// Sign of det(a, b, c) = a · (b × c): `Positive` when `c` lies to the left of the
/// great circle from `a` to `b` (seen from outside the sphere), i.e. the spherical
/// triangle `a b c` is counterclockwise. Exact for all finite inputs.
#[inline]
pub fn orient(a: Point3, b: Point3, c: Point3) -> Sign {
    stats::count_call();
    let b1c2 = b[1] * c[2];
    let b2c1 = b[2] * c[1];
    let b2c0 = b[2] * c[0];
    let b0c2 = b[0] * c[2];
    let b0c1 = b[0] * c[1];
    let b1c0 = b[1] * c[0];
    let det = a[0] * (b1c2 - b2c1) + a[1] * (b2c0 - b0c2) + a[2] * (b0c1 - b1c0);
    let permanent = (b1c2.abs() + b2c1.abs()) * a[0].abs()
        + (b2c0.abs() + b0c2.abs()) * a[1].abs()
        + (b0c1.abs() + b1c0.abs()) * a[2].abs();
    let bound = O3D_ERRBOUND_A * permanent;
    if det > bound {
        return Sign::Positive;
    }
    if -det > bound {
        return Sign::Negative;
    }
    stats::count_exact();
    // robust::orient3d(a, b, c, 0) = det[a, b, c].
    Sign::of(robust::orient3d(coord(a), coord(b), coord(c), coord([0.0; 3])))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn octant_triangle_is_counterclockwise() {
        let (x, y, z) = ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
        assert_eq!(orient(x, y, z), Sign::Positive);
        assert_eq!(orient(y, x, z), Sign::Negative);
        assert_eq!(orient(x, [2.0, 0.0, 0.0], z), Sign::Zero);
        // Unnormalised, nearly coplanar with the origin.
        let c = [1.0, 1.0, f64::from_bits(1)];
        assert_eq!(orient(x, y, c), Sign::Positive);
    }
}
