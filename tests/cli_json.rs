//! `--json` on the commands that print a result: one line of JSON on stdout with the
//! documented keys, whose values agree with what was written.

mod common;

use std::path::Path;
use std::process::Command;

use serde_json::Value;

use common::octahedron_obj as octahedron;

/// Runs `shapespace ARGS` in `dir`, demands `code`, and parses its only stdout line.
#[track_caller]
fn json(dir: &Path, args: &[&str], code: i32) -> Value {
    let out = Command::new(env!("CARGO_BIN_EXE_shapespace"))
        .current_dir(dir)
        .args(args)
        .output()
        .expect("run shapespace");
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert_eq!(
        out.status.code(),
        Some(code),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(stdout.lines().count(), 1, "{args:?}: {stdout}");
    serde_json::from_str(&stdout).unwrap_or_else(|e| panic!("{args:?}: {e}: {stdout}"))
}

#[test]
fn json_lines_carry_the_documented_keys() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    for (name, scale) in [
        ("a.obj", [1.0, 1.0, 1.0]),
        ("b.obj", [2.0, 0.5, 1.0]),
        ("c.obj", [0.5, 2.0, 0.5]),
    ] {
        std::fs::write(d.join(name), octahedron(scale)).expect("write");
    }

    let g = json(d, &["gen", "sphere", "40", "3", "-o", "s.off", "--json"], 0);
    assert_eq!(
        (g["output"].as_str(), g["vertices"].as_u64()),
        (Some("s.off"), Some(40))
    );
    // Euler: a closed sphere triangulation has 2V − 4 faces.
    assert_eq!(g["faces"].as_u64(), Some(2 * 40 - 4));

    let c = json(
        d,
        &["check-embedding", "--domain", "sphere", "s.off", "--json"],
        0,
    );
    assert_eq!(c["embedding"], true);
    assert_eq!(
        (c["domain"].as_str(), c["vertices"].as_u64(), c["faces"].as_u64()),
        (Some("sphere"), Some(40), Some(76))
    );
    // The octahedron's own coordinates are a sphere embedding; one vertex moved across
    // the others folds it: exit 1, and the JSON says why.
    std::fs::write(
        d.join("folded.obj"),
        octahedron([1.0, 1.0, 1.0]).replacen("v 1 0 0", "v -3 0.1 0.1", 1),
    )
    .expect("write");
    let c = json(
        d,
        &["check-embedding", "--domain", "sphere", "folded.obj", "--json"],
        1,
    );
    assert_eq!(c["embedding"], false);
    assert!(c["defect"].as_str().is_some_and(|s| !s.is_empty()), "{c}");

    json(
        d,
        &[
            "space",
            "build",
            "--same-connectivity",
            "a.obj",
            "b.obj",
            "c.obj",
            "-o",
            "s.ssp",
            "--json",
        ],
        0,
    );
    let s = json(
        d,
        &[
            "space",
            "synth",
            "s.ssp",
            "--weights",
            "0.5,0.5,0",
            "-o",
            "half.obj",
            "--json",
        ],
        0,
    );
    assert_eq!(
        (s["output"].as_str(), s["vertices"].as_u64()),
        (Some("half.obj"), Some(6))
    );
    assert_eq!(s["weights"], serde_json::json!([0.5, 0.5, 0.0]));
    assert_eq!(s["nonlinear"], false);
    let half = std::fs::read_to_string(d.join("half.obj")).expect("synthesized");
    // V(w) = ½ a + ½ b: x of vertex 0 is (1 + 2) / 2, y of vertex 2 is (1 + 0.5) / 2.
    assert!(
        half.contains("v 1.5 0.0 0.0\n") && half.contains("v 0.0 0.75 0.0\n"),
        "{half}"
    );

    json(
        d,
        &[
            "anim", "compress", "a.obj", "b.obj", "c.obj", "--bases", "2", "-o", "x.ssa", "--json",
        ],
        0,
    );
    let x = json(d, &["anim", "decompress", "x.ssa", "-o", "frames", "--json"], 0);
    assert_eq!(
        (x["output"].as_str(), x["frames"].as_u64(), x["vertices"].as_u64()),
        (Some("frames"), Some(3), Some(6))
    );
    assert_eq!(std::fs::read_dir(d.join("frames")).expect("frames").count(), 3);
    let x = json(d, &["anim", "gltf", "x.ssa", "-o", "x.glb", "--json"], 0);
    assert_eq!(
        (x["output"].as_str(), x["frames"].as_u64()),
        (Some("x.glb"), Some(3))
    );
    assert!(x["morph_targets"].as_u64().is_some_and(|k| k >= 1), "{x}");
    std::fs::write(d.join("keys.csv"), "time,w1,w2,w3\n0,1,0,0\n1,0,1,0\n2,0,0,1\n").expect("write");
    let x = json(
        d,
        &[
            "anim", "curve", "a.obj", "b.obj", "c.obj", "keys.csv", "--fps", "10", "-o", "c.glb", "--json",
        ],
        0,
    );
    assert_eq!(
        (x["bases"].as_u64(), x["keys"].as_u64(), x["fps"].as_f64()),
        (Some(3), Some(3), Some(10.0))
    );
    // Two seconds at 10 samples a second, both ends included.
    assert_eq!(x["samples"].as_u64(), Some(21));

    std::fs::write(
        d.join("data.csv"),
        "name,speed,weight\nfox,10,3\nbear,4,30\nowl,8,1\nbee,2,0.1\n",
    )
    .expect("write");
    std::fs::write(
        d.join("ex.csv"),
        "label,a,b,c\nfox,1,0,0\nbear,0,1,0\nowl,0,0,1\n",
    )
    .expect("write");
    let x = json(
        d,
        &[
            "glyphs",
            "data.csv",
            "--bases",
            "a.obj",
            "b.obj",
            "c.obj",
            "--examples",
            "ex.csv",
            "-o",
            "sheet.png",
            "--cell",
            "32",
            "--json",
        ],
        0,
    );
    assert_eq!(
        (
            x["glyphs"].as_u64(),
            x["bases"].as_u64(),
            x["columns"].as_u64(),
            x["examples"].as_u64()
        ),
        (Some(4), Some(3), Some(2), Some(3))
    );
    assert_eq!(x["output"].as_str(), Some("sheet.png"));
}

/// `demo --json` and `morph2d --json`: the one line agrees with the files written.
#[test]
fn demo_and_morph2d_print_one_json_line() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    let j = json(
        d,
        &[
            "demo",
            "--subdivisions",
            "1",
            "--frames",
            "3",
            "-o",
            "out",
            "--json",
        ],
        0,
    );
    assert_eq!(
        (j["output"].as_str(), j["frames"].as_u64()),
        (Some("out"), Some(3))
    );
    assert_eq!(j["stages"].as_array().map(Vec::len), Some(5));
    let common = shapespace::mesh::io::load(d.join("out/common-blob.obj")).expect("common mesh");
    assert_eq!(
        j["common_vertices"].as_u64(),
        Some(common.topology.vertex_count() as u64)
    );
    assert_eq!(
        j["common_faces"].as_u64(),
        Some(common.topology.face_count() as u64)
    );
    assert_eq!(j["genus"].as_u64(), Some(0));

    // Two quadrilaterals, the second a turned kite: 4 ↔ 4 corners.
    std::fs::write(d.join("a.txt"), "0 0\n2 0\n2 1\n0 1\n").expect("write");
    std::fs::write(d.join("b.txt"), "0 0\n1 -1\n2 0\n1 2\n").expect("write");
    let m = json(
        d,
        &["morph2d", "a.txt", "b.txt", "--frames", "4", "-o", "m2", "--json"],
        0,
    );
    let stats: Value =
        serde_json::from_slice(&std::fs::read(d.join("m2/stats.json")).expect("stats")).expect("json");
    assert_eq!(m, stats, "the line is stats.json's record");
    assert_eq!(m["frames"].as_u64(), Some(4));
}
