//! Local refinement of B for the patch [`super::layout`]: more edges at a crowded feature.
//!
//! Every path of the layout leaves a feature by its own edge of B, so a feature with fewer
//! edges than it has neighbours in the feature triangulation T cannot be laid out
//! ([`super::LayoutFailure::CrowdedFeature`]). Splitting an edge of the feature's *link*
//! (an edge opposite it in one of its triangles) at its midpoint gives the feature one
//! more neighbour and changes nothing else about the surface: the midpoint of an edge of
//! a flat triangle lies on the surface, so B's shape is the same, only finer. On the
//! sphere the new vertex goes to the arc midpoint, and the result is accepted only if it
//! passes the exact [`check_sphere`].
//!
//! Old vertices keep their ids; new ones are appended, each recorded as a [`Split`] so
//! that any per-vertex data of B (its 3-D positions) can follow ([`Split::midpoints`]).

use super::rotation::angle;
use crate::embed::check_sphere;
use crate::kernel::{vec, Point3};
use crate::mesh::{Topology, VertexData, VertexId};

/// A vertex added at the midpoint of the edge between `ends`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Split {
    /// The new vertex.
    pub vertex: VertexId,
    /// The ends of the edge it split (vertices that existed before it).
    pub ends: [VertexId; 2],
}

impl Split {
    /// Per-vertex data extended to the split vertices by the midpoints of their ends (in
    /// the order of `splits`, whose vertices must be numbered on from `data`'s end).
    pub fn midpoints(data: &VertexData<Point3>, splits: &[Split]) -> VertexData<Point3> {
        let mut out = data.values().to_vec();
        for s in splits {
            debug_assert_eq!(s.vertex.index(), out.len());
            let [p, q] = s.ends.map(|v| out[v.index()]);
            out.push(vec::lerp(p, q, 0.5));
        }
        VertexData::from_vec(out)
    }
}

/// Splits `count` edges of the link of `v`, longest on the sphere first, so that `v` gets
/// `count` more edges. Returns the refined topology, its directions and the splits, or
/// `None` if `v` has fewer link edges than `count`, the triangles are not a closed mesh,
/// or the refined directions are not a sphere embedding (exact check).
///
/// # Complexity
/// O(count · F) to find the triangles of each edge, O(F) to rebuild and check.
pub fn split_link_edges(
    topology: &Topology,
    dirs: &VertexData<Point3>,
    v: VertexId,
    count: usize,
) -> Option<(Topology, VertexData<Point3>, Vec<Split>)> {
    let unit = |x: VertexId| vec::normalize(dirs[x]);
    let mut link: Vec<[VertexId; 2]> = topology
        .faces_around(v)
        .map(|f| {
            let [a, b, c] = topology.triangle(f);
            match v {
                _ if v == a => [b, c],
                _ if v == b => [c, a],
                _ => [a, b],
            }
        })
        .collect();
    if link.len() < count {
        return None;
    }
    link.sort_by(|x, y| angle(unit(y[0]), unit(y[1])).total_cmp(&angle(unit(x[0]), unit(x[1]))));
    let mut triangles = topology.triangles();
    let mut directions = dirs.values().to_vec();
    let mut splits = Vec::with_capacity(count);
    for &[p, q] in &link[..count] {
        let m = VertexId(directions.len() as u32);
        let mid = vec::normalize(vec::add(unit(p), unit(q)));
        if !mid.iter().all(|x| x.is_finite()) {
            return None;
        }
        directions.push(mid);
        // Each of the edge's two triangles (p, q, r), in its own rotation, becomes
        // (p, m, r) and (m, q, r).
        let mut added = Vec::with_capacity(2);
        for t in triangles.iter_mut() {
            for k in 0..3 {
                let (x, y, r) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
                if [x, y] == [p.0, q.0] || [x, y] == [q.0, p.0] {
                    *t = [x, m.0, r];
                    added.push([m.0, y, r]);
                    break;
                }
            }
        }
        if added.len() != 2 {
            return None;
        }
        triangles.extend(added);
        splits.push(Split {
            vertex: m,
            ends: [p, q],
        });
    }
    let refined = Topology::from_triangles(directions.len(), &triangles).ok()?;
    let directions = VertexData::from_vec(directions);
    check_sphere(&refined, &directions).ok()?;
    Some((refined, directions, splits))
}
