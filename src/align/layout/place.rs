//! Step 4: the new directions of B's vertices.

use super::{LayoutFailure, Patch, Path};
use crate::align::rotation::angle;
use crate::align::warp::Target;
use crate::kernel::{vec, Point2, Point3};
use crate::mesh::{Topology, VertexData};
use crate::param::disk::tutte_disk;

/// The point at fraction `t` of the great arc from unit `a` to unit `b` (not antipodal).
fn slerp(a: Point3, b: Point3, t: f64) -> Point3 {
    let w = angle(a, b);
    let s = w.sin();
    if s <= 1e-300 {
        return vec::normalize(vec::lerp(a, b, t));
    }
    vec::normalize(vec::add(
        vec::scale(a, ((1.0 - t) * w).sin() / s),
        vec::scale(b, (t * w).sin() / s),
    ))
}

/// The gnomonic chart of a triangle of T: the plane tangent at `c`, the direction of the
/// triangle's circumcentre (the normal of the plane through its corners), so every point
/// of the spherical triangle has `x · c ≥` the corners' common height, which is positive
/// for a positive triangle. Great arcs map to straight segments.
struct Chart {
    c: Point3,
    e1: Point3,
    e2: Point3,
}

impl Chart {
    fn new(a: Point3, b: Point3, c: Point3) -> Option<Chart> {
        let n = vec::normalize(vec::cross(vec::sub(b, a), vec::sub(c, a)));
        let e1 = vec::normalize(vec::sub(a, vec::scale(n, vec::dot(a, n))));
        let e2 = vec::cross(n, e1);
        let ok = [a, b, c].iter().all(|&p| vec::dot(p, n) > 0.0)
            && vec::norm(e1) > 0.5
            && n.iter().chain(&e2).all(|x| x.is_finite());
        ok.then_some(Chart { c: n, e1, e2 })
    }

    fn to_plane(&self, x: Point3) -> Point2 {
        let h = vec::dot(x, self.c);
        [vec::dot(x, self.e1) / h, vec::dot(x, self.e2) / h]
    }

    fn to_sphere(&self, p: Point2) -> Point3 {
        vec::normalize(vec::add(
            self.c,
            vec::add(vec::scale(self.e1, p[0]), vec::scale(self.e2, p[1])),
        ))
    }
}

/// The new directions: features at their targets (bitwise), path vertices on the great
/// arcs between them at the path's angle fractions (lengths from `dirs`), patch interiors
/// by Tutte in each patch's gnomonic chart. Returns the directions and the number of
/// vertices solved for.
///
/// # Errors
/// [`LayoutFailure::Solve`] when a patch's chart or solve fails.
pub(super) fn place(
    topology: &Topology,
    dirs: &VertexData<Point3>,
    targets: &[Target],
    paths: &[Path],
    patches: &[Patch],
) -> Result<(VertexData<Point3>, usize), LayoutFailure> {
    let unit_cur: Vec<Point3> = dirs.values().iter().map(|&d| vec::normalize(d)).collect();
    let unit_q: Vec<Point3> = targets.iter().map(|t| vec::normalize(t.direction)).collect();
    let mut out: Vec<Point3> = unit_cur.clone();
    // Per interior path vertex, its path.
    let mut on_path: Vec<Option<usize>> = vec![None; topology.vertex_count()];
    for (p, path) in paths.iter().enumerate() {
        let v = &path.vertices;
        let mut cum = vec![0.0; v.len()];
        for i in 1..v.len() {
            cum[i] = cum[i - 1] + angle(unit_cur[v[i - 1].index()], unit_cur[v[i].index()]);
        }
        let total = cum[v.len() - 1];
        let (qa, qb) = (unit_q[path.ends[0] as usize], unit_q[path.ends[1] as usize]);
        for i in 1..v.len() - 1 {
            let t = if total > 0.0 {
                cum[i] / total
            } else {
                i as f64 / (v.len() - 1) as f64
            };
            out[v[i].index()] = slerp(qa, qb, t);
            on_path[v[i].index()] = Some(p);
        }
    }
    let mut feature_of = vec![u32::MAX; topology.vertex_count()];
    for (i, t) in targets.iter().enumerate() {
        feature_of[t.vertex.index()] = i as u32;
        out[t.vertex.index()] = t.direction;
    }
    let mut solved = 0;
    for patch in patches {
        let lines = patch.corners.map(|i| targets[i as usize].line);
        let fail = LayoutFailure::Solve { lines };
        let [a, b, c] = patch.corners.map(|i| unit_q[i as usize]);
        let chart = Chart::new(a, b, c).ok_or(fail)?;
        let sub = topology.submesh(&patch.faces).map_err(|_| fail)?;
        let st = &sub.topology;
        if st.vertices().all(|w| st.is_boundary_vertex(w)) {
            continue;
        }
        let corner_plane = |i: u32| chart.to_plane(unit_q[i as usize]);
        let mut fixed: VertexData<Option<Point2>> = VertexData::filled(st.vertex_count(), None);
        for w in st.vertices() {
            if !st.is_boundary_vertex(w) {
                continue;
            }
            let old = sub.vertices.to_old(w).ok_or(fail)?;
            let f = feature_of[old.index()];
            let p = if f != u32::MAX {
                corner_plane(f)
            } else {
                let pi = on_path[old.index()].ok_or(fail)?;
                // On the segment between the side's corners, where the arc point
                // projects to.
                let [x, y] = paths[pi].ends.map(corner_plane);
                let pr = chart.to_plane(out[old.index()]);
                let d = [y[0] - x[0], y[1] - x[1]];
                let s = ((pr[0] - x[0]) * d[0] + (pr[1] - x[1]) * d[1]) / (d[0] * d[0] + d[1] * d[1]);
                vec::lerp2(x, y, s.clamp(0.0, 1.0))
            };
            fixed.values_mut()[w.index()] = Some(p);
        }
        let uv = tutte_disk(st, &fixed).map_err(|_| fail)?;
        for w in st.vertices() {
            if st.is_boundary_vertex(w) {
                continue;
            }
            let old = sub.vertices.to_old(w).ok_or(fail)?;
            let x = chart.to_sphere(uv[w]);
            if !x.iter().all(|v| v.is_finite()) {
                return Err(fail);
            }
            out[old.index()] = x;
            solved += 1;
        }
    }
    Ok((VertexData::from_vec(out), solved))
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::plane::orient2d;

    #[test]
    fn the_chart_maps_great_arcs_to_segments_and_back() {
        let [a, b, c] = [[1.0, 0.2, 0.1], [0.1, 1.0, -0.2], [0.3, 0.1, 1.0]].map(vec::normalize);
        let chart = Chart::new(a, b, c).expect("positive triangle");
        let (pa, pb) = (chart.to_plane(a), chart.to_plane(b));
        for t in [0.1, 0.37, 0.5, 0.9] {
            let x = slerp(a, b, t);
            let px = chart.to_plane(x);
            // Collinear up to rounding: the area over the squared length is tiny.
            let cross = (pb[0] - pa[0]) * (px[1] - pa[1]) - (pb[1] - pa[1]) * (px[0] - pa[0]);
            let len2 = (pb[0] - pa[0]).powi(2) + (pb[1] - pa[1]).powi(2);
            assert!(cross.abs() < 1e-13 * len2, "{cross}");
            let back = chart.to_sphere(px);
            assert!(vec::norm(vec::sub(back, x)) < 1e-14);
        }
        // The chart keeps orientation: a counterclockwise triangle stays so.
        let pc = chart.to_plane(c);
        assert!(orient2d(pa, pb, pc).is_positive());
        // A clockwise triangle has no chart.
        assert!(Chart::new(a, c, b).is_none());
    }
}
