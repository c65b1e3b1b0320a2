//! Disk and sphere parameterizations (thesis §2.1, §2.2), their exact embedding check and
//! their distortion.
//!
//! Every morph starts by embedding each mesh on a common domain: the unit disk for meshes
//! with one boundary loop ([`disk`]), the unit sphere for closed genus-0 meshes ([`sphere`]).
//! The embeddings are floating-point constructions; whether one *is* an embedding is decided
//! exactly by [`check`] (kernel predicates only), because the overlay downstream relies on it.
//! [`distortion`] measures how far an embedding is from the mesh's own metric.

pub mod check;
pub mod disk;
pub mod distortion;
pub mod error;
pub mod solve;
pub mod sphere;

pub use check::{check_disk, check_sphere, EmbeddingDefect};
pub use disk::{parameterize_disk, tutte_disk, DiskOptions, DiskParam, FlipPolicy, Spacing, Weights};
pub use error::ParamError;

use crate::mesh::Topology;

/// The topological invariants that decide which domain a mesh can be embedded on.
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
    /// O(V + E + F) time, O(V + E) memory.
    pub fn of(topology: &Topology) -> TopologySummary {
        let (v, e, f) = (
            topology.vertex_count(),
            topology.edge_count(),
            topology.face_count(),
        );
        let euler = v as i64 - e as i64 + f as i64;
        // Boundary loops: walk each unvisited boundary half-edge's loop once.
        let mut seen = vec![false; topology.halfedge_count()];
        let mut boundary_loops = 0;
        for h in topology.halfedges() {
            if topology.is_boundary_halfedge(h) && !seen[h.index()] {
                boundary_loops += 1;
                for g in topology.loop_from(h) {
                    seen[g.index()] = true;
                }
            }
        }
        // Components: union-find over edges.
        let mut parent: Vec<u32> = (0..v as u32).collect();
        fn find(parent: &mut [u32], mut x: u32) -> u32 {
            while parent[x as usize] != x {
                let p = parent[parent[x as usize] as usize];
                parent[x as usize] = p;
                x = p;
            }
            x
        }
        for edge in topology.edges() {
            let h = edge.halfedge();
            let (a, b) = (topology.origin(h).0, topology.target(h).0);
            let (ra, rb) = (find(&mut parent, a), find(&mut parent, b));
            if ra != rb {
                parent[ra.max(rb) as usize] = ra.min(rb);
            }
        }
        let components = (0..v as u32).filter(|&x| find(&mut parent, x) == x).count();
        TopologySummary {
            vertices: v,
            edges: e,
            faces: f,
            euler,
            boundary_loops,
            components,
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

    /// `Ok` for a disk, else [`ParamError::WrongTopology`] naming χ and the boundary count.
    ///
    /// # Errors
    /// [`ParamError::WrongTopology`].
    pub fn require_disk(&self) -> Result<(), ParamError> {
        if self.is_disk() {
            Ok(())
        } else {
            Err(self.wrong("a disk (one component, one boundary loop, Euler characteristic 1)"))
        }
    }

    /// `Ok` for a sphere, else [`ParamError::WrongTopology`] naming χ and the boundary count.
    ///
    /// # Errors
    /// [`ParamError::WrongTopology`].
    pub fn require_sphere(&self) -> Result<(), ParamError> {
        if self.is_sphere() {
            Ok(())
        } else {
            Err(self.wrong("a closed genus-0 surface (one component, no boundary, Euler characteristic 2)"))
        }
    }

    fn wrong(&self, expected: &'static str) -> ParamError {
        ParamError::WrongTopology {
            euler: self.euler,
            boundary_loops: self.boundary_loops,
            components: self.components,
            expected,
        }
    }
}
