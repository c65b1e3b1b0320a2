//! Cross-check of the disk parameterization against CGAL's Surface_mesh_parameterization
//! (oracle `tests/oracles/cgal_param`): same circular border, same weights.
//!
//! Border: CGAL stores `(½ + ½ cos(−θ), ½ + ½ sin(−θ))`, we store `(cos(−θ), sin(−θ))`
//! with θ computed by the same operations in the same order. The comparison is exact in
//! CGAL's frame: `fl(½ + ½ x_ours)` must equal CGAL's raw value bit for bit (mapping CGAL's
//! value back by `2U − 1` would round for `U < ¼`, so that direction cannot be exact).
//! Interior: CGAL solves iteratively (BiCGSTAB), we solve directly; the two agree within
//! 1e-10 on the unit-circle scale.
//!
//! Weights: uniform (CGAL's barycentric mapping), mean value, and cotangent against CGAL's
//! discrete conformal map, whose fixed-border system has the weights `cot α + cot β` (ours
//! are half of that per row, which gives the same solution). Cotangent results are
//! compared whether or not they fold (`FlipPolicy::Keep`): the linear system is the same.

mod common;

use shapespace::embed::check_disk;
use shapespace::mesh::{io, Mesh};
use shapespace::param::disk::{parameterize_disk, DiskOptions, FlipPolicy, Spacing, Weights};
use shapespace::param::TopologySummary;
use std::process::Command;

/// Perturbed grid disk, vertex order shuffled (as in `tests/param_disk.rs`).
fn grid_disk(r: i64, seed: u64) -> Mesh {
    shapespace::gen::grid_disk(r, seed, 0.4, [2.0, 3.0, 4.0], true).expect("grid disk")
}

struct Oracle {
    seconds: f64,
    /// (x, y, U, V) per vertex: unit-circle frame, then CGAL's raw frame.
    rows: Vec<[f64; 4]>,
}

fn run_oracle(bin: &std::path::Path, off: &std::path::Path, method: &str, spacing: &str) -> Oracle {
    let out = Command::new(bin)
        .arg(off)
        .arg(method)
        .arg(spacing)
        .output()
        .expect("run cgal_param");
    assert!(
        out.status.success(),
        "cgal_param failed: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).expect("utf8");
    let mut lines = text.lines();
    let seconds = lines
        .next()
        .and_then(|l| l.strip_prefix("seconds "))
        .and_then(|s| s.trim().parse().ok())
        .expect("seconds line");
    let rows = lines
        .map(|l| {
            let v: Vec<f64> = l.split_whitespace().map(|t| t.parse().expect("number")).collect();
            [v[0], v[1], v[2], v[3]]
        })
        .collect();
    Oracle { seconds, rows }
}

fn compare(name: &str, mesh: &Mesh, bin: &std::path::Path, dir: &std::path::Path) {
    let off = dir.join(format!("{}.off", name.replace(['/', '.'], "_")));
    io::write_off(&off, &mesh.topology, &mesh.positions).expect("write OFF");
    for (weights, method) in [
        (Weights::Uniform, "tutte"),
        (Weights::MeanValue, "mean-value"),
        (Weights::Cotangent, "cotan"),
    ] {
        for (spacing, sname) in [(Spacing::Uniform, "uniform"), (Spacing::Chord, "chord")] {
            let ours = parameterize_disk(
                mesh,
                &DiskOptions {
                    weights,
                    spacing,
                    on_flip: if weights == Weights::Cotangent {
                        FlipPolicy::Keep
                    } else {
                        FlipPolicy::Error
                    },
                },
            )
            .expect("disk parameterization");
            let cgal = run_oracle(bin, &off, method, sname);
            assert_eq!(
                cgal.rows.len(),
                mesh.topology.vertex_count(),
                "{name}: vertex count"
            );
            let mut border_mismatch = 0;
            let mut border_max_ulps = 0u64;
            let mut interior_max = 0.0f64;
            for (v, q) in ours.uv.iter() {
                let row = cgal.rows[v.index()];
                if mesh.topology.is_boundary_vertex(v) {
                    for axis in 0..2 {
                        let mine = 0.5 + 0.5 * q[axis];
                        let theirs = row[2 + axis];
                        if mine.to_bits() != theirs.to_bits() {
                            border_mismatch += 1;
                            border_max_ulps = border_max_ulps.max(mine.to_bits().abs_diff(theirs.to_bits()));
                        }
                    }
                } else {
                    interior_max = interior_max.max((q[0] - row[0]).abs()).max((q[1] - row[1]).abs());
                }
            }
            eprintln!(
                "{name} {method} {sname}: V={} border mismatches {border_mismatch} (max {border_max_ulps} ulp), \
                 interior max |Δ| {interior_max:.3e}, CGAL {:.3} s",
                mesh.topology.vertex_count(),
                cgal.seconds
            );
            assert_eq!(
                border_mismatch, 0,
                "{name} {method} {sname}: border differs from CGAL"
            );
            assert!(
                interior_max <= 1e-10,
                "{name} {method} {sname}: interior differs by {interior_max:e}"
            );
        }
    }
}

#[test]
fn disk_parameterization_agrees_with_cgal() {
    let Some(bin) = common::oracle("cgal_param") else {
        return;
    };
    let dir = tempfile::tempdir().expect("tempdir");
    let mut compared = 0;
    for path in common::shared_meshes() {
        let mesh = common::load_shared(&path);
        if !TopologySummary::of(&mesh.topology).is_disk() {
            continue;
        }
        let name = path
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        compare(&name, &mesh, &bin, dir.path());
        compared += 1;
    }
    if !common::shared_meshes().is_empty() {
        assert!(
            compared >= 2,
            "expected camelhead and alligator among the shared disks"
        );
    }
    for (r, seed) in [(4, 1), (12, 2), (30, 3)] {
        compare(
            &format!("grid-r{r}-s{seed}"),
            &grid_disk(r, seed),
            &bin,
            dir.path(),
        );
    }
}

/// Disks with zero-area triangles (vertices exactly on edges): CGAL's mean value map keeps
/// its huge but finite `tan(π/2)`, ours gives those rows uniform weights, so interiors
/// differ by design. Compared: the border (bit for bit, as above) and that ours is an
/// exact embedding; whether CGAL's is one too is printed, not required.
#[test]
fn zero_area_disks_keep_cgals_border_and_embed_exactly() {
    let Some(bin) = common::oracle("cgal_param") else {
        return;
    };
    let dir = tempfile::tempdir().expect("tempdir");
    for (name, a, b, k) in common::zero_area::cases() {
        let mesh = common::zero_area::disk(a, b, k);
        let off = dir.path().join("zero-area.off");
        io::write_off(&off, &mesh.topology, &mesh.positions).expect("write OFF");
        let ours = parameterize_disk(
            &mesh,
            &DiskOptions {
                weights: Weights::MeanValue,
                spacing: Spacing::Chord,
                on_flip: FlipPolicy::Error,
            },
        )
        .unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(check_disk(&mesh.topology, &ours.uv), Ok(()), "{name}");
        let cgal = run_oracle(&bin, &off, "mean-value", "chord");
        assert_eq!(cgal.rows.len(), mesh.topology.vertex_count(), "{name}");
        let mut theirs = ours.uv.clone();
        for (v, q) in ours.uv.iter() {
            let row = cgal.rows[v.index()];
            if mesh.topology.is_boundary_vertex(v) {
                for axis in 0..2 {
                    assert_eq!(
                        (0.5 + 0.5 * q[axis]).to_bits(),
                        row[2 + axis].to_bits(),
                        "{name}: border {v}"
                    );
                }
            } else {
                theirs[v] = [row[0], row[1]];
            }
        }
        eprintln!(
            "{name}: ours an exact embedding; CGAL's mean value map: {:?}",
            check_disk(&mesh.topology, &theirs)
        );
    }
}
