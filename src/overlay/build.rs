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
use super::error::{OverlayError, Subdivision};
use super::frame::Prepared;
use super::provenance::{Location, Provenance};
use super::walk::{Event, Loc, Walker};
use super::{Overlay, OverlayStats};
use crate::kernel::{stats, Point3, Sign};
use crate::mesh::Input;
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
    /// Real edges in the order they were traced (by their first vertex in id order).
    order: Vec<u32>,
    /// Vertices that waited for an edge to reach them (the jump budget was spent).
    #[cfg_attr(not(test), allow(dead_code))]
    deferred: usize,
}

fn same_loc(a: Loc, b: Loc) -> bool {
    match (a, b) {
        (Loc::Edge(x), Loc::Edge(y)) => x.edge() == y.edge(),
        _ => a == b,
    }
}

/// Traces every real edge of `x` through `y`, visiting `x`'s vertices in id order (a
/// spatial order for coherently numbered inputs, so that the walks through `y` move
/// through memory coherently too). Each edge is traced from an end already located. A
/// vertex none of whose neighbours is located at its turn is found by walking to it from
/// the vertex located last ("jump and walk"); these walks share a budget of two steps per
/// vertex, and once it is spent such a vertex waits until an edge reaches it and is
/// visited then. So the work stays O(n + k) for any numbering, and no search structure
/// is needed.
fn trace_all<D: Domain>(
    x: &Prepared<'_, D>,
    y: &Prepared<'_, D>,
    yname: Input,
    seed: (VertexId, Loc),
) -> Result<Traced, OverlayError> {
    let nv = x.topo.vertex_count();
    let mut t = Tracer {
        x,
        y,
        walker: Walker::<D> {
            topo: &y.topo,
            pos: &y.pos,
            name: yname,
        },
        loc: vec![None; nv],
        traced: vec![false; x.topo.edge_count()],
        range: vec![(0u32, 0u32); x.real_edges],
        order: Vec::with_capacity(x.real_edges),
        events: Vec::with_capacity(2 * x.topo.edge_count()),
        turn: 0,
        late: Vec::new(),
    };
    t.loc[seed.0.index()] = Some(seed.1);
    let (mut jump_budget, mut deferred) = (2 * nv, 0);
    // The last two vertices located (distinct points: one is not opposite the next).
    let mut recent = [seed.0, seed.0];
    for u in (0..nv as u32).map(VertexId) {
        if x.topo.vertex_halfedge(u).is_none() {
            return Err(OverlayError::NonManifoldResult(Subdivision::IsolatedVertex));
        }
        t.turn = u.0;
        if t.loc[u.index()].is_none() {
            // An edge from a located neighbour has to be traced anyway; else jump and walk.
            let inward = x
                .topo
                .outgoing(u)
                .map(HalfedgeId::twin)
                .find(|g| t.loc[x.topo.origin(*g).index()].is_some());
            if let Some(g) = inward {
                t.step(g)?;
            } else {
                let pu = x.pos[u.index()];
                let from = if D::opposite(x.pos[recent[1].index()], pu) {
                    recent[0]
                } else {
                    recent[1]
                };
                let start = t.events.len();
                let (to, taken) = t.walker.trace_at_most(
                    x.pos[from.index()],
                    pu,
                    t.located(from)?,
                    &mut t.events,
                    jump_budget,
                )?;
                t.events.truncate(start);
                jump_budget -= taken;
                match to {
                    Some(l) => t.loc[u.index()] = Some(l),
                    None => {
                        // Visited when an edge reaches it.
                        deferred += 1;
                        continue;
                    }
                }
            }
        }
        recent = [recent[1], u];
        t.visit(u)?;
        while let Some(w) = t.late.pop() {
            t.visit(w)?;
        }
        if recent[0] == u {
            // Only at the seed: its neighbours are located now.
            recent[0] = x.topo.target(x.topo.vertex_halfedge(u));
        }
    }
    let loc = t
        .loc
        .into_iter()
        .map(|l| l.ok_or(OverlayError::NonManifoldResult(Subdivision::Unlocated)))
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Traced {
        loc,
        range: t.range,
        events: t.events,
        order: t.order,
        deferred,
    })
}

/// The state of [`trace_all`].
struct Tracer<'a, D: Domain> {
    x: &'a Prepared<'a, D>,
    y: &'a Prepared<'a, D>,
    walker: Walker<'a, D>,
    loc: Vec<Option<Loc>>,
    traced: Vec<bool>,
    range: Vec<(u32, u32)>,
    order: Vec<u32>,
    events: Vec<Event>,
    /// The vertex whose turn it is in id order.
    turn: u32,
    /// Vertices located only after their turn passed: visited next.
    late: Vec<VertexId>,
}

impl<D: Domain> Tracer<'_, D> {
    fn located(&self, v: VertexId) -> Result<Loc, OverlayError> {
        self.loc[v.index()].ok_or(OverlayError::NonManifoldResult(Subdivision::VertexNotLocated))
    }

    /// Traces the edges of located `u` not traced yet (fill edges only to locate).
    fn visit(&mut self, u: VertexId) -> Result<(), OverlayError> {
        let topo = &self.x.topo;
        for h in topo.outgoing(u) {
            let e = h.edge();
            if self.traced[e.index()]
                || (!self.x.is_real_edge(e) && self.loc[topo.target(h).index()].is_some())
            {
                continue;
            }
            self.step(h)?;
        }
        Ok(())
    }

    /// Traces `g` from its located origin: records a real edge's events, then locates the
    /// target or checks that the walk arrived where the target already is.
    fn step(&mut self, g: HalfedgeId) -> Result<(), OverlayError> {
        let (x, y) = (self.x, self.y);
        let (u, w, e) = (x.topo.origin(g), x.topo.target(g), g.edge());
        let from = self.located(u)?;
        self.traced[e.index()] = true;
        let start = self.events.len();
        let end = self
            .walker
            .trace(x.pos[u.index()], x.pos[w.index()], from, &mut self.events)
            .map_err(|e| match e {
                // Name the face in the input's ids (fill faces have none).
                OverlayError::Lost { mesh, face } => OverlayError::Lost {
                    mesh,
                    face: if y.is_real_face(face) {
                        y.input_face(face)
                    } else {
                        FaceId::NONE
                    },
                },
                e => e,
            })?;
        if x.is_real_edge(e) {
            if g != e.halfedge() {
                self.events[start..].reverse();
            }
            self.range[e.index()] = (start as u32, self.events.len() as u32);
            self.order.push(e.0);
        } else {
            self.events.truncate(start);
        }
        match self.loc[w.index()] {
            None => {
                self.loc[w.index()] = Some(end);
                if w.0 < self.turn {
                    self.late.push(w);
                }
            }
            Some(l) if same_loc(l, end) => {}
            Some(_) => {
                return Err(OverlayError::Lost {
                    mesh: self.walker.name,
                    face: FaceId::NONE,
                })
            }
        }
        Ok(())
    }
}

/// How an overlay vertex is placed, for the angular sort around it.
#[derive(Clone, Copy)]
enum Kind {
    /// At input vertex `v` of A (`b == false`) or B.
    Input { b: bool, v: u32 },
    /// Proper crossing of A's edge and B's edge.
    Crossing { a: EdgeId, b: EdgeId },
}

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
    let (ta, tb) = rayon::join(
        || trace_all(a, b, Input::B, seed_a),
        || trace_all(b, a, Input::A, seed_b),
    );
    let (ta, tb) = (ta?, tb?);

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
    // (Fill edges of A only record events when traced as tree edges, and those events
    // were dropped, so every event left belongs to a real A-edge.)
    let real_b = |ev: &Event| match *ev {
        Event::Cross(bh) if b.is_real_edge(bh.edge()) => Some(bh.edge()),
        _ => None,
    };
    // The first crossing vertex. Crossing vertices are numbered in A's trace order, and
    // each B-edge's group lists its crossings in that order too: the same walk over the
    // events, on two threads (the vertex kinds on one, the groups on the other).
    let c0 = kinds.len();
    let in_trace_order = || {
        ta.order.iter().flat_map(|&e| {
            let (s, t) = ta.range[e as usize];
            ta.events[s as usize..t as usize]
                .iter()
                .filter_map(real_b)
                .map(move |bh| (e, bh))
        })
    };
    let ((cross_start, by_b), ()) = rayon::join(
        || {
            let mut cross_start = vec![0u32; b.real_edges + 1];
            for e in ta.events.iter().filter_map(real_b) {
                cross_start[e.index() + 1] += 1;
            }
            for i in 0..b.real_edges {
                cross_start[i + 1] += cross_start[i];
            }
            let crossings = cross_start[b.real_edges] as usize;
            let mut by_b: Vec<(u32, u32)> = vec![(0, 0); crossings]; // (A-edge, overlay vertex)
            let mut fill = cross_start.clone();
            for (id, (e, be)) in (c0 as u32..).zip(in_trace_order()) {
                let slot = &mut fill[be.index()];
                by_b[*slot as usize] = (e, id);
                *slot += 1;
            }
            // Long groups are sorted by A-edge for a binary search; short ones are
            // searched in order (see `find_crossing`).
            for w in cross_start.windows(2) {
                let group = &mut by_b[w[0] as usize..w[1] as usize];
                if group.len() > SHORT_GROUP {
                    group.sort_unstable();
                }
            }
            (cross_start, by_b)
        },
        || kinds.extend(in_trace_order().map(|(e, be)| Kind::Crossing { a: EdgeId(e), b: be })),
    );
    let crossings = by_b.len();
    let v = Vertices {
        kinds,
        ov_b,
        inputs: c0,
        by_b,
        cross_start,
    };
    // Floating-point placement needs only the vertices: it runs beside the assembly.
    let ((positions, provenance), assembled) =
        rayon::join(|| place(a, b, &ta, &tb, &v), || assemble(a, b, &ta, &tb, &v));
    let Assembled {
        topology,
        face_a,
        face_b,
        faces,
    } = assembled?;

    // ---- counts -------------------------------------------------------------------------------
    let pred = stats::snapshot().since(before);
    let stats = OverlayStats {
        vertices: topology.vertex_count(),
        edges: topology.edge_count(),
        // Two planar inputs that do not touch leave one face with two boundary cycles.
        faces: topology.face_count() - usize::from(faces.hole.is_some()),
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
        unbounded: faces.unbounded,
        hole: faces.hole,
        stats,
    })
}

/// The overlay's vertices: inputs (A's, then B's not merged into A's), then crossings in
/// A's trace order, with the crossings grouped by B-edge.
struct Vertices {
    kinds: Vec<Kind>,
    /// Overlay vertex of each vertex of B.
    ov_b: Vec<u32>,
    /// Number of input vertices (the first crossing's id).
    inputs: usize,
    /// (A-edge, crossing vertex) per B-edge `e` in `by_b[cross_start[e]..cross_start[e + 1]]`,
    /// in trace order, sorted by A-edge when longer than [`SHORT_GROUP`].
    by_b: Vec<(u32, u32)>,
    cross_start: Vec<u32>,
}

/// Groups of `Vertices::by_b` up to this long are left in trace order and searched
/// linearly; longer ones are sorted by A-edge.
const SHORT_GROUP: usize = 16;

/// The crossing vertex of A-edge `e` in one B-edge's group of `Vertices::by_b`.
fn find_crossing(group: &[(u32, u32)], e: EdgeId) -> Option<u32> {
    if group.len() > SHORT_GROUP {
        let at = group.binary_search_by_key(&e.0, |&(x, _)| x).ok()?;
        Some(group[at].1)
    } else {
        group.iter().find(|&&(x, _)| x == e.0).map(|&(_, id)| id)
    }
}

/// The combinatorial result.
struct Assembled {
    topology: Topology,
    face_a: Vec<FaceId>,
    face_b: Vec<FaceId>,
    faces: Faces,
}

/// Cuts the input edges into pieces at their events and links the pieces into faces.
fn assemble<D: Domain>(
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

/// Coordinates and provenance of every vertex, in floating point after every decision.
fn place<D: Domain>(
    a: &Prepared<'_, D>,
    b: &Prepared<'_, D>,
    ta: &Traced,
    tb: &Traced,
    vx: &Vertices,
) -> (Vec<Point3>, Vec<Provenance>) {
    let nb = b.real_vertices;
    let located = |prep: &Prepared<'_, D>, l: Loc, x: D::Point| -> Location {
        match l {
            Loc::Vertex(v) if v.index() < prep.real_vertices => Location::Vertex(prep.input_vertex(v)),
            Loc::Edge(h) if prep.is_real_edge(h.edge()) => {
                let h = h.edge().halfedge();
                let (p0, p1) = (
                    prep.pos[prep.topo.origin(h).index()],
                    prep.pos[prep.topo.target(h).index()],
                );
                Location::Edge {
                    halfedge: prep.input_halfedge(h),
                    t: D::parameter(p0, p1, x),
                }
            }
            Loc::Face(f) if prep.is_real_face(f) => {
                let [u, v, w] = prep.topo.triangle(f);
                let bary = D::barycentric(prep.pos[u.index()], prep.pos[v.index()], prep.pos[w.index()], x);
                Location::Face {
                    face: prep.input_face(f),
                    bary,
                }
            }
            _ => Location::Outside,
        }
    };
    vx.kinds
        .par_iter()
        .map(|k| match *k {
            Kind::Input { b: false, v } => {
                let p = a.pos[v as usize];
                let at_b = match ta.loc[v as usize] {
                    Loc::Vertex(w) if w.index() < nb => Location::Vertex(b.input_vertex(w)),
                    l => located(b, l, p),
                };
                (
                    D::to_xyz(p),
                    Provenance {
                        a: Location::Vertex(a.input_vertex(VertexId(v))),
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
                        b: Location::Vertex(b.input_vertex(VertexId(v))),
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
                    a: Location::Edge {
                        halfedge: a.input_halfedge(ah),
                        t: s,
                    },
                    b: Location::Edge {
                        halfedge: b.input_halfedge(bh),
                        t,
                    },
                };
                (D::to_xyz(x), prov)
            }
        })
        .unzip()
}

/// The faces that are special in the plane: the unbounded one, and when the inputs do
/// not touch, the one with two boundary cycles.
struct Faces {
    unbounded: FaceId,
    /// (outer cycle of one input, face of the other it lies in).
    hole: Option<(FaceId, FaceId)>,
    /// The face of A that all of B lies in, when they do not touch (else none).
    b_in_a: FaceId,
    /// The face of B that all of A lies in, when they do not touch (else none).
    a_in_b: FaceId,
}

impl Faces {
    #[allow(clippy::too_many_arguments)]
    fn find<D: Domain>(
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
fn label<D: Domain>(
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{EdgeId, Mesh, Renumbering};
    use crate::overlay::frame::{plane_frame, prepare_plane};
    use crate::overlay::overlay_plane;

    /// `m` renumbered with scattered pairs of neighbours first, each pair at least three
    /// edges from the others: no vertex of a pair has a located neighbour at its turn, so
    /// each needs a jump walk from far away, and once the budget is spent the edge inside
    /// a pair joins two vertices that both waited.
    fn far_apart_first(m: &Mesh) -> Mesh {
        let t = &m.topology;
        let n = t.vertex_count();
        let mut blocked = vec![false; n];
        let mut first = Vec::new();
        for k in 0..n {
            let v = VertexId(((k * 7919) % n) as u32);
            let w = t.target(t.vertex_halfedge(v));
            if blocked[v.index()] || blocked[w.index()] {
                continue;
            }
            first.extend([v, w]);
            for u in [v, w] {
                for h in t.outgoing(u) {
                    for g in t.outgoing(t.target(h)) {
                        blocked[t.target(g).index()] = true;
                    }
                }
            }
        }
        let mut picked = vec![false; n];
        for v in &first {
            picked[v.index()] = true;
        }
        let rest = t.vertices().filter(|v| !picked[v.index()]);
        let vertices: Vec<VertexId> = first.iter().copied().chain(rest).collect();
        m.renumbered(&Renumbering {
            vertices,
            edges: (0..t.edge_count() as u32).map(EdgeId).collect(),
            faces: t.faces().collect(),
        })
    }

    /// V, E, F and crossings of an overlay.
    fn counts(o: &Overlay) -> (usize, usize, usize, usize) {
        (o.stats.vertices, o.stats.edges, o.stats.faces, o.stats.crossings)
    }

    #[test]
    fn jump_walks_stay_in_budget_and_deferred_vertices_are_traced_late() {
        let a = crate::gen::random_plane(4_000, 1).expect("generated");
        let b = crate::gen::random_plane(4_000, 2).expect("generated");
        let fa = far_apart_first(&a);
        let frame = plane_frame(&fa, &b);
        let (pa, pb) = (
            prepare_plane(&fa, Input::A, frame).expect("valid"),
            prepare_plane(&b, Input::B, frame).expect("valid"),
        );
        let seed = (
            VertexId(pa.real_vertices as u32),
            Loc::Vertex(VertexId(pb.real_vertices as u32)),
        );
        let traced = trace_all(&pa, &pb, Input::B, seed).expect("traced");
        assert!(
            traced.deferred > 0,
            "the far-apart vertices spend the jump budget"
        );
        assert_eq!(traced.order.len(), pa.real_edges, "every real edge traced once");
        let (o, fo) = (
            overlay_plane(&a, &b).expect("overlay"),
            overlay_plane(&fa, &b).expect("overlay"),
        );
        assert_eq!(counts(&o), counts(&fo));
        let sorted = |o: &Overlay| {
            let mut p: Vec<[u64; 3]> = o.positions.values().iter().map(|p| p.map(f64::to_bits)).collect();
            p.sort_unstable();
            p
        };
        assert_eq!(sorted(&o), sorted(&fo), "same vertices, bit for bit");
    }

    #[test]
    fn long_crossing_groups_are_found_like_short_ones() {
        // A coarse B: most of its edges are crossed by more A-edges than a short group
        // holds, so the B pass finds its crossings by binary search; swapped, every group
        // is short. Both orders must give the same subdivision.
        let fine = crate::gen::random_sphere(3_000, 5).expect("generated");
        let coarse = crate::gen::random_sphere(12, 6).expect("generated");
        let fc = crate::overlay::overlay_sphere(&fine, &coarse).expect("overlay");
        let cf = crate::overlay::overlay_sphere(&coarse, &fine).expect("overlay");
        let mut per_b_edge = vec![0usize; coarse.topology.edge_count()];
        for p in fc.provenance.values().iter().filter(|p| p.is_crossing()) {
            if let Location::Edge { halfedge, .. } = p.b {
                per_b_edge[halfedge.edge().index()] += 1;
            }
        }
        let long = per_b_edge.iter().filter(|&&c| c > SHORT_GROUP).count();
        assert!(long > per_b_edge.len() / 2, "{per_b_edge:?}");
        assert_eq!(counts(&fc), counts(&cf));
        let (v, e, f, k) = counts(&fc);
        assert_eq!(v, 3_000 + 12 + k, "generic inputs: no merged vertices");
        assert_eq!(v + f, e + 2, "Euler on the sphere");
    }
}
