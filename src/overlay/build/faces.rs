//! Faces: the plane's special faces, and the face of each input every overlay face lies
//! in.

use super::trace::Traced;
use super::vertices::Kind;
use crate::kernel::Sign;
use crate::mesh::Input;
use crate::mesh::{FaceId, HalfedgeId, Topology, VertexId};
use crate::overlay::domain::Domain;
use crate::overlay::error::OverlayError;
use crate::overlay::frame::Prepared;
use crate::overlay::walk::Loc;
use rustc_hash::FxHashMap;

/// The faces that are special in the plane: the unbounded one, and when the inputs do
/// not touch, the one with two boundary cycles.
pub(super) struct Faces {
    pub(super) unbounded: FaceId,
    /// (outer cycle of one input, face of the other it lies in).
    pub(super) hole: Option<(FaceId, FaceId)>,
    /// The face of A that all of B lies in, when they do not touch (else none).
    pub(super) b_in_a: FaceId,
    /// The face of B that all of A lies in, when they do not touch (else none).
    pub(super) a_in_b: FaceId,
}

impl Faces {
    #[allow(clippy::too_many_arguments)]
    pub(super) fn find<D: Domain>(
        a: &Prepared<'_, D>,
        b: &Prepared<'_, D>,
        (ta, tb): (&Traced, &Traced),
        t: &Topology,
        (he_a, he_b): (&[HalfedgeId], &[HalfedgeId]),
        first: [&[u32]; 2],
        kinds: &[Kind],
        crossings: usize,
        touching: bool,
    ) -> Result<Faces, OverlayError> {
        let mut out = Faces {
            unbounded: FaceId::NONE,
            hole: None,
            b_in_a: FaceId::NONE,
            a_in_b: FaceId::NONE,
        };
        if D::CLOSED {
            return Ok(out);
        }
        let point = |v: VertexId| -> D::Point {
            match kinds[v.index()] {
                Kind::Input { b: false, v } => a.pos[v as usize],
                Kind::Input { b: true, v } => b.pos[v as usize],
                Kind::Crossing { .. } => unreachable!("only input vertices are asked"),
            }
        };
        let witness = |h: HalfedgeId| -> D::Point {
            let i = h.index();
            if he_a[i].is_some() {
                a.pos[a.topo.target(he_a[i]).index()]
            } else {
                b.pos[b.topo.target(he_b[i]).index()]
            }
        };
        // The outer cycle of the component of the lexicographically smallest vertex in
        // `range`: left of its most counterclockwise outgoing piece (every direction
        // from that vertex lies in the half-plane x > 0, or x = 0 and y > 0).
        let outer = |range: std::ops::Range<u32>| -> FaceId {
            let v = range
                .map(VertexId)
                .min_by(|&x, &y| D::lex_cmp(point(x), point(y)))
                .expect("inputs are not empty");
            let p = point(v);
            let mut best = t.vertex_halfedge(v);
            for h in t.outgoing(v) {
                if D::orient(p, witness(best), witness(h)) == Sign::Positive {
                    best = h;
                }
            }
            t.face(best)
        };
        // Crossings are inside input edges: never the smallest point.
        let (na, inputs) = (a.real_vertices as u32, (kinds.len() - crossings) as u32);
        if touching {
            out.unbounded = outer(0..inputs);
            return Ok(out);
        }
        // Not touching: every vertex of B is unmerged, numbered na.. in B's order.
        debug_assert_eq!(inputs as usize, a.real_vertices + b.real_vertices);
        let (oa, ob) = (outer(0..na), outer(na..inputs));
        // The region of `x` containing location `l`: a real face, or the overlay face
        // on the fill side of the boundary of the fill region `l` is in.
        let region = |x: &Prepared<'_, D>, first: &[u32], l: Loc| -> Result<(FaceId, FaceId), OverlayError> {
            let f0 = match l {
                Loc::Face(f) => f,
                Loc::Edge(h) => x.topo.face(h),
                Loc::Vertex(_) => {
                    return Err(OverlayError::Lost {
                        mesh: Input::A,
                        face: FaceId::NONE,
                    })
                }
            };
            if x.is_real_face(f0) {
                let h = x.topo.face_halfedge(f0);
                return Ok((f0, t.face(HalfedgeId(first[h.index()]))));
            }
            let mut seen = FxHashMap::default();
            let mut stack = vec![f0];
            seen.insert(f0.0, ());
            while let Some(f) = stack.pop() {
                for h in x.topo.face_halfedges(f) {
                    if x.is_real_edge(h.edge()) {
                        return Ok((FaceId::NONE, t.face(HalfedgeId(first[h.index()]))));
                    }
                    let g = x.topo.face(h.twin());
                    // (The frame's sides have nothing beyond.)
                    if g.is_some() && seen.insert(g.0, ()).is_none() {
                        stack.push(g);
                    }
                }
            }
            Err(OverlayError::Lost {
                mesh: Input::A,
                face: FaceId::NONE,
            })
        };
        let (fa, in_a) = region(a, first[0], tb.loc[0])?;
        if fa.is_some() || in_a != oa {
            // B inside a triangle or a hole of A.
            out.b_in_a = fa;
            out.hole = Some((ob, in_a));
            out.unbounded = oa;
            return Ok(out);
        }
        let (fb, in_b) = region(b, first[1], ta.loc[0])?;
        if fb.is_some() || in_b != ob {
            out.a_in_b = fb;
            out.hole = Some((oa, in_b));
            out.unbounded = ob;
            return Ok(out);
        }
        // Side by side: the unbounded face has both outer cycles.
        out.hole = Some((ob, oa));
        out.unbounded = oa;
        Ok(out)
    }
}

/// The face of one input each overlay face lies in. A face with a piece of that input's
/// edges on its boundary takes the input's face left of that piece; the others inherit
/// across the pieces that are not on that input's edges (which do not change the face).
/// Faces never reached (the other input's, when the two do not touch) take `elsewhere`.
pub(super) fn label<D: Domain>(
    src: &[HalfedgeId],
    prep: &Prepared<'_, D>,
    t: &Topology,
    elsewhere: FaceId,
) -> Vec<FaceId> {
    let nf = t.face_count();
    let mut lab = vec![FaceId::NONE; nf];
    let mut known = vec![false; nf];
    for (h, s) in src.iter().enumerate() {
        if s.is_some() {
            let c = t.face(HalfedgeId(h as u32)).index();
            if !known[c] {
                let f = prep.topo.face(*s);
                lab[c] = if prep.is_real_face(f) {
                    prep.input_face(f)
                } else {
                    FaceId::NONE
                };
                known[c] = true;
            }
        }
    }
    let mut stack = Vec::new();
    for h in 0..src.len() {
        if src[h].is_some() {
            continue;
        }
        let (c, d) = (
            t.face(HalfedgeId(h as u32)).index(),
            t.face(HalfedgeId(h as u32 ^ 1)).index(),
        );
        if known[c] && !known[d] {
            known[d] = true;
            lab[d] = lab[c];
            stack.push(d);
            // Spread from the newly labelled face by walking its boundary.
            while let Some(c) = stack.pop() {
                for g in t.face_halfedges(FaceId(c as u32)) {
                    if src[g.index()].is_none() {
                        let d = t.face(g.twin()).index();
                        if !known[d] {
                            known[d] = true;
                            lab[d] = lab[c];
                            stack.push(d);
                        }
                    }
                }
            }
        }
    }
    for (l, k) in lab.iter_mut().zip(&known) {
        if !k {
            *l = elsewhere;
        }
    }
    lab
}
