//! Assembly: the input edges cut into pieces at their events, the pieces ordered around
//! every vertex, and the faces that fall out of `next`.

use super::faces::{label, Faces};
use super::trace::Traced;
use super::vertices::{find_crossing, Kind, Vertices};
use crate::kernel::Sign;
use crate::mesh::Input;
use crate::mesh::{EdgeId, FaceId, HalfedgeId, Topology, VertexId};
use crate::overlay::domain::Domain;
use crate::overlay::error::{OverlayError, Subdivision};
use crate::overlay::frame::Prepared;
use crate::overlay::walk::{Event, Loc};
use rayon::prelude::*;
use rustc_hash::FxHashMap;
use std::cmp::Ordering;

/// The combinatorial result.
pub(super) struct Assembled {
    pub(super) topology: Topology,
    pub(super) face_a: Vec<FaceId>,
    pub(super) face_b: Vec<FaceId>,
    pub(super) faces: Faces,
}

/// Cuts the input edges into pieces at their events and links the pieces into faces.
pub(super) fn assemble<D: Domain>(
    a: &Prepared<'_, D>,
    b: &Prepared<'_, D>,
    ta: &Traced,
    tb: &Traced,
    vx: &Vertices,
) -> Result<Assembled, OverlayError> {
    let (kinds, ov_b, c0) = (&vx.kinds, &vx.ov_b, vx.inputs);
    let (na, crossings) = (a.real_vertices, kinds.len() - c0);

    // ---- pieces ------------------------------------------------------------------------
    // Half-edge 2i runs u → v of piece i; per half-edge the input half-edge it lies on
    // (A's, B's, or both for a shared piece). Around a *simple* input vertex (inside a
    // face of the other input, or on one of its fill edges) the pieces are its own
    // edges' first pieces in its own rotation, so only *complex* vertices (merged, or on
    // an edge of the other) need an angular sort; around a crossing the order is fixed
    // by one sign.
    let mut complex = vec![false; c0];
    for (u, l) in ta.loc[..na].iter().enumerate() {
        complex[u] = match *l {
            Loc::Face(_) => false,
            Loc::Edge(h) => b.is_real_edge(h.edge()),
            Loc::Vertex(_) => true,
        };
    }
    for (v, &id) in ov_b.iter().enumerate() {
        let id = id as usize;
        if id >= na {
            complex[id] = match tb.loc[v] {
                Loc::Face(_) => false,
                Loc::Edge(h) => a.is_real_edge(h.edge()),
                Loc::Vertex(_) => true,
            };
        }
    }
    let cap = 2 * (a.real_edges + b.real_edges + 2 * crossings);
    let mut he_origin: Vec<u32> = Vec::with_capacity(cap);
    let mut he_a: Vec<HalfedgeId> = Vec::with_capacity(cap);
    let mut he_b: Vec<HalfedgeId> = Vec::with_capacity(cap);
    // The piece leaving the origin of each input half-edge along it.
    let mut first_a = vec![u32::MAX; 2 * a.real_edges];
    let mut first_b = vec![u32::MAX; 2 * b.real_edges];
    // Per crossing: A's forward half-edge leaving it, and B's forward one, replaced below
    // by the B half-edge right after A's counterclockwise. Around a crossing the pieces
    // of each edge are consecutive, so the backward halves leaving it are these minus one.
    let mut at_crossing = vec![[u32::MAX; 2]; crossings];
    let mut shared: FxHashMap<u64, u32> = FxHashMap::default();
    let key = |u: u32, v: u32| (u64::from(u.min(v)) << 32) | u64::from(u.max(v));
    let is_complex = |v: u32| (v as usize) < c0 && complex[v as usize];
    // The half-edges leaving complex vertices, in increasing order: they are sorted later.
    let mut at_complex: Vec<u32> = Vec::new();
    let mut seq: Vec<u32> = Vec::new();

    let mut next_crossing = c0 as u32; // crossings were numbered in this same order
    for &e in &ta.order {
        let h = EdgeId(e).halfedge();
        let (a0, a1) = (a.topo.origin(h), a.topo.target(h));
        seq.clear();
        seq.push(a0.0);
        let (s, t) = ta.range[e as usize];
        for ev in &ta.events[s as usize..t as usize] {
            match *ev {
                Event::Cross(bh) => {
                    if b.is_real_edge(bh.edge()) {
                        seq.push(next_crossing);
                        next_crossing += 1;
                    }
                }
                Event::Vertex(bv) => seq.push(ov_b[bv.index()]),
            }
        }
        seq.push(a1.0);
        first_a[h.index()] = he_origin.len() as u32;
        for pair in seq.windows(2) {
            let (u, v) = (pair[0], pair[1]);
            let i = he_origin.len() as u32;
            if is_complex(u) && is_complex(v) {
                shared.insert(key(u, v), i / 2);
            }
            if u as usize >= c0 {
                at_crossing[u as usize - c0][0] = i;
            } else if complex[u as usize] {
                at_complex.push(i);
            }
            if (v as usize) < c0 && complex[v as usize] {
                at_complex.push(i + 1);
            }
            he_origin.extend([u, v]);
            he_a.extend([h, h.twin()]);
            he_b.extend([HalfedgeId::NONE, HalfedgeId::NONE]);
        }
        first_a[h.twin().index()] = he_origin.len() as u32 - 1;
    }
    let (by_b, cross_start) = (&vx.by_b, &vx.cross_start);
    for &e in &tb.order {
        let h = EdgeId(e).halfedge();
        let (b0, b1) = (b.topo.origin(h), b.topo.target(h));
        seq.clear();
        seq.push(ov_b[b0.index()]);
        let group = &by_b[cross_start[e as usize] as usize..cross_start[e as usize + 1] as usize];
        let (s, t) = tb.range[e as usize];
        for ev in &tb.events[s as usize..t as usize] {
            match *ev {
                Event::Cross(ah) => {
                    if a.is_real_edge(ah.edge()) {
                        let id = find_crossing(group, ah.edge()).ok_or_else(|| OverlayError::Lost {
                            mesh: Input::A,
                            face: a.input_face(a.topo.face(ah)),
                        })?;
                        seq.push(id);
                    }
                }
                Event::Vertex(av) => seq.push(av.0),
            }
        }
        seq.push(ov_b[b1.index()]);
        let last = seq.len() - 2;
        for (k, pair) in seq.windows(2).enumerate() {
            let (u, v) = (pair[0], pair[1]);
            let mut i = he_origin.len() as u32;
            let mut fresh = true;
            if is_complex(u) && is_complex(v) {
                if let Some(&p) = shared.get(&key(u, v)) {
                    // The same segment as a piece of an A-edge: one edge, on both.
                    let forward = he_origin[2 * p as usize] == u;
                    i = if forward { 2 * p } else { 2 * p + 1 };
                    he_b[i as usize] = h;
                    he_b[i as usize ^ 1] = h.twin();
                    fresh = false;
                }
            }
            if fresh {
                if u as usize >= c0 {
                    at_crossing[u as usize - c0][1] = i;
                } else if complex[u as usize] {
                    at_complex.push(i);
                }
                if (v as usize) < c0 && complex[v as usize] {
                    at_complex.push(i + 1);
                }
                he_origin.extend([u, v]);
                he_a.extend([HalfedgeId::NONE, HalfedgeId::NONE]);
                he_b.extend([h, h.twin()]);
            }
            if k == 0 {
                first_b[h.index()] = i;
            }
            if k == last {
                first_b[h.twin().index()] = i ^ 1;
            }
        }
    }
    drop(shared);
    let nh = he_origin.len();
    let nv = kinds.len();

    // ---- rotation systems and `next` ---------------------------------------------------
    // next(h) = the half-edge clockwise after twin(h) around h's target.
    let witness = |h: usize| -> D::Point {
        if he_a[h].is_some() {
            a.pos[a.topo.target(he_a[h]).index()]
        } else {
            b.pos[b.topo.target(he_b[h]).index()]
        }
    };
    // At a crossing, B's forward half comes right after A's forward one (counterclockwise)
    // when b1 is left of A's edge, else B's backward half.
    at_crossing.par_iter_mut().enumerate().try_for_each(|(c, r)| {
        if r.contains(&u32::MAX) {
            return Err(OverlayError::Lost {
                mesh: Input::B,
                face: FaceId::NONE,
            });
        }
        let Kind::Crossing { a: ea, b: eb } = kinds[c0 + c] else {
            unreachable!("crossings follow the input vertices")
        };
        let (ah, bh) = (ea.halfedge(), eb.halfedge());
        let (p0, p1) = (a.pos[a.topo.origin(ah).index()], a.pos[a.topo.target(ah).index()]);
        if D::orient(p0, p1, b.pos[b.topo.target(bh).index()]) == Sign::Negative {
            r[1] = r[1].wrapping_sub(1);
        }
        Ok(())
    })?;
    // Next real outgoing half-edge of the input clockwise after `g` (fill edges skipped).
    fn cw_real<D: Domain>(x: &Prepared<'_, D>, mut g: HalfedgeId) -> HalfedgeId {
        loop {
            g = x.topo.next(g.twin());
            if x.is_real_edge(g.edge()) {
                return g;
            }
        }
    }
    let mut he_next: Vec<u32> = (0..nh)
        .into_par_iter()
        .map(|h| {
            let t = he_origin[h ^ 1] as usize;
            if t >= c0 {
                // Counterclockwise: A forward, B after it, A backward, the other B half.
                let [af, bx] = at_crossing[t - c0];
                let by = if bx % 2 == 0 { bx.wrapping_sub(1) } else { bx + 1 };
                let out = (h ^ 1) as u32;
                if out == af {
                    by
                } else if out == af.wrapping_sub(1) {
                    bx
                } else if out == bx {
                    af
                } else {
                    af.wrapping_sub(1)
                }
            } else if complex[t] {
                u32::MAX
            } else if he_a[h].is_some() {
                first_a[cw_real(a, he_a[h].twin()).index()]
            } else {
                first_b[cw_real(b, he_b[h].twin()).index()]
            }
        })
        .collect();
    drop(at_crossing);
    {
        // Complex vertices: sort their outgoing pieces exactly.
        let mut ord = vec![u32::MAX; c0];
        let mut ids = Vec::new();
        for (v, &c) in complex.iter().enumerate() {
            if c {
                ord[v] = ids.len() as u32;
                ids.push(v as u32);
            }
        }
        let mut start = vec![0u32; ids.len() + 1];
        for &h in &at_complex {
            start[ord[he_origin[h as usize] as usize] as usize + 1] += 1;
        }
        for i in 0..ids.len() {
            start[i + 1] += start[i];
        }
        let mut ring = vec![0u32; start[ids.len()] as usize];
        let mut at = start.clone();
        for &h in &at_complex {
            let k = ord[he_origin[h as usize] as usize] as usize;
            ring[at[k] as usize] = h;
            at[k] += 1;
        }
        let mut keyed = Vec::new();
        for (k, &v) in ids.iter().enumerate() {
            let slots = &mut ring[start[k] as usize..start[k + 1] as usize];
            let p = match kinds[v as usize] {
                Kind::Input { b: true, v: iv } => b.pos[iv as usize],
                Kind::Input { b: false, v: iv } => a.pos[iv as usize],
                Kind::Crossing { .. } => unreachable!("crossings are never complex"),
            };
            sort_around::<D>(p, slots, &|h| witness(h as usize), &mut keyed);
            let len = slots.len();
            for (r, &o) in slots.iter().enumerate() {
                he_next[o as usize ^ 1] = slots[(r + len - 1) % len];
            }
        }
    }

    // ---- faces, `prev`, a half-edge per vertex: all from `next` alone, side by side --
    let (cycles, (he_prev, v_halfedge)) = rayon::join(
        || face_cycles(&he_next),
        || {
            rayon::join(
                || {
                    let mut prev = vec![HalfedgeId::NONE; nh];
                    for (h, &n) in he_next.iter().enumerate() {
                        prev[n as usize] = HalfedgeId(h as u32);
                    }
                    prev
                },
                || {
                    let mut out = vec![HalfedgeId::NONE; nv];
                    for (h, &o) in he_origin.iter().enumerate() {
                        out[o as usize] = HalfedgeId(h as u32);
                    }
                    out
                },
            )
        },
    );
    let (he_face, f_halfedge) = cycles?;
    // Vertices and edges of A and of B touch iff the overlay graph is connected (each
    // input is connected); otherwise (plane only) one lies in a face of the other.
    let touching = crossings > 0 || complex.iter().any(|&c| c);
    let he_next: Vec<HalfedgeId> = he_next.into_iter().map(HalfedgeId).collect();
    let topology = Topology {
        he_next,
        he_prev,
        he_origin: he_origin.into_iter().map(VertexId).collect(),
        he_face,
        v_halfedge,
        f_halfedge,
    };
    let faces = Faces::find(
        a,
        b,
        (ta, tb),
        &topology,
        (&he_a, &he_b),
        [&first_a, &first_b],
        kinds,
        crossings,
        touching,
    )?;
    let (face_a, face_b) = rayon::join(
        || label(&he_a, a, &topology, a.input_face(faces.b_in_a)),
        || label(&he_b, b, &topology, b.input_face(faces.a_in_b)),
    );
    Ok(Assembled {
        topology,
        face_a,
        face_b,
        faces,
    })
}

/// The faces of a subdivision given by `next`: every cycle, numbered in the order of its
/// smallest half-edge, and each face's first half-edge.
fn face_cycles(next: &[u32]) -> Result<(Vec<FaceId>, Vec<HalfedgeId>), OverlayError> {
    let nh = next.len();
    let mut he_face = vec![FaceId::NONE; nh];
    let mut f_halfedge: Vec<HalfedgeId> = Vec::new();
    for h0 in 0..nh {
        if he_face[h0].is_some() {
            continue;
        }
        let c = FaceId(f_halfedge.len() as u32);
        f_halfedge.push(HalfedgeId(h0 as u32));
        let mut h = h0;
        loop {
            he_face[h] = c;
            h = next[h] as usize;
            if h == h0 {
                break;
            }
            if h >= nh || he_face[h].is_some() {
                return Err(OverlayError::NonManifoldResult(Subdivision::OpenFaceCycle));
            }
        }
    }
    Ok((he_face, f_halfedge))
}

/// Sorts the half-edges leaving point `p` counterclockwise by their witnesses, exactly.
///
/// The order starts at the first half-edge's direction `r`. Every other direction `w`
/// falls in one of four classes: the ray of `r`, the open half-plane left of it
/// (`orient(p, r, w) > 0`), the opposite ray, the open half-plane right of it; the two
/// rays are told apart by the side of a direction `s` off the line of `r`. Within an
/// open half-plane `orient(p, w1, w2)` is a strict order. All tests are on input points.
fn sort_around<D: Domain>(
    p: D::Point,
    slots: &mut [u32],
    witness: &impl Fn(u32) -> D::Point,
    keyed: &mut Vec<(u8, u32, D::Point)>,
) {
    if slots.len() < 3 {
        return;
    }
    let r = witness(slots[0]);
    // The reference itself is classified without a predicate call: orient(p, r, r) is
    // exactly degenerate and would cost an exact evaluation.
    let s = slots[1..]
        .iter()
        .map(|&h| witness(h))
        .find(|&w| !D::orient(p, r, w).is_zero());
    let Some(s) = s else { return };
    let sr = D::orient(p, s, r);
    keyed.clear();
    keyed.push((0, slots[0], r));
    for &h in &slots[1..] {
        let w = witness(h);
        let class = match D::orient(p, r, w) {
            Sign::Positive => 1,
            Sign::Negative => 3,
            Sign::Zero if D::orient(p, s, w) == sr => 0,
            Sign::Zero => 2,
        };
        keyed.push((class, h, w));
    }
    keyed.sort_by(|x, y| {
        x.0.cmp(&y.0).then_with(|| {
            if x.0 % 2 == 0 {
                return Ordering::Equal;
            }
            match D::orient(p, x.2, y.2) {
                Sign::Positive => Ordering::Less,
                Sign::Negative => Ordering::Greater,
                Sign::Zero => Ordering::Equal,
            }
        })
    });
    for (slot, k) in slots.iter_mut().zip(keyed.iter()) {
        *slot = k.1;
    }
}
