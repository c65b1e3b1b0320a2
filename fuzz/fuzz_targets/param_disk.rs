//! Fuzzes the disk parameterization on meshes built from bytes: jittered, bumped grid
//! disks (optionally with one vertex moved anywhere on a small integer grid, often making
//! triangles degenerate), and arbitrary triangles over integer points (mostly not disks),
//! under every weight, spacing and flip policy.
//!
//! Invariants: no panic; on success every coordinate is finite, the boundary loop lies on
//! the unit circle, `flipped` is exactly the set of faces that are not positively oriented
//! (the exact `orient2d`), it is empty unless the policy keeps folds, and without folds
//! the result passes the exact `check_disk`. Unmoved grid disks under Tutte or mean value
//! weights (embeddings by theorem) must succeed without folds.
#![no_main]

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use shapespace::gen::grid_disk;
use shapespace::kernel::plane::orient2d;
use shapespace::kernel::Sign;
use shapespace::mesh::{FaceId, Mesh};
use shapespace::embed::check_disk;
use shapespace::param::{parameterize_disk, DiskOptions, FlipPolicy, Spacing, Weights};

#[derive(Arbitrary, Debug)]
enum Source {
    Grid {
        /// Radius 1..=6.
        radius: u8,
        seed: u64,
        /// Jitter in 1/256ths of the grid step (below 1, so the grid stays an embedding).
        jitter: u8,
        bump: (u8, u8, u8),
        shuffle: bool,
        /// Move vertex `.0` (mod count) to the integer point (`.1`, `.2`, `.3`).
        moved: Option<(u16, i8, i8, i8)>,
    },
    Raw {
        points: Vec<(i8, i8, i8)>,
        triangles: Vec<(u8, u8, u8)>,
    },
}

#[derive(Arbitrary, Debug)]
struct Input {
    source: Source,
    weights: u8,
    chord: bool,
    policy: u8,
}

fuzz_target!(|input: Input| {
    let (mesh, by_theorem) = match &input.source {
        Source::Grid {
            radius,
            seed,
            jitter,
            bump,
            shuffle,
            moved,
        } => {
            let bump = [
                f64::from(bump.0) / 64.0,
                1.0 + f64::from(bump.1) / 16.0,
                1.0 + f64::from(bump.2) / 16.0,
            ];
            let Ok(mut m) = grid_disk(
                1 + i64::from(radius % 6),
                *seed,
                f64::from(*jitter) / 256.0,
                bump,
                *shuffle,
            ) else {
                return;
            };
            if let Some((v, x, y, z)) = moved {
                let n = m.positions.len();
                m.positions.values_mut()[usize::from(*v) % n] = [f64::from(*x), f64::from(*y), f64::from(*z)];
            }
            (m, moved.is_none())
        }
        Source::Raw { points, triangles } => {
            let p: Vec<[f64; 3]> = points
                .iter()
                .take(64)
                .map(|&(x, y, z)| [f64::from(x), f64::from(y), f64::from(z)])
                .collect();
            let t: Vec<[u32; 3]> = triangles
                .iter()
                .take(96)
                .map(|&(a, b, c)| [a, b, c].map(u32::from))
                .collect();
            let Ok(m) = Mesh::from_triangles(p, &t) else {
                return;
            };
            (m, false)
        }
    };
    let weights = [Weights::Uniform, Weights::MeanValue, Weights::Cotangent][usize::from(input.weights % 3)];
    let on_flip = [
        FlipPolicy::Error,
        FlipPolicy::FallBackToMeanValue,
        FlipPolicy::Keep,
    ][usize::from(input.policy % 3)];
    let opts = DiskOptions {
        weights,
        spacing: if input.chord {
            Spacing::Chord
        } else {
            Spacing::Uniform
        },
        on_flip,
    };
    let result = parameterize_disk(&mesh, &opts);
    let must_embed = by_theorem && weights != Weights::Cotangent;
    let param = match result {
        Ok(p) => p,
        Err(e) if must_embed => panic!("a grid disk under {weights:?} failed: {e}"),
        Err(_) => return,
    };
    let topo = &mesh.topology;
    assert!(param
        .uv
        .values()
        .iter()
        .all(|p| p[0].is_finite() && p[1].is_finite()));
    for &v in &param.boundary {
        let [u, w] = param.uv[v];
        assert!(
            (u.hypot(w) - 1.0).abs() < 1e-12,
            "boundary vertex {v:?} off the circle"
        );
    }
    let folded: Vec<FaceId> = topo
        .faces()
        .filter(|&f| {
            let [a, b, c] = topo.triangle(f);
            orient2d(param.uv[a], param.uv[b], param.uv[c]) != Sign::Positive
        })
        .collect();
    assert_eq!(param.flipped, folded, "`flipped` is not the set of folded faces");
    if on_flip != FlipPolicy::Keep || must_embed {
        assert!(
            folded.is_empty(),
            "{} folded faces under {on_flip:?}",
            folded.len()
        );
    }
    if folded.is_empty() {
        if let Err(e) = check_disk(topo, &param.uv) {
            panic!("no folded face, yet not an embedding: {e}");
        }
    }
});
