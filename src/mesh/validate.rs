//! A full internal-consistency check of a [`Topology`], for development and tests.
//!
//! The builder establishes these invariants and nothing mutates a topology afterwards,
//! so in correct code `validate` always passes. It exists to catch bugs in code that
//! builds topologies (the builder itself, surgery, later remeshing steps) and is called
//! from tests and fuzz targets. It is cheap (O(V + H log d)) and always compiled, so a
//! caller may also use it as a post-condition check in debug builds.

use super::handles::{EdgeId, FaceId, HalfedgeId, VertexId};
use super::topology::Topology;

/// The first invariant of a [`Topology`] that [`Topology::validate`] found broken.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum TopologyDefect {
    /// The half-edge arrays differ in length.
    #[error("half-edge arrays differ in length: next {next}, prev {prev}, origin {origin}, face {face}")]
    ArrayLengths {
        /// `next` entries.
        next: usize,
        /// `prev` entries.
        prev: usize,
        /// `origin` entries.
        origin: usize,
        /// `face` entries.
        face: usize,
    },
    /// Half-edges come in twins, so their count is even.
    #[error("odd half-edge count {0}")]
    OddHalfedgeCount(usize),
    /// A half-edge's `next` or `prev` is out of range.
    #[error("{0}: next or prev out of range")]
    NeighbourOutOfRange(HalfedgeId),
    /// A half-edge's origin is out of range.
    #[error("{halfedge}: origin {vertex} out of range")]
    OriginOutOfRange {
        /// The half-edge.
        halfedge: HalfedgeId,
        /// Its origin.
        vertex: VertexId,
    },
    /// A half-edge's face is out of range.
    #[error("{halfedge}: face {face} out of range")]
    FaceOutOfRange {
        /// The half-edge.
        halfedge: HalfedgeId,
        /// Its face.
        face: FaceId,
    },
    /// A vertex's half-edge is out of range.
    #[error("{0}: vertex half-edge out of range")]
    VertexHalfedgeOutOfRange(VertexId),
    /// A face's half-edge is out of range.
    #[error("{0}: face half-edge out of range")]
    FaceHalfedgeOutOfRange(FaceId),
    /// `next` and `prev` are not inverse at a half-edge.
    #[error("next and prev are not inverse at {0}")]
    NotInverse(HalfedgeId),
    /// `next(h)` does not start where `h` ends.
    #[error("{halfedge} ends at {end} but its next starts at {next_start}")]
    Disconnected {
        /// The half-edge.
        halfedge: HalfedgeId,
        /// Where it ends.
        end: VertexId,
        /// Where its next starts.
        next_start: VertexId,
    },
    /// A half-edge starts and ends at one vertex.
    #[error("{halfedge} is a loop at {vertex}")]
    Loop {
        /// The half-edge.
        halfedge: HalfedgeId,
        /// The vertex.
        vertex: VertexId,
    },
    /// A half-edge and its next name different faces.
    #[error("{halfedge} in face {face} but its next in face {next_face}")]
    FaceMismatch {
        /// The half-edge.
        halfedge: HalfedgeId,
        /// Its face.
        face: FaceId,
        /// Its next's face.
        next_face: FaceId,
    },
    /// An edge with no face on either side.
    #[error("edge {0} has no face on either side")]
    Faceless(EdgeId),
    /// `face_halfedge(f)` belongs to another face.
    #[error("face_halfedge({face}) belongs to face {other}")]
    FaceHalfedgeElsewhere {
        /// The face.
        face: FaceId,
        /// The face its half-edge names.
        other: FaceId,
    },
    /// A face with fewer than 3 sides.
    #[error("{face} has {sides} sides")]
    TooFewSides {
        /// The face.
        face: FaceId,
        /// Its sides.
        sides: usize,
    },
    /// A face's loop and the half-edges naming it disagree.
    #[error("{face} loop has {looped} half-edges but {named} half-edges name it")]
    LoopCount {
        /// The face.
        face: FaceId,
        /// Half-edges on its loop.
        looped: usize,
        /// Half-edges naming it.
        named: usize,
    },
    /// `vertex_halfedge(v)` does not leave `v`.
    #[error("vertex_halfedge({vertex}) = {halfedge} leaves {other}")]
    VertexHalfedgeElsewhere {
        /// The vertex.
        vertex: VertexId,
        /// Its half-edge.
        halfedge: HalfedgeId,
        /// Where that half-edge starts.
        other: VertexId,
    },
    /// A vertex no half-edge leaves.
    #[error("{0} is isolated")]
    Isolated(VertexId),
    /// More than one boundary half-edge leaves a vertex.
    #[error("{vertex} has {count} outgoing boundary half-edges")]
    BoundaryFan {
        /// The vertex.
        vertex: VertexId,
        /// Outgoing boundary half-edges.
        count: usize,
    },
    /// A boundary vertex whose `vertex_halfedge` is not its boundary half-edge.
    #[error("{vertex} is on the boundary but vertex_halfedge {halfedge} is not")]
    BoundaryNotFirst {
        /// The vertex.
        vertex: VertexId,
        /// Its half-edge.
        halfedge: HalfedgeId,
    },
    /// Rotation about a vertex misses some of its outgoing half-edges (more than one fan).
    #[error("rotation about {vertex} visits {visited} of its {outgoing} outgoing half-edges")]
    NotOneFan {
        /// The vertex.
        vertex: VertexId,
        /// Half-edges the rotation visits.
        visited: usize,
        /// Outgoing half-edges.
        outgoing: usize,
    },
    /// Two edges join the same pair of vertices.
    #[error("two edges join {0} and {1}")]
    DoubleEdge(VertexId, VertexId),
}

impl Topology {
    /// Checks every invariant of the half-edge structure and returns the first one
    /// violated:
    ///
    /// - array lengths agree and the half-edge count is even;
    /// - every stored handle is in range;
    /// - `next` and `prev` are inverse permutations, and `next(h)` starts where `h` ends;
    /// - an edge joins two distinct vertices and has a face on at least one side;
    /// - every face is a single `next` loop of at least 3 half-edges that all name the
    ///   face, and `face_halfedge(f)` lies on it;
    /// - `vertex_halfedge(v)` leaves `v` and is the boundary half-edge if `v` has one;
    ///   at most one boundary half-edge leaves each vertex;
    /// - rotating about `v` from `vertex_halfedge(v)` visits every half-edge leaving `v`
    ///   (one fan per vertex), and no two edges join the same pair of vertices.
    ///
    /// This is a development check: a topology from the builder always passes.
    ///
    /// # Errors
    /// The first violated invariant, as a [`TopologyDefect`].
    ///
    /// # Complexity
    /// O(V + H log d) for maximal vertex degree d.
    ///
    /// # Example
    /// ```
    /// use shapespace::mesh::Topology;
    /// let t = Topology::from_triangles(4, &[[0, 1, 2], [0, 2, 3]])?;
    /// assert_eq!(t.validate(), Ok(()));
    /// # Ok::<(), shapespace::mesh::MeshError>(())
    /// ```
    pub fn validate(&self) -> Result<(), TopologyDefect> {
        let nh = self.he_next.len();
        let nv = self.v_halfedge.len();
        let nf = self.f_halfedge.len();
        if self.he_prev.len() != nh || self.he_origin.len() != nh || self.he_face.len() != nh {
            return Err(TopologyDefect::ArrayLengths {
                next: nh,
                prev: self.he_prev.len(),
                origin: self.he_origin.len(),
                face: self.he_face.len(),
            });
        }
        if nh % 2 != 0 {
            return Err(TopologyDefect::OddHalfedgeCount(nh));
        }
        let in_h = |h: HalfedgeId| h.index() < nh;
        let in_v = |v: VertexId| v.index() < nv;
        let in_f = |f: FaceId| f.index() < nf;
        for h in self.halfedges() {
            let i = h.index();
            if !in_h(self.he_next[i]) || !in_h(self.he_prev[i]) {
                return Err(TopologyDefect::NeighbourOutOfRange(h));
            }
            if !in_v(self.he_origin[i]) {
                return Err(TopologyDefect::OriginOutOfRange {
                    halfedge: h,
                    vertex: self.he_origin[i],
                });
            }
            if self.he_face[i].is_some() && !in_f(self.he_face[i]) {
                return Err(TopologyDefect::FaceOutOfRange {
                    halfedge: h,
                    face: self.he_face[i],
                });
            }
        }
        for v in self.vertices() {
            if !in_h(self.v_halfedge[v.index()]) {
                return Err(TopologyDefect::VertexHalfedgeOutOfRange(v));
            }
        }
        for f in self.faces() {
            if !in_h(self.f_halfedge[f.index()]) {
                return Err(TopologyDefect::FaceHalfedgeOutOfRange(f));
            }
        }

        // Local structure of each half-edge.
        for h in self.halfedges() {
            let n = self.next(h);
            if self.prev(n) != h {
                return Err(TopologyDefect::NotInverse(h));
            }
            if self.next(self.prev(h)) != h {
                return Err(TopologyDefect::NotInverse(h));
            }
            if self.origin(n) != self.target(h) {
                return Err(TopologyDefect::Disconnected {
                    halfedge: h,
                    end: self.target(h),
                    next_start: self.origin(n),
                });
            }
            if self.origin(h) == self.target(h) {
                return Err(TopologyDefect::Loop {
                    halfedge: h,
                    vertex: self.origin(h),
                });
            }
            if self.face(n) != self.face(h) {
                return Err(TopologyDefect::FaceMismatch {
                    halfedge: h,
                    face: self.face(h),
                    next_face: self.face(n),
                });
            }
            if h.0 & 1 == 0 && self.is_boundary_halfedge(h) && self.is_boundary_halfedge(h.twin()) {
                return Err(TopologyDefect::Faceless(h.edge()));
            }
        }

        // Faces: one loop each.
        let mut per_face = vec![0usize; nf];
        for h in self.halfedges() {
            let f = self.face(h);
            if f.is_some() {
                per_face[f.index()] += 1;
            }
        }
        for f in self.faces() {
            let h0 = self.face_halfedge(f);
            if self.face(h0) != f {
                return Err(TopologyDefect::FaceHalfedgeElsewhere {
                    face: f,
                    other: self.face(h0),
                });
            }
            let len = self.loop_from(h0).take(nh + 1).count();
            if len < 3 {
                return Err(TopologyDefect::TooFewSides { face: f, sides: len });
            }
            if len != per_face[f.index()] {
                return Err(TopologyDefect::LoopCount {
                    face: f,
                    looped: len,
                    named: per_face[f.index()],
                });
            }
        }

        // Vertices: outgoing half-edges, boundary half-edge first choice, one fan.
        let mut out_count = vec![0usize; nv];
        let mut boundary_out = vec![0usize; nv];
        for h in self.halfedges() {
            let v = self.origin(h).index();
            out_count[v] += 1;
            if self.is_boundary_halfedge(h) {
                boundary_out[v] += 1;
            }
        }
        let mut ring: Vec<VertexId> = Vec::new();
        for v in self.vertices() {
            let i = v.index();
            let h0 = self.vertex_halfedge(v);
            if self.origin(h0) != v {
                return Err(TopologyDefect::VertexHalfedgeElsewhere {
                    vertex: v,
                    halfedge: h0,
                    other: self.origin(h0),
                });
            }
            if out_count[i] == 0 {
                return Err(TopologyDefect::Isolated(v));
            }
            if boundary_out[i] > 1 {
                return Err(TopologyDefect::BoundaryFan {
                    vertex: v,
                    count: boundary_out[i],
                });
            }
            if boundary_out[i] == 1 && !self.is_boundary_halfedge(h0) {
                return Err(TopologyDefect::BoundaryNotFirst {
                    vertex: v,
                    halfedge: h0,
                });
            }
            ring.clear();
            let mut h = h0;
            loop {
                ring.push(self.target(h));
                h = self.rotate_ccw(h);
                if h == h0 || ring.len() > out_count[i] {
                    break;
                }
            }
            if ring.len() != out_count[i] {
                return Err(TopologyDefect::NotOneFan {
                    vertex: v,
                    visited: ring.len().min(out_count[i]),
                    outgoing: out_count[i],
                });
            }
            ring.sort_unstable();
            if let Some(w) = ring.windows(2).find(|w| w[0] == w[1]) {
                return Err(TopologyDefect::DoubleEdge(v, w[0]));
            }
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn square() -> Topology {
        Topology::from_triangles(4, &[[0, 1, 2], [0, 2, 3]]).expect("valid")
    }

    #[test]
    fn builder_output_validates() {
        assert_eq!(square().validate(), Ok(()));
    }

    // Each corruption below breaks one invariant; validate must notice it.
    #[test]
    fn corrupted_next_is_reported() {
        let mut t = square();
        t.he_next.swap(0, 1);
        assert!(t.validate().is_err());
    }

    #[test]
    fn wrong_vertex_halfedge_is_reported() {
        let mut t = square();
        let h = t.v_halfedge[0];
        t.v_halfedge[0] = h.twin();
        let e = t.validate().expect_err("corrupt");
        assert!(matches!(e, TopologyDefect::VertexHalfedgeElsewhere { .. }), "{e}");
    }

    #[test]
    fn interior_vertex_halfedge_on_boundary_vertex_is_reported() {
        let mut t = square();
        let v = VertexId(0);
        let interior = t
            .outgoing(v)
            .find(|&h| !t.is_boundary_halfedge(h))
            .expect("interior");
        t.v_halfedge[0] = interior;
        let e = t.validate().expect_err("corrupt");
        assert!(matches!(e, TopologyDefect::BoundaryNotFirst { .. }), "{e}");
    }

    #[test]
    fn wrong_face_label_is_reported() {
        let mut t = square();
        let h = t.f_halfedge[0];
        t.he_face[h.index()] = FaceId(1);
        assert!(t.validate().is_err());
    }

    #[test]
    fn out_of_range_handles_are_reported() {
        let mut t = square();
        t.he_origin[3] = VertexId(99);
        let e = t.validate().expect_err("corrupt");
        assert_eq!(
            e,
            TopologyDefect::OriginOutOfRange {
                halfedge: HalfedgeId(3),
                vertex: VertexId(99)
            }
        );
    }
}
