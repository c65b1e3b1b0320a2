//! The topology K: an immutable, index-based half-edge structure.
//!
//! Connectivity is flat arrays (`next`, `origin`, `face` per half-edge; one half-edge per
//! vertex and per face); twin and edge are implicit (`h ^ 1`, `h >> 1`). Boundary
//! half-edges exist and have face [`FaceId::NONE`], so every edge has two half-edges and
//! rotation about a vertex never falls off the mesh. A `Topology` is only made by the
//! builder, which checks that it is an oriented 2-manifold (with boundary), so every
//! algorithm downstream may rely on that. Geometry lives elsewhere ([`VertexData`]):
//! one topology, many geometries.
//!
//! [`VertexData`]: super::data::VertexData

use super::error::{Element, MeshError};
use super::handles::{EdgeId, FaceId, HalfedgeId, VertexId};

/// Connectivity of an oriented 2-manifold polygon mesh, possibly with boundary.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Topology {
    pub(crate) he_next: Vec<HalfedgeId>,
    pub(crate) he_prev: Vec<HalfedgeId>,
    pub(crate) he_origin: Vec<VertexId>,
    pub(crate) he_face: Vec<FaceId>,
    pub(crate) v_halfedge: Vec<HalfedgeId>,
    pub(crate) f_halfedge: Vec<HalfedgeId>,
}

impl Topology {
    /// Builds the topology of `vertex_count` vertices and triangles `faces` (counterclockwise
    /// corner order), checking that it is an oriented 2-manifold with every vertex used.
    ///
    /// # Errors
    /// [`MeshError`] naming the first offending element: index out of range, a repeated
    /// corner, a non-manifold edge or vertex, inconsistent orientation, an isolated
    /// vertex, or an empty face list.
    ///
    /// # Complexity
    /// O(F + V) time and memory (one counting sort of the directed edges by origin).
    pub fn from_triangles(vertex_count: usize, faces: &[[u32; 3]]) -> Result<Topology, MeshError> {
        let offsets: Vec<usize> = (0..=faces.len()).map(|f| 3 * f).collect();
        let corners: &[u32] = faces.as_flattened();
        Self::build(vertex_count, &offsets, corners)
    }

    /// Builds the topology of general polygons: face `f` has the corners
    /// `corners[offsets[f]..offsets[f + 1]]`. Same checks as [`Self::from_triangles`].
    ///
    /// # Errors
    /// As [`Self::from_triangles`], plus [`MeshError::TooFewCorners`].
    pub fn from_polygons(
        vertex_count: usize,
        offsets: &[usize],
        corners: &[u32],
    ) -> Result<Topology, MeshError> {
        Self::build(vertex_count, offsets, corners)
    }

    fn build(vertex_count: usize, offsets: &[usize], corners: &[u32]) -> Result<Topology, MeshError> {
        let face_count = offsets.len().saturating_sub(1);
        if face_count == 0 {
            return Err(MeshError::Empty);
        }
        check_offsets(offsets, corners.len())?;
        check_size(Element::Vertices, vertex_count)?;
        check_size(Element::Faces, face_count)?;
        // Every directed corner edge, plus at most as many boundary half-edges.
        check_size(Element::Halfedges, corners.len().saturating_mul(2))?;

        // 1. Corners: indices in range, no repeated vertex in one face.
        for f in 0..face_count {
            let face = FaceId::new(f);
            let c = &corners[offsets[f]..offsets[f + 1]];
            if c.len() < 3 {
                return Err(MeshError::TooFewCorners {
                    face,
                    corners: c.len(),
                });
            }
            for (i, &v) in c.iter().enumerate() {
                if v as usize >= vertex_count {
                    return Err(MeshError::IndexOutOfRange {
                        face,
                        index: u64::from(v),
                        vertex_count,
                    });
                }
                if c[..i].contains(&v) {
                    return Err(MeshError::DegenerateFace {
                        face,
                        vertex: VertexId(v),
                    });
                }
            }
        }

        // Every vertex needs a corner: with more vertices than corners one is isolated.
        // Found from the corners alone, so a count claimed by a file header allocates
        // nothing (the smallest unused index, as the check below would report it).
        if vertex_count > corners.len() {
            let mut used = corners.to_vec();
            used.sort_unstable();
            used.dedup();
            let first_unused = used
                .iter()
                .enumerate()
                .find(|&(i, &v)| v as usize != i)
                .map_or(used.len(), |(i, _)| i);
            return Err(MeshError::IsolatedVertex {
                vertex: VertexId(first_unused as u32),
            });
        }

        // 2. Directed edges d = corner index; d goes from corners[d] to the next corner.
        let n_dir = corners.len();
        let mut dir_face = vec![0u32; n_dir];
        let mut dir_head = vec![0u32; n_dir];
        for f in 0..face_count {
            let (s, e) = (offsets[f], offsets[f + 1]);
            for d in s..e {
                dir_face[d] = f as u32;
                dir_head[d] = corners[if d + 1 == e { s } else { d + 1 }];
            }
        }

        // 3. Directed edges grouped by origin (CSR by counting sort), each group sorted by
        //    head so that the edges u→v are found by binary search: O(log degree) per
        //    lookup, so one vertex of huge degree (a fan) does not make the build quadratic.
        let mut start = vec![0u32; vertex_count + 1];
        for &v in corners {
            start[v as usize + 1] += 1;
        }
        for v in 0..vertex_count {
            start[v + 1] += start[v];
        }
        for v in 0..vertex_count {
            if start[v] == start[v + 1] {
                return Err(MeshError::IsolatedVertex {
                    vertex: VertexId::new(v),
                });
            }
        }
        // Entry (head << 32 | d) per directed edge d, so that a group sorts by head and a
        // search touches one contiguous run of memory.
        let mut fill = start.clone();
        let mut by_origin = vec![0u64; n_dir];
        for (d, &v) in corners.iter().enumerate() {
            by_origin[fill[v as usize] as usize] = (u64::from(dir_head[d]) << 32) | d as u64;
            fill[v as usize] += 1;
        }
        drop(fill);
        for v in 0..vertex_count {
            let group = &mut by_origin[start[v] as usize..start[v + 1] as usize];
            if group.len() > 1 {
                group.sort_unstable();
            }
        }
        // 4. Pair each directed edge with its opposite. One pass by origin finds every
        //    pair once, from its smaller end, and notices any edge used twice in one
        //    direction (then the checking pass names the first offending edge in face
        //    order). Half-edges are numbered in face order: edge e gets the first directed
        //    edge that uses it as half-edge 2e.
        let (dir_he, he_origin, he_face) = match opposites(vertex_count, &by_origin, &start) {
            Some(opposite) => {
                const UNSET: u32 = u32::MAX;
                let mut dir_he = vec![UNSET; n_dir];
                let mut he_origin: Vec<VertexId> = Vec::with_capacity(2 * n_dir);
                let mut he_face: Vec<FaceId> = Vec::with_capacity(2 * n_dir);
                for d in 0..n_dir {
                    if dir_he[d] != UNSET {
                        continue;
                    }
                    let h = he_origin.len() as u32;
                    dir_he[d] = h;
                    he_origin.extend([VertexId(corners[d]), VertexId(dir_head[d])]);
                    he_face.push(FaceId(dir_face[d]));
                    match opposite[d] {
                        UNSET => he_face.push(FaceId::NONE),
                        d2 => {
                            dir_he[d2 as usize] = h + 1;
                            he_face.push(FaceId(dir_face[d2 as usize]));
                        }
                    }
                }
                (dir_he, he_origin, he_face)
            }
            None => return Err(first_bad_edge(corners, &dir_head, &dir_face, &by_origin, &start)),
        };
        let n_he = he_origin.len();

        // 5. `next` inside faces, and one outgoing boundary half-edge per boundary vertex.
        let mut he_next = vec![HalfedgeId::NONE; n_he];
        let mut he_prev = vec![HalfedgeId::NONE; n_he];
        for f in 0..face_count {
            let (s, e) = (offsets[f], offsets[f + 1]);
            for d in s..e {
                let dn = if d + 1 == e { s } else { d + 1 };
                he_next[dir_he[d] as usize] = HalfedgeId(dir_he[dn]);
                he_prev[dir_he[dn] as usize] = HalfedgeId(dir_he[d]);
            }
        }
        let mut boundary_out = vec![HalfedgeId::NONE; vertex_count];
        for h in 0..n_he {
            if he_face[h].is_none() {
                let v = he_origin[h].index();
                if boundary_out[v].is_some() {
                    // Two boundary half-edges leave v: at least two fans touch at v.
                    return Err(MeshError::NonManifoldVertex {
                        vertex: VertexId::new(v),
                        fans: count_fans(VertexId::new(v), &he_origin, &he_prev),
                    });
                }
                boundary_out[v] = HalfedgeId::new(h);
            }
        }
        // Every vertex has as many boundary half-edges in as out (each face corner at v
        // has one edge in and one out, and paired edges cancel), so with at most one out
        // the boundary `next` is well defined.
        for h in 0..n_he {
            if he_face[h].is_none() {
                // h runs v → u along the boundary; the next boundary half-edge leaves u.
                let u = he_origin[h ^ 1].index();
                let hn = boundary_out[u];
                he_next[h] = hn;
                he_prev[hn.index()] = HalfedgeId::new(h);
            }
        }

        // 6. Vertex half-edges: the boundary one if any (so rotations start at the
        //    boundary), and a check that all outgoing half-edges form one fan.
        let mut v_halfedge = boundary_out;
        for v in 0..vertex_count {
            if v_halfedge[v].is_none() {
                v_halfedge[v] = HalfedgeId(dir_he[out(&by_origin, &start, v as u32)[0] as u32 as usize]);
            }
        }
        for v in 0..vertex_count {
            let degree =
                (start[v + 1] - start[v]) as usize + usize::from(he_face[v_halfedge[v].index()].is_none());
            let h0 = v_halfedge[v];
            let mut h = h0;
            let mut orbit = 0usize;
            loop {
                orbit += 1;
                h = HalfedgeId(he_prev[h.index()].0 ^ 1);
                if h == h0 || orbit > degree {
                    break;
                }
            }
            if orbit != degree {
                return Err(MeshError::NonManifoldVertex {
                    vertex: VertexId::new(v),
                    fans: count_fans(VertexId::new(v), &he_origin, &he_prev),
                });
            }
        }

        let mut f_halfedge = vec![HalfedgeId::NONE; face_count];
        for f in 0..face_count {
            f_halfedge[f] = HalfedgeId(dir_he[offsets[f]]);
        }
        Ok(Topology {
            he_next,
            he_prev,
            he_origin,
            he_face,
            v_halfedge,
            f_halfedge,
        })
    }

    // ---- counts -------------------------------------------------------------------

    /// Number of vertices.
    #[inline]
    pub fn vertex_count(&self) -> usize {
        self.v_halfedge.len()
    }
    /// Number of half-edges (twice the edge count).
    #[inline]
    pub fn halfedge_count(&self) -> usize {
        self.he_next.len()
    }
    /// Number of undirected edges.
    #[inline]
    pub fn edge_count(&self) -> usize {
        self.he_next.len() / 2
    }
    /// Number of faces (boundary loops are not faces).
    #[inline]
    pub fn face_count(&self) -> usize {
        self.f_halfedge.len()
    }

    // ---- element ranges -----------------------------------------------------------

    /// All vertices.
    pub fn vertices(&self) -> impl ExactSizeIterator<Item = VertexId> + Clone {
        (0..self.vertex_count() as u32).map(VertexId)
    }
    /// All half-edges.
    pub fn halfedges(&self) -> impl ExactSizeIterator<Item = HalfedgeId> + Clone {
        (0..self.halfedge_count() as u32).map(HalfedgeId)
    }
    /// All edges.
    pub fn edges(&self) -> impl ExactSizeIterator<Item = EdgeId> + Clone {
        (0..self.edge_count() as u32).map(EdgeId)
    }
    /// All faces.
    pub fn faces(&self) -> impl ExactSizeIterator<Item = FaceId> + Clone {
        (0..self.face_count() as u32).map(FaceId)
    }

    // ---- navigation ---------------------------------------------------------------

    /// Next half-edge around the same face (or boundary loop).
    #[inline]
    pub fn next(&self, h: HalfedgeId) -> HalfedgeId {
        self.he_next[h.index()]
    }
    /// Previous half-edge around the same face (or boundary loop).
    #[inline]
    pub fn prev(&self, h: HalfedgeId) -> HalfedgeId {
        self.he_prev[h.index()]
    }
    /// Tail vertex of `h`.
    #[inline]
    pub fn origin(&self, h: HalfedgeId) -> VertexId {
        self.he_origin[h.index()]
    }
    /// Head vertex of `h`.
    #[inline]
    pub fn target(&self, h: HalfedgeId) -> VertexId {
        self.he_origin[h.twin().index()]
    }
    /// Face to the left of `h`, or [`FaceId::NONE`] for a boundary half-edge.
    #[inline]
    pub fn face(&self, h: HalfedgeId) -> FaceId {
        self.he_face[h.index()]
    }
    /// True when `h` is a boundary half-edge (no face on its left).
    #[inline]
    pub fn is_boundary_halfedge(&self, h: HalfedgeId) -> bool {
        self.he_face[h.index()].is_none()
    }
    /// True when the edge lies on the boundary.
    #[inline]
    pub fn is_boundary_edge(&self, e: EdgeId) -> bool {
        let h = e.halfedge();
        self.is_boundary_halfedge(h) || self.is_boundary_halfedge(h.twin())
    }
    /// One outgoing half-edge of `v`; for a boundary vertex, the outgoing boundary one.
    #[inline]
    pub fn vertex_halfedge(&self, v: VertexId) -> HalfedgeId {
        self.v_halfedge[v.index()]
    }
    /// True when `v` lies on the boundary.
    #[inline]
    pub fn is_boundary_vertex(&self, v: VertexId) -> bool {
        self.is_boundary_halfedge(self.v_halfedge[v.index()])
    }
    /// One half-edge of face `f` (the one from its first corner to its second).
    #[inline]
    pub fn face_halfedge(&self, f: FaceId) -> HalfedgeId {
        self.f_halfedge[f.index()]
    }
    /// The next outgoing half-edge counterclockwise about the origin of `h`
    /// (for counterclockwise faces).
    #[inline]
    pub fn rotate_ccw(&self, h: HalfedgeId) -> HalfedgeId {
        self.prev(h).twin()
    }
    /// The next outgoing half-edge clockwise about the origin of `h`.
    #[inline]
    pub fn rotate_cw(&self, h: HalfedgeId) -> HalfedgeId {
        self.next(h.twin())
    }

    /// Outgoing half-edges of `v` in counterclockwise order, ending at
    /// [`Self::vertex_halfedge`]: for a boundary vertex the faces come in one unbroken
    /// counterclockwise run and the outgoing boundary half-edge is last.
    pub fn outgoing(&self, v: VertexId) -> Outgoing<'_> {
        let h = self.rotate_ccw(self.v_halfedge[v.index()]);
        Outgoing {
            topo: self,
            first: h,
            current: h,
            done: false,
        }
    }

    /// Neighbouring vertices of `v`, counterclockwise.
    pub fn neighbors(&self, v: VertexId) -> impl Iterator<Item = VertexId> + '_ {
        self.outgoing(v).map(move |h| self.target(h))
    }

    /// Faces around `v`, counterclockwise (boundary gaps skipped).
    pub fn faces_around(&self, v: VertexId) -> impl Iterator<Item = FaceId> + '_ {
        self.outgoing(v)
            .map(move |h| self.face(h))
            .filter(|f| f.is_some())
    }

    /// Number of edges at `v`.
    pub fn degree(&self, v: VertexId) -> usize {
        self.outgoing(v).count()
    }

    /// The half-edges of face `f` (or of a boundary loop, given one of its half-edges),
    /// in order.
    pub fn loop_from(&self, h: HalfedgeId) -> LoopIter<'_> {
        LoopIter {
            topo: self,
            first: h,
            current: h,
            done: false,
        }
    }

    /// The half-edges of face `f`, counterclockwise.
    pub fn face_halfedges(&self, f: FaceId) -> LoopIter<'_> {
        self.loop_from(self.face_halfedge(f))
    }

    /// The corners of face `f`, counterclockwise.
    pub fn face_vertices(&self, f: FaceId) -> impl Iterator<Item = VertexId> + '_ {
        self.face_halfedges(f).map(move |h| self.origin(h))
    }

    /// The three corners of triangle `f` (the first three corners of a polygon).
    #[inline]
    pub fn triangle(&self, f: FaceId) -> [VertexId; 3] {
        let h0 = self.face_halfedge(f);
        let h1 = self.next(h0);
        let h2 = self.next(h1);
        [self.origin(h0), self.origin(h1), self.origin(h2)]
    }

    /// True when every face is a triangle.
    pub fn is_triangle_mesh(&self) -> bool {
        self.faces().all(|f| {
            let h = self.face_halfedge(f);
            self.next(self.next(self.next(h))) == h
        })
    }

    /// The half-edge from `a` to `b`, if that edge exists.
    pub fn find_halfedge(&self, a: VertexId, b: VertexId) -> Option<HalfedgeId> {
        self.outgoing(a).find(|&h| self.target(h) == b)
    }

    /// All faces as corner triples (triangle meshes), in face order.
    pub fn triangles(&self) -> Vec<[u32; 3]> {
        self.faces().map(|f| self.triangle(f).map(|v| v.0)).collect()
    }
}

fn check_size(what: Element, count: usize) -> Result<(), MeshError> {
    if count >= u32::MAX as usize {
        Err(MeshError::TooLarge { what, count })
    } else {
        Ok(())
    }
}

/// Face `f` owns `corners[offsets[f]..offsets[f + 1]]`: the offsets must start at 0, never
/// decrease and end at the corner count, or slicing would panic or skip corners.
fn check_offsets(offsets: &[usize], corner_count: usize) -> Result<(), MeshError> {
    let mut prev = 0usize;
    for (i, &o) in offsets.iter().enumerate() {
        let last = i + 1 == offsets.len();
        if (i == 0 && o != 0) || o < prev || o > corner_count || (last && o != corner_count) {
            return Err(MeshError::MalformedOffsets {
                face: FaceId::try_from_index(i.saturating_sub(1)).unwrap_or(FaceId::NONE),
                offset: o,
                corner_count,
            });
        }
        prev = o;
    }
    Ok(())
}

/// The entries of `by_origin` of the directed edges leaving `u` (grouped by origin at
/// `start`, each group sorted by head; an entry is `head << 32 | edge`).
fn out<'a>(by_origin: &'a [u64], start: &[u32], u: u32) -> &'a [u64] {
    &by_origin[start[u as usize] as usize..start[u as usize + 1] as usize]
}

/// The directed edges `u → v`, as entries of [`out`].
fn edges_between<'a>(by_origin: &'a [u64], start: &[u32], u: u32, v: u32) -> &'a [u64] {
    let o = out(by_origin, start, u);
    let lo = o.partition_point(|&k| ((k >> 32) as u32) < v);
    let hi = lo + o[lo..].partition_point(|&k| (k >> 32) as u32 == v);
    &o[lo..hi]
}

/// The opposite directed edge of every directed edge (`u32::MAX` on the boundary), or
/// `None` if some edge is used twice in one direction (a non-manifold edge or
/// inconsistent orientation, for [`first_bad_edge`] to name).
fn opposites(vertex_count: usize, by_origin: &[u64], start: &[u32]) -> Option<Vec<u32>> {
    let mut opposite = vec![u32::MAX; by_origin.len()];
    for u in 0..vertex_count as u32 {
        let o = out(by_origin, start, u);
        for (i, &k) in o.iter().enumerate() {
            let v = (k >> 32) as u32;
            if o.get(i + 1).is_some_and(|&next| (next >> 32) as u32 == v) {
                return None;
            }
            if v > u {
                match edges_between(by_origin, start, v, u) {
                    [] => {}
                    [back] => {
                        opposite[k as u32 as usize] = *back as u32;
                        opposite[*back as u32 as usize] = k as u32;
                    }
                    _ => return None,
                }
            }
        }
    }
    Some(opposite)
}

/// The error for the first directed edge, in face order, of an edge used by more than two
/// faces or twice in one direction. Only called when [`opposites`] found one.
fn first_bad_edge(
    corners: &[u32],
    dir_head: &[u32],
    dir_face: &[u32],
    by_origin: &[u64],
    start: &[u32],
) -> MeshError {
    for (d, (&u, &v)) in corners.iter().zip(dir_head).enumerate() {
        let same = edges_between(by_origin, start, u, v);
        let uses = same.len() + edges_between(by_origin, start, v, u).len();
        if uses > 2 {
            return MeshError::NonManifoldEdge {
                from: VertexId(u),
                to: VertexId(v),
                faces: uses,
            };
        }
        if let Some(d2) = same.iter().map(|&k| k as u32).find(|&d2| d2 as usize != d) {
            let (a, b) = (
                dir_face[d].min(dir_face[d2 as usize]),
                dir_face[d].max(dir_face[d2 as usize]),
            );
            return MeshError::InconsistentOrientation {
                from: VertexId(u),
                to: VertexId(v),
                first: FaceId(a),
                second: FaceId(b),
            };
        }
    }
    unreachable!("`opposites` found an edge used twice in one direction")
}

/// The number of fans at `v` (error path only): outgoing half-edges of `v` grouped by
/// "h and `twin(prev(h))` are adjacent around v", where `prev` is known so far. Faces are
/// complete when this runs; boundary half-edges may lack `prev`. O(half-edges).
fn count_fans(v: VertexId, he_origin: &[VertexId], he_prev: &[HalfedgeId]) -> usize {
    let out: Vec<usize> = (0..he_origin.len()).filter(|&h| he_origin[h] == v).collect();
    let local = |h: usize| out.binary_search(&h).ok();
    let mut parent: Vec<usize> = (0..out.len()).collect();
    fn root(parent: &mut [usize], mut i: usize) -> usize {
        while parent[i] != i {
            parent[i] = parent[parent[i]];
            i = parent[i];
        }
        i
    }
    for (i, &h) in out.iter().enumerate() {
        let p = he_prev[h];
        if p.is_none() {
            continue;
        }
        if let Some(j) = local(p.index() ^ 1) {
            let (a, b) = (root(&mut parent, i), root(&mut parent, j));
            parent[a] = b;
        }
    }
    (0..out.len()).filter(|&i| root(&mut parent, i) == i).count()
}

/// Iterator over the outgoing half-edges of a vertex; see [`Topology::outgoing`].
#[derive(Clone)]
pub struct Outgoing<'a> {
    topo: &'a Topology,
    first: HalfedgeId,
    current: HalfedgeId,
    done: bool,
}

impl Iterator for Outgoing<'_> {
    type Item = HalfedgeId;
    #[inline]
    fn next(&mut self) -> Option<HalfedgeId> {
        if self.done {
            return None;
        }
        let h = self.current;
        self.current = self.topo.rotate_ccw(h);
        self.done = self.current == self.first;
        Some(h)
    }
}

/// Iterator over the half-edges of a face or boundary loop; see [`Topology::loop_from`].
#[derive(Clone)]
pub struct LoopIter<'a> {
    topo: &'a Topology,
    first: HalfedgeId,
    current: HalfedgeId,
    done: bool,
}

impl Iterator for LoopIter<'_> {
    type Item = HalfedgeId;
    #[inline]
    fn next(&mut self) -> Option<HalfedgeId> {
        if self.done {
            return None;
        }
        let h = self.current;
        self.current = self.topo.next(h);
        self.done = self.current == self.first;
        Some(h)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn tetrahedron() -> Topology {
        Topology::from_triangles(4, &[[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]]).expect("valid")
    }

    /// The pairing pass runs by vertex, but the error names the first bad edge in face
    /// order: here the defect on vertices 10, 11 comes first, the one on 0, 1 last.
    #[test]
    fn first_bad_edge_in_face_order_is_reported() {
        let later = [[4, 5, 6], [7, 8, 9], [0, 1, 2], [0, 1, 3]];
        let cases = [
            (
                vec![[10, 11, 12], [10, 11, 13]],
                MeshError::InconsistentOrientation {
                    from: VertexId(10),
                    to: VertexId(11),
                    first: FaceId(0),
                    second: FaceId(1),
                },
            ),
            (
                vec![[10, 11, 12], [11, 10, 13], [10, 11, 9]],
                MeshError::NonManifoldEdge {
                    from: VertexId(10),
                    to: VertexId(11),
                    faces: 3,
                },
            ),
        ];
        for (mut faces, error) in cases {
            faces.extend(later);
            assert_eq!(Topology::from_triangles(14, &faces), Err(error));
        }
    }

    #[test]
    fn tetrahedron_counts_and_rotation() {
        let t = tetrahedron();
        assert_eq!((t.vertex_count(), t.edge_count(), t.face_count()), (4, 6, 4));
        for v in t.vertices() {
            assert_eq!(t.degree(v), 3);
            assert!(!t.is_boundary_vertex(v));
            for h in t.outgoing(v) {
                assert_eq!(t.origin(h), v);
                assert_eq!(t.target(h.twin()), v);
                assert_eq!(t.next(t.prev(h)), h);
            }
        }
        assert!(t.is_triangle_mesh());
    }

    #[test]
    fn boundary_vertex_starts_rotation_at_boundary() {
        // A square split along 0-2; counterclockwise around 0 the neighbours are 1, 2, 3.
        let t = Topology::from_triangles(4, &[[0, 1, 2], [0, 2, 3]]).expect("valid");
        assert_eq!(t.edge_count(), 5);
        let h = t.vertex_halfedge(VertexId(0));
        assert!(t.is_boundary_halfedge(h));
        let ring: Vec<u32> = t.neighbors(VertexId(0)).map(|v| v.0).collect();
        assert_eq!(ring, vec![1, 2, 3]);
        assert!(t.is_boundary_halfedge(t.outgoing(VertexId(0)).last().expect("ring")));
    }

    #[test]
    fn errors_name_the_element() {
        assert_eq!(Topology::from_triangles(3, &[]), Err(MeshError::Empty));
        assert!(matches!(
            Topology::from_triangles(3, &[[0, 1, 3]]),
            Err(MeshError::IndexOutOfRange { index: 3, .. })
        ));
        assert!(matches!(
            Topology::from_triangles(3, &[[0, 1, 1]]),
            Err(MeshError::DegenerateFace {
                vertex: VertexId(1),
                ..
            })
        ));
        assert!(matches!(
            Topology::from_triangles(4, &[[0, 1, 2], [0, 1, 3]]),
            Err(MeshError::InconsistentOrientation { .. })
        ));
        assert!(matches!(
            Topology::from_triangles(5, &[[0, 1, 2], [1, 0, 3], [0, 1, 4]]),
            Err(MeshError::NonManifoldEdge { .. })
        ));
        // Bow-tie: two triangles sharing only vertex 0.
        assert!(matches!(
            Topology::from_triangles(5, &[[0, 1, 2], [0, 3, 4]]),
            Err(MeshError::NonManifoldVertex {
                vertex: VertexId(0),
                ..
            })
        ));
        assert!(matches!(
            Topology::from_triangles(4, &[[0, 1, 2]]),
            Err(MeshError::IsolatedVertex { vertex: VertexId(3) })
        ));
    }
}
