//! A full internal-consistency check of a [`Topology`], for development and tests.
//!
//! The builder establishes these invariants and nothing mutates a topology afterwards,
//! so in correct code `validate` always passes. It exists to catch bugs in code that
//! builds topologies (the builder itself, surgery, later remeshing steps) and is called
//! from tests and fuzz targets. It is cheap (O(V + H log d)) and always compiled, so a
//! caller may also use it as a post-condition check in debug builds.

use super::handles::{FaceId, HalfedgeId, VertexId};
use super::topology::Topology;

impl Topology {
    /// Checks every invariant of the half-edge structure and returns a description of the
    /// first one violated:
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
    /// A human-readable description of the first violated invariant.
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
    pub fn validate(&self) -> Result<(), String> {
        let nh = self.he_next.len();
        let nv = self.v_halfedge.len();
        let nf = self.f_halfedge.len();
        if self.he_prev.len() != nh || self.he_origin.len() != nh || self.he_face.len() != nh {
            return Err(format!(
                "half-edge arrays differ in length: next {}, prev {}, origin {}, face {}",
                nh,
                self.he_prev.len(),
                self.he_origin.len(),
                self.he_face.len()
            ));
        }
        if nh % 2 != 0 {
            return Err(format!("odd half-edge count {nh}"));
        }
        let in_h = |h: HalfedgeId| h.index() < nh;
        let in_v = |v: VertexId| v.index() < nv;
        let in_f = |f: FaceId| f.index() < nf;
        for h in self.halfedges() {
            let i = h.index();
            if !in_h(self.he_next[i]) || !in_h(self.he_prev[i]) {
                return Err(format!("{h}: next or prev out of range"));
            }
            if !in_v(self.he_origin[i]) {
                return Err(format!("{h}: origin {} out of range", self.he_origin[i]));
            }
            if self.he_face[i].is_some() && !in_f(self.he_face[i]) {
                return Err(format!("{h}: face {} out of range", self.he_face[i]));
            }
        }
        for v in self.vertices() {
            if !in_h(self.v_halfedge[v.index()]) {
                return Err(format!("{v}: vertex half-edge out of range"));
            }
        }
        for f in self.faces() {
            if !in_h(self.f_halfedge[f.index()]) {
                return Err(format!("{f}: face half-edge out of range"));
            }
        }

        // Local structure of each half-edge.
        for h in self.halfedges() {
            let n = self.next(h);
            if self.prev(n) != h {
                return Err(format!("prev(next({h})) = {} ≠ {h}", self.prev(n)));
            }
            if self.next(self.prev(h)) != h {
                return Err(format!("next(prev({h})) ≠ {h}"));
            }
            if self.origin(n) != self.target(h) {
                return Err(format!(
                    "{h} ends at {} but next {n} starts at {}",
                    self.target(h),
                    self.origin(n)
                ));
            }
            if self.origin(h) == self.target(h) {
                return Err(format!("{h} is a loop at {}", self.origin(h)));
            }
            if self.face(n) != self.face(h) {
                return Err(format!(
                    "{h} in face {} but next {n} in face {}",
                    self.face(h),
                    self.face(n)
                ));
            }
            if h.0 & 1 == 0 && self.is_boundary_halfedge(h) && self.is_boundary_halfedge(h.twin()) {
                return Err(format!("edge {} has no face on either side", h.edge()));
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
                return Err(format!(
                    "face_halfedge({f}) = {h0} belongs to face {}",
                    self.face(h0)
                ));
            }
            let len = self.loop_from(h0).take(nh + 1).count();
            if len < 3 {
                return Err(format!("{f} has {len} sides"));
            }
            if len != per_face[f.index()] {
                return Err(format!(
                    "{f} loop has {len} half-edges but {} half-edges name it",
                    per_face[f.index()]
                ));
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
                return Err(format!("vertex_halfedge({v}) = {h0} leaves {}", self.origin(h0)));
            }
            if out_count[i] == 0 {
                return Err(format!("{v} is isolated"));
            }
            if boundary_out[i] > 1 {
                return Err(format!(
                    "{v} has {} outgoing boundary half-edges",
                    boundary_out[i]
                ));
            }
            if boundary_out[i] == 1 && !self.is_boundary_halfedge(h0) {
                return Err(format!("{v} is on the boundary but vertex_halfedge {h0} is not"));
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
                return Err(format!(
                    "rotation about {v} visits {} of its {} outgoing half-edges",
                    ring.len().min(out_count[i]),
                    out_count[i]
                ));
            }
            ring.sort_unstable();
            if let Some(w) = ring.windows(2).find(|w| w[0] == w[1]) {
                return Err(format!("two edges join {v} and {}", w[0]));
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
        assert!(e.contains("vertex_halfedge"), "{e}");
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
        assert!(e.contains("on the boundary"), "{e}");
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
        assert!(e.contains("out of range"), "{e}");
    }
}
