//! What the commands write and say about it: every `-o` by extension (read back by the
//! readers), `--quiet` and the closing line listing the files written, and vertices that
//! no face uses in `orient`, `align` and `morph` (dropped for the work, the files'
//! numbering kept).

mod common;

use std::ffi::OsStr;
use std::path::Path;
use std::process::Output;

use common::{octahedron_obj, with_isolated_vertex};
use shapespace::mesh::io::{read_soup, Soup};

fn run(dir: &Path, args: &[&str]) -> Output {
    std::process::Command::new(env!("CARGO_BIN_EXE_shapespace"))
        .current_dir(dir)
        .args(args.iter().map(OsStr::new))
        .output()
        .expect("run shapespace")
}

#[track_caller]
fn ok(dir: &Path, args: &[&str]) -> (String, String) {
    let out = run(dir, args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(0), "{args:?}: {stderr}");
    (String::from_utf8_lossy(&out.stdout).into_owned(), stderr)
}

fn soup(path: &Path) -> Soup {
    read_soup(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()))
}

fn bits(p: &[[f64; 3]]) -> Vec<[u64; 3]> {
    p.iter().map(|q| q.map(f64::to_bits)).collect()
}

/// `triangles` with every vertex index from `k` on moved up by one (a vertex inserted
/// at `k`).
fn shifted(triangles: &[[u32; 3]], k: usize) -> Vec<[u32; 3]> {
    let up = |v: u32| if v as usize >= k { v + 1 } else { v };
    triangles.iter().map(|t| t.map(up)).collect()
}

/// The same soup written as OFF and as `ext` reads back with the same positions, bit for
/// bit, and the same triangles.
#[track_caller]
fn same_soup(off: &Path, other: &Path) {
    let (a, b) = (soup(off), soup(other));
    assert_eq!(bits(&a.positions), bits(&b.positions), "{}", other.display());
    assert_eq!(a.triangles, b.triangles, "{}", other.display());
}

#[test]
fn every_mesh_output_follows_its_extension() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    for ext in ["off", "obj", "ply"] {
        ok(d, &["gen", "plane", "30", "2", "-o", &format!("p.{ext}")]);
        ok(d, &["gen", "sphere", "40", "3", "-o", &format!("s.{ext}")]);
        ok(d, &["gen", "plane", "45", "5", "-o", &format!("q.{ext}")]);
    }
    for name in ["p", "s", "q"] {
        for ext in ["obj", "ply"] {
            same_soup(&d.join(format!("{name}.off")), &d.join(format!("{name}.{ext}")));
        }
    }
    for ext in ["off", "obj", "ply"] {
        ok(
            d,
            &[
                "overlay",
                "--domain",
                "plane",
                "p.off",
                "q.off",
                "-o",
                &format!("o.{ext}"),
                "--common",
                &format!("c.{ext}"),
            ],
        );
        ok(
            d,
            &["param", "--domain", "disk", "p.off", "-o", &format!("e.{ext}")],
        );
        std::fs::write(d.join("f.txt"), "0 0\n").expect("write");
        ok(
            d,
            &[
                "align",
                "s.off",
                "s.off",
                "--features",
                "f.txt",
                "-o",
                &format!("al.{ext}"),
            ],
        );
    }
    for name in ["o", "c", "e", "al"] {
        for ext in ["obj", "ply"] {
            same_soup(&d.join(format!("{name}.off")), &d.join(format!("{name}.{ext}")));
        }
    }
    // An unknown extension is bad input: exit 2, one line, no file.
    let out = run(d, &["gen", "plane", "30", "2", "-o", "p.xyz"]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(String::from_utf8_lossy(&out.stderr).lines().count(), 1);
    assert!(!d.join("p.xyz").exists());
}

#[test]
fn the_closing_line_lists_what_was_written_and_quiet_silences_it() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    let (_, stderr) = ok(d, &["gen", "sphere", "40", "3", "-o", "s.off"]);
    assert_eq!(stderr.trim(), "shapespace: wrote s.off");
    let (_, stderr) = ok(
        d,
        &[
            "overlay", "--domain", "sphere", "s.off", "s.off", "-o", "o.off", "--common", "c.ply",
        ],
    );
    assert_eq!(stderr.trim(), "shapespace: wrote o.off, c.ply");
    // Only the outputs asked for are listed, and a command that writes nothing is silent.
    let (_, stderr) = ok(
        d,
        &[
            "overlay", "--domain", "sphere", "s.off", "s.off", "--common", "c2.obj",
        ],
    );
    assert_eq!(stderr.trim(), "shapespace: wrote c2.obj");
    let (_, stderr) = ok(d, &["info", "s.off"]);
    assert_eq!(stderr, "");
    // --quiet, before or after the subcommand: no progress and no closing line, but the
    // stdout result and the file are the same.
    for args in [
        ["--quiet", "gen", "sphere", "40", "3", "-o", "q.off"],
        ["gen", "sphere", "40", "3", "-o", "q.off", "-q"],
    ] {
        let (stdout, stderr) = ok(d, &args);
        assert_eq!((stdout.as_str(), stderr.as_str()), ("", ""), "{args:?}");
        assert_eq!(
            std::fs::read(d.join("q.off")).expect("read"),
            std::fs::read(d.join("s.off")).expect("read")
        );
    }
    // A warning is not progress: --quiet keeps it.
    let input = d.join("s.off");
    with_isolated_vertex(&input, &d.join("si.off"), 3, "9 9 9");
    let (_, stderr) = ok(d, &["-q", "orient", "si.off", "-o", "si-out.off"]);
    assert!(
        stderr.contains("dropped 1 vertex that no face uses (0-based 3)"),
        "{stderr}"
    );
    assert!(!stderr.contains("wrote"), "{stderr}");
}

/// `orient` drops a vertex no face uses for the work and writes it back where it was:
/// the output has the input's numbering and every position bit for bit.
#[test]
fn orient_keeps_a_vertex_no_face_uses_in_place() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    // An inward octahedron: every face reversed.
    let outward = octahedron_obj([1.0, 2.0, 0.5]);
    let inward: String = outward
        .lines()
        .map(|l| match l.strip_prefix("f ") {
            Some(rest) => {
                let v: Vec<&str> = rest.split_whitespace().collect();
                format!("f {} {} {}\n", v[0], v[2], v[1])
            }
            None => format!("{l}\n"),
        })
        .collect();
    std::fs::write(d.join("in.obj"), inward).expect("write");
    ok(d, &["orient", "in.obj", "-o", "in.off"]);
    // in.off is the outward octahedron in OFF; now the same input with an unused vertex.
    let (k, at) = (2, "0.125 -3 7");
    ok(d, &["orient", "--reverse", "in.off", "-o", "rev.off"]);
    with_isolated_vertex(&d.join("rev.off"), &d.join("rev-iso.off"), k, at);
    let (_, stderr) = ok(d, &["orient", "rev-iso.off", "-o", "out.obj"]);
    assert!(
        stderr.contains("dropped 1 vertex that no face uses (0-based 2)"),
        "{stderr}"
    );
    let (input, out, expected) = (
        soup(&d.join("rev-iso.off")),
        soup(&d.join("out.obj")),
        soup(&d.join("in.off")),
    );
    assert_eq!(bits(&out.positions), bits(&input.positions));
    let want = shifted(&expected.triangles, k);
    assert_eq!(
        out.triangles, want,
        "faced outward again, in the file's numbering"
    );
}

/// `align` reads a features file numbered like the files, drops the unused vertex of B
/// for the work, and writes B's aligned embedding in B's numbering: without that vertex
/// it is byte for byte the output for B without it.
#[test]
fn align_numbers_features_and_output_like_the_files() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    ok(d, &["gen", "sphere", "60", "7", "-o", "a.off"]);
    ok(d, &["gen", "sphere", "50", "8", "-o", "b.off"]);
    let k = 4;
    with_isolated_vertex(&d.join("b.off"), &d.join("bi.off"), k, "0 0 1");
    std::fs::write(d.join("f.txt"), "0 0\n10 20\n30 40\n").expect("write");
    // The same pairs in bi.off's numbering: B's vertices from k on moved up by one.
    std::fs::write(d.join("fi.txt"), "0 0\n10 21\n30 41\n").expect("write");
    ok(
        d,
        &[
            "align",
            "a.off",
            "b.off",
            "--features",
            "f.txt",
            "-o",
            "clean.off",
        ],
    );
    let (_, stderr) = ok(
        d,
        &[
            "align",
            "a.off",
            "bi.off",
            "--features",
            "fi.txt",
            "-o",
            "iso.off",
        ],
    );
    assert!(
        stderr.contains("dropped 1 vertex that no face uses (0-based 4)"),
        "{stderr}"
    );
    let (clean, iso) = (soup(&d.join("clean.off")), soup(&d.join("iso.off")));
    assert_eq!(iso.positions.len(), clean.positions.len() + 1);
    assert_eq!(
        iso.positions[k],
        [0.0, 0.0, 1.0],
        "the unused vertex stays where it was"
    );
    let mut without = iso.positions.clone();
    without.remove(k);
    assert_eq!(bits(&without), bits(&clean.positions));
    assert_eq!(iso.triangles, shifted(&clean.triangles, k));
    // A pair on the unused vertex is bad input that names it.
    std::fs::write(d.join("bad.txt"), "0 0\n10 4\n").expect("write");
    let out = run(
        d,
        &["align", "a.off", "bi.off", "--features", "bad.txt", "-o", "x.off"],
    );
    assert_eq!(out.status.code(), Some(2));
    let msg = String::from_utf8_lossy(&out.stderr);
    assert!(msg.contains("line 2: vertex 4 of B is used by no face"), "{msg}");
    assert!(!d.join("x.off").exists());
}

/// `morph` takes meshes with unused vertices and a features file in the files'
/// numbering, and gives the same common mesh as without the unused vertex.
#[test]
fn morph_takes_meshes_with_a_vertex_no_face_uses() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    std::fs::write(d.join("a.obj"), octahedron_obj([1.0, 1.0, 1.0])).expect("write");
    std::fs::write(d.join("b.obj"), octahedron_obj([2.0, 0.5, 1.0])).expect("write");
    ok(d, &["orient", "a.obj", "-o", "a.off"]);
    ok(d, &["orient", "b.obj", "-o", "b.off"]);
    with_isolated_vertex(&d.join("a.off"), &d.join("ai.off"), 0, "5 5 5");
    std::fs::write(d.join("f.txt"), "0 0\n2 2\n4 4\n").expect("write");
    std::fs::write(d.join("fi.txt"), "1 0\n3 2\n5 4\n").expect("write");
    let args = |a: &str, f: &str, o: &str| {
        [
            "morph",
            a,
            "b.off",
            "--features",
            f,
            "--frames",
            "3",
            "--paths",
            "linear",
            "-o",
            o,
            "--json",
        ]
        .map(String::from)
    };
    let (clean, _) = ok(d, &args("a.off", "f.txt", "m").each_ref().map(String::as_str));
    let (iso, stderr) = ok(d, &args("ai.off", "fi.txt", "mi").each_ref().map(String::as_str));
    assert!(
        stderr.contains("dropped 1 vertex that no face uses (0-based 0)"),
        "{stderr}"
    );
    let (clean, iso): (serde_json::Value, serde_json::Value) = (
        serde_json::from_str(&clean).expect("json"),
        serde_json::from_str(&iso).expect("json"),
    );
    assert_eq!(clean["common_vertices"], iso["common_vertices"]);
    assert_eq!(clean["common_faces"], iso["common_faces"]);
    assert_eq!(
        std::fs::read(d.join("m/frames/0002.obj")).expect("read"),
        std::fs::read(d.join("mi/frames/0002.obj")).expect("read"),
        "the last frame is B on the same common mesh"
    );
}

/// A command with several outputs writes all of them or none: when the last cannot be
/// written, the first is not left behind and an older file at its place is untouched.
#[test]
fn several_outputs_are_committed_together() {
    let dir = tempfile::tempdir().expect("tempdir");
    let d = dir.path();
    ok(d, &["gen", "sphere", "40", "3", "-o", "s.off"]);
    std::fs::write(d.join("old.off"), "old").expect("write");
    std::fs::write(d.join("f.txt"), "0 0\n").expect("write");
    for args in [
        vec![
            "overlay",
            "--domain",
            "sphere",
            "s.off",
            "s.off",
            "-o",
            "new.off",
            "--common",
            "no/such/dir/c.off",
        ],
        vec![
            "overlay",
            "--domain",
            "sphere",
            "s.off",
            "s.off",
            "-o",
            "old.off",
            "--common",
            "no/such/dir/c.off",
        ],
        vec![
            "overlay", "--domain", "sphere", "s.off", "s.off", "-o", "new.off", "--common", "c.xyz",
        ],
        vec![
            "align",
            "s.off",
            "s.off",
            "--features",
            "f.txt",
            "--refine",
            "s.off",
            "--refined-mesh",
            "new.off",
            "-o",
            "no/such/dir/x.off",
        ],
    ] {
        let out = run(d, &args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert_eq!(
            String::from_utf8_lossy(&out.stderr).lines().count(),
            1,
            "{args:?}"
        );
        assert!(!d.join("new.off").exists(), "{args:?}");
        assert_eq!(
            std::fs::read_to_string(d.join("old.off")).expect("read"),
            "old",
            "{args:?}"
        );
        let leftovers: Vec<_> = std::fs::read_dir(d)
            .expect("list")
            .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
            .filter(|n| n.starts_with('.'))
            .collect();
        assert!(leftovers.is_empty(), "{args:?}: {leftovers:?}");
    }
}
