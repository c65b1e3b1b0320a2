//! `bvh` on the horse (`../shared/data/meshes/horse.obj`, 97k faces, or the file named by
//! `SHAPESPACE_SHARED_MESHES`): building the hierarchy, closest-point queries (1000
//! seeded points in the box, and 1000 near the surface, per iteration), and the exact self-intersection count. Run
//! with `cargo bench --bench bvh -- --warm-up-time 1 --measurement-time 3`.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use shapespace::bvh::TriangleBvh;
use shapespace::mesh::io;
use std::hint::black_box;
use std::path::PathBuf;

/// As the `shapespace` command: large blocks in transparent huge pages.
#[global_allocator]
static ALLOCATOR: shapespace::alloc::HugePages = shapespace::alloc::HugePages;

fn horse_path() -> Option<PathBuf> {
    let beside = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data/meshes/horse.obj");
    let named = std::env::var_os("SHAPESPACE_SHARED_MESHES").map(|d| PathBuf::from(d).join("horse.obj"));
    [Some(beside), named].into_iter().flatten().find(|p| p.is_file())
}

fn bench(c: &mut Criterion) {
    let Some(path) = horse_path() else {
        eprintln!("skipped: horse.obj not found");
        return;
    };
    let horse = io::load(&path).expect("horse");
    let mut group = c.benchmark_group("bvh_horse");
    group.sample_size(10);
    group.bench_function("build", |b| {
        b.iter(|| TriangleBvh::new(black_box(&horse.topology), &horse.positions).expect("bvh"))
    });
    let tree = TriangleBvh::new(&horse.topology, &horse.positions).expect("bvh");
    let (lo, hi) = tree.bounding_box();
    let mut rng = ChaCha8Rng::seed_from_u64(1);
    let queries: Vec<[f64; 3]> = (0..1000)
        .map(|_| [0, 1, 2].map(|i| rng.random_range(lo[i]..=hi[i])))
        .collect();
    group.throughput(Throughput::Elements(queries.len() as u64));
    group.bench_function("closest_point_1000", |b| {
        b.iter(|| {
            queries
                .iter()
                .map(|&p| tree.closest_point(p).expect("query").distance)
                .fold(0.0f64, f64::max)
        })
    });
    // Near the surface, as Hausdorff sampling asks: vertices moved by up to 0.1 % of the
    // box diagonal.
    let diagonal = (0..3).map(|i| (hi[i] - lo[i]).powi(2)).sum::<f64>().sqrt();
    let near: Vec<[f64; 3]> = horse
        .positions
        .values()
        .iter()
        .step_by(48)
        .take(1000)
        .map(|p| p.map(|x| x + rng.random_range(-1e-3..=1e-3) * diagonal))
        .collect();
    group.throughput(Throughput::Elements(near.len() as u64));
    group.bench_function("closest_point_near_surface", |b| {
        b.iter(|| {
            near.iter()
                .map(|&p| tree.closest_point(p).expect("query").distance)
                .fold(0.0f64, f64::max)
        })
    });
    group.throughput(Throughput::Elements(horse.topology.face_count() as u64));
    group.bench_function("self_intersections", |b| {
        b.iter(|| black_box(&tree).self_intersections().pairs.len())
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
