//! Topology surgery: operations that change connectivity return a **new** [`Topology`]
//! plus explicit remap tables between old and new handles (no tombstones, no handle
//! invalidation surprises). Per-element data follows with [`VertexRemap::pull_back`].
//!
//! The new topology goes through the validating builder, so it is a valid oriented
//! 2-manifold or the operation fails with the builder's error (with handles translated
//! back to the old topology).

use super::data::{FaceData, VertexData};
use super::error::MeshError;
use super::handles::{FaceId, HalfedgeId, VertexId};
use super::topology::Topology;

/// Vertex correspondence between an old topology and a new one made from it.
#[derive(Clone, Debug, PartialEq)]
pub struct VertexRemap {
    /// For each old vertex, its new handle, or [`VertexId::NONE`] if it was removed.
    pub old_to_new: VertexData<VertexId>,
    /// For each new vertex, the old vertex it came from.
    pub new_to_old: VertexData<VertexId>,
}

/// Face correspondence between an old topology and a new one made from it.
#[derive(Clone, Debug, PartialEq)]
pub struct FaceRemap {
    /// For each old face, its new handle, or [`FaceId::NONE`] if it was removed.
    pub old_to_new: FaceData<FaceId>,
    /// For each new face, the old face it came from.
    pub new_to_old: FaceData<FaceId>,
}

impl VertexRemap {
    /// The new handle of old vertex `v`, if it survived (and is in range).
    pub fn to_new(&self, v: VertexId) -> Option<VertexId> {
        self.old_to_new.get(v).copied().filter(|n| n.is_some())
    }

    /// The old vertex of new vertex `v`, if `v` is in range.
    pub fn to_old(&self, v: VertexId) -> Option<VertexId> {
        self.new_to_old.get(v).copied()
    }

    /// Carries per-vertex data of the old topology over to the new one (e.g. positions).
    /// `old` must have one entry per old vertex; `None` if it is too short.
    pub fn pull_back<T: Clone>(&self, old: &VertexData<T>) -> Option<VertexData<T>> {
        self.new_to_old
            .values()
            .iter()
            .map(|&o| old.get(o).cloned())
            .collect::<Option<Vec<T>>>()
            .map(VertexData::from_vec)
    }
}

impl FaceRemap {
    /// The new handle of old face `f`, if it survived (and is in range).
    pub fn to_new(&self, f: FaceId) -> Option<FaceId> {
        self.old_to_new.get(f).copied().filter(|n| n.is_some())
    }

    /// The old face of new face `f`, if `f` is in range.
    pub fn to_old(&self, f: FaceId) -> Option<FaceId> {
        self.new_to_old.get(f).copied()
    }

    /// Carries per-face data of the old topology over to the new one; `None` if `old`
    /// is too short.
    pub fn pull_back<T: Clone>(&self, old: &FaceData<T>) -> Option<FaceData<T>> {
        self.new_to_old
            .values()
            .iter()
            .map(|&o| old.get(o).cloned())
            .collect::<Option<Vec<T>>>()
            .map(FaceData::from_vec)
    }
}

/// The result of [`Topology::submesh`].
#[derive(Clone, Debug, PartialEq)]
pub struct Submesh {
    /// The new topology.
    pub topology: Topology,
    /// Old ↔ new vertices (vertices used by no selected face are removed).
    pub vertices: VertexRemap,
    /// Old ↔ new faces.
    pub faces: FaceRemap,
}

impl Topology {
    /// The sub-surface made of the selected faces. New faces are the selected ones in
    /// increasing old order (duplicates in `faces` are ignored); new vertices are the old
    /// vertices they use, in increasing old order. Both remaps are therefore monotone.
    ///
    /// # Errors
    /// [`MeshError::FaceOutOfRange`] for a face handle past the face count;
    /// [`MeshError::Empty`] for an empty selection; [`MeshError::NonManifoldVertex`]
    /// (naming the *old* vertex) when the selection touches itself at a vertex, e.g. two
    /// faces sharing only a corner.
    ///
    /// # Complexity
    /// O(V + H + k log k) for k selected faces.
    pub fn submesh(&self, faces: &[FaceId]) -> Result<Submesh, MeshError> {
        let mut selected: Vec<FaceId> = faces.to_vec();
        selected.sort_unstable();
        selected.dedup();
        if let Some(&f) = selected.iter().find(|f| f.index() >= self.face_count()) {
            return Err(MeshError::FaceOutOfRange {
                face: f,
                face_count: self.face_count(),
            });
        }
        let mut keep = vec![false; self.face_count()];
        for &f in &selected {
            keep[f.index()] = true;
        }
        self.rebuild(&keep)
    }

    /// Removes vertex `v` and every face incident to it. For an interior vertex this
    /// leaves a hole bounded by `v`'s link (the sphere minus a vertex star is a disk,
    /// which is how a sphere is cut open for the stereographic embedding); for a boundary
    /// vertex the hole joins the boundary. Neighbours left with no face are removed too.
    ///
    /// New vertices are the surviving old ones in increasing order; new faces are the
    /// old faces not incident to `v`, in increasing order.
    ///
    /// # Errors
    /// [`MeshError::VertexOutOfRange`] for a handle past the vertex count;
    /// [`MeshError::Empty`] when every face touches `v`; [`MeshError::NonManifoldVertex`]
    /// (old handle) if the remainder touches itself at a vertex.
    ///
    /// # Complexity
    /// O(V + H).
    ///
    /// # Example
    /// ```
    /// use shapespace::mesh::{Topology, VertexId};
    /// let tetra = Topology::from_triangles(4, &[[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]])?;
    /// let (disk, remap) = tetra.remove_vertex_star(VertexId(3))?;
    /// assert!(tetra.is_sphere() && disk.is_disk());
    /// assert_eq!(disk.face_count(), 1);
    /// assert_eq!(remap.to_new(VertexId(3)), None);
    /// # Ok::<(), shapespace::mesh::MeshError>(())
    /// ```
    pub fn remove_vertex_star(&self, v: VertexId) -> Result<(Topology, VertexRemap), MeshError> {
        if v.index() >= self.vertex_count() {
            return Err(MeshError::VertexOutOfRange {
                vertex: v,
                vertex_count: self.vertex_count(),
            });
        }
        let mut keep = vec![true; self.face_count()];
        for f in self.faces_around(v) {
            keep[f.index()] = false;
        }
        self.rebuild(&keep).map(|s| (s.topology, s.vertices))
    }

    /// Builds the topology of the faces with `keep[f]`, compacting vertices.
    fn rebuild(&self, keep: &[bool]) -> Result<Submesh, MeshError> {
        let mut v_old_to_new = vec![VertexId::NONE; self.vertex_count()];
        let mut f_old_to_new = vec![FaceId::NONE; self.face_count()];
        let mut f_new_to_old = Vec::new();
        for f in self.faces().filter(|f| keep[f.index()]) {
            f_old_to_new[f.index()] = FaceId::new(f_new_to_old.len());
            f_new_to_old.push(f);
            for w in self.face_vertices(f) {
                // Marked now, numbered below in old order.
                v_old_to_new[w.index()] = VertexId(0);
            }
        }
        let mut v_new_to_old = Vec::new();
        for (i, slot) in v_old_to_new.iter_mut().enumerate() {
            if slot.is_some() {
                *slot = VertexId::new(v_new_to_old.len());
                v_new_to_old.push(VertexId::new(i));
            }
        }
        let mut offsets = Vec::with_capacity(f_new_to_old.len() + 1);
        let mut corners = Vec::new();
        offsets.push(0);
        for &f in &f_new_to_old {
            corners.extend(self.face_vertices(f).map(|w| v_old_to_new[w.index()].0));
            offsets.push(corners.len());
        }
        let topology = Topology::from_polygons(v_new_to_old.len(), &offsets, &corners)
            .map_err(|e| to_old_handles(e, &v_new_to_old, &f_new_to_old))?;
        Ok(Submesh {
            topology,
            vertices: VertexRemap {
                old_to_new: VertexData::from_vec(v_old_to_new),
                new_to_old: VertexData::from_vec(v_new_to_old),
            },
            faces: FaceRemap {
                old_to_new: FaceData::from_vec(f_old_to_new),
                new_to_old: FaceData::from_vec(f_new_to_old),
            },
        })
    }
}

/// Rewrites the handles in a builder error on the new topology as old handles.
fn to_old_handles(e: MeshError, vertices: &[VertexId], faces: &[FaceId]) -> MeshError {
    let v = |x: VertexId| vertices.get(x.index()).copied().unwrap_or(x);
    let f = |x: FaceId| faces.get(x.index()).copied().unwrap_or(x);
    match e {
        MeshError::NonManifoldVertex { vertex, fans } => MeshError::NonManifoldVertex {
            vertex: v(vertex),
            fans,
        },
        MeshError::NonManifoldEdge { from, to, faces } => MeshError::NonManifoldEdge {
            from: v(from),
            to: v(to),
            faces,
        },
        MeshError::InconsistentOrientation {
            from,
            to,
            first,
            second,
        } => MeshError::InconsistentOrientation {
            from: v(from),
            to: v(to),
            first: f(first),
            second: f(second),
        },
        MeshError::IsolatedVertex { vertex } => MeshError::IsolatedVertex { vertex: v(vertex) },
        other => other,
    }
}

impl Topology {
    /// The topology with `extra_vertices` new vertices and the triangles `added` glued
    /// along its boundary, keeping every existing vertex, edge, half-edge and face id (new
    /// ones follow). An added triangle may use a boundary half-edge (it then becomes
    /// interior), an edge of another added triangle, or a new edge.
    ///
    /// This is how a mesh is closed off (e.g. the overlay's frame fill) in time
    /// proportional to what is added, instead of rebuilding the whole mesh.
    ///
    /// # Errors
    /// [`MeshError`] when the result is not an oriented 2-manifold: a triangle using an
    /// interior edge of the mesh, two triangles using one directed edge, a bow-tie vertex,
    /// a vertex index out of range or repeated, or a new vertex no triangle uses.
    pub fn with_triangles(&self, extra_vertices: usize, added: &[[u32; 3]]) -> Result<Topology, MeshError> {
        use super::handles::HalfedgeId;
        use std::collections::HashMap;
        let nv = self.vertex_count() + extra_vertices;
        let f0 = self.face_count();
        let mut t = self.clone();
        t.v_halfedge.resize(nv, HalfedgeId::NONE);
        // Directed edge (u, v) → half-edge, for edges created here.
        let mut made: HashMap<(u32, u32), HalfedgeId> = HashMap::with_capacity(3 * added.len());
        // One outgoing half-edge of each new vertex.
        let mut first_out: HashMap<u32, HalfedgeId> = HashMap::new();
        let old = self.vertex_count() as u32;
        let mut touched: Vec<u32> = Vec::with_capacity(3 * added.len());
        for (i, tri) in added.iter().enumerate() {
            let face = FaceId::new(f0 + i);
            for (k, &v) in tri.iter().enumerate() {
                if v as usize >= nv {
                    return Err(MeshError::IndexOutOfRange {
                        face,
                        index: u64::from(v),
                        vertex_count: nv,
                    });
                }
                if tri[..k].contains(&v) {
                    return Err(MeshError::DegenerateFace {
                        face,
                        vertex: VertexId(v),
                    });
                }
            }
            let mut hs = [HalfedgeId::NONE; 3];
            for k in 0..3 {
                let (u, v) = (tri[k], tri[(k + 1) % 3]);
                let existing = if u < old && v < old {
                    self.find_halfedge(VertexId(u), VertexId(v))
                } else {
                    None
                };
                let h = if let Some(h) = existing {
                    if self.face(h).is_some() {
                        return Err(MeshError::NonManifoldEdge {
                            from: VertexId(u),
                            to: VertexId(v),
                            faces: 3,
                        });
                    }
                    h
                } else if let Some(&g) = made.get(&(v, u)) {
                    g.twin()
                } else if let Some(&g) = made.get(&(u, v)) {
                    return Err(MeshError::InconsistentOrientation {
                        from: VertexId(u),
                        to: VertexId(v),
                        first: t.face(g),
                        second: face,
                    });
                } else {
                    let h = HalfedgeId(t.he_origin.len() as u32);
                    t.he_origin.extend([VertexId(u), VertexId(v)]);
                    t.he_face.extend([FaceId::NONE, FaceId::NONE]);
                    t.he_next.extend([HalfedgeId::NONE, HalfedgeId::NONE]);
                    t.he_prev.extend([HalfedgeId::NONE, HalfedgeId::NONE]);
                    made.insert((u, v), h);
                    first_out.entry(u).or_insert(h);
                    first_out.entry(v).or_insert(h.twin());
                    h
                };
                if t.he_face[h.index()].is_some() {
                    return Err(MeshError::InconsistentOrientation {
                        from: VertexId(u),
                        to: VertexId(v),
                        first: t.he_face[h.index()],
                        second: face,
                    });
                }
                t.he_face[h.index()] = face;
                hs[k] = h;
                touched.push(u);
            }
            for k in 0..3 {
                let (h, n) = (hs[k], hs[(k + 1) % 3]);
                t.he_next[h.index()] = n;
                t.he_prev[n.index()] = h;
            }
            t.f_halfedge.push(hs[0]);
        }
        // The new boundary: the half-edges still without a face that leave or enter a
        // touched vertex, linked as in the builder (one outgoing boundary half-edge per
        // vertex; an untouched vertex keeps its own).
        touched.sort_unstable();
        touched.dedup();
        let mut boundary: Vec<HalfedgeId> = Vec::new();
        let mut listed = std::collections::HashSet::new();
        let mut out: HashMap<u32, HalfedgeId> = HashMap::new();
        let new_halfedges = (2 * self.edge_count()..t.he_origin.len()).map(HalfedgeId::new);
        let old_around = touched
            .iter()
            .filter(|&&v| v < old)
            .flat_map(|&v| self.outgoing(VertexId(v)).flat_map(|h| [h, h.twin()]));
        for h in old_around.chain(new_halfedges) {
            if t.he_face[h.index()].is_none() && listed.insert(h) {
                boundary.push(h);
            }
        }
        for &h in &boundary {
            let v = t.he_origin[h.index()].0;
            if out.insert(v, h).is_some_and(|g| g != h) {
                return Err(MeshError::NonManifoldVertex {
                    vertex: VertexId(v),
                    fans: 2,
                });
            }
        }
        for &h in &boundary {
            // h runs u → w along the boundary; the next boundary half-edge leaves w.
            let w = t.he_origin[h.index() ^ 1].0;
            let n = match out.get(&w) {
                Some(&n) => n,
                None if touched.binary_search(&w).is_err() => self.vertex_halfedge(VertexId(w)),
                None => {
                    return Err(MeshError::NonManifoldVertex {
                        vertex: VertexId(w),
                        fans: 2,
                    })
                }
            };
            t.he_next[h.index()] = n;
            t.he_prev[n.index()] = h;
        }
        // Vertex half-edges (boundary ones where there is a boundary) and one fan each.
        for &v in &touched {
            let h = match out.get(&v) {
                Some(&h) => h,
                None if t.v_halfedge[v as usize].is_some() => t.v_halfedge[v as usize],
                None => first_out[&v],
            };
            t.v_halfedge[v as usize] = h;
        }
        if let Some(v) = t.v_halfedge.iter().position(|h| h.is_none()) {
            return Err(MeshError::IsolatedVertex {
                vertex: VertexId::new(v),
            });
        }
        let mut degree: HashMap<u32, usize> = HashMap::new();
        for h in 0..t.he_origin.len() {
            if h >= 2 * self.edge_count() {
                *degree.entry(t.he_origin[h].0).or_default() += 1;
            }
        }
        for &v in &touched {
            let want = degree.get(&v).copied().unwrap_or(0)
                + if v < old {
                    self.outgoing(VertexId(v)).count()
                } else {
                    0
                };
            let h0 = t.v_halfedge[v as usize];
            let (mut h, mut orbit) = (h0, 0usize);
            loop {
                orbit += 1;
                h = t.he_prev[h.index()].twin();
                if h == h0 || orbit > want {
                    break;
                }
            }
            if orbit != want {
                return Err(MeshError::NonManifoldVertex {
                    vertex: VertexId(v),
                    fans: 2,
                });
            }
        }
        Ok(t)
    }
}

impl Topology {
    /// The same surface facing the other way: every face's corners in reverse order, so
    /// every face normal (and the sign of the signed volume) flips. This is how an
    /// inward-facing mesh is turned outward.
    ///
    /// All handles are kept: vertex, edge, face and half-edge ids (each half-edge keeps
    /// its face and runs the other way), so per-vertex, per-face and per-half-edge data
    /// stay valid with no remap. A face keeps its first corner:
    /// `[a, b, c]` becomes `[a, c, b]`. Reversing twice gives back an equal topology.
    ///
    /// # Complexity
    /// O(V + H); no validation is needed, as reversal keeps an oriented manifold one.
    pub fn reversed(&self) -> Topology {
        self.reversed_where(|_| true)
    }

    /// As [`Self::reversed`], but only the connected components `c` (labels of
    /// [`Topology::components`]) with `reverse[c]`; components past the end of `reverse`
    /// are kept. A whole component is the smallest part that can be reversed alone:
    /// reversing part of one would make neighbouring faces disagree.
    ///
    /// # Complexity
    /// O(V + H).
    pub fn reversed_components(&self, reverse: &[bool]) -> Topology {
        let labels = self.components().face;
        self.reversed_where(|f| reverse.get(labels[f] as usize).copied().unwrap_or(false))
    }

    /// Reverses the faces `f` with `pick(f)`; `pick` must be constant on each component.
    fn reversed_where(&self, pick: impl Fn(FaceId) -> bool) -> Topology {
        // Every edge and every vertex has a face beside it, so it belongs to a picked
        // component exactly when one of its faces is picked.
        let picked = |h: HalfedgeId| {
            let (f, g) = (self.face(h), self.face(h.twin()));
            (f.is_some() && pick(f)) || (g.is_some() && pick(g))
        };
        let mut t = self.clone();
        for h in self.halfedges().filter(|&h| picked(h)) {
            let i = h.index();
            t.he_origin[i] = self.target(h);
            t.he_next[i] = self.prev(h);
            t.he_prev[i] = self.next(h);
        }
        // The new first half-edge of a face runs from its first corner to its old last
        // one; a vertex's new outgoing half-edge is its old incoming `prev`, which on the
        // boundary is the boundary half-edge, as the builder's convention wants.
        for f in self.faces().filter(|&f| pick(f)) {
            t.f_halfedge[f.index()] = self.prev(self.face_halfedge(f));
        }
        for v in self.vertices() {
            let h = self.vertex_halfedge(v);
            if picked(h) {
                t.v_halfedge[v.index()] = self.prev(h);
            }
        }
        t
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn octahedron() -> Topology {
        // Poles 0 (top) and 5 (bottom), equator 1..=4 counterclockwise seen from above.
        Topology::from_triangles(
            6,
            &[
                [0, 1, 2],
                [0, 2, 3],
                [0, 3, 4],
                [0, 4, 1],
                [5, 2, 1],
                [5, 3, 2],
                [5, 4, 3],
                [5, 1, 4],
            ],
        )
        .expect("valid")
    }

    #[test]
    fn reversal_flips_every_face_and_keeps_handles() {
        let t = octahedron();
        let r = t.reversed();
        assert_eq!(r.validate(), Ok(()));
        assert_ne!(r, t);
        assert_eq!(r.reversed(), t);
        for f in t.faces() {
            let [a, b, c] = t.triangle(f);
            assert_eq!(r.triangle(f), [a, c, b], "{f}");
        }
        // With boundary: the square's loop runs the other way, and twice is the identity.
        let square = Topology::from_triangles(4, &[[0, 1, 2], [0, 2, 3]]).expect("valid");
        let r = square.reversed();
        assert_eq!(r.validate(), Ok(()));
        assert_eq!(r.triangles(), vec![[0, 2, 1], [0, 3, 2]]);
        assert_eq!(r.reversed(), square);
        let ring: Vec<u32> = r.boundary_loops()[0].vertices(&r).map(|v| v.0).collect();
        let i = ring.iter().position(|&v| v == 0).expect("0 on the loop");
        assert_eq!([&ring[i..], &ring[..i]].concat(), vec![0, 1, 2, 3]);
    }

    #[test]
    fn reversing_one_component_leaves_the_other() {
        // Two tetrahedra; only the second is reversed.
        let tetra = [[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]];
        let both: Vec<[u32; 3]> = tetra
            .iter()
            .chain(&tetra.map(|f| f.map(|v| v + 4)))
            .copied()
            .collect();
        let t = Topology::from_triangles(8, &both).expect("valid");
        let r = t.reversed_components(&[false, true]);
        assert_eq!(r.validate(), Ok(()));
        let tris = r.triangles();
        assert_eq!(tris[..4], both[..4]);
        assert_eq!(
            tris[4..],
            both[4..].iter().map(|&[a, b, c]| [a, c, b]).collect::<Vec<_>>()[..]
        );
        assert_eq!(t.reversed_components(&[]), t);
        assert_eq!(t.reversed_components(&[true, true]), t.reversed());
    }

    #[test]
    fn sphere_minus_star_is_disk() {
        let t = octahedron();
        let (d, remap) = t.remove_vertex_star(VertexId(0)).expect("disk");
        assert_eq!(d.validate(), Ok(()));
        assert!(d.is_disk());
        assert_eq!((d.vertex_count(), d.face_count()), (5, 4));
        assert_eq!(remap.to_new(VertexId(0)), None);
        assert_eq!(remap.to_new(VertexId(5)), Some(VertexId(4)));
        assert_eq!(remap.to_old(VertexId(0)), Some(VertexId(1)));
        let loops = d.boundary_loops();
        assert_eq!(loops.len(), 1);
        let mut ring: Vec<VertexId> = loops[0].vertices(&d).filter_map(|w| remap.to_old(w)).collect();
        ring.sort_unstable();
        assert_eq!(ring, vec![VertexId(1), VertexId(2), VertexId(3), VertexId(4)]);
        let pos = VertexData::from_vec((0..6).map(|i| i * 10).collect());
        assert_eq!(
            remap.pull_back(&pos).expect("long enough").values(),
            &[10, 20, 30, 40, 50]
        );
    }

    #[test]
    fn corner_touching_selection_names_old_vertex() {
        let t = octahedron();
        // Faces 0 = (0,1,2) and 6 = (5,4,3) share no vertex; faces 0 and 5 = (5,3,2) share 2 only.
        let e = t.submesh(&[FaceId(0), FaceId(5)]).expect_err("bow-tie");
        assert_eq!(
            e,
            MeshError::NonManifoldVertex {
                vertex: VertexId(2),
                fans: 2
            }
        );
        let s = t
            .submesh(&[FaceId(6), FaceId(0), FaceId(0)])
            .expect("two triangles");
        assert_eq!(s.faces.new_to_old.values(), &[FaceId(0), FaceId(6)]);
        assert_eq!(s.topology.component_count(), 2);
        assert_eq!(t.submesh(&[]), Err(MeshError::Empty));
        assert_eq!(
            t.submesh(&[FaceId(8)]),
            Err(MeshError::FaceOutOfRange {
                face: FaceId(8),
                face_count: 8
            })
        );
        assert_eq!(
            t.remove_vertex_star(VertexId(6)).map(|_| ()),
            Err(MeshError::VertexOutOfRange {
                vertex: VertexId(6),
                vertex_count: 6
            })
        );
    }
}
