//! The `shapespace` binary as a user meets it: `info` on good, odd and broken files,
//! `orient` (exact outward orientation, bit-exact output), and `demo`. Every failure must
//! be exactly one line on stderr starting with `shapespace:`, with exit code 2 and no
//! panic, even with `RUST_BACKTRACE=1` set.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use serde_json::Value;

const KEYS: [&str; 8] = [
    "vertices",
    "edges",
    "faces",
    "boundary_loops",
    "components",
    "genus",
    "closed",
    "manifold",
];

/// An octahedron: 6 vertices, 12 edges, 8 faces, counterclockwise from outside.
const OCTAHEDRON_OFF: &str = "OFF\n6 8 0\n1 0 0\n-1 0 0\n0 1 0\n0 -1 0\n0 0 1\n0 0 -1\n\
3 0 2 4\n3 2 1 4\n3 1 3 4\n3 3 0 4\n3 2 0 5\n3 1 2 5\n3 3 1 5\n3 0 3 5\n";

fn shapespace(args: &[&std::ffi::OsStr]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_shapespace"))
        .args(args)
        .env("RUST_BACKTRACE", "1")
        .output()
        .expect("run shapespace")
}

fn info(path: &Path, json: bool) -> Output {
    let mut args = vec![std::ffi::OsStr::new("info"), path.as_os_str()];
    if json {
        args.push(std::ffi::OsStr::new("--json"));
    }
    shapespace(&args)
}

fn write(dir: &Path, name: &str, bytes: &[u8]) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, bytes).expect("write test file");
    path
}

fn stderr(out: &Output) -> String {
    String::from_utf8_lossy(&out.stderr).into_owned()
}

/// Exit code 2 and exactly one stderr line `shapespace: <path>: …` containing `needle`.
fn assert_input_error(out: &Output, path: &Path, needle: &str) {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(2), "exit code; stderr: {err}");
    assert!(
        out.stdout.is_empty(),
        "no output on stdout: {:?}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert_eq!(err.lines().count(), 1, "one stderr line: {err:?}");
    assert!(err.ends_with('\n'), "{err:?}");
    let prefix = format!("shapespace: {}: ", path.display());
    assert!(err.starts_with(&prefix), "{err:?} should start with {prefix:?}");
    assert!(!err.contains("panicked") && !err.contains("backtrace"), "{err:?}");
    assert!(err.contains(needle), "{err:?} should mention {needle:?}");
}

fn parse_json(out: &Output) -> serde_json::Map<String, Value> {
    assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(out));
    let text = String::from_utf8(out.stdout.clone()).expect("utf-8");
    assert_eq!(text.lines().count(), 1, "one JSON line: {text:?}");
    let Value::Object(map) = serde_json::from_str::<Value>(&text).expect("valid JSON") else {
        panic!("not a JSON object: {text}");
    };
    let keys: Vec<&str> = map.keys().map(String::as_str).collect();
    let mut expected = KEYS.to_vec();
    // `--json` adds what reading did (the human form does not).
    expected.push("ear_clipped_faces");
    expected.sort_unstable();
    let mut got = keys.clone();
    got.sort_unstable();
    assert_eq!(got, expected, "exactly the documented keys");
    // The keys also appear in the documented order on the line.
    let positions: Vec<usize> = KEYS
        .iter()
        .map(|k| text.find(&format!("\"{k}\"")).unwrap_or(usize::MAX))
        .collect();
    assert!(positions.windows(2).all(|w| w[0] < w[1]), "key order in {text}");
    map
}

#[test]
fn info_json_of_an_octahedron() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = write(dir.path(), "octa.off", OCTAHEDRON_OFF.as_bytes());
    let m = parse_json(&info(&path, true));
    let expect = [
        ("vertices", Value::from(6)),
        ("edges", Value::from(12)),
        ("faces", Value::from(8)),
        ("boundary_loops", Value::from(0)),
        ("components", Value::from(1)),
        ("genus", Value::from(0)),
        ("closed", Value::from(true)),
        ("manifold", Value::from(true)),
    ];
    for (k, v) in expect {
        assert_eq!(m[k], v, "{k}");
    }
}

#[test]
fn info_human_form_is_aligned() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = write(dir.path(), "octa.off", OCTAHEDRON_OFF.as_bytes());
    let out = info(&path, false);
    assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(&out));
    assert!(out.stderr.is_empty());
    let text = String::from_utf8(out.stdout).expect("utf-8");
    let lines: Vec<&str> = text.lines().collect();
    assert_eq!(lines.len(), KEYS.len(), "{text}");
    let column = lines[0].len() - "6".len();
    for (line, key) in lines.iter().zip(KEYS) {
        assert!(line.starts_with(&format!("{key}:")), "{line:?}");
        assert!(
            line[..column].trim_end().len() == key.len() + 1,
            "{line:?} value not aligned"
        );
        assert!(!line[column..].starts_with(' '), "{line:?} value not aligned");
    }
    assert_eq!(lines[1][column..].trim(), "12");
    assert_eq!(lines[5][column..].trim(), "0");
}

#[test]
fn info_on_a_shared_mesh_with_genus() {
    let Some(path) = common::shared_meshes()
        .into_iter()
        .find(|p| p.file_name().is_some_and(|n| n == "fertility.off"))
    else {
        eprintln!("skipped: fertility.off not found");
        return;
    };
    let m = parse_json(&info(&path, true));
    // Figures from ../shared/data/README.md.
    assert_eq!(m["vertices"], Value::from(4494));
    assert_eq!(m["faces"], Value::from(9000));
    assert_eq!(m["genus"], Value::from(4));
    assert_eq!(m["closed"], Value::from(true));
}

#[test]
fn info_reports_non_manifold_input_without_failing() {
    let dir = tempfile::tempdir().expect("tempdir");
    // Three triangles on the edge 0–1.
    let path = write(
        dir.path(),
        "fin.off",
        b"OFF\n5 3 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n",
    );
    let m = parse_json(&info(&path, true));
    assert_eq!(m["manifold"], Value::from(false));
    assert_eq!(m["faces"], Value::from(3));
    assert_eq!(m["edges"], Value::from(7));
    assert_eq!(m["components"], Value::from(1));
    assert_eq!(m["genus"], Value::Null);
    assert_eq!(m["boundary_loops"], Value::Null);
    // The human form says so too.
    let out = info(&path, false);
    assert_eq!(out.status.code(), Some(0));
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(
        text.lines()
            .any(|l| l.starts_with("manifold:") && l.ends_with("false")),
        "{text}"
    );
}

#[test]
fn info_reports_a_bow_tie_as_non_manifold() {
    let dir = tempfile::tempdir().expect("tempdir");
    // Two triangles sharing only vertex 0.
    let path = write(
        dir.path(),
        "bowtie.obj",
        b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv -1 0 0\nv 0 -1 0\nf 1 2 3\nf 1 4 5\n",
    );
    let m = parse_json(&info(&path, true));
    assert_eq!(m["manifold"], Value::from(false));
    assert_eq!(m["components"], Value::from(1));
    assert_eq!(m["closed"], Value::from(false));
}

#[test]
fn missing_file_is_an_input_error() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("does-not-exist.off");
    assert_input_error(&info(&path, true), &path, "No such file");
    assert_input_error(&info(&path, false), &path, "No such file");
}

#[test]
fn directory_is_an_input_error() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = dir.path().join("meshes.off");
    std::fs::create_dir(&path).expect("mkdir");
    assert_input_error(&info(&path, true), &path, "");
}

#[test]
fn malformed_file_is_an_input_error_with_a_line_number() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = write(
        dir.path(),
        "bad.off",
        b"OFF\n3 1 0\n0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n",
    );
    assert_input_error(&info(&path, true), &path, "line 4");
    let path = write(dir.path(), "truncated.off", b"OFF\n3 1 0\n0 0 0\n1 0 0\n");
    assert_input_error(&info(&path, true), &path, "end of file");
    let path = write(dir.path(), "empty.obj", b"");
    let out = info(&path, true);
    // An empty OBJ is a valid file with nothing in it, or an error; never a panic.
    if out.status.code() != Some(0) {
        assert_input_error(&out, &path, "");
    }
    let path = write(dir.path(), "garbage.ply", b"\x00\xffnot a ply header\n");
    assert_input_error(&info(&path, true), &path, "");
    let path = write(
        dir.path(),
        "short.ply",
        b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\n\
property float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n\x00\x00",
    );
    assert_input_error(&info(&path, true), &path, "byte");
}

#[test]
fn unknown_extension_is_an_input_error() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = write(dir.path(), "mesh.stl", OCTAHEDRON_OFF.as_bytes());
    assert_input_error(&info(&path, true), &path, "stl");
    let path = write(dir.path(), "mesh", OCTAHEDRON_OFF.as_bytes());
    assert_input_error(&info(&path, false), &path, "");
}

#[test]
fn nan_and_infinite_coordinates_are_input_errors() {
    let dir = tempfile::tempdir().expect("tempdir");
    let nan = OCTAHEDRON_OFF.replacen("0 0 1\n", "0 nan 1\n", 1);
    let path = write(dir.path(), "nan.off", nan.as_bytes());
    assert_input_error(&info(&path, true), &path, "non-finite");
    let inf = "v 0 0 0\nv 1 0 0\nv 0 inf 0\nf 1 2 3\n";
    let path = write(dir.path(), "inf.obj", inf.as_bytes());
    assert_input_error(&info(&path, false), &path, "non-finite");
}

#[test]
fn out_of_range_index_is_an_input_error() {
    let dir = tempfile::tempdir().expect("tempdir");
    let path = write(
        dir.path(),
        "range.off",
        b"OFF\n3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 3\n",
    );
    assert_input_error(&info(&path, true), &path, "vertex 3");
}

#[test]
fn usage_errors_exit_2_without_panic() {
    for args in [
        vec![],
        vec!["info"],
        vec!["info", "a.off", "--no-such-flag"],
        vec!["frobnicate"],
    ] {
        let args: Vec<&std::ffi::OsStr> = args.iter().map(std::ffi::OsStr::new).collect();
        let out = shapespace(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {}", stderr(&out));
        assert!(!stderr(&out).contains("panicked"));
    }
    let out = shapespace(&[std::ffi::OsStr::new("--help")]);
    assert_eq!(out.status.code(), Some(0));
    let help = String::from_utf8_lossy(&out.stdout);
    assert!(help.contains("info") && help.contains("demo"), "{help}");
}

#[test]
fn demo_writes_meshes_whose_info_matches_what_it_printed() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out_dir = dir.path().join("out");
    let out = Command::new(env!("CARGO_BIN_EXE_shapespace"))
        .args(["demo", "--subdivisions", "3", "-o"])
        .arg(&out_dir)
        .output()
        .expect("run demo");
    let text = String::from_utf8_lossy(&out.stdout).into_owned();
    assert_eq!(
        out.status.code(),
        Some(0),
        "stdout: {text}\nstderr: {}",
        stderr(&out)
    );
    assert!(
        text.lines().any(|l| l.starts_with("[1/")),
        "progress lines: {text}"
    );
    // The info of the common mesh, then one line naming what to open.
    let printed: Vec<&str> = text
        .lines()
        .filter(|l| !l.starts_with('[') && !l.starts_with("open "))
        .collect();
    assert!(
        text.lines()
            .last()
            .is_some_and(|l| l.starts_with("open ") && l.contains("morph.glb")),
        "{text}"
    );
    // The inputs: a blob of 642 vertices and a bent capsule one subdivision coarser.
    for (name, vertices, faces) in [("blob.off", 642, 1280), ("bent.ply", 162, 320)] {
        let m = parse_json(&info(&out_dir.join(name), true));
        assert_eq!(m["vertices"], Value::from(vertices), "{name}");
        assert_eq!(m["faces"], Value::from(faces), "{name}");
        assert_eq!(m["genus"], Value::from(0));
        assert_eq!(m["closed"], Value::from(true));
        assert_eq!(m["manifold"], Value::from(true));
    }
    // The common mesh: both geometries on one closed genus-0 topology, whose info is what
    // the demo printed last.
    for name in ["common-blob.obj", "common-bent.obj", "halfway.obj"] {
        let path = out_dir.join(name);
        let m = parse_json(&info(&path, true));
        assert_eq!(m["genus"], Value::from(0), "{name}");
        assert_eq!(m["closed"], Value::from(true), "{name}");
        assert!(
            m["vertices"].as_u64().unwrap_or(0) > 642,
            "the overlay adds vertices: {name}"
        );
        let human = info(&path, false);
        let human = String::from_utf8_lossy(&human.stdout).into_owned();
        assert_eq!(
            human.lines().collect::<Vec<_>>(),
            printed,
            "demo printed the info of {name}"
        );
    }
    // No temporary files are left beside the results.
    let mut names: Vec<String> = std::fs::read_dir(&out_dir)
        .expect("read out dir")
        .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
        .collect();
    names.sort();
    assert_eq!(
        names,
        [
            "bent.ply",
            "blob.off",
            "common-bent.obj",
            "common-blob.obj",
            "frames",
            "halfway.obj",
            "morph.glb",
            "preview.png",
            "stats.json"
        ],
        "{names:?}"
    );
}

#[test]
fn demo_into_an_unwritable_place_is_an_input_error() {
    let dir = tempfile::tempdir().expect("tempdir");
    let blocker = write(dir.path(), "file", b"x");
    let target = blocker.join("sub");
    let out = Command::new(env!("CARGO_BIN_EXE_shapespace"))
        .args(["demo", "-o"])
        .arg(&target)
        .output()
        .expect("run demo");
    let err = stderr(&out);
    assert_eq!(out.status.code(), Some(2), "{err}");
    let last: Vec<&str> = err.lines().collect();
    assert_eq!(last.len(), 1, "{err:?}");
    assert!(
        last[0].starts_with("shapespace: ") && !err.contains("panicked"),
        "{err:?}"
    );
}

// ---- orient ------------------------------------------------------------------------

fn orient(input: &Path, output: &Path, flags: &[&str]) -> Output {
    let mut args = vec![
        std::ffi::OsStr::new("orient"),
        input.as_os_str(),
        std::ffi::OsStr::new("-o"),
        output.as_os_str(),
    ];
    args.extend(flags.iter().map(std::ffi::OsStr::new));
    shapespace(&args)
}

/// The one JSON line of `orient --json`.
fn orient_json(out: &Output) -> Value {
    assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(out));
    let text = String::from_utf8(out.stdout.clone()).expect("utf-8");
    assert_eq!(text.lines().count(), 1, "one JSON line: {text:?}");
    serde_json::from_str(&text).expect("valid JSON")
}

fn soup(path: &Path) -> shapespace::mesh::io::Soup {
    shapespace::mesh::io::read_soup(path).expect("readable output")
}

fn same_bits(a: &[[f64; 3]], b: &[[f64; 3]]) -> bool {
    a.len() == b.len()
        && a.iter()
            .zip(b)
            .all(|(p, q)| p.map(f64::to_bits) == q.map(f64::to_bits))
}

fn shared(name: &str) -> Option<PathBuf> {
    let path = common::shared_meshes_dir().join(name);
    if !path.is_file() {
        eprintln!("skipped: {} not found", path.display());
        return None;
    }
    Some(path)
}

#[test]
fn orient_turns_the_inward_horse_outward() {
    let Some(horse) = shared("horse.obj") else {
        return;
    };
    let dir = tempfile::tempdir().expect("tempdir");
    let out_path = dir.path().join("horse.ply");
    let report = orient_json(&orient(&horse, &out_path, &["--json"]));
    let expect = serde_json::json!({
        "components": 1, "open": 0, "reversed": 1, "signs_before": [-1], "signs_after": [1]
    });
    assert_eq!(report, expect);
    // The written mesh faces outward, by the library's exact test, with every position
    // bit for bit and every face reversed in place.
    let mesh = shapespace::mesh::io::load(&out_path).expect("valid output");
    assert_eq!(mesh.facings(), Ok(vec![shapespace::mesh::Facing::Outward]));
    let (before, after) = (soup(&horse), soup(&out_path));
    assert!(same_bits(&before.positions, &after.positions));
    let reversed: Vec<[u32; 3]> = before.triangles.iter().map(|&[a, b, c]| [a, c, b]).collect();
    assert_eq!(after.triangles, reversed);
    // Orienting the result again changes nothing.
    let again = orient_json(&orient(&out_path, &dir.path().join("again.off"), &["--json"]));
    assert_eq!(again["reversed"], Value::from(0));
    assert_eq!(again["signs_before"], serde_json::json!([1]));
}

#[test]
fn orient_leaves_an_outward_mesh_bitwise_unchanged() {
    let Some(bunny) = shared("bunny.off") else {
        return;
    };
    let dir = tempfile::tempdir().expect("tempdir");
    for name in ["bunny.off", "bunny.obj", "bunny.ply"] {
        let out_path = dir.path().join(name);
        let out = orient(&bunny, &out_path, &[]);
        assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(&out));
        let text = String::from_utf8_lossy(&out.stdout);
        assert_eq!(
            text,
            "components: 1 (0 open), reversed: 0\ncomponent 0: volume positive, kept\n"
        );
        let (before, after) = (soup(&bunny), soup(&out_path));
        assert!(same_bits(&before.positions, &after.positions), "{name}");
        assert_eq!(before.triangles, after.triangles, "{name}");
    }
}

#[test]
fn orient_reverse_twice_gives_the_original_faces_back() {
    let dir = tempfile::tempdir().expect("tempdir");
    // A closed mesh and one with boundary (a square of two triangles).
    let octa = write(dir.path(), "octa.off", OCTAHEDRON_OFF.as_bytes());
    let square = write(
        dir.path(),
        "square.obj",
        b"v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3\nf 1 3 4\n",
    );
    let signs = [
        (&octa, [1, -1].map(Value::from)),
        (&square, [Value::Null, Value::Null]),
    ];
    for (input, [before, after]) in signs {
        let once = dir.path().join("once.obj");
        let twice = dir.path().join("twice.off");
        let report = orient_json(&orient(input, &once, &["--reverse", "--json"]));
        assert_eq!(report["reversed"], Value::from(1), "{report}");
        assert_eq!(report["signs_before"], Value::Array(vec![before]));
        assert_eq!(report["signs_after"], Value::Array(vec![after]));
        let out = orient(&once, &twice, &["--reverse"]);
        assert_eq!(out.status.code(), Some(0), "stderr: {}", stderr(&out));
        assert!(String::from_utf8_lossy(&out.stdout).contains("reversed: 1"));
        let (original, once, twice) = (soup(input), soup(&once), soup(&twice));
        assert_ne!(once.triangles, original.triangles);
        assert_eq!(twice.triangles, original.triangles);
        assert!(same_bits(&twice.positions, &original.positions));
    }
    // Without --reverse a mesh with boundary is reported and kept.
    let kept = dir.path().join("kept.off");
    let report = orient_json(&orient(&square, &kept, &["--json"]));
    assert_eq!(
        (report["open"].clone(), report["reversed"].clone()),
        (Value::from(1), Value::from(0))
    );
    assert_eq!(soup(&kept).triangles, soup(&square).triangles);
}

#[test]
fn orient_refuses_bad_input_with_one_line_and_writes_nothing() {
    let dir = tempfile::tempdir().expect("tempdir");
    let inputs = dir.path().join("in");
    let outputs = dir.path().join("out");
    std::fs::create_dir(&inputs).expect("mkdir");
    std::fs::create_dir(&outputs).expect("mkdir");
    let nan = OCTAHEDRON_OFF.replacen("0 0 1\n", "0 nan 1\n", 1);
    // A flat square covered on both sides: closed, volume exactly 0.
    let flat = "v 0.1 0.2 0.7\nv 1.7 0.3 0.7\nv 1.9 1.1 0.7\nv 0.3 1.3 0.7\n\
                f 1 2 3\nf 1 3 4\nf 2 1 4\nf 2 4 3\n";
    let cases: [(&str, &[u8], &str); 5] = [
        (
            "fin.off",
            b"OFF\n5 3 0\n0 0 0\n1 0 0\n0 1 0\n0 -1 0\n0 0 1\n3 0 1 2\n3 1 0 3\n3 0 1 4\n",
            "non-manifold",
        ),
        (
            "twisted.obj",
            b"v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 -1 0\nf 1 2 3\nf 1 2 4\n",
            "oriented inconsistently",
        ),
        ("nan.off", nan.as_bytes(), "non-finite"),
        ("flat.obj", flat.as_bytes(), "volume exactly 0"),
        (
            "bad.off",
            b"OFF\n3 1 0\n0 0 0\n1 zero 0\n0 1 0\n3 0 1 2\n",
            "line 4",
        ),
    ];
    let target = outputs.join("result.off");
    for (name, bytes, needle) in cases {
        let path = write(&inputs, name, bytes);
        assert_input_error(&orient(&path, &target, &[]), &path, needle);
    }
    let missing = inputs.join("missing.off");
    assert_input_error(&orient(&missing, &target, &[]), &missing, "No such file");
    // An output format that would not keep the positions bit for bit, or none at all.
    let octa = write(&inputs, "octa.off", OCTAHEDRON_OFF.as_bytes());
    for bad in ["result.glb", "result.stl", "result"] {
        let out_path = outputs.join(bad);
        assert_input_error(&orient(&octa, &out_path, &[]), &out_path, "unknown mesh format");
    }
    // --reverse does not look at the volume, so a flat mesh is fine there.
    let flat_path = inputs.join("flat.obj");
    let out = orient(&flat_path, &outputs.join("flat.off"), &["--reverse", "--json"]);
    assert_eq!(orient_json(&out)["signs_before"], serde_json::json!([0]));
    // Nothing but that last result was written, not even a temporary file.
    let names: Vec<String> = std::fs::read_dir(&outputs)
        .expect("read out dir")
        .filter_map(|e| e.ok().map(|e| e.file_name().to_string_lossy().into_owned()))
        .collect();
    assert_eq!(names, ["flat.off"]);
}

/// An output that is one of the inputs (the same file, also through a link, or an output
/// directory holding an input) is refused with exit 2 and the input left as it was;
/// `--force` writes anyway.
#[test]
fn an_output_over_an_input_is_refused_unless_forced() {
    let dir = tempfile::tempdir().expect("tempdir");
    let octa = write(dir.path(), "octa.off", OCTAHEDRON_OFF.as_bytes());
    let link = dir.path().join("link.off");
    std::os::unix::fs::symlink(&octa, &link).expect("symlink");
    let octa_b = write(dir.path(), "b.off", OCTAHEDRON_OFF.as_bytes());
    for output in [&octa, &link] {
        let out = shapespace(&[
            "orient".as_ref(),
            octa.as_os_str(),
            "-o".as_ref(),
            output.as_os_str(),
        ]);
        assert_input_error(&out, output, "would overwrite the input");
        assert_eq!(std::fs::read_to_string(&octa).expect("read"), OCTAHEDRON_OFF);
    }
    // An output directory (replaced whole) that holds an input.
    let out = shapespace(&[
        "morph".as_ref(),
        octa.as_os_str(),
        octa_b.as_os_str(),
        "-o".as_ref(),
        dir.path().as_os_str(),
    ]);
    assert_input_error(&out, dir.path(), "would overwrite the input");
    assert!(octa.exists() && octa_b.exists());
    // --force, before or after the subcommand.
    for args in [
        vec![
            "--force".as_ref(),
            "orient".as_ref(),
            octa.as_os_str(),
            "-o".as_ref(),
            octa.as_os_str(),
        ],
        vec![
            "orient".as_ref(),
            octa.as_os_str(),
            "-o".as_ref(),
            octa.as_os_str(),
            "--force".as_ref(),
        ],
    ] {
        let out = shapespace(&args);
        assert_eq!(out.status.code(), Some(0), "{args:?}: {}", stderr(&out));
        let written = shapespace::mesh::io::load(&octa).expect("still a mesh");
        assert_eq!(written.topology.face_count(), 8);
    }
}
