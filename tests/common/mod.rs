//! Helpers shared by integration tests: oracle binaries and the shared test meshes.
#![allow(dead_code)]

pub mod zero_area;

use std::path::{Path, PathBuf};
use std::process::Command;

/// The repository root.
pub fn repo_root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// `../shared/data/meshes` beside the checkout (read from there, never copied), or
/// `$SHAPESPACE_MESH_DIR` if set (for a checkout that lives elsewhere).
pub fn shared_meshes_dir() -> PathBuf {
    std::env::var_os("SHAPESPACE_MESH_DIR").map_or_else(
        || repo_root().join("..").join("shared").join("data").join("meshes"),
        PathBuf::from,
    )
}

/// Whether the oracles and the shared meshes are required: yes, unless the environment
/// sets `SHAPESPACE_REQUIRE_ORACLES=0`. A test that depends on them then cannot pass by
/// comparing nothing.
pub fn oracles_required() -> bool {
    std::env::var_os("SHAPESPACE_REQUIRE_ORACLES").is_none_or(|v| v != "0")
}

/// All mesh files in the shared data folder, sorted by name. A missing or empty folder
/// fails the test unless [`oracles_required`] is off (then: empty, with a note).
pub fn shared_meshes() -> Vec<PathBuf> {
    let dir = shared_meshes_dir();
    let mut files: Vec<PathBuf> = match std::fs::read_dir(&dir) {
        Ok(rd) => rd
            .filter_map(|e| e.ok().map(|e| e.path()))
            .filter(|p| is_mesh_file(p))
            .collect(),
        Err(_) => Vec::new(),
    };
    if files.is_empty() {
        assert!(
            !oracles_required(),
            "no shared meshes at {} (set SHAPESPACE_REQUIRE_ORACLES=0 to run without them)",
            dir.display()
        );
        eprintln!("skipped: shared meshes not found at {}", dir.display());
    }
    files.sort();
    files
}

/// The shared mesh at `path`, loaded; a file that fails to load fails the test (the
/// shared meshes are all valid, see `tests/io.rs`).
pub fn load_shared(path: &Path) -> shapespace::mesh::Mesh {
    shapespace::mesh::io::load(path).unwrap_or_else(|e| panic!("shared mesh failed to load: {e}"))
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
/// A missing oracle is a skip (`None`, with a note) so that the README's test command
/// passes on a fresh machine, and a failure when `SHAPESPACE_REQUIRE_ORACLES=1` (as CI sets
/// it once the oracles are built).
pub fn oracle(name: &str) -> Option<PathBuf> {
    let dir = std::env::var_os("SHAPESPACE_ORACLE_DIR")
        .map(PathBuf::from)
        .unwrap_or_else(|| repo_root().join("tests").join("oracles").join("bin"));
    let path = dir.join(name);
    if path.is_file() {
        return Some(path);
    }
    assert!(
        std::env::var_os("SHAPESPACE_REQUIRE_ORACLES").is_none_or(|v| v != "1"),
        "oracle {name} is missing at {} (run tests/oracles/build.sh)",
        path.display()
    );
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

/// The octahedron with its axes scaled by `scale`, as OBJ text: one connectivity for
/// every scale, counterclockwise from outside.
pub fn octahedron_obj(scale: [f64; 3]) -> String {
    let v = [
        [1.0, 0.0, 0.0],
        [-1.0, 0.0, 0.0],
        [0.0, 1.0, 0.0],
        [0.0, -1.0, 0.0],
        [0.0, 0.0, 1.0],
        [0.0, 0.0, -1.0],
    ];
    let f = [
        [0, 2, 4],
        [2, 1, 4],
        [1, 3, 4],
        [3, 0, 4],
        [2, 0, 5],
        [1, 2, 5],
        [3, 1, 5],
        [0, 3, 5],
    ];
    let mut s = String::new();
    for p in v {
        s += &format!("v {} {} {}\n", p[0] * scale[0], p[1] * scale[1], p[2] * scale[2]);
    }
    for t in f {
        s += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    s
}

/// The OFF file at `from` with one more vertex, used by no face, inserted as vertex `k`
/// at `position` (later vertices and the faces' indices shift up by one).
pub fn with_isolated_vertex(from: &Path, to: &Path, k: usize, position: &str) {
    let text = std::fs::read_to_string(from).expect("read OFF");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("OFF"));
    let counts: Vec<usize> = lines
        .next()
        .expect("counts")
        .split_whitespace()
        .map(|t| t.parse().expect("count"))
        .collect();
    let mut out = format!("OFF\n{} {} 0\n", counts[0] + 1, counts[1]);
    let body: Vec<&str> = lines.collect();
    for (i, line) in body[..counts[0]].iter().enumerate() {
        if i == k {
            out += position;
            out += "\n";
        }
        out += line;
        out += "\n";
    }
    for line in &body[counts[0]..counts[0] + counts[1]] {
        let mut toks = line.split_whitespace();
        out += toks.next().expect("n");
        for t in toks {
            let i: usize = t.parse().expect("index");
            out += &format!(" {}", if i >= k { i + 1 } else { i });
        }
        out += "\n";
    }
    std::fs::write(to, out).expect("write OFF");
}
