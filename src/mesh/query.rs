//! Global topological queries on a [`Topology`]: boundary loops, connected components,
//! Euler characteristic, genus, and the closed / disk / sphere tests that decide which
//! embedding (disk or sphere, thesis §2) a mesh can take.
//!
//! All queries are O(V + E + F) walks over the flat half-edge arrays; none needs geometry.
//! They are recomputed on each call (a `Topology` is immutable, so callers that need a
//! result often may keep it).

use super::data::{FaceData, VertexData};
use super::handles::{FaceId, HalfedgeId, VertexId};
use super::topology::Topology;

/// One boundary loop: its boundary half-edges (those with no face on their left) in
/// `next` order. For a counterclockwise mesh the loop runs clockwise around the hole as
/// seen from the surface's front, i.e. with the hole on its left.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct BoundaryLoop {
    /// The boundary half-edges, in order; `next` of the last is the first.
    pub halfedges: Vec<HalfedgeId>,
}

impl BoundaryLoop {
    /// Number of half-edges (equal to the number of vertices on the loop).
    pub fn len(&self) -> usize {
        self.halfedges.len()
    }

    /// True for a loop without half-edges (never produced by [`Topology::boundary_loops`]).
    pub fn is_empty(&self) -> bool {
        self.halfedges.is_empty()
    }

    /// The vertices of the loop, in order: the origin of each half-edge.
    pub fn vertices<'a>(&'a self, topo: &'a Topology) -> impl ExactSizeIterator<Item = VertexId> + 'a {
        self.halfedges.iter().map(move |&h| topo.origin(h))
    }
}

/// Connected components: a label per vertex and per face, in `0..count`.
///
/// Labels are assigned in order of each component's smallest face, so they are
/// deterministic for a given topology.
#[derive(Clone, Debug, PartialEq)]
pub struct Components {
    /// Component label of every vertex.
    pub vertex: VertexData<u32>,
    /// Component label of every face.
    pub face: FaceData<u32>,
    /// Number of components.
    pub count: usize,
}

impl Components {
    /// Number of faces in each component, indexed by label.
    pub fn face_counts(&self) -> Vec<usize> {
        let mut c = vec![0usize; self.count];
        for &l in self.face.values() {
            c[l as usize] += 1;
        }
        c
    }
}

impl Topology {
    /// The boundary loops, each as its half-edges in `next` order. Loops are listed in
    /// order of their smallest half-edge, and each starts at that half-edge.
    ///
    /// # Complexity
    /// O(H) time, O(H) bits of scratch.
    ///
    /// # Example
    /// ```
    /// use shapespace::mesh::Topology;
    /// // A square ring: two boundary loops of four edges, χ = 0, genus 0.
    /// let ring = [[0, 1, 5], [0, 5, 4], [1, 2, 6], [1, 6, 5], [2, 3, 7], [2, 7, 6], [3, 0, 4], [3, 4, 7]];
    /// let t = Topology::from_triangles(8, &ring)?;
    /// let loops = t.boundary_loops();
    /// assert_eq!(loops.iter().map(|l| l.len()).collect::<Vec<_>>(), vec![4, 4]);
    /// assert_eq!((t.euler_characteristic(), t.genus(), t.is_disk()), (0, Some(0), false));
    /// # Ok::<(), shapespace::mesh::MeshError>(())
    /// ```
    pub fn boundary_loops(&self) -> Vec<BoundaryLoop> {
        let mut seen = vec![false; self.halfedge_count()];
        let mut loops = Vec::new();
        for h in self.halfedges() {
            if seen[h.index()] || !self.is_boundary_halfedge(h) {
                continue;
            }
            let halfedges: Vec<HalfedgeId> = self.loop_from(h).collect();
            for &g in &halfedges {
                seen[g.index()] = true;
            }
            loops.push(BoundaryLoop { halfedges });
        }
        loops
    }

    /// Number of boundary loops (holes); 0 for a closed surface. O(H).
    pub fn boundary_loop_count(&self) -> usize {
        let mut seen = vec![false; self.halfedge_count()];
        let mut count = 0;
        for h in self.halfedges() {
            if seen[h.index()] || !self.is_boundary_halfedge(h) {
                continue;
            }
            count += 1;
            for g in self.loop_from(h) {
                seen[g.index()] = true;
            }
        }
        count
    }

    /// Connected components, by breadth-first search over faces sharing an edge.
    ///
    /// Since every vertex is used by a face and every vertex star is one fan (the builder
    /// checks both), faces sharing only a vertex are also connected through edges, so
    /// this is the component structure of the whole surface.
    ///
    /// # Complexity
    /// O(V + H).
    pub fn components(&self) -> Components {
        const UNSET: u32 = u32::MAX;
        let mut face = vec![UNSET; self.face_count()];
        let mut queue: Vec<FaceId> = Vec::new();
        let mut count = 0u32;
        for f0 in self.faces() {
            if face[f0.index()] != UNSET {
                continue;
            }
            face[f0.index()] = count;
            queue.clear();
            queue.push(f0);
            while let Some(f) = queue.pop() {
                for h in self.face_halfedges(f) {
                    let g = self.face(h.twin());
                    if g.is_some() && face[g.index()] == UNSET {
                        face[g.index()] = count;
                        queue.push(g);
                    }
                }
            }
            count += 1;
        }
        let vertex: VertexData<u32> = self
            .vertices()
            .map(|v| {
                // Every vertex has at least one face; its outgoing half-edge before the
                // boundary one (or any, for an interior vertex) has a face.
                let h = self.rotate_ccw(self.vertex_halfedge(v));
                let f = if self.face(h).is_some() {
                    self.face(h)
                } else {
                    self.face(self.vertex_halfedge(v))
                };
                face[f.index()]
            })
            .collect();
        Components {
            vertex,
            face: FaceData::from_vec(face),
            count: count as usize,
        }
    }

    /// Number of connected components. O(V + H).
    pub fn component_count(&self) -> usize {
        self.components().count
    }

    /// The Euler characteristic χ = V − E + F (faces only; boundary loops are not faces).
    #[inline]
    pub fn euler_characteristic(&self) -> i64 {
        self.vertex_count() as i64 - self.edge_count() as i64 + self.face_count() as i64
    }

    /// Total genus g = Σ g_c over components, from χ = Σ_c (2 − 2 g_c − b_c), i.e.
    /// g = (2 C − B − χ) / 2 with C components and B boundary loops.
    ///
    /// For a topology from the builder (an oriented 2-manifold) this is always `Some`; it
    /// is `None` only if the counts are inconsistent (2C − B − χ negative or odd), which
    /// [`Topology::validate`] would also report.
    ///
    /// # Complexity
    /// O(V + H).
    pub fn genus(&self) -> Option<u32> {
        genus_from_counts(
            self.euler_characteristic(),
            self.component_count(),
            self.boundary_loop_count(),
        )
    }

    /// True when the surface has no boundary. O(H).
    pub fn is_closed(&self) -> bool {
        self.halfedges().all(|h| !self.is_boundary_halfedge(h))
    }

    /// True for a topological disk: one component, one boundary loop, χ = 1 (hence
    /// genus 0). This is the precondition of the disk embedding.
    pub fn is_disk(&self) -> bool {
        self.euler_characteristic() == 1 && self.boundary_loop_count() == 1 && self.component_count() == 1
    }

    /// True for a topological sphere: closed, one component, χ = 2. This is the
    /// precondition of the sphere embedding.
    pub fn is_sphere(&self) -> bool {
        self.euler_characteristic() == 2 && self.is_closed() && self.component_count() == 1
    }
}

/// The topological invariants that decide which domain a mesh can be embedded on, counted
/// once so that a caller testing several of them does not walk the mesh again.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct TopologySummary {
    /// Vertex count V.
    pub vertices: usize,
    /// Edge count E.
    pub edges: usize,
    /// Face count F.
    pub faces: usize,
    /// Euler characteristic χ = V − E + F (1 for a disk, 2 for a sphere).
    pub euler: i64,
    /// Number of boundary loops.
    pub boundary_loops: usize,
    /// Number of connected components.
    pub components: usize,
}

impl TopologySummary {
    /// Counts V, E, F, boundary loops and components.
    ///
    /// # Complexity
    /// O(V + H) time and memory.
    pub fn of(topology: &Topology) -> TopologySummary {
        TopologySummary {
            vertices: topology.vertex_count(),
            edges: topology.edge_count(),
            faces: topology.face_count(),
            euler: topology.euler_characteristic(),
            boundary_loops: topology.boundary_loop_count(),
            components: topology.component_count(),
        }
    }

    /// True for a topological disk: one component, one boundary loop, χ = 1.
    pub fn is_disk(&self) -> bool {
        self.components == 1 && self.boundary_loops == 1 && self.euler == 1
    }

    /// True for a topological sphere: one component, no boundary, χ = 2.
    pub fn is_sphere(&self) -> bool {
        self.components == 1 && self.boundary_loops == 0 && self.euler == 2
    }

    /// The total genus g = (2C − B − χ) / 2.
    pub fn genus(&self) -> Option<u32> {
        genus_from_counts(self.euler, self.components, self.boundary_loops)
    }
}

/// "C component(s), B boundary loop(s) and genus g", as errors name a mesh that does not fit.
impl std::fmt::Display for TopologySummary {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{} component(s), {} boundary loop(s) and genus ",
            self.components, self.boundary_loops
        )?;
        match self.genus() {
            Some(g) => write!(f, "{g}"),
            None => f.write_str("?"),
        }
    }
}

/// g = (2C − B − χ) / 2, or `None` when that is negative or not an integer.
pub(crate) fn genus_from_counts(chi: i64, components: usize, boundary_loops: usize) -> Option<u32> {
    let twice = 2 * components as i64 - boundary_loops as i64 - chi;
    if twice < 0 || twice % 2 != 0 {
        return None;
    }
    u32::try_from(twice / 2).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn square_is_a_disk_with_one_loop() {
        let t = Topology::from_triangles(4, &[[0, 1, 2], [0, 2, 3]]).expect("valid");
        let loops = t.boundary_loops();
        assert_eq!(loops.len(), 1);
        let vs: Vec<u32> = loops[0].vertices(&t).map(|v| v.0).collect();
        assert_eq!(vs.len(), 4);
        // The boundary runs against the faces: 0 → 3 → 2 → 1 up to rotation.
        let i = vs.iter().position(|&v| v == 0).expect("0 on the loop");
        let rotated: Vec<u32> = vs[i..].iter().chain(&vs[..i]).copied().collect();
        assert_eq!(rotated, vec![0, 3, 2, 1]);
        assert!(t.is_disk());
        assert!(!t.is_sphere());
        assert!(!t.is_closed());
        assert_eq!(t.genus(), Some(0));
        assert_eq!(t.euler_characteristic(), 1);
    }

    #[test]
    fn two_triangles_apart_are_two_components() {
        let t = Topology::from_triangles(6, &[[0, 1, 2], [3, 4, 5]]).expect("valid");
        let c = t.components();
        assert_eq!(c.count, 2);
        assert_eq!(c.vertex.values(), &[0, 0, 0, 1, 1, 1]);
        assert_eq!(c.face.values(), &[0, 1]);
        assert_eq!(c.face_counts(), vec![1, 1]);
        assert_eq!(t.boundary_loop_count(), 2);
        assert_eq!(t.genus(), Some(0));
        assert!(!t.is_disk());
    }

    #[test]
    fn genus_counts_reject_inconsistency() {
        assert_eq!(genus_from_counts(2, 1, 0), Some(0));
        assert_eq!(genus_from_counts(0, 1, 0), Some(1));
        assert_eq!(genus_from_counts(-6, 1, 0), Some(4));
        assert_eq!(genus_from_counts(1, 1, 0), None);
        assert_eq!(genus_from_counts(4, 1, 0), None);
    }
}
