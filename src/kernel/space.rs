//! Exact predicates in space.
//!
//! [`orient3d`] is degree 3 in the input coordinates: Shewchuk's filter (plus the
//! underflow guard, see the [kernel docs](super)), then `robust`'s adaptive orient3d, or
//! rug outside `robust`'s safe exponent range.

use super::{exact, robust_safe_3, stats, Point3, Sign, EPSILON, UNDERFLOW_GUARD};

/// Shewchuk's `o3derrboundA`.
pub(crate) const O3D_ERRBOUND_A: f64 = (7.0 + 56.0 * EPSILON) * EPSILON;

/// Sign of det[b − a, c − a, d − a]: `Positive` when `d` lies on the side of the plane
/// through `a b c` that the right-hand normal (b − a) × (c − a) points to.
#[inline]
pub fn orient3d(a: Point3, b: Point3, c: Point3, d: Point3) -> Sign {
    stats::count_call();
    // Shewchuk's formulation is det[a − d, b − d, c − d], which is −det[b − a, c − a, d − a].
    let adx = a[0] - d[0];
    let bdx = b[0] - d[0];
    let cdx = c[0] - d[0];
    let ady = a[1] - d[1];
    let bdy = b[1] - d[1];
    let cdy = c[1] - d[1];
    let adz = a[2] - d[2];
    let bdz = b[2] - d[2];
    let cdz = c[2] - d[2];
    let bdxcdy = bdx * cdy;
    let cdxbdy = cdx * bdy;
    let cdxady = cdx * ady;
    let adxcdy = adx * cdy;
    let adxbdy = adx * bdy;
    let bdxady = bdx * ady;
    let det = adz * (bdxcdy - cdxbdy) + bdz * (cdxady - adxcdy) + cdz * (adxbdy - bdxady);
    let permanent = (bdxcdy.abs() + cdxbdy.abs()) * adz.abs()
        + (cdxady.abs() + adxcdy.abs()) * bdz.abs()
        + (adxbdy.abs() + bdxady.abs()) * cdz.abs();
    let guard = UNDERFLOW_GUARD * (1.0 + adz.abs() + bdz.abs() + cdz.abs());
    let bound = O3D_ERRBOUND_A * permanent + guard;
    if det > bound {
        return Sign::Negative;
    }
    if -det > bound {
        return Sign::Positive;
    }
    orient3d_exact(a, b, c, d)
}

#[cold]
#[inline(never)]
fn orient3d_exact(a: Point3, b: Point3, c: Point3, d: Point3) -> Sign {
    stats::count_exact();
    let all = [
        a[0], a[1], a[2], b[0], b[1], b[2], c[0], c[1], c[2], d[0], d[1], d[2],
    ];
    if robust_safe_3(&all) {
        let r = robust::orient3d(coord(a), coord(b), coord(c), coord(d));
        Sign::of(r).reversed()
    } else {
        exact::orient3d(a, b, c, d)
    }
}

#[inline]
pub(crate) fn coord(p: Point3) -> robust::Coord3D<f64> {
    robust::Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn right_hand_rule() {
        let o = [0.0, 0.0, 0.0];
        assert_eq!(
            orient3d(o, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]),
            Sign::Positive
        );
        assert_eq!(
            orient3d(o, [0.0, 1.0, 0.0], [1.0, 0.0, 0.0], [0.0, 0.0, 1.0]),
            Sign::Negative
        );
        assert_eq!(
            orient3d(o, [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [3.0, 5.0, 0.0]),
            Sign::Zero
        );
    }
}
