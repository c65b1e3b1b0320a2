//! Exact ear clipping of one polygon face, for the faces a fan cannot triangulate.
//!
//! A face that is not convex and planar (a quad of a torus, an overlay face bent over the
//! sphere, a non-convex face of a planar subdivision) is projected onto a coordinate
//! plane, tested for simplicity there and cut into ears. Every decision is an exact
//! [`orient2d`] or a coordinate comparison, so a face is accepted exactly when its
//! projection is a simple polygon, and every triangle produced has a non-zero projected
//! area (so it is not degenerate in space either). Projections are tried in the order of
//! the face's Newell normal (the one that drops its largest component first, which
//! flattens the face least); a face simple in none of the three is refused by the caller.
//!
//! # Why ears always exist here
//! A simple polygon of positive area (corners on a straight angle allowed) has a
//! triangulation into non-degenerate triangles by diagonals, and its dual tree has at
//! least two leaves; each leaf is an ear whose tip turns strictly in the polygon's
//! orientation and whose closed triangle holds no other corner. Clipping it leaves a
//! simple polygon, so the clipping below always finds an ear among the remaining corners.
//!
//! # Runtime
//! Simplicity is checked over all pairs of edges, and each ear test scans the remaining
//! corners: O(n²) and O(n³) worst case for a face of `n` corners (faces of real files have
//! a handful).

use crate::kernel::plane::orient2d;
use crate::kernel::{Point2, Point3, Sign};

/// The coordinate planes, as the pair of axes kept: drop z, drop x, drop y.
const PLANES: [(usize, usize); 3] = [(0, 1), (1, 2), (2, 0)];

/// Triangles (indices into `pts`, in the polygon's winding) of the first axis projection
/// of `pts` that is a simple polygon, or `None` when none is.
pub(crate) fn triangulate(pts: &[Point3]) -> Option<Vec<[usize; 3]>> {
    let mut scratch = Vec::with_capacity(pts.len());
    for (i, j) in projection_order(pts) {
        scratch.clear();
        scratch.extend(pts.iter().map(|p| [p[i], p[j]]));
        if let Some(triangles) = clip_simple(&scratch) {
            return Some(triangles);
        }
    }
    None
}

/// The three coordinate planes, the one most nearly parallel to the face first (by the
/// absolute components of its Newell normal, computed on coordinates scaled by one
/// power of two so that no square overflows). Only the order depends on rounding: every
/// plane is tried.
fn projection_order(pts: &[Point3]) -> [(usize, usize); 3] {
    let largest = pts
        .iter()
        .flat_map(|p| p.iter())
        .fold(0.0f64, |m, &x| m.max(x.abs()));
    let scale = if largest.is_finite() && largest > 0.0 {
        // 2^-e with 2^e ≥ largest: exact power of two (saturating at the range ends).
        let e = largest.log2().ceil().clamp(-1000.0, 1000.0);
        (-e).exp2()
    } else {
        1.0
    };
    let mut normal = [0.0f64; 3];
    for (k, p) in pts.iter().enumerate() {
        let q = pts[(k + 1) % pts.len()];
        let (p, q) = (p.map(|x| x * scale), q.map(|x| x * scale));
        normal[0] += (p[1] - q[1]) * (p[2] + q[2]);
        normal[1] += (p[2] - q[2]) * (p[0] + q[0]);
        normal[2] += (p[0] - q[0]) * (p[1] + q[1]);
    }
    // Dropping axis k keeps PLANES[(k + 1) % 3]: z → (0, 1), x → (1, 2), y → (2, 0).
    let mut dropped = [2usize, 0, 1];
    dropped.sort_by(|&a, &b| normal[b].abs().total_cmp(&normal[a].abs()));
    dropped.map(|k| PLANES[(k + 1) % 3])
}

/// Ear clipping of the planar polygon `q`, or `None` when it is not simple.
pub(crate) fn clip_simple(q: &[Point2]) -> Option<Vec<[usize; 3]>> {
    let n = q.len();
    if n < 3 || !is_simple(q) {
        return None;
    }
    let winding = orientation(q);
    let mut next: Vec<usize> = (1..=n).map(|i| i % n).collect();
    let mut prev: Vec<usize> = (0..n).map(|i| (i + n - 1) % n).collect();
    let mut out = Vec::with_capacity(n - 2);
    let (mut remaining, mut tip, mut misses) = (n, 0usize, 0usize);
    while remaining > 3 {
        let (a, c) = (prev[tip], next[tip]);
        if is_ear(q, &next, a, tip, c, winding) {
            out.push([a, tip, c]);
            next[a] = c;
            prev[c] = a;
            remaining -= 1;
            misses = 0;
            tip = a;
        } else {
            misses += 1;
            // A whole turn without an ear: impossible for a simple polygon (module doc),
            // kept as a refusal rather than a loop.
            if misses > remaining {
                return None;
            }
            tip = c;
        }
    }
    out.push([prev[tip], tip, next[tip]]);
    Some(out)
}

/// Whether the corner `b` between `a` and `c` is an ear: it turns strictly with the
/// polygon, and no other remaining corner lies in the closed triangle `a b c`.
fn is_ear(q: &[Point2], next: &[usize], a: usize, b: usize, c: usize, winding: Sign) -> bool {
    if orient2d(q[a], q[b], q[c]) != winding {
        return false;
    }
    let against = winding.reversed();
    let mut j = next[c];
    while j != a {
        let p = q[j];
        let outside = orient2d(q[a], q[b], p) == against
            || orient2d(q[b], q[c], p) == against
            || orient2d(q[c], q[a], p) == against;
        if !outside {
            return false;
        }
        j = next[j];
    }
    true
}

/// The orientation of a simple polygon: the turn at its lexicographically smallest
/// corner, which is never a straight angle (both neighbours lie on the same side of it,
/// and on one ray from it only if two edges overlap).
fn orientation(q: &[Point2]) -> Sign {
    let n = q.len();
    let low = (0..n)
        .min_by(|&i, &j| q[i][0].total_cmp(&q[j][0]).then(q[i][1].total_cmp(&q[j][1])))
        .unwrap_or(0);
    orient2d(q[(low + n - 1) % n], q[low], q[(low + 1) % n])
}

/// Whether the closed polygon `q` is simple: no edge of zero length, adjacent edges meet
/// only at their shared corner, and other edges do not meet at all.
fn is_simple(q: &[Point2]) -> bool {
    let n = q.len();
    let edge = |i: usize| (q[i], q[(i + 1) % n]);
    for i in 0..n {
        let (a, b) = edge(i);
        if a == b || !a.iter().chain(&b).all(|x| x.is_finite()) {
            return false;
        }
        // The turn at b back along the edge just walked: a spike overlaps the two edges.
        let c = q[(i + 2) % n];
        if orient2d(a, b, c) == Sign::Zero && same_ray(b, a, c) {
            return false;
        }
    }
    for i in 0..n {
        let (a, b) = edge(i);
        // Edges i and j are adjacent when j = i ± 1 (mod n); for a triangle all are.
        for j in i + 2..n {
            if i == 0 && j == n - 1 {
                continue;
            }
            let (c, d) = edge(j);
            if segments_meet(a, b, c, d) {
                return false;
            }
        }
    }
    true
}

/// For collinear `a`, `v`, `b` with `a ≠ v ≠ b`: whether `a` and `b` lie on the same ray
/// from `v` (decided by comparing coordinates on an axis where the line is not constant).
fn same_ray(v: Point2, a: Point2, b: Point2) -> bool {
    if a[0] != v[0] {
        (a[0] > v[0]) == (b[0] > v[0])
    } else {
        (a[1] > v[1]) == (b[1] > v[1])
    }
}

/// Whether the closed segments `ab` and `cd` share a point.
fn segments_meet(a: Point2, b: Point2, c: Point2, d: Point2) -> bool {
    let (o1, o2) = (orient2d(a, b, c), orient2d(a, b, d));
    let (o3, o4) = (orient2d(c, d, a), orient2d(c, d, b));
    if o1 != o2 && o1 != Sign::Zero && o2 != Sign::Zero && o3 != o4 && o3 != Sign::Zero && o4 != Sign::Zero {
        return true;
    }
    (o1 == Sign::Zero && within_box(a, b, c))
        || (o2 == Sign::Zero && within_box(a, b, d))
        || (o3 == Sign::Zero && within_box(c, d, a))
        || (o4 == Sign::Zero && within_box(c, d, b))
}

/// For `p` on the line `ab`: whether it lies on the closed segment.
fn within_box(a: Point2, b: Point2, p: Point2) -> bool {
    (0..2).all(|k| a[k].min(b[k]) <= p[k] && p[k] <= a[k].max(b[k]))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Twice the signed area, exact for the small integer coordinates used here.
    fn doubled_area(q: &[Point2], t: [usize; 3]) -> f64 {
        let [a, b, c] = t.map(|i| q[i]);
        (b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0])
    }

    /// Clipping `q` gives n − 2 positively oriented triangles of total doubled area
    /// `doubled` (exact for these small integer polygons).
    #[track_caller]
    fn assert_covered(q: &[Point2], doubled: f64) {
        let t = clip_simple(q).expect("simple");
        assert_eq!(t.len(), q.len() - 2);
        assert!(t.iter().all(|&t| doubled_area(q, t) > 0.0), "{t:?}");
        assert_eq!(t.iter().map(|&t| doubled_area(q, t)).sum::<f64>(), doubled);
    }

    #[test]
    fn l_shape_gives_four_positive_triangles_covering_its_area() {
        // An L of area 3 (unit squares), counter-clockwise; corner 3 is reflex.
        let q = [
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 1.0],
            [1.0, 1.0],
            [1.0, 2.0],
            [0.0, 2.0],
        ];
        assert_covered(&q, 6.0);
    }

    #[test]
    fn straight_corners_never_become_flat_triangles() {
        // A triangle with a corner in the middle of each side.
        let q = [
            [0.0, 0.0],
            [2.0, 0.0],
            [4.0, 0.0],
            [3.0, 2.0],
            [2.0, 4.0],
            [1.0, 2.0],
        ];
        assert_covered(&q, 16.0);
    }

    #[test]
    fn comb_of_many_teeth_is_clipped_into_n_minus_2_triangles_of_its_area() {
        // A comb: a base 0 ≤ y ≤ 1 of width 2t and t teeth of width 1 and height 10
        // (closed form: area 2t + 10t), counter-clockwise.
        let t = 300;
        let mut q = vec![[0.0, 0.0], [f64::from(2 * t), 0.0]];
        for k in (0..t).rev() {
            let x = f64::from(2 * k);
            q.extend([[x + 2.0, 1.0], [x + 2.0, 11.0], [x + 1.0, 11.0], [x + 1.0, 1.0]]);
        }
        // The first tooth's corner (2t, 1) is a straight angle on the right side.
        q.push([0.0, 1.0]);
        let tris = clip_simple(&q).expect("simple");
        assert_eq!(tris.len(), q.len() - 2);
        assert!(tris.iter().all(|&t| doubled_area(&q, t) > 0.0));
        assert_eq!(
            tris.iter().map(|&t| doubled_area(&q, t)).sum::<f64>(),
            2.0 * f64::from(12 * t)
        );
    }

    #[test]
    fn bow_tie_touching_and_spiky_polygons_are_not_simple() {
        let bow_tie = [[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]];
        assert!(clip_simple(&bow_tie).is_none());
        // Corner 4 touches the edge 1–2 from outside the first square.
        let touching = [
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 2.0],
            [3.0, 3.0],
            [2.0, 1.0],
            [0.0, 2.0],
        ];
        assert!(clip_simple(&touching).is_none());
        // Corner 2 turns straight back along edge 1–2.
        let spike = [[0.0, 0.0], [2.0, 0.0], [3.0, 0.0], [2.5, 0.0], [0.0, 2.0]];
        assert!(clip_simple(&spike).is_none());
        let repeated = [[0.0, 0.0], [1.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
        assert!(clip_simple(&repeated).is_none());
    }

    #[test]
    fn vertical_face_is_clipped_in_a_plane_that_keeps_it() {
        // An L in the plane x = 5: the xy and zx projections are flat.
        let l = [
            [0.0, 0.0],
            [2.0, 0.0],
            [2.0, 1.0],
            [1.0, 1.0],
            [1.0, 2.0],
            [0.0, 2.0],
        ];
        let pts: Vec<Point3> = l.iter().map(|&[u, v]| [5.0, u, v]).collect();
        let t = triangulate(&pts).expect("simple in the yz plane");
        assert_eq!(t.len(), 4);
    }
}
