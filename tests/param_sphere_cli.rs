//! `shapespace param --domain sphere --method simplify|axis [--axis …] --stats` (issue 21,
//! item 3): the written embedding is exact, the statistics carry the distortion figures,
//! a refusal around an axis exits 1 and a malformed `--axis` exits 2, both with one line
//! and no output file.

mod common;

use std::path::PathBuf;
use std::process::{Command, Output};

use serde_json::Value;
use shapespace::embed::check_sphere;
use shapespace::mesh::io;

/// An octahedron, counterclockwise from outside.
const OCTAHEDRON_OFF: &str = "OFF\n6 8 0\n1 0 0\n-1 0 0\n0 1 0\n0 -1 0\n0 0 1\n0 0 -1\n\
3 0 2 4\n3 2 1 4\n3 1 3 4\n3 3 0 4\n3 2 0 5\n3 1 2 5\n3 3 1 5\n3 0 3 5\n";

fn shapespace(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shapespace"))
        .args(args)
        .output()
        .expect("run shapespace")
}

fn scratch(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("shapespace-param-sphere-cli-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("scratch dir");
    dir.join(name)
}

#[test]
fn simplify_writes_an_exact_embedding_and_reports_the_distortion_figures() {
    let input = scratch("octahedron.off");
    std::fs::write(&input, OCTAHEDRON_OFF).expect("write");
    let output = scratch("octahedron-simplify.off");
    let out = shapespace(&[
        "param",
        "--domain",
        "sphere",
        "--method",
        "simplify",
        input.to_str().expect("utf-8"),
        "-o",
        output.to_str().expect("utf-8"),
        "--stats",
    ]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let stats: Value = serde_json::from_slice(&out.stdout).expect("one JSON line");
    assert_eq!(stats["method"], "simplify");
    assert_eq!(stats["simplify"]["collapses"], 2, "6 vertices down to 4");
    // The normalized L² stretch is at least 1 for any map (AM-GM on each face, then
    // Cauchy-Schwarz over the faces), and the log area ratio's RMS is at least 0.
    let stretch = stats["stretch_l2"].as_f64().expect("finite stretch");
    assert!(stretch >= 1.0 - 1e-12, "{stretch}");
    assert!(stats["area_log_rms"].as_f64().expect("rms") >= 0.0);
    assert!(stats["angle_distortion"]["mean"].as_f64().expect("mean") >= 1.0);
    assert!(stats["seconds"].as_f64().expect("seconds") >= 0.0);
    // The file read back is an exact embedding of the same faces.
    let mesh = io::load(&input).expect("input");
    let emb = io::load(&output).expect("output");
    assert_eq!(emb.topology.triangles(), mesh.topology.triangles());
    check_sphere(&mesh.topology, &emb.positions).expect("exact embedding");
}

#[test]
fn axis_refusal_exits_1_and_a_malformed_axis_exits_2_without_output() {
    let cow = common::shared_meshes_dir().join("cow.off");
    if cow.is_file() {
        let output = scratch("cow-axis.off");
        // Exit 1, one stderr line, no output.
        let refused = |method: &str| {
            let out = shapespace(&[
                "param",
                "--domain",
                "sphere",
                "--method",
                method,
                cow.to_str().expect("utf-8"),
                "-o",
                output.to_str().expect("utf-8"),
            ]);
            assert_eq!(out.status.code(), Some(1), "{method}");
            assert!(!output.exists(), "{method}");
            let err = String::from_utf8_lossy(&out.stderr).into_owned();
            assert_eq!(err.lines().count(), 1, "{err}");
            err
        };
        let err = refused("axis");
        assert!(
            err.contains("not star-shaped around the axis") && err.contains("face f"),
            "{err}"
        );
        // The same answer from `star`, whose kernel is empty on the cow.
        let err = refused("star");
        assert!(err.contains("not star-shaped"), "{err}");
    } else {
        assert!(!common::oracles_required(), "cow.off missing");
    }
    let input = scratch("octahedron-axis.off");
    std::fs::write(&input, OCTAHEDRON_OFF).expect("write");
    for bad in ["1,0", "0,0,0", "w", "1,2,nan"] {
        let output = scratch("octahedron-bad-axis.off");
        let out = shapespace(&[
            "param",
            "--domain",
            "sphere",
            "--method",
            "axis",
            "--axis",
            bad,
            input.to_str().expect("utf-8"),
            "-o",
            output.to_str().expect("utf-8"),
        ]);
        assert_eq!(out.status.code(), Some(2), "--axis {bad}");
        assert_eq!(String::from_utf8_lossy(&out.stderr).lines().count(), 1);
        assert!(!output.exists());
    }
}
