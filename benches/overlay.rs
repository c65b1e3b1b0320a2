//! Overlay time against input size (issue 3, item 7): is the traversal O(n + k)?
//!
//! `cargo bench --bench overlay` first prints a table, one row per domain and size, from
//! its own timing (the fastest of a few runs, each on meshes generated once outside the
//! timed region with seeded generators): n (vertices per mesh), k (proper crossings),
//! seconds, ns per (n_A + n_B + k) of wall time and of CPU time (all threads; less
//! sensitive to a shared machine's load than wall time), and the exact-fallback rate (fallbacks / predicate
//! calls, from `OverlayStats`). A flat ns column from 10k to 1M is the O(n + k) claim.
//! Criterion then measures the same overlays (sample size 10 and short measurement times
//! for large n, since generating and overlaying them is slow).
//!
//! Sizes: 1k, 10k and 100k per mesh by default; `SHAPESPACE_BENCH_1M=1` adds 1M (generation
//! alone then takes a while). `SHAPESPACE_BENCH_TABLE_ONLY=1` skips criterion.
//! `SHAPESPACE_BENCH_SHUFFLED=1` adds rows (`plane-shuffled`, …) for the same meshes with
//! vertex, edge and face ids randomly permuted: the generators number their meshes
//! spatially, as files usually are, and these rows show the cost of the worst numbering
//! (the overlay then renumbers the inputs itself).

use std::time::{Duration, Instant};

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion};
use shapespace::gen;
use shapespace::mesh::{EdgeId, FaceId, Mesh, Renumbering, VertexId};
use shapespace::overlay::{overlay_plane, overlay_sphere, Overlay, OverlayStats};

/// As the `shapespace` command: large blocks in transparent huge pages.
#[global_allocator]
static ALLOCATOR: shapespace::alloc::HugePages = shapespace::alloc::HugePages;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Dom {
    Plane,
    Sphere,
}

impl Dom {
    fn name(self) -> &'static str {
        match self {
            Dom::Plane => "plane",
            Dom::Sphere => "sphere",
        }
    }
}

fn sizes() -> Vec<usize> {
    let mut s = vec![1_000, 10_000, 100_000];
    if std::env::var_os("SHAPESPACE_BENCH_1M").is_some() {
        s.push(1_000_000);
    }
    s
}

/// Two independent seeded random meshes of `n` vertices each.
fn pair(dom: Dom, n: usize) -> (Mesh, Mesh) {
    let make = |seed| match dom {
        Dom::Plane => gen::random_plane(n, seed),
        Dom::Sphere => gen::random_sphere(n, seed),
    };
    match (make(1), make(2)) {
        (Ok(a), Ok(b)) => (a, b),
        (Err(e), _) | (_, Err(e)) => panic!("generating {} n = {n}: {e}", dom.name()),
    }
}

/// `m` with every id randomly permuted (seeded).
fn shuffled(m: &Mesh, seed: u64) -> Mesh {
    use rand::seq::SliceRandom;
    use rand::SeedableRng;
    let mut r = rand_chacha::ChaCha8Rng::seed_from_u64(seed);
    let mut perm = |n: usize| {
        let mut p: Vec<u32> = (0..n as u32).collect();
        p.shuffle(&mut r);
        p
    };
    let t = &m.topology;
    m.renumbered(&Renumbering {
        vertices: perm(t.vertex_count()).into_iter().map(VertexId).collect(),
        edges: perm(t.edge_count()).into_iter().map(EdgeId).collect(),
        faces: perm(t.face_count()).into_iter().map(FaceId).collect(),
    })
}

fn overlay(dom: Dom, a: &Mesh, b: &Mesh) -> Overlay {
    let r = match dom {
        Dom::Plane => overlay_plane(a, b),
        Dom::Sphere => overlay_sphere(a, b),
    };
    match r {
        Ok(o) => o,
        Err(e) => panic!("overlay of generated {} meshes failed: {e}", dom.name()),
    }
}

/// CPU time of the whole process so far (every thread), in seconds.
fn cpu_seconds() -> f64 {
    let mut t = libc::timespec {
        tv_sec: 0,
        tv_nsec: 0,
    };
    // SAFETY: `t` is a valid timespec to write into; the clock id is a constant.
    let ok = unsafe { libc::clock_gettime(libc::CLOCK_PROCESS_CPUTIME_ID, &mut t) } == 0;
    if ok {
        t.tv_sec as f64 + t.tv_nsec as f64 * 1e-9
    } else {
        f64::NAN
    }
}

/// Fastest wall time and fastest CPU time of `runs` overlays (whole call, including
/// validation and output; freeing the output is not timed).
fn time(dom: Dom, a: &Mesh, b: &Mesh, runs: usize) -> (f64, f64, OverlayStats) {
    let (mut wall, mut cpu) = (f64::INFINITY, f64::INFINITY);
    let mut stats = OverlayStats::default();
    for _ in 0..runs {
        let (t, c) = (Instant::now(), cpu_seconds());
        let result = overlay(dom, a, b);
        cpu = cpu.min(cpu_seconds() - c);
        wall = wall.min(t.elapsed().as_secs_f64());
        stats = result.stats;
        drop(result);
    }
    (wall, cpu, stats)
}

fn table(sizes: &[usize]) {
    println!(
        "{:<15} {:>9} {:>9} {:>9} {:>10} {:>14} {:>10} {:>10} {:>12} {:>10}",
        "domain",
        "n/mesh",
        "k",
        "V_out",
        "seconds",
        "ns/(nA+nB+k)",
        "cpu s",
        "cpu ns",
        "pred calls",
        "fallbacks"
    );
    let shuffle = std::env::var_os("SHAPESPACE_BENCH_SHUFFLED").is_some();
    for dom in [Dom::Plane, Dom::Sphere] {
        for &n in sizes {
            let g = Instant::now();
            let (a, b) = pair(dom, n);
            let gen_s = g.elapsed().as_secs_f64();
            let runs = if n >= 1_000_000 {
                2
            } else if n >= 100_000 {
                3
            } else {
                7
            };
            let row = |name: &str, a: &Mesh, b: &Mesh| {
                let (s, cpu, st) = time(dom, a, b, runs);
                let total = a.topology.vertex_count() + b.topology.vertex_count() + st.crossings;
                println!(
                    "{:<15} {:>9} {:>9} {:>9} {:>10.4} {:>14.1} {:>10.4} {:>10.1} {:>12} {:>10}   (rate {:.2e}; generation {:.1} s)",
                    name,
                    n,
                    st.crossings,
                    st.vertices,
                    s,
                    s * 1e9 / total as f64,
                    cpu,
                    cpu * 1e9 / total as f64,
                    st.predicate_calls,
                    st.exact_fallbacks,
                    st.exact_fallbacks as f64 / st.predicate_calls.max(1) as f64,
                    gen_s
                );
            };
            row(dom.name(), &a, &b);
            if shuffle {
                let (sa, sb) = (shuffled(&a, 1), shuffled(&b, 2));
                row(&format!("{}-shuffled", dom.name()), &sa, &sb);
            }
        }
    }
}

fn bench(c: &mut Criterion) {
    let quick = std::env::args().any(|a| a == "--test");
    let sizes = if quick { vec![1_000] } else { sizes() };
    if !quick {
        table(&sizes);
    }
    if std::env::var_os("SHAPESPACE_BENCH_TABLE_ONLY").is_some() {
        return;
    }
    for dom in [Dom::Plane, Dom::Sphere] {
        let mut g = c.benchmark_group(format!("overlay_{}", dom.name()));
        for &n in &sizes {
            let (a, b) = pair(dom, n);
            g.sample_size(10);
            g.warm_up_time(Duration::from_millis(if n >= 100_000 { 1 } else { 500 }));
            g.measurement_time(Duration::from_secs(if n >= 100_000 { 10 } else { 3 }));
            g.bench_with_input(BenchmarkId::from_parameter(n), &(a, b), |bch, (a, b)| {
                bch.iter(|| overlay(dom, a, b).stats)
            });
        }
        g.finish();
    }
}

criterion_group!(benches, bench);
criterion_main!(benches);
