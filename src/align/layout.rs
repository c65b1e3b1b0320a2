//! Feature alignment by construction: a patch layout (after Praun, Sweldens and Schröder,
//! "Consistent mesh parameterizations", 2001), tried before the iterative [`super::warp`].
//!
//! Why: the warp moves features by small guarded steps, and on real meshes whose features
//! must travel far (or sit a few edges apart on B's sphere) those steps flip triangles of
//! the features' own stars and stall. The layout builds the result in one go instead:
//! 1. `corners`: T, a triangulation of A's feature directions that is an exact sphere
//!    embedding (every triangle positive by [`orient`], cover count 1), so each of its
//!    spherical triangles is less than a hemisphere and they tile the sphere. It starts
//!    as the convex hull; when the features leave part of the sphere uncovered (all in
//!    one hemisphere, as axis-extreme vertices of `stereo` embeddings are), auxiliary
//!    corners are added there, each at a free vertex of B. Edges are then flipped (where
//!    A allows) so that no feature needs more paths than it has edges in B, and so that
//!    as many triangles as possible also turn the right way at B's corners: then T's arcs
//!    drawn on B's sphere hardly cross, and paths along them hardly compete.
//! 2. `trace_paths`: for every edge of T a path of B's edges between its corners,
//!    vertex-disjoint from the others, through no other corner, leaving and entering its
//!    corners between the right neighbouring paths (so the cyclic order around each
//!    corner is T's), with room left there for the paths still to come. Dijkstra on B's
//!    edge graph, lengths the angles between B's directions (pulled toward A's features
//!    by a least-squares linear map, or, when that fails, by a smooth interpolant that
//!    puts each feature on its target, or part of the way toward it; only as guidance),
//!    longer next to traced paths; a
//!    spanning tree of T first, then the edges that close faces; on failure the failing
//!    edge goes first and tracing restarts. A path meets its own corners only with its
//!    end edges and has no chords, so no patch gets a *dividing edge* (an edge of B
//!    joining two vertices of one side), which would make the Tutte solve degenerate.
//! 3. `patches`: B's faces between the paths, one disk per triangle of T, bounded by
//!    exactly its three paths (checked).
//! 4. `place`: corners go to their targets (features bitwise), path vertices onto the
//!    great arcs between them (spaced by the path's angle fractions), and each patch's
//!    interior by a Tutte embedding in the gnomonic image of its triangle (great arcs map
//!    to straight segments, so the boundary is a convex triangle), mapped back.
//!
//! B's connectivity is never changed, so when no such paths are found (B too coarse
//! around a feature, B's features adjacent where T forbids it, or an arrangement of B's
//! features far from A's, e.g. mirrored, where the paths must wind around each other)
//! the layout fails with a [`LayoutFailure`] and [`super::align`] falls back to the warp.
//! The result is accepted only if it passes the exact [`check_sphere`]; then a few
//! guarded relaxation sweeps with the features pinned improve the triangles' shapes.

use std::cmp::Ordering;
use std::collections::{BinaryHeap, HashMap};

use super::hull::convex_hull;
use super::rotation::angle;
use super::warp::Target;
use crate::embed::Rings;
use crate::embed::{check_sphere, flipped_faces_sphere};
use crate::kernel::sphere::orient;
use crate::kernel::{vec, Point2, Point3, Sign};
use crate::mesh::{FaceId, HalfedgeId, Topology, VertexData, VertexId};
use crate::param::disk::tutte_disk;
use crate::param::sphere::{relax_sphere_embedded, RelaxOptions};

/// Options of [`layout`].
#[derive(Clone, Debug, PartialEq)]
pub struct LayoutOptions {
    /// Guarded relaxation sweeps of the non-feature vertices after the layout (0: none).
    pub relax_sweeps: usize,
}

impl Default for LayoutOptions {
    fn default() -> Self {
        LayoutOptions { relax_sweeps: 10 }
    }
}

/// What [`layout`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct LayoutReport {
    /// Corners added to the features (see `corners`).
    pub auxiliary_corners: usize,
    /// Paths traced (edges of T).
    pub paths: usize,
    /// Patches (triangles of T).
    pub patches: usize,
    /// Vertices of B on paths, features excluded.
    pub path_vertices: usize,
    /// Vertices of B placed by a Tutte solve (patch interiors).
    pub interior_vertices: usize,
    /// Relaxation sweeps run after the layout.
    pub relax_sweeps: usize,
    /// The guide under which the paths were found (see [`plan`]).
    pub guide: Guide,
}

/// The geometry of B in which [`plan`] measured the paths that worked.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Guide {
    /// B's directions under the least-squares linear map toward A's features.
    LinearFit,
    /// B's directions as given.
    #[default]
    Own,
    /// The interpolant that puts every feature on its target.
    Interpolant,
    /// B's directions moved the fraction `t` of the way toward the interpolant.
    TowardInterpolant {
        /// The fraction (one of [`PARTIAL_GUIDES`]).
        t: f64,
    },
}

/// Why the layout did not apply or failed. Lines are the features file's; line 0 is an
/// auxiliary corner (see `corners`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, thiserror::Error)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum LayoutFailure {
    /// The targets or directions do not fit B (a vertex out of range or used twice, a
    /// direction count other than B's vertex count).
    #[error("the targets or directions do not fit mesh B")]
    BadInput,
    /// Fewer than four features: no triangulation of the sphere.
    #[error("{features} features, the layout needs at least 4")]
    TooFewFeatures {
        /// Number of features.
        features: usize,
    },
    /// The hull of A's features is not an exact sphere embedding (the origin is not
    /// strictly inside it, a feature is not a hull corner, or a triangle is degenerate).
    #[error("the convex hull of A's features does not triangulate the sphere")]
    DegenerateHull,
    /// A feature with fewer edges in B than neighbours in T (after flips): its paths
    /// cannot all leave it.
    #[error("the feature on line {line} has {degree} edges in B but needs {needed}")]
    CrowdedFeature {
        /// Its line.
        line: usize,
        /// Its vertex of B (lines need not be distinct in pairs made in code).
        vertex: u32,
        /// Its degree in B.
        degree: usize,
        /// Its degree in T.
        needed: usize,
    },
    /// Two features joined by an edge of B whose targets are not joined in T: the edge
    /// would cross T's paths.
    #[error("features on lines {lines:?} are adjacent in B but not neighbours in the feature triangulation")]
    AdjacentNotInT {
        /// The two features' lines.
        lines: [usize; 2],
    },
    /// No path of B between two features that respects the paths already traced.
    #[error("no path in B between the corners on lines {lines:?} (0: auxiliary) in the required order")]
    NoPath {
        /// The two features' lines.
        lines: [usize; 2],
    },
    /// A given path is not made of B's edges.
    #[error("the path between the corners on lines {lines:?} is not made of edges of B")]
    NotAPath {
        /// The two features' lines.
        lines: [usize; 2],
    },
    /// The paths do not cut B into one disk per triangle of T.
    #[error("the paths do not cut B into a disk for the triangle of corners on lines {lines:?}")]
    BadPatch {
        /// The triangle's features' lines.
        lines: [usize; 3],
    },
    /// An edge of B joins two vertices of the same side of a patch.
    #[error("an edge of B joins two vertices of the path between the corners on lines {lines:?}")]
    DividingEdge {
        /// The side's features' lines.
        lines: [usize; 2],
    },
    /// The Tutte solve of a patch failed.
    #[error("the Tutte solve of the patch of the corners on lines {lines:?} failed")]
    Solve {
        /// The triangle's features' lines.
        lines: [usize; 3],
    },
    /// The constructed directions are not an exact sphere embedding (rounding in
    /// slivers).
    #[error("the layout is not an exact embedding ({flipped} triangles not positive)")]
    NotAnEmbedding {
        /// Triangles not positively oriented (0: the cover count failed).
        flipped: usize,
    },
}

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

/// A path of B between two corners.
#[derive(Clone, Debug, PartialEq)]
pub struct Path {
    /// The corners (indices into the targets) at its ends: `vertices` runs from
    /// `ends[0]`'s vertex to `ends[1]`'s.
    pub ends: [u32; 2],
    /// Its vertices, ends included.
    pub vertices: Vec<VertexId>,
}

/// One patch: B's faces inside a triangle of T.
#[derive(Clone, Debug, PartialEq)]
pub struct Patch {
    /// The triangle of T (corner indices, counterclockwise).
    pub corners: [u32; 3],
    /// B's faces.
    pub faces: Vec<FaceId>,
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
fn corners(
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
fn trace_paths(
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

/// How far B's directions are moved toward the interpolating guide in the last guides
/// [`plan`] tries (1 is the interpolating guide itself, tried before these).
pub const PARTIAL_GUIDES: [f64; 2] = [0.5, 0.25];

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
fn directed(path: &Path, from: u32) -> Vec<VertexId> {
    if path.ends[0] == from {
        path.vertices.clone()
    } else {
        path.vertices.iter().rev().copied().collect()
    }
}

/// The patches of B cut by `paths` (one per triangle of T, in T's face order), checked:
/// every path separates the two patches of T's triangles beside its edge, and every patch
/// is a disk whose boundary is exactly its three paths. Also checks that no edge of B off
/// the paths joins two vertices of one side.
///
/// # Errors
/// [`LayoutFailure::NotAPath`], [`LayoutFailure::BadPatch`], [`LayoutFailure::DividingEdge`].
fn patches(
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
fn place(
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

/// The map x ↦ N x / |N x| with N the linear least-squares fit N b̂ᵢ ≈ âᵢ from B's unit
/// feature directions `from` to A's `to`, if N is orientation preserving (det > 0) and
/// sends every feature into its target's hemisphere. For invertible N this is a
/// homeomorphism of the sphere with 9 degrees of freedom against the rotation's 3, so it
/// can pull B's features much closer to A's arrangement; the layout uses it only as
/// guidance (path lengths, auxiliary corners), never for its result.
fn guide_map(from: &[Point3], to: &[Point3]) -> Option<[[f64; 3]; 3]> {
    if from.len() < 4 || from.len() != to.len() {
        return None;
    }
    let mut ab = nalgebra::Matrix3::<f64>::zeros();
    let mut bb = nalgebra::Matrix3::<f64>::zeros();
    for (&b, &a) in from.iter().zip(to) {
        let (b, a) = (vec::normalize(b), vec::normalize(a));
        let (vb, va) = (nalgebra::Vector3::from(b), nalgebra::Vector3::from(a));
        ab += va * vb.transpose();
        bb += vb * vb.transpose();
    }
    let n = ab * bb.try_inverse()?;
    let m = [
        [n[(0, 0)], n[(0, 1)], n[(0, 2)]],
        [n[(1, 0)], n[(1, 1)], n[(1, 2)]],
        [n[(2, 0)], n[(2, 1)], n[(2, 2)]],
    ];
    let apply = |p: Point3| [vec::dot(m[0], p), vec::dot(m[1], p), vec::dot(m[2], p)];
    let det = n.determinant();
    let ok = det > 0.0
        && det.is_finite()
        && m.iter().flatten().all(|x| x.is_finite())
        && from.iter().zip(to).all(|(&b, &a)| vec::dot(apply(b), a) > 0.0);
    ok.then_some(m)
}

/// The map x ↦ f(x̂) / |f(x̂)| with f the polyharmonic interpolant (φ(r) = r, plus an
/// affine part) of B's unit feature directions `from` onto A's `to`: every feature lands
/// on its target, and f is smooth and as little bent as interpolation allows in
/// between. Where features must travel far and in different directions, no linear map
/// comes close, and paths measured in B's own geometry (or the linear map's) wind around
/// each other; in this guide T's arcs are short again. It need not be injective: it only
/// measures path lengths. `None` when the features are coplanar (the affine part is not
/// determined) or the map degenerates (a vertex sent to 0 or a non-finite value, or a
/// feature more than 1e-9 rad from its target).
fn interpolating_guide(
    dirs: &VertexData<Point3>,
    from: &[Point3],
    to: &[Point3],
) -> Option<VertexData<Point3>> {
    let k = from.len();
    if k < 4 || k != to.len() {
        return None;
    }
    let (b, a): (Vec<Point3>, Vec<Point3>) = (
        from.iter().map(|&x| vec::normalize(x)).collect(),
        to.iter().map(|&x| vec::normalize(x)).collect(),
    );
    // [Φ P; Pᵀ 0] [w; c] = [A; 0] with Φᵢⱼ = |b̂ᵢ − b̂ⱼ|, P = [1 b̂ᵢᵀ].
    let m = k + 4;
    let mut sys = nalgebra::DMatrix::<f64>::zeros(m, m);
    let mut rhs = nalgebra::DMatrix::<f64>::zeros(m, 3);
    for i in 0..k {
        for j in 0..k {
            sys[(i, j)] = vec::norm(vec::sub(b[i], b[j]));
        }
        let p = [1.0, b[i][0], b[i][1], b[i][2]];
        for (c, &x) in p.iter().enumerate() {
            sys[(i, k + c)] = x;
            sys[(k + c, i)] = x;
        }
        for c in 0..3 {
            rhs[(i, c)] = a[i][c];
        }
    }
    let coef = sys.lu().solve(&rhs)?;
    if coef.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let row = |r: usize| [coef[(r, 0)], coef[(r, 1)], coef[(r, 2)]];
    let map = |x: Point3| -> Option<Point3> {
        let mut y = row(k);
        for (c, &xc) in x.iter().enumerate() {
            y = vec::add(y, vec::scale(row(k + 1 + c), xc));
        }
        for (i, &bi) in b.iter().enumerate() {
            y = vec::add(y, vec::scale(row(i), vec::norm(vec::sub(x, bi))));
        }
        let n = vec::norm(y);
        (n > 1e-9 && n.is_finite()).then(|| vec::scale(y, 1.0 / n))
    };
    // A nearly singular system solves to large, finite nonsense: the interpolation
    // itself is the test.
    if b.iter()
        .zip(&a)
        .any(|(&bi, &ai)| map(bi).is_none_or(|y| angle(y, ai) > 1e-9))
    {
        return None;
    }
    dirs.values()
        .iter()
        .map(|&d| map(vec::normalize(d)))
        .collect::<Option<Vec<_>>>()
        .map(VertexData::from_vec)
}

/// [`LayoutFailure::BadInput`] unless `dirs` has one direction per vertex of B and the
/// targets are distinct vertices of B.
fn check_input(
    topology: &Topology,
    dirs: &VertexData<Point3>,
    targets: &[Target],
) -> Result<(), LayoutFailure> {
    let n = topology.vertex_count();
    let mut seen = vec![false; n];
    for t in targets {
        match seen.get_mut(t.vertex.index()) {
            Some(s) if !*s => *s = true,
            _ => return Err(LayoutFailure::BadInput),
        }
    }
    if dirs.len() != n {
        return Err(LayoutFailure::BadInput);
    }
    Ok(())
}

/// A constructed layout, before relaxation.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// The corners and T.
    pub corners: Corners,
    /// One path per edge of T, indexed like its edges.
    pub paths: Vec<Path>,
    /// One patch per triangle of T.
    pub patches: Vec<Patch>,
    /// B's new directions: an exact sphere embedding with the features bitwise on
    /// their targets.
    pub directions: VertexData<Point3>,
    /// Vertices placed by a Tutte solve.
    pub interior_vertices: usize,
    /// The guide the paths were measured in.
    pub guide: Guide,
}

/// Steps 1 to 4 of the module doc, checked exactly: first with B's directions `dirs`
/// pulled toward A's feature arrangement by the least-squares linear map (when it
/// preserves orientation), then, if that fails, with `dirs` as they are, and last with
/// the interpolating guide, which puts every feature on its target (for features that
/// travel far and in different directions), and with `dirs` moved part of the way toward
/// it ([`PARTIAL_GUIDES`]).
///
/// # Errors
/// The first attempt's [`LayoutFailure`].
///
/// # Complexity
/// Up to five constructions; one that fails costs at most [`MAX_ATTEMPTS`] tracings.
pub fn plan(
    topology: &Topology,
    dirs: &VertexData<Point3>,
    targets: &[Target],
) -> Result<Plan, LayoutFailure> {
    check_input(topology, dirs, targets)?;
    let from: Vec<Point3> = targets.iter().map(|t| dirs[t.vertex]).collect();
    let to: Vec<Point3> = targets.iter().map(|t| t.direction).collect();
    let mut guides = Vec::with_capacity(3 + PARTIAL_GUIDES.len());
    if let Some(m) = guide_map(&from, &to) {
        let fit = dirs.map(|&p| vec::normalize([vec::dot(m[0], p), vec::dot(m[1], p), vec::dot(m[2], p)]));
        guides.push((Guide::LinearFit, fit));
    }
    guides.push((Guide::Own, dirs.clone()));
    if let Some(g) = interpolating_guide(dirs, &from, &to) {
        // Part of the way there too: which guide lets every path through depends on B's
        // finer geometry (measured on the shared meshes: each of these adds pairs the
        // others miss), and a failed one costs only its tracing.
        let partial: Vec<(Guide, VertexData<Point3>)> = PARTIAL_GUIDES
            .iter()
            .map(|&t| {
                let mix = dirs.values().iter().zip(g.values());
                let moved = mix.map(|(&d, &x)| {
                    vec::normalize(vec::add(vec::scale(vec::normalize(d), 1.0 - t), vec::scale(x, t)))
                });
                (
                    Guide::TowardInterpolant { t },
                    VertexData::from_vec(moved.collect()),
                )
            })
            .collect();
        guides.push((Guide::Interpolant, g));
        guides.extend(partial);
    }
    let mut first_failure = None;
    for (kind, guide) in &guides {
        match construct(topology, guide, *kind, targets) {
            Ok(plan) => return Ok(plan),
            Err(e) => {
                first_failure.get_or_insert(e);
            }
        }
    }
    Err(first_failure.unwrap_or(LayoutFailure::DegenerateHull))
}

/// The steps with `guide` (of the given kind) as B's geometry.
fn construct(
    topology: &Topology,
    guide: &VertexData<Point3>,
    kind: Guide,
    targets: &[Target],
) -> Result<Plan, LayoutFailure> {
    let corners = corners(topology, guide, targets)?;
    let paths = trace_paths(topology, guide, &corners.targets, &corners.graph)?;
    let patches = patches(topology, &corners.targets, &corners.graph, &paths)?;
    let (directions, interior_vertices) = place(topology, guide, &corners.targets, &paths, &patches)?;
    if check_sphere(topology, &directions).is_err() {
        let flipped = flipped_faces_sphere(topology, &directions).len();
        return Err(LayoutFailure::NotAnEmbedding { flipped });
    }
    Ok(Plan {
        corners,
        paths,
        patches,
        directions,
        interior_vertices,
        guide: kind,
    })
}

/// Lays B out on T (see the module doc): [`plan`], then a few guarded relaxation sweeps
/// with the features pinned. Returns B's new directions, every target vertex bitwise at
/// its target and the whole an exact sphere embedding.
///
/// # Errors
/// A [`LayoutFailure`] naming why the layout does not apply (the caller keeps `dirs`
/// for its fallback).
pub fn layout(
    topology: &Topology,
    dirs: &VertexData<Point3>,
    targets: &[Target],
    opts: &LayoutOptions,
) -> Result<(VertexData<Point3>, LayoutReport), LayoutFailure> {
    let plan = plan(topology, dirs, targets)?;
    let mut out = plan.directions;
    let mut report = LayoutReport {
        auxiliary_corners: plan.corners.targets.len() - targets.len(),
        paths: plan.paths.len(),
        patches: plan.patches.len(),
        path_vertices: plan.paths.iter().map(|p| p.vertices.len() - 2).sum(),
        interior_vertices: plan.interior_vertices,
        relax_sweeps: 0,
        guide: plan.guide,
    };
    if opts.relax_sweeps > 0 {
        let mut pinned = vec![false; topology.vertex_count()];
        for t in targets {
            pinned[t.vertex.index()] = true;
        }
        let relax_opts = RelaxOptions {
            max_iterations: opts.relax_sweeps,
            tolerance: 0.0,
            recenter: false,
            ..RelaxOptions::default()
        };
        let mut relaxed = out.clone();
        if let Ok(r) = relax_sphere_embedded(topology, &mut relaxed, &pinned, &relax_opts, &mut |_, _| {}) {
            // Pinned vertices never move; the relaxation verified the embedding.
            out = relaxed;
            report.relax_sweeps = r.iterations;
        }
    }
    debug_assert!(targets.iter().all(|t| out[t.vertex] == t.direction));
    Ok((out, report))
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

    #[test]
    fn the_guide_map_preserves_orientation_or_is_refused() {
        let to: Vec<Point3> = vec![
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [-0.6, -0.5, 0.1],
            [0.2, -0.7, -0.6],
        ];
        // B's features: A's under a shear and a scale (orientation preserving). The fit
        // works on unit vectors, so it undoes the map only approximately, but it brings
        // every feature closer to its target.
        let from: Vec<Point3> = to
            .iter()
            .map(|p| vec::normalize([p[0] + 0.3 * p[1], 0.8 * p[1], p[2] - 0.2 * p[0]]))
            .collect();
        let m = guide_map(&from, &to).expect("orientation preserving");
        let (mut before, mut after) = (0.0, 0.0);
        for (b, a) in from.iter().zip(&to) {
            let x = vec::normalize([vec::dot(m[0], *b), vec::dot(m[1], *b), vec::dot(m[2], *b)]);
            before += angle(*b, vec::normalize(*a));
            after += angle(x, vec::normalize(*a));
        }
        assert!(after < 0.5 * before, "{after} vs {before}");
        // Mirrored features: no orientation-preserving linear map fits them.
        let mirrored: Vec<Point3> = to.iter().map(|p| [-p[0], p[1], p[2]]).collect();
        assert_eq!(guide_map(&mirrored, &to), None);
    }

    #[test]
    fn the_interpolating_guide_puts_features_on_their_targets() {
        let to: Vec<Point3> = [
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [-0.6, -0.5, 0.1],
            [0.2, -0.7, -0.6],
            [-0.3, 0.4, -0.8],
        ]
        .map(vec::normalize)
        .to_vec();
        // B's features far from A's and moving in different directions: a twist about z
        // by an angle that grows with height, unlike any linear map.
        let twist = |p: Point3| {
            let (s, c) = (1.5 * (p[2] + 1.0)).sin_cos();
            [c * p[0] - s * p[1], s * p[0] + c * p[1], p[2]]
        };
        let from: Vec<Point3> = to.iter().map(|&p| twist(p)).collect();
        // The features and a few other directions.
        let mut dirs = from.clone();
        dirs.extend([[0.3, 0.3, 0.9], [-0.9, 0.1, -0.1]].map(vec::normalize));
        let g = interpolating_guide(&VertexData::from_vec(dirs.clone()), &from, &to).expect("guide");
        for (i, a) in to.iter().enumerate() {
            assert!(
                angle(g.values()[i], *a) < 1e-12,
                "feature {i}: {:?} vs {a:?}",
                g.values()[i]
            );
        }
        assert!(g.values().iter().all(|p| (vec::norm(*p) - 1.0).abs() < 1e-12));
        // Coplanar features leave the affine part undetermined.
        let flat: Vec<Point3> = (0..5)
            .map(|i| {
                let t = i as f64;
                [t.cos(), t.sin(), 0.0]
            })
            .collect();
        assert_eq!(
            interpolating_guide(&VertexData::from_vec(flat.clone()), &flat, &to[..5]),
            None
        );
    }

    #[test]
    fn degrees_come_down_by_flips_where_the_targets_allow() {
        // The octahedron: every flip would need a triangle through two antipodal
        // corners, so no degree can drop below 4.
        let q: Vec<Point3> = crate::gen::OCTAHEDRON_DIRECTIONS.to_vec();
        let mut faces = hull_faces(&q).expect("hull");
        assert!(!reduce_degrees(&q, &mut faces, &[3, 6, 6, 6, 6, 6]));
        // Tilt one pole: now vertex 0 can lose an edge.
        let mut q = q;
        q[4] = [0.3, 0.2, 1.0];
        let mut faces = hull_faces(&q).expect("hull");
        let before = faces.iter().flatten().filter(|&&v| v == 0).count();
        assert!(before >= 4);
        assert!(reduce_degrees(&q, &mut faces, &[before - 1, 6, 6, 6, 6, 6]));
        assert_eq!(faces.iter().flatten().filter(|&&v| v == 0).count(), before - 1);
        graph_of(&q, faces).expect("still an embedding");
    }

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
