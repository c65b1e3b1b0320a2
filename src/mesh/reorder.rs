//! Spatially coherent renumbering of a mesh.
//!
//! Algorithms that walk a mesh spatially (the overlay's traversal, sweeps of neighbouring
//! vertices) touch elements that are near each other in space one after another. When the
//! ids follow no spatial order — random point sets, meshes concatenated or edited — every
//! step of such a walk lands on a different cache line, and on meshes that do not fit in
//! cache the time per element grows with the size. [`Renumbering::spatial`] numbers the
//! vertices along a Z-order (Morton) curve of their positions, and edges and faces by
//! their smallest new vertex id, so ids that are close are, mostly, close in space.
//! [`Topology::renumbered`] builds the isomorphic topology in O(n) (no re-validation: a
//! renumbering of a valid topology is valid). The renumbering is itself a pass of random
//! accesses, so it pays only on meshes whose ids are scattered ([`is_scattered`]); meshes
//! from files and generators are usually numbered coherently already.

use super::data::VertexData;
use super::geometry::Mesh;
use super::handles::{EdgeId, FaceId, HalfedgeId, VertexId};
use super::topology::Topology;
use crate::kernel::Point3;
use rayon::prelude::*;

/// A bijection between a topology's elements and new ids. The lists are indexed by new
/// id and hold the old one; half-edges follow their edge and keep their direction (new
/// half-edge `2e' + s` is old `2e + s` when edge `e'` is old `e`), so edge parameters and
/// corner orders survive.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct Renumbering {
    /// Old vertex of each new vertex.
    pub vertices: Vec<VertexId>,
    /// Old edge of each new edge.
    pub edges: Vec<EdgeId>,
    /// Old face of each new face.
    pub faces: Vec<FaceId>,
}

/// Z-order key of `p` in the box `[lo, lo + 1/scale)`: 21 bits per axis, interleaved.
fn morton(p: Point3, lo: Point3, scale: Point3) -> u64 {
    fn spread(x: u64) -> u64 {
        let mut x = x & 0x1f_ffff;
        x = (x | x << 32) & 0x001f_0000_0000_ffff;
        x = (x | x << 16) & 0x001f_0000_ff00_00ff;
        x = (x | x << 8) & 0x100f_00f0_0f00_f00f;
        x = (x | x << 4) & 0x10c3_0c30_c30c_30c3;
        x = (x | x << 2) & 0x1249_2492_4924_9249;
        x
    }
    let q = |i: usize| {
        let t = (p[i] - lo[i]) * scale[i];
        // NaN and out-of-box coordinates clamp (the order is a heuristic, never a decision).
        if t.is_finite() {
            t.clamp(0.0, 2_097_151.0) as u64
        } else {
            0
        }
    };
    spread(q(0)) | spread(q(1)) << 1 | spread(q(2)) << 2
}

/// The vertices in Z-order of `positions` within their bounding box (new → old), ties
/// by index. Non-finite coordinates sort as the box's low corner.
pub fn z_order(positions: &[Point3]) -> Vec<VertexId> {
    let finite = positions.iter().filter(|p| p.iter().all(|c| c.is_finite()));
    let (mut lo, mut hi) = ([f64::INFINITY; 3], [f64::NEG_INFINITY; 3]);
    for p in finite {
        for i in 0..3 {
            lo[i] = lo[i].min(p[i]);
            hi[i] = hi[i].max(p[i]);
        }
    }
    let scale = std::array::from_fn(|i| {
        let w = hi[i] - lo[i];
        if w > 0.0 && w.is_finite() {
            2_097_151.0 / w
        } else {
            0.0
        }
    });
    let mut keyed: Vec<(u64, u32)> = positions
        .par_iter()
        .enumerate()
        .map(|(v, &p)| (morton(p, lo, scale), v as u32))
        .collect();
    keyed.par_sort_unstable();
    keyed.into_iter().map(|(_, v)| VertexId(v)).collect()
}

/// Whether the ids of `topology` look spatially random: the median id distance between
/// the ends of (up to 4096 evenly sampled) edges exceeds 1/32 of the vertex count. In a
/// coherent numbering (Z-order, breadth-first, scan lines) most neighbours are close in
/// id; in a random one the median distance is about a third of the count. Small meshes
/// (under 16,384 vertices) fit in cache and are never scattered.
pub fn is_scattered(topology: &Topology) -> bool {
    let (n, ne) = (topology.vertex_count(), topology.edge_count());
    if n < 1 << 14 || ne == 0 {
        return false;
    }
    let step = ne.div_ceil(4096);
    let mut gaps: Vec<usize> = (0..ne)
        .step_by(step)
        .map(|e| {
            let h = EdgeId::new(e).halfedge();
            topology.origin(h).index().abs_diff(topology.target(h).index())
        })
        .collect();
    let mid = gaps.len() / 2;
    *gaps.select_nth_unstable(mid).1 > n / 32
}

/// Stable counting sort of `0..keys.len()` by `keys` (each `< buckets`): the order of the
/// indices, as new → old.
fn counting_order(keys: &[u32], buckets: usize) -> Vec<u32> {
    let mut start = vec![0u32; buckets + 1];
    for &k in keys {
        start[k as usize + 1] += 1;
    }
    for i in 0..buckets {
        start[i + 1] += start[i];
    }
    let mut out = vec![0u32; keys.len()];
    for (i, &k) in keys.iter().enumerate() {
        let s = &mut start[k as usize];
        out[*s as usize] = i as u32;
        *s += 1;
    }
    out
}

/// Inverse of a new → old list.
fn inverse(new_to_old: impl ExactSizeIterator<Item = usize>) -> Vec<u32> {
    let mut old_to_new = vec![0u32; new_to_old.len()];
    for (new, old) in new_to_old.enumerate() {
        old_to_new[old] = new as u32;
    }
    old_to_new
}

impl Renumbering {
    /// The identity on `topology`.
    pub fn identity(topology: &Topology) -> Renumbering {
        Renumbering {
            vertices: topology.vertices().collect(),
            edges: topology.edges().collect(),
            faces: topology.faces().collect(),
        }
    }

    /// Vertices in Z-order of `positions` (one per vertex), edges and faces by their
    /// smallest new vertex id (ties in old order). Deterministic; O(n log n) for the
    /// vertex sort, O(n) for the rest.
    ///
    /// # Panics
    /// If `positions` does not have one entry per vertex of `topology`.
    pub fn spatial(topology: &Topology, positions: &[Point3]) -> Renumbering {
        assert_eq!(
            positions.len(),
            topology.vertex_count(),
            "one position per vertex"
        );
        let vertices = z_order(positions);
        let new_vertex = inverse(vertices.iter().map(|v| v.index()));
        let nv = topology.vertex_count();
        let edge_keys: Vec<u32> = topology
            .edges()
            .map(|e| {
                let h = e.halfedge();
                new_vertex[topology.origin(h).index()].min(new_vertex[topology.target(h).index()])
            })
            .collect();
        let face_keys: Vec<u32> = topology
            .faces()
            .map(|f| {
                topology
                    .face_vertices(f)
                    .map(|v| new_vertex[v.index()])
                    .min()
                    .unwrap_or(0)
            })
            .collect();
        Renumbering {
            vertices,
            edges: counting_order(&edge_keys, nv).into_iter().map(EdgeId).collect(),
            faces: counting_order(&face_keys, nv).into_iter().map(FaceId).collect(),
        }
    }

    /// Appends the identity on elements past the renumbered ones, up to the given counts
    /// (for elements added after the renumbering was computed, which keep their ids).
    pub fn extended(mut self, vertices: usize, edges: usize, faces: usize) -> Renumbering {
        let grow = |n: usize, to: usize| n..to.max(n);
        self.vertices
            .extend(grow(self.vertices.len(), vertices).map(VertexId::new));
        self.edges.extend(grow(self.edges.len(), edges).map(EdgeId::new));
        self.faces.extend(grow(self.faces.len(), faces).map(FaceId::new));
        self
    }

    /// The old half-edge of new half-edge `h`.
    #[inline]
    pub fn old_halfedge(&self, h: HalfedgeId) -> HalfedgeId {
        HalfedgeId((self.edges[h.index() >> 1].0 << 1) | (h.0 & 1))
    }

    /// Carries per-vertex values indexed by old id over to the new ids.
    pub fn vertex_values<T: Copy + Send + Sync>(&self, old: &[T]) -> Vec<T> {
        self.vertices.par_iter().map(|v| old[v.index()]).collect()
    }
}

impl Mesh {
    /// The same mesh with the ids of `r` (see [`Topology::renumbered`]).
    ///
    /// # Panics
    /// If `r` is not a bijection on this mesh's elements.
    pub fn renumbered(&self, r: &Renumbering) -> Mesh {
        Mesh {
            topology: self.topology.renumbered(r),
            positions: VertexData::from_vec(r.vertex_values(self.positions.values())),
        }
    }
}

impl Topology {
    /// The isomorphic topology with the ids of `r` (new element `i` is old element
    /// `r.….[i]`). O(n); the result is valid because `self` is.
    ///
    /// # Panics
    /// If `r` is not a bijection on this topology's vertices, edges and faces.
    pub fn renumbered(&self, r: &Renumbering) -> Topology {
        assert!(
            r.vertices.len() == self.vertex_count()
                && r.edges.len() == self.edge_count()
                && r.faces.len() == self.face_count(),
            "renumbering of another topology"
        );
        let new_vertex = inverse(r.vertices.iter().map(|v| v.index()));
        let new_edge = inverse(r.edges.iter().map(|e| e.index()));
        let new_face = inverse(r.faces.iter().map(|f| f.index()));
        let he = |h: HalfedgeId| HalfedgeId((new_edge[h.index() >> 1] << 1) | (h.0 & 1));
        type Halves = (Vec<HalfedgeId>, Vec<HalfedgeId>);
        type Ends = (Vec<VertexId>, Vec<FaceId>);
        let ((he_next, he_prev), (he_origin, he_face)): (Halves, Ends) = (0..self.halfedge_count() as u32)
            .into_par_iter()
            .map(|h| {
                let old = r.old_halfedge(HalfedgeId(h)).index();
                let f = self.he_face[old];
                (
                    (he(self.he_next[old]), he(self.he_prev[old])),
                    (
                        VertexId(new_vertex[self.he_origin[old].index()]),
                        if f.is_some() {
                            FaceId(new_face[f.index()])
                        } else {
                            FaceId::NONE
                        },
                    ),
                )
            })
            .unzip();
        Topology {
            he_next,
            he_prev,
            he_origin,
            he_face,
            v_halfedge: r
                .vertices
                .par_iter()
                .map(|v| he(self.v_halfedge[v.index()]))
                .collect(),
            f_halfedge: r
                .faces
                .par_iter()
                .map(|f| he(self.f_halfedge[f.index()]))
                .collect(),
        }
    }
}
