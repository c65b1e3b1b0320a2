//! A glyph sheet for 1,000 rows (target: under 1 s once the space is built): a synthetic
//! 1,000 × 6 table (seeded uniform values), 8 examples, the affine and the thin-plate map, and four bases of a
//! 5,000-vertex `gen` sphere on one topology (round, stretched, squashed, bumpy). Parts
//! are timed apart: the map (fit + all weights), the sheet (synthesis + rendering of
//! 1,000 cells of 64 × 64 pixels, 2 × 2 supersampling, labels) and the whole.
//! Run with `cargo bench --bench glyph -- --warm-up-time 1 --measurement-time 5`.

use criterion::{criterion_group, criterion_main, Criterion};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use shapespace::gen::{sphere, GenOptions};
use shapespace::glyph::{self, Examples, Kernel, Map, SheetOptions, Table};
use shapespace::mesh::ShapeSet;
use std::hint::black_box;

/// As the `shapespace` command: large blocks in transparent huge pages.
#[global_allocator]
static ALLOCATOR: shapespace::alloc::HugePages = shapespace::alloc::HugePages;

const ROWS: usize = 1000;
const COLUMNS: usize = 6;

fn bases(n: usize) -> ShapeSet {
    let s = sphere(n, 11, &GenOptions::default()).expect("sphere");
    let p = s.positions.clone();
    let long = p.map(|q| [1.8 * q[0], q[1], q[2]]);
    let flat = p.map(|q| [q[0], 0.4 * q[1], q[2]]);
    let bumpy = p.map(|q| {
        let r = 1.0 + 0.25 * (4.0 * q[0]).sin() * (4.0 * q[2]).cos();
        [r * q[0], r * q[1], r * q[2]]
    });
    ShapeSet::unnamed(s.topology, vec![p, long, flat, bumpy]).expect("one topology")
}

fn table() -> Table {
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let labels = (0..ROWS).map(|i| format!("item {i}")).collect();
    let columns = (0..COLUMNS).map(|c| format!("c{c}")).collect();
    let values = (0..ROWS * COLUMNS)
        .map(|i| rng.random_range(0.0..1.0) * (1 + i % COLUMNS) as f64)
        .collect();
    Table::from_rows(labels, columns, values).expect("table")
}

fn examples(t: &Table) -> Examples {
    let pairs = (0..8)
        .map(|j| {
            let mut w = vec![0.0; 4];
            w[j % 4] = 1.0;
            w[(j + 1) % 4] = 0.25 * (j / 4) as f64;
            (t.labels()[j * 97].clone(), w)
        })
        .collect();
    Examples::new(t, 4, pairs).expect("examples")
}

fn bench(c: &mut Criterion) {
    let shapes = bases(5000);
    let t = table();
    let ex = examples(&t);
    let mut options = SheetOptions::default();
    options.render.width = 64;
    options.render.height = 64;
    let labels = t.labels().to_vec();
    eprintln!(
        "{} rows, {} bases of {} vertices / {} faces",
        ROWS,
        shapes.len(),
        shapes.vertex_count(),
        shapes.topology().face_count()
    );
    let mut group = c.benchmark_group("glyph_1000");
    group.sample_size(10);
    group.bench_function("map_affine", |b| {
        b.iter(|| Map::affine(black_box(&t), &ex).expect("map").all_weights())
    });
    group.bench_function("map_thin_plate", |b| {
        b.iter(|| {
            Map::rbf(black_box(&t), &ex, Kernel::ThinPlate)
                .expect("map")
                .all_weights()
        })
    });
    let weights = Map::rbf(&t, &ex, Kernel::ThinPlate).expect("map").all_weights();
    group.bench_function("sheet", |b| {
        b.iter(|| glyph::sheet(&shapes, black_box(&weights), &labels, &options).expect("sheet"))
    });
    group.bench_function("map_and_sheet", |b| {
        b.iter(|| {
            let w = Map::rbf(black_box(&t), &ex, Kernel::ThinPlate)
                .expect("map")
                .all_weights();
            glyph::sheet(&shapes, &w, &labels, &options).expect("sheet")
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
