//! `remesh` on four shared genus-0 meshes (bunny, spot, cheburashka, fandisk from
//! `../shared/data/meshes`, or the folder named by `SHAPESPACE_MESH_DIR`): the whole build
//! (embed + align + sample) at levels 4, 5, 6, and the sampling alone on bases embedded and
//! aligned once. Before the groups, one build at level 6 prints its seconds per stage.
//! Run with `cargo bench --bench remesh -- --warm-up-time 1 --measurement-time 5`.

use criterion::{criterion_group, criterion_main, Criterion};
use shapespace::mesh::{io, Mesh};
use shapespace::remesh::{
    align_bases, refined_shapes, sample_bases, Correspondence, Refinement, RemeshOptions,
};
use std::hint::black_box;
use std::path::PathBuf;

/// As the `shapespace` command: large blocks in transparent huge pages.
#[global_allocator]
static ALLOCATOR: shapespace::alloc::HugePages = shapespace::alloc::HugePages;

const NAMES: [&str; 4] = ["bunny.off", "spot.obj", "cheburashka.off", "fandisk.off"];

fn meshes() -> Option<(Vec<Mesh>, Vec<String>)> {
    let dir = std::env::var_os("SHAPESPACE_MESH_DIR").map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data/meshes"),
        PathBuf::from,
    );
    let meshes: Option<Vec<Mesh>> = NAMES.iter().map(|n| io::load(dir.join(n)).ok()).collect();
    Some((meshes?, NAMES.iter().map(|n| n.to_string()).collect()))
}

fn bench(c: &mut Criterion) {
    let Some((meshes, names)) = meshes() else {
        eprintln!("skipped: the shared meshes were not found");
        return;
    };
    let opts = RemeshOptions::default();
    let (_, report) = refined_shapes(
        &meshes,
        &names,
        6,
        &Correspondence::Automatic,
        &opts,
        &mut |_, _, _, _| {},
    )
    .expect("level-6 build");
    eprintln!("level 6, {} vertices, seconds per stage:", report.vertices);
    for (stage, s) in &report.seconds {
        eprintln!("  {stage:?}: {s:.3}");
    }
    for b in &report.bases {
        eprintln!(
            "  {}: embed {:.3}, align {:.3}, sample {:.3} ({:.1} steps/query, {} scans)",
            b.name,
            b.seconds[0],
            b.seconds[1],
            b.seconds[2],
            b.walk.steps as f64 / b.walk.queries.max(1) as f64,
            b.walk.scans
        );
    }

    let mut group = c.benchmark_group("remesh_4_shared");
    group.sample_size(10);
    for level in [4usize, 5, 6] {
        group.bench_function(format!("build_level_{level}"), |b| {
            b.iter(|| {
                refined_shapes(
                    black_box(&meshes),
                    &names,
                    level,
                    &Correspondence::Automatic,
                    &opts,
                    &mut |_, _, _, _| {},
                )
                .expect("build")
            })
        });
    }
    let mut aligned = align_bases(
        &meshes,
        &names,
        &Correspondence::Automatic,
        &opts,
        &mut |_, _, _, _| {},
    )
    .expect("aligned");
    for level in [4usize, 5, 6] {
        let r = Refinement::level(level).expect("refinement");
        group.bench_function(format!("sample_level_{level}"), |b| {
            b.iter(|| sample_bases(black_box(&mut aligned), &r, &mut |_, _, _, _| {}).expect("sampled"))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
