//! The exact checks of disk and sphere drawings (see the [module doc](super) for why they
//! suffice), and the one flipped-face scan they and their callers share.

use super::defect::{EmbeddingDefect, MAX_LISTED};
use crate::kernel::{plane::orient2d, sphere, Point2, Point3, Sign};
use crate::mesh::cover::sphere_cover_count;
use crate::mesh::{FaceId, Topology, TopologySummary, VertexData, VertexId};
use rayon::prelude::*;

fn check_common<P: Copy>(
    topology: &Topology,
    coords: &VertexData<P>,
    finite: impl Fn(P) -> bool,
) -> Result<(), EmbeddingDefect> {
    if coords.len() != topology.vertex_count() {
        return Err(EmbeddingDefect::CountMismatch {
            given: coords.len(),
            vertices: topology.vertex_count(),
        });
    }
    for f in topology.faces() {
        if topology.face_halfedges(f).take(4).count() != 3 {
            return Err(EmbeddingDefect::NotTriangle { face: f });
        }
    }
    for (v, &p) in coords.iter() {
        if !finite(p) {
            return Err(EmbeddingDefect::NonFinite { vertex: v });
        }
    }
    Ok(())
}

fn flipped(faces: Vec<FaceId>) -> Result<(), EmbeddingDefect> {
    if faces.is_empty() {
        return Ok(());
    }
    let count = faces.len();
    let faces = faces.into_iter().take(MAX_LISTED).collect();
    Err(EmbeddingDefect::Flipped { count, faces })
}

/// Faces whose image in the plane is not counterclockwise (exact `orient2d`: clockwise or
/// degenerate), in face order. The one flipped-face scan of planar drawings.
///
/// # Complexity
/// O(F) orientation tests, in parallel (rayon).
pub fn flipped_faces_plane(topology: &Topology, uv: &VertexData<Point2>) -> Vec<FaceId> {
    flipped_faces(topology, |[a, b, c]| orient2d(uv[a], uv[b], uv[c]))
}

/// Faces whose spherical image is not positively oriented (exact `det(a, b, c)`), in face
/// order. The one flipped-face scan of sphere drawings.
///
/// # Complexity
/// O(F) orientation tests, in parallel (rayon).
pub fn flipped_faces_sphere(topology: &Topology, dirs: &VertexData<Point3>) -> Vec<FaceId> {
    flipped_faces(topology, |[a, b, c]| sphere::orient(dirs[a], dirs[b], dirs[c]))
}

fn flipped_faces(topology: &Topology, orient: impl Fn([VertexId; 3]) -> Sign + Sync) -> Vec<FaceId> {
    (0..topology.face_count() as u32)
        .into_par_iter()
        .map(FaceId)
        .filter(|&f| orient(topology.triangle(f)) != Sign::Positive)
        .collect()
}

/// Checks exactly that `uv` embeds a triangulated disk in the plane: every triangle
/// counterclockwise and the boundary polygon simple (see the module doc for why that
/// suffices).
///
/// # Errors
/// The first [`EmbeddingDefect`] found, in this order: count, non-triangle, non-finite,
/// topology, flipped faces, boundary crossing.
///
/// # Complexity
/// O(F) orientation tests, plus O(b log b + P) for the boundary of b edges: edges sorted by
/// their smallest x, and only pairs whose x-extents overlap (P of them, O(b) for a convex
/// boundary, O(b²) in the worst case) are tested with exact segment-intersection tests.
pub fn check_disk(topology: &Topology, uv: &VertexData<Point2>) -> Result<(), EmbeddingDefect> {
    check_common(topology, uv, |p| p[0].is_finite() && p[1].is_finite())?;
    let s = TopologySummary::of(topology);
    if !s.is_disk() {
        return Err(EmbeddingDefect::WrongTopology {
            euler: s.euler,
            boundary_loops: s.boundary_loops,
            components: s.components,
        });
    }
    flipped(flipped_faces_plane(topology, uv))?;
    let start = topology.vertices().find(|&v| topology.is_boundary_vertex(v));
    let Some(start) = start else {
        return Ok(());
    };
    let ring: Vec<VertexId> = topology
        .loop_from(topology.vertex_halfedge(start))
        .map(|h| topology.origin(h))
        .collect();
    let pts: Vec<Point2> = ring.iter().map(|&v| uv[v]).collect();
    simple_polygon(&pts).map_err(|(i, j)| {
        let b = ring.len();
        EmbeddingDefect::BoundaryNotSimple {
            edges: [(ring[i], ring[(i + 1) % b]), (ring[j], ring[(j + 1) % b])],
        }
    })
}

/// `Ok` when the closed polygon `pts` is simple; else the indices of two edges (edge `k`
/// runs from `pts[k]` to `pts[k + 1]`) that meet improperly.
pub fn simple_polygon(pts: &[Point2]) -> Result<(), (usize, usize)> {
    let b = pts.len();
    if b < 3 {
        return Err((0, 0));
    }
    let seg = |k: usize| (pts[k], pts[(k + 1) % b]);
    // Zero-length edges and adjacent edges folding back onto each other.
    for k in 0..b {
        let (p, q) = seg(k);
        if p == q {
            return Err((k, k));
        }
        let r = pts[(k + 2) % b];
        if orient2d(p, q, r) == Sign::Zero && (on_segment(p, q, r) || on_segment(q, r, p)) {
            return Err((k, (k + 1) % b));
        }
    }
    // Non-adjacent edges: sweep by x-extent.
    let xmin = |k: usize| pts[k][0].min(pts[(k + 1) % b][0]);
    let xmax = |k: usize| pts[k][0].max(pts[(k + 1) % b][0]);
    let mut order: Vec<usize> = (0..b).collect();
    order.sort_by(|&i, &j| xmin(i).total_cmp(&xmin(j)));
    let mut active: Vec<usize> = Vec::new();
    for &k in &order {
        let x0 = xmin(k);
        active.retain(|&a| xmax(a) >= x0);
        let (p, q) = seg(k);
        let (ylo, yhi) = (p[1].min(q[1]), p[1].max(q[1]));
        for &a in &active {
            let adjacent = (a + 1) % b == k || (k + 1) % b == a;
            if adjacent {
                continue;
            }
            let (r, s) = seg(a);
            if r[1].max(s[1]) < ylo || r[1].min(s[1]) > yhi {
                continue;
            }
            if segments_meet(p, q, r, s) {
                return Err((a.min(k), a.max(k)));
            }
        }
        active.push(k);
    }
    Ok(())
}

/// True when `r`, known to be collinear with `p q`, lies on the closed segment `p q`
/// (coordinate comparisons of input values: exact).
fn on_segment(p: Point2, q: Point2, r: Point2) -> bool {
    p[0].min(q[0]) <= r[0] && r[0] <= p[0].max(q[0]) && p[1].min(q[1]) <= r[1] && r[1] <= p[1].max(q[1])
}

/// True when the closed segments `p q` and `r s` share a point (exact).
pub fn segments_meet(p: Point2, q: Point2, r: Point2, s: Point2) -> bool {
    let d1 = orient2d(r, s, p);
    let d2 = orient2d(r, s, q);
    let d3 = orient2d(p, q, r);
    let d4 = orient2d(p, q, s);
    if d1.times(d2) == Sign::Negative && d3.times(d4) == Sign::Negative {
        return true;
    }
    (d1 == Sign::Zero && on_segment(r, s, p))
        || (d2 == Sign::Zero && on_segment(r, s, q))
        || (d3 == Sign::Zero && on_segment(p, q, r))
        || (d4 == Sign::Zero && on_segment(p, q, s))
}

/// How many random directions [`check_sphere`] tries before giving up.
pub const GENERIC_TRIES: usize = 64;

/// Checks exactly that `dirs` (non-zero directions, not necessarily unit) embed a closed
/// genus-0 triangle mesh on the sphere: every spherical triangle positively oriented and
/// one generic direction covered exactly once (see the module doc).
///
/// # Errors
/// The first [`EmbeddingDefect`]: count, non-triangle, non-finite, topology, flipped
/// faces, [`EmbeddingDefect::CoverCount`] (e.g. a double cover), or
/// [`EmbeddingDefect::NoGenericPoint`].
///
/// # Complexity
/// O(F) orientation tests, plus 3F per tried direction (one try unless a random direction
/// hits a great circle of an arc, which is practically never).
pub fn check_sphere(topology: &Topology, dirs: &VertexData<Point3>) -> Result<(), EmbeddingDefect> {
    check_common(topology, dirs, |p| p.iter().all(|x| x.is_finite()))?;
    let s = TopologySummary::of(topology);
    if !s.is_sphere() {
        return Err(EmbeddingDefect::WrongTopology {
            euler: s.euler,
            boundary_loops: s.boundary_loops,
            components: s.components,
        });
    }
    flipped(flipped_faces_sphere(topology, dirs))?;
    match sphere_cover_count(topology, dirs.values(), GENERIC_TRIES) {
        Some((1, _)) => Ok(()),
        Some((count, point)) => Err(EmbeddingDefect::CoverCount { count, point }),
        None => Err(EmbeddingDefect::NoGenericPoint { tries: GENERIC_TRIES }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_tests_are_exact_on_touching_and_collinear_cases() {
        assert!(segments_meet([0.0, 0.0], [2.0, 2.0], [0.0, 2.0], [2.0, 0.0]));
        assert!(segments_meet([0.0, 0.0], [2.0, 0.0], [1.0, 0.0], [1.0, 5.0])); // T-touch
        assert!(segments_meet([0.0, 0.0], [2.0, 0.0], [1.0, 0.0], [3.0, 0.0])); // overlap
        assert!(!segments_meet([0.0, 0.0], [2.0, 0.0], [2.5, 0.0], [3.0, 0.0]));
        let tiny = f64::from_bits(1);
        assert!(!segments_meet([0.0, 0.0], [2.0, 0.0], [1.0, tiny], [1.0, 5.0]));
    }

    #[test]
    fn polygons() {
        let square = [[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
        assert_eq!(simple_polygon(&square), Ok(()));
        let bowtie = [[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]];
        assert_eq!(simple_polygon(&bowtie), Err((0, 2)));
        let spike = [[0.0, 0.0], [2.0, 0.0], [1.0, 0.0], [1.0, 1.0]];
        assert!(simple_polygon(&spike).is_err());
        let flat = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]];
        assert!(simple_polygon(&flat).is_err());
    }
}
