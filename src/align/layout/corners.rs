//! Step 1: the corners (features and auxiliary ones) and T, their triangulation.

use std::collections::HashMap;

use super::{check_input, LayoutFailure};
use crate::align::hull::convex_hull;
use crate::align::rotation::angle;
use crate::align::warp::Target;
use crate::embed::check_sphere;
use crate::kernel::sphere::orient;
use crate::kernel::{vec, Point3, Sign};
use crate::mesh::{Topology, VertexData, VertexId};

/// T: a triangulation of the corners (features and auxiliary ones), over their indices.
#[derive(Clone, Debug, PartialEq)]
pub struct FeatureGraph {
    /// Counterclockwise triangles.
    pub faces: Vec<[u32; 3]>,
    /// Edges `[i, j]` with `i < j`, in the topology's edge order.
    pub edges: Vec<[u32; 2]>,
    /// Per corner, its neighbours in T, counterclockwise.
    pub rotation: Vec<Vec<u32>>,
}

impl FeatureGraph {
    /// The index in [`Self::edges`] of the edge between corners `i` and `j`.
    pub fn edge(&self, i: u32, j: u32) -> Option<usize> {
        let key = [i.min(j), i.max(j)];
        self.edges.iter().position(|&e| e == key)
    }
}

/// The hull of `q`'s directions as triangles over indices into `q`.
fn hull_faces(q: &[Point3]) -> Result<Vec<[u32; 3]>, LayoutFailure> {
    let n = q.len();
    if n < 4 {
        return Err(LayoutFailure::TooFewFeatures { features: n });
    }
    if q.iter()
        .any(|p| !p.iter().all(|x| x.is_finite()) || *p == [0.0; 3])
    {
        return Err(LayoutFailure::DegenerateHull);
    }
    let unit: Vec<Point3> = q.iter().map(|&p| vec::normalize(p)).collect();
    convex_hull(&unit).ok_or(LayoutFailure::DegenerateHull)
}

/// T for the triangles `faces` over the directions `q`, checked to be an exact sphere
/// embedding (the hull is built on rounded unit vectors; the signs that count are the
/// stored directions').
fn graph_of(q: &[Point3], faces: Vec<[u32; 3]>) -> Result<FeatureGraph, LayoutFailure> {
    let n = q.len();
    if faces.iter().flatten().any(|&v| v as usize >= n)
        || faces
            .iter()
            .any(|t| orient(q[t[0] as usize], q[t[1] as usize], q[t[2] as usize]) != Sign::Positive)
    {
        return Err(LayoutFailure::DegenerateHull);
    }
    let topo = Topology::from_triangles(n, &faces).map_err(|_| LayoutFailure::DegenerateHull)?;
    check_sphere(&topo, &VertexData::from_vec(q.to_vec())).map_err(|_| LayoutFailure::DegenerateHull)?;
    let rotation = topo
        .vertices()
        .map(|v| topo.neighbors(v).map(|w| w.0).collect())
        .collect();
    let edges = topo
        .edges()
        .map(|e| {
            let h = e.halfedge();
            let (a, b) = (topo.origin(h).0, topo.target(h).0);
            [a.min(b), a.max(b)]
        })
        .collect();
    Ok(FeatureGraph {
        faces,
        edges,
        rotation,
    })
}

/// Flips edges of the triangulation `faces` of the directions `q` until every vertex `v`
/// has at most `limit[v]` neighbours; false if no admissible flip is left first. A flip
/// of edge (f, g) between (f, g, x) and (g, f, y) makes (f, y, x) and (y, g, x), and is
/// admissible when both are positive (exact), x and y are not joined yet and stay within
/// their limits. Positive triangles over the same quadrilateral keep T an embedding.
fn reduce_degrees(q: &[Point3], faces: &mut [[u32; 3]], limit: &[usize]) -> bool {
    let n = q.len();
    for _ in 0..4 * faces.len() {
        let mut degree = vec![0usize; n];
        // Directed edge → (face, index of its origin in the face).
        let mut side: HashMap<(u32, u32), (usize, usize)> = HashMap::new();
        for (fi, t) in faces.iter().enumerate() {
            for k in 0..3 {
                degree[t[k] as usize] += 1;
                side.insert((t[k], t[(k + 1) % 3]), (fi, k));
            }
        }
        let Some(f) = (0..n).find(|&v| degree[v] > limit[v]) else {
            return true;
        };
        let f = f as u32;
        let mut best: Option<(isize, usize, usize)> = None;
        for (&(a, g), &(t1, k1)) in &side {
            if a != f {
                continue;
            }
            let Some(&(t2, k2)) = side.get(&(g, f)) else {
                continue;
            };
            let x = faces[t1][(k1 + 2) % 3];
            let y = faces[t2][(k2 + 2) % 3];
            if x == y
                || side.contains_key(&(x, y))
                || degree[x as usize] + 1 > limit[x as usize]
                || degree[y as usize] + 1 > limit[y as usize]
            {
                continue;
            }
            let (pf, pg, px, py) = (q[f as usize], q[g as usize], q[x as usize], q[y as usize]);
            if orient(pf, py, px) != Sign::Positive || orient(py, pg, px) != Sign::Positive {
                continue;
            }
            // Prefer relieving the most crowded neighbour, deterministically.
            let score = degree[g as usize] as isize - limit[g as usize] as isize;
            if best.is_none_or(|(s, b1, _)| score > s || (score == s && t1 < b1)) {
                best = Some((score, t1, t2));
            }
        }
        let Some((_, t1, t2)) = best else {
            return false;
        };
        let k1 = (0..3).find(|&k| faces[t1][k] == f).unwrap_or(0);
        let g = faces[t1][(k1 + 1) % 3];
        let x = faces[t1][(k1 + 2) % 3];
        let k2 = (0..3).find(|&k| faces[t2][k] == g).unwrap_or(0);
        let y = faces[t2][(k2 + 2) % 3];
        faces[t1] = [f, y, x];
        faces[t2] = [y, g, x];
    }
    false
}

/// The corners of the layout: the features, then auxiliary corners where A's features
/// leave the sphere uncovered, and T over all of them.
#[derive(Clone, Debug, PartialEq)]
pub struct Corners {
    /// Features first (in the given order), then auxiliary corners (line 0): a vertex of
    /// B, not a feature nor next to one, with a direction chosen far from the features.
    pub targets: Vec<Target>,
    /// How many of `targets` are features.
    pub features: usize,
    /// T over `targets`.
    pub graph: FeatureGraph,
}

/// Candidate directions of auxiliary corners (a Fibonacci lattice).
const CANDIDATES: usize = 96;
/// Auxiliary corners are more than this many edges from every other corner (when B has
/// room for it).
const AUXILIARY_GAP: usize = 3;
/// At most this many auxiliary corners.
const MAX_AUXILIARY: usize = 12;
/// Auxiliary corners are added while a candidate is farther than this (radians) from
/// every corner, so that no triangle of T comes close to a hemisphere.
const COVER_ANGLE: f64 = std::f64::consts::FRAC_PI_3;

/// The features plus auxiliary corners and their triangulation T (see the module doc).
/// Without auxiliary corners T is the hull of A's features, which does not cover the
/// sphere when they lie in one hemisphere. So, while the hull is not an embedding or
/// leaves a lattice direction farther than [`COVER_ANGLE`] from every corner, the
/// farthest one is added. Then edges of T are flipped until no feature has more
/// neighbours in T than edges in B (each of its paths needs its own first edge). Each
/// auxiliary corner gets the vertex of B nearest to its direction in `dirs` (B's current
/// directions) that has enough edges, is neither a corner nor next to one, and, if
/// possible, makes T's triangles around it positive at B's corners. Last, flips allowed
/// by A that make more of T's triangles positive at B's corners.
///
/// # Errors
/// [`LayoutFailure::TooFewFeatures`] (fewer than 4 features: nothing to lay out on),
/// [`LayoutFailure::DegenerateHull`] when no T is found, [`LayoutFailure::CrowdedFeature`]
/// when the flips cannot bring a feature's degree down to B's.
pub(super) fn corners(
    topology: &Topology,
    dirs: &VertexData<Point3>,
    targets: &[Target],
) -> Result<Corners, LayoutFailure> {
    check_input(topology, dirs, targets)?;
    if targets.len() < 4 {
        return Err(LayoutFailure::TooFewFeatures {
            features: targets.len(),
        });
    }
    let golden = std::f64::consts::PI * (3.0 - 5f64.sqrt());
    let lattice: Vec<Point3> = (0..CANDIDATES)
        .map(|i| {
            let z = 1.0 - (2 * i + 1) as f64 / CANDIDATES as f64;
            let r = (1.0 - z * z).sqrt();
            let (s, c) = (golden * i as f64).sin_cos();
            [r * c, r * s, z]
        })
        .collect();
    let mut q: Vec<Point3> = targets.iter().map(|t| t.direction).collect();
    let mut faces = loop {
        let hull = hull_faces(&q).and_then(|f| graph_of(&q, f.clone()).map(|_| f));
        let (far, gap) = lattice
            .iter()
            .map(|&x| {
                let gap = q
                    .iter()
                    .map(|&p| angle(x, vec::normalize(p)))
                    .fold(f64::INFINITY, f64::min);
                (x, gap)
            })
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .unwrap_or(([0.0, 0.0, 1.0], 0.0));
        let extra = q.len() - targets.len();
        match hull {
            Ok(f) if gap <= COVER_ANGLE || extra == MAX_AUXILIARY => break f,
            Err(e) if extra == MAX_AUXILIARY => return Err(e),
            _ => q.push(far),
        }
    };
    // Degree limits: B's degree for features, none yet for auxiliary corners.
    let limit: Vec<usize> = (0..q.len())
        .map(|i| match targets.get(i) {
            Some(t) => topology.degree(t.vertex),
            None => usize::MAX,
        })
        .collect();
    if !reduce_degrees(&q, &mut faces, &limit) {
        let mut degree = vec![0usize; q.len()];
        for &v in faces.iter().flatten() {
            degree[v as usize] += 1;
        }
        let i = (0..targets.len()).find(|&i| degree[i] > limit[i]).unwrap_or(0);
        return Err(LayoutFailure::CrowdedFeature {
            line: targets[i].line,
            vertex: targets[i].vertex.0,
            degree: limit[i],
            needed: degree[i],
        });
    }
    let graph = graph_of(&q, faces)?;
    // Vertices of B for the auxiliary corners.
    let n = topology.vertex_count();
    // Auxiliary corners keep a few edges from every corner (close corners crowd each
    // other's paths): `hops[v]`, the edge distance to the nearest corner, up to the gap.
    let mut hops = vec![usize::MAX; n];
    let take = |hops: &mut Vec<usize>, v: VertexId| {
        hops[v.index()] = 0;
        let mut ring = vec![v];
        for d in 1..=AUXILIARY_GAP {
            let mut next = Vec::new();
            for &u in &ring {
                for w in topology.neighbors(u) {
                    if hops[w.index()] > d {
                        hops[w.index()] = d;
                        next.push(w);
                    }
                }
            }
            ring = next;
        }
    };
    for t in targets {
        take(&mut hops, t.vertex);
    }
    let unit_b: Vec<Point3> = dirs.values().iter().map(|&d| vec::normalize(d)).collect();
    // Where each corner sits on B's sphere: features at their vertices; auxiliary ones at
    // their own direction until they get a vertex.
    let mut at_b: Vec<Point3> = (0..q.len())
        .map(|i| match targets.get(i) {
            Some(t) => unit_b[t.vertex.index()],
            None => vec::normalize(q[i]),
        })
        .collect();
    let mut all = targets.to_vec();
    for (i, &dir) in q.iter().enumerate().skip(targets.len()) {
        let ring = &graph.rotation[i];
        let need = ring.len();
        // Prefer a vertex where T's triangles around the corner turn the right way on
        // B's sphere too (then T's arcs drawn there do not cross), nearest to `dir`.
        let positive = |x: Point3| {
            (0..need).all(|k| {
                let (a, b) = (at_b[ring[k] as usize], at_b[ring[(k + 1) % need] as usize]);
                orient(x, a, b) == Sign::Positive
            })
        };
        let nearest = |gap: usize, ok: &dyn Fn(usize) -> bool| {
            (0..n)
                .filter(|&v| hops[v] > gap && topology.degree(VertexId(v as u32)) >= need && ok(v))
                .max_by(|&a, &b| vec::dot(unit_b[a], dir).total_cmp(&vec::dot(unit_b[b], dir)))
        };
        let v = nearest(AUXILIARY_GAP, &|v| positive(unit_b[v]))
            .or_else(|| nearest(AUXILIARY_GAP, &|_| true))
            .or_else(|| nearest(1, &|_| true))
            .ok_or(LayoutFailure::DegenerateHull)?;
        at_b[i] = unit_b[v];
        let v = VertexId(v as u32);
        take(&mut hops, v);
        all.push(Target {
            vertex: v,
            direction: dir,
            line: 0,
        });
    }
    // Flips that T allows (both new triangles positive at the targets) and that make
    // more of its triangles positive on B's sphere.
    let mut faces = graph.faces.clone();
    let limit: Vec<usize> = all.iter().map(|t| topology.degree(t.vertex)).collect();
    agree_with_b(&q, &at_b, &mut faces, &limit);
    let graph = graph_of(&q, faces)?;
    Ok(Corners {
        targets: all,
        features: targets.len(),
        graph,
    })
}

/// Flips edges of T (over targets `q`, corners at `b` on B's sphere) while a flip
/// lowers the number of triangles not positive at `b`, keeps both new triangles positive
/// at `q` (so T stays an embedding there) and every degree within `limit`.
fn agree_with_b(q: &[Point3], b: &[Point3], faces: &mut [[u32; 3]], limit: &[usize]) {
    let pos = |p: &[Point3], t: [u32; 3]| {
        orient(p[t[0] as usize], p[t[1] as usize], p[t[2] as usize]) == Sign::Positive
    };
    for _ in 0..4 * faces.len() {
        let mut degree = vec![0usize; q.len()];
        let mut side: HashMap<(u32, u32), usize> = HashMap::new();
        for (fi, t) in faces.iter().enumerate() {
            for k in 0..3 {
                degree[t[k] as usize] += 1;
                side.insert((t[k], t[(k + 1) % 3]), fi);
            }
        }
        // (first face, second face, their replacements, triangles made positive on B)
        type Flip = (usize, usize, [[u32; 3]; 2], i32);
        let mut best: Option<Flip> = None;
        for (t1, t) in faces.iter().enumerate() {
            for k in 0..3 {
                let (f, g, x) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
                let Some(&t2) = side.get(&(g, f)) else {
                    continue;
                };
                if t2 < t1 {
                    continue; // each edge once
                }
                let u = faces[t2];
                let Some(y) = u.iter().copied().find(|&v| v != f && v != g) else {
                    continue;
                };
                if x == y
                    || side.contains_key(&(x, y))
                    || degree[x as usize] + 1 > limit[x as usize]
                    || degree[y as usize] + 1 > limit[y as usize]
                {
                    continue;
                }
                let (n1, n2) = ([f, y, x], [y, g, x]);
                if !pos(q, n1) || !pos(q, n2) {
                    continue;
                }
                let bad = |a: [u32; 3], c: [u32; 3]| i32::from(!pos(b, a)) + i32::from(!pos(b, c));
                let gain = bad(*t, u) - bad(n1, n2);
                if gain > 0 && best.is_none_or(|(_, _, _, g0)| gain > g0) {
                    best = Some((t1, t2, [n1, n2], gain));
                }
            }
        }
        let Some((t1, t2, [n1, n2], _)) = best else {
            return;
        };
        faces[t1] = n1;
        faces[t2] = n2;
    }
}
