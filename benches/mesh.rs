//! Topology construction and queries on a generated 1M-triangle grid.
//!
//! Run with `cargo bench --bench mesh`. The grid is 1000 × 500 squares, each split along
//! a diagonal chosen by a seeded generator, so the figure is reproducible.

use criterion::{criterion_group, criterion_main, Criterion};
use rand::{Rng, SeedableRng};
use shapespace::mesh::{MeshInfo, Topology};
use std::hint::black_box;
use std::time::Duration;

/// As the `shapespace` command: large blocks in transparent huge pages.
#[global_allocator]
static ALLOCATOR: shapespace::alloc::HugePages = shapespace::alloc::HugePages;

/// `w × h` squares with seeded random diagonals: (vertex count, 2wh triangles).
fn grid(w: usize, h: usize, seed: u64) -> (usize, Vec<[u32; 3]>) {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let id = |i: usize, j: usize| (j * (w + 1) + i) as u32;
    let mut tris = Vec::with_capacity(2 * w * h);
    for j in 0..h {
        for i in 0..w {
            let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
            if rng.random::<bool>() {
                tris.push([a, b, c]);
                tris.push([a, c, d]);
            } else {
                tris.push([a, b, d]);
                tris.push([b, c, d]);
            }
        }
    }
    ((w + 1) * (h + 1), tris)
}

fn mesh_benches(c: &mut Criterion) {
    let (n, tris) = grid(1000, 500, 7);
    assert_eq!(tris.len(), 1_000_000);
    let mut g = c.benchmark_group("topology_1M_faces");
    g.sample_size(10).measurement_time(Duration::from_secs(8));
    g.bench_function("from_triangles", |b| {
        b.iter(|| Topology::from_triangles(black_box(n), black_box(&tris)))
    });
    let t = match Topology::from_triangles(n, &tris) {
        Ok(t) => t,
        Err(e) => panic!("generated grid rejected: {e}"),
    };
    g.bench_function("info", |b| b.iter(|| MeshInfo::of(black_box(&t))));
    g.bench_function("validate", |b| b.iter(|| black_box(&t).validate()));
    g.finish();
}

criterion_group!(benches, mesh_benches);
criterion_main!(benches);
