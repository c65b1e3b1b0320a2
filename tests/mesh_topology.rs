//! Half-edge topology: every construction error on a minimal input, awkward valid meshes
//! from `tests/assets/` with their known invariants, and property tests on generated
//! meshes (grids with random diagonals, tori, tetrahedra refined by splits and flips,
//! random sphere triangulations for face reversal and the exact volume sign).

mod common;

use proptest::prelude::*;
use shapespace::mesh::{
    Element, FaceId, Facing, HalfedgeId, Mesh, MeshError, MeshInfo, Renumbering, Topology, VertexData,
    VertexId,
};
use std::path::PathBuf;

// ---- helpers ----------------------------------------------------------------------

/// A minimal OFF reader for the hand-written assets (vertex positions and polygon faces),
/// so these tests do not depend on the I/O module.
fn read_asset(name: &str) -> (Vec<[f64; 3]>, Vec<usize>, Vec<u32>) {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("tests")
        .join("assets")
        .join(name);
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut tokens = text
        .lines()
        .flat_map(|l| l.split('#').next().unwrap_or("").split_whitespace());
    assert_eq!(tokens.next(), Some("OFF"), "{name}: header");
    let mut num = || {
        tokens
            .next()
            .unwrap_or_else(|| panic!("{name}: truncated"))
            .to_string()
    };
    let nv: usize = num().parse().expect("vertex count");
    let nf: usize = num().parse().expect("face count");
    let _ne: usize = num().parse().expect("edge count");
    let positions: Vec<[f64; 3]> = (0..nv)
        .map(|_| [0; 3].map(|_| num().parse::<f64>().expect("coordinate")))
        .collect();
    let mut offsets = vec![0];
    let mut corners = Vec::new();
    for _ in 0..nf {
        let k: usize = num().parse().expect("corner count");
        for _ in 0..k {
            corners.push(num().parse::<u32>().expect("corner"));
        }
        offsets.push(corners.len());
    }
    (positions, offsets, corners)
}

fn asset_topology(name: &str) -> Result<Topology, MeshError> {
    let (p, o, c) = read_asset(name);
    Topology::from_polygons(p.len(), &o, &c)
}

/// The structural properties every valid topology must have, checked independently of
/// `validate` where cheap.
fn check_invariants(t: &Topology) {
    assert_eq!(t.validate(), Ok(()));
    for h in t.halfedges() {
        assert_eq!(h.twin().twin(), h);
        assert_ne!(h.twin(), h);
        assert_eq!(t.origin(h.twin()), t.target(h));
        assert_eq!(t.next(t.prev(h)), h);
    }
    // Rotation about each vertex visits exactly the half-edges leaving it.
    let mut leaving: Vec<Vec<HalfedgeId>> = vec![Vec::new(); t.vertex_count()];
    for h in t.halfedges() {
        leaving[t.origin(h).index()].push(h);
    }
    for v in t.vertices() {
        let mut ring: Vec<HalfedgeId> = t.outgoing(v).collect();
        ring.sort_unstable();
        assert_eq!(ring, leaving[v.index()], "rotation about {v}");
        let faces: Vec<FaceId> = t.faces_around(v).collect();
        assert_eq!(faces.len(), ring.len() - usize::from(t.is_boundary_vertex(v)));
    }
    // χ = Σ (2 − 2g − b) and the boundary loops partition the boundary half-edges.
    let loops = t.boundary_loops();
    let boundary: usize = t.halfedges().filter(|&h| t.is_boundary_halfedge(h)).count();
    assert_eq!(loops.iter().map(|l| l.len()).sum::<usize>(), boundary);
    assert_eq!(loops.len(), t.boundary_loop_count());
    for l in &loops {
        for (i, &h) in l.halfedges.iter().enumerate() {
            assert!(t.is_boundary_halfedge(h));
            assert_eq!(t.next(h), l.halfedges[(i + 1) % l.len()]);
        }
    }
    let g = t.genus().expect("a valid topology has a genus");
    let c = t.component_count() as i64;
    assert_eq!(
        t.euler_characteristic(),
        2 * c - 2 * i64::from(g) - loops.len() as i64
    );
    let info = MeshInfo::of(t);
    assert_eq!(MeshInfo::from_triangles(t.vertex_count(), &t.triangles()), info);
}

// ---- errors: one minimal input per MeshError variant ----------------------------------

#[test]
fn empty_face_list() {
    assert_eq!(Topology::from_triangles(0, &[]), Err(MeshError::Empty));
    assert_eq!(Topology::from_polygons(3, &[0], &[]), Err(MeshError::Empty));
}

#[test]
fn too_large_vertex_count() {
    assert_eq!(
        Topology::from_triangles(u32::MAX as usize, &[[0, 1, 2]]),
        Err(MeshError::TooLarge {
            what: Element::Vertices,
            count: u32::MAX as usize
        })
    );
}

#[test]
fn index_out_of_range() {
    assert_eq!(
        Topology::from_triangles(4, &[[0, 1, 2], [0, 2, 4]]),
        Err(MeshError::IndexOutOfRange {
            face: FaceId(1),
            index: 4,
            vertex_count: 4
        })
    );
}

#[test]
fn too_few_corners_and_malformed_offsets() {
    assert_eq!(
        Topology::from_polygons(3, &[0, 2], &[0, 1]),
        Err(MeshError::TooFewCorners {
            face: FaceId(0),
            corners: 2
        })
    );
    assert_eq!(
        Topology::from_polygons(3, &[0, 4], &[0, 1, 2]),
        Err(MeshError::MalformedOffsets {
            face: FaceId(0),
            offset: 4,
            corner_count: 3
        })
    );
    assert_eq!(
        Topology::from_polygons(4, &[0, 3, 2, 4], &[0, 1, 2, 3]),
        Err(MeshError::MalformedOffsets {
            face: FaceId(1),
            offset: 2,
            corner_count: 4
        })
    );
    assert_eq!(
        Topology::from_polygons(3, &[1, 3], &[0, 1, 2]),
        Err(MeshError::MalformedOffsets {
            face: FaceId(0),
            offset: 1,
            corner_count: 3
        })
    );
}

#[test]
fn repeated_corner() {
    assert_eq!(
        Topology::from_triangles(4, &[[0, 1, 2], [3, 2, 3]]),
        Err(MeshError::DegenerateFace {
            face: FaceId(1),
            vertex: VertexId(3)
        })
    );
}

#[test]
fn non_manifold_edge() {
    // Three triangles on edge 0–1 (two oriented one way, one the other).
    assert_eq!(
        Topology::from_triangles(5, &[[0, 1, 2], [1, 0, 3], [0, 1, 4]]),
        Err(MeshError::NonManifoldEdge {
            from: VertexId(0),
            to: VertexId(1),
            faces: 3
        })
    );
    // Three triangles all using 0→1: counted as non-manifold, not as an orientation flip.
    assert_eq!(
        Topology::from_triangles(5, &[[0, 1, 2], [0, 1, 3], [0, 1, 4]]),
        Err(MeshError::NonManifoldEdge {
            from: VertexId(0),
            to: VertexId(1),
            faces: 3
        })
    );
}

#[test]
fn bow_tie_on_the_boundary() {
    assert_eq!(
        asset_topology("bowtie.off"),
        Err(MeshError::NonManifoldVertex {
            vertex: VertexId(0),
            fans: 2
        })
    );
    // Three fans at one boundary vertex.
    assert_eq!(
        Topology::from_triangles(7, &[[0, 1, 2], [0, 3, 4], [0, 5, 6]]),
        Err(MeshError::NonManifoldVertex {
            vertex: VertexId(0),
            fans: 3
        })
    );
}

#[test]
fn bow_tie_at_an_interior_vertex() {
    assert_eq!(
        asset_topology("two_tetrahedra.off"),
        Err(MeshError::NonManifoldVertex {
            vertex: VertexId(3),
            fans: 2
        })
    );
    let (p, o, c) = read_asset("two_tetrahedra.off");
    let info = MeshInfo::from_polygons(p.len(), &o, &c);
    assert_eq!(
        (info.vertices, info.edges, info.faces, info.components),
        (7, 12, 8, 1)
    );
    assert!(info.closed && !info.manifold);
    assert_eq!((info.boundary_loops, info.genus), (None, None));
}

#[test]
fn mobius_strip_is_inconsistently_oriented() {
    assert_eq!(
        asset_topology("mobius.off"),
        Err(MeshError::InconsistentOrientation {
            from: VertexId(0),
            to: VertexId(3),
            first: FaceId(0),
            second: FaceId(5)
        })
    );
}

#[test]
fn isolated_vertex() {
    let tetra = [[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]];
    let shifted = tetra.map(|f| f.map(|v| if v == 0 { 4 } else { v }));
    assert_eq!(
        Topology::from_triangles(5, &shifted),
        Err(MeshError::IsolatedVertex { vertex: VertexId(0) })
    );
    let info = MeshInfo::from_triangles(5, &shifted);
    assert_eq!((info.vertices, info.components, info.manifold), (5, 2, false));
}

#[test]
fn non_finite_coordinates() {
    let tri = [[0, 1, 2]];
    let p = |bad: f64, vertex: usize, axis: usize| {
        let mut pos = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];
        pos[vertex][axis] = bad;
        Mesh::from_triangles(pos, &tri)
    };
    match p(f64::NAN, 1, 2) {
        Err(MeshError::NonFiniteCoordinate { vertex, axis, value }) => {
            assert_eq!((vertex, axis), (VertexId(1), 2));
            assert!(value.is_nan());
        }
        other => panic!("expected NonFiniteCoordinate, got {other:?}"),
    }
    assert_eq!(
        p(f64::INFINITY, 2, 0).map(|_| ()),
        Err(MeshError::NonFiniteCoordinate {
            vertex: VertexId(2),
            axis: 0,
            value: f64::INFINITY
        })
    );
    assert_eq!(
        p(f64::NEG_INFINITY, 0, 1).map(|_| ()),
        Err(MeshError::NonFiniteCoordinate {
            vertex: VertexId(0),
            axis: 1,
            value: f64::NEG_INFINITY
        })
    );
}

#[test]
fn vertex_count_mismatch() {
    let t = Topology::from_triangles(3, &[[0, 1, 2]]).expect("valid");
    assert_eq!(
        Mesh::new(t, VertexData::from_vec(vec![[0.0; 3]; 2])).map(|_| ()),
        Err(MeshError::VertexCountMismatch {
            positions: 2,
            vertices: 3
        })
    );
}

#[test]
fn surgery_handle_errors() {
    let t = asset_topology("octahedron.off").expect("valid");
    assert_eq!(
        t.remove_vertex_star(VertexId(6)).map(|_| ()),
        Err(MeshError::VertexOutOfRange {
            vertex: VertexId(6),
            vertex_count: 6
        })
    );
    assert_eq!(
        t.submesh(&[FaceId(0), FaceId(8)]).map(|_| ()),
        Err(MeshError::FaceOutOfRange {
            face: FaceId(8),
            face_count: 8
        })
    );
    // A tetrahedron minus a vertex star is one triangle; a triangle minus one is empty.
    let tri = Topology::from_triangles(3, &[[0, 1, 2]]).expect("valid");
    assert_eq!(
        tri.remove_vertex_star(VertexId(1)).map(|_| ()),
        Err(MeshError::Empty)
    );
}

// ---- awkward valid meshes ---------------------------------------------------------

/// An asset with its known invariants.
struct Known {
    name: &'static str,
    v: usize,
    e: usize,
    f: usize,
    chi: i64,
    genus: u32,
    /// Boundary loop lengths, sorted.
    loops: &'static [usize],
    components: usize,
}

const fn known(
    name: &'static str,
    (v, e, f): (usize, usize, usize),
    chi: i64,
    genus: u32,
    loops: &'static [usize],
    components: usize,
) -> Known {
    Known {
        name,
        v,
        e,
        f,
        chi,
        genus,
        loops,
        components,
    }
}

const ASSETS: &[Known] = &[
    known("fan.off", (7, 11, 5), 1, 0, &[7], 1),
    known("slit_disk.off", (10, 17, 8), 1, 0, &[10], 1),
    known("annulus.off", (8, 16, 8), 0, 0, &[4, 4], 1),
    known("tetrahedron.off", (4, 6, 4), 2, 0, &[], 1),
    known("octahedron.off", (6, 12, 8), 2, 0, &[], 1),
    known("cube_tri.off", (8, 18, 12), 2, 0, &[], 1),
    known("torus_3x3.off", (9, 27, 18), 0, 1, &[], 1),
];

#[test]
fn asset_invariants() {
    for &Known {
        name,
        v,
        e,
        f,
        chi,
        genus,
        loops,
        components: comps,
    } in ASSETS
    {
        let t = asset_topology(name).unwrap_or_else(|err| panic!("{name}: {err}"));
        assert_eq!(
            (t.vertex_count(), t.edge_count(), t.face_count()),
            (v, e, f),
            "{name}"
        );
        assert_eq!(t.euler_characteristic(), chi, "{name}");
        assert_eq!(t.genus(), Some(genus), "{name}");
        let mut lens: Vec<usize> = t.boundary_loops().iter().map(|l| l.len()).collect();
        lens.sort_unstable();
        assert_eq!(lens, loops, "{name}");
        assert_eq!(t.component_count(), comps, "{name}");
        assert_eq!(t.is_closed(), loops.is_empty(), "{name}");
        assert_eq!(t.is_disk(), chi == 1 && loops.len() == 1, "{name}");
        assert_eq!(t.is_sphere(), chi == 2 && loops.is_empty(), "{name}");
        check_invariants(&t);
        let (p, o, c) = read_asset(name);
        assert!(
            Mesh::new(t.clone(), VertexData::from_vec(p.clone())).is_ok(),
            "{name}"
        );
        let info = MeshInfo::from_polygons(p.len(), &o, &c);
        assert_eq!(
            info,
            MeshInfo {
                vertices: v,
                edges: e,
                faces: f,
                boundary_loops: Some(loops.len()),
                components: comps,
                genus: Some(genus),
                closed: loops.is_empty(),
                manifold: true
            },
            "{name}"
        );
    }
}

#[test]
fn slit_disk_boundary_passes_the_slit_both_ways() {
    let t = asset_topology("slit_disk.off").expect("valid");
    let loops = t.boundary_loops();
    let ring: Vec<u32> = loops[0].vertices(&t).map(|v| v.0).collect();
    // The slit tip (centre, vertex 4) is on the boundary, between the two copies 1 and 9.
    let i = ring.iter().position(|&v| v == 4).expect("centre on the boundary");
    let n = ring.len();
    let around = [ring[(i + n - 1) % n], ring[(i + 1) % n]];
    assert!(around == [9, 1] || around == [1, 9], "{ring:?}");
    assert!(t.is_boundary_vertex(VertexId(4)));
}

#[test]
fn fan_centre_has_full_ring() {
    let t = asset_topology("fan.off").expect("valid");
    let ring: Vec<u32> = t.neighbors(VertexId(0)).map(|v| v.0).collect();
    assert_eq!(ring, vec![1, 2, 3, 4, 5, 6]);
    assert_eq!(t.faces_around(VertexId(0)).count(), 5);
}

#[test]
fn annulus_components_and_loops() {
    let t = asset_topology("annulus.off").expect("valid");
    let loops = t.boundary_loops();
    let mut sets: Vec<Vec<u32>> = loops
        .iter()
        .map(|l| {
            let mut s: Vec<u32> = l.vertices(&t).map(|v| v.0).collect();
            s.sort_unstable();
            s
        })
        .collect();
    sets.sort();
    assert_eq!(sets, vec![vec![0, 1, 2, 3], vec![4, 5, 6, 7]]);
    assert!(!t.is_disk());
}

#[test]
fn closed_assets_minus_a_star_are_disks() {
    for name in ["tetrahedron.off", "octahedron.off", "cube_tri.off"] {
        let t = asset_topology(name).expect("valid");
        for v in t.vertices() {
            let (d, remap) = t.remove_vertex_star(v).expect("disk");
            assert_eq!(d.validate(), Ok(()), "{name} {v}");
            assert!(d.is_disk(), "{name} minus {v}");
            assert_eq!(d.vertex_count(), t.vertex_count() - 1);
            assert_eq!(d.face_count(), t.face_count() - t.faces_around(v).count());
            // The hole is bounded by the link of v.
            let mut link: Vec<VertexId> = t.neighbors(v).collect();
            link.sort_unstable();
            let mut hole: Vec<VertexId> = d.boundary_loops()[0]
                .vertices(&d)
                .map(|w| remap.to_old(w).expect("in range"))
                .collect();
            hole.sort_unstable();
            assert_eq!(hole, link, "{name} minus {v}");
        }
    }
    // The torus minus a star has one hole and keeps its genus.
    let t = asset_topology("torus_3x3.off").expect("valid");
    let (d, _) = t.remove_vertex_star(VertexId(0)).expect("punctured torus");
    check_invariants(&d);
    assert_eq!(
        (d.genus(), d.boundary_loop_count(), d.is_disk()),
        (Some(1), 1, false)
    );
}

// ---- the shared real meshes ------------------------------------------------------

/// (file, V, E, F, genus) counted independently from the raw face lists (a Python scan of
/// the files: distinct undirected edges; χ = V − E + F).
const SHARED: &[(&str, usize, usize, usize, Option<u32>)] = &[
    ("alligator.obj", 3208, 9188, 5981, None),
    ("armadillo.obj", 43243, 129723, 86482, Some(0)),
    ("bob_tri.obj", 5344, 16032, 10688, Some(1)),
    ("bumpy-cube.obj", 19970, 59904, 39936, Some(0)),
    ("bumpy.off", 1250, 3744, 2496, Some(0)),
    ("bunny.off", 3485, 10449, 6966, Some(0)),
    ("camelhead.off", 11381, 34084, 22704, None),
    ("cheburashka.off", 6669, 20001, 13334, Some(0)),
    ("cow.off", 2762, 8280, 5520, Some(0)),
    ("decimated-max.obj", 5272, 15810, 10540, Some(0)),
    ("fandisk.off", 7229, 21681, 14454, Some(0)),
    ("fertility.off", 4494, 13500, 9000, Some(4)),
    ("horse.obj", 48485, 145449, 96966, Some(0)),
    ("spot.obj", 2930, 8784, 5856, Some(0)),
];

#[test]
fn shared_meshes_build_valid_topologies() {
    let files = common::shared_meshes();
    for path in &files {
        let name = path.file_name().and_then(|n| n.to_str()).unwrap_or_default();
        let mesh = shapespace::mesh::io::load(path).unwrap_or_else(|e| panic!("{name}: {e}"));
        let t = &mesh.topology;
        check_invariants(t);
        let Some(&(_, v, e, f, genus)) = SHARED.iter().find(|s| s.0 == name) else {
            eprintln!("{name}: no independent counts recorded; invariants checked only");
            continue;
        };
        assert_eq!(
            (t.vertex_count(), t.edge_count(), t.face_count()),
            (v, e, f),
            "{name}"
        );
        assert_eq!(t.component_count(), 1, "{name}");
        if let Some(g) = genus {
            // Closed: the genus follows from χ alone.
            assert!(t.is_closed(), "{name}");
            assert_eq!(t.genus(), Some(g), "{name}");
            assert_eq!(t.euler_characteristic(), 2 - 2 * i64::from(g), "{name}");
        } else {
            assert!(!t.is_closed(), "{name}");
        }
        // A closed genus-0 mesh minus any vertex star is a disk.
        if genus == Some(0) {
            let (d, _) = t
                .remove_vertex_star(VertexId(0))
                .unwrap_or_else(|e| panic!("{name}: {e}"));
            assert!(d.is_disk(), "{name} minus v0");
        }
    }
}

// ---- generators -------------------------------------------------------------------

/// A `w × h` grid of squares, each split along a diagonal chosen by `diag`; optionally
/// wrapped in x (cylinder) and y (torus).
fn grid(w: usize, h: usize, diag: &[bool], wrap_x: bool, wrap_y: bool) -> (usize, Vec<[u32; 3]>) {
    let cols = if wrap_x { w } else { w + 1 };
    let rows = if wrap_y { h } else { h + 1 };
    let id = |i: usize, j: usize| ((j % rows) * cols + (i % cols)) as u32;
    let mut tris = Vec::with_capacity(2 * w * h);
    for j in 0..h {
        for i in 0..w {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            if diag[(j * w + i) % diag.len()] {
                tris.push([a, b, c]);
                tris.push([a, c, d]);
            } else {
                tris.push([a, b, d]);
                tris.push([b, c, d]);
            }
        }
    }
    (cols * rows, tris)
}

/// A tetrahedron refined by random face splits (1 → 3) and edge flips (skipped when the
/// new edge exists already, so the result stays a simplicial sphere).
fn refined_tetrahedron(ops: &[(bool, usize, usize)]) -> (usize, Vec<[u32; 3]>) {
    let mut n = 4usize;
    let mut tris: Vec<[u32; 3]> = vec![[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]];
    for &(split, fi, ei) in ops {
        let f = fi % tris.len();
        let [a, b, c] = tris[f];
        if split {
            let m = n as u32;
            n += 1;
            tris[f] = [a, b, m];
            tris.push([b, c, m]);
            tris.push([c, a, m]);
            continue;
        }
        // Flip edge (x, y) of face f = (x, y, z) with the face (y, x, w) across it.
        let k = ei % 3;
        let (x, y, z) = (tris[f][k], tris[f][(k + 1) % 3], tris[f][(k + 2) % 3]);
        let has_dir = |t: &[u32; 3], p: u32, q: u32| (0..3).any(|i| t[i] == p && t[(i + 1) % 3] == q);
        let Some(g) = tris.iter().position(|t| has_dir(t, y, x)) else {
            panic!("closed mesh: every edge has a twin");
        };
        let w = tris[g]
            .iter()
            .copied()
            .find(|&v| v != x && v != y)
            .expect("triangle");
        let exists = tris.iter().any(|t| has_dir(t, z, w) || has_dir(t, w, z));
        if z == w || exists {
            continue;
        }
        tris[f] = [z, x, w];
        tris[g] = [z, w, y];
    }
    (n, tris)
}

#[test]
fn generator_really_flips() {
    // Split face 0, then flip one edge of the new faces: the flip changes the face set and
    // the vertex degrees, and the result is still a sphere.
    let (n, split) = refined_tetrahedron(&[(true, 0, 0)]);
    let (n2, flipped) = refined_tetrahedron(&[(true, 0, 0), (false, 1, 0)]);
    assert_eq!(n, n2);
    assert_ne!(split, flipped);
    let a = Topology::from_triangles(n, &split).expect("valid");
    let b = Topology::from_triangles(n2, &flipped).expect("valid");
    let deg = |t: &Topology| t.vertices().map(|v| t.degree(v)).collect::<Vec<_>>();
    assert_ne!(deg(&a), deg(&b));
    assert!(b.is_sphere());
    check_invariants(&b);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn grids_are_disks(w in 1usize..9, h in 1usize..9, diag in proptest::collection::vec(any::<bool>(), 1..80)) {
        let (n, tris) = grid(w, h, &diag, false, false);
        let t = Topology::from_triangles(n, &tris).expect("grid is valid");
        check_invariants(&t);
        prop_assert!(t.is_disk());
        prop_assert_eq!(t.boundary_loops()[0].len(), 2 * (w + h));
        prop_assert_eq!(t.edge_count(), w * (h + 1) + h * (w + 1) + w * h);
    }

    #[test]
    fn wrapped_grids_are_cylinders_and_tori(w in 3usize..9, h in 3usize..9, diag in proptest::collection::vec(any::<bool>(), 1..80)) {
        let (n, tris) = grid(w, h, &diag, true, false);
        let t = Topology::from_triangles(n, &tris).expect("cylinder is valid");
        check_invariants(&t);
        prop_assert_eq!((t.euler_characteristic(), t.boundary_loop_count(), t.genus()), (0, 2, Some(0)));
        let (n, tris) = grid(w, h, &diag, true, true);
        let t = Topology::from_triangles(n, &tris).expect("torus is valid");
        check_invariants(&t);
        prop_assert_eq!((t.euler_characteristic(), t.is_closed(), t.genus()), (0, true, Some(1)));
    }

    #[test]
    fn refined_tetrahedra_are_spheres(ops in proptest::collection::vec((any::<bool>(), 0usize..1000, 0usize..3), 0..60), pick in 0usize..1000) {
        let (n, tris) = refined_tetrahedron(&ops);
        let t = Topology::from_triangles(n, &tris).expect("refined tetrahedron is valid");
        check_invariants(&t);
        prop_assert!(t.is_sphere());
        prop_assert_eq!((t.euler_characteristic(), t.genus()), (2, Some(0)));
        let v = VertexId((pick % n) as u32);
        let (d, remap) = t.remove_vertex_star(v).expect("sphere minus a star");
        check_invariants(&d);
        prop_assert!(d.is_disk());
        prop_assert_eq!(remap.to_new(v), None);
        prop_assert_eq!(d.boundary_loops()[0].len(), t.degree(v));
        for w in d.vertices() {
            let old = remap.to_old(w).expect("in range");
            prop_assert_eq!(remap.to_new(old), Some(w));
        }
    }

    #[test]
    fn shuffled_and_relabelled_spheres_agree(ops in proptest::collection::vec((any::<bool>(), 0usize..1000, 0usize..3), 0..40), seed in any::<u64>()) {
        // Relabelling vertices, reordering faces and rotating corners changes handles but
        // no invariant.
        let (n, tris) = refined_tetrahedron(&ops);
        let base = MeshInfo::from_triangles(n, &tris);
        let mut perm: Vec<u32> = (0..n as u32).collect();
        let mut s = seed | 1;
        let mut rnd = move || { s ^= s << 13; s ^= s >> 7; s ^= s << 17; s };
        for i in (1..n).rev() { perm.swap(i, (rnd() % (i as u64 + 1)) as usize); }
        let mut t2: Vec<[u32; 3]> = tris.iter().map(|f| {
            let r = (rnd() % 3) as usize;
            [f[r], f[(r + 1) % 3], f[(r + 2) % 3]].map(|v| perm[v as usize])
        }).collect();
        for i in (1..t2.len()).rev() { t2.swap(i, (rnd() % (i as u64 + 1)) as usize); }
        let t = Topology::from_triangles(n, &t2).expect("valid");
        check_invariants(&t);
        prop_assert_eq!(MeshInfo::of(&t), base);
    }

    #[test]
    fn spatial_renumbering_is_an_isomorphism(ops in proptest::collection::vec((any::<bool>(), 0usize..1000, 0usize..3), 0..60), w in 1usize..7, diag in proptest::collection::vec(any::<bool>(), 1..40), seed in any::<u64>()) {
        // A sphere and a disk (boundary half-edges included), with random positions.
        let (ns, ts) = refined_tetrahedron(&ops);
        let (nd, td) = grid(w, w, &diag, false, false);
        let mut s = seed | 1;
        let mut rnd = move || { s ^= s << 13; s ^= s >> 7; s ^= s << 17; (s >> 11) as f64 / (1u64 << 53) as f64 };
        for (n, tris) in [(ns, ts), (nd, td)] {
            let t = Topology::from_triangles(n, &tris).expect("valid");
            let pos: Vec<[f64; 3]> = (0..n).map(|_| [rnd(), rnd(), rnd()]).collect();
            let r = Renumbering::spatial(&t, &pos);
            // Bijections.
            let mut v: Vec<u32> = r.vertices.iter().map(|x| x.0).collect();
            let mut e: Vec<u32> = r.edges.iter().map(|x| x.0).collect();
            let mut f: Vec<u32> = r.faces.iter().map(|x| x.0).collect();
            v.sort_unstable(); e.sort_unstable(); f.sort_unstable();
            prop_assert!(v.iter().enumerate().all(|(i, &x)| x as usize == i) && v.len() == n);
            prop_assert!(e.iter().enumerate().all(|(i, &x)| x as usize == i) && e.len() == t.edge_count());
            prop_assert!(f.iter().enumerate().all(|(i, &x)| x as usize == i) && f.len() == t.face_count());
            // The renumbered topology: same corners, same rotations; edges and faces are
            // sorted by their smallest new vertex.
            let u = t.renumbered(&r);
            check_invariants(&u);
            prop_assert_eq!(MeshInfo::of(&u), MeshInfo::of(&t));
            let new_of = |old: VertexId| r.vertices.iter().position(|&x| x == old).expect("bijection") as u32;
            for (fnew, &fold) in r.faces.iter().enumerate() {
                // Same corners in the same order, starting at the same corner.
                let old: Vec<u32> = t.face_vertices(fold).map(&new_of).collect();
                let new: Vec<u32> = u.face_vertices(FaceId(fnew as u32)).map(|x| x.0).collect();
                prop_assert_eq!(old, new);
            }
            for h in u.halfedges() {
                let old = r.old_halfedge(h);
                prop_assert_eq!(r.vertices[u.origin(h).index()], t.origin(old));
                prop_assert_eq!(r.vertices[u.target(h).index()], t.target(old));
                prop_assert_eq!(u.is_boundary_halfedge(h), t.is_boundary_halfedge(old));
                prop_assert_eq!(r.old_halfedge(u.next(h)), t.next(old));
            }
            let min_vertex = |x: &Topology, fc: FaceId| x.face_vertices(fc).map(|v| v.0).min();
            prop_assert!((1..u.face_count()).all(|i| min_vertex(&u, FaceId(i as u32 - 1)) <= min_vertex(&u, FaceId(i as u32))));
            let ends = |x: &Topology, ed: u32| { let h = HalfedgeId(2 * ed); x.origin(h).0.min(x.target(h).0) };
            prop_assert!((1..u.edge_count() as u32).all(|i| ends(&u, i - 1) <= ends(&u, i)));
            // The identity changes nothing.
            prop_assert_eq!(t.renumbered(&Renumbering::identity(&t)), t.clone());
        }
    }

    #[test]
    fn reversal_is_an_involution_that_flips_the_exact_volume_sign(n in 8usize..60, seed in any::<u64>(), k in -600i32..600, w in 1usize..7, diag in proptest::collection::vec(any::<bool>(), 1..40)) {
        // A sphere triangulation: every face has det(a, b, c) > 0, so the volume is
        // positive. Scaling by 2^k is exact and keeps the sign; for large |k| every float
        // determinant overflows or underflows and only the exact sum can answer.
        let Ok(sphere) = shapespace::gen::random_sphere(n, seed) else {
            return Err(TestCaseError::reject("no triangulation for these points"));
        };
        let scale = 2f64.powi(k);
        let m = Mesh::new(sphere.topology, sphere.positions.map(|p| p.map(|x| x * scale))).expect("valid");
        prop_assert_eq!(m.facings(), Ok(vec![Facing::Outward]));
        let r = m.topology.reversed();
        check_invariants(&r);
        prop_assert_eq!(&r.reversed(), &m.topology);
        for f in m.topology.faces() {
            let [a, b, c] = m.topology.triangle(f);
            prop_assert_eq!(r.triangle(f), [a, c, b]);
        }
        let flipped = Mesh::new(r, m.positions.clone()).expect("same vertices");
        prop_assert_eq!(flipped.facings(), Ok(vec![Facing::Inward]));
        // With boundary: a grid disk keeps one loop, run the other way.
        let (nd, td) = grid(w, w, &diag, false, false);
        let t = Topology::from_triangles(nd, &td).expect("grid is valid");
        let r = t.reversed();
        check_invariants(&r);
        let (lt, lr) = (&t.boundary_loops()[0], &r.boundary_loops()[0]);
        let mut back: Vec<VertexId> = lr.vertices(&r).collect();
        back.reverse();
        let start = back.iter().position(|&v| v == t.origin(lt.halfedges[0])).expect("same ring");
        back.rotate_left(start);
        prop_assert_eq!(back, lt.vertices(&t).collect::<Vec<_>>());
        prop_assert_eq!(r.reversed(), t);
    }

    #[test]
    fn arbitrary_triangle_soups_never_panic(n in 1usize..12, tris in proptest::collection::vec([0u32..13, 0u32..13, 0u32..13], 0..30)) {
        // Whatever the builder accepts must validate; MeshInfo must always answer.
        let info = MeshInfo::from_triangles(n, &tris);
        prop_assert_eq!((info.vertices, info.faces), (n, tris.len()));
        match Topology::from_triangles(n, &tris) {
            Ok(t) => {
                check_invariants(&t);
                prop_assert!(info.manifold);
            }
            Err(_) => prop_assert!(!info.manifold),
        }
    }
}

/// A grid square `w × w` of triangles (vertex `i + (w + 1) j`), its boundary loop, and the
/// same closed off by `with_triangles`.
fn grid_square(w: u32) -> Topology {
    let n = w + 1;
    let mut faces = Vec::new();
    for j in 0..w {
        for i in 0..w {
            let v = i + n * j;
            faces.push([v, v + 1, v + n + 1]);
            faces.push([v, v + n + 1, v + n]);
        }
    }
    Topology::from_triangles((n * n) as usize, &faces).expect("grid")
}

#[test]
fn with_triangles_cones_the_boundary_off_keeping_every_id() {
    let t = grid_square(3);
    let apex = t.vertex_count() as u32;
    // Boundary half-edges run with the outside on their left: cone each to the apex.
    let added: Vec<[u32; 3]> = t
        .halfedges()
        .filter(|&h| t.is_boundary_halfedge(h))
        .map(|h| [t.origin(h).0, t.target(h).0, apex])
        .collect();
    let closed = t.with_triangles(1, &added).expect("cone");
    check_invariants(&closed);
    closed.validate().expect("valid");
    assert_eq!(closed.boundary_loop_count(), 0);
    assert_eq!(closed.euler_characteristic(), 2);
    assert_eq!(closed.face_count(), t.face_count() + added.len());
    for h in t.halfedges() {
        assert_eq!((closed.origin(h), closed.target(h)), (t.origin(h), t.target(h)));
        if !t.is_boundary_halfedge(h) {
            assert_eq!(closed.face(h), t.face(h));
            assert_eq!(closed.next(h), t.next(h));
        }
    }
    // The same faces built from scratch give the same counts.
    let mut all = t.triangles();
    all.extend_from_slice(&added);
    let rebuilt = Topology::from_triangles(t.vertex_count() + 1, &all).expect("rebuilt");
    assert_eq!(
        (rebuilt.vertex_count(), rebuilt.edge_count(), rebuilt.face_count()),
        (closed.vertex_count(), closed.edge_count(), closed.face_count())
    );
}

#[test]
fn with_triangles_partial_fill_keeps_a_valid_boundary() {
    let t = grid_square(2);
    // One ear on the bottom side (0 → 1 is a boundary half-edge? the bottom row runs
    // 0, 1, 2 with the outside below, so the boundary half-edge is 1 → 0).
    let apex = t.vertex_count() as u32;
    let h = t.find_halfedge(VertexId(1), VertexId(0)).expect("edge");
    assert!(t.is_boundary_halfedge(h));
    let one = t.with_triangles(1, &[[1, 0, apex]]).expect("one ear");
    check_invariants(&one);
    one.validate().expect("valid");
    assert_eq!(one.boundary_loop_count(), 1);
    assert_eq!(
        one.boundary_loops()[0].halfedges.len(),
        t.boundary_loops()[0].halfedges.len() + 1
    );
}

#[test]
fn with_triangles_rejects_what_is_not_a_manifold() {
    let t = grid_square(2);
    let apex = t.vertex_count() as u32;
    // An interior edge (0 → 4 is a diagonal) used a third time.
    assert!(matches!(
        t.with_triangles(1, &[[0, 4, apex]]),
        Err(MeshError::NonManifoldEdge { .. })
    ));
    // Two added triangles on one directed edge.
    assert!(matches!(
        t.with_triangles(2, &[[1, 0, apex], [1, 0, apex + 1]]),
        Err(MeshError::InconsistentOrientation { .. })
    ));
    // A new vertex no triangle uses.
    assert!(matches!(
        t.with_triangles(2, &[[1, 0, apex]]),
        Err(MeshError::IsolatedVertex { .. })
    ));
    // Out of range and repeated corners.
    assert!(matches!(
        t.with_triangles(0, &[[1, 0, apex]]),
        Err(MeshError::IndexOutOfRange { .. })
    ));
    assert!(matches!(
        t.with_triangles(1, &[[1, 0, 1]]),
        Err(MeshError::DegenerateFace { .. })
    ));
    // A bow-tie: an ear hanging at a corner vertex only, through two new vertices.
    assert!(matches!(
        t.with_triangles(2, &[[0, apex, apex + 1]]),
        Err(MeshError::NonManifoldVertex { .. })
    ));
}

// ---- sphere cover count (`mesh::cover`) -------------------------------------------

fn octahedron() -> (Topology, Vec<[f64; 3]>) {
    let m = shapespace::gen::octahedron();
    (m.topology, m.positions.values().to_vec())
}

#[test]
fn the_octahedron_covers_once_and_its_edges_are_not_regular() {
    let (t, dirs) = octahedron();
    let (count, d) = shapespace::mesh::cover::sphere_cover_count(&t, &dirs, 64).expect("a regular direction");
    assert_eq!(count, 1, "at {d:?}");
    assert_eq!(
        shapespace::mesh::cover::faces_covering(&t, &dirs, [1.0, 2.0, 3.0]),
        Some(1)
    );
    // On the arc between +x and +y (an edge), and at a vertex.
    assert_eq!(
        shapespace::mesh::cover::faces_covering(&t, &dirs, [1.0, 1.0, 0.0]),
        None
    );
    assert_eq!(
        shapespace::mesh::cover::faces_covering(&t, &dirs, [0.0, 0.0, 1.0]),
        None
    );
}

#[test]
fn two_copies_of_a_sphere_cover_twice() {
    let (t, dirs) = octahedron();
    let tris: Vec<[u32; 3]> = t
        .faces()
        .map(|f| t.triangle(f).map(|v| v.0))
        .chain(t.faces().map(|f| t.triangle(f).map(|v| v.0 + 6)))
        .collect();
    let two = Topology::from_triangles(12, &tris).expect("two octahedra");
    let dirs2: Vec<[f64; 3]> = dirs.iter().chain(&dirs).copied().collect();
    assert_eq!(
        shapespace::mesh::cover::sphere_cover_count(&two, &dirs2, 64).map(|c| c.0),
        Some(2)
    );
    // Half of one: four faces around +z cover only the upper hemisphere.
    let cap = Topology::from_triangles(5, &tris[..4]).expect("cap");
    let (count, d) = shapespace::mesh::cover::sphere_cover_count(&cap, &dirs[..5], 64).expect("regular");
    assert_eq!(count, usize::from(d[2] > 0.0), "at {d:?}");
}
