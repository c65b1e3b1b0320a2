//! Tracing: every edge of one input through the other.

use crate::mesh::Input;
use crate::mesh::{FaceId, HalfedgeId, VertexId};
use crate::overlay::domain::Domain;
use crate::overlay::error::{OverlayError, Subdivision};
use crate::overlay::frame::Prepared;
use crate::overlay::walk::{Event, Loc, Walker};

/// Every edge of one input traced through the other.
pub(super) struct Traced {
    /// Location of every vertex (real and fill) in the other input.
    pub(super) loc: Vec<Loc>,
    /// Events of each real edge, in the direction of its half-edge `2e`.
    pub(super) range: Vec<(u32, u32)>,
    pub(super) events: Vec<Event>,
    /// Real edges in the order they were traced (by their first vertex in id order).
    pub(super) order: Vec<u32>,
    /// Vertices that waited for an edge to reach them (the jump budget was spent).
    #[cfg_attr(not(test), allow(dead_code))]
    pub(super) deferred: usize,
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
pub(super) fn trace_all<D: Domain>(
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::{EdgeId, Mesh, Renumbering};
    use crate::overlay::frame::{plane_frame, prepare_plane};
    use crate::overlay::{overlay_plane, Overlay};

    /// `m` renumbered with scattered pairs of neighbours first, each pair at least three
    /// edges from the others: no vertex of a pair has a located neighbour at its turn, so
    /// each needs a jump walk from far away, and once the budget is spent the edge inside
    /// a pair joins two vertices that both waited. (Also in `tests/overlay.rs`.)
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

    /// A `k` × `k` grid of unit squares, each cut by a diagonal, moved by `shift`.
    fn grid(k: u32, shift: [f64; 2]) -> Mesh {
        let points = (0..=k)
            .flat_map(|j| (0..=k).map(move |i| [f64::from(i) + shift[0], f64::from(j) + shift[1], 0.0]))
            .collect();
        let id = |i: u32, j: u32| j * (k + 1) + i;
        let mut triangles = Vec::new();
        for j in 0..k {
            for i in 0..k {
                triangles.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
                triangles.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
            }
        }
        Mesh::from_triangles(points, &triangles).expect("a grid")
    }

    /// V, E, F and crossings of an overlay.
    fn counts(o: &Overlay) -> (usize, usize, usize, usize) {
        (o.stats.vertices, o.stats.edges, o.stats.faces, o.stats.crossings)
    }

    /// The budget's bookkeeping, on grids; `tests/overlay.rs` has the same check of the
    /// result on random inputs.
    #[test]
    fn jump_walks_stay_in_budget_and_deferred_vertices_are_traced_late() {
        let a = grid(63, [0.0, 0.0]);
        let b = grid(63, [0.37, 0.21]);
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
}
