//! Point location and edge tracing by walking, decided by exact predicates on input
//! points only (thesis §3.5; Alexa 2000).
//!
//! A trace follows the segment (arc) `p → q` of one mesh through the triangles of the
//! other, from a known location of `p`, and reports every event — a proper crossing of an
//! edge, or passing through a vertex — **in order along the segment**, then the location
//! of `q`. Every decision is `orient(p, q, x)` (which side of the traced line a vertex
//! `x` lies on) or `orient` of a triangle side against `q`; no constructed point ever
//! enters a predicate.

use super::domain::Domain;
use super::error::OverlayError;
use crate::kernel::Sign;
use crate::mesh::Input;
use crate::mesh::{FaceId, HalfedgeId, Topology, VertexId};

/// Where a point lies in a triangulation.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Loc {
    /// Exactly at a vertex.
    Vertex(VertexId),
    /// In the relative interior of the edge of this half-edge.
    Edge(HalfedgeId),
    /// In the interior of a face.
    Face(FaceId),
}

/// An event along a traced segment, in order from its start.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Event {
    /// Proper crossing of the interior of this edge.
    Cross(HalfedgeId),
    /// The segment passes through this vertex (in its interior).
    Vertex(VertexId),
}

/// Walks through one triangulation (`topo`, `pos`) that covers the domain.
pub(crate) struct Walker<'a, D: Domain> {
    pub topo: &'a Topology,
    pub pos: &'a [D::Point],
    /// A or B, for error messages.
    pub name: Input,
}

enum State {
    /// Entering the face left of this half-edge through the interior of its edge.
    Through(HalfedgeId),
    /// At a vertex, which is not the end of the segment.
    At(VertexId),
}

impl<D: Domain> Walker<'_, D> {
    #[inline]
    fn p(&self, v: VertexId) -> D::Point {
        self.pos[v.index()]
    }

    /// The location of `q` in the closed triangle `f`, or `None` if outside.
    pub fn locate_in_face(&self, f: FaceId, q: D::Point) -> Option<Loc> {
        let t = self.topo;
        let h0 = t.face_halfedge(f);
        let h1 = t.next(h0);
        let h2 = t.next(h1);
        let (a, b, c) = (t.origin(h0), t.origin(h1), t.origin(h2));
        let s0 = D::orient(self.p(a), self.p(b), q);
        if s0.is_negative() {
            return None;
        }
        let s1 = D::orient(self.p(b), self.p(c), q);
        if s1.is_negative() {
            return None;
        }
        let s2 = D::orient(self.p(c), self.p(a), q);
        if s2.is_negative() {
            return None;
        }
        Some(match (s0.is_zero(), s1.is_zero(), s2.is_zero()) {
            (false, false, false) => Loc::Face(f),
            (true, false, false) => Loc::Edge(h0),
            (false, true, false) => Loc::Edge(h1),
            (false, false, true) => Loc::Edge(h2),
            (true, true, _) => Loc::Vertex(b),
            (_, true, true) => Loc::Vertex(c),
            (true, _, true) => Loc::Vertex(a),
        })
    }

    /// Locates `q` by testing every face: O(F). Used once per connected input, to seed
    /// the coherent walks.
    pub fn locate_brute_force(&self, q: D::Point) -> Option<Loc> {
        self.topo.faces().find_map(|f| self.locate_in_face(f, q))
    }

    /// Traces `p → q` from `start` (the location of `p`), appending events in order,
    /// and returns the location of `q`.
    ///
    /// # Errors
    /// [`OverlayError::Lost`] when the triangulation is not an embedding after all.
    pub fn trace(
        &self,
        p: D::Point,
        q: D::Point,
        start: Loc,
        events: &mut Vec<Event>,
    ) -> Result<Loc, OverlayError> {
        match self.trace_at_most(p, q, start, events, usize::MAX)? {
            (Some(l), _) => Ok(l),
            (None, _) => Err(OverlayError::Lost {
                mesh: self.name,
                face: FaceId::NONE,
            }),
        }
    }

    /// [`Self::trace`] giving up after `steps` steps (faces or vertices passed): the
    /// location of `q` if it was reached (`None` if not), and the steps taken.
    ///
    /// # Errors
    /// As [`Self::trace`].
    pub fn trace_at_most(
        &self,
        p: D::Point,
        q: D::Point,
        start: Loc,
        events: &mut Vec<Event>,
        steps: usize,
    ) -> Result<(Option<Loc>, usize), OverlayError> {
        let t = self.topo;
        let side = |v: VertexId| D::orient(p, q, self.p(v));
        let lost = |f: FaceId| OverlayError::Lost {
            mesh: self.name,
            face: f,
        };

        // A trace crosses each face at most once: more steps than faces means a loop.
        let budget = t.face_count() + t.vertex_count() + 4;
        let mut taken = 0;
        let mut state = match start {
            Loc::Vertex(v) => State::At(v),
            Loc::Face(f) => {
                if let Some(l) = self.locate_in_face(f, q) {
                    return Ok((Some(l), taken));
                }
                let hs = [
                    t.face_halfedge(f),
                    t.next(t.face_halfedge(f)),
                    t.prev(t.face_halfedge(f)),
                ];
                let s = hs.map(|h| side(t.origin(h)));
                let mut next = None;
                for i in 0..3 {
                    let j = (i + 1) % 3;
                    let k = (i + 2) % 3;
                    if s[i].is_negative() && s[j].is_positive() {
                        events.push(Event::Cross(hs[i]));
                        next = Some(State::Through(hs[i].twin()));
                        break;
                    }
                    if s[i].is_zero() && s[k].is_negative() && s[j].is_positive() {
                        let v = t.origin(hs[i]);
                        events.push(Event::Vertex(v));
                        next = Some(State::At(v));
                        break;
                    }
                }
                next.ok_or_else(|| lost(f))?
            }
            Loc::Edge(h) => {
                let (x, y) = (t.origin(h), t.target(h));
                match (side(x), side(y)) {
                    (Sign::Positive, Sign::Negative) => State::Through(h),
                    (Sign::Negative, Sign::Positive) => State::Through(h.twin()),
                    (Sign::Zero, Sign::Zero) => {
                        // q lies on the line of this edge: run along it towards the end ahead.
                        let off = self.off_line_vertex(h);
                        let ahead_y = D::orient(p, self.p(off), self.p(y)) == D::orient(p, self.p(off), q);
                        let hv = if ahead_y { h } else { h.twin() };
                        match self.run_along(hv, p, q, off, events) {
                            Ok(end) => return Ok((Some(end), taken)),
                            Err(v) => State::At(v),
                        }
                    }
                    _ => return Err(lost(t.face(h))),
                }
            }
        };

        loop {
            if taken == budget {
                return Err(lost(FaceId::NONE));
            }
            if taken == steps {
                return Ok((None, taken));
            }
            taken += 1;
            state = match state {
                State::Through(h) => {
                    let f = t.face(h);
                    if f.is_none() {
                        return Err(lost(t.face(h.twin())));
                    }
                    let hn = t.next(h);
                    let hp = t.prev(h);
                    let (x, y, k) = (t.origin(h), t.origin(hn), t.origin(hp));
                    let a = D::orient(self.p(y), self.p(k), q);
                    let b = D::orient(self.p(k), self.p(x), q);
                    if !a.is_negative() && !b.is_negative() {
                        let l = match (a.is_zero(), b.is_zero()) {
                            (false, false) => Loc::Face(f),
                            (true, false) => Loc::Edge(hn),
                            (false, true) => Loc::Edge(hp),
                            (true, true) => Loc::Vertex(k),
                        };
                        return Ok((Some(l), taken));
                    }
                    match side(k) {
                        Sign::Positive => {
                            events.push(Event::Cross(hn));
                            State::Through(hn.twin())
                        }
                        Sign::Negative => {
                            events.push(Event::Cross(hp));
                            State::Through(hp.twin())
                        }
                        Sign::Zero => {
                            events.push(Event::Vertex(k));
                            State::At(k)
                        }
                    }
                }
                State::At(v) => {
                    let pv = self.p(v);
                    // A neighbour off the traced line, to tell "ahead" from "behind".
                    let mut witness = None;
                    for h in t.outgoing(v) {
                        if !side(t.target(h)).is_zero() {
                            witness = Some(t.target(h));
                            break;
                        }
                    }
                    let Some(s) = witness else {
                        return Err(lost(t.face(t.vertex_halfedge(v))));
                    };
                    let ps = self.p(s);
                    let q_side = D::orient(pv, ps, q);
                    let mut found = None;
                    for h in t.outgoing(v) {
                        let w = t.target(h);
                        let sw = side(w);
                        if sw.is_zero() {
                            if D::orient(pv, ps, self.p(w)) == q_side {
                                found = Some(Err(h));
                                break;
                            }
                            continue;
                        }
                        if sw.is_negative() && t.face(h).is_some() {
                            let k = t.target(t.next(h));
                            if side(k).is_positive() {
                                found = Some(Ok(h));
                                break;
                            }
                        }
                    }
                    match found {
                        // Along the edge v → w.
                        Some(Err(hv)) => {
                            let off = self.off_line_vertex(hv);
                            match self.run_along(hv, pv, q, off, events) {
                                Ok(end) => return Ok((Some(end), taken)),
                                Err(w) => State::At(w),
                            }
                        }
                        // Into the wedge (face) left of h.
                        Some(Ok(h)) => {
                            let hn = t.next(h);
                            match D::orient(self.p(t.origin(hn)), self.p(t.target(hn)), q) {
                                Sign::Positive => return Ok((Some(Loc::Face(t.face(h))), taken)),
                                Sign::Zero => return Ok((Some(Loc::Edge(hn)), taken)),
                                Sign::Negative => {
                                    events.push(Event::Cross(hn));
                                    State::Through(hn.twin())
                                }
                            }
                        }
                        None => return Err(lost(t.face(t.vertex_halfedge(v)))),
                    }
                }
            };
        }
    }

    /// The third vertex of a face beside `h` (a vertex off the line of `h`).
    fn off_line_vertex(&self, h: HalfedgeId) -> VertexId {
        let t = self.topo;
        let g = if t.face(h).is_some() { h } else { h.twin() };
        t.target(t.next(g))
    }

    /// The segment runs along `hv` (from a point `cur` on its line, before its target
    /// `w`) towards `q`. Returns the end location if `q` is on this edge, or `Err(w)`
    /// after pushing the event of passing `w`.
    fn run_along(
        &self,
        hv: HalfedgeId,
        cur: D::Point,
        q: D::Point,
        off: VertexId,
        events: &mut Vec<Event>,
    ) -> Result<Loc, VertexId> {
        let w = self.topo.target(hv);
        let pw = self.p(w);
        let po = self.p(off);
        let sq = D::orient(po, pw, q);
        if sq.is_zero() {
            return Ok(Loc::Vertex(w));
        }
        if sq == D::orient(po, pw, cur) {
            return Ok(Loc::Edge(hv));
        }
        events.push(Event::Vertex(w));
        Err(w)
    }
}
