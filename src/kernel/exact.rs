//! Exact evaluation with `rug` (GMP rationals): the reference for tests and the last
//! fallback of the filtered predicates.
//!
//! Every finite `f64` is a dyadic rational, so [`rational`] converts it without rounding
//! and the determinants below are evaluated with no error at all. This is slow (it
//! allocates), which is why it only runs when a float filter cannot decide *and*
//! `robust`'s adaptive arithmetic does not apply: predicates of a kind `robust` has no
//! routine for (dot products, 2×2 minors of cross products), or inputs so large or so
//! small that Shewchuk's expansions could overflow or underflow (see
//! [`robust_safe_2`](super::robust_safe_2)).
//!
//! Sign conventions are the ones of the filtered predicates: [`orient2d`] as
//! [`plane::orient2d`](super::plane::orient2d), [`orient3d`] as
//! [`space::orient3d`](super::space::orient3d), [`sphere_orient`] as
//! [`sphere::orient`](super::sphere::orient).
//!
//! Non-finite coordinates have no rational value; every function here then returns
//! [`Sign::Zero`] (as [`Sign::of`] does for NaN) instead of panicking. Callers validate
//! input at the boundary ([`sphere::check_direction`](super::sphere::check_direction),
//! mesh validation), so this never decides anything real.

use std::cmp::Ordering;

use rug::Rational;

use super::{Point2, Point3, Sign};

/// The exact value of `x`; `None` for NaN and ±∞.
pub fn rational(x: f64) -> Option<Rational> {
    Rational::from_f64(x)
}

/// Exact values of all coordinates of `p`.
pub fn rational3(p: Point3) -> Option<[Rational; 3]> {
    Some([rational(p[0])?, rational(p[1])?, rational(p[2])?])
}

/// Exact values of both coordinates of `p`.
pub fn rational2(p: Point2) -> Option<[Rational; 2]> {
    Some([rational(p[0])?, rational(p[1])?])
}

/// The sign of an exact value.
pub fn sign_of(x: &Rational) -> Sign {
    match x.cmp0() {
        Ordering::Less => Sign::Negative,
        Ordering::Equal => Sign::Zero,
        Ordering::Greater => Sign::Positive,
    }
}

/// `x·y − z·w`, exactly.
pub fn det2(x: &Rational, y: &Rational, z: &Rational, w: &Rational) -> Rational {
    Rational::from(x * y) - Rational::from(z * w)
}

/// `a × b`, exactly.
pub fn cross(a: &[Rational; 3], b: &[Rational; 3]) -> [Rational; 3] {
    [
        det2(&a[1], &b[2], &a[2], &b[1]),
        det2(&a[2], &b[0], &a[0], &b[2]),
        det2(&a[0], &b[1], &a[1], &b[0]),
    ]
}

/// `a · b`, exactly.
pub fn dot(a: &[Rational; 3], b: &[Rational; 3]) -> Rational {
    Rational::from(&a[0] * &b[0]) + Rational::from(&a[1] * &b[1]) + Rational::from(&a[2] * &b[2])
}

/// `a − b`, exactly.
pub fn sub(a: &[Rational; 3], b: &[Rational; 3]) -> [Rational; 3] {
    [
        Rational::from(&a[0] - &b[0]),
        Rational::from(&a[1] - &b[1]),
        Rational::from(&a[2] - &b[2]),
    ]
}

/// Exact sign of the planar orientation of `a b c` (positive: counterclockwise).
pub fn orient2d(a: Point2, b: Point2, c: Point2) -> Sign {
    let (Some(a), Some(b), Some(c)) = (rational2(a), rational2(b), rational2(c)) else {
        return Sign::Zero;
    };
    let ux = Rational::from(&b[0] - &a[0]);
    let uy = Rational::from(&b[1] - &a[1]);
    let vx = Rational::from(&c[0] - &a[0]);
    let vy = Rational::from(&c[1] - &a[1]);
    sign_of(&det2(&ux, &vy, &uy, &vx))
}

/// Exact sign of det[b − a, c − a, d − a].
pub fn orient3d(a: Point3, b: Point3, c: Point3, d: Point3) -> Sign {
    let (Some(a), Some(b), Some(c), Some(d)) = (rational3(a), rational3(b), rational3(c), rational3(d))
    else {
        return Sign::Zero;
    };
    let (u, v, w) = (sub(&b, &a), sub(&c, &a), sub(&d, &a));
    sign_of(&dot(&u, &cross(&v, &w)))
}

/// Exact sign of det(a, b, c) = a · (b × c).
pub fn sphere_orient(a: Point3, b: Point3, c: Point3) -> Sign {
    let (Some(a), Some(b), Some(c)) = (rational3(a), rational3(b), rational3(c)) else {
        return Sign::Zero;
    };
    sign_of(&dot(&a, &cross(&b, &c)))
}

/// Exact sign of a · b.
pub fn dot_sign(a: Point3, b: Point3) -> Sign {
    let (Some(a), Some(b)) = (rational3(a), rational3(b)) else {
        return Sign::Zero;
    };
    sign_of(&dot(&a, &b))
}

/// Exact sign of `x1·y2 − y1·x2` (a 2×2 determinant of input values; a component of a
/// cross product).
pub fn minor_sign(x1: f64, y1: f64, x2: f64, y2: f64) -> Sign {
    let (Some(x1), Some(y1), Some(x2), Some(y2)) = (rational(x1), rational(y1), rational(x2), rational(y2))
    else {
        return Sign::Zero;
    };
    sign_of(&det2(&x1, &y2, &y1, &x2))
}

/// Exact signs of the three components of `a × b`.
pub fn cross_signs(a: Point3, b: Point3) -> [Sign; 3] {
    [
        minor_sign(a[1], a[2], b[1], b[2]),
        minor_sign(a[2], a[0], b[2], b[0]),
        minor_sign(a[0], a[1], b[0], b[1]),
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn conversion_is_exact() {
        let tiny = f64::from_bits(1); // 2^-1074
        let r = rational(tiny).map(|r| r * Rational::from(rug::Integer::from(1) << 1074u32));
        assert_eq!(r, Some(Rational::from(1)));
        assert_eq!(rational(f64::NAN), None);
        assert_eq!(rational(f64::INFINITY), None);
        let x = 0.1f64;
        let back = rational(x).map(|r| r.to_f64());
        assert_eq!(back, Some(x));
    }

    #[test]
    fn reference_signs() {
        assert_eq!(orient2d([0.0, 0.0], [1.0, 0.0], [0.0, 1.0]), Sign::Positive);
        assert_eq!(orient2d([0.0, 0.0], [1.0, 1.0], [3.0, 3.0]), Sign::Zero);
        let o = [0.0; 3];
        let (x, y, z) = ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
        assert_eq!(orient3d(o, x, y, z), Sign::Positive);
        assert_eq!(sphere_orient(x, y, z), Sign::Positive);
        assert_eq!(sphere_orient(y, x, z), Sign::Negative);
        assert_eq!(dot_sign(x, y), Sign::Zero);
        assert_eq!(dot_sign(x, [-1e-300, 1.0, 0.0]), Sign::Negative);
        assert_eq!(cross_signs(x, y), [Sign::Zero, Sign::Zero, Sign::Positive]);
        // Beyond f64: products of 1e-200 underflow in floating point, not here.
        assert_eq!(
            sphere_orient(x, [0.0, 1e-200, 0.0], [0.0, 0.0, 1e-200]),
            Sign::Positive
        );
        assert_eq!(orient2d([f64::NAN, 0.0], [1.0, 0.0], [0.0, 1.0]), Sign::Zero);
    }
}
