//! Shape spaces: synthesis per shape (memory-bound; throughput is the bytes of the bases
//! read, n·V·24, so criterion prints GB/s), analysis per shape once factored, and the
//! factoring itself, on the face poses (9 × 29,299 vertices) and on a generated
//! 40,962-vertex sphere with 4 random bases; non-linear synthesis on the face poses. Run
//! with `cargo bench --bench space -- --warm-up-time 1 --measurement-time 3`.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use shapespace::mesh::{ShapeSet, VertexData};
use shapespace::space::{NonLinear, Origin, Space};
use std::hint::black_box;

/// As the `shapespace` command: large blocks in transparent huge pages.
#[global_allocator]
static ALLOCATOR: shapespace::alloc::HugePages = shapespace::alloc::HugePages;

fn face_poses() -> Option<Space> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../shared/data/anim/face-poses");
    let dir = if dir.exists() {
        dir
    } else {
        PathBuf::from("/work/shared/data/anim/face-poses")
    };
    let mut paths: Vec<PathBuf> = std::fs::read_dir(&dir)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "obj"))
        .collect();
    paths.sort();
    Space::from_same_connectivity(&paths).ok()
}

/// A 40,962-vertex sphere (the vertex count of an icosahedron refined six times) with
/// `n` random smooth deformations.
fn sphere(n: usize) -> Space {
    let mesh = shapespace::gen::random_sphere(40_962, 1).expect("sphere");
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let geometries = (0..n)
        .map(|_| {
            let s: [f64; 3] = std::array::from_fn(|_| rng.random_range(0.5..1.5));
            VertexData::from_vec(
                mesh.positions
                    .values()
                    .iter()
                    .map(|p| std::array::from_fn(|k| s[k] * p[k] + 0.01 * rng.random_range(-1.0..1.0)))
                    .collect(),
            )
        })
        .collect();
    Space::new(
        ShapeSet::unnamed(Arc::new(mesh.topology), geometries).expect("set"),
        Origin::SameConnectivity,
    )
}

fn bench_space(c: &mut Criterion, label: &str, space: &Space) {
    let n = space.base_count();
    let v = space.vertex_count();
    let w: Vec<f64> = (0..n)
        .map(|i| if i == 0 { 1.0 - 0.1 * (n - 1) as f64 } else { 0.1 })
        .collect();
    let mut out = vec![[0.0; 3]; v];
    let mut g = c.benchmark_group(format!("space/{label}"));
    g.throughput(Throughput::Bytes((n * v * 24) as u64));
    g.bench_function("synthesize", |b| {
        b.iter(|| space.synthesize_into(black_box(&w), &mut out).expect("synthesis"))
    });
    g.throughput(Throughput::Elements(1));
    g.sample_size(10);
    g.bench_function("factor analysis", |b| {
        b.iter(|| space.analysis().expect("analysis"))
    });
    g.sample_size(30);
    let analysis = space.analysis().expect("analysis");
    let shape = space.synthesize(&w).expect("synthesis");
    g.bench_function("analyze (affine)", |b| {
        b.iter(|| analysis.weights(black_box(&shape)).expect("fit"))
    });
    g.bench_function("analyze (general)", |b| {
        b.iter(|| analysis.general_weights(black_box(&shape)).expect("fit"))
    });
    g.finish();
}

fn benches(c: &mut Criterion) {
    if let Some(space) = face_poses() {
        bench_space(c, "face-poses 9x29299", &space);
        let nl = NonLinear::new(&space).expect("non-linear");
        let w = [0.2, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1, 0.1];
        let mut out = vec![[0.0; 3]; space.vertex_count()];
        let mut g = c.benchmark_group("space/face-poses 9x29299");
        g.sample_size(10);
        g.bench_function("synthesize (non-linear)", |b| {
            b.iter(|| nl.synthesize_into(black_box(&w), &mut out).expect("synthesis"))
        });
        g.finish();
    }
    bench_space(c, "sphere 4x40962", &sphere(4));
}

criterion_group!(space, benches);
criterion_main!(space);
