//! Fuzzes the `simplify` sphere embedding on meshes built from bytes: seeded random
//! Delaunay spheres (any vertex count from the tetrahedron up), whose positions are then
//! snapped to a coarse integer grid (duplicate points, zero-area faces, folds everywhere:
//! the 3-D geometry only steers the collapses and the weights, never the validity) or
//! scaled by an extreme power of two, and arbitrary triangle lists over a few vertices
//! (mostly not spheres).
//!
//! Invariants: no panic; a mesh that is not a closed genus-0 triangle mesh is refused with
//! a topology error; on a closed genus-0 mesh `simplify` succeeds (the construction is
//! valid by theorem), its result passes the exact `check_sphere`, every direction is
//! finite, and the report counts one collapse per vertex beyond four.
#![no_main]

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use shapespace::gen;
use shapespace::mesh::Mesh;
use shapespace::embed::check_sphere;
use shapespace::param::sphere::{embed_sphere, SphereError, SphereMap, SphereMethod, SphereOptions};
use shapespace::param::TopologySummary;

#[derive(Arbitrary, Debug)]
enum Source {
    Sphere {
        /// Vertex count 4..=259.
        n: u8,
        seed: u64,
        /// Snap positions to multiples of 2^-k (k = 0..=3) after the triangulation.
        snap: Option<u8>,
        /// Scale positions by 2^(e − 128).
        scale: Option<u8>,
    },
    Raw {
        points: Vec<(i8, i8, i8)>,
        triangles: Vec<(u8, u8, u8)>,
    },
}

fuzz_target!(|source: Source| {
    let mesh = match &source {
        Source::Sphere { n, seed, snap, scale } => {
            let Ok(mut mesh) = gen::random_sphere(4 + usize::from(*n), *seed) else {
                return;
            };
            if let Some(k) = snap {
                let grid = f64::from(1u32 << (k % 4));
                for p in mesh.positions.values_mut() {
                    *p = p.map(|x| (x * grid).round() / grid);
                }
            }
            if let Some(e) = scale {
                let s = 2f64.powi(i32::from(*e) - 128);
                for p in mesh.positions.values_mut() {
                    *p = p.map(|x| x * s);
                }
            }
            mesh
        }
        Source::Raw { points, triangles } => {
            if points.len() < 4 || points.len() > 64 || triangles.len() > 128 {
                return;
            }
            let pos = points
                .iter()
                .map(|&(x, y, z)| [f64::from(x), f64::from(y), f64::from(z)])
                .collect();
            let n = points.len() as u8;
            let tris: Vec<[u32; 3]> = triangles
                .iter()
                .map(|&(a, b, c)| [a % n, b % n, c % n].map(u32::from))
                .collect();
            let Ok(mesh) = Mesh::from_triangles(pos, &tris) else {
                return;
            };
            mesh
        }
    };
    let sphere = TopologySummary::of(&mesh.topology).is_sphere() && mesh.topology.is_triangle_mesh();
    let result = embed_sphere(&mesh, SphereMethod::Simplify, &SphereOptions::default(), &mut |_, _| {});
    let emb = match result {
        Ok(emb) => emb,
        Err(SphereError::Param(_)) if !sphere => return,
        Err(e) => panic!("simplify failed on a closed genus-0 mesh ({sphere}): {e}"),
    };
    assert!(sphere, "embedded a mesh that is not a closed genus-0 triangle mesh");
    if let Err(e) = check_sphere(&mesh.topology, emb.embedding.directions()) {
        panic!("simplify returned a non-embedding: {e}");
    }
    assert!(emb
        .embedding
        .directions()
        .values()
        .iter()
        .all(|d| d.iter().all(|c| c.is_finite())));
    let SphereMap::Simplified { report } = emb.map else {
        panic!("map {:?}", emb.map);
    };
    assert_eq!(report.collapses, mesh.topology.vertex_count() - 4);
});
