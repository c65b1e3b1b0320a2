//! Exact planar predicates: orientation and segment crossing classification.
//!
//! [`orient2d`] is degree 2 in the input coordinates; its filter is Shewchuk's, its exact
//! path `robust`'s adaptive orient2d (or rug outside `robust`'s safe exponent range, see
//! the [kernel docs](super)). [`segment_crossing`] is a decision tree over `orient2d` and
//! exact coordinate comparisons.

use std::cmp::Ordering;

use super::crossing::{Crossing, Part};
use super::{exact, robust_safe_2, stats, Point2, Sign, EPSILON, UNDERFLOW_GUARD};

/// Shewchuk's `ccwerrboundA`: a forward error bound for the float orient2d.
pub(crate) const CCW_ERRBOUND_A: f64 = (3.0 + 16.0 * EPSILON) * EPSILON;

/// Orientation of the triangle `a b c`: `Positive` if counterclockwise, `Zero` if the
/// three points are collinear. Exact for all finite inputs.
#[inline]
pub fn orient2d(a: Point2, b: Point2, c: Point2) -> Sign {
    stats::count_call();
    let detleft = (a[0] - c[0]) * (b[1] - c[1]);
    let detright = (a[1] - c[1]) * (b[0] - c[0]);
    let det = detleft - detright;
    let detsum = detleft.abs() + detright.abs();
    let bound = CCW_ERRBOUND_A * detsum + UNDERFLOW_GUARD;
    if det > bound {
        return Sign::Positive;
    }
    if -det > bound {
        return Sign::Negative;
    }
    // A coordinate difference that is exactly zero in each product (two equal points, or
    // three on one axis-parallel line: the frame corners of a planar overlay give these)
    // makes both products, and so the determinant, exactly 0 without the exact stage.
    if (a[0] == c[0] || b[1] == c[1]) && (a[1] == c[1] || b[0] == c[0]) {
        return Sign::Zero;
    }
    orient2d_exact(a, b, c)
}

#[cold]
#[inline(never)]
fn orient2d_exact(a: Point2, b: Point2, c: Point2) -> Sign {
    stats::count_exact();
    if robust_safe_2(&[a[0], a[1], b[0], b[1], c[0], c[1]]) {
        Sign::of(robust::orient2d(
            robust::Coord { x: a[0], y: a[1] },
            robust::Coord { x: b[0], y: b[1] },
            robust::Coord { x: c[0], y: c[1] },
        ))
    } else {
        exact::orient2d(a, b, c)
    }
}

/// Lexicographic order of two points (x first, then y): on one line it is the order
/// along the line, in one of its two directions. Exact (a comparison of inputs);
/// NaN compares equal, which only matters for invalid input.
#[inline]
pub fn lex_cmp(p: Point2, q: Point2) -> Ordering {
    match p[0].partial_cmp(&q[0]) {
        Some(Ordering::Equal) | None => p[1].partial_cmp(&q[1]).unwrap_or(Ordering::Equal),
        Some(o) => o,
    }
}

/// Exact equality of two points (`-0.0` equals `0.0`).
#[inline]
pub fn same_point(p: Point2, q: Point2) -> bool {
    p[0] == q[0] && p[1] == q[1]
}

/// How the closed segments `a b` and `c d` meet, decided exactly.
///
/// With `o1 = orient2d(a, b, c)`, `o2 = orient2d(a, b, d)`, `o3 = orient2d(c, d, a)`,
/// `o4 = orient2d(c, d, b)`:
/// - `c, d` strictly on one side of line `ab` (`o1 = o2 ≠ 0`), or `a, b` strictly on one
///   side of line `cd`: [`Crossing::Disjoint`].
/// - all four zero (collinear): the segments are intervals of one line, ordered
///   lexicographically ([`lex_cmp`]); positive-length intersection is
///   [`Crossing::Overlap`], a single shared endpoint [`Crossing::Touch`].
/// - otherwise the lines meet in one point `X`, which lies on both segments; `X` is `a`
///   when `o3 = 0`, `b` when `o4 = 0`, `c` when `o1 = 0`, `d` when `o2 = 0`, else interior
///   to that segment. Both interior is [`Crossing::Proper`], else a touch.
///
/// A zero-length segment (`a == b`) is the point `a`; when it touches, its part is
/// reported as [`Part::Start`]. The result is symmetric: swapping the segments swaps the
/// parts of a touch ([`Crossing::swapped`]); reversing one maps `Start ↔ End`.
///
/// # Example
/// ```
/// use shapespace::kernel::{plane::segment_crossing, Crossing, Part};
/// let (o, x) = ([0.0, 0.0], [2.0, 0.0]);
/// assert_eq!(segment_crossing(o, x, [1.0, -1.0], [1.0, 1.0]), Crossing::Proper);
/// // c lies on the interior of a b.
/// assert_eq!(
///     segment_crossing(o, x, [1.0, 0.0], [1.0, 1.0]),
///     Crossing::Touch { first: Part::Interior, second: Part::Start }
/// );
/// assert_eq!(segment_crossing(o, x, [1.0, 0.0], [3.0, 0.0]), Crossing::Overlap);
/// ```
///
/// # Complexity
/// Two to four `orient2d` calls on the common paths; allocation-free unless a filter
/// fails.
#[inline]
pub fn segment_crossing(a: Point2, b: Point2, c: Point2, d: Point2) -> Crossing {
    let ab_point = same_point(a, b);
    let cd_point = same_point(c, d);
    if ab_point || cd_point {
        return point_cases(a, b, c, d, ab_point, cd_point);
    }
    let o1 = orient2d(a, b, c);
    let o2 = orient2d(a, b, d);
    if o1 == o2 && o1 != Sign::Zero {
        return Crossing::Disjoint;
    }
    let o3 = orient2d(c, d, a);
    let o4 = orient2d(c, d, b);
    if o3 == o4 && o3 != Sign::Zero {
        return Crossing::Disjoint;
    }
    if o1.is_zero() && o2.is_zero() {
        return collinear(a, b, c, d);
    }
    // The lines meet in exactly one point X, on both segments (each pair is on opposite
    // closed sides of the other line). At most one of o1, o2 (and of o3, o4) is zero.
    let first = if o3.is_zero() {
        Part::Start
    } else if o4.is_zero() {
        Part::End
    } else {
        Part::Interior
    };
    let second = if o1.is_zero() {
        Part::Start
    } else if o2.is_zero() {
        Part::End
    } else {
        Part::Interior
    };
    Crossing::at(first, second)
}

/// Where the point `p` lies on the non-degenerate segment `c d`, if at all.
#[inline]
fn point_on_segment(p: Point2, c: Point2, d: Point2) -> Option<Part> {
    if same_point(p, c) {
        return Some(Part::Start);
    }
    if same_point(p, d) {
        return Some(Part::End);
    }
    if !orient2d(c, d, p).is_zero() {
        return None;
    }
    let pc = lex_cmp(p, c);
    let pd = lex_cmp(p, d);
    (pc != pd).then_some(Part::Interior)
}

#[cold]
fn point_cases(a: Point2, b: Point2, c: Point2, d: Point2, ab_point: bool, cd_point: bool) -> Crossing {
    match (ab_point, cd_point) {
        (true, true) => {
            if same_point(a, c) {
                Crossing::at(Part::Start, Part::Start)
            } else {
                Crossing::Disjoint
            }
        }
        (true, false) => match point_on_segment(a, c, d) {
            Some(part) => Crossing::at(Part::Start, part),
            None => Crossing::Disjoint,
        },
        _ => match point_on_segment(c, a, b) {
            Some(part) => Crossing::at(part, Part::Start),
            None => Crossing::Disjoint,
        },
    }
}

/// Collinear, non-degenerate segments: intervals of one line.
fn collinear(a: Point2, b: Point2, c: Point2, d: Point2) -> Crossing {
    let (lo1, hi1) = if lex_cmp(a, b).is_le() { (a, b) } else { (b, a) };
    let (lo2, hi2) = if lex_cmp(c, d).is_le() { (c, d) } else { (d, c) };
    let lo = if lex_cmp(lo1, lo2).is_ge() { lo1 } else { lo2 };
    let hi = if lex_cmp(hi1, hi2).is_le() { hi1 } else { hi2 };
    match lex_cmp(lo, hi) {
        Ordering::Less => Crossing::Overlap,
        Ordering::Greater => Crossing::Disjoint,
        Ordering::Equal => {
            // lo and hi come from different segments, so the shared point is an
            // endpoint of both.
            let first = if same_point(lo, a) { Part::Start } else { Part::End };
            let second = if same_point(lo, c) { Part::Start } else { Part::End };
            Crossing::at(first, second)
        }
    }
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

    #[test]
    fn repeated_points_and_axis_lines_are_zero_without_the_exact_stage() {
        let (p, q) = ([-4.0, -4.0], [12.0, -4.0]);
        let tiny = [f64::from_bits(1), 0.5];
        let before = stats::this_thread();
        for (a, b, c) in [
            (p, q, q),
            (q, tiny, q),
            (tiny, q, q),
            (p, p, p),
            (p, q, [1e300, -4.0]),
            ([3.0, 1e-300], [3.0, 7.0], [3.0, -1e300]),
        ] {
            assert_eq!(orient2d(a, b, c), Sign::Zero, "{a:?} {b:?} {c:?}");
            assert_eq!(exact::orient2d(a, b, c), Sign::Zero);
        }
        let used = stats::this_thread().since(before);
        assert_eq!((used.calls, used.exact_fallbacks), (6, 0));
        // Nearly on an axis line, or nearly repeated, still goes to the exact stage.
        assert_eq!(
            orient2d(p, q, [1e300, f64::from_bits((-4.0f64).to_bits() - 1)]),
            Sign::Positive
        );
        assert_eq!(
            orient2d(tiny, [f64::from_bits(2), 0.5], [f64::from_bits(3), 0.5 + 1e-16]),
            Sign::Positive
        );
    }
}
