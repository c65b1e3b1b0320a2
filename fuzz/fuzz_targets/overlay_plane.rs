//! Fuzzes the planar overlay on pairs built from bytes, with coordinates on small
//! power-of-two grids so that coincident vertices, vertices on edges, collinear overlaps
//! and many edges through one point are the common case, not the rare one.
//!
//! Each mesh is either the Delaunay triangulation (spade) of grid points, a seeded
//! generator mesh (snapped, sharing vertices or edges with the other), a derived mesh
//! (identical, refinement, exact quarter turn), or raw triangles over grid points (often
//! not an embedding). A vertex may then be moved to another grid point. Invariants:
//! no panic; if both inputs pass the exact `gen::check_plane` the overlay succeeds
//! (touching and disjoint inputs included); whenever it succeeds, the topology validates
//! without boundary, V − E + F = 1 + components, a hole is reported iff the inputs do not
//! touch, the common mesh validates, and overlay(B, A) has the same counts. `Debug` of the input prints both meshes as Rust constructors, ready
//! to paste into `tests/regressions.rs`.
#![no_main]

#[path = "shared/mod.rs"]
mod shared;

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use shapespace::gen::{self, GenOptions, Relation};
use shapespace::mesh::Mesh;
use shapespace::overlay::{overlay_plane, OverlayError};
use shared::constructor;
use spade::{DelaunayTriangulation, Point2, Triangulation};

#[derive(Arbitrary, Debug, Clone)]
enum Source {
    /// Delaunay triangulation of points (x, y) / 2^k on a (2^k + 1)² grid.
    Grid { log2: u8, points: Vec<(u8, u8)> },
    /// `gen::plane(n, seed)` snapped to 1/2^k, optionally related to the other mesh.
    Gen {
        n: u8,
        seed: u64,
        log2: u8,
        relation: u8,
        fraction: u8,
    },
    /// The other mesh itself.
    Same,
    /// The other mesh's exact refinement.
    Refine,
    /// The other mesh turned by quarter turns about (½, ½).
    Turn(u8),
    /// Arbitrary triangles over grid points (mostly not embeddings).
    Raw {
        points: Vec<(u8, u8)>,
        triangles: Vec<(u8, u8, u8)>,
    },
}

#[derive(Arbitrary, Clone)]
struct Input {
    a: Source,
    b: Source,
    /// Move vertex `.0` of B (mod count) to grid point (`.1`, `.2`) / 8.
    nudge: Option<(u8, u8, u8)>,
}

fn grid(log2: u8) -> f64 {
    f64::from(1u32 << (log2 % 5 + 1))
}

fn delaunay(points: &[[f64; 2]]) -> Option<Mesh> {
    let mut pts: Vec<Point2<f64>> = points.iter().map(|p| Point2::new(p[0], p[1])).collect();
    pts.truncate(64);
    let dt = DelaunayTriangulation::<Point2<f64>>::bulk_load(pts).ok()?;
    let pos: Vec<[f64; 3]> = dt
        .vertices()
        .map(|v| [v.position().x, v.position().y, 0.0])
        .collect();
    let tris: Vec<[u32; 3]> = dt
        .inner_faces()
        .map(|f| f.vertices().map(|v| v.fix().index() as u32))
        .collect();
    if tris.is_empty() {
        return None;
    }
    Mesh::from_triangles(pos, &tris).ok()
}

/// Builds a mesh from its source; `other` is the mesh already built (for B).
fn build(src: &Source, other: Option<&Mesh>) -> Option<Mesh> {
    match src {
        Source::Grid { log2, points } => {
            let k = grid(*log2);
            let m = k as u8 + 1;
            let p: Vec<[f64; 2]> = points
                .iter()
                .map(|&(x, y)| [f64::from(x % m) / k, f64::from(y % m) / k])
                .collect();
            delaunay(&p)
        }
        Source::Gen {
            n,
            seed,
            log2,
            relation,
            fraction,
        } => {
            let fraction = f64::from(*fraction) / 255.0;
            let relation = match (relation % 3, other) {
                (1, Some(o)) => Relation::ShareVertices { other: o, fraction },
                (2, Some(o)) => Relation::ShareEdges { other: o, fraction },
                _ => Relation::None,
            };
            let snap = (*log2 < 6).then(|| 1u32 << (log2 + 1));
            gen::plane(usize::from(*n % 64), *seed, &GenOptions { snap, relation }).ok()
        }
        Source::Same => other.cloned(),
        Source::Refine => gen::refine_plane(other?).ok(),
        Source::Turn(t) => {
            let o = other?;
            let mut pos = o.positions.values().to_vec();
            for _ in 0..t % 4 {
                for p in pos.iter_mut() {
                    // Exact on these grids: 1 − y is a multiple of the grid spacing.
                    *p = [1.0 - p[1], p[0], 0.0];
                }
            }
            Mesh::from_triangles(pos, &o.topology.triangles()).ok()
        }
        Source::Raw { points, triangles } => {
            if points.is_empty() {
                return None;
            }
            let pos: Vec<[f64; 3]> = points
                .iter()
                .take(32)
                .map(|&(x, y)| [f64::from(x % 9) / 8.0, f64::from(y % 9) / 8.0, 0.0])
                .collect();
            let n = pos.len() as u32;
            let tris: Vec<[u32; 3]> = triangles
                .iter()
                .take(48)
                .map(|&(a, b, c)| [u32::from(a) % n, u32::from(b) % n, u32::from(c) % n])
                .collect();
            Mesh::from_triangles(pos, &tris).ok()
        }
    }
}

fn pair(input: &Input) -> Option<(Mesh, Mesh)> {
    let a = build(&input.a, None)?;
    let b = build(&input.b, Some(&a))?;
    let b = match input.nudge {
        Some((v, x, y)) => {
            let mut pos = b.positions.values().to_vec();
            let i = usize::from(v) % pos.len();
            pos[i] = [f64::from(x % 9) / 8.0, f64::from(y % 9) / 8.0, 0.0];
            Mesh::from_triangles(pos, &b.topology.triangles()).ok()?
        }
        None => b,
    };
    Some((a, b))
}

impl std::fmt::Debug for Input {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match pair(self) {
            Some((a, b)) => write!(f, "let a = {};\nlet b = {};", constructor(&a), constructor(&b)),
            None => write!(f, "(no pair: sources {:?} / {:?})", self.a, self.b),
        }
    }
}

fuzz_target!(|input: Input| {
    let Some((a, b)) = pair(&input) else { return };
    let valid = gen::check_plane(&a).is_ok() && gen::check_plane(&b).is_ok();
    let ab = overlay_plane(&a, &b);
    let ba = overlay_plane(&b, &a);
    match (&ab, &ba) {
        (Ok(o), Ok(r)) => {
            let t = &o.topology;
            if let Err(e) = t.validate() {
                panic!("invalid overlay topology: {e}");
            }
            let c = t.component_count() as i64;
            let (v, e, f) = (
                o.stats.vertices as i64,
                o.stats.edges as i64,
                o.stats.faces as i64,
            );
            assert_eq!(v, t.vertex_count() as i64);
            assert_eq!(e, t.edge_count() as i64);
            assert_eq!(v - e + f, 1 + c, "Euler in the plane");
            let counts = |o: &shapespace::overlay::Overlay| {
                (o.stats.vertices, o.stats.edges, o.stats.faces, o.stats.crossings)
            };
            assert_eq!(counts(o), counts(r), "overlay(A, B) and overlay(B, A) differ");
            assert!(
                t.halfedges().all(|h| !t.is_boundary_halfedge(h)),
                "every half-edge has a face"
            );
            assert_eq!(
                o.hole.is_some(),
                c == 2,
                "a face with a hole iff the inputs do not touch"
            );
            assert_eq!(o.bounded_faces().count() + 1, o.stats.faces);
            // The common mesh exists (pinches are split) unless nothing is in common.
            match o.common_mesh() {
                Ok(m) => {
                    if let Err(e) = m.topology.validate() {
                        panic!("invalid common mesh: {e}");
                    }
                }
                Err(e) => assert_eq!(e, OverlayError::NothingInCommon, "common mesh: {e}"),
            }
            let crossings = o.provenance.values().iter().filter(|p| p.is_crossing()).count();
            assert_eq!(crossings, o.stats.crossings);
        }
        (Err(x), Err(y)) => {
            assert!(!valid, "valid embeddings rejected: {x} / {y}");
        }
        (x, y) => panic!(
            "overlay(A, B) and overlay(B, A) disagree on success: {:?} / {:?}",
            x.as_ref().err(),
            y.as_ref().err()
        ),
    }
});
