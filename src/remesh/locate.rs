//! Exact point location in a sphere embedding.
//!
//! A direction `q` lies in the closed face `a b c` (counterclockwise) exactly when
//! `orient(a, b, q)`, `orient(b, c, q)` and `orient(c, a, q)` are all ≥ 0: these are the
//! signs of q's coefficients in the basis (a, b, c), so the test selects the closed cone
//! over the face and never its antipode. One zero puts `q` on that edge, two zeros on
//! their common corner (three cannot happen for q ≠ 0). Every decision is
//! [`kernel::sphere::orient`](crate::kernel::sphere::orient) on the stored coordinates.
//!
//! The search is a *remembering stochastic visibility walk* (Devillers, Pion, Teillaud,
//! "Walking in a triangulation"): from the current face, cross an edge whose line has `q`
//! strictly on its outer side, testing the two edges other than the one just crossed in a
//! pseudo-random order. A deterministic visibility walk can cycle on non-Delaunay
//! triangulations (and a sphere embedding of a mesh is far from Delaunay); the random
//! order breaks such cycles with probability 1. To *guarantee* termination the walk has a
//! step budget (the face count); once it is spent, an exact scan of all faces decides.
//! [`WalkStats`] counts both, so a caller sees how often the scan ran.
//!
//! The answer is canonical: the same direction gives the same [`Located`] whatever face
//! the walk started from (a point on an edge reports the edge's even half-edge and its
//! face, a point at a vertex the vertex and the face of its first outgoing half-edge).

use super::error::RemeshError;
use crate::kernel::{self, sphere::orient, Point3, Sign};
use crate::mesh::{FaceId, HalfedgeId, Topology, VertexData, VertexId};

/// Where a direction lies in an embedding.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Position {
    /// Exactly at this vertex (same direction).
    Vertex(VertexId),
    /// On the relative interior of this edge; the half-edge is the edge's even one,
    /// `edge().halfedge()`, and its face is [`Located::face`].
    Edge(HalfedgeId),
    /// In the interior of this face.
    Face(FaceId),
}

/// A located direction: a face whose closed cone contains it, and where in that face.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub struct Located {
    /// A face containing the direction (canonical, see the module doc).
    pub face: FaceId,
    /// Vertex, edge or face interior.
    pub position: Position,
}

/// Counts of a batch of locations.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, serde::Serialize)]
pub struct WalkStats {
    /// Queries answered.
    pub queries: u64,
    /// Faces stepped across by the walks.
    pub steps: u64,
    /// Queries whose walk spent its budget and were answered by the exact scan.
    pub scans: u64,
    /// Queries at a vertex.
    pub at_vertex: u64,
    /// Queries on an edge.
    pub on_edge: u64,
}

impl WalkStats {
    /// Adds another batch's counts.
    pub fn add(&mut self, o: &WalkStats) {
        self.queries += o.queries;
        self.steps += o.steps;
        self.scans += o.scans;
        self.at_vertex += o.at_vertex;
        self.on_edge += o.on_edge;
    }

    fn record(&mut self, l: &Located, steps: u64, scanned: bool) {
        self.queries += 1;
        self.steps += steps;
        self.scans += u64::from(scanned);
        match l.position {
            Position::Vertex(_) => self.at_vertex += 1,
            Position::Edge(_) => self.on_edge += 1,
            Position::Face(_) => {}
        }
    }
}

/// Point location over one sphere embedding (a closed triangle mesh and one direction
/// per vertex).
#[derive(Clone, Copy, Debug)]
pub struct Locator<'a> {
    topology: &'a Topology,
    dirs: &'a [Point3],
}

impl<'a> Locator<'a> {
    /// A locator over `topology` embedded by `dirs`. Checks the shape of the input (one
    /// valid direction per vertex, triangles, no boundary); that the directions *are* an
    /// embedding is the caller's (`embed::check_sphere` decides it). On directions that
    /// are not one, a query may fail with [`RemeshError::Uncovered`], never loop.
    ///
    /// # Errors
    /// [`RemeshError::BadInput`] for a count mismatch, a boundary or a non-triangle face;
    /// [`RemeshError::BadDirection`] for a zero or non-finite direction.
    pub fn new(topology: &'a Topology, dirs: &'a VertexData<Point3>) -> Result<Locator<'a>, RemeshError> {
        if dirs.len() != topology.vertex_count() {
            return Err(RemeshError::BadInput(format!(
                "{} directions for an embedding of {} vertices",
                dirs.len(),
                topology.vertex_count()
            )));
        }
        if topology.face_count() == 0 {
            return Err(RemeshError::BadInput("an embedding without faces".into()));
        }
        if let Some(h) = topology.halfedges().find(|&h| topology.is_boundary_halfedge(h)) {
            return Err(RemeshError::BadInput(format!(
                "the embedded mesh has a boundary (at vertex {})",
                topology.origin(h)
            )));
        }
        if !topology.is_triangle_mesh() {
            return Err(RemeshError::BadInput(
                "the embedded mesh has a face that is not a triangle".into(),
            ));
        }
        for (v, &d) in dirs.iter() {
            kernel::sphere::check_direction(d)
                .map_err(|source| RemeshError::BadDirection { vertex: v.0, source })?;
        }
        Ok(Locator {
            topology,
            dirs: dirs.values(),
        })
    }

    /// The embedded topology.
    pub fn topology(&self) -> &'a Topology {
        self.topology
    }

    /// The embedding's directions.
    pub fn directions(&self) -> &'a [Point3] {
        self.dirs
    }

    /// Locates `q` by a walk from face `hint` (any face; a face near `q` makes it short).
    ///
    /// # Errors
    /// [`RemeshError::BadDirection`] for a zero or non-finite `q` or an out-of-range hint
    /// (reported as a bad input); [`RemeshError::Uncovered`] when no face contains `q`
    /// (the directions are then not an embedding).
    ///
    /// # Complexity
    /// O(faces crossed) expected; O(F) when the budget runs out and the scan decides.
    pub fn locate(&self, q: Point3, hint: FaceId) -> Result<Located, RemeshError> {
        let mut stats = WalkStats::default();
        self.locate_counted(q, hint, &mut stats)
    }

    /// [`Self::locate`], adding the walk's counts to `stats`.
    ///
    /// # Errors
    /// As [`Self::locate`].
    pub fn locate_counted(
        &self,
        q: Point3,
        hint: FaceId,
        stats: &mut WalkStats,
    ) -> Result<Located, RemeshError> {
        kernel::sphere::check_direction(q).map_err(|source| RemeshError::BadDirection {
            vertex: u32::MAX,
            source,
        })?;
        if hint.index() >= self.topology.face_count() {
            return Err(RemeshError::BadInput(format!(
                "hint face {hint} of {} faces",
                self.topology.face_count()
            )));
        }
        let (found, steps) = self.walk(q, hint);
        let (located, scanned) = match found {
            Some(l) => (l, false),
            None => (self.scan(q)?, true),
        };
        stats.record(&located, steps, scanned);
        Ok(located)
    }

    /// Locates `q` by testing every face (the walk's fallback).
    ///
    /// # Errors
    /// [`RemeshError::Uncovered`] when no face contains `q`.
    ///
    /// # Complexity
    /// O(F).
    pub fn scan(&self, q: Point3) -> Result<Located, RemeshError> {
        for f in self.topology.faces() {
            let (hs, signs) = self.signs(f, q);
            if signs.iter().all(|s| *s != Sign::Negative) {
                return Ok(self.classify(f, hs, signs));
            }
        }
        Err(RemeshError::Uncovered { direction: q })
    }

    fn signs(&self, f: FaceId, q: Point3) -> ([HalfedgeId; 3], [Sign; 3]) {
        let t = self.topology;
        let h0 = t.face_halfedge(f);
        let h1 = t.next(h0);
        let h2 = t.next(h1);
        let hs = [h0, h1, h2];
        let p = hs.map(|h| self.dirs[t.origin(h).index()]);
        (
            hs,
            [
                orient(p[0], p[1], q),
                orient(p[1], p[2], q),
                orient(p[2], p[0], q),
            ],
        )
    }

    /// The canonical answer for `q` found in closed face `f` with edge signs `signs`.
    fn classify(&self, f: FaceId, hs: [HalfedgeId; 3], signs: [Sign; 3]) -> Located {
        let t = self.topology;
        let zeros: Vec<usize> = (0..3).filter(|&i| signs[i] == Sign::Zero).collect();
        match zeros.as_slice() {
            [] => Located {
                face: f,
                position: Position::Face(f),
            },
            [i] => {
                let h = hs[*i].edge().halfedge();
                Located {
                    face: t.face(h),
                    position: Position::Edge(h),
                }
            }
            // Edges i and i+1 (mod 3) meet at the origin of half-edge i+1.
            [i, j] => {
                let corner = if *j == i + 1 { j } else { i };
                let v = t.origin(hs[*corner]);
                Located {
                    face: t.face(t.vertex_halfedge(v)),
                    position: Position::Vertex(v),
                }
            }
            // Not for q ≠ 0 in a face of positive orientation; report the face.
            _ => Located {
                face: f,
                position: Position::Face(f),
            },
        }
    }

    /// The walk; `None` when its budget ran out. Returns the faces crossed.
    fn walk(&self, q: Point3, hint: FaceId) -> (Option<Located>, u64) {
        let t = self.topology;
        let budget = t.face_count() as u64 + 16;
        // xorshift64, seeded by the query and the start, so answers are reproducible and
        // independent of thread scheduling.
        let mut state = q
            .iter()
            .fold(0x9e37_79b9_7f4a_7c15u64 ^ u64::from(hint.0), |s, x| {
                (s ^ x.to_bits()).wrapping_mul(0xbf58_476d_1ce4_e5b9)
            })
            | 1;
        let mut next_random = move || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        let mut f = hint;
        let mut entered: Option<HalfedgeId> = None;
        let mut steps = 0u64;
        while steps <= budget {
            let h0 = t.face_halfedge(f);
            let h1 = t.next(h0);
            let h2 = t.next(h1);
            let hs = [h0, h1, h2];
            let mut signs = [Sign::Positive; 3];
            let start = (next_random() % 3) as usize;
            let mut crossed = None;
            for k in 0..3 {
                let i = (start + k) % 3;
                if Some(hs[i]) == entered {
                    // q is strictly inside this edge's line from here: we came across it.
                    continue;
                }
                let a = self.dirs[t.origin(hs[i]).index()];
                let b = self.dirs[t.target(hs[i]).index()];
                signs[i] = orient(a, b, q);
                if signs[i] == Sign::Negative {
                    crossed = Some(hs[i]);
                    break;
                }
            }
            match crossed {
                None => return (Some(self.classify(f, hs, signs)), steps),
                Some(h) => {
                    let twin = h.twin();
                    f = t.face(twin);
                    entered = Some(twin);
                    steps += 1;
                }
            }
        }
        (None, steps)
    }
}
