//! Step 2: one path of B's edges per edge of T.

use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};

use super::{FeatureGraph, LayoutFailure};
use crate::align::rotation::angle;
use crate::align::warp::Target;
use crate::embed::Rings;
use crate::kernel::{vec, Point3};
use crate::mesh::{Topology, VertexData, VertexId};

/// A path of B between two corners.
#[derive(Clone, Debug, PartialEq)]
pub struct Path {
    /// The corners (indices into the targets) at its ends: `vertices` runs from
    /// `ends[0]`'s vertex to `ends[1]`'s.
    pub ends: [u32; 2],
    /// Its vertices, ends included.
    pub vertices: Vec<VertexId>,
}

/// A Dijkstra queue entry, smallest distance first.
#[derive(Clone, Copy, PartialEq)]
struct Entry(f64, u32);

impl Eq for Entry {}

impl Ord for Entry {
    fn cmp(&self, other: &Self) -> Ordering {
        other.0.total_cmp(&self.0).then_with(|| other.1.cmp(&self.1))
    }
}

impl PartialOrd for Entry {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}

/// The state of path tracing: which vertices are taken and where each traced path leaves
/// each of its features.
struct Tracer<'a> {
    rings: &'a Rings,
    unit: &'a [Point3],
    targets: &'a [Target],
    graph: &'a FeatureGraph,
    /// Features and interior vertices of traced paths.
    blocked: Vec<bool>,
    /// (feature, neighbour in T) → the vertex of B after the feature on their path.
    exit: HashMap<(u32, u32), u32>,
    /// Per vertex of B, how many interior vertices of traced paths (their first and
    /// last excepted) it is next to.
    touching: Vec<u32>,
    /// The mean angle of B's edges: lengths are angles in this unit.
    mean_angle: f64,
}

/// Extra length of an edge into a vertex next to a traced path (in mean edge angles):
/// paths that touch cut the free region between them apart, which blocks later paths.
const CROWD: f64 = 10.0;

impl Tracer<'_> {
    fn vertex(&self, f: u32) -> u32 {
        self.targets[f as usize].vertex.0
    }

    /// The neighbours of corner `f`'s vertex (counterclockwise) through which a path to
    /// `g` may leave: strictly between the exits of the traced paths that come before and
    /// after `g` in T's rotation at `f` (anywhere when none is traced), leaving on either
    /// side as many neighbours as untraced paths must still leave there.
    fn sector(&self, f: u32, g: u32) -> Vec<u32> {
        let rot = &self.graph.rotation[f as usize];
        let ring = self.rings.ring(self.vertex(f) as usize);
        let k = rot.len();
        let Some(pos) = rot.iter().position(|&x| x == g) else {
            return Vec::new();
        };
        let exit_of = |h: u32| self.exit.get(&(f, h)).copied();
        let lo = (1..k).find_map(|d| exit_of(rot[(pos + k - d) % k]).map(|e| (d - 1, e)));
        let hi = (1..k).find_map(|d| exit_of(rot[(pos + d) % k]).map(|e| (d - 1, e)));
        match (lo, hi) {
            (Some((before, lo)), Some((after, hi))) => spare_between(ring, (lo, before), (hi, after)),
            _ => ring.to_vec(),
        }
    }

    /// The neighbours of corners other than `f` and `g` that a path between `f` and `g`
    /// must leave alone. A vertex of the path next to a corner h puts the edge to h into
    /// one of the two patches beside the path, so h must be one of their third corners
    /// (the corners opposite (f, g) in T): the neighbours of every other corner are
    /// taken. Next to an opposite corner h, the path runs through the angle of the
    /// triangle (f, g, h) at h, so it may use h's neighbours only there, between the
    /// traced paths of h around that angle, leaving on either side as many neighbours as
    /// h's untraced paths on that side need.
    fn reserved(&self, f: u32, g: u32) -> Vec<bool> {
        let mut out = vec![false; self.blocked.len()];
        let rot_f = &self.graph.rotation[f as usize];
        let kf = rot_f.len();
        let opposite: Vec<u32> = match rot_f.iter().position(|&x| x == g) {
            Some(i) => vec![rot_f[(i + kf - 1) % kf], rot_f[(i + 1) % kf]],
            None => Vec::new(),
        };
        for h in 0..self.targets.len() as u32 {
            if h == f || h == g {
                continue;
            }
            let ring = self.rings.ring(self.vertex(h) as usize);
            let allowed = if opposite.contains(&h) {
                self.angle_slots(h, f, g)
            } else {
                Vec::new()
            };
            for &w in ring {
                if !allowed.contains(&w) {
                    out[w as usize] = true;
                }
            }
        }
        out
    }

    /// The neighbours of corner `h` that a path between `f` and `g` (both neighbours of
    /// `h` in T, forming a triangle with it) may pass through; see [`Self::reserved`].
    fn angle_slots(&self, h: u32, f: u32, g: u32) -> Vec<u32> {
        let rot = &self.graph.rotation[h as usize];
        let ring = self.rings.ring(self.vertex(h) as usize);
        let k = rot.len();
        let (Some(i_f), Some(i_g)) = (rot.iter().position(|&x| x == f), rot.iter().position(|&x| x == g))
        else {
            return Vec::new();
        };
        // The triangle's angle at h runs from x to the next neighbour y, counterclockwise.
        let (ix, iy) = if rot[(i_f + 1) % k] == g {
            (i_f, i_g)
        } else {
            (i_g, i_f)
        };
        let traced = |i: usize| self.exit.get(&(h, rot[i])).copied();
        // Nearest traced paths at or before x and at or after y, and the untraced
        // paths between them and the angle.
        let lo = (0..k).find_map(|d| traced((ix + k - d) % k).map(|e| (d, e)));
        let hi = (0..k).find_map(|d| traced((iy + d) % k).map(|e| (d, e)));
        match (lo, hi) {
            (Some((before, lo)), Some((after, hi))) => spare_between(ring, (lo, before), (hi, after)),
            // No path of h traced yet: a spare neighbour is needed.
            _ if ring.len() > k => ring.to_vec(),
            _ => Vec::new(),
        }
    }

    /// Traces the path of T's edge (f, g) and records it; see the module doc.
    fn trace(&mut self, f: u32, g: u32) -> Result<Path, LayoutFailure> {
        let no_path = || LayoutFailure::NoPath {
            lines: [self.targets[f as usize].line, self.targets[g as usize].line],
        };
        let (vf, vg) = (self.vertex(f), self.vertex(g));
        let from_f = self.sector(f, g);
        let into_g = self.sector(g, f);
        let ring_f = self.rings.ring(vf as usize);
        let ring_g = self.rings.ring(vg as usize);
        let vertices: Vec<u32> = if ring_f.contains(&vg) {
            // Joined by an edge of B: any other path would leave that edge inside a
            // patch as a dividing edge.
            if !(from_f.contains(&vg) && into_g.contains(&vf)) {
                return Err(no_path());
            }
            vec![vf, vg]
        } else {
            let mut path = self.dijkstra(f, g, &from_f, &into_g).ok_or_else(no_path)?;
            remove_chords(self.rings, &mut path);
            path
        };
        let m = vertices.len();
        for &v in &vertices[1..m - 1] {
            self.blocked[v as usize] = true;
            if v != vertices[1] && v != vertices[m - 2] {
                for &w in self.rings.ring(v as usize) {
                    self.touching[w as usize] += 1;
                }
            }
        }
        debug_assert!(ring_f.contains(&vertices[1]) && ring_g.contains(&vertices[m - 2]));
        self.exit.insert((f, g), vertices[1]);
        self.exit.insert((g, f), vertices[m - 2]);
        Ok(Path {
            ends: [f, g],
            vertices: vertices.into_iter().map(VertexId).collect(),
        })
    }

    /// Shortest path from corner `f` to corner `g` that leaves `f` through `starts`,
    /// enters `g` from `ends`, avoids blocked and reserved vertices and touches the
    /// neighbourhoods of `f` and `g` only at its first and last interior vertex.
    fn dijkstra(&self, f: u32, g: u32, starts: &[u32], ends: &[u32]) -> Option<Vec<u32>> {
        let (vf, vg) = (self.vertex(f), self.vertex(g));
        let n = self.blocked.len();
        let mut near_f = vec![false; n];
        let mut near_g = vec![false; n];
        let mut end_ok = vec![false; n];
        for &w in self.rings.ring(vf as usize) {
            near_f[w as usize] = true;
        }
        for &w in self.rings.ring(vg as usize) {
            near_g[w as usize] = true;
        }
        for &w in ends {
            end_ok[w as usize] = true;
        }
        let len = |a: u32, b: u32| {
            let crowd = if self.touching[b as usize] > 0 { CROWD } else { 0.0 };
            crowd + angle(self.unit[a as usize], self.unit[b as usize]) / self.mean_angle
        };
        let reserved = self.reserved(f, g);
        let mut dist = vec![f64::INFINITY; n];
        let mut prev = vec![u32::MAX; n];
        let mut heap = BinaryHeap::new();
        for &s in starts {
            let su = s as usize;
            if self.blocked[su] || (near_g[su] && !end_ok[su]) || reserved[su] {
                continue;
            }
            dist[su] = len(vf, s);
            heap.push(Entry(dist[su], s));
        }
        let mut best: Option<(f64, u32)> = None;
        while let Some(Entry(d, u)) = heap.pop() {
            let uu = u as usize;
            if d > dist[uu] {
                continue;
            }
            if best.is_some_and(|(b, _)| d >= b) {
                break;
            }
            if near_g[uu] {
                // An admissible last vertex (others near g are never queued): the path
                // ends here.
                let total = d + len(u, vg);
                if best.is_none_or(|(b, _)| total < b) {
                    best = Some((total, u));
                }
                continue;
            }
            for &w in self.rings.ring(uu) {
                let wu = w as usize;
                if self.blocked[wu] || near_f[wu] || (near_g[wu] && !end_ok[wu]) || reserved[wu] {
                    continue;
                }
                let nd = d + len(u, w);
                if nd < dist[wu] {
                    dist[wu] = nd;
                    prev[wu] = u;
                    heap.push(Entry(nd, w));
                }
            }
        }
        let (_, t) = best?;
        let mut path = vec![vg, t];
        let mut v = t;
        while prev[v as usize] != u32::MAX {
            v = prev[v as usize];
            path.push(v);
        }
        path.push(vf);
        path.reverse();
        Some(path)
    }
}

/// Short-cuts every chord of a path between two interior vertices (a shortest path has
/// none, up to ties in rounding), so that no edge of B joins two of its vertices except
/// its own edges. The first and last interior vertices are kept.
fn remove_chords(rings: &Rings, path: &mut Vec<u32>) {
    let m = path.len();
    if m <= 4 {
        return;
    }
    let index: HashMap<u32, usize> = path.iter().enumerate().map(|(i, &v)| (v, i)).collect();
    let mut out = vec![path[0]];
    let mut i = 1;
    while i < m - 1 {
        out.push(path[i]);
        let far = rings
            .ring(path[i] as usize)
            .iter()
            .filter_map(|w| index.get(w).copied())
            .filter(|&j| j > i + 1 && j < m - 1)
            .max();
        i = far.unwrap_or(i + 1);
    }
    out.push(path[m - 1]);
    *path = out;
}

/// The paths of B for the edges of T, indexed like [`FeatureGraph::edges`]; see the
/// module doc. `dirs` (an embedding of `topology`) give the lengths.
///
/// # Errors
/// [`LayoutFailure::AdjacentNotInT`], [`LayoutFailure::NoPath`].
pub(super) fn trace_paths(
    topology: &Topology,
    dirs: &VertexData<Point3>,
    targets: &[Target],
    graph: &FeatureGraph,
) -> Result<Vec<Path>, LayoutFailure> {
    let n = topology.vertex_count();
    let rings = Rings::new(topology);
    let unit: Vec<Point3> = dirs.values().iter().map(|&d| vec::normalize(d)).collect();
    let mut feature_of = vec![u32::MAX; n];
    for (i, t) in targets.iter().enumerate() {
        feature_of[t.vertex.index()] = i as u32;
    }
    // Features adjacent in B must be neighbours in T.
    for (i, t) in targets.iter().enumerate() {
        for &w in rings.ring(t.vertex.index()) {
            let j = feature_of[w as usize];
            if j != u32::MAX && graph.edge(i as u32, j).is_none() {
                return Err(LayoutFailure::AdjacentNotInT {
                    lines: [t.line, targets[j as usize].line],
                });
            }
        }
    }
    // First priorities: corners joined by an edge of B (that edge is their only possible
    // path), then by the angle between them in B.
    let length = |e: &[u32; 2]| {
        angle(
            unit[targets[e[0] as usize].vertex.index()],
            unit[targets[e[1] as usize].vertex.index()],
        )
    };
    let direct = |e: &[u32; 2]| {
        rings
            .ring(targets[e[0] as usize].vertex.index())
            .contains(&targets[e[1] as usize].vertex.0)
    };
    let mut priority: Vec<usize> = (0..graph.edges.len()).collect();
    priority.sort_by(|&a, &b| {
        let (ea, eb) = (&graph.edges[a], &graph.edges[b]);
        direct(eb)
            .cmp(&direct(ea))
            .then(length(ea).total_cmp(&length(eb)))
            .then(a.cmp(&b))
    });
    let directs = priority.iter().filter(|&&e| direct(&graph.edges[e])).count();
    let mean_angle = {
        let (mut sum, mut k) = (0.0, 0usize);
        for e in topology.edges() {
            let h = e.halfedge();
            sum += angle(unit[topology.origin(h).index()], unit[topology.target(h).index()]);
            k += 1;
        }
        if k > 0 && sum > 0.0 {
            sum / k as f64
        } else {
            1.0
        }
    };
    let mut last = LayoutFailure::NoPath { lines: [0, 0] };
    for _ in 0..MAX_ATTEMPTS {
        let mut tracer = Tracer {
            rings: &rings,
            unit: &unit,
            targets,
            graph,
            blocked: vec![false; n],
            exit: HashMap::new(),
            touching: vec![0; n],
            mean_angle,
        };
        for t in targets {
            tracer.blocked[t.vertex.index()] = true;
        }
        match tracer.trace_all(&spanning_tree_first(graph, &priority)) {
            Ok(paths) => return Ok(paths),
            Err((e, failure)) => {
                // Promote the edge that failed (behind the forced direct edges) and
                // start again, unless it failed in front already: then only the direct
                // edges were in its way and no order helps.
                last = failure;
                match priority.iter().position(|&x| x == e) {
                    Some(k) if k > directs => {
                        let x = priority.remove(k);
                        priority.insert(directs, x);
                    }
                    _ => break,
                }
            }
        }
    }
    Err(last)
}

/// Restarts of `trace_paths`, each with the edge that failed last moved to the front.
pub const MAX_ATTEMPTS: usize = 40;

/// The edges of T in tracing order: a spanning tree by Kruskal over `priority` (so
/// that no path closes a cycle before every corner is reached), then the others, both
/// in priority order.
fn spanning_tree_first(graph: &FeatureGraph, priority: &[usize]) -> Vec<usize> {
    let n = graph.rotation.len();
    let mut root: Vec<usize> = (0..n).collect();
    fn find(root: &mut [usize], mut x: usize) -> usize {
        while root[x] != x {
            root[x] = root[root[x]];
            x = root[x];
        }
        x
    }
    let (mut tree, mut rest) = (Vec::new(), Vec::new());
    for &e in priority {
        let [a, b] = graph.edges[e];
        let (ra, rb) = (find(&mut root, a as usize), find(&mut root, b as usize));
        if ra == rb {
            rest.push(e);
        } else {
            root[ra] = rb;
            tree.push(e);
        }
    }
    tree.extend(rest);
    tree
}

impl Tracer<'_> {
    /// Traces the edges of T in `order`; on failure, the edge that failed and why.
    fn trace_all(&mut self, order: &[usize]) -> Result<Vec<Path>, (usize, LayoutFailure)> {
        let mut paths: Vec<Option<Path>> = vec![None; self.graph.edges.len()];
        for &e in order {
            let [a, b] = self.graph.edges[e];
            paths[e] = Some(self.trace(a, b).map_err(|f| (e, f))?);
        }
        Ok(paths.into_iter().flatten().collect())
    }
}

/// The vertices of `path` from feature `from` to the other end.
pub(super) fn directed(path: &Path, from: u32) -> Vec<VertexId> {
    if path.ends[0] == from {
        path.vertices.clone()
    } else {
        path.vertices.iter().rev().copied().collect()
    }
}

/// The neighbours in `ring` strictly between `lo` and `hi` (counterclockwise), less
/// `before` of them next to `lo` and `after` next to `hi`, which untraced paths on those
/// sides will need; empty when `lo` or `hi` is not in the ring or the room is too small
/// for one more path.
fn spare_between(ring: &[u32], (lo, before): (u32, usize), (hi, after): (u32, usize)) -> Vec<u32> {
    let (Some(ilo), Some(ihi)) = (
        ring.iter().position(|&w| w == lo),
        ring.iter().position(|&w| w == hi),
    ) else {
        return Vec::new();
    };
    let d = ring.len();
    let mut between = Vec::new();
    let mut i = (ilo + 1) % d;
    while i != ihi {
        between.push(ring[i]);
        i = (i + 1) % d;
    }
    if between.len() < before + after + 1 {
        return Vec::new();
    }
    between[before..between.len() - after].to_vec()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn chords_of_a_path_are_cut() {
        // A strip of triangles: 0-1-2-3-4 along the bottom, 5-6-7-8-9 along the top.
        let mut faces = Vec::new();
        for i in 0..4u32 {
            faces.push([i, i + 1, i + 5]);
            faces.push([i + 1, i + 6, i + 5]);
        }
        // Close it into a sphere with two fans (apexes 10 and 11).
        for i in 0..4u32 {
            faces.push([i + 1, i, 10]);
            faces.push([i + 5, i + 6, 11]);
        }
        faces.push([0, 5, 10]);
        faces.push([5, 11, 10]);
        faces.push([4, 10, 9]);
        faces.push([9, 10, 11]);
        let t = Topology::from_triangles(12, &faces).expect("sphere");
        let rings = Rings::new(&t);
        // 0 → 5 → 6 → 1 → 2: 5 and 1 are joined by an edge, a chord that skips 6.
        let mut path = vec![0, 5, 6, 1, 2];
        remove_chords(&rings, &mut path);
        assert_eq!(path, vec![0, 5, 1, 2]);
        let mut short = vec![0, 5, 6, 1];
        remove_chords(&rings, &mut short);
        assert_eq!(short, vec![0, 5, 6, 1], "first and last interior vertices stay");
    }
}
