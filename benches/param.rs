//! Disk parameterization of a ~100k-vertex disk: shapespace against CGAL (issue 4, item 8).
//!
//! `cargo bench --bench param` generates a perturbed, bumpy triangulated grid disk
//! (seeded), writes it as OFF (path printed; `SHAPESPACE_BENCH_DIR` overrides the
//! directory), then for Tutte and mean value (chord-length border) reports in one run:
//! - the library call alone (`parameterize_disk`, best of 3),
//! - the whole `shapespace param --domain disk` process (read OFF, solve, exact check,
//!   write OFF), wall clock, best of 3,
//! - CGAL's `parameterize()` alone as timed inside `tests/oracles/bin/cgal_param` (if
//!   built), one run,
//!
//! and the ratio CGAL / whole process. `SHAPESPACE_BENCH_RADIUS` changes the grid radius
//! (default 179 → about 100k vertices).

use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;

use shapespace::mesh::{io, Mesh};
use shapespace::param::disk::{parameterize_disk, DiskOptions, FlipPolicy, Spacing, Weights};

/// Perturbed grid disk of radius `r` with a gentle bump.
fn grid_disk(r: i64, seed: u64) -> Mesh {
    shapespace::gen::grid_disk(r, seed, 0.4, [4.0, 9.0, 13.0], false).expect("grid disk")
}

fn best_of<T>(n: usize, mut f: impl FnMut() -> T) -> (f64, T) {
    let mut best = f64::INFINITY;
    let mut last = None;
    for _ in 0..n {
        let t = Instant::now();
        let r = f();
        best = best.min(t.elapsed().as_secs_f64());
        last = Some(r);
    }
    (best, last.expect("n > 0"))
}

fn main() {
    if std::env::args().any(|a| a == "--test" || a == "--list") {
        return;
    }
    let r: i64 = std::env::var("SHAPESPACE_BENCH_RADIUS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(179);
    let dir = std::env::var_os("SHAPESPACE_BENCH_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join("shapespace-param-bench"));
    std::fs::create_dir_all(&dir).expect("bench dir");
    let mesh = grid_disk(r, 2024);
    let off = dir.join(format!("disk-r{r}.off"));
    io::write_off(&off, &mesh.topology, &mesh.positions).expect("write OFF");
    println!(
        "disk: {} vertices, {} faces -> {}",
        mesh.topology.vertex_count(),
        mesh.topology.face_count(),
        off.display()
    );
    let cgal = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/oracles/bin/cgal_param");
    println!(
        "{:<11} {:>12} {:>14} {:>12} {:>9}",
        "method", "library s", "process s", "CGAL s", "CGAL/proc"
    );
    for (weights, method) in [(Weights::Uniform, "tutte"), (Weights::MeanValue, "mean-value")] {
        let opts = DiskOptions {
            weights,
            spacing: Spacing::Chord,
            on_flip: FlipPolicy::Error,
        };
        let (lib_s, p) = best_of(3, || parameterize_disk(&mesh, &opts).expect("param"));
        assert!(p.flipped.is_empty());
        let out = dir.join(format!("disk-r{r}-{method}.off"));
        let (proc_s, status) = best_of(3, || {
            Command::new(env!("CARGO_BIN_EXE_shapespace"))
                .args([
                    "param",
                    "--domain",
                    "disk",
                    "--method",
                    method,
                    "--spacing",
                    "chord",
                ])
                .arg(&off)
                .arg("-o")
                .arg(&out)
                .status()
                .expect("run shapespace")
        });
        assert!(status.success(), "shapespace param failed");
        let cgal_s = if cgal.is_file() {
            let o = Command::new(&cgal)
                .arg(&off)
                .arg(method)
                .arg("chord")
                .output()
                .expect("run cgal_param");
            String::from_utf8_lossy(&o.stdout)
                .lines()
                .next()
                .and_then(|l| l.strip_prefix("seconds "))
                .and_then(|s| s.trim().parse::<f64>().ok())
        } else {
            None
        };
        match cgal_s {
            Some(c) => println!(
                "{method:<11} {lib_s:>12.4} {proc_s:>14.4} {c:>12.4} {:>8.1}x",
                c / proc_s
            ),
            None => println!(
                "{method:<11} {lib_s:>12.4} {proc_s:>14.4} {:>12} {:>9}",
                "n/a", "n/a"
            ),
        }
    }
}
