//! The two domains an overlay can live in, behind one trait.
//!
//! The traversal is written once against [`Domain`]: a point type, the orientation
//! predicate (exact, on input points), and the floating-point constructions used only
//! after every combinatorial decision is made. The plane uses `orient2d`; the sphere uses
//! the sign of det(a, b, c) on unnormalised directions. Both are degree ≤ 3 and decided
//! exactly by the kernel.

use super::error::OverlayError;
use crate::kernel::{self, vec, Point2, Point3, Sign};
use crate::mesh::Input;
use crate::mesh::VertexId;

/// A domain: points, one exact predicate, and float constructions.
pub trait Domain: Copy + Send + Sync + 'static {
    /// A point of the domain (input coordinates, never rounded).
    type Point: Copy + Send + Sync + std::fmt::Debug + PartialOrd;

    /// Name for messages ("plane", "sphere").
    const NAME: &'static str;

    /// True when the domain is closed (the sphere): inputs cover it, and there is no
    /// unbounded face.
    const CLOSED: bool;

    /// Exact orientation: `Positive` when `c` is to the left of the directed line (great
    /// circle) from `a` to `b`.
    fn orient(a: Self::Point, b: Self::Point, c: Self::Point) -> Sign;

    /// Exact coincidence of two points (the sphere: same direction).
    fn same_point(a: Self::Point, b: Self::Point) -> bool;

    /// Exactly: no segment joins `a` and `b` (on the sphere, opposite directions have no
    /// shortest arc). Never in the plane.
    fn opposite(_a: Self::Point, _b: Self::Point) -> bool {
        false
    }

    /// Reads an input position, rejecting what the domain cannot take.
    ///
    /// # Errors
    /// [`OverlayError::BadCoordinate`] naming the vertex.
    fn from_input(v: VertexId, p: Point3, which: Input) -> Result<Self::Point, OverlayError>;

    /// Construction: the crossing point of the lines (great circles) `a0 a1` and `b0 b1`,
    /// with its parameters along both (0 at the first point, 1 at the second).
    fn crossing(
        a0: Self::Point,
        a1: Self::Point,
        b0: Self::Point,
        b1: Self::Point,
    ) -> (Self::Point, f64, f64);

    /// Construction: parameter of `x` (on the line/arc) along `a0 → a1`.
    fn parameter(a0: Self::Point, a1: Self::Point, x: Self::Point) -> f64;

    /// Construction: barycentric coordinates of `x` in the triangle `a b c`.
    fn barycentric(a: Self::Point, b: Self::Point, c: Self::Point, x: Self::Point) -> [f64; 3];

    /// The point as a 3-D position (plane: z = 0; sphere: the unit direction).
    fn to_xyz(p: Self::Point) -> Point3;

    /// Lexicographic order of the coordinates, exact. In the plane the minimum of a
    /// connected set of segments is an endpoint on its outer boundary, with every other
    /// direction from it inside a half-plane: that finds the unbounded face.
    fn lex_cmp(a: Self::Point, b: Self::Point) -> std::cmp::Ordering {
        a.partial_cmp(&b).unwrap_or(std::cmp::Ordering::Equal)
    }
}

/// The plane z = 0.
#[derive(Clone, Copy, Debug, Default)]
pub struct Plane;

/// The unit sphere; points are non-zero directions.
#[derive(Clone, Copy, Debug, Default)]
pub struct Sphere;

impl Domain for Plane {
    type Point = Point2;
    const NAME: &'static str = "plane";
    const CLOSED: bool = false;

    #[inline]
    fn orient(a: Point2, b: Point2, c: Point2) -> Sign {
        kernel::plane::orient2d(a, b, c)
    }

    #[inline]
    fn same_point(a: Point2, b: Point2) -> bool {
        kernel::plane::same_point(a, b)
    }

    fn from_input(v: VertexId, p: Point3, which: Input) -> Result<Point2, OverlayError> {
        if !(p[0].is_finite() && p[1].is_finite()) {
            return Err(OverlayError::BadCoordinate {
                mesh: which,
                vertex: v,
                reason: "non-finite coordinate",
            });
        }
        if p[2] != 0.0 {
            return Err(OverlayError::BadCoordinate {
                mesh: which,
                vertex: v,
                reason: "z is not 0 in a planar input",
            });
        }
        Ok([p[0], p[1]])
    }

    fn crossing(a0: Point2, a1: Point2, b0: Point2, b1: Point2) -> (Point2, f64, f64) {
        let [da, db, w] = scaled_together([
            [a1[0] - a0[0], a1[1] - a0[1]],
            [b1[0] - b0[0], b1[1] - b0[1]],
            [b0[0] - a0[0], b0[1] - a0[1]],
        ]);
        let den = da[0] * db[1] - da[1] * db[0];
        let ta = ((w[0] * db[1] - w[1] * db[0]) / den).clamp(0.0, 1.0);
        let tb = ((w[0] * da[1] - w[1] * da[0]) / den).clamp(0.0, 1.0);
        // Interpolate along the shorter-parameter side from its nearer end: more accurate.
        let x = if ta <= 0.5 {
            vec::lerp2(a0, a1, ta)
        } else {
            vec::lerp2(a1, a0, 1.0 - ta)
        };
        (x, ta, tb)
    }

    fn parameter(a0: Point2, a1: Point2, x: Point2) -> f64 {
        let [d, e] = scaled_together([[a1[0] - a0[0], a1[1] - a0[1]], [x[0] - a0[0], x[1] - a0[1]]]);
        let len2 = d[0] * d[0] + d[1] * d[1];
        ((e[0] * d[0] + e[1] * d[1]) / len2).clamp(0.0, 1.0)
    }

    fn barycentric(a: Point2, b: Point2, c: Point2, x: Point2) -> [f64; 3] {
        // Relative to x, scaled together: the areas' ratios are unchanged, and their
        // products can neither overflow nor underflow.
        let [a, b, c] = scaled_together([a, b, c].map(|p| [p[0] - x[0], p[1] - x[1]]));
        let area =
            |p: Point2, q: Point2, r: Point2| (q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]);
        let total = area(a, b, c);
        let origin = [0.0, 0.0];
        let la = area(origin, b, c) / total;
        let lb = area(a, origin, c) / total;
        [la, lb, 1.0 - la - lb]
    }

    #[inline]
    fn to_xyz(p: Point2) -> Point3 {
        [p[0], p[1], 0.0]
    }
}

impl Domain for Sphere {
    type Point = Point3;
    const NAME: &'static str = "sphere";
    const CLOSED: bool = true;

    #[inline]
    fn orient(a: Point3, b: Point3, c: Point3) -> Sign {
        kernel::sphere::orient(a, b, c)
    }

    #[inline]
    fn same_point(a: Point3, b: Point3) -> bool {
        kernel::sphere::same_direction(a, b)
    }

    fn opposite(a: Point3, b: Point3) -> bool {
        kernel::sphere::antipodal(a, b)
    }

    fn from_input(v: VertexId, p: Point3, which: Input) -> Result<Point3, OverlayError> {
        if !p.iter().all(|c| c.is_finite()) {
            return Err(OverlayError::BadCoordinate {
                mesh: which,
                vertex: v,
                reason: "non-finite coordinate",
            });
        }
        if p == [0.0; 3] {
            return Err(OverlayError::BadCoordinate {
                mesh: which,
                vertex: v,
                reason: "the zero vector is no direction",
            });
        }
        Ok(p)
    }

    fn crossing(a0: Point3, a1: Point3, b0: Point3, b1: Point3) -> (Point3, f64, f64) {
        let (ua0, ua1, ub0, ub1) = (
            vec::normalize(a0),
            vec::normalize(a1),
            vec::normalize(b0),
            vec::normalize(b1),
        );
        let na = vec::cross(ua0, ua1);
        let nb = vec::cross(ub0, ub1);
        let mut x = vec::normalize(vec::cross(na, nb));
        if vec::dot(x, vec::add(ua0, ua1)) < 0.0 {
            x = vec::scale(x, -1.0);
        }
        (x, unit_parameter(ua0, ua1, x), unit_parameter(ub0, ub1, x))
    }

    /// Parameter in the central (gnomonic) sense: `x ∝ (1 − t) â0 + t â1` with unit ends,
    /// consistent with [`Self::barycentric`], so that interpolating 3-D geometry by it
    /// agrees along shared edges.
    fn parameter(a0: Point3, a1: Point3, x: Point3) -> f64 {
        unit_parameter(vec::normalize(a0), vec::normalize(a1), vec::normalize(x))
    }

    fn barycentric(a: Point3, b: Point3, c: Point3, x: Point3) -> [f64; 3] {
        let (ua, ub, uc, ux) = (
            vec::normalize(a),
            vec::normalize(b),
            vec::normalize(c),
            vec::normalize(x),
        );
        // x ∝ λa ua + λb ub + λc uc: Cramer's rule, then normalise the sum to 1.
        let det = vec::dot(ua, vec::cross(ub, uc));
        let la = vec::dot(ux, vec::cross(ub, uc)) / det;
        let lb = vec::dot(ua, vec::cross(ux, uc)) / det;
        let lc = vec::dot(ua, vec::cross(ub, ux)) / det;
        let s = la + lb + lc;
        let bary = [la / s, lb / s, lc / s];
        if bary.iter().all(|x| x.is_finite()) {
            return bary;
        }
        // A face so small that the triple products cancel to nothing (the exact predicates
        // still see it as a face): areas in the tangent plane at x, from differences.
        let (da, db, dc) = (vec::sub(ua, ux), vec::sub(ub, ux), vec::sub(uc, ux));
        let la = vec::dot(vec::cross(db, dc), ux);
        let lb = vec::dot(vec::cross(dc, da), ux);
        let lc = vec::dot(vec::cross(da, db), ux);
        let s = la + lb + lc;
        let bary = [la / s, lb / s, lc / s];
        if bary.iter().all(|x| x.is_finite()) {
            bary
        } else {
            // Below rounding, every corner is x: any convex weights are right.
            [1.0 / 3.0; 3]
        }
    }

    #[inline]
    fn to_xyz(p: Point3) -> Point3 {
        vec::normalize(p)
    }
}

/// The vectors times one power of two that brings their largest |component| into
/// [1, 2) (unchanged if all are zero or any is non-finite), so that products of them
/// neither overflow nor underflow; ratios of such products are unchanged.
fn scaled_together<const K: usize>(v: [Point2; K]) -> [Point2; K] {
    let max = |v: &[Point2; K]| v.iter().flatten().fold(0.0f64, |m, x| m.max(x.abs()));
    let m = max(&v);
    if m == 0.0 || !m.is_finite() {
        return v;
    }
    let times = |v: [Point2; K], s: f64| v.map(|p| [p[0] * s, p[1] * s]);
    // One pre-step keeps the final factor's exponent in the normal range.
    let v = if m >= 2f64.powi(600) {
        times(v, 2f64.powi(-600))
    } else if m < 2f64.powi(-600) {
        times(v, 2f64.powi(600))
    } else {
        v
    };
    let exp = ((max(&v).to_bits() >> 52) & 0x7ff) as i64 - 1023;
    times(v, f64::from_bits(((1023 - exp) as u64) << 52))
}

/// [`Sphere::parameter`] of the unit vector `ux` along the arc between unit vectors `u0`
/// and `u1`: `ux = α u0 + β u1` solved in least squares (`ux` lies in their plane).
fn unit_parameter(u0: Point3, u1: Point3, ux: Point3) -> f64 {
    let g00 = vec::dot(u0, u0);
    let g01 = vec::dot(u0, u1);
    let g11 = vec::dot(u1, u1);
    let r0 = vec::dot(ux, u0);
    let r1 = vec::dot(ux, u1);
    let det = g00 * g11 - g01 * g01;
    let alpha = (r0 * g11 - r1 * g01) / det;
    let beta = (r1 * g00 - r0 * g01) / det;
    let t = beta / (alpha + beta);
    if t.is_finite() {
        return t.clamp(0.0, 1.0);
    }
    // An edge so short that the Gram determinant cancels to nothing: the same chord
    // parameter from the sines of the two angles, sin φ / (sin φ + sin(θ − φ)).
    let (s0, s1) = (vec::norm(vec::cross(u0, ux)), vec::norm(vec::cross(ux, u1)));
    let t = s0 / (s0 + s1);
    if t.is_finite() {
        t.clamp(0.0, 1.0)
    } else {
        0.5
    }
}
