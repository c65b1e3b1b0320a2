//! The overlay's vertices: A's, B's not merged into A's, and the crossings.

use super::trace::Traced;
use crate::mesh::EdgeId;
use crate::overlay::domain::Domain;
use crate::overlay::frame::Prepared;
use crate::overlay::walk::{Event, Loc};

/// How an overlay vertex is placed, for the angular sort around it.
#[derive(Clone, Copy)]
pub(super) enum Kind {
    /// At input vertex `v` of A (`b == false`) or B.
    Input { b: bool, v: u32 },
    /// Proper crossing of A's edge and B's edge.
    Crossing { a: EdgeId, b: EdgeId },
}

/// The overlay's vertices: inputs (A's, then B's not merged into A's), then crossings in
/// A's trace order, with the crossings grouped by B-edge.
pub(super) struct Vertices {
    pub(super) kinds: Vec<Kind>,
    /// Overlay vertex of each vertex of B.
    pub(super) ov_b: Vec<u32>,
    /// Number of input vertices (the first crossing's id).
    pub(super) inputs: usize,
    /// (A-edge, crossing vertex) per B-edge `e` in `by_b[cross_start[e]..cross_start[e + 1]]`,
    /// in trace order, sorted by A-edge when longer than [`SHORT_GROUP`].
    pub(super) by_b: Vec<(u32, u32)>,
    pub(super) cross_start: Vec<u32>,
}

impl Vertices {
    /// Numbers the vertices from A's trace `ta`: A's, B's not merged into A's, then the
    /// crossings in A's trace order, grouped by B-edge.
    pub(super) fn number<D: Domain>(a: &Prepared<'_, D>, b: &Prepared<'_, D>, ta: &Traced) -> Vertices {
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
        Vertices {
            kinds,
            ov_b,
            inputs: c0,
            by_b,
            cross_start,
        }
    }
}

/// Groups of `Vertices::by_b` up to this long are left in trace order and searched
/// linearly; longer ones are sorted by A-edge. (`tests/overlay.rs` counts on 16.)
const SHORT_GROUP: usize = 16;

/// The crossing vertex of A-edge `e` in one B-edge's group of `Vertices::by_b`.
pub(super) fn find_crossing(group: &[(u32, u32)], e: EdgeId) -> Option<u32> {
    if group.len() > SHORT_GROUP {
        let at = group.binary_search_by_key(&e.0, |&(x, _)| x).ok()?;
        Some(group[at].1)
    } else {
        group.iter().find(|&&(x, _)| x == e.0).map(|&(_, id)| id)
    }
}
