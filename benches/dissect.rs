//! Dissection and per-frame cost against polygon size (issue 18, item 7).
//!
//! `cargo bench --bench dissect` first prints a table from its own timing (the fastest
//! of three runs, polygons generated outside the timed region): per class pair and size
//! n, the Steiner vertices as constructed and after reduction, the seconds of the
//! dissection (boundaries, triangulation, overlay, exact check), of the improvement, of
//! preparing `arap-symmetric` (factoring once) and of one frame of each path. Criterion
//! then measures the dissection and one `arap-symmetric` frame.
//! `SHAPESPACE_BENCH_TABLE_ONLY=1` skips criterion.

use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use shapespace::dissect::shapes::{polygon, Shape};
use shapespace::dissect::{
    compatible_triangulation, improve, Correspondence, ImproveOptions, Path2d, PathKind, Polygon,
};
use shapespace::mesh::Input;

#[global_allocator]
static ALLOCATOR: shapespace::alloc::HugePages = shapespace::alloc::HugePages;

const SIZES: [usize; 3] = [100, 1_000, 10_000];
const PAIRS: [(Shape, Shape); 3] = [
    (Shape::Star, Shape::Star),
    (Shape::Star, Shape::Spiral),
    (Shape::Spiral, Shape::Comb),
];

fn pair(sa: Shape, sb: Shape, n: usize) -> (Polygon, Polygon, Correspondence) {
    let a = Polygon::new(polygon(sa, n, 1), Input::A).expect("generated A");
    let b = Polygon::new(polygon(sb, n, 2), Input::B).expect("generated B");
    let corr = if a.len() == b.len() {
        Correspondence::Offset(0)
    } else {
        Correspondence::Pairs(vec![(0, 0)])
    };
    (a, b, corr)
}

fn best<T>(mut f: impl FnMut() -> T) -> (T, f64) {
    let mut out = None;
    let mut secs = f64::INFINITY;
    for _ in 0..3 {
        let t = Instant::now();
        let r = f();
        secs = secs.min(t.elapsed().as_secs_f64());
        out = Some(r);
    }
    (out.expect("ran"), secs)
}

fn table() {
    println!("pair            n  steiner  reduced  dissect_s (tri/overlay/check)  improve_s  arap_prep_s  frame_s(lin/intr/arap)");
    for (sa, sb) in PAIRS {
        for n in SIZES
            .into_iter()
            .filter(|&n| std::env::var("SHAPESPACE_BENCH_N").map_or(true, |v| v == n.to_string()))
        {
            let (a, b, corr) = pair(sa, sb, n);
            let (d, ds) = best(|| compatible_triangulation(&a, &b, &corr).expect("dissect"));
            let ((imp, _), is) = best(|| improve(&d, &ImproveOptions::default()).expect("improve"));
            let (_, ps) = best(|| Path2d::new(&imp, PathKind::ArapSymmetric).expect("arap"));
            let frame = |k| {
                let p = Path2d::new(&imp, k).expect("path");
                best(|| p.frame(0.5).expect("frame")).1
            };
            println!(
                "{:<6}{:<7}{:>6}{:>9}{:>9}{:>11.4} ({:.3}/{:.3}/{:.3}){:>11.4}{:>13.4}  {:.4}/{:.4}/{:.4}",
                sa.name(),
                sb.name(),
                n,
                d.steiner(),
                imp.steiner(),
                ds,
                d.stats.seconds_triangulate,
                d.stats.seconds_overlay,
                d.stats.seconds_check,
                is,
                ps,
                frame(PathKind::Linear),
                frame(PathKind::Intrinsic),
                frame(PathKind::ArapSymmetric)
            );
        }
    }
}

fn bench(c: &mut Criterion) {
    table();
    if std::env::var_os("SHAPESPACE_BENCH_TABLE_ONLY").is_some() {
        return;
    }
    let mut g = c.benchmark_group("dissect");
    g.sample_size(10)
        .warm_up_time(Duration::from_secs(1))
        .measurement_time(Duration::from_secs(3));
    for n in SIZES {
        let (a, b, corr) = pair(Shape::Star, Shape::Spiral, n);
        g.bench_with_input(BenchmarkId::new("star-spiral", n), &n, |bch, _| {
            bch.iter(|| compatible_triangulation(&a, &b, &corr).expect("dissect"))
        });
        let d = compatible_triangulation(&a, &b, &corr).expect("dissect");
        let p = Path2d::new(&d, PathKind::ArapSymmetric).expect("arap");
        g.bench_with_input(BenchmarkId::new("arap-frame", n), &n, |bch, _| {
            bch.iter(|| p.frame(0.5).expect("frame"))
        });
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
