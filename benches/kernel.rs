//! Throughput of the exact kernel's predicates on seeded random input, and the filter
//! failure rate (share of evaluations that needed an exact path) measured with
//! `kernel::stats` on the same input. Run: `cargo bench --bench kernel`.

use std::hint::black_box;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use shapespace::kernel::{exact, linalg, plane, space, sphere, stats, Point2, Point3};

const N: usize = 4096;

fn points3(seed: u64) -> Vec<Point3> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..N + 3)
        .map(|_| {
            [
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
                rng.random_range(-1.0..1.0),
            ]
        })
        .collect()
}

fn flat(p: Point3) -> Point2 {
    [p[0], p[1]]
}

/// Runs `f` once over the random input and prints the filter failure rate.
fn report(name: &str, f: impl Fn() -> usize) {
    let before = stats::snapshot();
    black_box(f());
    let used = stats::snapshot().since(before);
    println!(
        "filter failure rate {name}: {} / {} = {:.3e}",
        used.exact_fallbacks,
        used.calls,
        used.fallback_rate()
    );
}

fn predicates(c: &mut Criterion) {
    let p = points3(1);
    let p2: Vec<Point2> = p.iter().map(|&q| flat(q)).collect();
    // Co-circular triples (c = 3a − 2b on small integers): every call needs the exact path.
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let cocircular: Vec<[Point3; 3]> = (0..N)
        .map(|_| {
            let mut g = || [0, 1, 2].map(|_| f64::from(rng.random_range(-1000i32..1000)));
            let (a, b) = (g(), g());
            (a, b, [0, 1, 2].map(|k| 3.0 * a[k] - 2.0 * b[k]))
        })
        .map(|(a, b, c)| [a, b, c])
        .collect();

    let orient2d = || {
        (0..N)
            .filter(|&i| plane::orient2d(p2[i], p2[i + 1], p2[i + 2]).is_positive())
            .count()
    };
    let orient3d = || {
        (0..N)
            .filter(|&i| space::orient3d(p[i], p[i + 1], p[i + 2], p[i + 3]).is_positive())
            .count()
    };
    let orient = || {
        (0..N)
            .filter(|&i| sphere::orient(p[i], p[i + 1], p[i + 2]).is_positive())
            .count()
    };
    let dot = || {
        (0..N)
            .filter(|&i| sphere::dot_sign(p[i], p[i + 1]).is_positive())
            .count()
    };
    let same = || (0..N).filter(|&i| sphere::same_direction(p[i], p[i + 1])).count();
    let seg = || {
        (0..N)
            .filter(|&i| plane::segment_crossing(p2[i], p2[i + 1], p2[i + 2], p2[i + 3]).intersects())
            .count()
    };
    let arc = || {
        (0..N)
            .filter(|&i| {
                sphere::arc_crossing(p[i], p[i + 1], p[i + 2], p[i + 3]).is_ok_and(|x| x.intersects())
            })
            .count()
    };
    let degenerate = || {
        cocircular
            .iter()
            .filter(|t| sphere::orient(t[0], t[1], t[2]).is_zero())
            .count()
    };

    report("orient2d", orient2d);
    report("orient3d", orient3d);
    report("sphere::orient", orient);
    report("dot_sign", dot);
    report("same_direction", same);
    report("segment_crossing", seg);
    report("arc_crossing", arc);
    report("all of the above", || {
        orient2d() + orient3d() + orient() + dot() + same() + seg() + arc()
    });
    report("sphere::orient on co-circular triples", degenerate);

    let mut g = c.benchmark_group("kernel");
    g.throughput(Throughput::Elements(N as u64));
    g.bench_function("plane::orient2d", |b| b.iter(orient2d));
    g.bench_function("space::orient3d", |b| b.iter(orient3d));
    g.bench_function("sphere::orient", |b| b.iter(orient));
    g.bench_function("sphere::dot_sign", |b| b.iter(dot));
    g.bench_function("sphere::same_direction", |b| b.iter(same));
    g.bench_function("plane::segment_crossing", |b| b.iter(seg));
    g.bench_function("sphere::arc_crossing", |b| b.iter(arc));
    g.bench_function("sphere::orient co-circular (robust adaptive path)", |b| {
        b.iter(degenerate)
    });
    g.finish();

    // The rug references, to show what the filter saves.
    let mut g = c.benchmark_group("kernel-exact");
    g.throughput(Throughput::Elements(256));
    g.bench_function("exact::sphere_orient", |b| {
        b.iter(|| {
            (0..256)
                .filter(|&i| exact::sphere_orient(p[i], p[i + 1], p[i + 2]).is_positive())
                .count()
        })
    });
    g.bench_function("exact::arc_crossing", |b| {
        b.iter(|| {
            (0..256)
                .filter(|&i| exact::arc_crossing(p[i], p[i + 1], p[i + 2], p[i + 3]).is_ok())
                .count()
        })
    });
    g.finish();

    let mats: Vec<linalg::Matrix3<f64>> = (0..256)
        .map(|i| linalg::Matrix3::from_fn(|r, k| p[i + r][k]))
        .collect();
    let mut g = c.benchmark_group("linalg");
    g.throughput(Throughput::Elements(mats.len() as u64));
    g.bench_function("polar3", |b| {
        b.iter(|| mats.iter().filter(|m| linalg::polar3(m).is_ok()).count())
    });
    g.finish();
}

criterion_group!(benches, predicates);
criterion_main!(benches);
