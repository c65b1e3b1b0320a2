//! Exact predicates on the sphere. Points are directions: any non-zero vector, never
//! normalised (normalising would round, and the predicates must see input coordinates;
//! see the [kernel docs](super)). Every predicate here is invariant under scaling any
//! argument by a positive number.
//!
//! Degrees: [`orient`] is 3 (filter, then `robust::orient3d` against the origin);
//! [`dot_sign`] and the components of a cross product are 2 (filter, then rug resp.
//! `robust::orient2d` against the origin). [`arc_crossing`] is a decision tree over these.

use super::crossing::{Crossing, Part};
use super::error::KernelError;
use super::space::{coord, O3D_ERRBOUND_A};
use super::{exact, minor_sign, robust_safe_3, stats, Point3, Sign, EPSILON, UNDERFLOW_GUARD};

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
    let guard = UNDERFLOW_GUARD * (1.0 + a[0].abs() + a[1].abs() + a[2].abs());
    let bound = O3D_ERRBOUND_A * permanent + guard;
    if det > bound {
        return Sign::Positive;
    }
    if -det > bound {
        return Sign::Negative;
    }
    // Two equal vectors (a shared vertex) make the determinant exactly 0.
    if a == b || b == c || a == c {
        return Sign::Zero;
    }
    orient_exact(a, b, c)
}

#[cold]
#[inline(never)]
fn orient_exact(a: Point3, b: Point3, c: Point3) -> Sign {
    stats::count_exact();
    if robust_safe_3(&[a[0], a[1], a[2], b[0], b[1], b[2], c[0], c[1], c[2]]) {
        // robust::orient3d(a, b, c, 0) = det[a, b, c].
        Sign::of(robust::orient3d(coord(a), coord(b), coord(c), coord([0.0; 3])))
    } else {
        exact::sphere_orient(a, b, c)
    }
}

/// Error bound of the float dot product a·b: recursive summation of three products has
/// relative error γ₃ ≈ 3ε of the sum of absolute products; 4ε also covers the rounding
/// of the bound itself.
const DOT_ERRBOUND: f64 = 4.0 * EPSILON;

/// Exact sign of the dot product a · b: `Positive` when the angle between the
/// directions is less than π/2, `Zero` when they are exactly orthogonal.
#[inline]
pub fn dot_sign(a: Point3, b: Point3) -> Sign {
    stats::count_call();
    let p0 = a[0] * b[0];
    let p1 = a[1] * b[1];
    let p2 = a[2] * b[2];
    let dot = p0 + p1 + p2;
    let bound = DOT_ERRBOUND * (p0.abs() + p1.abs() + p2.abs()) + UNDERFLOW_GUARD;
    if dot > bound {
        return Sign::Positive;
    }
    if -dot > bound {
        return Sign::Negative;
    }
    dot_sign_exact(a, b)
}

#[cold]
#[inline(never)]
fn dot_sign_exact(a: Point3, b: Point3) -> Sign {
    stats::count_exact();
    exact::dot_sign(a, b)
}

/// Exact sign of the `k`-th component of `p × q` (`k` taken mod 3).
#[inline]
pub fn cross_sign(p: Point3, q: Point3, k: usize) -> Sign {
    let (i, j) = ((k + 1) % 3, (k + 2) % 3);
    minor_sign(p[i], p[j], q[i], q[j])
}

/// True when `a × b` is exactly the zero vector: the vectors are parallel (same or
/// opposite direction), or one is zero.
#[inline]
pub fn parallel(a: Point3, b: Point3) -> bool {
    cross_sign(a, b, 0).is_zero() && cross_sign(a, b, 1).is_zero() && cross_sign(a, b, 2).is_zero()
}

/// Exact equality of two directions: `a × b = 0` and `a · b > 0`. So `p` and `3p` are the
/// same direction; the zero vector is the same direction as nothing.
#[inline]
pub fn same_direction(a: Point3, b: Point3) -> bool {
    if a == b {
        // Identical coordinates (the common case for shared vertices): a direction
        // unless zero (NaN never compares equal).
        stats::count_call();
        return a != [0.0; 3];
    }
    parallel(a, b) && dot_sign(a, b).is_positive()
}

/// True when `a` and `b` point exactly opposite ways: `a × b = 0` and `a · b < 0`.
#[inline]
pub fn antipodal(a: Point3, b: Point3) -> bool {
    parallel(a, b) && dot_sign(a, b).is_negative()
}

/// Validates a direction: finite coordinates and not the zero vector.
///
/// # Errors
/// [`KernelError::NonFiniteDirection`] naming the first bad axis, or
/// [`KernelError::ZeroDirection`].
pub fn check_direction(p: Point3) -> Result<(), KernelError> {
    if let Some(axis) = p.iter().position(|x| !x.is_finite()) {
        return Err(KernelError::NonFiniteDirection { axis });
    }
    if p == [0.0; 3] {
        return Err(KernelError::ZeroDirection);
    }
    Ok(())
}

/// An oriented great circle through two non-parallel directions `a, b`, oriented by
/// `n = a × b`, with an axis `k` on which `n` is non-zero. For `p, q` on the circle,
/// `p × q = λ n`, so the sign of λ (is `q` less than π counterclockwise from `p`?) is
/// `sign((p × q)_k) · sign(n_k)`: a degree-2 predicate — the same as orienting `p, q`
/// against the off-circle point `e_k`, since det(p, q, e_k) = (p × q)_k.
#[derive(Clone, Copy)]
struct Circle {
    k: usize,
    sk: Sign,
}

impl Circle {
    /// `None` when `a × b = 0`.
    #[inline]
    fn through(a: Point3, b: Point3) -> Option<Circle> {
        (0..3).find_map(|k| {
            let sk = cross_sign(a, b, k);
            (!sk.is_zero()).then_some(Circle { k, sk })
        })
    }

    /// Sign of the rotation from `p` to `q` about `n` (both on the circle): positive when
    /// `q` is within (0, π) counterclockwise of `p`; zero when parallel.
    #[inline]
    fn turn(self, p: Point3, q: Point3) -> Sign {
        cross_sign(p, q, self.k).times(self.sk)
    }

    /// Exact equality of two directions on the circle.
    #[inline]
    fn same(self, p: Point3, q: Point3) -> bool {
        self.turn(p, q).is_zero() && dot_sign(p, q).is_positive()
    }

    /// `p` (on the circle) strictly inside the counterclockwise minor arc `x → y`.
    #[inline]
    fn inside(self, p: Point3, x: Point3, y: Point3) -> bool {
        self.turn(x, p).is_positive() && self.turn(p, y).is_positive()
    }

    /// Where `p` (on the circle) lies on the closed minor arc `a → b` that defined the
    /// circle, if at all.
    #[inline]
    fn locate(self, p: Point3, a: Point3, b: Point3) -> Option<Part> {
        let from_a = self.turn(a, p);
        if from_a.is_zero() {
            return dot_sign(a, p).is_positive().then_some(Part::Start);
        }
        let to_b = self.turn(p, b);
        if to_b.is_zero() {
            return dot_sign(p, b).is_positive().then_some(Part::End);
        }
        (from_a.is_positive() && to_b.is_positive()).then_some(Part::Interior)
    }
}

/// How the closed minor great arcs `a b` and `c d` meet, decided exactly on the input
/// directions (any non-zero vectors).
///
/// Two distinct great circles meet in *two* antipodal points ±X, so "c, d on opposite
/// sides of circle(ab) and a, b on opposite sides of circle(cd)" is necessary but not
/// sufficient. With `o1 = orient(a, b, c)`, `o2 = orient(a, b, d)`, `o3 = orient(c, d, a)`,
/// `o4 = orient(c, d, b)`:
///
/// 1. `o1 = o2 ≠ 0` or `o3 = o4 ≠ 0`: one arc lies strictly in an open hemisphere bounded
///    by the other's circle: [`Crossing::Disjoint`].
/// 2. Otherwise, if neither arc is degenerate and the circles differ, the minor arc `cd`
///    meets circle(ab) in exactly one point Y (along the arc, `n·p` is a positive
///    combination of `n·c` and `n·d`, so it changes sign once), and arc `ab` meets
///    circle(cd) in exactly one point Z; Y, Z ∈ {±X}, and the arcs meet iff Y = Z.
///    - No orientation zero: near a true crossing the sphere is locally a plane, where
///      a proper crossing has `o3 = −o1`. If instead Y = −Z, arcs `ab` and `(−c)(−d)`
///      cross properly; as det(a, b, −c) = −o1 and det(−c, −d, a) = o3, this gives
///      `o3 = o1`. So: [`Crossing::Proper`] iff `o1 = −o2 = −o3 = o4` (all non-zero),
///      else disjoint.
///    - `o1 = 0` (Y = c): they meet iff `c` lies on the closed arc `ab`; likewise `d` for
///      `o2 = 0`, `a` on `cd` for `o3 = 0`, `b` for `o4 = 0`. On a known circle through
///      `a, b` "where is p on arc ab" needs only degree-2 tests (see `Circle`): signs of
///      a component of `a × p` and `p × b`, and a dot sign to tell `p` from `−p`.
/// 3. `o1 = o2 = 0` or `o3 = o4 = 0`: an arc is degenerate (its endpoints are parallel:
///    the same direction → the arc is a point, opposite → error) or the arcs are
///    co-circular. Co-circular minor arcs are compared as angular intervals on the
///    circle oriented by `a × b`, with `c d` re-oriented counterclockwise: interiors
///    overlap iff an endpoint of one lies strictly inside the other or the arcs are
///    equal ([`Crossing::Overlap`]); else a shared endpoint is a touch (two shared
///    endpoints would need an arc of length ≥ π).
///
/// A zero-length arc (`a`, `b` the same direction) is the point `a`; when it touches,
/// its part is [`Part::Start`]. The result is symmetric under swapping the arcs
/// ([`Crossing::swapped`]) and reversing either (`Start ↔ End`).
///
/// # Errors
/// Antipodal endpoints (no minor arc joins them) are a precondition violation:
/// [`KernelError::AntipodalArc`] naming the arc (`0` for `a b`, `1` for `c d`). A zero
/// vector gives [`KernelError::ZeroDirection`]. Both are reported only when the answer
/// would depend on them (case 1 answers without looking at a degenerate arc only when it
/// cannot be degenerate). Non-finite input is not checked here (use [`check_direction`]).
///
/// # Example
/// ```
/// use shapespace::kernel::{sphere::arc_crossing, Crossing, KernelError};
/// let (x, y) = ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0]);
/// // Crosses the equator at (1, 1, 0), inside arc x y.
/// assert_eq!(arc_crossing(x, y, [1.0, 1.0, 1.0], [1.0, 1.0, -1.0]), Ok(Crossing::Proper));
/// // Its antipodal copy is on opposite sides of both circles too, yet misses.
/// assert_eq!(arc_crossing(x, y, [-1.0, -1.0, -1.0], [-1.0, -1.0, 1.0]), Ok(Crossing::Disjoint));
/// assert_eq!(
///     arc_crossing(x, [-5.0, 0.0, 0.0], y, [0.0, 0.0, 1.0]),
///     Err(KernelError::AntipodalArc { arc: 0 })
/// );
/// ```
///
/// # Complexity
/// Two to four [`orient`] calls on the common paths; allocation-free unless a filter
/// fails.
#[inline]
pub fn arc_crossing(a: Point3, b: Point3, c: Point3, d: Point3) -> Result<Crossing, KernelError> {
    let o1 = orient(a, b, c);
    let o2 = orient(a, b, d);
    // o1 = o2 ≠ 0 implies a × b ≠ 0 and c, d not antipodal (that would give o1 = −o2).
    if o1 == o2 && !o1.is_zero() {
        return Ok(Crossing::Disjoint);
    }
    let o3 = orient(c, d, a);
    let o4 = orient(c, d, b);
    if o3 == o4 && !o3.is_zero() {
        return Ok(Crossing::Disjoint);
    }
    if (o1.is_zero() && o2.is_zero()) || (o3.is_zero() && o4.is_zero()) {
        return degenerate_or_cocircular(a, b, c, d);
    }
    // Both arcs non-degenerate, the circles distinct; at most one zero per pair.
    if o1.is_zero() || o2.is_zero() {
        let (y, y_part) = if o1.is_zero() {
            (c, Part::Start)
        } else {
            (d, Part::End)
        };
        // a × b ≠ 0 here (else o1 = o2 = 0).
        let circle = Circle::through(a, b).ok_or(KernelError::ZeroDirection)?;
        return Ok(match circle.locate(y, a, b) {
            Some(part) => Crossing::at(part, y_part),
            None => Crossing::Disjoint,
        });
    }
    if o3.is_zero() || o4.is_zero() {
        let (z, z_part) = if o3.is_zero() {
            (a, Part::Start)
        } else {
            (b, Part::End)
        };
        let circle = Circle::through(c, d).ok_or(KernelError::ZeroDirection)?;
        return Ok(match circle.locate(z, c, d) {
            Some(part) => Crossing::at(z_part, part),
            None => Crossing::Disjoint,
        });
    }
    // All non-zero, o1 = −o2 and o3 = −o4.
    Ok(if o3 == -o1 {
        Crossing::Proper
    } else {
        Crossing::Disjoint
    })
}

/// Is the arc `p q` a point (`Ok(true)`), a proper minor arc (`Ok(false)`), or invalid?
fn arc_is_point(p: Point3, q: Point3, arc: usize) -> Result<bool, KernelError> {
    if !parallel(p, q) {
        return Ok(false);
    }
    match dot_sign(p, q) {
        Sign::Positive => Ok(true),
        Sign::Negative => Err(KernelError::AntipodalArc { arc }),
        Sign::Zero => Err(KernelError::ZeroDirection),
    }
}

#[cold]
fn degenerate_or_cocircular(a: Point3, b: Point3, c: Point3, d: Point3) -> Result<Crossing, KernelError> {
    let ab_point = arc_is_point(a, b, 0)?;
    let cd_point = arc_is_point(c, d, 1)?;
    let located = |p: Point3, x: Point3, y: Point3| -> Result<Option<Part>, KernelError> {
        if !orient(x, y, p).is_zero() {
            return Ok(None);
        }
        let circle = Circle::through(x, y).ok_or(KernelError::ZeroDirection)?;
        Ok(circle.locate(p, x, y))
    };
    Ok(match (ab_point, cd_point) {
        (true, true) => {
            if same_direction(a, c) {
                Crossing::at(Part::Start, Part::Start)
            } else {
                Crossing::Disjoint
            }
        }
        (true, false) => match located(a, c, d)? {
            Some(part) => Crossing::at(Part::Start, part),
            None => Crossing::Disjoint,
        },
        (false, true) => match located(c, a, b)? {
            Some(part) => Crossing::at(part, Part::Start),
            None => Crossing::Disjoint,
        },
        (false, false) => {
            let circle = Circle::through(a, b).ok_or(KernelError::ZeroDirection)?;
            cocircular(circle, a, b, c, d)
        }
    })
}

/// Two non-degenerate minor arcs on one great circle (oriented so that `a → b` is
/// counterclockwise).
fn cocircular(circle: Circle, a: Point3, b: Point3, c: Point3, d: Point3) -> Crossing {
    let swapped = !circle.turn(c, d).is_positive();
    let (c1, d1) = if swapped { (d, c) } else { (c, d) };
    let (c1_part, d1_part) = if swapped {
        (Part::End, Part::Start)
    } else {
        (Part::Start, Part::End)
    };
    if circle.inside(c1, a, b)
        || circle.inside(d1, a, b)
        || circle.inside(a, c1, d1)
        || circle.inside(b, c1, d1)
        || (circle.same(c1, a) && circle.same(d1, b))
    {
        return Crossing::Overlap;
    }
    if circle.same(c1, b) {
        return Crossing::at(Part::End, c1_part);
    }
    if circle.same(d1, a) {
        return Crossing::at(Part::Start, d1_part);
    }
    Crossing::Disjoint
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

    #[test]
    fn repeated_directions_are_zero_without_the_exact_stage() {
        let (a, b) = ([1e-300, 2.0, -3.0], [5.0, f64::from_bits(1), 1e300]);
        let before = stats::this_thread();
        for (x, y, z) in [(a, a, b), (a, b, a), (b, a, a), (a, a, a)] {
            assert_eq!(orient(x, y, z), Sign::Zero);
            assert_eq!(exact::sphere_orient(x, y, z), Sign::Zero);
        }
        let used = stats::this_thread().since(before);
        assert_eq!((used.calls, used.exact_fallbacks), (4, 0));
    }

    #[test]
    fn tiny_directions_are_not_lost_to_underflow() {
        // det = 1e-400: every float product underflows; the guard sends it to rug.
        let (x, y, z) = ([1.0, 0.0, 0.0], [0.0, 1e-200, 0.0], [0.0, 0.0, 1e-200]);
        assert_eq!(orient(x, y, z), Sign::Positive);
        assert_eq!(orient(x, z, y), Sign::Negative);
        assert_eq!(dot_sign([1e-200, 0.0, 0.0], [1e-200, 1.0, 0.0]), Sign::Positive);
    }

    #[test]
    fn underflow_amplified_by_a_large_factor_is_guarded() {
        // det = 2^1000 · (b1 c2) + b2 c0 with b1 c2 = 1.5·2^-1074, which rounds to 2^-1073:
        // the float value is +2^-76, the true one −2^-76. The relative bound alone
        // (≈ 7ε·2^-73) would certify the wrong sign; the guard sends it to the exact path.
        let a = [2f64.powi(1000), 1.0, 0.0];
        let b = [0.0, 3.0 * 2f64.powi(-538), -7.0 * 2f64.powi(-76)];
        let c = [1.0, 0.0, 2f64.powi(-537)];
        assert_eq!(exact::sphere_orient(a, b, c), Sign::Negative);
        assert_eq!(orient(a, b, c), Sign::Negative);
        assert_eq!(orient(b, c, a), Sign::Negative);
        // The same construction for orient3d (d = origin, amplifier on z).
        let a = [0.0, 1.0, 2f64.powi(1000)];
        let b = [3.0 * 2f64.powi(-538), 0.0, -7.0 * 2f64.powi(-76)];
        let c = [1.0, 2f64.powi(-537), 0.0];
        let want = exact::orient3d(a, b, c, [0.0; 3]);
        assert_ne!(want, Sign::Zero);
        assert_eq!(super::super::space::orient3d(a, b, c, [0.0; 3]), want);
    }

    #[test]
    fn directions_equal_up_to_scale() {
        let p = [0.1, -0.7, 0.3];
        assert!(
            same_direction(p, [0.3, -2.1, 0.9])
                == (exact::cross_signs(p, [0.3, -2.1, 0.9]) == [Sign::Zero; 3])
        );
        assert!(same_direction(p, [0.2, -1.4, 0.6]));
        assert!(same_direction(p, p));
        assert!(!same_direction(p, [-0.2, 1.4, -0.6]));
        assert!(antipodal(p, [-0.2, 1.4, -0.6]));
        assert!(!antipodal(p, p));
        let q = [0.1, -0.7, f64::from_bits(0.3f64.to_bits() + 1)];
        assert!(!same_direction(p, q));
        assert!(!same_direction([0.0; 3], [0.0; 3]));
        assert_eq!(check_direction([0.0; 3]), Err(KernelError::ZeroDirection));
        assert_eq!(
            check_direction([0.0, f64::NAN, 1.0]),
            Err(KernelError::NonFiniteDirection { axis: 1 })
        );
        assert_eq!(check_direction(p), Ok(()));
    }

    #[test]
    fn arcs_through_antipodal_points_do_not_cross() {
        let (x, y, z) = ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
        // Arc from x to y along the equator; arc through (1,1,0) crosses it.
        assert_eq!(
            arc_crossing(x, y, [1.0, 1.0, 1.0], [1.0, 1.0, -1.0]),
            Ok(Crossing::Proper)
        );
        // Its antipodal copy meets the equator at −(1,1,0): opposite sides both ways.
        assert_eq!(
            arc_crossing(x, y, [-1.0, -1.0, -1.0], [-1.0, -1.0, 1.0]),
            Ok(Crossing::Disjoint)
        );
        // Touch: z-meridian arc ending on the equator inside arc xy.
        assert_eq!(
            arc_crossing(x, y, [1.0, 1.0, 1.0], [1.0, 1.0, 0.0]),
            Ok(Crossing::Touch {
                first: Part::Interior,
                second: Part::End
            })
        );
        assert_eq!(
            arc_crossing(x, y, [-1.0, -1.0, 1.0], [-1.0, -1.0, 0.0]),
            Ok(Crossing::Disjoint)
        );
        assert_eq!(
            arc_crossing(x, y, y, z),
            Ok(Crossing::Touch {
                first: Part::End,
                second: Part::Start
            })
        );
        assert_eq!(
            arc_crossing(x, [1.0, 1.0, 0.0], [3.0, 1.0, 0.0], [2.0, 4.0, 0.0]),
            Ok(Crossing::Overlap)
        );
        assert_eq!(
            arc_crossing(x, [-1.0, 0.0, 0.0], y, z),
            Err(KernelError::AntipodalArc { arc: 0 })
        );
        assert_eq!(
            arc_crossing(y, z, x, [-2.0, 0.0, 0.0]),
            Err(KernelError::AntipodalArc { arc: 1 })
        );
    }
}
