//! `tests/oracles/verify.sh`, the check a user runs on their own files: it passes where
//! shapespace agrees with CGAL and OpenMesh, and it reports a disagreement (with exit 1)
//! when the oracle says otherwise.

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn verify(args: &[&std::ffi::OsStr], oracle_dir: &Path) -> Output {
    Command::new(
        common::repo_root()
            .join("tests")
            .join("oracles")
            .join("verify.sh"),
    )
    .args(args)
    .env("SHAPESPACE_BIN", env!("CARGO_BIN_EXE_shapespace"))
    .env("SHAPESPACE_ORACLE_DIR", oracle_dir)
    .output()
    .expect("run verify.sh")
}

fn lines(out: &Output) -> Vec<String> {
    String::from_utf8_lossy(&out.stdout)
        .lines()
        .map(str::to_string)
        .collect()
}

/// Exit 0 and `count` lines, each `pass KIND …`.
#[track_caller]
fn assert_passes(out: &Output, kind: &str, count: usize) {
    let got = lines(out);
    assert_eq!(
        out.status.code(),
        Some(0),
        "{got:?} {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(got.len(), count, "{got:?}");
    let prefix = format!("pass {kind} ");
    assert!(got.iter().all(|l| l.starts_with(&prefix)), "{got:?}");
}

fn gen(domain: &str, n: &str, seed: &str, to: &Path) {
    let out = Command::new(env!("CARGO_BIN_EXE_shapespace"))
        .args(["gen", domain, n, seed, "-o"])
        .arg(to)
        .output()
        .expect("run gen");
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
}

/// The directory of the three oracles, or `None` (a skip, or a failure under
/// `SHAPESPACE_REQUIRE_ORACLES=1`).
fn oracle_dir() -> Option<PathBuf> {
    let mut dir = None;
    for name in ["om_stats", "cgal_param", "cgal_overlay"] {
        dir = Some(common::oracle(name)?.parent().expect("oracle dir").to_path_buf());
    }
    dir
}

#[test]
fn verify_passes_where_shapespace_agrees_with_the_oracles() {
    let Some(oracles) = oracle_dir() else { return };
    let meshes = common::shared_meshes_dir();
    let tmp = tempfile::tempdir().expect("tempdir");

    // info: three shared meshes (OFF and OBJ, closed and a disk).
    let files: Vec<PathBuf> = ["bunny.off", "spot.obj", "camelhead.off"]
        .iter()
        .map(|f| meshes.join(f))
        .collect();
    let mut args: Vec<&std::ffi::OsStr> = vec!["info".as_ref()];
    args.extend(files.iter().map(|f| f.as_os_str()));
    assert_passes(&verify(&args, &oracles), "info", 3);

    // param: the shared disk with mean value weights.
    let disk = meshes.join("camelhead.off");
    let out = verify(
        &[
            "param".as_ref(),
            "--method".as_ref(),
            "mean-value".as_ref(),
            disk.as_os_str(),
        ],
        &oracles,
    );
    assert_passes(&out, "param", 1);

    // overlay: generated embeddings in the plane and on the sphere.
    for domain in ["plane", "sphere"] {
        let (a, b) = (
            tmp.path().join(format!("{domain}-a.off")),
            tmp.path().join(format!("{domain}-b.off")),
        );
        gen(domain, "300", "1", &a);
        gen(domain, "300", "2", &b);
        let out = verify(
            &[
                "overlay".as_ref(),
                "--domain".as_ref(),
                domain.as_ref(),
                a.as_os_str(),
                b.as_os_str(),
            ],
            &oracles,
        );
        assert_passes(&out, "overlay", 1);
    }
}

/// An oracle that disagrees (a stand-in `om_stats` that prints other counts) makes the
/// check fail: one FAIL line naming the key, exit 1.
#[test]
fn verify_reports_a_disagreement() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let fake = tmp.path().join("om_stats");
    std::fs::write(
        &fake,
        "#!/bin/sh\necho '{\"vertices\":4,\"edges\":6,\"faces\":4,\"boundary_loops\":0,\
         \"components\":1,\"genus\":1,\"closed\":true,\"manifold\":true}'\n",
    )
    .expect("write fake oracle");
    #[cfg(unix)]
    {
        use std::os::unix::fs::PermissionsExt;
        std::fs::set_permissions(&fake, std::fs::Permissions::from_mode(0o755)).expect("chmod");
    }
    // A tetrahedron: the stand-in's counts but genus 1 where ours is 0.
    let tet = tmp.path().join("tet.off");
    std::fs::write(
        &tet,
        "OFF\n4 4 0\n0 0 0\n1 0 0\n0 1 0\n0 0 1\n3 0 2 1\n3 0 1 3\n3 0 3 2\n3 1 2 3\n",
    )
    .expect("write");
    let out = verify(&["info".as_ref(), tet.as_os_str()], tmp.path());
    let got = lines(&out);
    assert_eq!(
        out.status.code(),
        Some(1),
        "{got:?} {}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert_eq!(got.len(), 1, "{got:?}");
    assert!(
        got[0].starts_with("FAIL info ") && got[0].contains("genus: ours 0, OpenMesh 1"),
        "{got:?}"
    );
}

#[test]
fn verify_refuses_bad_usage_with_exit_2() {
    let tmp = tempfile::tempdir().expect("tempdir");
    let obj = tmp.path().join("disk.obj");
    std::fs::write(&obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").expect("write");
    for args in [
        vec!["nothing".as_ref()],
        vec!["info".as_ref()],
        vec!["param".as_ref(), obj.as_os_str()],
        vec!["overlay".as_ref(), obj.as_os_str()],
        vec![
            "param".as_ref(),
            "--method".as_ref(),
            "fast".as_ref(),
            obj.as_os_str(),
        ],
    ] {
        let out = verify(&args, tmp.path());
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(out.stdout.is_empty(), "{args:?}");
    }
}
