//! Property tests of the overlay engine on degenerate pairs (issue 3, item 6).
//!
//! Strategies build pairs of embeddings, in the plane and on the sphere, from the seeded
//! generators of `shapespace::gen` and from hand-made fans: independent random pairs,
//! pairs sharing vertices or edges bit-exactly, pairs snapped to coarse power-of-two grids
//! (many collinear and coincident points), a mesh and its exact refinement, identical
//! meshes, a mesh and an exact symmetry of it (plane: a quarter turn about the square's
//! centre; sphere: signed coordinate permutations), and fans of many edges through one
//! shared point. [`check`] then asserts every invariant of the overlay that can be stated
//! without a second implementation:
//!
//! - the half-edge structure is consistent (`Topology::validate`), counts match `stats`;
//! - Euler: V − E + (face cycles) = 2·(components), counted here independently of the
//!   engine; sphere: V − E + F = 2; plane: `stats.faces` = cycles − components + 1;
//! - every input vertex appears exactly once, crossings are counted right, and
//!   provenance evaluated with the input's own domain positions gives the vertex's
//!   position within 1e-9; input vertices located in the other input are checked exactly;
//! - every face inside both inputs is strictly convex and positively oriented, and every
//!   covered face has positive area;
//! - no zero-length edge;
//! - every input edge is a path of output edges from its origin to its target whose
//!   lengths sum to its length;
//! - per input face, the areas of the output faces labelled with it sum to its area; the
//!   common mesh's area is that of the faces inside both inputs (sphere: 4π);
//! - overlay(A, B) and overlay(B, A) have the same counts.

mod common;

use std::f64::consts::PI;

use proptest::prelude::*;
use shapespace::gen::{self, GenOptions, Relation};
use shapespace::kernel::plane::orient2d;
use shapespace::kernel::sphere::{orient, same_direction};
use shapespace::kernel::{vec, Point3, Sign};
use shapespace::mesh::{FaceId, Mesh, VertexData, VertexId};
use shapespace::overlay::{overlay_plane, overlay_sphere, Location, Overlay, OverlayError};

// ---------------------------------------------------------------------------------------
// Domains
// ---------------------------------------------------------------------------------------

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Dom {
    Plane,
    Sphere,
}

fn run(dom: Dom, a: &Mesh, b: &Mesh) -> Option<Overlay> {
    let r = match dom {
        Dom::Plane => overlay_plane(a, b),
        Dom::Sphere => overlay_sphere(a, b),
    };
    match r {
        Ok(o) => Some(o),
        Err(e) => panic!("overlay of two valid embeddings failed: {e}"),
    }
}

fn xy(p: Point3) -> [f64; 2] {
    [p[0], p[1]]
}

/// The input's positions as the overlay's domain sees them: the plane as is, the sphere
/// as unit directions (the parameters and barycentric coordinates of the engine are
/// central, relative to unit corners).
fn domain_positions(dom: Dom, m: &Mesh) -> VertexData<Point3> {
    match dom {
        Dom::Plane => m.positions.clone(),
        Dom::Sphere => m.positions.map(|&p| vec::normalize(p)),
    }
}

/// Exact orientation of three input points (plane: orient2d on x, y; sphere: det).
fn orient_exact(dom: Dom, p: Point3, q: Point3, r: Point3) -> Sign {
    match dom {
        Dom::Plane => orient2d(xy(p), xy(q), xy(r)),
        Dom::Sphere => orient(p, q, r),
    }
}

/// Floating-point orientation of three constructed points, scaled to be dimensionless
/// (divided by the two side lengths): the sine of the turning angle, up to sign.
fn orient_float(dom: Dom, p: Point3, q: Point3, r: Point3) -> f64 {
    match dom {
        Dom::Plane => {
            let (u, v) = (vec::sub(q, p), vec::sub(r, q));
            let c = u[0] * v[1] - u[1] * v[0];
            c / (vec::norm(u) * vec::norm(v))
        }
        Dom::Sphere => {
            let d = vec::dot(p, vec::cross(q, r));
            d / (vec::norm(vec::sub(q, p)) * vec::norm(vec::sub(r, q)))
        }
    }
}

fn length(dom: Dom, p: Point3, q: Point3) -> f64 {
    match dom {
        Dom::Plane => vec::norm(vec::sub(q, p)),
        Dom::Sphere => {
            let (u, v) = (vec::normalize(p), vec::normalize(q));
            vec::norm(vec::cross(u, v)).atan2(vec::dot(u, v))
        }
    }
}

/// Area of a polygon given by its corners (plane: shoelace; sphere: fan of spherical
/// triangles by Van Oosterom–Strackee, valid for the convex faces the overlay makes).
fn polygon_area(dom: Dom, corners: &[Point3]) -> f64 {
    match dom {
        Dom::Plane => {
            let mut s = 0.0;
            for i in 0..corners.len() {
                let (p, q) = (corners[i], corners[(i + 1) % corners.len()]);
                s += p[0] * q[1] - p[1] * q[0];
            }
            0.5 * s
        }
        Dom::Sphere => {
            let u: Vec<Point3> = corners.iter().map(|&p| vec::normalize(p)).collect();
            let mut s = 0.0;
            for i in 1..u.len().saturating_sub(1) {
                let (a, b, c) = (u[0], u[i], u[i + 1]);
                let det = vec::dot(a, vec::cross(b, c));
                let den = 1.0 + vec::dot(a, b) + vec::dot(b, c) + vec::dot(c, a);
                s += 2.0 * det.atan2(den);
            }
            s
        }
    }
}

// ---------------------------------------------------------------------------------------
// The invariants
// ---------------------------------------------------------------------------------------

/// The input point an overlay vertex is, if it is one (for exact decisions).
fn exact_point(a: &Mesh, b: &Mesh, o: &Overlay, v: VertexId) -> Option<Point3> {
    let p = o.provenance[v];
    match (p.a, p.b) {
        (Location::Vertex(x), _) => Some(a.positions[x]),
        (_, Location::Vertex(y)) => Some(b.positions[y]),
        _ => None,
    }
}

/// Number of `next` cycles.
fn cycles(o: &Overlay) -> usize {
    let t = &o.topology;
    let mut seen = vec![false; t.halfedge_count()];
    let mut count = 0;
    for h0 in t.halfedges() {
        if seen[h0.index()] {
            continue;
        }
        count += 1;
        let mut h = h0;
        while !seen[h.index()] {
            seen[h.index()] = true;
            h = t.next(h);
        }
        assert_eq!(h, h0, "a next cycle does not close at its start");
    }
    count
}

/// Vertex counts and the Euler relation, counted independently of `stats`.
fn check_counts(dom: Dom, a: &Mesh, b: &Mesh, o: &Overlay) {
    let t = &o.topology;
    if let Err(e) = t.validate() {
        panic!("overlay topology invalid: {e}");
    }
    for h in t.halfedges() {
        assert_eq!(t.prev(t.next(h)), h, "prev is not the inverse of next at {h}");
        assert_eq!(
            t.target(h),
            t.origin(t.next(h)),
            "next does not start where {h} ends"
        );
        assert_eq!(t.origin(h.twin()), t.target(h), "twin origin at {h}");
    }
    assert_eq!(o.stats.vertices, t.vertex_count());
    assert_eq!(o.stats.edges, t.edge_count());
    let (v, e) = (t.vertex_count() as i64, t.edge_count() as i64);
    let (cyc, comp) = (cycles(o) as i64, o.topology.component_count() as i64);
    assert_eq!(v - e + cyc, 2 * comp, "V − E + cycles = 2 C per component");
    assert_eq!(cyc as usize, t.face_count(), "every cycle is a face: no boundary");
    assert!(t.halfedges().all(|h| !t.is_boundary_halfedge(h)));
    // Two cycles share a face exactly when the graph has two components (inputs that do
    // not touch); the engine's connectivity test agrees with the independent count.
    assert_eq!(o.hole.is_some(), comp == 2);
    match dom {
        Dom::Sphere => {
            assert_eq!(comp, 1);
            assert_eq!(o.stats.faces, t.face_count());
            assert_eq!(o.unbounded, FaceId::NONE);
            assert_eq!(v - e + o.stats.faces as i64, 2, "Euler on the sphere");
        }
        Dom::Plane => {
            assert_eq!(
                o.stats.faces as i64,
                cyc - comp + 1,
                "faces incl. the unbounded one"
            );
            assert_eq!(v - e + o.stats.faces as i64, 1 + comp, "Euler in the plane");
        }
    }
    // Every input vertex exactly once; vertices of both; crossings.
    let mut seen_a = vec![0u32; a.topology.vertex_count()];
    let mut seen_b = vec![0u32; b.topology.vertex_count()];
    let (mut both, mut cross) = (0usize, 0usize);
    for (_, p) in o.provenance.iter() {
        if let Location::Vertex(x) = p.a {
            seen_a[x.index()] += 1;
        }
        if let Location::Vertex(y) = p.b {
            seen_b[y.index()] += 1;
        }
        match (p.a, p.b) {
            (Location::Vertex(_), Location::Vertex(_)) => both += 1,
            (Location::Edge { .. }, Location::Edge { .. }) => cross += 1,
            (Location::Vertex(_), _) | (_, Location::Vertex(_)) => {}
            other => panic!("a vertex that is neither an input vertex nor a crossing: {other:?}"),
        }
        if dom == Dom::Sphere {
            assert!(!matches!(p.a, Location::Outside) && !matches!(p.b, Location::Outside));
        }
    }
    assert!(seen_a.iter().all(|&c| c == 1), "every vertex of A exactly once");
    assert!(seen_b.iter().all(|&c| c == 1), "every vertex of B exactly once");
    assert_eq!(cross, o.stats.crossings, "crossing count");
    assert_eq!(
        t.vertex_count(),
        seen_a.len() + seen_b.len() - both + cross,
        "V = |A| + |B| − shared + crossings"
    );
}

/// Provenance evaluated with each input's domain positions gives the vertex's position;
/// input vertices are located exactly (on the vertex, edge or face the provenance names).
fn check_provenance(dom: Dom, a: &Mesh, b: &Mesh, o: &Overlay) {
    for (which, m, get) in [
        (
            'A',
            a,
            (|p: &shapespace::overlay::Provenance| p.a) as fn(&_) -> Location,
        ),
        ('B', b, |p: &shapespace::overlay::Provenance| p.b),
    ] {
        let geo = domain_positions(dom, m);
        let topo = &m.topology;
        for (v, prov) in o.provenance.iter() {
            let loc = get(prov);
            let Some(q) = loc.eval(topo, &geo) else { continue };
            let q = if dom == Dom::Sphere { vec::normalize(q) } else { q };
            let d = vec::norm(vec::sub(q, o.positions[v]));
            assert!(
                d <= 1e-9,
                "mesh {which}: provenance {loc:?} of {v} evaluates {d:e} away from its position"
            );
            // Exact look at input vertices located in this mesh.
            let Some(x) = exact_point(a, b, o, v) else {
                continue;
            };
            match loc {
                Location::Vertex(w) => {
                    let y = m.positions[w];
                    match dom {
                        Dom::Plane => assert_eq!(xy(x), xy(y), "{v}: coincident vertices differ"),
                        Dom::Sphere => assert!(same_direction(x, y), "{v}: merged vertices differ"),
                    }
                }
                Location::Edge { halfedge, t } => {
                    let (p0, p1) = (
                        m.positions[topo.origin(halfedge)],
                        m.positions[topo.target(halfedge)],
                    );
                    assert_eq!(
                        orient_exact(dom, p0, p1, x),
                        Sign::Zero,
                        "{v} is not on {halfedge}"
                    );
                    assert!(t > 0.0 && t < 1.0, "{v}: parameter {t} not inside its edge");
                }
                Location::Face { face, .. } => {
                    let [p, q, r] = topo.triangle(face).map(|c| m.positions[c]);
                    for (s, e) in [(p, q), (q, r), (r, p)] {
                        assert_eq!(
                            orient_exact(dom, s, e, x),
                            Sign::Positive,
                            "{v} not inside {face}"
                        );
                    }
                }
                Location::Outside => {}
            }
        }
    }
    // The vertex's own position: input vertices keep their coordinates exactly (plane)
    // or their direction (sphere).
    for v in o.topology.vertices() {
        if let Some(x) = exact_point(a, b, o, v) {
            match dom {
                Dom::Plane => assert_eq!(o.positions[v], x, "{v} moved"),
                Dom::Sphere => {
                    let d = vec::norm(vec::sub(o.positions[v], vec::normalize(x)));
                    assert!(d <= 1e-15, "{v} moved by {d:e}");
                }
            }
        }
    }
}

/// Convex, positive faces; positive areas; no zero-length edge.
fn check_faces(dom: Dom, a: &Mesh, b: &Mesh, o: &Overlay) {
    let t = &o.topology;
    if dom == Dom::Plane {
        // The unbounded face and the outer cycle of an input inside a face of the other
        // run clockwise around everything they enclose, and are covered by neither input
        // (a hole inside a face of A is labelled with that face).
        let area = |f: FaceId| {
            polygon_area(
                dom,
                &t.face_vertices(f).map(|v| o.positions[v]).collect::<Vec<_>>(),
            )
        };
        assert!(o.unbounded.is_some());
        assert!(area(o.unbounded) < 0.0, "unbounded face runs counterclockwise");
        assert!(o.face_a[o.unbounded].is_none() && o.face_b[o.unbounded].is_none());
        if let Some((hole, face)) = o.hole {
            assert_ne!(hole, face);
            assert!(area(hole) < 0.0, "hole cycle runs counterclockwise");
            assert_eq!((o.face_a[hole], o.face_b[hole]), (o.face_a[face], o.face_b[face]));
        }
        assert_eq!(o.bounded_faces().count() + 1, o.stats.faces);
    }
    for f in o.bounded_faces() {
        let vs: Vec<VertexId> = t.face_vertices(f).collect();
        let corners: Vec<Point3> = vs.iter().map(|&v| o.positions[v]).collect();
        assert!(vs.len() >= 3, "face {f} has {} corners", vs.len());
        let area = polygon_area(dom, &corners);
        assert!(area > 0.0, "face {f} has area {area:e}");
        let in_both = o.face_a[f].is_some() && o.face_b[f].is_some();
        if dom == Dom::Sphere {
            assert!(in_both, "sphere face {f} outside an input");
        }
        if !in_both {
            // A face inside one input only (plane) may be non-convex: A's face minus B's
            // domain. Its positive area is checked above.
            continue;
        }
        let k = vs.len();
        let mut turning = 0.0;
        for i in 0..k {
            let (p, q, r) = (vs[i], vs[(i + 1) % k], vs[(i + 2) % k]);
            match (
                exact_point(a, b, o, p),
                exact_point(a, b, o, q),
                exact_point(a, b, o, r),
            ) {
                // All three corners are input points: decide exactly.
                (Some(x), Some(y), Some(z)) => {
                    assert_eq!(
                        orient_exact(dom, x, y, z),
                        Sign::Positive,
                        "face {f}: corner at {q} is not strictly convex (exact)"
                    );
                }
                // A corner is a constructed crossing: its coordinates are rounded, so only a
                // floating-point orientation is available; allow a tolerance for rounding of
                // the sine of the turning angle.
                _ => {
                    let s = orient_float(dom, o.positions[p], o.positions[q], o.positions[r]);
                    assert!(s > -1e-9, "face {f}: corner at {q} turns right (sin = {s:e})");
                }
            }
            if dom == Dom::Plane {
                let (x, y, z) = (o.positions[p], o.positions[q], o.positions[r]);
                let (u, w) = (vec::sub(y, x), vec::sub(z, y));
                turning += (u[0] * w[1] - u[1] * w[0]).atan2(u[0] * w[0] + u[1] * w[1]);
            }
        }
        if dom == Dom::Plane {
            assert!(
                (turning - 2.0 * PI).abs() < 1e-6,
                "face {f} winds {turning} (not once)"
            );
        }
    }
    for e in t.edges() {
        let h = e.halfedge();
        let (u, v) = (t.origin(h), t.target(h));
        assert_ne!(u, v, "loop edge {e}");
        match (exact_point(a, b, o, u), exact_point(a, b, o, v)) {
            (Some(x), Some(y)) => match dom {
                Dom::Plane => assert_ne!(xy(x), xy(y), "zero-length edge {e}"),
                Dom::Sphere => assert!(!same_direction(x, y), "zero-length edge {e}"),
            },
            _ => assert_ne!(o.positions[u], o.positions[v], "zero-length edge {e}"),
        }
    }
}

/// Every input edge is a path of output edges from its origin to its target, and their
/// lengths add up to its length.
fn check_edges_are_unions(dom: Dom, a: &Mesh, b: &Mesh, o: &Overlay) {
    let t = &o.topology;
    for which in ['A', 'B'] {
        let m = if which == 'A' { a } else { b };
        let mt = &m.topology;
        let loc = |v: VertexId| {
            let p = o.provenance[v];
            if which == 'A' {
                p.a
            } else {
                p.b
            }
        };
        // Overlay vertex of each input vertex, and overlay vertices inside each edge.
        let mut of_vertex = vec![VertexId::NONE; mt.vertex_count()];
        let mut inside: Vec<Vec<VertexId>> = vec![Vec::new(); mt.edge_count()];
        for v in t.vertices() {
            match loc(v) {
                Location::Vertex(x) => of_vertex[x.index()] = v,
                Location::Edge { halfedge, .. } => inside[halfedge.edge().index()].push(v),
                _ => {}
            }
        }
        let mut mark = vec![u32::MAX; t.vertex_count()];
        for e in mt.edges() {
            let h = e.halfedge();
            let (s, g) = (of_vertex[mt.origin(h).index()], of_vertex[mt.target(h).index()]);
            let stamp = e.0;
            mark[s.index()] = stamp;
            mark[g.index()] = stamp;
            for &v in &inside[e.index()] {
                mark[v.index()] = stamp;
            }
            // Walk from s along output edges to vertices on this input edge.
            let (mut prev, mut cur) = (VertexId::NONE, s);
            let (mut steps, mut total) = (0usize, 0.0);
            while cur != g {
                let on: Vec<VertexId> = t
                    .outgoing(cur)
                    .map(|x| t.target(x))
                    .filter(|&w| mark[w.index()] == stamp && w != prev)
                    .collect();
                assert_eq!(
                    on.len(),
                    1,
                    "input edge {which}{e}: the output edges on it branch or stop at {cur}"
                );
                total += length(dom, o.positions[cur], o.positions[on[0]]);
                (prev, cur) = (cur, on[0]);
                steps += 1;
                assert!(
                    steps <= inside[e.index()].len() + 1,
                    "input edge {which}{e}: cycle"
                );
            }
            assert_eq!(
                steps,
                inside[e.index()].len() + 1,
                "input edge {which}{e}: the path misses overlay vertices located on it"
            );
            let want = length(dom, m.positions[mt.origin(h)], m.positions[mt.target(h)]);
            assert!(
                (total - want).abs() <= 1e-9 * want.max(1e-300) + 1e-15,
                "input edge {which}{e}: pieces sum to {total}, edge is {want}"
            );
        }
    }
}

/// Output face areas per input face sum to that face's area; common mesh area.
fn check_areas(dom: Dom, a: &Mesh, b: &Mesh, o: &Overlay) {
    let t = &o.topology;
    let mut both = 0.0;
    let mut sums_a = vec![0.0; a.topology.face_count()];
    let mut sums_b = vec![0.0; b.topology.face_count()];
    for f in t.faces() {
        let corners: Vec<Point3> = t.face_vertices(f).map(|v| o.positions[v]).collect();
        let area = polygon_area(dom, &corners);
        if o.face_a[f].is_some() {
            sums_a[o.face_a[f].index()] += area;
        }
        if o.face_b[f].is_some() {
            sums_b[o.face_b[f].index()] += area;
        }
        if o.face_a[f].is_some() && o.face_b[f].is_some() {
            both += area;
        }
    }
    for (which, m, sums) in [('A', a, &sums_a), ('B', b, &sums_b)] {
        for f in m.topology.faces() {
            let corners = m.topology.triangle(f).map(|v| m.positions[v]);
            let want = polygon_area(dom, &corners);
            let got = sums[f.index()];
            assert!(
                (got - want).abs() <= 1e-9 * want + 1e-15,
                "face {which}{f}: overlay faces inside it have area {got}, it has {want}"
            );
        }
    }
    if !t.faces().any(|f| o.face_a[f].is_some() && o.face_b[f].is_some()) {
        // Planar inputs with no area in common.
        assert!(dom == Dom::Plane && both == 0.0);
        assert_eq!(o.common_mesh().err(), Some(OverlayError::NothingInCommon));
        return;
    }
    let c = match o.common_mesh() {
        Ok(c) => c,
        Err(e) => panic!("common mesh: {e}"),
    };
    if let Err(e) = c.topology.validate() {
        panic!("common mesh topology invalid: {e}");
    }
    let mut area = 0.0;
    for f in c.topology.faces() {
        let corners = c.topology.triangle(f).map(|v| c.domain_positions[v]);
        let x = polygon_area(dom, &corners);
        assert!(x > 0.0, "common triangle {f} has area {x:e}");
        area += x;
    }
    assert!(
        (area - both).abs() <= 1e-9 * both.max(1.0),
        "common area {area} vs {both}"
    );
    if dom == Dom::Sphere {
        assert!((area - 4.0 * PI).abs() <= 1e-9, "sphere common mesh area {area}");
        let chi = c.topology.vertex_count() as i64 - c.topology.edge_count() as i64
            + c.topology.face_count() as i64;
        assert_eq!(chi, 2, "common mesh on the sphere is not a sphere");
    }
    // Geometries carried from both inputs are finite wherever both cover.
    let ga = c.geometry_a(&a.topology, &a.positions);
    let gb = c.geometry_b(&b.topology, &b.positions);
    assert!(ga
        .values()
        .iter()
        .chain(gb.values())
        .all(|p| p.iter().all(|x| x.is_finite())));
}

/// All invariants of one overlay, and the symmetry of counts under swapping the inputs.
fn check(dom: Dom, a: &Mesh, b: &Mesh) -> Option<Overlay> {
    let o = run(dom, a, b)?;
    check_counts(dom, a, b, &o);
    check_provenance(dom, a, b, &o);
    check_faces(dom, a, b, &o);
    check_edges_are_unions(dom, a, b, &o);
    check_areas(dom, a, b, &o);
    let r = run(dom, b, a).expect("overlay(B, A) failed where overlay(A, B) succeeded");
    let counts = |o: &Overlay| (o.stats.vertices, o.stats.edges, o.stats.faces, o.stats.crossings);
    assert_eq!(
        counts(&o),
        counts(&r),
        "overlay(A, B) and overlay(B, A) differ in counts"
    );
    Some(o)
}

/// Counts of a triangulation as an overlay reports them (plane: + the unbounded face).
fn mesh_counts(dom: Dom, m: &Mesh) -> (usize, usize, usize) {
    let t = &m.topology;
    let extra = usize::from(dom == Dom::Plane);
    (t.vertex_count(), t.edge_count(), t.face_count() + extra)
}

fn overlay_counts(o: &Overlay) -> (usize, usize, usize) {
    (o.stats.vertices, o.stats.edges, o.stats.faces)
}

// ---------------------------------------------------------------------------------------
// Degenerate pairs
// ---------------------------------------------------------------------------------------

/// The unit square as two triangles: shared by plane pairs that must cover the same square.
fn unit_square() -> Mesh {
    let p = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
    Mesh::from_triangles(p, &[[0, 1, 2], [0, 2, 3]]).expect("square")
}

/// A random triangulation of exactly the unit square (its corners included bit-exactly).
fn square_mesh(n: usize, seed: u64, snap: Option<u32>) -> Option<Mesh> {
    let sq = unit_square();
    let opts = GenOptions {
        snap,
        relation: Relation::ShareVertices {
            other: &sq,
            fraction: 1.0,
        },
    };
    gen::plane(n, seed, &opts).ok()
}

/// `1 − y` for `y` with an exact result only.
fn exact_complement(y: f64) -> Option<f64> {
    let s = 1.0 - y;
    // TwoSum error term of 1 + (−y).
    let bb = s - 1.0;
    let err = (1.0 - (s - bb)) + (-y - bb);
    (err == 0.0).then_some(s)
}

/// The quarter turn (x, y) → (1 − y, x) about (½, ½), if every coordinate maps exactly
/// (it does on grids and for the generator's multiples of 2⁻⁵³).
fn quarter_turn(m: &Mesh, turns: u32) -> Option<Mesh> {
    let mut pos = m.positions.values().to_vec();
    for _ in 0..turns % 4 {
        for p in pos.iter_mut() {
            *p = [exact_complement(p[1])?, p[0], 0.0];
        }
    }
    Mesh::new(m.topology.clone(), VertexData::from_vec(pos)).ok()
}

/// Mirror in the diagonal x = y (orientation reversed, so every triangle is reversed).
fn mirror_diagonal(m: &Mesh) -> Mesh {
    let pos: Vec<Point3> = m.positions.values().iter().map(|p| [p[1], p[0], 0.0]).collect();
    let tris: Vec<[u32; 3]> = m
        .topology
        .triangles()
        .into_iter()
        .map(|[a, b, c]| [a, c, b])
        .collect();
    Mesh::from_triangles(pos, &tris).expect("mirror")
}

/// The 24 rotations of the cube: signed permutation matrices with determinant +1.
fn cube_rotations() -> Vec<[[f64; 3]; 3]> {
    let perms = [[0, 1, 2], [1, 2, 0], [2, 0, 1], [0, 2, 1], [2, 1, 0], [1, 0, 2]];
    let mut out = Vec::new();
    for (pi, p) in perms.iter().enumerate() {
        let parity = if pi < 3 { 1.0 } else { -1.0 };
        for signs in 0..8u32 {
            let s: [f64; 3] = [0, 1, 2].map(|i| if signs >> i & 1 == 1 { -1.0 } else { 1.0 });
            if parity * s[0] * s[1] * s[2] < 0.0 {
                continue;
            }
            let mut r = [[0.0; 3]; 3];
            for i in 0..3 {
                r[i][p[i]] = s[i];
            }
            out.push(r);
        }
    }
    out
}

/// `m` under an exact rotation of the cube (coordinates are permuted and negated only).
fn rotate_exact(m: &Mesh, r: &[[f64; 3]; 3]) -> Mesh {
    let pos = m
        .positions
        .map(|&p| [0, 1, 2].map(|i| r[i][0] * p[0] + r[i][1] * p[1] + r[i][2] * p[2]));
    Mesh::new(m.topology.clone(), pos).expect("rotation keeps the topology")
}

/// The points (dx, dy) of the square ring max(|dx|, |dy|) = r, counterclockwise from
/// (r, 0); corners always kept so every fan triangle turns less than π.
fn square_ring(r: i32, mask: u64) -> Vec<(i32, i32)> {
    let mut pts = Vec::new();
    // Walk the ring counterclockwise starting at (r, 0).
    let mut p: (i32, i32) = (r, 0);
    let steps = 8 * r;
    for i in 0..steps {
        let corner = p.0.abs() == r && p.1.abs() == r;
        if corner || mask >> (i % 64) & 1 == 1 {
            pts.push(p);
        }
        p = match p {
            (x, y) if x == r && y < r => (x, y + 1),
            (x, y) if y == r && x > -r => (x - 1, y),
            (x, y) if x == -r && y > -r => (x, y - 1),
            (x, y) => (x + 1, y),
        };
    }
    pts
}

/// A fan of triangles around the grid point (½, ½): ring points at grid distance `r` (in
/// units of 1/16) on a square ring. Two such fans share the centre and have many edges
/// through it, some collinear (rings of different radius) or identical (same ring point).
fn plane_fan(r: i32, mask: u64) -> Mesh {
    let ring = square_ring(r, mask);
    let mut pos = vec![[0.5, 0.5, 0.0]];
    pos.extend(
        ring.iter()
            .map(|&(x, y)| [0.5 + f64::from(x) / 16.0, 0.5 + f64::from(y) / 16.0, 0.0]),
    );
    let k = ring.len() as u32;
    let tris: Vec<[u32; 3]> = (0..k).map(|i| [0, 1 + i, 1 + (i + 1) % k]).collect();
    Mesh::from_triangles(pos, &tris).expect("fan")
}

/// A bipyramid on the sphere: poles (0, 0, ±1) and a ring of integer directions
/// (x, y, z) on a square ring of radius `r` at height `z`. Every ring spoke is a
/// meridian: two bipyramids share both poles, with many edges through each, and spokes
/// overlap where ring points have the same longitude.
fn sphere_fan(r: i32, z: i32, mask: u64) -> Mesh {
    let ring = square_ring(r, mask);
    let mut pos = vec![[0.0, 0.0, 1.0], [0.0, 0.0, -1.0]];
    pos.extend(
        ring.iter()
            .map(|&(x, y)| [f64::from(x), f64::from(y), f64::from(z)]),
    );
    let k = ring.len() as u32;
    let mut tris = Vec::new();
    for i in 0..k {
        let (u, w) = (2 + i, 2 + (i + 1) % k);
        tris.push([0, u, w]);
        tris.push([1, w, u]);
    }
    Mesh::from_triangles(pos, &tris).expect("bipyramid")
}

fn config() -> ProptestConfig {
    ProptestConfig {
        cases: 48,
        max_shrink_iters: 256,
        ..ProptestConfig::default()
    }
}

/// Grid sizes that keep snapped coordinates exact (powers of two).
fn grid() -> impl Strategy<Value = u32> {
    prop_oneof![Just(2u32), Just(4), Just(8), Just(16), Just(64)]
}

// ---------------------------------------------------------------------------------------
// Plane properties
// ---------------------------------------------------------------------------------------

proptest! {
    #![proptest_config(config())]

    #[test]
    fn plane_random_pairs(n1 in 3usize..60, n2 in 3usize..60, s1 in any::<u64>(), s2 in any::<u64>()) {
        let a = gen::random_plane(n1, s1).expect("gen");
        let b = gen::random_plane(n2, s2).expect("gen");
        check(Dom::Plane, &a, &b);
    }

    #[test]
    fn plane_same_square(n1 in 0usize..50, n2 in 0usize..50, s1 in any::<u64>(), s2 in any::<u64>(),
                         snap in prop::option::of(grid())) {
        let (Some(a), Some(b)) = (square_mesh(n1, s1, snap), square_mesh(n2, s2, snap)) else {
            return Ok(());
        };
        let o = check(Dom::Plane, &a, &b).expect("these inputs cannot pinch: the overlay must succeed");
        // Both cover the unit square: the common mesh has its area, and nothing is outside.
        let c = o.common_mesh().expect("common");
        let area: f64 = c.topology.faces()
            .map(|f| polygon_area(Dom::Plane, &c.topology.triangle(f).map(|v| c.domain_positions[v])))
            .sum();
        prop_assert!((area - 1.0).abs() < 1e-12, "common area {}", area);
        prop_assert!(o.bounded_faces().all(|f| o.face_a[f].is_some() && o.face_b[f].is_some()));
    }

    #[test]
    fn plane_shared_vertices(n1 in 3usize..50, n2 in 0usize..50, s1 in any::<u64>(), s2 in any::<u64>(),
                             fraction in 0.0f64..=1.0) {
        let a = gen::random_plane(n1, s1).expect("gen");
        let opts = GenOptions { snap: None, relation: Relation::ShareVertices { other: &a, fraction } };
        let Ok(b) = gen::plane(n2, s2, &opts) else { return Ok(()) };
        check(Dom::Plane, &a, &b);
    }

    #[test]
    fn plane_shared_edges(n1 in 3usize..50, n2 in 0usize..50, s1 in any::<u64>(), s2 in any::<u64>(),
                          fraction in 0.0f64..=1.0, snap in prop::option::of(grid())) {
        let Ok(a) = gen::plane(n1, s1, &GenOptions { snap, relation: Relation::None }) else { return Ok(()) };
        let opts = GenOptions { snap, relation: Relation::ShareEdges { other: &a, fraction } };
        let Ok(b) = gen::plane(n2, s2, &opts) else { return Ok(()) };
        check(Dom::Plane, &a, &b);
    }

    #[test]
    fn plane_snapped_pairs(n1 in 3usize..80, n2 in 3usize..80, s1 in any::<u64>(), s2 in any::<u64>(),
                           k1 in grid(), k2 in grid()) {
        let Ok(a) = gen::plane(n1, s1, &GenOptions { snap: Some(k1), relation: Relation::None }) else {
            return Ok(());
        };
        let Ok(b) = gen::plane(n2, s2, &GenOptions { snap: Some(k2), relation: Relation::None }) else {
            return Ok(());
        };
        check(Dom::Plane, &a, &b);
    }

    #[test]
    fn plane_refinement(n in 3usize..40, seed in any::<u64>(), k in grid(), swap in any::<bool>()) {
        let Ok(a) = gen::plane(n, seed, &GenOptions { snap: Some(k), relation: Relation::None }) else {
            return Ok(());
        };
        let r = gen::refine_plane(&a).expect("snapped meshes refine exactly");
        let (x, y) = if swap { (&r, &a) } else { (&a, &r) };
        let o = check(Dom::Plane, x, y).expect("these inputs cannot pinch: the overlay must succeed");
        prop_assert_eq!(overlay_counts(&o), mesh_counts(Dom::Plane, &r));
        prop_assert_eq!(o.stats.crossings, 0);
    }

    #[test]
    fn plane_identical(n in 3usize..60, seed in any::<u64>(), snap in prop::option::of(grid())) {
        let Ok(a) = gen::plane(n, seed, &GenOptions { snap, relation: Relation::None }) else {
            return Ok(());
        };
        let o = check(Dom::Plane, &a, &a).expect("these inputs cannot pinch: the overlay must succeed");
        prop_assert_eq!(overlay_counts(&o), mesh_counts(Dom::Plane, &a));
        for (_, p) in o.provenance.iter() {
            prop_assert!(matches!((p.a, p.b), (Location::Vertex(x), Location::Vertex(y)) if x == y));
        }
    }

    #[test]
    fn plane_exact_symmetries(n in 3usize..50, seed in any::<u64>(), snap in prop::option::of(grid()),
                              turns in 0u32..4, mirror in any::<bool>(), square in any::<bool>()) {
        let a = if square { square_mesh(n, seed, snap) } else {
            gen::plane(n, seed, &GenOptions { snap, relation: Relation::None }).ok()
        };
        let Some(a) = a else { return Ok(()) };
        let Some(b) = quarter_turn(&a, turns) else { return Ok(()) };
        let b = if mirror { mirror_diagonal(&b) } else { b };
        let Some(o) = check(Dom::Plane, &a, &b) else { return Ok(()) };
        if turns == 0 && !mirror {
            prop_assert_eq!(overlay_counts(&o), mesh_counts(Dom::Plane, &a));
        }
    }

    #[test]
    fn plane_fans(ra in 1i32..8, rb in 1i32..8, ma in any::<u64>(), mb in any::<u64>()) {
        let a = plane_fan(ra, ma);
        let b = plane_fan(rb, mb);
        let o = check(Dom::Plane, &a, &b).expect("these inputs cannot pinch: the overlay must succeed");
        // The centre is one vertex of both, with every spoke of both leaving it.
        let centre = o.topology.vertices()
            .find(|&v| o.provenance[v].a == Location::Vertex(VertexId(0)))
            .expect("centre");
        prop_assert_eq!(o.provenance[centre].b, Location::Vertex(VertexId(0)));
        let spokes = |m: &Mesh| m.topology.degree(VertexId(0));
        prop_assert!(o.topology.degree(centre) >= spokes(&a).max(spokes(&b)));
    }

    /// Inputs that meet only along their boundaries, or not at all: B shifted by whole
    /// or half units (side by side, along a side, at a corner, overlapping a quarter),
    /// possibly snapped, or shrunk to lie inside one triangle of A.
    #[test]
    fn plane_apart_touching_or_nested(n1 in 3usize..40, n2 in 3usize..40, s1 in any::<u64>(), s2 in any::<u64>(),
                                      how in 0usize..5, snap in prop::option::of(grid())) {
        let Some(a) = square_mesh(n1, s1, snap) else { return Ok(()) };
        let Some(b) = square_mesh(n2, s2, snap) else { return Ok(()) };
        let b = if how < 4 {
            let (dx, dy) = [(2.0, 0.0), (1.0, 0.0), (1.0, 1.0), (0.5, 0.5)][how];
            common::moved(&b, |p| [p[0] + dx, p[1] + dy, 0.0])
        } else {
            common::shrunk_into_first_triangle(&a, &b)
        };
        let o = check(Dom::Plane, &a, &b).expect("overlay");
        let touching = how == 1 || how == 2 || how == 3;
        prop_assert_eq!(o.hole.is_some(), !touching);
        if how == 4 {
            // All of B is in common, inside A's first triangle.
            let c = o.common_mesh().expect("B is in common");
            prop_assert_eq!(c.topology.face_count(), b.topology.face_count());
            let inside = c.provenance.values().iter().all(|p| matches!(p.a, Location::Face { face, .. } if face == FaceId(0)));
            prop_assert!(inside, "a common vertex outside A's first triangle");
        }
    }
}

// ---------------------------------------------------------------------------------------
// Sphere properties
// ---------------------------------------------------------------------------------------

fn sphere_grid() -> impl Strategy<Value = u32> {
    prop_oneof![Just(1u32), Just(2), Just(4), Just(8)]
}

proptest! {
    #![proptest_config(config())]

    #[test]
    fn sphere_random_pairs(n1 in 4usize..60, n2 in 4usize..60, s1 in any::<u64>(), s2 in any::<u64>()) {
        let (Ok(a), Ok(b)) = (gen::random_sphere(n1, s1), gen::random_sphere(n2, s2)) else {
            return Ok(());
        };
        check(Dom::Sphere, &a, &b);
    }

    #[test]
    fn sphere_shared_vertices(n1 in 4usize..50, n2 in 0usize..50, s1 in any::<u64>(), s2 in any::<u64>(),
                              fraction in 0.0f64..=1.0) {
        let Ok(a) = gen::random_sphere(n1, s1) else { return Ok(()) };
        let opts = GenOptions { snap: None, relation: Relation::ShareVertices { other: &a, fraction } };
        let Ok(b) = gen::sphere(n2, s2, &opts) else { return Ok(()) };
        check(Dom::Sphere, &a, &b);
    }

    #[test]
    fn sphere_shared_edges(n1 in 4usize..50, n2 in 0usize..30, s1 in any::<u64>(), s2 in any::<u64>(),
                           fraction in 0.0f64..=1.0, snap in prop::option::of(sphere_grid())) {
        let Ok(a) = gen::sphere(n1, s1, &GenOptions { snap, relation: Relation::None }) else {
            return Ok(());
        };
        let opts = GenOptions { snap, relation: Relation::ShareEdges { other: &a, fraction } };
        let Ok(b) = gen::sphere(n2, s2, &opts) else { return Ok(()) };
        check(Dom::Sphere, &a, &b);
    }

    #[test]
    fn sphere_snapped_pairs(n1 in 4usize..80, n2 in 4usize..80, s1 in any::<u64>(), s2 in any::<u64>(),
                            k1 in sphere_grid(), k2 in sphere_grid()) {
        let Ok(a) = gen::sphere(n1, s1, &GenOptions { snap: Some(k1), relation: Relation::None }) else {
            return Ok(());
        };
        let Ok(b) = gen::sphere(n2, s2, &GenOptions { snap: Some(k2), relation: Relation::None }) else {
            return Ok(());
        };
        check(Dom::Sphere, &a, &b);
    }

    #[test]
    fn sphere_refinement(n in 4usize..40, seed in any::<u64>(), k in sphere_grid(), swap in any::<bool>()) {
        let Ok(a) = gen::sphere(n, seed, &GenOptions { snap: Some(k), relation: Relation::None }) else {
            return Ok(());
        };
        let Ok(r) = gen::refine_sphere(&a) else { return Ok(()) };
        let (x, y) = if swap { (&r, &a) } else { (&a, &r) };
        let o = check(Dom::Sphere, x, y).expect("these inputs cannot pinch: the overlay must succeed");
        prop_assert_eq!(overlay_counts(&o), mesh_counts(Dom::Sphere, &r));
        prop_assert_eq!(o.stats.crossings, 0);
    }

    #[test]
    fn sphere_identical(n in 4usize..60, seed in any::<u64>(), snap in prop::option::of(sphere_grid())) {
        let Ok(a) = gen::sphere(n, seed, &GenOptions { snap, relation: Relation::None }) else {
            return Ok(());
        };
        let o = check(Dom::Sphere, &a, &a).expect("these inputs cannot pinch: the overlay must succeed");
        prop_assert_eq!(overlay_counts(&o), mesh_counts(Dom::Sphere, &a));
        for (_, p) in o.provenance.iter() {
            prop_assert!(matches!((p.a, p.b), (Location::Vertex(x), Location::Vertex(y)) if x == y));
        }
    }

    #[test]
    fn sphere_cube_symmetries(n in 4usize..50, seed in any::<u64>(), snap in prop::option::of(sphere_grid()),
                              rot in 0usize..24) {
        let Ok(a) = gen::sphere(n, seed, &GenOptions { snap, relation: Relation::None }) else {
            return Ok(());
        };
        let b = rotate_exact(&a, &cube_rotations()[rot]);
        check(Dom::Sphere, &a, &b);
    }

    #[test]
    fn sphere_fans(ra in 1i32..6, rb in 1i32..6, za in -2i32..3, zb in -2i32..3,
                   ma in any::<u64>(), mb in any::<u64>()) {
        let a = sphere_fan(ra, za, ma);
        let b = sphere_fan(rb, zb, mb);
        let o = check(Dom::Sphere, &a, &b).expect("these inputs cannot pinch: the overlay must succeed");
        for pole in [VertexId(0), VertexId(1)] {
            let v = o.topology.vertices()
                .find(|&v| o.provenance[v].a == Location::Vertex(pole))
                .expect("pole");
            prop_assert_eq!(o.provenance[v].b, Location::Vertex(pole));
        }
    }
}

// ---------------------------------------------------------------------------------------
// Fixed cases the strategies reach only by chance
// ---------------------------------------------------------------------------------------

#[test]
fn cube_rotations_are_24_distinct_rotations() {
    let r = cube_rotations();
    assert_eq!(r.len(), 24);
    for m in &r {
        let det = vec::dot(m[0], vec::cross(m[1], m[2]));
        assert_eq!(det, 1.0);
    }
    for i in 0..24 {
        for j in 0..i {
            assert_ne!(r[i], r[j]);
        }
    }
}

#[test]
fn sphere_octahedron_against_all_its_symmetries_is_itself() {
    // The octahedron (axis directions) is invariant under every cube rotation: each
    // overlay must give the octahedron back, with every vertex a vertex of both.
    let a = common::octahedron();
    for r in cube_rotations() {
        let b = rotate_exact(&a, &r);
        let o = check(Dom::Sphere, &a, &b).expect("these inputs cannot pinch: the overlay must succeed");
        assert_eq!(overlay_counts(&o), mesh_counts(Dom::Sphere, &a));
    }
}

#[test]
fn plane_fan_against_itself_rotated_a_quarter_turn() {
    // A full ring is invariant under the quarter turn about the centre.
    let a = plane_fan(3, u64::MAX);
    let b = quarter_turn(&a, 1).expect("grid coordinates turn exactly");
    let o = check(Dom::Plane, &a, &b).expect("these inputs cannot pinch: the overlay must succeed");
    assert_eq!(o.stats.vertices, a.topology.vertex_count());
    assert_eq!(o.stats.crossings, 0);
}

#[test]
fn face_labels_name_faces_that_contain_the_face() {
    // Each overlay face's float centroid lies in (or, near an edge, within rounding of)
    // the faces it is labelled with: a direct look at the labels on a random pair.
    let a = gen::random_plane(40, 7).expect("gen");
    let b = gen::random_plane(40, 8).expect("gen");
    let o = run(Dom::Plane, &a, &b).expect("overlay");
    for f in o.topology.faces() {
        let vs: Vec<Point3> = o.topology.face_vertices(f).map(|v| o.positions[v]).collect();
        let c = vs.iter().fold([0.0; 3], |s, p| vec::add(s, *p));
        let c = vec::scale(c, 1.0 / vs.len() as f64);
        for (m, lab) in [(&a, o.face_a[f]), (&b, o.face_b[f])] {
            if lab == FaceId::NONE {
                continue;
            }
            let [p, q, r] = m.topology.triangle(lab).map(|v| m.positions[v]);
            for (s, e) in [(p, q), (q, r), (r, p)] {
                let u = vec::sub(e, s);
                let w = vec::sub(c, s);
                assert!(
                    u[0] * w[1] - u[1] * w[0] > -1e-12,
                    "face {f} centroid outside {lab}"
                );
            }
        }
    }
}
