//! Exact evaluation with `rug` (GMP rationals): the reference for tests and the last
//! fallback of the filtered predicates.
//!
//! Every finite `f64` is a dyadic rational, so [`rational`] converts it without rounding
//! and the determinants below are evaluated with no error at all. This is slow (it
//! allocates), which is why it only runs when a float filter cannot decide *and*
//! `robust`'s adaptive arithmetic does not apply: predicates of a kind `robust` has no
//! routine for (dot products, 2×2 minors of cross products), or inputs so large or so
//! small that Shewchuk's expansions could overflow or underflow (see
//! `kernel::robust_safe_2`).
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

use super::crossing::{Crossing, Part};
use super::error::KernelError;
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

/// 2D cross product `u × v`, exactly.
fn cross2(u: &[Rational; 2], v: &[Rational; 2]) -> Rational {
    det2(&u[0], &v[1], &u[1], &v[0])
}

fn sub2(a: &[Rational; 2], b: &[Rational; 2]) -> [Rational; 2] {
    [Rational::from(&a[0] - &b[0]), Rational::from(&a[1] - &b[1])]
}

fn dot2(u: &[Rational; 2], v: &[Rational; 2]) -> Rational {
    Rational::from(&u[0] * &v[0]) + Rational::from(&u[1] * &v[1])
}

/// The part of segment `p q` at parameter `t` (0 → start, 1 → end).
fn part_at(t: &Rational) -> Part {
    if t.cmp0() == Ordering::Equal {
        Part::Start
    } else if *t == 1 {
        Part::End
    } else {
        Part::Interior
    }
}

/// Where the point `x` lies on the closed segment `p q` (a point if `p = q`).
fn on_segment(x: &[Rational; 2], p: &[Rational; 2], q: &[Rational; 2]) -> Option<Part> {
    if x == p {
        return Some(Part::Start);
    }
    if x == q {
        return Some(Part::End);
    }
    if p == q {
        return None;
    }
    let r = sub2(q, p);
    let w = sub2(x, p);
    if cross2(&r, &w).cmp0() != Ordering::Equal {
        return None;
    }
    let t = dot2(&w, &r);
    (t.cmp0() == Ordering::Greater && t < dot2(&r, &r)).then_some(Part::Interior)
}

/// Brute-force reference for [`plane::segment_crossing`](super::plane::segment_crossing),
/// by construction in exact rationals: for non-parallel segments the intersection
/// parameters `t = ((c − a) × s) / (r × s)`, `u = ((c − a) × r) / (r × s)` (r = b − a,
/// s = d − c) are computed and checked to lie in [0, 1]. Parallel, collinear and
/// zero-length segments use the endpoint set: the endpoints of each segment lying on
/// the other, up to equality; none → disjoint, one point → touch, two → overlap (the
/// piece between two common points is common, by convexity). Non-finite input gives
/// `Disjoint`.
pub fn segment_crossing(a: Point2, b: Point2, c: Point2, d: Point2) -> Crossing {
    let (Some(a), Some(b), Some(c), Some(d)) = (rational2(a), rational2(b), rational2(c), rational2(d))
    else {
        return Crossing::Disjoint;
    };
    let r = sub2(&b, &a);
    let s = sub2(&d, &c);
    let denom = cross2(&r, &s);
    if a != b && c != d && denom.cmp0() != Ordering::Equal {
        let w = sub2(&c, &a);
        let t = cross2(&w, &s) / &denom;
        let u = cross2(&w, &r) / &denom;
        let in_unit = |x: &Rational| x.cmp0() != Ordering::Less && *x <= 1;
        if in_unit(&t) && in_unit(&u) {
            return Crossing::at(part_at(&t), part_at(&u));
        }
        return Crossing::Disjoint;
    }
    let mut common: Vec<&[Rational; 2]> = Vec::new();
    for x in [&a, &b] {
        if on_segment(x, &c, &d).is_some() {
            common.push(x);
        }
    }
    for x in [&c, &d] {
        if on_segment(x, &a, &b).is_some() {
            common.push(x);
        }
    }
    common.dedup_by(|x, y| x == y);
    let distinct = common.iter().skip(1).any(|x| *x != common[0]);
    match common.first() {
        None => Crossing::Disjoint,
        Some(_) if distinct => Crossing::Overlap,
        Some(x) => match (on_segment(x, &a, &b), on_segment(x, &c, &d)) {
            (Some(p), Some(q)) => Crossing::at(p, q),
            _ => Crossing::Disjoint,
        },
    }
}

fn is_zero3(v: &[Rational; 3]) -> bool {
    v.iter().all(|x| x.cmp0() == Ordering::Equal)
}

fn neg3(v: &[Rational; 3]) -> [Rational; 3] {
    [
        Rational::from(-&v[0]),
        Rational::from(-&v[1]),
        Rational::from(-&v[2]),
    ]
}

/// Exact equality of directions: parallel and pointing the same way.
fn same_dir(p: &[Rational; 3], q: &[Rational; 3]) -> bool {
    is_zero3(&cross(p, q)) && dot(p, q).cmp0() == Ordering::Greater
}

/// Where the direction `x` lies on the closed minor arc `p q` (a point if `p`, `q` are
/// the same direction): `x` must be a non-negative combination α p + β q of the
/// endpoints, with α ∝ (x × q)·n and β ∝ (p × x)·n for n = p × q.
fn on_arc(x: &[Rational; 3], p: &[Rational; 3], q: &[Rational; 3]) -> Option<Part> {
    let n = cross(p, q);
    if is_zero3(&n) {
        return same_dir(x, p).then_some(Part::Start);
    }
    if dot(&n, x).cmp0() != Ordering::Equal || is_zero3(x) {
        return None;
    }
    let alpha = dot(&cross(x, q), &n).cmp0();
    let beta = dot(&cross(p, x), &n).cmp0();
    match (alpha, beta) {
        (Ordering::Less, _) | (_, Ordering::Less) => None,
        (_, Ordering::Equal) => Some(Part::Start),
        (Ordering::Equal, _) => Some(Part::End),
        _ => Some(Part::Interior),
    }
}

/// Brute-force reference for [`sphere::arc_crossing`](super::sphere::arc_crossing), by
/// construction in exact rationals: the two planes `n₁ = a × b`, `n₂ = c × d` meet in
/// the line through ±L, L = n₁ × n₂; the arcs cross where one of ±L lies on both arcs
/// (as a non-negative combination of each arc's endpoints). Co-circular and zero-length
/// arcs use the endpoint set, as in [`segment_crossing`]. Same errors as the filtered
/// function; non-finite input gives `Disjoint`.
///
/// # Errors
/// [`KernelError::AntipodalArc`] (checked for `a b` first), [`KernelError::ZeroDirection`].
pub fn arc_crossing(a: Point3, b: Point3, c: Point3, d: Point3) -> Result<Crossing, KernelError> {
    let (Some(a), Some(b), Some(c), Some(d)) = (rational3(a), rational3(b), rational3(c), rational3(d))
    else {
        return Ok(Crossing::Disjoint);
    };
    for (arc, (p, q)) in [(&a, &b), (&c, &d)].into_iter().enumerate() {
        if is_zero3(p) || is_zero3(q) {
            return Err(KernelError::ZeroDirection);
        }
        if is_zero3(&cross(p, q)) && dot(p, q).cmp0() == Ordering::Less {
            return Err(KernelError::AntipodalArc { arc });
        }
    }
    let line = cross(&cross(&a, &b), &cross(&c, &d));
    if !is_zero3(&line) {
        for x in [line.clone(), neg3(&line)] {
            if let (Some(p), Some(q)) = (on_arc(&x, &a, &b), on_arc(&x, &c, &d)) {
                return Ok(Crossing::at(p, q));
            }
        }
        // A zero-length arc has a × b = 0, so `line` is zero: not reached for points.
        return Ok(Crossing::Disjoint);
    }
    let mut common: Vec<&[Rational; 3]> = Vec::new();
    for x in [&a, &b] {
        if on_arc(x, &c, &d).is_some() {
            common.push(x);
        }
    }
    for x in [&c, &d] {
        if on_arc(x, &a, &b).is_some() {
            common.push(x);
        }
    }
    let Some(first) = common.first() else {
        return Ok(Crossing::Disjoint);
    };
    if common.iter().any(|x| !same_dir(x, first)) {
        return Ok(Crossing::Overlap);
    }
    Ok(match (on_arc(first, &a, &b), on_arc(first, &c, &d)) {
        (Some(p), Some(q)) => Crossing::at(p, q),
        _ => Crossing::Disjoint,
    })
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
