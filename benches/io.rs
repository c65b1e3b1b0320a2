//! Load times of the mesh readers: a generated 1M-face torus in every readable encoding,
//! and the largest shared mesh (armadillo.obj). `read` is parsing alone (into a
//! [`Soup`](shapespace::mesh::io::Soup)); `load` adds building the validated half-edge
//! mesh. Run with `cargo bench --bench io`.

use criterion::{criterion_group, criterion_main, Criterion};
use shapespace::mesh::io;
use shapespace::mesh::Mesh;
use std::hint::black_box;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Duration;

/// As the `shapespace` command: large blocks in transparent huge pages.
#[global_allocator]
static ALLOCATOR: shapespace::alloc::HugePages = shapespace::alloc::HugePages;

/// A torus of `n × m` quads split into 2nm triangles.
fn torus(n: usize, m: usize) -> Mesh {
    let mut positions = Vec::with_capacity(n * m);
    for i in 0..n {
        for j in 0..m {
            let u = std::f64::consts::TAU * i as f64 / n as f64;
            let v = std::f64::consts::TAU * j as f64 / m as f64;
            positions.push([(2.0 + v.cos()) * u.cos(), (2.0 + v.cos()) * u.sin(), v.sin()]);
        }
    }
    let id = |i: usize, j: usize| ((i % n) * m + (j % m)) as u32;
    let mut tris = Vec::with_capacity(2 * n * m);
    for i in 0..n {
        for j in 0..m {
            tris.push([id(i, j), id(i + 1, j), id(i + 1, j + 1)]);
            tris.push([id(i, j), id(i + 1, j + 1), id(i, j + 1)]);
        }
    }
    Mesh::from_triangles(positions, &tris).expect("valid torus")
}

/// Writes `mesh` as PLY in `format` (ascii or binary_big_endian) with float32
/// coordinates and `uchar int` lists, the layout most tools write.
fn write_ply_variant(path: &Path, mesh: &Mesh, format: &str) {
    let t = &mesh.topology;
    let mut w = std::io::BufWriter::new(std::fs::File::create(path).expect("create"));
    write!(
        w,
        "ply\nformat {format} 1.0\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\n\
         element face {}\nproperty list uchar int vertex_indices\nend_header\n",
        t.vertex_count(),
        t.face_count()
    )
    .expect("write");
    for p in mesh.positions.values() {
        let p = p.map(|x| x as f32);
        if format == "ascii" {
            writeln!(w, "{} {} {}", p[0], p[1], p[2]).expect("write");
        } else {
            for c in p {
                w.write_all(&c.to_be_bytes()).expect("write");
            }
        }
    }
    for tri in t.triangles() {
        if format == "ascii" {
            writeln!(w, "3 {} {} {}", tri[0], tri[1], tri[2]).expect("write");
        } else {
            w.write_all(&[3]).expect("write");
            for c in tri {
                w.write_all(&(c as i32).to_be_bytes()).expect("write");
            }
        }
    }
    w.flush().expect("flush");
}

fn files(dir: &Path) -> Vec<(&'static str, PathBuf)> {
    let mesh = torus(1000, 500);
    assert_eq!(mesh.topology.face_count(), 1_000_000);
    let mut out = Vec::new();
    for (name, file) in [
        ("off", "t.off"),
        ("obj", "t.obj"),
        ("ply_binary_le_double", "t.ply"),
    ] {
        let p = dir.join(file);
        io::save(&p, &mesh).expect("save");
        out.push((name, p));
    }
    for (name, format) in [
        ("ply_binary_be_float", "binary_big_endian"),
        ("ply_ascii_float", "ascii"),
    ] {
        let p = dir.join(format!("{name}.ply"));
        write_ply_variant(&p, &mesh, format);
        out.push((name, p));
    }
    out
}

/// CPU seconds (user + system) used by this process so far, from `/proc/self/stat`
/// (Linux; `None` elsewhere). Reported beside wall time because a shared 2-core machine
/// under load inflates wall time several-fold, CPU time much less.
fn cpu_seconds() -> Option<f64> {
    let stat = std::fs::read_to_string("/proc/self/stat").ok()?;
    // Fields after the parenthesised command name; utime and stime are fields 14 and 15.
    let rest = &stat[stat.rfind(')')? + 2..];
    let f: Vec<&str> = rest.split_whitespace().collect();
    let ticks: f64 = f.get(11)?.parse::<f64>().ok()? + f.get(12)?.parse::<f64>().ok()?;
    Some(ticks / 100.0) // USER_HZ is 100 on Linux
}

/// Best of `runs` (wall ms, CPU ms) for `f`.
fn best_of(runs: usize, mut f: impl FnMut()) -> (f64, f64) {
    let mut best = (f64::INFINITY, f64::INFINITY);
    for _ in 0..runs {
        let c0 = cpu_seconds().unwrap_or(f64::NAN);
        let t0 = std::time::Instant::now();
        f();
        let wall = t0.elapsed().as_secs_f64() * 1e3;
        let cpu = (cpu_seconds().unwrap_or(f64::NAN) - c0) * 1e3;
        best = (best.0.min(wall), best.1.min(cpu));
    }
    best
}

fn bench_io(c: &mut Criterion) {
    let dir = tempfile::tempdir().expect("temp dir");
    let list = files(dir.path());
    let armadillo = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data/meshes/armadillo.obj");
    eprintln!("summary (best of 5; CPU time has 10 ms resolution):");
    let mut all: Vec<(&str, PathBuf)> = list.clone();
    if armadillo.is_file() {
        all.push(("armadillo_obj", armadillo.clone()));
    }
    for (name, path) in &all {
        let (rw, rc) = best_of(5, || drop(black_box(io::read_soup(path).expect("read"))));
        let (lw, lc) = best_of(5, || drop(black_box(io::load(path).expect("load"))));
        eprintln!(
            "  {name:24} read {rw:7.1} ms wall {rc:7.1} ms cpu | load {lw:7.1} ms wall {lc:7.1} ms cpu"
        );
    }
    if std::env::var_os("IO_BENCH_SUMMARY_ONLY").is_some() {
        return;
    }

    let mut g = c.benchmark_group("io_1m_faces");
    g.sample_size(10)
        .measurement_time(Duration::from_secs(4))
        .warm_up_time(Duration::from_secs(1));
    for (name, path) in list {
        let bytes = std::fs::metadata(&path).map(|m| m.len()).unwrap_or(0);
        eprintln!("{name}: {:.1} MB", bytes as f64 / 1e6);
        g.bench_function(format!("read_{name}"), |b| {
            b.iter(|| black_box(io::read_soup(&path).expect("read")))
        });
        g.bench_function(format!("load_{name}"), |b| {
            b.iter(|| black_box(io::load(&path).expect("load")))
        });
    }
    g.finish();

    if armadillo.is_file() {
        let mut g = c.benchmark_group("io_shared");
        g.sample_size(20).measurement_time(Duration::from_secs(3));
        g.bench_function("read_armadillo_obj", |b| {
            b.iter(|| black_box(io::read_soup(&armadillo).expect("read")))
        });
        g.bench_function("load_armadillo_obj", |b| {
            b.iter(|| black_box(io::load(&armadillo).expect("load")))
        });
        g.finish();
    } else {
        eprintln!("skipped: {} not found", armadillo.display());
    }
}

criterion_group!(benches, bench_io);
criterion_main!(benches);
