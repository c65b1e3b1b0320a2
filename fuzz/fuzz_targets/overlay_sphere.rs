//! Fuzzes the spherical overlay on pairs built from bytes, with directions that have
//! small integer coordinates so that shared directions, vertices on arcs, overlapping
//! arcs and many arcs through one point are frequent.
//!
//! Each mesh is either the convex hull of integer directions in [−3, 3]³
//! (`align::hull::convex_hull`, exact), a seeded generator mesh (snapped, sharing
//! vertices or edges with the other), a derived mesh (identical, exact refinement, one of
//! the 24 rotations of the cube, which permute and negate coordinates exactly), or raw
//! triangles over integer directions (mostly not embeddings). A vertex may then be moved
//! to another integer direction. Invariants: no panic; the overlay succeeds exactly when
//! both inputs pass the exact `gen::check_sphere` (an embedding test that is complete);
//! on success the topology validates, V − E + F = 2, and overlay(B, A) has the same
//! counts. `Debug` of the input prints both meshes as Rust constructors.
#![no_main]

#[path = "shared/mod.rs"]
mod shared;

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use shapespace::align::hull::convex_hull;
use shapespace::gen::{self, GenOptions, Relation};
use shapespace::mesh::Mesh;
use shapespace::overlay::overlay_sphere;
use shared::constructor;

#[derive(Arbitrary, Debug, Clone)]
enum Source {
    /// Convex hull of integer directions (each coordinate mod 7, minus 3).
    Grid { points: Vec<(u8, u8, u8)> },
    /// `gen::sphere(n, seed)` snapped to 1/2^k (or not), optionally related to the other.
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
    /// The other mesh under rotation number `.0 % 24` of the cube.
    Rotate(u8),
    /// Arbitrary triangles over integer directions (mostly not embeddings).
    Raw {
        points: Vec<(u8, u8, u8)>,
        triangles: Vec<(u8, u8, u8)>,
    },
}

#[derive(Arbitrary, Clone)]
struct Input {
    a: Source,
    b: Source,
    /// Move vertex `.0` of B (mod count) to the integer direction (`.1`, `.2`, `.3`).
    nudge: Option<(u8, u8, u8, u8)>,
}

fn small(c: u8) -> f64 {
    f64::from(c % 7) - 3.0
}

fn direction((x, y, z): (u8, u8, u8)) -> [f64; 3] {
    [small(x), small(y), small(z)]
}

/// Signed permutation matrices with determinant +1.
fn cube_rotation(i: u8) -> [[f64; 3]; 3] {
    let perms = [[0, 1, 2], [1, 2, 0], [2, 0, 1], [0, 2, 1], [2, 1, 0], [1, 0, 2]];
    let mut all = Vec::with_capacity(24);
    for (pi, p) in perms.iter().enumerate() {
        for signs in 0..8u32 {
            let s: [f64; 3] = [0, 1, 2].map(|k| if signs >> k & 1 == 1 { -1.0 } else { 1.0 });
            let parity = if pi < 3 { 1.0 } else { -1.0 };
            if parity * s[0] * s[1] * s[2] > 0.0 {
                let mut r = [[0.0; 3]; 3];
                for k in 0..3 {
                    r[k][p[k]] = s[k];
                }
                all.push(r);
            }
        }
    }
    all[usize::from(i) % all.len()]
}

/// The mesh of `triangles` over `points`, keeping only the vertices they use.
fn compact_mesh(points: &[[f64; 3]], triangles: &[[u32; 3]]) -> Option<Mesh> {
    let mut map = vec![u32::MAX; points.len()];
    let mut pos = Vec::new();
    let mut tris = Vec::with_capacity(triangles.len());
    for t in triangles {
        let mut out = [0u32; 3];
        for (o, &v) in out.iter_mut().zip(t) {
            let m = map.get_mut(v as usize)?;
            if *m == u32::MAX {
                *m = pos.len() as u32;
                pos.push(points[v as usize]);
            }
            *o = *m;
        }
        tris.push(out);
    }
    Mesh::from_triangles(pos, &tris).ok()
}

fn build(src: &Source, other: Option<&Mesh>) -> Option<Mesh> {
    match src {
        Source::Grid { points } => {
            let p: Vec<[f64; 3]> = points.iter().take(40).map(|&q| direction(q)).collect();
            let tris = convex_hull(&p)?;
            compact_mesh(&p, &tris)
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
            let snap = (*log2 < 4).then(|| 1u32 << log2);
            gen::sphere(usize::from(*n % 48), *seed, &GenOptions { snap, relation }).ok()
        }
        Source::Same => other.cloned(),
        Source::Refine => gen::refine_sphere(other?).ok(),
        Source::Rotate(i) => {
            let o = other?;
            let r = cube_rotation(*i);
            let pos = o
                .positions
                .map(|&p| [0, 1, 2].map(|k| r[k][0] * p[0] + r[k][1] * p[1] + r[k][2] * p[2]));
            Mesh::new(o.topology.clone(), pos).ok()
        }
        Source::Raw { points, triangles } => {
            if points.is_empty() {
                return None;
            }
            let pos: Vec<[f64; 3]> = points.iter().take(24).map(|&q| direction(q)).collect();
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
        Some((v, x, y, z)) => {
            let mut pos = b.positions.values().to_vec();
            let i = usize::from(v) % pos.len();
            pos[i] = direction((x, y, z));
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
    let valid = gen::check_sphere(&a).is_ok() && gen::check_sphere(&b).is_ok();
    let ab = overlay_sphere(&a, &b);
    let ba = overlay_sphere(&b, &a);
    match (&ab, &ba) {
        (Ok(o), Ok(r)) => {
            assert!(valid, "a non-embedding was overlaid without error");
            let t = &o.topology;
            if let Err(e) = t.validate() {
                panic!("invalid overlay topology: {e}");
            }
            let (v, e, f) = (
                o.stats.vertices as i64,
                o.stats.edges as i64,
                o.stats.faces as i64,
            );
            assert_eq!(
                (v, e, f),
                (
                    t.vertex_count() as i64,
                    t.edge_count() as i64,
                    t.face_count() as i64
                )
            );
            assert_eq!(v - e + f, 2, "Euler on the sphere");
            let counts = |o: &shapespace::overlay::Overlay| {
                (o.stats.vertices, o.stats.edges, o.stats.faces, o.stats.crossings)
            };
            assert_eq!(counts(o), counts(r), "overlay(A, B) and overlay(B, A) differ");
            let crossings = o.provenance.values().iter().filter(|p| p.is_crossing()).count();
            assert_eq!(crossings, o.stats.crossings);
        }
        (Err(x), Err(_)) => assert!(!valid, "valid embeddings rejected: {x}"),
        (x, y) => panic!(
            "overlay(A, B) and overlay(B, A) disagree on success: {:?} / {:?}",
            x.as_ref().err(),
            y.as_ref().err()
        ),
    }
});
