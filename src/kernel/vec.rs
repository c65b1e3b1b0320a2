//! Tiny vector arithmetic on `[f64; N]`, for constructions (never for decisions).

use super::{Point2, Point3};

/// `a + b`.
#[inline]
pub fn add(a: Point3, b: Point3) -> Point3 {
    [a[0] + b[0], a[1] + b[1], a[2] + b[2]]
}
/// `a − b`.
#[inline]
pub fn sub(a: Point3, b: Point3) -> Point3 {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}
/// `s · a`.
#[inline]
pub fn scale(a: Point3, s: f64) -> Point3 {
    [a[0] * s, a[1] * s, a[2] * s]
}
/// `a · b`.
#[inline]
pub fn dot(a: Point3, b: Point3) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}
/// `a × b`.
#[inline]
pub fn cross(a: Point3, b: Point3) -> Point3 {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}
/// `|a|`, unscaled for speed: exact to rounding while the squares stay in range
/// (components in about [1.5e-154, 1.3e154]); [`normalize`] is right everywhere.
#[inline]
pub fn norm(a: Point3) -> f64 {
    dot(a, a).sqrt()
}
/// `a / |a|`; the zero vector stays zero.
///
/// Correct over the whole finite range: `a` is first scaled by a power of two (exact)
/// so that its largest component lies in [1, 2), then `|a|` can neither overflow nor
/// underflow (unscaled, it does outside about [1.5e-154, 1.3e154]).
#[inline]
pub fn normalize(a: Point3) -> Point3 {
    let a = scaled_to_unit_max(a);
    let n = norm(a);
    if n > 0.0 {
        scale(a, 1.0 / n)
    } else {
        a
    }
}

/// `a` times a power of two that brings its largest |component| into [1, 2) (zero and
/// non-finite vectors unchanged). Components more than 2^1022 below the largest may
/// round; that is far below the rounding of any normalisation.
#[inline]
pub fn scaled_to_unit_max(a: Point3) -> Point3 {
    const TWO_600: f64 = 4.149515568880993e180; // 2^600
    const TWO_M600: f64 = 2.409919865102884e-181; // 2^-600
    let max = |a: Point3| a[0].abs().max(a[1].abs()).max(a[2].abs());
    let m = max(a);
    if m == 0.0 || !m.is_finite() {
        return a;
    }
    // One pre-step keeps the exponent of the final factor within the normal range.
    let a = if m >= TWO_600 {
        scale(a, TWO_M600)
    } else if m < TWO_M600 {
        scale(a, TWO_600)
    } else {
        a
    };
    let exp = ((max(a).to_bits() >> 52) & 0x7ff) as i64 - 1023;
    scale(a, f64::from_bits(((1023 - exp) as u64) << 52))
}
/// `a + t (b − a)`.
#[inline]
pub fn lerp(a: Point3, b: Point3, t: f64) -> Point3 {
    [
        a[0] + t * (b[0] - a[0]),
        a[1] + t * (b[1] - a[1]),
        a[2] + t * (b[2] - a[2]),
    ]
}
/// `a + t (b − a)` in the plane.
#[inline]
pub fn lerp2(a: Point2, b: Point2, t: f64) -> Point2 {
    [a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1])]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn powers_of_two_are_what_they_say() {
        assert_eq!(4.149515568880993e180, 2f64.powi(600));
        assert_eq!(2.409919865102884e-181, 2f64.powi(-600));
    }

    #[test]
    fn normalize_over_the_whole_finite_range() {
        // (3, 4, 12) has length 13 exactly: every power-of-two multiple normalises to
        // the correctly rounded (3, 4, 12) / 13.
        let want = [3.0 / 13.0, 4.0 / 13.0, 12.0 / 13.0];
        for k in -1074..=1020 {
            let s = if k < -1022 {
                2f64.powi(k + 200) * 2f64.powi(-200)
            } else {
                2f64.powi(k)
            };
            let p = [3.0 * s, 4.0 * s, 12.0 * s];
            if p[0] == 0.0 {
                continue;
            }
            let u = normalize(p);
            for i in 0..3 {
                assert!(
                    (u[i] - want[i]).abs() <= 2.0 * f64::EPSILON * want[i],
                    "2^{k}: {u:?}"
                );
            }
        }
        assert_eq!(normalize([0.0; 3]), [0.0; 3]);
        assert_eq!(normalize([f64::MAX, 0.0, -f64::MAX])[1], 0.0);
        let u = normalize([f64::MAX, f64::MAX, f64::MAX]);
        assert!((u[0] - 1.0 / 3f64.sqrt()).abs() <= f64::EPSILON);
        assert_eq!(normalize([5e-324, 0.0, 0.0]), [1.0, 0.0, 0.0]);
    }
}
