//! `shapespace glyphs` as a user meets it: a sheet, a scene and a weights file from a
//! table, bases and examples; one-line errors with exit code 2 and no output on failure.

mod common;

use std::path::Path;
use std::process::{Command, Output};

use common::octahedron_obj as octahedron;

fn shapespace(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shapespace"))
        .current_dir(dir)
        .arg("glyphs")
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("run shapespace")
}

fn setup() -> tempfile::TempDir {
    let dir = tempfile::tempdir().expect("temp dir");
    let p = dir.path();
    std::fs::write(p.join("a.obj"), octahedron([1.0, 1.0, 1.0])).expect("write");
    std::fs::write(p.join("b.obj"), octahedron([2.0, 0.5, 1.0])).expect("write");
    std::fs::write(p.join("c.obj"), octahedron([0.5, 2.0, 0.5])).expect("write");
    std::fs::write(
        p.join("data.csv"),
        "name,speed,weight,kind\nfox,10,3,animal\nbear,4,30,animal\nowl,8,1,bird\nbee,2,0.1,insect\n",
    )
    .expect("write");
    std::fs::write(
        p.join("ex.csv"),
        "label,a,b,c\nfox,1,0,0\nbear,0,1,0\nowl,0,0,1\n",
    )
    .expect("write");
    dir
}

fn listing(dir: &Path) -> Vec<String> {
    let mut names: Vec<String> = std::fs::read_dir(dir)
        .expect("dir")
        .map(|e| e.expect("entry").file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    names
}

#[test]
fn glyphs_writes_a_sheet_a_scene_and_weights() {
    let dir = setup();
    for rbf in [None, Some("thin-plate"), Some("gaussian")] {
        let mut args = vec![
            "data.csv",
            "--bases",
            "a.obj",
            "b.obj",
            "c.obj",
            "--examples",
            "ex.csv",
            "-o",
            "sheet.png",
            "--gltf",
            "scene.glb",
            "--weights",
            "w.csv",
            "--cell",
            "48",
        ];
        if let Some(kind) = rbf {
            args.extend(["--rbf", kind]);
        }
        let out = shapespace(dir.path(), &args);
        assert!(
            out.status.success(),
            "{rbf:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        let png = std::fs::read(dir.path().join("sheet.png")).expect("sheet");
        assert_eq!(&png[1..4], b"PNG");
        let glb = std::fs::read(dir.path().join("scene.glb")).expect("scene");
        let g = gltf::Gltf::from_slice(&glb).expect("a glTF");
        assert_eq!(g.nodes().count(), 4);
        let w = std::fs::read_to_string(dir.path().join("w.csv")).expect("weights");
        let lines: Vec<&str> = w.lines().collect();
        assert_eq!(lines[0], "label,a,b,c");
        assert_eq!(lines.len(), 5);
        if rbf.is_some() {
            // Radial maps meet the examples: fox is exactly base a (to rounding).
            let fox: Vec<f64> = lines[1]
                .split(',')
                .skip(1)
                .map(|x| x.parse().expect("number"))
                .collect();
            assert!(
                (fox[0] - 1.0).abs() < 1e-9 && fox[1].abs() < 1e-9 && fox[2].abs() < 1e-9,
                "{fox:?}"
            );
        }
    }
    assert_eq!(
        listing(dir.path()),
        [
            "a.obj",
            "b.obj",
            "c.obj",
            "data.csv",
            "ex.csv",
            "scene.glb",
            "sheet.png",
            "w.csv"
        ]
    );
    // The same bases as a shape space file give the same weights.
    let before = std::fs::read_to_string(dir.path().join("w.csv")).expect("weights");
    let built = Command::new(env!("CARGO_BIN_EXE_shapespace"))
        .current_dir(dir.path())
        .args([
            "space",
            "build",
            "a.obj",
            "b.obj",
            "c.obj",
            "--same-connectivity",
            "-o",
            "s.ssp",
        ])
        .output()
        .expect("run shapespace");
    assert!(
        built.status.success(),
        "{}",
        String::from_utf8_lossy(&built.stderr)
    );
    let out = shapespace(
        dir.path(),
        &[
            "data.csv",
            "--space",
            "s.ssp",
            "--examples",
            "ex.csv",
            "--rbf",
            "gaussian",
            "-o",
            "sheet.png",
            "--weights",
            "w.csv",
            "--cell",
            "48",
        ],
    );
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert_eq!(
        std::fs::read_to_string(dir.path().join("w.csv")).expect("weights"),
        before
    );
}

#[test]
fn glyphs_errors_are_one_line_and_leave_nothing() {
    let dir = setup();
    let p = dir.path();
    std::fs::write(p.join("bad_label.csv"), "label,a,b,c\nwolf,1,0,0\n").expect("write");
    std::fs::write(p.join("two.csv"), "label,a,b\nfox,1,0\n").expect("write");
    std::fs::write(p.join("nan.csv"), "name,speed\nfox,NaN\nowl,2\n").expect("write");
    std::fs::write(
        p.join("d.obj"),
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n",
    )
    .expect("write");
    let before = listing(p);
    let base = ["--bases", "a.obj", "b.obj", "c.obj"];
    let cases: Vec<(Vec<&str>, &str)> = vec![
        (vec!["data.csv", "--examples", "bad_label.csv"], "'wolf'"),
        (
            vec!["data.csv", "--examples", "two.csv"],
            "2 weights, the space has 3 bases",
        ),
        (vec!["nan.csv", "--examples", "ex.csv"], "line 2, column 'speed'"),
        (
            vec!["data.csv", "--examples", "ex.csv", "--rbf", "cubic"],
            "unknown --rbf",
        ),
        (
            vec!["data.csv", "--examples", "ex.csv", "--columns", "speed,kind"],
            "'kind' is not numeric",
        ),
        (vec!["missing.csv", "--examples", "ex.csv"], "missing.csv"),
    ];
    for (args, expected) in cases {
        let mut all = args.clone();
        all.extend(base);
        all.extend(["-o", "sheet.png", "--gltf", "scene.glb"]);
        let out = shapespace(p, &all);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(err.lines().count(), 1, "{args:?}: {err}");
        assert!(err.contains(expected), "{args:?}: {err}");
        assert_eq!(listing(p), before, "{args:?} left files behind");
    }
    let out = shapespace(
        p,
        &[
            "data.csv",
            "--examples",
            "ex.csv",
            "--bases",
            "a.obj",
            "d.obj",
            "c.obj",
            "-o",
            "s.png",
        ],
    );
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("not on the connectivity"));
    assert_eq!(listing(p), before);
}
