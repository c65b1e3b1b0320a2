//! `shapespace morph` as a user meets it: shared mesh pairs with and without features,
//! the outputs it promises, and bad inputs that must give one line, exit 2 and leave the
//! output directory as it was.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;
use shapespace::mesh::io::read_soup;

fn shapespace(args: &[&std::ffi::OsStr]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shapespace"))
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("run shapespace")
}

fn os(s: &str) -> &std::ffi::OsStr {
    std::ffi::OsStr::new(s)
}

fn mesh(name: &str) -> PathBuf {
    let p = common::shared_meshes_dir().join(name);
    assert!(
        p.is_file(),
        "{} is missing: the shared meshes are required",
        p.display()
    );
    p
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Exit code 2, nothing on stdout, exactly one stderr line `shapespace: …` containing `needle`.
fn assert_one_line_error(out: &Output, needle: &str) {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(2), "exit code; stderr: {err}");
    assert!(
        out.stdout.is_empty(),
        "stdout: {}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert_eq!(err.lines().count(), 1, "one line: {err}");
    assert!(err.starts_with("shapespace: "), "{err}");
    assert!(err.contains(needle), "{err:?} should mention {needle:?}");
    assert!(!err.contains("panicked"), "{err}");
}

fn run_morph(a: &Path, b: &Path, dir: &Path, extra: &[&str]) -> Output {
    let mut args = vec![
        os("morph"),
        a.as_os_str(),
        b.as_os_str(),
        os("-o"),
        dir.as_os_str(),
    ];
    args.extend(extra.iter().map(|s| os(s)));
    shapespace(&args)
}

/// The outputs every successful morph writes, checked against the common mesh in stats.
fn check_outputs(dir: &Path, frames: usize) -> Value {
    let stats: Value =
        serde_json::from_str(&std::fs::read_to_string(dir.join("stats.json")).expect("stats.json"))
            .expect("json");
    assert_eq!(stats["frames"].as_u64(), Some(frames as u64));
    let faces = stats["common_faces"].as_u64().expect("common_faces") as usize;
    let vertices = stats["common_vertices"].as_u64().expect("common_vertices") as usize;
    for k in [0, frames - 1] {
        let f = read_soup(dir.join("frames").join(format!("{k:04}.obj"))).expect("frame reads");
        assert_eq!((f.positions.len(), f.triangles.len()), (vertices, faces));
    }
    assert!(!dir.join("frames").join(format!("{frames:04}.obj")).exists());
    let glb = std::fs::read(dir.join("morph.glb")).expect("morph.glb");
    assert_eq!(&glb[..4], b"glTF", "binary glTF magic");
    // The glTF reads back with the gltf crate: one morph target per later frame, one
    // animation of the weights, V(0) as the base positions.
    let g = gltf::Gltf::from_slice(&glb).expect("gltf crate reads morph.glb");
    let blob = g.blob.clone().expect("a BIN chunk");
    let doc = g.document;
    let mesh = doc.meshes().next().expect("one mesh");
    let prim = mesh.primitives().next().expect("one primitive");
    let targets = prim.morph_targets().count();
    let linear = stats["paths"] == "linear";
    assert_eq!(targets, if linear { 1 } else { frames - 1 });
    assert_eq!(doc.animations().count(), 1);
    let reader = prim.reader(|_| Some(&blob[..]));
    let base: Vec<[f32; 3]> = reader.read_positions().expect("positions").collect();
    let first = read_soup(dir.join("frames").join("0000.obj")).expect("frame 0");
    assert_eq!(base.len(), first.positions.len());
    for (g, p) in base.iter().zip(&first.positions) {
        for k in 0..3 {
            assert_eq!(g[k], p[k] as f32, "glTF stores V(0) rounded to f32");
        }
    }
    if let Some((report, clean)) = common::khronos_validate(&[dir.join("morph.glb")]) {
        assert!(clean, "Khronos validator: {report}");
    }
    assert_eq!(stats["quality"].as_array().map(Vec::len), Some(frames));
    stats
}

#[test]
fn spot_to_cow_morphs_with_automatic_correspondence() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let dir = tmp.path().join("out");
    let out = run_morph(&mesh("spot.obj"), &mesh("cow.off"), &dir, &["--frames", "5"]);
    assert_eq!(out.status.code(), Some(0), "{}", stderr(&out));
    let stats = check_outputs(&dir, 5);
    assert_eq!(stats["domain"], "sphere");
    assert_eq!(stats["paths"], "arap");
    assert!(stats["automatic"]["signs"].is_array(), "{}", stats["automatic"]);
    // Six axis-extreme features (fewer if one vertex is extreme twice), placed exactly.
    let features = stats["alignment"]["features"].as_u64().expect("features");
    assert!((4..=6).contains(&features));
    assert_eq!(stats["alignment"]["placed"].as_u64(), Some(features));
    let summary = String::from_utf8_lossy(&out.stdout);
    assert!(summary.contains("morph.glb"), "{summary}");
}

#[test]
fn bunny_to_spot_morphs_with_a_features_file_along_each_path() {
    let tmp = tempfile::tempdir().expect("tempdir");
    // The axis extremes of both meshes about their centroids, paired axis by axis: for
    // these two animals their cyclic orders on the spheres agree, so the pairs align.
    let features = tmp.path().join("pairs.txt");
    let ext = |name: &str| {
        let s = read_soup(mesh(name)).expect("reads");
        let n = s.positions.len() as f64;
        let c = s.positions.iter().fold([0.0; 3], |a, p| {
            [a[0] + p[0] / n, a[1] + p[1] / n, a[2] + p[2] / n]
        });
        let mut out = Vec::new();
        for (axis, &centre) in c.iter().enumerate() {
            for sign in [1.0, -1.0] {
                let best = (0..s.positions.len())
                    .max_by(|&i, &j| {
                        (sign * (s.positions[i][axis] - centre))
                            .total_cmp(&(sign * (s.positions[j][axis] - centre)))
                    })
                    .expect("non-empty");
                out.push(best);
            }
        }
        out
    };
    let (fa, fb) = (ext("bunny.off"), ext("spot.obj"));
    let text: String = fa.iter().zip(&fb).map(|(a, b)| format!("{a} {b}\n")).collect();
    std::fs::write(&features, text).expect("write features");
    for path in ["linear", "affine", "laplacian", "arap"] {
        let dir = tmp.path().join(path);
        let out = run_morph(
            &mesh("bunny.off"),
            &mesh("spot.obj"),
            &dir,
            &[
                "--features",
                features.to_str().expect("utf-8"),
                "--paths",
                path,
                "--frames",
                "3",
            ],
        );
        assert_eq!(out.status.code(), Some(0), "{path}: {}", stderr(&out));
        let stats = check_outputs(&dir, 3);
        assert_eq!(stats["paths"], path);
        assert!(stats["automatic"].is_null());
    }
}

#[test]
fn a_wrong_genus_is_refused_in_one_line() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let dir = tmp.path().join("out");
    let out = run_morph(&mesh("bob_tri.obj"), &mesh("bunny.off"), &dir, &[]);
    assert_one_line_error(&out, "genus 1");
    assert!(!dir.exists(), "no output directory");
}

#[test]
fn a_disk_with_a_closed_mesh_is_refused() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let dir = tmp.path().join("out");
    let out = run_morph(&mesh("camelhead.off"), &mesh("bunny.off"), &dir, &[]);
    assert_one_line_error(&out, "mesh A is a disk but mesh B is a closed genus-0 mesh");
    assert!(!dir.exists());
}

#[test]
fn a_features_file_that_does_not_fit_names_its_line() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let dir = tmp.path().join("out");
    let features = tmp.path().join("pairs.txt");
    std::fs::write(&features, "0 0\n1 999999\n").expect("write");
    let out = run_morph(
        &mesh("bunny.off"),
        &mesh("spot.obj"),
        &dir,
        &["--features", features.to_str().expect("utf-8")],
    );
    assert_one_line_error(&out, "line 2");
    assert!(!dir.exists());
}

#[test]
fn an_unwritable_output_leaves_everything_as_it_was() {
    let tmp = tempfile::tempdir().expect("tempdir");
    // DIR is an existing file.
    let file = tmp.path().join("taken");
    std::fs::write(&file, "keep me").expect("write");
    let out = run_morph(&mesh("bunny.off"), &mesh("spot.obj"), &file, &[]);
    assert_one_line_error(&out, "not a directory");
    assert_eq!(std::fs::read_to_string(&file).expect("still there"), "keep me");
    // DIR's parent is a file.
    let out = run_morph(&mesh("bunny.off"), &mesh("spot.obj"), &file.join("sub"), &[]);
    assert_one_line_error(&out, "cannot write here");
}

#[test]
fn a_failed_run_keeps_the_old_directory() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let dir = tmp.path().join("out");
    std::fs::create_dir(&dir).expect("mkdir");
    std::fs::write(dir.join("old.txt"), "old").expect("write");
    let out = run_morph(&mesh("fertility.off"), &mesh("bunny.off"), &dir, &[]);
    assert_one_line_error(&out, "genus 4");
    assert_eq!(std::fs::read_to_string(dir.join("old.txt")).expect("kept"), "old");
    assert_eq!(std::fs::read_dir(&dir).expect("dir").count(), 1);
}
