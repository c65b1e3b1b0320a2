//! Per-frame cost of each vertex path at 10k and 100k vertices (issue 17): one table row
//! per path and size with the build time (maps decomposed, system factored, once) and the
//! time of one frame (`eval_into`, best of several), on a random sphere mesh and a
//! rotated, stretched, bumpy copy of it on the same topology.
//!
//! `cargo bench --bench paths`; `SHAPESPACE_BENCH_SIZES=10000` picks the sizes.

use std::time::Instant;

use nalgebra::{Rotation3, Vector3};
use shapespace::gen::sphere::random_sphere;
use shapespace::kernel::{vec, Point3};
use shapespace::mesh::{ShapeSet, VertexData};
use shapespace::paths::{self, PathKind, PathOptions};

/// As the `shapespace` command: large blocks in transparent huge pages.
#[global_allocator]
static ALLOCATOR: shapespace::alloc::HugePages = shapespace::alloc::HugePages;

fn pair(n: usize) -> ShapeSet {
    let m = random_sphere(n, 3).expect("generated sphere");
    let v0: Vec<Point3> = m
        .positions
        .values()
        .iter()
        .map(|p| vec::scale(*p, 1.0 + 0.1 * (3.0 * p[0]).sin()))
        .collect();
    let r = Rotation3::from_euler_angles(0.5, -0.3, 1.0);
    let v1: Vec<Point3> = m
        .positions
        .values()
        .iter()
        .map(|p| {
            let q = vec::scale(*p, 1.0 + 0.2 * (4.0 * p[1]).cos());
            (r * Vector3::new(1.5 * q[0], q[1], 0.8 * q[2])).into()
        })
        .collect();
    ShapeSet::unnamed(
        m.topology,
        vec![VertexData::from_vec(v0), VertexData::from_vec(v1)],
    )
    .expect("valid set")
}

fn main() {
    if std::env::args().any(|a| a == "--test" || a == "--list") {
        return;
    }
    let sizes: Vec<usize> = std::env::var("SHAPESPACE_BENCH_SIZES")
        .ok()
        .map(|s| s.split(',').filter_map(|x| x.trim().parse().ok()).collect())
        .unwrap_or_else(|| vec![10_000, 100_000]);
    println!(
        "{:>8} {:>10} {:>12} {:>14} {:>14}",
        "vertices", "path", "build s", "frame ms best", "frame ms median"
    );
    for n in sizes {
        let shapes = pair(n);
        for kind in PathKind::ALL {
            let start = Instant::now();
            let path = paths::build(kind, &shapes, &PathOptions::default()).expect("path builds");
            let build = start.elapsed().as_secs_f64();
            let mut out = vec![[0.0; 3]; shapes.vertex_count()];
            let mut times: Vec<f64> = (0..15)
                .map(|k| {
                    let t = 0.05 + 0.06 * k as f64;
                    let s = Instant::now();
                    path.eval_into(t, &mut out).expect("frame");
                    s.elapsed().as_secs_f64() * 1e3
                })
                .collect();
            times.sort_by(f64::total_cmp);
            println!(
                "{:>8} {:>10} {:>12.3} {:>14.3} {:>14.3}",
                shapes.vertex_count(),
                kind.name(),
                build,
                times[0],
                times[times.len() / 2]
            );
        }
    }
}
