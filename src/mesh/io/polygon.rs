//! Triangulation of polygon faces: a fan where it is faithful, ear clipping elsewhere.
//!
//! A fan `(c0, ci, ci+1)` triangulates a polygon correctly exactly when the polygon is
//! planar and convex, and no fan triangle is degenerate. Faces arrive before all
//! positions may be known (PLY may list faces first, OBJ may refer forward), so the fan
//! is emitted at once (it is purely combinatorial) and the geometric check runs in
//! [`FaceSink::finish`], when every position has been read. A polygon the fan does not
//! fit is then, under [`FacePolicy::Triangulate`], cut by exact ear clipping
//! ([`super::ear_clip`]) into as many triangles as the fan had, which take the fan's
//! places (so triangle numbering is the same either way), or refused under
//! [`FacePolicy::Strict`].

use super::{ear_clip, IoError, Location};
use crate::kernel::plane::orient2d;
use crate::kernel::space::orient3d;
use crate::kernel::{Point2, Point3, Sign};
use std::fmt;

/// What is wrong with a polygon that fan triangulation refuses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PolygonDefect {
    /// Not all corners lie on one plane.
    NonPlanar,
    /// Planar, but not convex (a reflex corner, or the boundary winds more than once).
    NonConvex,
    /// A fan triangle would have zero area (three collinear corners including the first).
    Degenerate,
}

impl fmt::Display for PolygonDefect {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            PolygonDefect::NonPlanar => "non-planar",
            PolygonDefect::NonConvex => "non-convex",
            PolygonDefect::Degenerate => "degenerate (a fan triangle would have zero area)",
        })
    }
}

/// What a reader does with a polygon face that is not convex and planar (so that a fan
/// from its first corner would not triangulate it faithfully).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum FacePolicy {
    /// Triangulate it by exact ear clipping in an axis projection where it is a simple
    /// polygon; refuse it ([`IoError::NotSimplePolygon`]) only when there is none. Convex
    /// planar faces keep their fan either way.
    #[default]
    Triangulate,
    /// Refuse it ([`IoError::Polygon`]): only convex planar polygons are read.
    Strict,
}

/// A polygon of more than three corners whose fan still has to be checked.
struct Pending {
    face: usize,
    at: Location,
    start: usize,
    len: usize,
    /// Index of its first fan triangle.
    first_triangle: usize,
}

/// Collects faces as triangles, fanning polygons and remembering them for the check.
#[derive(Default)]
pub(crate) struct FaceSink {
    pub triangles: Vec<[u32; 3]>,
    pending: Vec<Pending>,
    corners: Vec<u32>,
    sorted: Vec<u32>,
    faces: usize,
    policy: FacePolicy,
}

impl FaceSink {
    pub fn with_capacity(triangles: usize, policy: FacePolicy) -> Self {
        FaceSink {
            triangles: Vec::with_capacity(triangles),
            policy,
            ..FaceSink::default()
        }
    }

    /// Number of faces pushed so far.
    pub fn face_count(&self) -> usize {
        self.faces
    }

    /// Adds one face of at least three corners (callers reject shorter ones with their own
    /// located error).
    ///
    /// # Errors
    /// [`IoError::RepeatedCorner`] for a face that lists a vertex twice.
    #[inline]
    pub fn push(&mut self, corners: &[u32], at: Location) -> Result<(), IoError> {
        debug_assert!(corners.len() >= 3);
        if let Some(vertex) = self.repeated(corners) {
            return Err(IoError::RepeatedCorner {
                face: self.faces,
                at,
                vertex,
            });
        }
        if let [a, b, c] = *corners {
            self.triangles.push([a, b, c]);
        } else if let Some((&first, rest)) = corners.split_first() {
            let first_triangle = self.triangles.len();
            for w in rest.windows(2) {
                self.triangles.push([first, w[0], w[1]]);
            }
            self.pending.push(Pending {
                face: self.faces,
                at,
                start: self.corners.len(),
                len: corners.len(),
                first_triangle,
            });
            self.corners.extend_from_slice(corners);
        }
        self.faces += 1;
        Ok(())
    }

    /// A vertex `corners` lists more than once, if any (sorting keeps huge polygons
    /// O(n log n)).
    #[inline]
    fn repeated(&mut self, corners: &[u32]) -> Option<u32> {
        if let [a, b, c] = *corners {
            return if a == b || a == c {
                Some(a)
            } else {
                (b == c).then_some(b)
            };
        }
        self.sorted.clear();
        self.sorted.extend_from_slice(corners);
        self.sorted.sort_unstable();
        self.sorted.windows(2).find(|w| w[0] == w[1]).map(|w| w[0])
    }

    /// Checks every fanned polygon against the final positions, ear-clips (or, if strict,
    /// refuses) those the fan does not fit, and returns the triangles with the number of
    /// faces that were ear-clipped.
    ///
    /// A polygon with an index out of range or a non-finite corner is not judged here: the mesh builder reports those with its own typed error.
    ///
    /// # Errors
    /// For the first offending polygon in file order: [`IoError::Polygon`] (strict) for
    /// one that is not convex and planar, [`IoError::NotSimplePolygon`] for one that is
    /// simple in no axis projection.
    pub fn finish(mut self, positions: &[Point3]) -> Result<(Vec<[u32; 3]>, usize), IoError> {
        let mut clipped = 0usize;
        let mut pts: Vec<Point3> = Vec::new();
        for p in &self.pending {
            let corners = &self.corners[p.start..p.start + p.len];
            pts.clear();
            for &c in corners {
                match positions.get(c as usize) {
                    Some(q) if q.iter().all(|x| x.is_finite()) => pts.push(*q),
                    _ => break,
                }
            }
            if pts.len() != corners.len() {
                continue;
            }
            let Some(defect) = fan_defect(&pts) else {
                continue;
            };
            if self.policy == FacePolicy::Strict {
                return Err(IoError::Polygon {
                    face: p.face,
                    at: p.at,
                    corners: p.len,
                    defect,
                });
            }
            let Some(ears) = ear_clip::triangulate(&pts) else {
                return Err(IoError::NotSimplePolygon {
                    face: p.face,
                    at: p.at,
                    corners: p.len,
                });
            };
            let slots = &mut self.triangles[p.first_triangle..p.first_triangle + p.len - 2];
            for (slot, ear) in slots.iter_mut().zip(ears) {
                *slot = ear.map(|k| corners[k]);
            }
            clipped += 1;
        }
        Ok((self.triangles, clipped))
    }
}

/// Why the fan from `pts[0]` does not triangulate the polygon `pts` (at least three
/// finite points), or `None` if it does. Exact: every decision is a kernel predicate.
///
/// With `s` the orientation of the first fan triangle in a projection where it is not
/// degenerate, the fan is faithful iff (1) every corner lies on the plane of that
/// triangle; in the projection (2) every fan triangle `(q0, qi, qi+1)` has orientation
/// `s` and (3) every corner `qi` lies strictly on the `s` side of the line `q0 q1` —
/// together these make the corners angularly sorted around `q0` within a half-turn, so
/// the polygon is star-shaped from `q0` and simple — and (4) no corner turns against `s`
/// (collinear corners are allowed), which makes the simple polygon convex. The
/// projection drops one coordinate; since it does not flatten the first fan triangle, it
/// maps the polygon's plane bijectively and preserves (or reverses) all orientations.
pub(crate) fn fan_defect(pts: &[Point3]) -> Option<PolygonDefect> {
    let n = pts.len();
    if n < 3 {
        return Some(PolygonDefect::Degenerate);
    }
    let (a, b, c) = (pts[0], pts[1], pts[2]);
    // (1) Planarity; fails only when a, b, c are collinear, which (2) reports.
    let axes = [(0usize, 1usize), (1, 2), (2, 0)];
    let proj = |p: Point3, (i, j): (usize, usize)| -> Point2 { [p[i], p[j]] };
    let Some(&ax) = axes
        .iter()
        .find(|&&ax| orient2d(proj(a, ax), proj(b, ax), proj(c, ax)) != Sign::Zero)
    else {
        return Some(PolygonDefect::Degenerate);
    };
    if pts[3..].iter().any(|&d| orient3d(a, b, c, d) != Sign::Zero) {
        return Some(PolygonDefect::NonPlanar);
    }
    let q: Vec<Point2> = pts.iter().map(|&p| proj(p, ax)).collect();
    let s = orient2d(q[0], q[1], q[2]);
    // (2) Fan triangles all of orientation s.
    for i in 2..n - 1 {
        match orient2d(q[0], q[i], q[i + 1]) {
            Sign::Zero => return Some(PolygonDefect::Degenerate),
            t if t != s => return Some(PolygonDefect::NonConvex),
            _ => {}
        }
    }
    // (3) All corners on the s side of q0 q1.
    for &qi in &q[3..] {
        if orient2d(q[0], q[1], qi) != s {
            return Some(PolygonDefect::NonConvex);
        }
    }
    // (4) No reflex corner.
    for i in 0..n {
        let prev = q[(i + n - 1) % n];
        let next = q[(i + 1) % n];
        if orient2d(prev, q[i], next) == s.reversed() {
            return Some(PolygonDefect::NonConvex);
        }
    }
    None
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lift(p: &[[f64; 2]]) -> Vec<Point3> {
        // A tilted plane z = x + 2y, so no axis projection is trivial.
        p.iter().map(|&[x, y]| [x, y, x + 2.0 * y]).collect()
    }

    #[test]
    fn convex_polygons_pass_in_both_orientations() {
        let square = lift(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        assert_eq!(fan_defect(&square), None);
        let mut rev = square.clone();
        rev.reverse();
        assert_eq!(fan_defect(&rev), None);
        let pentagon = lift(&[[0.0, 0.0], [2.0, 0.0], [3.0, 1.0], [1.0, 3.0], [-1.0, 1.0]]);
        assert_eq!(fan_defect(&pentagon), None);
    }

    #[test]
    fn reflex_corner_is_refused() {
        // Arrow head: corner 2 is reflex.
        let arrow = lift(&[[0.0, 0.0], [2.0, 1.0], [0.5, 1.0], [2.0, 3.0]]);
        assert_eq!(fan_defect(&arrow), Some(PolygonDefect::NonConvex));
        // Reflex corner 2 while every fan triangle is still positive: only the corner test sees it.
        let dart = lift(&[[0.0, 0.0], [4.0, 0.0], [2.0, 1.0], [4.0, 4.0], [0.0, 4.0]]);
        assert_eq!(fan_defect(&dart), Some(PolygonDefect::NonConvex));
    }

    #[test]
    fn pentagram_is_refused() {
        // A star pentagon: every corner turns the same way, but it winds twice.
        let mut pts = Vec::new();
        for k in [0, 2, 4, 1, 3] {
            let t = std::f64::consts::FRAC_PI_2 + f64::from(k) * 2.0 * std::f64::consts::PI / 5.0;
            // On the plane z = x, which is exactly planar for any coordinates.
            pts.push([t.cos(), t.sin(), t.cos()]);
        }
        assert_eq!(fan_defect(&pts), Some(PolygonDefect::NonConvex));
    }

    #[test]
    fn lifted_corner_is_non_planar() {
        let mut q = lift(&[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
        q[3][2] = f64::from_bits(q[3][2].to_bits() + 1); // one ulp off the plane
        assert_eq!(fan_defect(&q), Some(PolygonDefect::NonPlanar));
    }

    #[test]
    fn collinear_corner_off_the_apex_is_allowed_but_zero_fan_triangle_is_not() {
        // Midpoint on the edge 1–2: the fan triangles are all proper.
        let ok = lift(&[[0.0, 0.0], [2.0, 0.0], [2.0, 1.0], [2.0, 2.0], [0.0, 2.0]]);
        assert_eq!(fan_defect(&ok), None);
        // Midpoint on the edge 0–1: the first fan triangle is flat.
        let flat = lift(&[[0.0, 0.0], [1.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]);
        assert_eq!(fan_defect(&flat), Some(PolygonDefect::Degenerate));
    }

    #[test]
    fn vertical_plane_uses_another_projection() {
        // The plane x = 1: the xy projection is flat, the yz one is not.
        let q = vec![[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [1.0, 1.0, 1.0], [1.0, 0.0, 1.0]];
        assert_eq!(fan_defect(&q), None);
    }
}
