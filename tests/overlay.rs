//! Overlay invariants on small hand-made and generated inputs.

mod common;

use shapespace::kernel::{vec, Point3};
use shapespace::mesh::{is_scattered, EdgeId, FaceId, HalfedgeId, Mesh, Renumbering, Topology, VertexId};
use shapespace::overlay::{overlay_plane, overlay_sphere, Location, Overlay};

fn square_pair() -> (Mesh, Mesh) {
    let p = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [0.0, 1.0, 0.0]];
    let a = Mesh::from_triangles(p.clone(), &[[0, 1, 2], [0, 2, 3]]).expect("valid");
    let b = Mesh::from_triangles(p, &[[0, 1, 3], [1, 2, 3]]).expect("valid");
    (a, b)
}

/// A subdivided octahedron (directions, not normalised after splitting: exact midpoints).
fn octa_sphere(levels: usize, rot: Option<[[f64; 3]; 3]>) -> Mesh {
    let mut pos: Vec<Point3> = common::AXES.to_vec();
    let mut tris: Vec<[u32; 3]> = common::OCTAHEDRON_FACES.to_vec();
    for _ in 0..levels {
        let mut mid = std::collections::HashMap::new();
        let mut out = Vec::new();
        let mut m = |a: u32, b: u32, pos: &mut Vec<Point3>| -> u32 {
            *mid.entry((a.min(b), a.max(b))).or_insert_with(|| {
                let p = vec::normalize(vec::add(pos[a as usize], pos[b as usize]));
                pos.push(p);
                (pos.len() - 1) as u32
            })
        };
        for [a, b, c] in tris {
            let ab = m(a, b, &mut pos);
            let bc = m(b, c, &mut pos);
            let ca = m(c, a, &mut pos);
            out.extend([[a, ab, ca], [ab, b, bc], [ca, bc, c], [ab, bc, ca]]);
        }
        tris = out;
    }
    if let Some(r) = rot {
        for p in &mut pos {
            *p = [vec::dot(r[0], *p), vec::dot(r[1], *p), vec::dot(r[2], *p)];
        }
    }
    Mesh::from_triangles(pos, &tris).expect("valid sphere")
}

fn rotation(ax: f64, ay: f64) -> [[f64; 3]; 3] {
    let (cx, sx, cy, sy) = (ax.cos(), ax.sin(), ay.cos(), ay.sin());
    // R = Ry * Rx
    [[cy, sy * sx, sy * cx], [0.0, cx, -sx], [-sy, cy * sx, cy * cx]]
}

fn check_invariants(o: &Overlay, sphere: bool) {
    let t = &o.topology;
    // Every half-edge's next/prev are inverse, and the face loop closes.
    for h in t.halfedges() {
        assert_eq!(t.prev(t.next(h)), h);
        assert_eq!(t.target(h), t.origin(t.next(h)));
    }
    let (v, e, f) = (
        o.stats.vertices as i64,
        o.stats.edges as i64,
        o.stats.faces as i64,
    );
    if sphere {
        assert_eq!(v - e + f, 2, "Euler characteristic on the sphere");
    }
    // No zero-length edge.
    for ed in t.edges() {
        let h = ed.halfedge();
        assert_ne!(
            o.positions[t.origin(h)],
            o.positions[t.target(h)],
            "zero-length edge {ed:?}"
        );
    }
}

#[test]
fn square_diagonals_cross_once() {
    let (a, b) = square_pair();
    let o = overlay_plane(&a, &b).expect("overlay");
    assert_eq!(
        (o.stats.vertices, o.stats.edges, o.stats.faces, o.stats.crossings),
        (5, 8, 5, 1)
    );
    check_invariants(&o, false);
    let c = o.common_mesh().expect("common");
    assert_eq!(c.topology.face_count(), 4);
    // The crossing is at the centre.
    let centre = o.positions.values().iter().find(|p| p[0] == 0.5 && p[1] == 0.5);
    assert!(centre.is_some());
}

#[test]
fn identical_planar_meshes_give_themselves() {
    let (a, _) = square_pair();
    let o = overlay_plane(&a, &a).expect("overlay");
    assert_eq!(
        (o.stats.vertices, o.stats.edges, o.stats.faces, o.stats.crossings),
        (4, 5, 3, 0)
    );
    for (_, p) in o.provenance.iter() {
        assert!(matches!((p.a, p.b), (Location::Vertex(x), Location::Vertex(y)) if x == y));
    }
}

#[test]
fn identical_spheres_give_themselves() {
    let a = octa_sphere(2, None);
    let o = overlay_sphere(&a, &a).expect("overlay");
    assert_eq!(o.stats.vertices, a.topology.vertex_count());
    assert_eq!(o.stats.edges, a.topology.edge_count());
    assert_eq!(o.stats.faces, a.topology.face_count());
    check_invariants(&o, true);
}

#[test]
fn rotated_spheres() {
    for (i, (ax, ay)) in [(0.3, 0.7), (1.1, -0.4), (0.01, 0.02), (2.0, 1.0)]
        .into_iter()
        .enumerate()
    {
        let a = octa_sphere(2, None);
        let b = octa_sphere(1 + i % 2, Some(rotation(ax, ay)));
        let o = overlay_sphere(&a, &b).expect("overlay");
        check_invariants(&o, true);
        assert!(o.stats.crossings > 0);
        let ab = overlay_sphere(&b, &a).expect("overlay");
        assert_eq!(
            (o.stats.vertices, o.stats.edges, o.stats.faces),
            (ab.stats.vertices, ab.stats.edges, ab.stats.faces)
        );
        let c = o.common_mesh().expect("common");
        assert_eq!(
            c.topology.face_count() as i64 - c.topology.edge_count() as i64
                + c.topology.vertex_count() as i64,
            2
        );
        // V0 from A's positions lies on A's sphere; V1 on B's.
        let v0 = c.geometry_a(&a.topology, &a.positions);
        assert!(v0.values().iter().all(|p| p.iter().all(|x| x.is_finite())));
    }
}

#[test]
fn sphere_against_octahedron_axes_is_degenerate_but_exact() {
    // The subdivided octahedron contains the octahedron's edges: B's edges overlap A's.
    let a = octa_sphere(2, None);
    let b = octa_sphere(0, None);
    let o = overlay_sphere(&a, &b).expect("overlay");
    check_invariants(&o, true);
    assert_eq!(o.stats.crossings, 0);
    assert_eq!(o.stats.vertices, a.topology.vertex_count());
    assert_eq!(o.stats.edges, a.topology.edge_count());
}

/// V, E, F and crossings of an overlay.
fn counts(o: &Overlay) -> (usize, usize, usize, usize) {
    (o.stats.vertices, o.stats.edges, o.stats.faces, o.stats.crossings)
}

/// The overlay's vertex positions as bits, sorted: equal for the same vertices in any order.
fn sorted_positions(o: &Overlay) -> Vec<[u64; 3]> {
    let mut p: Vec<[u64; 3]> = o.positions.values().iter().map(|p| p.map(f64::to_bits)).collect();
    p.sort_unstable();
    p
}

/// `m` with vertex, edge and face ids randomly permuted (seeded), half-edge directions
/// kept: the same embedding, numbered as badly as possible.
fn shuffled(m: &Mesh, seed: u64) -> Mesh {
    let mut s = seed | 1;
    let mut perm = |n: usize| -> Vec<u32> {
        let mut p: Vec<u32> = (0..n as u32).collect();
        for i in (1..n).rev() {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            p.swap(i, (s % (i as u64 + 1)) as usize);
        }
        p
    };
    let t = &m.topology;
    m.renumbered(&Renumbering {
        vertices: perm(t.vertex_count()).into_iter().map(VertexId).collect(),
        edges: perm(t.edge_count()).into_iter().map(EdgeId).collect(),
        faces: perm(t.face_count()).into_iter().map(FaceId).collect(),
    })
}

/// Whether `l` (a location in `topo`) lies in the closure of face `f`.
fn in_closure(topo: &Topology, l: Location, f: FaceId) -> bool {
    let hs: Vec<HalfedgeId> = topo.face_halfedges(f).collect();
    match l {
        Location::Vertex(v) => hs.iter().any(|&h| topo.origin(h) == v),
        Location::Edge { halfedge, .. } => hs.iter().any(|&h| h.edge() == halfedge.edge()),
        Location::Face { face, .. } => face == f,
        Location::Outside => false,
    }
}

/// Inputs large enough and numbered randomly enough that the overlay renumbers them
/// internally: the result must be the same subdivision as for the coherently numbered
/// inputs (bit-identical vertex positions), and provenance and face labels must be in
/// the shuffled inputs' own ids.
#[test]
fn scattered_ids_give_the_same_overlay_in_the_inputs_ids() {
    for sphere in [false, true] {
        let make = |seed| {
            if sphere {
                shapespace::gen::random_sphere(20_000, seed)
            } else {
                shapespace::gen::random_plane(20_000, seed)
            }
            .expect("generated")
        };
        let (a, b) = (make(11), make(12));
        let (sa, sb) = (shuffled(&a, 3), shuffled(&b, 4));
        assert!(
            !is_scattered(&a.topology) && !is_scattered(&b.topology),
            "generators number spatially"
        );
        assert!(
            is_scattered(&sa.topology) && is_scattered(&sb.topology),
            "shuffled ids are scattered"
        );
        let run = |a: &Mesh, b: &Mesh| {
            if sphere {
                overlay_sphere(a, b)
            } else {
                overlay_plane(a, b)
            }
            .expect("overlay")
        };
        let (o, so) = (run(&a, &b), run(&sa, &sb));
        assert_eq!(counts(&o), counts(&so));
        assert_eq!(
            sorted_positions(&o),
            sorted_positions(&so),
            "same vertices, bit for bit"
        );
        for (so, sa, sb) in [(&o, &a, &b), (&so, &sa, &sb)] {
            for v in so.topology.vertices() {
                let pr = so.provenance[v];
                for (l, m) in [(pr.a, sa), (pr.b, sb)] {
                    if let Some(x) = l.eval(&m.topology, &m.positions) {
                        // On the sphere locations interpolate directions (projectively).
                        let x = if sphere { vec::normalize(x) } else { x };
                        let d = vec::norm(vec::sub(x, so.positions[v]));
                        assert!(
                            d < 1e-9,
                            "sphere {sphere} {v}: provenance {l:?} evaluates {d} away"
                        );
                    }
                }
            }
        }
        for f in so.topology.faces() {
            for (label, loc, m) in [(so.face_a[f], 0, &sa.topology), (so.face_b[f], 1, &sb.topology)] {
                if label.is_none() {
                    continue;
                }
                for h in so.topology.face_halfedges(f) {
                    let pr = so.provenance[so.topology.origin(h)];
                    let l = if loc == 0 { pr.a } else { pr.b };
                    assert!(
                        in_closure(m, l, label),
                        "face {f}: corner {l:?} not in its label {label}"
                    );
                }
            }
        }
    }
}

/// Inputs under 16k vertices are traced in their own id order however scattered it is, so
/// many vertices are found by a walk from the vertex located just before (jump and walk);
/// on the sphere that vertex can be the antipode, which no arc joins. None of it may
/// change the overlay.
#[test]
fn jump_walks_do_not_change_the_overlay() {
    // Vertices 0 and 1 of the subdivided octahedron are +x and −x (negation is exact, so
    // they stay antipodal when rotated), and they are not neighbours: the walk to −x
    // cannot start at +x.
    let a = octa_sphere(3, Some(rotation(0.3, 0.2)));
    let (p0, p1) = (a.positions[VertexId(0)], a.positions[VertexId(1)]);
    assert!(shapespace::kernel::sphere::antipodal(p0, p1));
    assert!(a
        .topology
        .outgoing(VertexId(0))
        .all(|h| a.topology.target(h) != VertexId(1)));
    let b = shapespace::gen::random_sphere(3_000, 5).expect("generated");
    let o = overlay_sphere(&a, &b).expect("overlay");
    check_invariants(&o, true);
    assert!(o.stats.crossings > 0);
    for seed in [1, 2] {
        let (sa, sb) = (shuffled(&a, seed), shuffled(&b, seed + 10));
        assert!(!is_scattered(&sb.topology), "small inputs are never renumbered");
        let so = overlay_sphere(&sa, &sb).expect("overlay of shuffled inputs");
        check_invariants(&so, true);
        assert_eq!(counts(&o), counts(&so));
        assert_eq!(
            sorted_positions(&o),
            sorted_positions(&so),
            "same vertices, bit for bit"
        );
    }
    let (pa, pb) = (
        shapespace::gen::random_plane(3_000, 7).expect("generated"),
        shapespace::gen::random_plane(3_000, 8).expect("generated"),
    );
    let o = overlay_plane(&pa, &pb).expect("overlay");
    let so = overlay_plane(&shuffled(&pa, 3), &shuffled(&pb, 4)).expect("overlay of shuffled inputs");
    check_invariants(&so, false);
    assert_eq!(counts(&o), counts(&so));
    assert_eq!(
        sorted_positions(&o),
        sorted_positions(&so),
        "same vertices, bit for bit"
    );
}

// ---- moved from the unit tests of `overlay::build` (they use `gen`) ---------------------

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

/// Vertices numbered so that the jump walks spend their budget and vertices wait for an
/// edge to reach them (the unit test in `overlay::build::trace` checks that they do, for
/// this numbering): the overlay is the same, bit for bit.
#[test]
fn jump_walks_stay_in_budget_and_deferred_vertices_are_traced_late() {
    let a = shapespace::gen::random_plane(4_000, 1).expect("generated");
    let b = shapespace::gen::random_plane(4_000, 2).expect("generated");
    let fa = far_apart_first(&a);
    let (o, fo) = (
        overlay_plane(&a, &b).expect("overlay"),
        overlay_plane(&fa, &b).expect("overlay"),
    );
    assert_eq!(counts(&o), counts(&fo));
    assert_eq!(
        sorted_positions(&o),
        sorted_positions(&fo),
        "same vertices, bit for bit"
    );
}

/// Crossing groups of one B-edge up to this long are searched in order, longer ones by
/// binary search (`SHORT_GROUP` in `overlay::build::vertices`).
const SHORT_GROUP: usize = 16;

#[test]
fn long_crossing_groups_are_found_like_short_ones() {
    // A coarse B: most of its edges are crossed by more A-edges than a short group
    // holds, so the B pass finds its crossings by binary search; swapped, every group
    // is short. Both orders must give the same subdivision.
    let fine = shapespace::gen::random_sphere(3_000, 5).expect("generated");
    let coarse = shapespace::gen::random_sphere(12, 6).expect("generated");
    let fc = overlay_sphere(&fine, &coarse).expect("overlay");
    let cf = overlay_sphere(&coarse, &fine).expect("overlay");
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
