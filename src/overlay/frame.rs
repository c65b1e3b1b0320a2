//! Input preparation: validation of the embeddings, and in the plane, closing each input
//! to a triangulation of one common frame triangle.
//!
//! The traversal wants both inputs to cover the same domain, so that a walk never leaves
//! the mesh. The sphere is covered already. In the plane, each input is completed by
//! *fill* triangles between its boundary and a frame triangle far outside both inputs
//! (a constrained Delaunay triangulation of the boundary and the frame, by `spade`, whose
//! predicates are exact). The frame's corners are powers of two, identical for both
//! inputs, so they merge exactly. Fill edges are traced only to locate vertices; fill
//! pieces and crossings with fill edges are dropped from the result.

use super::domain::{Domain, Plane, Sphere};
use super::error::{FaceDefect, OverlayError, Subdivision};
use crate::embed::check_sphere;
use crate::kernel::{Point2, Sign};
use crate::mesh::Input;
use crate::mesh::{
    is_scattered, EdgeId, FaceId, HalfedgeId, Mesh, Renumbering, Topology, VertexData, VertexId,
};
use spade::{ConstrainedDelaunayTriangulation, Point2 as SpadePoint, Triangulation};
use std::borrow::Cow;

/// One input, ready for the traversal: a triangulation covering the whole domain, of
/// which the first `real_*` elements are the input's own. An input whose ids are
/// scattered ([`is_scattered`]) is traced renumbered in a spatially coherent order
/// ([`Renumbering::spatial`]): otherwise on large inputs nearly every step of the
/// traversal would miss the cache. `ids` maps back to the input's ids, which is what the
/// overlay reports.
pub(crate) struct Prepared<'a, D: Domain> {
    pub topo: Cow<'a, Topology>,
    pub pos: Vec<D::Point>,
    pub real_vertices: usize,
    pub real_edges: usize,
    pub real_faces: usize,
    /// Input id of each element (new → input), if renumbered.
    pub ids: Option<Renumbering>,
}

impl<D: Domain> Prepared<'_, D> {
    #[inline]
    pub fn is_real_edge(&self, e: EdgeId) -> bool {
        e.index() < self.real_edges
    }
    #[inline]
    pub fn is_real_face(&self, f: FaceId) -> bool {
        f.is_some() && f.index() < self.real_faces
    }
    /// The input's id of vertex `v`.
    #[inline]
    pub fn input_vertex(&self, v: VertexId) -> VertexId {
        self.ids.as_ref().map_or(v, |r| r.vertices[v.index()])
    }
    /// The input's id of half-edge `h` (same direction).
    #[inline]
    pub fn input_halfedge(&self, h: HalfedgeId) -> HalfedgeId {
        self.ids.as_ref().map_or(h, |r| r.old_halfedge(h))
    }
    /// The input's id of face `f` (none stays none).
    #[inline]
    pub fn input_face(&self, f: FaceId) -> FaceId {
        match &self.ids {
            Some(r) if f.is_some() => r.faces[f.index()],
            _ => f,
        }
    }
}

/// Runs `check` on the input, spatially renumbered if its ids are scattered. When the
/// renumbered input fails, `check` runs again on the input as given, so that an error
/// names the first offending element in the input's own ids and order.
fn renumbered_or_error<'a, P: Copy + Send + Sync, T>(
    mesh: &'a Mesh,
    pos: Vec<P>,
    check: impl Fn(&Topology, Vec<P>) -> Result<T, OverlayError>,
) -> Result<(Option<Renumbering>, Cow<'a, Topology>, T), OverlayError> {
    if !is_scattered(&mesh.topology) {
        let t = check(&mesh.topology, pos)?;
        return Ok((None, Cow::Borrowed(&mesh.topology), t));
    }
    let ids = Renumbering::spatial(&mesh.topology, mesh.positions.values());
    let topo = mesh.topology.renumbered(&ids);
    match check(&topo, ids.vertex_values(&pos)) {
        Ok(t) => Ok((Some(ids), Cow::Owned(topo), t)),
        Err(renumbered) => Err(check(&mesh.topology, pos).err().unwrap_or(renumbered)),
    }
}

fn read_points<D: Domain>(mesh: &Mesh, name: Input) -> Result<Vec<D::Point>, OverlayError> {
    mesh.positions
        .iter()
        .map(|(v, &p)| D::from_input(v, p, name))
        .collect()
}

/// Checks faces `from..` of `topo`: triangles, positively oriented.
fn check_triangles<D: Domain>(
    topo: &Topology,
    pos: &[D::Point],
    name: Input,
    from: usize,
) -> Result<(), OverlayError> {
    for f in topo.faces().skip(from) {
        let h = topo.face_halfedge(f);
        if topo.next(topo.next(topo.next(h))) != h {
            return Err(OverlayError::NotTriangles { mesh: name, face: f });
        }
        let [a, b, c] = topo.triangle(f);
        match D::orient(pos[a.index()], pos[b.index()], pos[c.index()]) {
            Sign::Positive => {}
            Sign::Zero => {
                return Err(OverlayError::Flipped {
                    mesh: name,
                    domain: D::NAME,
                    face: f,
                    what: FaceDefect::Degenerate,
                })
            }
            Sign::Negative => {
                return Err(OverlayError::Flipped {
                    mesh: name,
                    domain: D::NAME,
                    face: f,
                    what: FaceDefect::Flipped,
                })
            }
        }
    }
    Ok(())
}

/// Validates a sphere embedding exactly ([`crate::embed::check_sphere`]), or trusts one
/// that arrived as an [`crate::embed::SphereEmbedding`] (`checked`).
pub(crate) fn prepare_sphere(
    mesh: &Mesh,
    name: Input,
    checked: bool,
) -> Result<Prepared<'_, Sphere>, OverlayError> {
    let pos = read_points::<Sphere>(mesh, name)?;
    let (ids, topo, pos) = renumbered_or_error(mesh, pos, |topo, pos| {
        if checked {
            return Ok(pos);
        }
        let dirs = VertexData::from_vec(pos);
        check_sphere(topo, &dirs)
            .map_err(|defect| OverlayError::NotASphereEmbedding { mesh: name, defect })?;
        Ok(dirs.into_vec())
    })?;
    Ok(Prepared {
        real_vertices: topo.vertex_count(),
        real_edges: topo.edge_count(),
        real_faces: topo.face_count(),
        topo,
        pos,
        ids,
    })
}

/// `2^k` as the product of two powers of two (one alone cannot reach 2^±1074).
fn two_to(k: i32) -> [f64; 2] {
    [2f64.powi(k / 2), 2f64.powi(k - k / 2)]
}

/// The exponent `k` of the frame's scale `r = 2^k`: the smallest power of two at least
/// the largest |coordinate| of both inputs (2^0 when all are zero), times 2.
fn frame_exponent(a: &Mesh, b: &Mesh) -> i32 {
    let m = a
        .positions
        .values()
        .iter()
        .chain(b.positions.values())
        .flat_map(|p| [p[0].abs(), p[1].abs()])
        .filter(|x| x.is_finite())
        .fold(0.0f64, f64::max);
    if m == 0.0 {
        return 1;
    }
    m.log2().ceil() as i32 + 1
}

/// The frame both planar inputs are closed against: corners that are powers of two,
/// far outside the bounding square of both inputs (and as close as that allows, so that
/// tiny inputs get a tiny frame).
pub(crate) fn plane_frame(a: &Mesh, b: &Mesh) -> [Point2; 3] {
    // r = 2^k ≥ m; the triangle (−2r, −2r), (6r, −2r), (−2r, 6r) contains [−r, r]² in
    // its interior (its hypotenuse x + y = 4r stays clear of the corner (r, r)).
    let [h0, h1] = two_to(frame_exponent(a, b));
    let (lo, hi) = (-2.0 * h0 * h1, 6.0 * h0 * h1);
    [[lo, lo], [hi, lo], [lo, hi]]
}

/// Validates a planar embedding and closes it against `frame`.
pub(crate) fn prepare_plane(
    mesh: &Mesh,
    name: Input,
    frame: [Point2; 3],
) -> Result<Prepared<'static, Plane>, OverlayError> {
    let pos = read_points::<Plane>(mesh, name)?;
    let (ids, topo, (closed, pos)) =
        renumbered_or_error(mesh, pos, |topo, pos| close_plane(topo, pos, name, frame))?;
    Ok(Prepared {
        real_vertices: topo.vertex_count(),
        real_edges: topo.edge_count(),
        real_faces: topo.face_count(),
        ids: ids.map(|r| r.extended(closed.vertex_count(), closed.edge_count(), closed.face_count())),
        topo: Cow::Owned(closed),
        pos,
    })
}

/// Checks a planar embedding and closes it against `frame` with fill triangles (new
/// vertices, edges and faces after the input's).
fn close_plane(
    topo: &Topology,
    mut pos: Vec<Point2>,
    name: Input,
    frame: [Point2; 3],
) -> Result<(Topology, Vec<Point2>), OverlayError> {
    check_triangles::<Plane>(topo, &pos, name, 0)?;
    let n = topo.vertex_count();

    // Constrained triangulation of the boundary vertices and the frame.
    let mut cdt: ConstrainedDelaunayTriangulation<SpadePoint<f64>> = ConstrainedDelaunayTriangulation::new();
    let mut handle_of = vec![None; n];
    let mut vertex_of = Vec::new(); // spade handle index → our vertex id (n.. for frame)
                                    // spade accepts magnitudes in about [2^-142, 2^201] only: it triangulates the points
                                    // scaled by a power of two (exact unless far below the frame) that brings the frame to
                                    // [-2, 6]. Its positions are never read back, and the fill it proposes is checked
                                    // exactly on the input coordinates below.
    let unit = {
        let k = (frame[1][0] / 6.0).log2().round() as i32;
        two_to(-k)
    };
    let insert =
        |cdt: &mut ConstrainedDelaunayTriangulation<SpadePoint<f64>>, p: Point2, vertex: VertexId| {
            let q = p.map(|x| x * unit[0] * unit[1]);
            cdt.insert(SpadePoint::new(q[0], q[1]))
                .map_err(|_| OverlayError::BadCoordinate {
                    mesh: name,
                    vertex,
                    reason: "coordinate more than 2^142 below the largest of both inputs, which the \
                         boundary fill cannot place",
                })
        };
    for (i, &c) in frame.iter().enumerate() {
        let h = insert(&mut cdt, c, VertexId::NONE)?;
        debug_assert_eq!(h.index(), i);
        vertex_of.push(VertexId((n + i) as u32));
    }
    let boundary: Vec<_> = topo
        .halfedges()
        .filter(|&h| topo.is_boundary_halfedge(h))
        .collect();
    for &h in &boundary {
        let v = topo.origin(h);
        let sh = insert(&mut cdt, pos[v.index()], v)?;
        if sh.index() != vertex_of.len() {
            // spade merged it with an earlier point: two boundary vertices coincide.
            let other = vertex_of[sh.index()];
            return Err(OverlayError::BoundaryNotSimple {
                mesh: name,
                first: v,
                second: other,
            });
        }
        vertex_of.push(v);
        handle_of[v.index()] = Some(sh);
    }
    for &h in &boundary {
        let (u, v) = (topo.origin(h), topo.target(h));
        let (Some(su), Some(sv)) = (handle_of[u.index()], handle_of[v.index()]) else {
            return Err(OverlayError::BoundaryNotSimple {
                mesh: name,
                first: u,
                second: v,
            });
        };
        let made = cdt.try_add_constraint(su, sv);
        let direct = made.len() == 1 && {
            let e = cdt.directed_edge(made[0]);
            let ends = [e.from().fix(), e.to().fix()];
            ends.contains(&su) && ends.contains(&sv)
        };
        if !direct {
            return Err(OverlayError::BoundaryNotSimple {
                mesh: name,
                first: u,
                second: v,
            });
        }
    }

    // Fill faces: those left of a boundary half-edge (outside the mesh), and everything
    // reachable from them without crossing a constraint edge.
    let mut outside = vec![false; cdt.num_all_faces()];
    let mut stack = Vec::new();
    for &h in &boundary {
        let (u, v) = (topo.origin(h), topo.target(h));
        let (Some(su), Some(sv)) = (handle_of[u.index()], handle_of[v.index()]) else {
            continue;
        };
        if let Some(e) = cdt.get_edge_from_neighbors(su, sv) {
            if let Some(f) = e.face().as_inner() {
                let i = f.fix().index();
                if !outside[i] {
                    outside[i] = true;
                    stack.push(f.fix());
                }
            }
        }
    }
    while let Some(fh) = stack.pop() {
        let f = cdt.face(fh);
        for e in f.adjacent_edges() {
            if e.is_constraint_edge() {
                continue;
            }
            if let Some(g) = e.rev().face().as_inner() {
                let i = g.fix().index();
                if !outside[i] {
                    outside[i] = true;
                    stack.push(g.fix());
                }
            }
        }
    }

    let mut triangles = Vec::new();
    for f in cdt.inner_faces() {
        if outside[f.fix().index()] {
            triangles.push(f.vertices().map(|v| vertex_of[v.fix().index()].0));
        }
    }
    pos.extend_from_slice(&frame);
    let closed = topo.with_triangles(3, &triangles).map_err(|e| {
        OverlayError::NonManifoldResult(Subdivision::Frame {
            mesh: name,
            source: e,
        })
    })?;
    debug_assert!(topo
        .edges()
        .all(|e| closed.origin(e.halfedge()) == topo.origin(e.halfedge())
            && closed.target(e.halfedge()) == topo.target(e.halfedge())));
    check_triangles::<Plane>(&closed, &pos, name, topo.face_count())?;
    Ok((closed, pos))
}
