//! The overlay itself: trace both inputs through each other, then assemble the
//! half-edge subdivision from the ordered events (OVERLAY-NOTES steps 1–4).
//!
//! Vertices are A's, B's (merged where a walk found them coincident), and one per proper
//! crossing, keyed by the pair of edges. Each input edge is cut at its ordered events
//! into pieces; a piece lying on both an A-edge and a B-edge appears once. Around every
//! vertex the pieces are put in counterclockwise order by exact orientation tests on
//! input points: each piece leaves its vertex towards an input endpoint of the edge it
//! lies on (its *witness*), and at a crossing the two signs of the edges decide the
//! order. Faces then fall out of the `next` pointers. Coordinates are computed last.
//!
//! The two traces are independent and run in parallel; pieces are created in trace
//! order, so that consecutive overlay elements are near each other in the domain.

use super::domain::Domain;
use super::error::OverlayError;
use super::frame::Prepared;
use super::provenance::{Location, Provenance};
use super::walk::{Event, Loc, Walker};
use super::{Overlay, OverlayStats};
use crate::kernel::{stats, Sign};
use crate::mesh::{EdgeId, FaceData, FaceId, HalfedgeId, Topology, VertexData, VertexId};
use rayon::prelude::*;
use rustc_hash::FxHashMap;
use std::cmp::Ordering;

/// Every edge of one input traced through the other.
struct Traced {
    /// Location of every vertex (real and fill) in the other input.
    loc: Vec<Loc>,
    /// Events of each real edge, in the direction of its half-edge `2e`.
    range: Vec<(u32, u32)>,
    events: Vec<Event>,
    /// Real edges in the order they were traced (a breadth-first, spatially coherent order).
    order: Vec<u32>,
}

fn same_loc(a: Loc, b: Loc) -> bool {
    match (a, b) {
        (Loc::Edge(x), Loc::Edge(y)) => x.edge() == y.edge(),
        _ => a == b,
    }
}

/// Traces every real edge of `x` through `y`, visiting `x`'s vertices breadth-first from
/// `seed` so that each walk starts at a location already known: no search structure.
fn trace_all<D: Domain>(
    x: &Prepared<'_, D>,
    y: &Prepared<'_, D>,
    yname: char,
    seed: (VertexId, Loc),
) -> Result<Traced, OverlayError> {
    let walker = Walker::<D> {
        topo: &y.topo,
        pos: &y.pos,
        name: yname,
    };
    let nv = x.topo.vertex_count();
    let mut loc: Vec<Option<Loc>> = vec![None; nv];
    let mut traced = vec![false; x.topo.edge_count()];
    let mut range = vec![(0u32, 0u32); x.real_edges];
    let mut order = Vec::with_capacity(x.real_edges);
    let mut events = Vec::with_capacity(2 * x.topo.edge_count());
    let mut queue = Vec::with_capacity(nv);
    loc[seed.0.index()] = Some(seed.1);
    queue.push(seed.0);
    let mut head = 0;
    while head < queue.len() {
        let u = queue[head];
        head += 1;
        let Some(lu) = loc[u.index()] else { continue };
        for h in x.topo.outgoing(u) {
            let e = h.edge();
            if traced[e.index()] {
                continue;
            }
            let w = x.topo.target(h);
            let real = x.is_real_edge(e);
            if !real && loc[w.index()].is_some() {
                continue;
            }
            traced[e.index()] = true;
            let start = events.len();
            let end = walker.trace(x.pos[u.index()], x.pos[w.index()], lu, &mut events)?;
            if real {
                if h != e.halfedge() {
                    events[start..].reverse();
                }
                range[e.index()] = (start as u32, events.len() as u32);
                order.push(e.0);
            } else {
                events.truncate(start);
            }
            match loc[w.index()] {
                None => {
                    loc[w.index()] = Some(end);
                    queue.push(w);
                }
                Some(l) => {
                    if !same_loc(l, end) {
                        return Err(OverlayError::Lost {
                            mesh: yname,
                            face: FaceId::NONE,
                        });
                    }
                }
            }
        }
    }
    let loc = loc
        .into_iter()
        .map(|l| {
            l.ok_or(OverlayError::NonManifoldResult(
                "an input is not connected".into(),
            ))
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Traced {
        loc,
        range,
        events,
        order,
    })
}

/// How an overlay vertex is placed, for the angular sort around it.
#[derive(Clone, Copy)]
enum Kind {
    /// At input vertex `v` of A (`b == false`) or B.
    Input { b: bool, v: u32 },
    /// Proper crossing of A's edge and B's edge.
    Crossing { a: EdgeId, b: EdgeId },
}

/// A witness: an input vertex, A's or B's (high bit set).
const B_BIT: u32 = 1 << 31;

/// Computes the overlay of two prepared inputs, seeded with one location of each in
/// the other.
pub(crate) fn overlay<D: Domain>(
    a: &Prepared<'_, D>,
    b: &Prepared<'_, D>,
    seed_a: (VertexId, Loc),
    seed_b: (VertexId, Loc),
) -> Result<Overlay, OverlayError> {
    let clock = std::time::Instant::now();
    let before = stats::snapshot();
    let (ta, tb) = rayon::join(|| trace_all(a, b, 'B', seed_a), || trace_all(b, a, 'A', seed_b));
    let (ta, tb) = (ta?, tb?);
    let point = |w: u32| -> D::Point {
        if w & B_BIT == 0 {
            a.pos[w as usize]
        } else {
            b.pos[(w & !B_BIT) as usize]
        }
    };

    // ---- vertices --------------------------------------------------------------------
    let na = a.real_vertices;
    let nb = b.real_vertices;
    let mut kinds: Vec<Kind> = Vec::with_capacity(na + nb + ta.events.len());
    kinds.extend((0..na as u32).map(|v| Kind::Input { b: false, v }));
    let mut ov_b = vec![u32::MAX; nb];
    for (u, l) in ta.loc[..na].iter().enumerate() {
        if let Loc::Vertex(v) = *l {
            if v.index() < nb {
                ov_b[v.index()] = u as u32;
            }
        }
    }
    for (v, id) in ov_b.iter_mut().enumerate() {
        if *id == u32::MAX {
            *id = kinds.len() as u32;
            kinds.push(Kind::Input { b: true, v: v as u32 });
        }
    }

    // Crossings are created along A's edges, grouped by B-edge for B's traces to find.
    let mut cross_start = vec![0u32; b.real_edges + 1];
    for ev in &ta.events {
        if let Event::Cross(bh) = *ev {
            if b.is_real_edge(bh.edge()) {
                cross_start[bh.edge().index() + 1] += 1;
            }
        }
    }
    // (Fill edges of A only record events when traced as tree edges, and those events
    // were dropped, so every event left belongs to a real A-edge.)
    for i in 0..b.real_edges {
        cross_start[i + 1] += cross_start[i];
    }
    let crossings = cross_start[b.real_edges] as usize;
    let mut by_b: Vec<(u32, u32)> = vec![(0, 0); crossings]; // (A-edge, overlay vertex)
    let mut fill = cross_start.clone();

    // ---- pieces ------------------------------------------------------------------------
    // Half-edge 2i runs u → v of piece i; per half-edge: witness, A- and B-half-edge.
    let cap = 2 * (a.real_edges + b.real_edges + 2 * crossings);
    let mut he_origin: Vec<u32> = Vec::with_capacity(cap);
    let mut he_wit: Vec<u32> = Vec::with_capacity(cap);
    let mut he_a: Vec<HalfedgeId> = Vec::with_capacity(cap);
    let mut he_b: Vec<HalfedgeId> = Vec::with_capacity(cap);
    let mut shared: FxHashMap<u64, u32> = FxHashMap::default();
    let key = |u: u32, v: u32| (u64::from(u.min(v)) << 32) | u64::from(u.max(v));
    let is_input = |kinds: &[Kind], v: u32| matches!(kinds[v as usize], Kind::Input { .. });
    let mut seq: Vec<u32> = Vec::new();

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
                        let id = kinds.len() as u32;
                        kinds.push(Kind::Crossing {
                            a: EdgeId(e),
                            b: bh.edge(),
                        });
                        let slot = &mut fill[bh.edge().index()];
                        by_b[*slot as usize] = (e, id);
                        *slot += 1;
                        seq.push(id);
                    }
                }
                Event::Vertex(bv) => seq.push(ov_b[bv.index()]),
            }
        }
        seq.push(a1.0);
        for pair in seq.windows(2) {
            let (u, v) = (pair[0], pair[1]);
            if is_input(&kinds, u) && is_input(&kinds, v) {
                shared.insert(key(u, v), he_origin.len() as u32 / 2);
            }
            he_origin.extend([u, v]);
            he_wit.extend([a1.0, a0.0]);
            he_a.extend([h, h.twin()]);
            he_b.extend([HalfedgeId::NONE, HalfedgeId::NONE]);
        }
    }
    for e in 0..b.real_edges {
        by_b[cross_start[e] as usize..cross_start[e + 1] as usize].sort_unstable();
    }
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
                        let at = group
                            .binary_search_by_key(&ah.edge().0, |&(x, _)| x)
                            .map_err(|_| OverlayError::Lost {
                                mesh: 'A',
                                face: a.topo.face(ah),
                            })?;
                        seq.push(group[at].1);
                    }
                }
                Event::Vertex(av) => seq.push(av.0),
            }
        }
        seq.push(ov_b[b1.index()]);
        for pair in seq.windows(2) {
            let (u, v) = (pair[0], pair[1]);
            if is_input(&kinds, u) && is_input(&kinds, v) {
                if let Some(&i) = shared.get(&key(u, v)) {
                    // The same segment as a piece of an A-edge: one edge, on both.
                    let i = i as usize;
                    let forward = he_origin[2 * i] == u;
                    he_b[2 * i] = if forward { h } else { h.twin() };
                    he_b[2 * i + 1] = if forward { h.twin() } else { h };
                    continue;
                }
            }
            he_origin.extend([u, v]);
            he_wit.extend([b1.0 | B_BIT, b0.0 | B_BIT]);
            he_a.extend([HalfedgeId::NONE, HalfedgeId::NONE]);
            he_b.extend([h, h.twin()]);
        }
    }
    drop(shared);
    drop(by_b);
    let nh = he_origin.len();
    let nv = kinds.len();

    // ---- rotation systems ----------------------------------------------------------------
    let mut start = vec![0u32; nv + 1];
    for &o in &he_origin {
        start[o as usize + 1] += 1;
    }
    for i in 0..nv {
        start[i + 1] += start[i];
    }
    let mut ring = vec![0u32; nh];
    {
        let mut at = start.clone();
        for (h, &o) in he_origin.iter().enumerate() {
            ring[at[o as usize] as usize] = h as u32;
            at[o as usize] += 1;
        }
    }
    let mut keyed = Vec::new();
    for v in 0..nv {
        let slots = &mut ring[start[v] as usize..start[v + 1] as usize];
        match kinds[v] {
            Kind::Input { b: in_b, v: iv } => {
                let p = if in_b {
                    b.pos[iv as usize]
                } else {
                    a.pos[iv as usize]
                };
                sort_around::<D>(p, slots, &he_wit, &point, &mut keyed);
            }
            Kind::Crossing { a: ea, b: eb } => {
                let (ah, bh) = (ea.halfedge(), eb.halfedge());
                let mut ord = [u32::MAX; 4];
                for &h in slots.iter() {
                    let hi = h as usize;
                    let idx = if he_a[hi] == ah {
                        0
                    } else if he_a[hi] == ah.twin() {
                        2
                    } else if he_b[hi] == bh {
                        1
                    } else {
                        3
                    };
                    ord[idx] = h;
                }
                if ord.contains(&u32::MAX) || slots.len() != 4 {
                    return Err(OverlayError::Lost {
                        mesh: 'B',
                        face: FaceId::NONE,
                    });
                }
                let (p0, p1) = (a.pos[a.topo.origin(ah).index()], a.pos[a.topo.target(ah).index()]);
                let q1 = b.pos[b.topo.target(bh).index()];
                // Counterclockwise from "towards a1": B's forward half first when b1 is left.
                if D::orient(p0, p1, q1) == Sign::Negative {
                    ord.swap(1, 3);
                }
                slots.copy_from_slice(&ord);
            }
        }
    }
    let mut rank = vec![0u32; nh];
    for v in 0..nv {
        let (s, t) = (start[v] as usize, start[v + 1] as usize);
        for (i, &h) in ring[s..t].iter().enumerate() {
            rank[h as usize] = i as u32;
        }
    }
    // next(h) = the half-edge clockwise after twin(h) around h's target.
    let he_next: Vec<HalfedgeId> = (0..nh)
        .into_par_iter()
        .map(|h| {
            let t = h ^ 1;
            let v = he_origin[t] as usize;
            let (s, len) = (start[v], start[v + 1] - start[v]);
            let r = rank[t];
            HalfedgeId(ring[(s + if r == 0 { len - 1 } else { r - 1 }) as usize])
        })
        .collect();
    drop((ring, rank));

    // ---- faces and their labels ------------------------------------------------------------
    let mut he_cycle = vec![u32::MAX; nh];
    let mut cycles: Vec<u32> = Vec::new(); // first half-edge of each cycle
    for h0 in 0..nh {
        if he_cycle[h0] != u32::MAX {
            continue;
        }
        let c = cycles.len() as u32;
        cycles.push(h0 as u32);
        let mut h = h0;
        loop {
            he_cycle[h] = c;
            h = he_next[h].index();
            if h == h0 {
                break;
            }
            if he_cycle[h] != u32::MAX {
                return Err(OverlayError::NonManifoldResult("face cycles do not close".into()));
            }
        }
    }
    let (lab_a, lab_b) = rayon::join(
        || label(&he_a, a, &he_cycle, &cycles, &he_next),
        || label(&he_b, b, &he_cycle, &cycles, &he_next),
    );
    let nc = cycles.len();

    // ---- the subdivision as a Topology ------------------------------------------------------
    let mut face_of_cycle = vec![FaceId::NONE; nc];
    let mut f_halfedge = Vec::new();
    let mut face_a = Vec::new();
    let mut face_b = Vec::new();
    for c in 0..nc {
        if lab_a[c].is_some() || lab_b[c].is_some() {
            face_of_cycle[c] = FaceId(f_halfedge.len() as u32);
            f_halfedge.push(HalfedgeId(cycles[c]));
            face_a.push(lab_a[c]);
            face_b.push(lab_b[c]);
        }
    }
    let he_face: Vec<FaceId> = he_cycle.iter().map(|&c| face_of_cycle[c as usize]).collect();
    drop(he_cycle);
    let mut he_prev = vec![HalfedgeId::NONE; nh];
    for (h, n) in he_next.iter().enumerate() {
        he_prev[n.index()] = HalfedgeId(h as u32);
    }
    let mut v_halfedge = vec![HalfedgeId::NONE; nv];
    for h in 0..nh {
        let v = he_origin[h] as usize;
        if he_face[h].is_none() {
            if v_halfedge[v].is_some() && he_face[v_halfedge[v].index()].is_none() {
                return Err(OverlayError::NonManifoldResult(format!(
                    "the uncovered part of the {} touches itself at an overlay vertex",
                    D::NAME
                )));
            }
            v_halfedge[v] = HalfedgeId(h as u32);
        } else if v_halfedge[v].is_none() {
            v_halfedge[v] = HalfedgeId(h as u32);
        }
    }
    let topology = Topology {
        he_next,
        he_prev,
        he_origin: he_origin.into_iter().map(VertexId).collect(),
        he_face,
        v_halfedge,
        f_halfedge,
    };

    // ---- coordinates and provenance (floating point, after all decisions) ------------------
    let located = |prep: &Prepared<'_, D>, l: Loc, x: D::Point| -> Location {
        match l {
            Loc::Vertex(v) if v.index() < prep.real_vertices => Location::Vertex(v),
            Loc::Edge(h) if prep.is_real_edge(h.edge()) => {
                let h = h.edge().halfedge();
                let (p0, p1) = (
                    prep.pos[prep.topo.origin(h).index()],
                    prep.pos[prep.topo.target(h).index()],
                );
                Location::Edge {
                    halfedge: h,
                    t: D::parameter(p0, p1, x),
                }
            }
            Loc::Face(f) if prep.is_real_face(f) => {
                let [u, v, w] = prep.topo.triangle(f);
                let bary = D::barycentric(prep.pos[u.index()], prep.pos[v.index()], prep.pos[w.index()], x);
                Location::Face { face: f, bary }
            }
            _ => Location::Outside,
        }
    };
    let placed: Vec<(crate::kernel::Point3, Provenance)> = kinds
        .par_iter()
        .map(|k| match *k {
            Kind::Input { b: false, v } => {
                let p = a.pos[v as usize];
                let at_b = match ta.loc[v as usize] {
                    Loc::Vertex(w) if w.index() < nb => Location::Vertex(w),
                    l => located(b, l, p),
                };
                (
                    D::to_xyz(p),
                    Provenance {
                        a: Location::Vertex(VertexId(v)),
                        b: at_b,
                    },
                )
            }
            Kind::Input { b: true, v } => {
                let p = b.pos[v as usize];
                let at_a = located(a, tb.loc[v as usize], p);
                (
                    D::to_xyz(p),
                    Provenance {
                        a: at_a,
                        b: Location::Vertex(VertexId(v)),
                    },
                )
            }
            Kind::Crossing { a: ea, b: eb } => {
                let (ah, bh) = (ea.halfedge(), eb.halfedge());
                let (x, s, t) = D::crossing(
                    a.pos[a.topo.origin(ah).index()],
                    a.pos[a.topo.target(ah).index()],
                    b.pos[b.topo.origin(bh).index()],
                    b.pos[b.topo.target(bh).index()],
                );
                let prov = Provenance {
                    a: Location::Edge { halfedge: ah, t: s },
                    b: Location::Edge { halfedge: bh, t },
                };
                (D::to_xyz(x), prov)
            }
        })
        .collect();
    let (positions, provenance): (Vec<_>, Vec<_>) = placed.into_iter().unzip();

    // ---- counts -------------------------------------------------------------------------------
    let edges = nh / 2;
    let faces = if D::CLOSED {
        topology.face_count()
    } else {
        // Euler for a planar graph with C components: V − E + F = 1 + C (F counts the
        // unbounded face once, as an arrangement does).
        (edges + 1 + components(nv, &topology)) - nv
    };
    let pred = stats::snapshot().since(before);
    let stats = OverlayStats {
        vertices: nv,
        edges,
        faces,
        crossings,
        exact_fallbacks: pred.exact_fallbacks,
        predicate_calls: pred.calls,
        seconds: clock.elapsed().as_secs_f64(),
    };
    Ok(Overlay {
        topology,
        positions: VertexData::from_vec(positions),
        provenance: VertexData::from_vec(provenance),
        face_a: FaceData::from_vec(face_a),
        face_b: FaceData::from_vec(face_b),
        stats,
    })
}

/// The face of one input each cycle lies in. A cycle with a piece of that input's edges
/// on its boundary takes the face left of that piece; the others inherit across the
/// pieces that are not on that input's edges (which do not change the face).
fn label<D: Domain>(
    src: &[HalfedgeId],
    prep: &Prepared<'_, D>,
    he_cycle: &[u32],
    cycles: &[u32],
    he_next: &[HalfedgeId],
) -> Vec<FaceId> {
    let nc = cycles.len();
    let mut lab = vec![FaceId::NONE; nc];
    let mut known = vec![false; nc];
    for (h, s) in src.iter().enumerate() {
        if s.is_some() {
            let c = he_cycle[h] as usize;
            if !known[c] {
                let f = prep.topo.face(*s);
                lab[c] = if prep.is_real_face(f) { f } else { FaceId::NONE };
                known[c] = true;
            }
        }
    }
    let mut stack = Vec::new();
    for h in 0..src.len() {
        if src[h].is_some() {
            continue;
        }
        let (c, d) = (he_cycle[h] as usize, he_cycle[h ^ 1] as usize);
        if known[c] && !known[d] {
            known[d] = true;
            lab[d] = lab[c];
            stack.push(d);
            // Spread from the newly labelled cycle by walking it.
            while let Some(c) = stack.pop() {
                let h0 = cycles[c] as usize;
                let mut g = h0;
                loop {
                    if src[g].is_none() {
                        let d = he_cycle[g ^ 1] as usize;
                        if !known[d] {
                            known[d] = true;
                            lab[d] = lab[c];
                            stack.push(d);
                        }
                    }
                    g = he_next[g].index();
                    if g == h0 {
                        break;
                    }
                }
            }
        }
    }
    lab
}

/// Connected components of the subdivision's graph (union-find over edges).
fn components(nv: usize, t: &Topology) -> usize {
    let mut parent: Vec<u32> = (0..nv as u32).collect();
    fn find(p: &mut [u32], mut x: u32) -> u32 {
        while p[x as usize] != x {
            p[x as usize] = p[p[x as usize] as usize];
            x = p[x as usize];
        }
        x
    }
    let mut count = nv;
    for e in t.edges() {
        let h = e.halfedge();
        let (x, y) = (find(&mut parent, t.origin(h).0), find(&mut parent, t.target(h).0));
        if x != y {
            parent[x as usize] = y;
            count -= 1;
        }
    }
    count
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
    wit: &[u32],
    point: &impl Fn(u32) -> D::Point,
    keyed: &mut Vec<(u8, u32, D::Point)>,
) {
    if slots.len() < 3 {
        return;
    }
    let r = point(wit[slots[0] as usize]);
    // The reference itself is classified without a predicate call: orient(p, r, r) is
    // exactly degenerate and would cost an exact evaluation.
    let s = slots[1..]
        .iter()
        .map(|&h| point(wit[h as usize]))
        .find(|&w| !D::orient(p, r, w).is_zero());
    let Some(s) = s else { return };
    let sr = D::orient(p, s, r);
    keyed.clear();
    keyed.push((0, slots[0], r));
    for &h in &slots[1..] {
        let w = point(wit[h as usize]);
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
