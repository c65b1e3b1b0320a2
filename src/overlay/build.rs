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

use super::domain::Domain;
use super::error::OverlayError;
use super::frame::Prepared;
use super::provenance::{Location, Provenance};
use super::walk::{Event, Loc, Walker};
use super::{Overlay, OverlayStats};
use crate::kernel::{stats, Sign};
use crate::mesh::{EdgeId, FaceData, FaceId, HalfedgeId, Topology, VertexData, VertexId};
use rustc_hash::FxHashMap;
use std::cmp::Ordering;

/// Every edge of one input traced through the other.
struct Traced {
    /// Location of every vertex (real and fill) in the other input.
    loc: Vec<Loc>,
    /// Events of each real edge, in the direction of its half-edge `2e`.
    range: Vec<(u32, u32)>,
    events: Vec<Event>,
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
    x: &Prepared<D>,
    y: &Prepared<D>,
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
    Ok(Traced { loc, range, events })
}

/// How an overlay vertex is placed, for the angular sort around it.
#[derive(Clone, Copy)]
enum Kind<P> {
    /// At an input point.
    Input(P),
    /// Proper crossing of A's half-edge `2e` and B's half-edge `2e'`.
    Crossing { a: EdgeId, b: EdgeId },
}

/// Computes the overlay of two prepared inputs, seeded with one location of each in
/// the other.
pub(crate) fn overlay<D: Domain>(
    a: &Prepared<D>,
    b: &Prepared<D>,
    seed_a: (VertexId, Loc),
    seed_b: (VertexId, Loc),
) -> Result<Overlay, OverlayError> {
    let clock = std::time::Instant::now();
    let before = stats::snapshot();
    let ta = trace_all(a, b, 'B', seed_a)?;
    let tb = trace_all(b, a, 'A', seed_b)?;
    phase("traces", &clock);

    // ---- vertices --------------------------------------------------------------------
    let na = a.real_vertices;
    let nb = b.real_vertices;
    let mut kinds: Vec<Kind<D::Point>> = Vec::with_capacity(na + nb);
    let ov_a: Vec<u32> = (0..na as u32).collect();
    kinds.extend(a.pos[..na].iter().map(|&p| Kind::Input(p)));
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
            kinds.push(Kind::Input(b.pos[v]));
        }
    }

    // Crossings, created along A's edges; grouped by B-edge for lookup from B's traces.
    let mut cross_count = vec![0u32; b.real_edges + 1];
    for e in 0..a.real_edges {
        let (s, t) = ta.range[e];
        for ev in &ta.events[s as usize..t as usize] {
            if let Event::Cross(bh) = *ev {
                if b.is_real_edge(bh.edge()) {
                    cross_count[bh.edge().index() + 1] += 1;
                }
            }
        }
    }
    for i in 0..b.real_edges {
        cross_count[i + 1] += cross_count[i];
    }
    let crossings = cross_count[b.real_edges] as usize;
    let mut by_b: Vec<(u32, u32)> = vec![(0, 0); crossings]; // (a-edge, overlay vertex)
    let mut fill = cross_count.clone();

    // ---- pieces ------------------------------------------------------------------------
    // Half-edge 2i runs u → v of piece i; per half-edge: witness, A- and B-half-edge.
    let mut he_origin: Vec<u32> = Vec::with_capacity(2 * (a.real_edges + b.real_edges + 2 * crossings));
    let mut he_wit: Vec<D::Point> = Vec::with_capacity(he_origin.capacity());
    let mut he_a: Vec<HalfedgeId> = Vec::with_capacity(he_origin.capacity());
    let mut he_b: Vec<HalfedgeId> = Vec::with_capacity(he_origin.capacity());
    let mut shared: FxHashMap<u64, u32> = FxHashMap::default();
    let key = |u: u32, v: u32| (u64::from(u.min(v)) << 32) | u64::from(u.max(v));
    let mut seq: Vec<u32> = Vec::new();

    for e in 0..a.real_edges {
        let h = EdgeId(e as u32).halfedge();
        let (a0, a1) = (a.topo.origin(h), a.topo.target(h));
        seq.clear();
        seq.push(ov_a[a0.index()]);
        let (s, t) = ta.range[e];
        for ev in &ta.events[s as usize..t as usize] {
            match *ev {
                Event::Cross(bh) => {
                    if b.is_real_edge(bh.edge()) {
                        let id = kinds.len() as u32;
                        kinds.push(Kind::Crossing {
                            a: EdgeId(e as u32),
                            b: bh.edge(),
                        });
                        let slot = &mut fill[bh.edge().index()];
                        by_b[*slot as usize] = (e as u32, id);
                        *slot += 1;
                        seq.push(id);
                    }
                }
                Event::Vertex(bv) => seq.push(ov_b[bv.index()]),
            }
        }
        seq.push(ov_a[a1.index()]);
        let (w1, w0) = (a.pos[a1.index()], a.pos[a0.index()]);
        for pair in seq.windows(2) {
            let (u, v) = (pair[0], pair[1]);
            let i = he_origin.len() as u32 / 2;
            if is_input(&kinds, u) && is_input(&kinds, v) {
                shared.insert(key(u, v), i);
            }
            he_origin.extend([u, v]);
            he_wit.extend([w1, w0]);
            he_a.extend([h, h.twin()]);
            he_b.extend([HalfedgeId::NONE, HalfedgeId::NONE]);
        }
    }
    for e in 0..b.real_edges {
        let (s, t) = (cross_count[e] as usize, cross_count[e + 1] as usize);
        by_b[s..t].sort_unstable();
    }
    for e in 0..b.real_edges {
        let h = EdgeId(e as u32).halfedge();
        let (b0, b1) = (b.topo.origin(h), b.topo.target(h));
        seq.clear();
        seq.push(ov_b[b0.index()]);
        let group = &by_b[cross_count[e] as usize..cross_count[e + 1] as usize];
        let (s, t) = tb.range[e];
        for ev in &tb.events[s as usize..t as usize] {
            match *ev {
                Event::Cross(ah) => {
                    if a.is_real_edge(ah.edge()) {
                        let ae = ah.edge().0;
                        let at =
                            group
                                .binary_search_by_key(&ae, |&(x, _)| x)
                                .map_err(|_| OverlayError::Lost {
                                    mesh: 'A',
                                    face: a.topo.face(ah),
                                })?;
                        seq.push(group[at].1);
                    }
                }
                Event::Vertex(av) => seq.push(ov_a[av.index()]),
            }
        }
        seq.push(ov_b[b1.index()]);
        let (w1, w0) = (b.pos[b1.index()], b.pos[b0.index()]);
        for pair in seq.windows(2) {
            let (u, v) = (pair[0], pair[1]);
            if is_input(&kinds, u) && is_input(&kinds, v) {
                if let Some(&i) = shared.get(&key(u, v)) {
                    let i = i as usize;
                    if he_origin[2 * i] == u {
                        he_b[2 * i] = h;
                        he_b[2 * i + 1] = h.twin();
                    } else {
                        he_b[2 * i] = h.twin();
                        he_b[2 * i + 1] = h;
                    }
                    continue;
                }
            }
            he_origin.extend([u, v]);
            he_wit.extend([w1, w0]);
            he_a.extend([HalfedgeId::NONE, HalfedgeId::NONE]);
            he_b.extend([h, h.twin()]);
        }
    }
    drop(shared);
    phase("pieces", &clock);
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
            Kind::Input(p) => sort_around::<D>(p, slots, &he_wit, &mut keyed),
            Kind::Crossing { a: ea, b: eb } => {
                let ah = ea.halfedge();
                let bh = eb.halfedge();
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
                let (p0, p1) = (a.pos[a.topo.origin(ah).index()], a.pos[a.topo.target(ah).index()]);
                let q1 = b.pos[b.topo.target(bh).index()];
                // Counterclockwise from "towards a1": B's forward half first when b1 is left.
                if D::orient(p0, p1, q1) == Sign::Negative {
                    ord.swap(1, 3);
                }
                if ord.contains(&u32::MAX) || slots.len() != 4 {
                    return Err(OverlayError::Lost {
                        mesh: 'B',
                        face: FaceId::NONE,
                    });
                }
                slots.copy_from_slice(&ord);
            }
        }
    }
    let mut rank = vec![0u32; nh];
    phase("rotation", &clock);
    for v in 0..nv {
        let (s, t) = (start[v] as usize, start[v + 1] as usize);
        for (i, &h) in ring[s..t].iter().enumerate() {
            rank[h as usize] = i as u32;
        }
    }
    // next(h) = the half-edge clockwise after twin(h) around h's target.
    let mut he_next = vec![HalfedgeId::NONE; nh];
    for h in 0..nh {
        let t = h ^ 1;
        let v = he_origin[t] as usize;
        let (s, len) = (start[v], start[v + 1] - start[v]);
        let r = rank[t];
        let prev = if r == 0 { len - 1 } else { r - 1 };
        he_next[h] = HalfedgeId(ring[(s + prev) as usize]);
    }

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
    let nc = cycles.len();
    let label = |he: &[HalfedgeId], prep: &Prepared<D>| -> Vec<FaceId> {
        let mut lab = vec![FaceId::NONE; nc];
        let mut known = vec![false; nc];
        let mut stack = Vec::new();
        for h in 0..nh {
            let src = he[h];
            if src.is_some() {
                let c = he_cycle[h] as usize;
                if !known[c] {
                    let f = prep.topo.face(src);
                    lab[c] = if prep.is_real_face(f) { f } else { FaceId::NONE };
                    known[c] = true;
                    stack.push(c);
                }
            }
        }
        // Crossing a piece that is not on this input's edges keeps the face of it.
        let mut members: Vec<u32> = vec![0; nc + 1];
        for &c in &he_cycle {
            members[c as usize + 1] += 1;
        }
        for i in 0..nc {
            members[i + 1] += members[i];
        }
        let mut list = vec![0u32; nh];
        let mut at = members.clone();
        for (h, &c) in he_cycle.iter().enumerate() {
            list[at[c as usize] as usize] = h as u32;
            at[c as usize] += 1;
        }
        while let Some(c) = stack.pop() {
            for &h in &list[members[c] as usize..members[c + 1] as usize] {
                if he[h as usize].is_none() {
                    let d = he_cycle[(h ^ 1) as usize] as usize;
                    if !known[d] {
                        known[d] = true;
                        lab[d] = lab[c];
                        stack.push(d);
                    }
                }
            }
        }
        lab
    };
    let lab_a = label(&he_a, a);
    phase("cycles", &clock);
    let lab_b = label(&he_b, b);
    phase("labels", &clock);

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
    let mut he_prev = vec![HalfedgeId::NONE; nh];
    for h in 0..nh {
        he_prev[he_next[h].index()] = HalfedgeId(h as u32);
    }
    let mut v_halfedge = vec![HalfedgeId::NONE; nv];
    for h in 0..nh {
        let v = he_origin[h] as usize;
        if he_face[h].is_none() {
            if v_halfedge[v].is_some() && he_face[v_halfedge[v].index()].is_none() {
                return Err(OverlayError::NonManifoldResult(format!(
                    "the uncovered region touches itself at an overlay vertex ({} in the plane)",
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
        he_origin: he_origin.iter().map(|&o| VertexId(o)).collect(),
        he_face,
        v_halfedge,
        f_halfedge,
    };

    phase("topology", &clock);
    // ---- coordinates and provenance (floating point, after all decisions) ------------------
    let locate = |prep: &Prepared<D>, l: Loc, x: D::Point| -> Location {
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
    let mut positions = Vec::with_capacity(nv);
    let mut provenance = Vec::with_capacity(nv);
    for (i, k) in kinds.iter().enumerate() {
        let (p, prov) = match *k {
            Kind::Input(p) if i < na => (
                p,
                Provenance {
                    a: Location::Vertex(VertexId(i as u32)),
                    b: locate(b, ta.loc[i], p),
                },
            ),
            Kind::Input(p) => {
                // A B-vertex of its own: find which (ov_b is injective on these).
                (
                    p,
                    Provenance {
                        a: Location::Outside,
                        b: Location::Outside,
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
                (
                    x,
                    Provenance {
                        a: Location::Edge { halfedge: ah, t: s },
                        b: Location::Edge { halfedge: bh, t },
                    },
                )
            }
        };
        positions.push(D::to_xyz(p));
        provenance.push(prov);
    }
    for (v, &id) in ov_b.iter().enumerate() {
        let p = b.pos[v];
        let bl = Location::Vertex(VertexId(v as u32));
        if (id as usize) < na {
            provenance[id as usize].b = bl;
        } else {
            provenance[id as usize] = Provenance {
                a: locate(a, tb.loc[v], p),
                b: bl,
            };
        }
    }

    phase("provenance", &clock);
    // ---- counts -------------------------------------------------------------------------------
    let edges = nh / 2;
    let faces = if D::NAME == "plane" {
        // Euler for a planar graph with C components: V − E + F = 1 + C (F counts the
        // unbounded face once, as an arrangement does).
        let c = components(nv, &topology);
        (edges + 1 + c) - nv
    } else {
        f_halfedge_len(&topology)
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

fn f_halfedge_len(t: &Topology) -> usize {
    t.face_count()
}

#[inline]
fn is_input<P>(kinds: &[Kind<P>], v: u32) -> bool {
    matches!(kinds[v as usize], Kind::Input(_))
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
fn sort_around<D: Domain>(p: D::Point, slots: &mut [u32], wit: &[D::Point], keyed: &mut Vec<(u8, u32)>) {
    if slots.len() < 3 {
        return;
    }
    let r = wit[slots[0] as usize];
    // The reference itself is classified without a predicate call: orient(p, r, r) is
    // exactly degenerate and would cost an exact evaluation.
    let s = slots[1..]
        .iter()
        .map(|&h| wit[h as usize])
        .find(|&w| !D::orient(p, r, w).is_zero());
    let Some(s) = s else { return };
    let sr = D::orient(p, s, r);
    // Class 0: the ray of r; 1: the open upper half; 2: the ray opposite r; 3: the lower half.
    keyed.clear();
    keyed.push((0, slots[0]));
    for &h in &slots[1..] {
        let w = wit[h as usize];
        let class = match D::orient(p, r, w) {
            Sign::Positive => 1,
            Sign::Negative => 3,
            Sign::Zero if D::orient(p, s, w) == sr => 0,
            Sign::Zero => 2,
        };
        keyed.push((class, h));
    }
    keyed.sort_by(|x, y| {
        x.0.cmp(&y.0).then_with(|| {
            if x.0 % 2 == 0 {
                return Ordering::Equal;
            }
            match D::orient(p, wit[x.1 as usize], wit[y.1 as usize]) {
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

fn phase(name: &str, clock: &std::time::Instant) {
    if std::env::var_os("SHAPESPACE_PHASES").is_some() {
        eprintln!("{name}: {:.3}", clock.elapsed().as_secs_f64());
    }
}
