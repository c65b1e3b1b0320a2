//! The base domain and its recursive 1-to-4 refinement (thesis §3.7).
//!
//! Level 0 is the icosahedron on the unit sphere; level ℓ + 1 splits every edge of level ℓ
//! at its normalised midpoint and every triangle into four. Old vertices keep their ids
//! and positions bit for bit, new ones are appended (one per edge of the level before, in
//! edge order), so the vertices of level k are exactly the ids below
//! [`Refinement::vertex_count_at`]`(k)` at every finer level. Each vertex remembers the
//! two vertices of the coarser level whose edge it split: that is where point location of
//! the vertex in a base embedding starts walking ([`super::locate_refinement`]).

use super::error::RemeshError;
use crate::kernel::{sphere::orient, vec, Point3, Sign};
use crate::mesh::{Topology, VertexData, VertexId};

/// The largest level [`Refinement::level`] builds: 10·4¹⁰ + 2 ≈ 10.5 M vertices.
pub const MAX_LEVEL: usize = 10;

/// A refined base domain: one topology with unit-sphere positions, and for every vertex
/// the parents it was split from.
#[derive(Clone, Debug, PartialEq)]
pub struct Refinement {
    topology: Topology,
    positions: VertexData<Point3>,
    parents: VertexData<[VertexId; 2]>,
    counts: Vec<usize>,
}

impl Refinement {
    /// Level 0: the regular icosahedron, vertices at the normalised (0, ±1, ±φ) and their
    /// cyclic permutations, faces counterclockwise seen from outside.
    pub fn icosahedron() -> Refinement {
        let phi = (1.0 + 5f64.sqrt()) / 2.0;
        let mut raw: Vec<Point3> = Vec::with_capacity(12);
        for s in [1.0, -1.0] {
            for t in [phi, -phi] {
                raw.push([0.0, s, t]);
                raw.push([s, t, 0.0]);
                raw.push([t, 0.0, s]);
            }
        }
        // Edges have length 2, the next distance is 2φ ≈ 3.24: a triple of mutually
        // adjacent corners is a face.
        let near = |i: usize, j: usize| vec::norm(vec::sub(raw[i], raw[j])) < 2.5;
        let positions: Vec<Point3> = raw.iter().map(|&p| vec::normalize(p)).collect();
        let mut faces = Vec::with_capacity(20);
        for i in 0..12 {
            for j in i + 1..12 {
                for k in j + 1..12 {
                    if near(i, j) && near(j, k) && near(i, k) {
                        let (i, j, k) = (i as u32, j as u32, k as u32);
                        let ccw = orient(
                            positions[i as usize],
                            positions[j as usize],
                            positions[k as usize],
                        );
                        faces.push(if ccw == Sign::Positive {
                            [i, j, k]
                        } else {
                            [i, k, j]
                        });
                    }
                }
            }
        }
        #[allow(clippy::expect_used)]
        let topology = Topology::from_triangles(12, &faces).expect("the icosahedron is a closed manifold");
        Refinement {
            topology,
            positions: VertexData::from_vec(positions),
            parents: (0..12).map(|v| [VertexId(v), VertexId(v)]).collect(),
            counts: vec![12],
        }
    }

    /// The icosahedron refined `level` times.
    ///
    /// # Errors
    /// [`RemeshError::LevelTooHigh`] above [`MAX_LEVEL`].
    ///
    /// # Complexity
    /// O(4^level) time and memory.
    pub fn level(level: usize) -> Result<Refinement, RemeshError> {
        if level > MAX_LEVEL {
            return Err(RemeshError::LevelTooHigh {
                level,
                max: MAX_LEVEL,
            });
        }
        let mut r = Refinement::icosahedron();
        for _ in 0..level {
            r = r.refine();
        }
        Ok(r)
    }

    /// The next level: every edge split at its normalised midpoint, every triangle
    /// `a b c` into `a m_ab m_ca`, `m_ab b m_bc`, `m_ca m_bc c` and `m_ab m_bc m_ca`
    /// (orientation kept). Old vertex ids and positions are kept; the midpoint of edge `e`
    /// gets id `V + e`.
    ///
    /// # Complexity
    /// O(V + F).
    pub fn refine(&self) -> Refinement {
        let t = &self.topology;
        let n = t.vertex_count();
        let mut positions = self.positions.values().to_vec();
        let mut parents = self.parents.values().to_vec();
        positions.reserve(t.edge_count());
        parents.reserve(t.edge_count());
        for e in t.edges() {
            let h = e.halfedge();
            let (a, b) = (t.origin(h), t.target(h));
            positions.push(vec::normalize(vec::add(self.positions[a], self.positions[b])));
            parents.push([a, b]);
        }
        let mid = |h: crate::mesh::HalfedgeId| (n + h.edge().index()) as u32;
        let mut faces = Vec::with_capacity(4 * t.face_count());
        for f in t.faces() {
            let h0 = t.face_halfedge(f);
            let h1 = t.next(h0);
            let h2 = t.next(h1);
            let [a, b, c] = [h0, h1, h2].map(|h| t.origin(h).0);
            let (mab, mbc, mca) = (mid(h0), mid(h1), mid(h2));
            faces.push([a, mab, mca]);
            faces.push([mab, b, mbc]);
            faces.push([mca, mbc, c]);
            faces.push([mab, mbc, mca]);
        }
        #[allow(clippy::expect_used)]
        let topology = Topology::from_triangles(positions.len(), &faces)
            .expect("a 1-to-4 split of a closed manifold is a closed manifold");
        let mut counts = self.counts.clone();
        counts.push(positions.len());
        Refinement {
            topology,
            positions: VertexData::from_vec(positions),
            parents: VertexData::from_vec(parents),
            counts,
        }
    }

    /// The refinement level ℓ (0 for the icosahedron).
    pub fn depth(&self) -> usize {
        self.counts.len() - 1
    }

    /// The topology of the finest level: the common connectivity of every sampled base.
    pub fn topology(&self) -> &Topology {
        &self.topology
    }

    /// Unit-sphere positions of the finest level's vertices.
    pub fn positions(&self) -> &VertexData<Point3> {
        &self.positions
    }

    /// The two vertices of the coarser level whose edge `v` split; `[v, v]` for a vertex
    /// of level 0.
    pub fn parents(&self, v: VertexId) -> [VertexId; 2] {
        self.parents[v]
    }

    /// Number of vertices of level `k` (≤ [`Self::depth`]): 10·4ᵏ + 2. The vertices of
    /// level `k` are the ids below it.
    pub fn vertex_count_at(&self, k: usize) -> Option<usize> {
        self.counts.get(k).copied()
    }

    /// The ids first introduced at level `k`: `count(k − 1)..count(k)`.
    pub fn new_at(&self, k: usize) -> Option<std::ops::Range<usize>> {
        let hi = *self.counts.get(k)?;
        let lo = if k == 0 { 0 } else { self.counts[k - 1] };
        Some(lo..hi)
    }
}
