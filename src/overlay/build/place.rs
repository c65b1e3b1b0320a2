//! Placement: coordinates and provenance, in floating point after every decision.

use super::trace::Traced;
use super::vertices::{Kind, Vertices};
use crate::kernel::Point3;
use crate::mesh::VertexId;
use crate::overlay::domain::Domain;
use crate::overlay::frame::Prepared;
use crate::overlay::provenance::{Location, Provenance};
use crate::overlay::walk::Loc;
use rayon::prelude::*;

/// Coordinates and provenance of every vertex, in floating point after every decision.
pub(super) fn place<D: Domain>(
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
