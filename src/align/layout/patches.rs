//! Step 3: B's faces between the paths, one disk per triangle of T.

use super::paths::directed;
use super::{FeatureGraph, LayoutFailure, Path};
use crate::align::warp::Target;
use crate::mesh::{FaceId, HalfedgeId, Topology, VertexId};

/// One patch: B's faces inside a triangle of T.
#[derive(Clone, Debug, PartialEq)]
pub struct Patch {
    /// The triangle of T (corner indices, counterclockwise).
    pub corners: [u32; 3],
    /// B's faces.
    pub faces: Vec<FaceId>,
}

/// The patches of B cut by `paths` (one per triangle of T, in T's face order), checked:
/// every path separates the two patches of T's triangles beside its edge, and every patch
/// is a disk whose boundary is exactly its three paths. Also checks that no edge of B off
/// the paths joins two vertices of one side.
///
/// # Errors
/// [`LayoutFailure::NotAPath`], [`LayoutFailure::BadPatch`], [`LayoutFailure::DividingEdge`].
pub(super) fn patches(
    topology: &Topology,
    targets: &[Target],
    graph: &FeatureGraph,
    paths: &[Path],
) -> Result<Vec<Patch>, LayoutFailure> {
    let line = |i: u32| targets[i as usize].line;
    let bad = |t: &[u32; 3]| LayoutFailure::BadPatch { lines: t.map(line) };
    if paths.len() != graph.edges.len() {
        return Err(bad(&graph.faces[0]));
    }
    for (path, e) in paths.iter().zip(&graph.edges) {
        let mut ends = path.ends;
        ends.sort_unstable();
        let v = &path.vertices;
        if ends != *e
            || v.len() < 2
            || v.iter().any(|w| w.index() >= topology.vertex_count())
            || v[0] != targets[path.ends[0] as usize].vertex
            || v[v.len() - 1] != targets[path.ends[1] as usize].vertex
        {
            return Err(LayoutFailure::NotAPath {
                lines: path.ends.map(line),
            });
        }
    }
    // Path edges and the side of every interior path vertex.
    let mut on_path = vec![usize::MAX; topology.edge_count()];
    let mut side = vec![usize::MAX; topology.vertex_count()];
    let mut feature_of = vec![u32::MAX; topology.vertex_count()];
    for (i, t) in targets.iter().enumerate() {
        feature_of[t.vertex.index()] = i as u32;
    }
    for (p, path) in paths.iter().enumerate() {
        for w in path.vertices.windows(2) {
            let h = topology
                .find_halfedge(w[0], w[1])
                .ok_or(LayoutFailure::NotAPath {
                    lines: path.ends.map(line),
                })?;
            on_path[h.edge().index()] = p;
        }
        for &v in &path.vertices[1..path.vertices.len() - 1] {
            side[v.index()] = p;
        }
    }
    // Regions: faces connected across edges off the paths.
    let mut region = vec![usize::MAX; topology.face_count()];
    let mut regions: Vec<Vec<FaceId>> = Vec::new();
    for f0 in topology.faces() {
        if region[f0.index()] != usize::MAX {
            continue;
        }
        let r = regions.len();
        region[f0.index()] = r;
        let mut stack = vec![f0];
        let mut faces = Vec::new();
        while let Some(f) = stack.pop() {
            faces.push(f);
            for h in topology.face_halfedges(f) {
                if on_path[h.edge().index()] != usize::MAX {
                    continue;
                }
                let g = topology.face(h.twin());
                if g.is_some() && region[g.index()] == usize::MAX {
                    region[g.index()] = r;
                    stack.push(g);
                }
            }
        }
        regions.push(faces);
    }
    if regions.len() != graph.faces.len() {
        return Err(bad(&graph.faces[0]));
    }
    // The face of B left of the first edge of the directed side (x, y).
    let left_of = |x: u32, y: u32| -> Option<FaceId> {
        let e = graph.edge(x, y)?;
        let d = directed(&paths[e], x);
        let h: HalfedgeId = topology.find_halfedge(d[0], d[1])?;
        Some(topology.face(h))
    };
    let mut owner = vec![usize::MAX; regions.len()];
    let mut out = Vec::with_capacity(graph.faces.len());
    for (ti, t) in graph.faces.iter().enumerate() {
        let [a, b, c] = *t;
        let mut r = usize::MAX;
        for (x, y) in [(a, b), (b, c), (c, a)] {
            let f = left_of(x, y).ok_or_else(|| bad(t))?;
            let rf = region[f.index()];
            if r != usize::MAX && rf != r {
                return Err(bad(t));
            }
            r = rf;
        }
        if owner[r] != usize::MAX {
            return Err(bad(t));
        }
        owner[r] = ti;
        // A disk bounded by exactly the three sides.
        let faces = regions[r].clone();
        let sub = topology.submesh(&faces).map_err(|_| bad(t))?;
        if !sub.topology.is_disk() {
            return Err(bad(t));
        }
        let sides: Vec<usize> = [(a, b), (b, c), (c, a)]
            .iter()
            .filter_map(|&(x, y)| graph.edge(x, y))
            .collect();
        let expected: usize = sides.iter().map(|&e| paths[e].vertices.len() - 1).sum();
        let mut boundary = 0;
        for h in sub.topology.halfedges() {
            if !sub.topology.is_boundary_halfedge(h) {
                continue;
            }
            boundary += 1;
            let (u, v) = (sub.topology.origin(h), sub.topology.target(h));
            let (Some(u), Some(v)) = (sub.vertices.to_old(u), sub.vertices.to_old(v)) else {
                return Err(bad(t));
            };
            let on = topology.find_halfedge(u, v).map(|g| on_path[g.edge().index()]);
            if !on.is_some_and(|p| sides.contains(&p)) {
                return Err(bad(t));
            }
        }
        if boundary != expected {
            return Err(bad(t));
        }
        out.push(Patch { corners: *t, faces });
    }
    // No dividing edges: an edge off the paths must not join two vertices of one side.
    let sides_of = |v: VertexId| -> Vec<usize> {
        let f = feature_of[v.index()];
        if f != u32::MAX {
            graph.rotation[f as usize]
                .iter()
                .filter_map(|&g| graph.edge(f, g))
                .collect()
        } else if side[v.index()] != usize::MAX {
            vec![side[v.index()]]
        } else {
            Vec::new()
        }
    };
    for e in topology.edges() {
        if on_path[e.index()] != usize::MAX {
            continue;
        }
        let h = e.halfedge();
        let (su, sv) = (sides_of(topology.origin(h)), sides_of(topology.target(h)));
        if let Some(&p) = su.iter().find(|p| sv.contains(p)) {
            return Err(LayoutFailure::DividingEdge {
                lines: paths[p].ends.map(line),
            });
        }
    }
    Ok(out)
}
