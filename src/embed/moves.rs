//! Guarded moves: what moving vertices may do to a sphere embedding, decided exactly. The
//! relaxation (`param`) and the feature alignment (`align`) move vertices only in steps
//! these tests accept, so their results stay embeddings.

use crate::kernel::sphere::orient;
use crate::kernel::{Point3, Sign};
use crate::mesh::Topology;
use rayon::prelude::*;

/// Vertex rings in CSR form: `ring(v)` lists v's neighbours counterclockwise, and the
/// faces around v are exactly (v, ring[i], ring[i + 1]) cyclically (closed triangle mesh).
pub(crate) struct Rings {
    start: Vec<u32>,
    nbr: Vec<u32>,
}

impl Rings {
    pub(crate) fn new(topology: &Topology) -> Rings {
        let mut start = Vec::with_capacity(topology.vertex_count() + 1);
        let mut nbr = Vec::with_capacity(topology.halfedge_count());
        start.push(0);
        for v in topology.vertices() {
            nbr.extend(topology.neighbors(v).map(|w| w.0));
            start.push(nbr.len() as u32);
        }
        Rings { start, nbr }
    }

    #[inline]
    pub(crate) fn ring(&self, v: usize) -> &[u32] {
        &self.nbr[self.slots(v)]
    }

    /// The positions of `ring(v)` in the concatenation of all rings, for per-neighbour
    /// data stored alongside.
    #[inline]
    pub(crate) fn slots(&self, v: usize) -> std::ops::Range<usize> {
        self.start[v] as usize..self.start[v + 1] as usize
    }

    /// Number of vertices.
    pub(crate) fn vertex_count(&self) -> usize {
        self.start.len() - 1
    }

    /// Total length of all rings (twice the edge count).
    pub(crate) fn slot_count(&self) -> usize {
        self.nbr.len()
    }

    /// True when every triangle (q, ring[i], ring[i+1]) is positively oriented, i.e. v may
    /// sit at q with its neighbours where they are (exact).
    #[inline]
    pub(crate) fn star_positive(&self, v: usize, q: Point3, dirs: &[Point3]) -> bool {
        let r = self.ring(v);
        let k = r.len();
        (0..k).all(|i| orient(q, dirs[r[i] as usize], dirs[r[(i + 1) % k] as usize]) == Sign::Positive)
    }

    /// Greedy colouring: no two adjacent vertices share a colour. Returns the classes.
    pub(crate) fn colour_classes(&self, skip: &[bool]) -> Vec<Vec<u32>> {
        let n = self.vertex_count();
        let mut colour = vec![u32::MAX; n];
        let mut classes: Vec<Vec<u32>> = Vec::new();
        let mut used: Vec<bool> = Vec::new();
        for v in 0..n {
            if skip[v] {
                continue;
            }
            used.clear();
            used.resize(classes.len() + 1, false);
            for &w in self.ring(v) {
                let c = colour[w as usize];
                if (c as usize) < used.len() {
                    used[c as usize] = true;
                }
            }
            let c = used.iter().position(|&u| !u).unwrap_or(classes.len());
            if c == classes.len() {
                classes.push(Vec::new());
            }
            colour[v] = c as u32;
            classes[c].push(v as u32);
        }
        classes
    }
}

/// True when moving every vertex from `old` to `new` keeps an embedding an embedding.
///
/// Exact and rigorous: imagine the vertices moving one at a time in index order, each
/// along the segment from its old to its new direction. A triangle's determinant is linear
/// in any one of its corners, so it stays positive along a single move when it is positive
/// before and after; hence it suffices that each triangle is positive in the four states
/// "none / its lowest / its two lowest / all of its corners moved" (the first is given).
/// All triangles positive along a continuous path keeps the cover count, so the result is
/// again an embedding. 3 orientation tests per face, in parallel.
pub fn simultaneous_move_keeps_embedding(topology: &Topology, old: &[Point3], new: &[Point3]) -> bool {
    let faces: Vec<[u32; 3]> = topology
        .faces()
        .map(|f| topology.triangle(f).map(|v| v.0))
        .collect();
    moves_keep_embedding(&faces, old, new)
}

/// [`simultaneous_move_keeps_embedding`] on a prepared triangle list.
pub(crate) fn moves_keep_embedding(faces: &[[u32; 3]], old: &[Point3], new: &[Point3]) -> bool {
    faces.par_iter().all(|&tri| {
        let mut order = [0usize, 1, 2];
        order.sort_by_key(|&i| tri[i]);
        let mut cur = tri.map(|v| old[v as usize]);
        order.iter().all(|&i| {
            let v = tri[i] as usize;
            if new[v] == old[v] {
                return true;
            }
            cur[i] = new[v];
            orient(cur[0], cur[1], cur[2]) == Sign::Positive
        })
    })
}
