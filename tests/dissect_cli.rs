//! The `dissect` and `morph2d` commands: outputs written and well-formed, exit code 2
//! and no output for bad input.

use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_shapespace"))
}

fn write_polygon(path: &std::path::Path, pts: &[[f64; 2]]) {
    let text: String = pts.iter().map(|p| format!("{} {}\n", p[0], p[1])).collect();
    std::fs::write(path, text).expect("write polygon");
}

#[test]
fn dissect_and_morph2d_write_their_outputs() {
    let dir = tempfile::tempdir().expect("tempdir");
    let (a, b) = (dir.path().join("a.txt"), dir.path().join("b.txt"));
    use shapespace::dissect::shapes::{polygon, Shape};
    write_polygon(&a, &polygon(Shape::Star, 40, 1));
    write_polygon(&b, &polygon(Shape::Comb, 40, 2));
    let out = dir.path().join("common.off");
    let other = dir.path().join("other.off");
    let pairs = dir.path().join("pairs.txt");
    std::fs::write(&pairs, "0 0\n20 10\n").expect("pairs");
    let o = bin()
        .args(["dissect"])
        .args([&a, &b])
        .arg("--pairs")
        .arg(&pairs)
        .arg("-o")
        .arg(&out)
        .arg("--other")
        .arg(&other)
        .output()
        .expect("run dissect");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value = serde_json::from_slice(&o.stdout).expect("json line");
    let ma = shapespace::mesh::io::load(&out).expect("A's geometry");
    let mb = shapespace::mesh::io::load(&other).expect("B's geometry");
    assert_eq!(ma.topology.face_count(), mb.topology.face_count());
    assert_eq!(json["triangles"].as_u64(), Some(ma.topology.face_count() as u64));

    let frames = dir.path().join("frames");
    let o = bin()
        .arg("morph2d")
        .args([&a, &b])
        .arg("--pairs")
        .arg(&pairs)
        .args(["--paths", "arap", "--frames", "5", "-o"])
        .arg(&frames)
        .output()
        .expect("run morph2d");
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    for f in [
        "frame_000.svg",
        "frame_004.svg",
        "strip.svg",
        "strip.png",
        "stats.json",
    ] {
        assert!(frames.join(f).is_file(), "{f}");
    }
    let png = std::fs::read(frames.join("strip.png")).expect("png");
    assert_eq!(&png[1..4], b"PNG");
    let stats: serde_json::Value =
        serde_json::from_slice(&std::fs::read(frames.join("stats.json")).expect("stats")).expect("json");
    let paths = stats["paths"].as_array().expect("paths");
    assert_eq!(paths.len(), 4);
    for p in paths {
        let flips = p["flipped_per_frame"].as_array().expect("per frame");
        assert_eq!(flips.len(), 5);
        // t = 0 is A itself for every path (arap's least-squares t = 1 is B only up to
        // rounding, which can flip a sliver, so only linear is held to it).
        assert_eq!(flips[0].as_u64(), Some(0), "{}", p["paths"]);
        if p["paths"] == "linear" {
            assert_eq!(flips[4].as_u64(), Some(0));
        }
    }
}

#[test]
fn bad_input_exits_2_and_writes_nothing() {
    let dir = tempfile::tempdir().expect("tempdir");
    let (a, b) = (dir.path().join("a.txt"), dir.path().join("b.txt"));
    write_polygon(&a, &[[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]]);
    write_polygon(&b, &[[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]]);
    let out = dir.path().join("common.off");
    let o = bin()
        .arg("dissect")
        .args([&a, &b])
        .arg("-o")
        .arg(&out)
        .output()
        .expect("run");
    assert_eq!(o.status.code(), Some(2));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(
        err.starts_with("shapespace: ") && err.contains("not simple"),
        "{err}"
    );
    assert_eq!(err.lines().count(), 1);
    assert!(!out.exists());
    let frames = dir.path().join("frames");
    let o = bin()
        .arg("morph2d")
        .args([&b, &b])
        .args(["--paths", "spline", "-o"])
        .arg(&frames)
        .output()
        .expect("run");
    assert_eq!(o.status.code(), Some(2));
    assert!(!frames.exists());
}
