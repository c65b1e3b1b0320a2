//! The exact geometry kernel: every combinatorial decision of shapespace is made here.
//!
//! Rules (see `ARCHITECTURE.md`): predicates take **input** coordinates (`f64`, never a
//! constructed point) and return a [`Sign`] or an enum such as [`Crossing`], never a
//! float. Each predicate first evaluates in floating point with a forward error bound
//! (the filter); only when the filter cannot decide does an exact evaluation run, and
//! [`stats`] counts it. Constructions (intersection points, barycentric coordinates) are
//! floating point and live apart from the predicates, named as constructions.
//!
//! # The precision argument
//!
//! *Why inputs are never normalised.* A predicate is exact only about the numbers it is
//! given. Normalising a direction `p` to `p / |p|` rounds every coordinate, so the
//! rounded point generally lies on a *different* ray than `p`: three directions on one
//! great circle stop being co-circular, two equal directions given at different lengths
//! (`p` and `2p`, or `p` and `3p`) stop being equal, and two decisions about the "same"
//! point become inconsistent. All sphere predicates are therefore homogeneous in each
//! argument (the sign of det(a, b, c) does not change when `a` is scaled by any positive
//! number), so they are meaningful for *any* non-zero vector, and the kernel decides them
//! on the vectors exactly as stored.
//!
//! *Degrees and who decides them.* In the floating-point filter every product of `k`
//! inputs carries a relative error of a few ulps; the error bound is `C·P`, where `P` is
//! the same polynomial evaluated on absolute values ("permanent") and `C` a small multiple
//! of ε = 2⁻⁵³ (Shewchuk's `ccwerrboundA` = (3 + 16ε)ε for degree 2, `o3derrboundA` =
//! (7 + 56ε)ε for degree 3). Every bound also adds [`UNDERFLOW_GUARD`] (scaled by the
//! factor that multiplies an underflowed product) because a product below 2⁻¹⁰²² loses
//! *absolute*, not relative, precision; overflow turns the bound into ∞ or NaN, which
//! never certifies. When the filter cannot certify the sign:
//!
//! | predicate | degree | exact path |
//! |---|---|---|
//! | [`plane::orient2d`] | 2 | `robust::orient2d` (adaptive expansions) |
//! | [`space::orient3d`], [`sphere::orient`] | 3 | `robust::orient3d` (with d = origin for the sphere) |
//! | [`sphere::dot_sign`] | 2 | [`exact`] (rug): `robust` has no dot product |
//! | cross-product components (inside [`sphere::same_direction`], [`sphere::antipodal`], arc ordering) | 2 | `robust::orient2d` against the origin |
//! | any of the above on inputs outside `robust`'s safe range | – | [`exact`] (rug) |
//!
//! Shewchuk's expansion arithmetic is exact only while no intermediate product overflows
//! or underflows. If every non-zero input coordinate lies in [2⁻³⁰⁰, 2³⁰⁰] (degree 2) or
//! [2⁻²⁰⁰, 2²⁰⁰] (degree 3), all quantities `robust` forms are integer multiples of
//! 2⁻⁷⁵⁶ at the smallest (well above the least normal 2⁻¹⁰²², even after multiplication
//! by its error-bound constants ≈ 2⁻¹⁶⁰) and below 2⁶¹⁰, so it is exact; outside that
//! range (never on real meshes, routinely under fuzzing) the rug path runs instead. So
//! every predicate is exact for **all finite inputs**. Non-finite inputs give `Zero`
//! and never panic; validate directions with [`sphere::check_direction`].
//!
//! Crossing classification ([`plane::segment_crossing`], [`sphere::arc_crossing`]) is a
//! decision tree over these predicates only: no intersection point is ever constructed.
//!
//! [`stats`] counts one call per filtered determinant evaluation and one exact fallback
//! per evaluation the filter could not decide; composite predicates
//! ([`sphere::same_direction`], the crossing classifications) count each determinant they
//! evaluate, so the fallback rate is the filter failure rate.

pub(crate) mod crossing;
pub(crate) mod error;
pub mod exact;
pub mod linalg;
pub mod plane;
pub(crate) mod sign;
pub mod space;
pub mod sphere;
pub mod stats;
pub mod vec;

pub use crossing::{Crossing, Part};
pub use error::KernelError;
pub use sign::Sign;

/// A point of the plane.
pub type Point2 = [f64; 2];
/// A point of space, or a direction (a point of the sphere; need not be unit length).
pub type Point3 = [f64; 3];

/// Machine epsilon as Shewchuk defines it: half an ulp of 1, 2⁻⁵³.
pub(crate) const EPSILON: f64 = f64::EPSILON * 0.5;

/// Absolute slack added to every filter bound. A product that underflows (result below
/// 2⁻¹⁰²²) is off by up to 2⁻¹⁰⁷⁵ absolutely rather than by a relative ε; a handful of
/// such errors, even multiplied by a further factor `f` (degree 3), stay below
/// `UNDERFLOW_GUARD · (1 + |f|)`. Normal, so adding it never touches subnormal arithmetic.
pub const UNDERFLOW_GUARD: f64 = f64::MIN_POSITIVE;

/// 2^k as a constant (k in the normal exponent range).
const fn pow2(k: i32) -> f64 {
    f64::from_bits(((k + 1023) as u64) << 52)
}

const ROBUST2_MIN: f64 = pow2(-300);
const ROBUST2_MAX: f64 = pow2(300);
const ROBUST3_MIN: f64 = pow2(-200);
const ROBUST3_MAX: f64 = pow2(200);

#[inline]
fn in_range(x: f64, lo: f64, hi: f64) -> bool {
    let m = x.abs();
    x == 0.0 || (lo..=hi).contains(&m)
}

/// True when `robust`'s degree-2 expansions are exact on these coordinates (see the
/// module docs): each is zero or has magnitude in [2⁻³⁰⁰, 2³⁰⁰].
#[inline]
pub(crate) fn robust_safe_2(coords: &[f64]) -> bool {
    coords.iter().all(|&x| in_range(x, ROBUST2_MIN, ROBUST2_MAX))
}

/// As [`robust_safe_2`] for degree 3: magnitudes in [2⁻²⁰⁰, 2²⁰⁰].
#[inline]
pub(crate) fn robust_safe_3(coords: &[f64]) -> bool {
    coords.iter().all(|&x| in_range(x, ROBUST3_MIN, ROBUST3_MAX))
}

/// Exact sign of `x1·y2 − y1·x2` for input values: the filter, then `robust` (orient2d
/// against the origin computes exactly this), then rug. Counted in [`stats`].
#[inline]
pub(crate) fn minor_sign(x1: f64, y1: f64, x2: f64, y2: f64) -> Sign {
    stats::count_call();
    let l = x1 * y2;
    let r = y1 * x2;
    let det = l - r;
    let bound = plane::CCW_ERRBOUND_A * (l.abs() + r.abs()) + UNDERFLOW_GUARD;
    if det > bound {
        return Sign::Positive;
    }
    if -det > bound {
        return Sign::Negative;
    }
    minor_sign_exact(x1, y1, x2, y2)
}

#[cold]
#[inline(never)]
fn minor_sign_exact(x1: f64, y1: f64, x2: f64, y2: f64) -> Sign {
    stats::count_exact();
    if robust_safe_2(&[x1, y1, x2, y2]) {
        Sign::of(robust::orient2d(
            robust::Coord { x: x1, y: y1 },
            robust::Coord { x: x2, y: y2 },
            robust::Coord { x: 0.0, y: 0.0 },
        ))
    } else {
        exact::minor_sign(x1, y1, x2, y2)
    }
}
