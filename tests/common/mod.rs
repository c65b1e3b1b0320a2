//! Helpers shared by integration tests: oracle binaries and the shared test meshes.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::Command;

/// The repository root.
pub fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `../shared/data/meshes` beside the checkout (read from there, never copied).
pub fn shared_meshes_dir() -> PathBuf {
    repo_root().join("..").join("shared").join("data").join("meshes")
}

/// All mesh files in the shared data folder, sorted by name. Empty (with a note) if the
/// folder is absent; with `SHAPESPACE_REQUIRE_ORACLES` set its absence is a failure.
pub fn shared_meshes() -> Vec<PathBuf> {
    let dir = shared_meshes_dir();
    let mut files: Vec<PathBuf> = match std::fs::read_dir(&dir) {
        Ok(rd) => rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| is_mesh_file(p))
            .collect(),
        Err(_) => {
            if std::env::var_os("SHAPESPACE_REQUIRE_ORACLES").is_some() {
                panic!("shared meshes required but {} is missing", dir.display());
            }
            eprintln!("skipped: shared meshes not found at {}", dir.display());
            Vec::new()
        }
    };
    files.sort();
    files
}

fn is_mesh_file(p: &Path) -> bool {
    matches!(
        p.extension()
            .and_then(|e| e.to_str())
            .map(|e| e.to_ascii_lowercase())
            .as_deref(),
        Some("off" | "obj" | "ply")
    )
}

/// The oracle binary `tests/oracles/bin/NAME` built by `tests/oracles/build.sh`.
///
/// Returns `None` (and prints that the test was skipped) when it is absent, unless the
/// environment variable `SHAPESPACE_REQUIRE_ORACLES` is set (as CI does): then a missing
/// oracle fails the test.
pub fn oracle(name: &str) -> Option<PathBuf> {
    let dir = std::env::var_os("SHAPESPACE_ORACLE_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo_root().join("tests").join("oracles").join("bin"));
    let path = dir.join(name);
    if path.is_file() {
        return Some(path);
    }
    if std::env::var_os("SHAPESPACE_REQUIRE_ORACLES").is_some() {
        panic!(
            "oracle {name} is required (SHAPESPACE_REQUIRE_ORACLES) but {} is missing",
            path.display()
        );
    }
    eprintln!("skipped: oracle {name} not built (run tests/oracles/build.sh)");
    None
}

/// The same mesh with every position mapped by `f`.
pub fn moved(m: &shapespace::mesh::Mesh, f: impl Fn([f64; 3]) -> [f64; 3]) -> shapespace::mesh::Mesh {
    shapespace::mesh::Mesh {
        topology: m.topology.clone(),
        positions: m.positions.map(|&p| f(p)),
    }
}

/// Planar `b` (inside the unit square) shrunk into A's first triangle: centred at its
/// centroid, scaled to half the distance from there to the nearest side, so the two do
/// not touch.
pub fn shrunk_into_first_triangle(
    a: &shapespace::mesh::Mesh,
    b: &shapespace::mesh::Mesh,
) -> shapespace::mesh::Mesh {
    let t = a
        .topology
        .triangle(shapespace::mesh::FaceId(0))
        .map(|v| a.positions[v]);
    let c = [
        (t[0][0] + t[1][0] + t[2][0]) / 3.0,
        (t[0][1] + t[1][1] + t[2][1]) / 3.0,
    ];
    let r = (0..3)
        .map(|i| {
            let (p, q) = (t[i], t[(i + 1) % 3]);
            let (ux, uy) = (q[0] - p[0], q[1] - p[1]);
            ((c[0] - p[0]) * uy - (c[1] - p[1]) * ux).abs() / ux.hypot(uy)
        })
        .fold(f64::INFINITY, f64::min);
    let k = r / 2.0;
    moved(b, |p| [c[0] + (p[0] - 0.5) * k, c[1] + (p[1] - 0.5) * k, 0.0])
}

/// The six axis directions ±x, ±y, ±z: the octahedron's vertices.
pub const AXES: [[f64; 3]; 6] = shapespace::gen::OCTAHEDRON_DIRECTIONS;

#[allow(unused_imports)] // each test binary uses its own part of `common`
pub use shapespace::gen::{octahedron, OCTAHEDRON_FACES};

/// Runs `tests/gltf/validate.mjs` on `files`: `None` (with the reason) when node or the
/// validator package is missing, else the script's output and whether every file is clean.
pub fn khronos_validate(files: &[PathBuf]) -> Option<(String, bool)> {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/gltf/validate.mjs");
    let out = match Command::new("node").arg(&script).args(files).output() {
        Ok(out) => out,
        Err(e) => {
            skip_validator(&format!("node not runnable: {e}"));
            return None;
        }
    };
    let text = String::from_utf8_lossy(&out.stdout).into_owned() + &String::from_utf8_lossy(&out.stderr);
    if out.status.code() == Some(3) {
        skip_validator(text.trim());
        return None;
    }
    Some((text, out.status.success()))
}

fn skip_validator(why: &str) {
    assert!(
        std::env::var("SHAPESPACE_REQUIRE_VALIDATOR").as_deref() != Ok("1"),
        "the Khronos glTF validator is required (SHAPESPACE_REQUIRE_VALIDATOR=1) but: {why}"
    );
    println!("skipped: {why}");
}
