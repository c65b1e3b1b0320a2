//! Exact triangle–triangle intersection from orientation signs alone.
//!
//! # The rule
//!
//! Two faces *intersect* when their closed triangles have a common point outside the
//! convex hull S of the vertices they share (by vertex index):
//! - no shared vertex (S = ∅): any common point, touching included;
//! - one shared vertex v: a common point other than v;
//! - a shared edge u w: a common point off the segment u w, which for non-degenerate
//!   triangles happens exactly when they are coplanar and on the same side of u w (they
//!   fold onto each other);
//! - three shared vertices: never (S is the whole triangle).
//!
//! Vertices at one position but with different indices are not shared: faces meeting
//! there touch, which counts.
//!
//! # Why edges suffice
//!
//! The intersection K of two triangles is convex. If K has a point outside S, it has an
//! extreme point outside S, and every extreme point of K lies on the boundary of one of
//! the triangles, i.e. on an edge. So it suffices to ask, for each edge of either
//! triangle, whether it meets the other triangle outside S; for an edge at a shared
//! vertex v, that is whether its direction from v enters the other triangle's corner at
//! v (coplanar, inside the closed cone).
//!
//! Every decision is [`orient3d`] on input points, or [`orient2d`] on their projection
//! to the coordinate plane along an axis on which the triangle's normal is non-zero
//! (that projection is an affine bijection of its plane, so it preserves every incidence
//! and is exact). Zero-area triangles are not tested (see
//! [`super::SelfIntersections::degenerate`]).

use crate::kernel::plane::{orient2d, segment_crossing};
use crate::kernel::space::orient3d;
use crate::kernel::{Crossing, Point2, Point3, Sign};

/// Projection dropping `axis`.
#[inline]
fn project(p: Point3, axis: usize) -> Point2 {
    match axis {
        0 => [p[1], p[2]],
        1 => [p[2], p[0]],
        _ => [p[0], p[1]],
    }
}

/// An axis along which the triangle projects with non-zero area, and the sign of the
/// projected orientation; `None` exactly when the triangle has zero area (collinear or
/// coincident corners).
pub(crate) fn projection_axis([a, b, c]: [Point3; 3]) -> Option<(usize, Sign)> {
    (0..3).rev().find_map(|axis| {
        let s = orient2d(project(a, axis), project(b, axis), project(c, axis));
        (!s.is_zero()).then_some((axis, s))
    })
}

/// The closed point `p` lies in the closed triangle (all coplanar, projected along
/// `axis`, triangle orientation `s ≠ 0` there).
fn point_in_triangle(p: Point2, [a, b, c]: [Point2; 3], s: Sign) -> bool {
    [(a, b), (b, c), (c, a)]
        .iter()
        .all(|&(u, v)| orient2d(u, v, p) != s.reversed())
}

/// The closed segment p q meets the closed non-degenerate triangle t.
fn segment_meets_triangle(p: Point3, q: Point3, t: [Point3; 3], (axis, s): (usize, Sign)) -> bool {
    let [a, b, c] = t;
    let sp = orient3d(a, b, c, p);
    let sq = orient3d(a, b, c, q);
    if sp == sq && !sp.is_zero() {
        return false;
    }
    if sp.is_zero() && sq.is_zero() {
        let tp = t.map(|x| project(x, axis));
        let (p2, q2) = (project(p, axis), project(q, axis));
        return point_in_triangle(p2, tp, s)
            || (0..3).any(|i| segment_crossing(p2, q2, tp[i], tp[(i + 1) % 3]) != Crossing::Disjoint);
    }
    // The line p q crosses the plane in one point, which is on the segment; it is in the
    // closed triangle iff the line passes no edge strictly on opposite sides.
    let s1 = orient3d(p, q, a, b);
    let s2 = orient3d(p, q, b, c);
    let s3 = orient3d(p, q, c, a);
    !([s1, s2, s3].contains(&Sign::Positive) && [s1, s2, s3].contains(&Sign::Negative))
}

/// The segment from the shared corner v towards `x` enters triangle t = (v, c, d) beyond
/// v: x is coplanar with t and inside its closed corner at v.
fn enters_corner(v: Point3, x: Point3, [_, c, d]: [Point3; 3], (axis, s): (usize, Sign)) -> bool {
    if !orient3d(v, c, d, x).is_zero() {
        return false;
    }
    let (v2, c2, d2, x2) = (
        project(v, axis),
        project(c, axis),
        project(d, axis),
        project(x, axis),
    );
    let s1 = orient2d(v2, c2, x2);
    let s2 = orient2d(v2, x2, d2);
    s1 != s.reversed() && s2 != s.reversed() && !(s1.is_zero() && s2.is_zero())
}

/// Rotates a triangle (keeping its orientation) so that corner `i` comes first.
fn rotate<T: Copy>(t: [T; 3], i: usize) -> [T; 3] {
    [t[i], t[(i + 1) % 3], t[(i + 2) % 3]]
}

/// Whether two faces intersect by the [module rule](self), given their corner positions
/// and vertex indices (equal indices are shared vertices). False when either has zero
/// area, which the rule does not cover. The exact narrow phase of
/// [`super::TriangleBvh::self_intersections`], public for brute-force checks.
pub fn faces_intersect(t1: [Point3; 3], ids1: [u32; 3], t2: [Point3; 3], ids2: [u32; 3]) -> bool {
    let (Some(p1), Some(p2)) = (projection_axis(t1), projection_axis(t2)) else {
        return false;
    };
    let shared: Vec<(usize, usize)> = (0..3)
        .flat_map(|i| (0..3).map(move |j| (i, j)))
        .filter(|&(i, j)| ids1[i] == ids2[j])
        .collect();
    match shared.as_slice() {
        [] => {
            (0..3).any(|i| segment_meets_triangle(t1[i], t1[(i + 1) % 3], t2, p2))
                || (0..3).any(|i| segment_meets_triangle(t2[i], t2[(i + 1) % 3], t1, p1))
        }
        &[(i, j)] => {
            let (t1, t2) = (rotate(t1, i), rotate(t2, j));
            let v = t1[0];
            segment_meets_triangle(t1[1], t1[2], t2, p2)
                || segment_meets_triangle(t2[1], t2[2], t1, p1)
                || enters_corner(v, t1[1], t2, p2)
                || enters_corner(v, t1[2], t2, p2)
                || enters_corner(v, t2[1], t1, p1)
                || enters_corner(v, t2[2], t1, p1)
        }
        &[(i1, j1), (i2, j2)] => {
            if i1 == i2 || j1 == j2 {
                return false; // a face repeating a vertex index: nothing to decide
            }
            // The shared edge u w; a and b are the corners off it.
            let (u, w) = (t1[i1], t1[i2]);
            let (a, b) = (t1[3 - i1 - i2], t2[3 - j1 - j2]);
            if !orient3d(u, w, a, b).is_zero() {
                return false;
            }
            let axis = p1.0;
            let (u2, w2) = (project(u, axis), project(w, axis));
            orient2d(u2, w2, project(a, axis)) == orient2d(u2, w2, project(b, axis))
        }
        _ => false,
    }
}

/// Whether the closed segment `p q` and the closed triangle `t` have a common point,
/// touching included; `None` when `t` has zero area.
pub fn segment_meets_triangle_closed(p: Point3, q: Point3, t: [Point3; 3]) -> Option<bool> {
    projection_axis(t).map(|axis| segment_meets_triangle(p, q, t, axis))
}

/// Whether the closed triangles `t1` and `t2` have a common point, touching included
/// (no vertex is taken as shared). `None` when either has zero area.
///
/// # Example
/// ```
/// use shapespace::bvh::triangles_intersect;
/// let t = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
/// let pierce = [[0.2, 0.2, -1.0], [0.2, 0.2, 1.0], [5.0, 5.0, 0.0]];
/// assert_eq!(triangles_intersect(t, pierce), Some(true));
/// let above = t.map(|p| [p[0], p[1], 1.0]);
/// assert_eq!(triangles_intersect(t, above), Some(false));
/// ```
pub fn triangles_intersect(t1: [Point3; 3], t2: [Point3; 3]) -> Option<bool> {
    projection_axis(t1)?;
    projection_axis(t2)?;
    Some(faces_intersect(t1, [0, 1, 2], t2, [3, 4, 5]))
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: [Point3; 3] = [[0.0, 0.0, 0.0], [4.0, 0.0, 0.0], [0.0, 4.0, 0.0]];
    const IDS: [u32; 3] = [0, 1, 2];

    fn apart(t2: [Point3; 3]) -> bool {
        faces_intersect(T, IDS, t2, [10, 11, 12])
    }

    #[test]
    fn no_shared_vertex() {
        // Parallel planes.
        assert!(!apart(T.map(|p| [p[0], p[1], 1.0])));
        // A triangle through the interior.
        assert!(apart([[1.0, 1.0, -1.0], [1.0, 1.0, 1.0], [9.0, 9.0, 0.0]]));
        // Only a corner touches the interior (distinct indices: it counts).
        assert!(apart([[1.0, 1.0, 0.0], [1.0, 1.0, 1.0], [2.0, 1.0, 1.0]]));
        // Only a corner touches an edge.
        assert!(apart([[2.0, 0.0, 0.0], [2.0, -1.0, 1.0], [2.0, -1.0, -1.0]]));
        // Near miss beyond the hypotenuse x + y = 4.
        assert!(!apart([
            [2.0, 2.0 + 1e-12, -1.0],
            [2.0, 2.0 + 1e-12, 1.0],
            [9.0, 9.0, 0.0]
        ]));
        // Exactly on the hypotenuse: touches.
        assert!(apart([[2.0, 2.0, -1.0], [2.0, 2.0, 1.0], [9.0, 9.0, 0.0]]));
        // Coplanar overlap, coplanar containment, coplanar disjoint.
        assert!(apart([[1.0, 1.0, 0.0], [6.0, 1.0, 0.0], [1.0, 6.0, 0.0]]));
        assert!(apart([[1.0, 1.0, 0.0], [2.0, 1.0, 0.0], [1.0, 2.0, 0.0]]));
        assert!(!apart([[5.0, 5.0, 0.0], [6.0, 5.0, 0.0], [5.0, 6.0, 0.0]]));
        // Coincident position but distinct index: touching at a point counts.
        assert!(apart([[0.0, 0.0, 0.0], [-1.0, 0.0, 1.0], [0.0, -1.0, 1.0]]));
    }

    #[test]
    fn one_shared_vertex() {
        let shared = |c: Point3, d: Point3| faces_intersect(T, IDS, [T[0], c, d], [0, 20, 21]);
        // Meeting only at the corner, in another plane.
        assert!(!shared([-1.0, 0.0, 1.0], [0.0, -1.0, 1.0]));
        // Coplanar, outside the corner.
        assert!(!shared([-1.0, 0.0, 0.0], [-1.0, -1.0, 0.0]));
        // Coplanar, one edge inside the corner.
        assert!(shared([1.0, 1.0, 0.0], [-1.0, 0.0, 0.0]));
        // Coplanar, one edge along the edge 0→1 (a common segment beyond the vertex).
        assert!(shared([1.0, 0.0, 0.0], [0.0, -1.0, 0.0]));
        // The opposite edge pierces the interior.
        assert!(shared([1.0, 1.0, -1.0], [1.0, 1.0, 1.0]));
        // The first triangle's opposite edge pierces the second (which stands on T[0]).
        assert!(shared([3.0, 3.0, -1.0], [3.0, 3.0, 1.0]));
        // An edge from the vertex lies in the plane but points out of the corner.
        assert!(!shared([-1.0, 0.0, 0.0], [0.0, 0.0, 1.0]));
    }

    #[test]
    fn one_shared_edge() {
        let hinge = |b: Point3| faces_intersect(T, IDS, [T[1], T[0], b], [1, 0, 30]);
        assert!(!hinge([2.0, -1.0, 1.0])); // a dihedral angle
        assert!(!hinge([2.0, -1.0, 0.0])); // flat, other side
        assert!(hinge([2.0, 1.0, 0.0])); // folded onto the first
        assert!(hinge([9.0, 9.0, 0.0])); // folded, reaching past it
        assert!(!hinge([2.0, 1.0, 1e-300])); // folded but not quite coplanar
                                             // Three shared vertices: S is the whole triangle.
        assert!(!faces_intersect(T, IDS, [T[0], T[2], T[1]], [0, 2, 1]));
    }

    #[test]
    fn zero_area_is_left_out() {
        let flat = [[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0]];
        assert_eq!(projection_axis(flat), None);
        assert_eq!(triangles_intersect(T, flat), None);
        assert!(projection_axis(T).is_some());
    }
}
