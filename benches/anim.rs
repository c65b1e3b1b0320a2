//! Animation compression: compress and decompress of the shared sequences (frames read
//! once, outside the timing), one-frame decode of a 100k-vertex × 32-basis stream, and
//! compress of a generated 100k-vertex × 200-frame animation. Run with
//! `cargo bench --bench anim -- --warm-up-time 1 --measurement-time 3`; memory is
//! measured on the CLI (`/usr/bin/time -v shapespace anim compress …`).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use criterion::{criterion_group, criterion_main, BatchSize, Criterion};
use shapespace::anim::pca::Layout;
use shapespace::anim::quantize::{QuantBasis, Quantized};
use shapespace::anim::{compress, decompress, read_frames, Options, Quality};
use shapespace::mesh::{ShapeSet, Topology, VertexData};
use std::hint::black_box;

/// As the `shapespace` command: large blocks in transparent huge pages.
#[global_allocator]
static ALLOCATOR: shapespace::alloc::HugePages = shapespace::alloc::HugePages;

fn shared(name: &str) -> Option<ShapeSet> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../shared/data/anim")
        .join(name);
    let dir = if dir.exists() {
        dir
    } else {
        PathBuf::from("/work/shared/data/anim").join(name)
    };
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .collect();
    paths.sort();
    read_frames(&paths).ok()
}

/// A `w × h` grid topology.
fn grid(w: usize, h: usize) -> Topology {
    let mut tris = Vec::with_capacity(2 * w * h);
    for j in 0..h - 1 {
        for i in 0..w - 1 {
            let a = (j * w + i) as u32;
            tris.push([a, a + 1, a + w as u32 + 1]);
            tris.push([a, a + w as u32 + 1, a + w as u32]);
        }
    }
    Topology::from_triangles(w * h, &tris).expect("grid")
}

/// A 400 × 250 grid (100k vertices) waving for `frames` frames.
fn generated(frames: usize) -> ShapeSet {
    let (w, h) = (400, 250);
    let topo = Arc::new(grid(w, h));
    let geoms = (0..frames)
        .map(|t| {
            let s = t as f64 * 0.05;
            VertexData::from_vec(
                (0..w * h)
                    .map(|k| {
                        let (x, y) = ((k % w) as f64 * 0.01, (k / w) as f64 * 0.01);
                        [
                            x,
                            y,
                            0.1 * (6.0 * x + s).sin() * (4.0 * y - s).cos()
                                + 0.02 * (20.0 * x * y + 3.0 * s).sin(),
                        ]
                    })
                    .collect(),
            )
        })
        .collect();
    ShapeSet::unnamed(topo, geoms).expect("set")
}

fn sequences(c: &mut Criterion) {
    let mut g = c.benchmark_group("anim");
    g.sample_size(10);
    for name in ["chicken-crossing", "elastic-cow", "horse-gallop"] {
        let Some(set) = shared(name) else {
            eprintln!("skipped {name}: ../shared/data/anim/{name} not found");
            continue;
        };
        for (label, quality) in [("kg1", Quality::KgError(1.0)), ("bits10", Quality::Bits(10))] {
            let opts = Options {
                quality,
                ..Options::default()
            };
            g.bench_function(format!("compress/{name}/{label}"), |b| {
                b.iter(|| compress(black_box(&set), &opts))
            });
            let bytes = compress(&set, &opts).expect("compress").bytes;
            g.bench_function(format!("decompress/{name}/{label}"), |b| {
                b.iter(|| decompress(black_box(&bytes), None))
            });
        }
    }
    g.finish();
}

fn one_frame(c: &mut Criterion) {
    // A stream of 100k vertices, 200 frames and 32 trajectory bases of arbitrary values.
    let (v, f, k) = (100_000usize, 200usize, 32usize);
    let mut state = 1u64;
    let mut next = move |m: i64| {
        state = state.wrapping_mul(6364136223846793005).wrapping_add(1);
        ((state >> 33) as i64 % (2 * m + 1)) - m
    };
    let q = Quantized {
        layout: Layout::Trajectories,
        frames: f,
        vertices: v,
        step: 1e-3,
        maps: Vec::new(),
        mean: (0..3 * f).map(|_| next(1000)).collect(),
        bases: (0..k)
            .map(|j| QuantBasis {
                sigma: 100.0 / (j + 1) as f64,
                u: (0..v).map(|_| next(500)).collect(),
                w: (0..3 * f).map(|_| next(500)).collect(),
            })
            .collect(),
    };
    let model = q.model(k);
    let mut g = c.benchmark_group("anim");
    g.bench_function("frame/100k-vertices/32-bases", |b| {
        b.iter(|| model.frame(black_box(77)))
    });
    g.finish();
}

fn large(c: &mut Criterion) {
    let mut g = c.benchmark_group("anim");
    g.sample_size(10);
    g.bench_function("compress/generated-100k-x-200/bits10", |b| {
        b.iter_batched(
            || generated(200),
            |set| {
                compress(
                    &set,
                    &Options {
                        quality: Quality::Bits(10),
                        ..Options::default()
                    },
                )
            },
            BatchSize::PerIteration,
        )
    });
    g.finish();
}

criterion_group!(benches, one_frame, sequences, large);
criterion_main!(benches);
