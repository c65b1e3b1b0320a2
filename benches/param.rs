//! Disk parameterization of a ~100k-vertex disk: shapespace against CGAL (issue 4, item 8).
//!
//! `cargo bench --bench param` generates a perturbed, bumpy triangulated grid disk
//! (seeded), writes it as OFF (path printed; `SHAPESPACE_BENCH_DIR` overrides the
//! directory), then for Tutte and mean value (chord-length border) reports in one run:
//! - the library call alone (`parameterize_disk`, best of 3),
//! - the whole `shapespace param --domain disk` process (read OFF, solve, exact check,
//!   write OFF), wall clock, best of 3,
//! - CGAL's `parameterize()` alone as timed inside `tests/oracles/bin/cgal_param` (if
//!   built), best of 3,
//!
//! and the ratio CGAL / whole process. `SHAPESPACE_BENCH_RADIUS` changes the grid radius
//! (default 179 → about 100k vertices).
//!
//! The process column is wall clock, so it depends on how many of the machine's cores are
//! free: the process keeps two cores busy, and on a shared 2-core machine the same Tutte
//! run took from 0.5 s to 1.3 s within minutes. Beside it, the process's CPU time (user +
//! system, smallest of the 3 runs; Linux only) and the load average before and after show
//! whether a slow wall time is the program or the machine.

use std::path::PathBuf;
use std::process::Command;
use std::time::Instant;

use shapespace::mesh::{io, Mesh};
use shapespace::param::disk::{parameterize_disk, DiskOptions, FlipPolicy, Spacing, Weights};

/// As the `shapespace` command: large blocks in transparent huge pages.
#[global_allocator]
static ALLOCATOR: shapespace::alloc::HugePages = shapespace::alloc::HugePages;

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

/// User + system CPU seconds of the waited-for children of this process so far (Linux:
/// `cutime` and `cstime` of `/proc/self/stat`, in `USER_HZ` = 100 ticks per second).
fn children_cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the command name, which is in parentheses and may contain spaces.
    let rest = &stat[stat.rfind(')')? + 1..];
    let fields: Vec<&str> = rest.split_whitespace().collect();
    let ticks = |k: usize| fields.get(k)?.parse::<f64>().ok();
    // `cutime` and `cstime` are fields 16 and 17 of proc(5); `rest` starts at field 3.
    Some((ticks(13)? + ticks(14)?) / 100.0)
}

/// The 1-minute load average, as text.
fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .ok()
        .and_then(|s| s.split_whitespace().next().map(str::to_string))
        .unwrap_or_else(|| "n/a".to_string())
}

/// CGAL's `parameterize()` seconds as the driver reports them, best of 3 runs (the same
/// count as the process column).
fn cgal_seconds(cgal: &std::path::Path, off: &std::path::Path, method: &str) -> Option<f64> {
    (0..3)
        .filter_map(|_| {
            let o = Command::new(cgal)
                .arg(off)
                .arg(method)
                .arg("chord")
                .output()
                .expect("run cgal_param");
            String::from_utf8_lossy(&o.stdout)
                .lines()
                .next()
                .and_then(|l| l.strip_prefix("seconds "))
                .and_then(|s| s.trim().parse::<f64>().ok())
        })
        .reduce(f64::min)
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
    println!("load average (1 min) before: {}", load_average());
    println!(
        "{:<11} {:>12} {:>14} {:>14} {:>12} {:>9}",
        "method", "library s", "process s", "process CPU s", "CGAL s", "CGAL/proc"
    );
    // The processes and CGAL run first, the library calls afterwards: a process timed
    // right after a library call in this process ran up to 1.5x slower than one timed
    // after a 2 s pause (0.34-0.50 s against 0.30-0.33 s, same binary), so something the
    // library call leaves behind (its idle worker threads, its freed memory) competes for
    // the two cores for a while.
    let methods = [(Weights::Uniform, "tutte"), (Weights::MeanValue, "mean-value")];
    let mut rows = Vec::new();
    for (_, method) in methods {
        let out = dir.join(format!("disk-r{r}-{method}.off"));
        let mut cpu_s = f64::INFINITY;
        let (proc_s, status) = best_of(3, || {
            let cpu0 = children_cpu_seconds();
            let status = Command::new(env!("CARGO_BIN_EXE_shapespace"))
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
                .expect("run shapespace");
            if let (Some(a), Some(b)) = (cpu0, children_cpu_seconds()) {
                cpu_s = cpu_s.min(b - a);
            }
            status
        });
        assert!(status.success(), "shapespace param failed");
        let cgal_s = if cgal.is_file() {
            cgal_seconds(&cgal, &off, method)
        } else {
            None
        };
        rows.push((proc_s, cpu_s, cgal_s));
    }
    for ((weights, method), (proc_s, cpu_s, cgal_s)) in methods.into_iter().zip(rows) {
        let opts = DiskOptions {
            weights,
            spacing: Spacing::Chord,
            on_flip: FlipPolicy::Error,
        };
        let (lib_s, p) = best_of(3, || parameterize_disk(&mesh, &opts).expect("param"));
        assert!(p.flipped.is_empty());
        let cpu = if cpu_s.is_finite() {
            format!("{cpu_s:.2}")
        } else {
            "n/a".to_string()
        };
        match cgal_s {
            Some(c) => println!(
                "{method:<11} {lib_s:>12.4} {proc_s:>14.4} {cpu:>14} {c:>12.4} {:>8.1}x",
                c / proc_s
            ),
            None => println!(
                "{method:<11} {lib_s:>12.4} {proc_s:>14.4} {cpu:>14} {:>12} {:>9}",
                "n/a", "n/a"
            ),
        }
    }
    println!("load average (1 min) after: {}", load_average());
}
