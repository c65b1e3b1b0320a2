//! `shapespace info --json` against OpenMesh (`tests/oracles/bin/om_stats`).
//!
//! Both programs read the same file with their own readers and count vertices, edges,
//! faces, boundary loops, components and genus with their own traversals. They must agree
//! exactly, on every mesh in `../shared/data/meshes` and on generated meshes with known
//! topology (disks, holes, tubes, spheres, tori, several components), written here as OFF,
//! OBJ (with polygons, texture references and comments) and PLY.
//!
//! A missing oracle or missing shared meshes fail the test; `SHAPESPACE_REQUIRE_ORACLES=0`
//! turns that into a skip (with a note).

mod common;

use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::process::Command;

use serde_json::Value;

/// Runs a program on a mesh and parses its one JSON line; `Err` carries what went wrong.
fn json_of(program: &Path, args: &[&str], mesh: &Path) -> Result<Value, String> {
    let out = Command::new(program)
        .args(args)
        .arg(mesh)
        .output()
        .map_err(|e| format!("cannot run {}: {e}", program.display()))?;
    let stdout = String::from_utf8_lossy(&out.stdout);
    if !out.status.success() {
        return Err(format!(
            "{} exited with {}: {}",
            program.display(),
            out.status,
            String::from_utf8_lossy(&out.stderr).trim()
        ));
    }
    serde_json::from_str(stdout.trim())
        .map_err(|e| format!("{}: bad JSON {stdout:?}: {e}", program.display()))
}

/// `shapespace info --json` on `mesh`, without the key OpenMesh has no counterpart for:
/// `ear_clipped_faces`, which must be 0 here (OpenMesh keeps polygons whole, so its counts
/// match ours only when no face needed ear clipping).
fn ours(mesh: &Path) -> Result<Value, String> {
    let mut v = json_of(
        Path::new(env!("CARGO_BIN_EXE_shapespace")),
        &["info", "--json"],
        mesh,
    )?;
    let clipped = v
        .as_object_mut()
        .and_then(|o| o.remove("ear_clipped_faces"))
        .ok_or_else(|| format!("no ear_clipped_faces key in {v}"))?;
    if clipped != 0 {
        return Err(format!(
            "{clipped} ear-clipped faces: counts not comparable with OpenMesh's"
        ));
    }
    Ok(v)
}

/// Compares shapespace with OpenMesh on each file; returns one message per disagreement.
fn compare_all(om_stats: &Path, files: &[PathBuf]) -> Vec<String> {
    let mut failures = Vec::new();
    for file in files {
        let ours = ours(file);
        let theirs = json_of(om_stats, &[], file);
        match (ours, theirs) {
            (Ok(a), Ok(b)) if a == b => eprintln!("agree: {}: {a}", file.display()),
            (Ok(a), Ok(b)) => failures.push(format!(
                "{}:\n  shapespace: {a}\n  OpenMesh:   {b}",
                file.display()
            )),
            (a, b) => failures.push(format!(
                "{}:\n  shapespace: {}\n  OpenMesh:   {}",
                file.display(),
                a.map_or_else(|e| e, |v| v.to_string()),
                b.map_or_else(|e| e, |v| v.to_string())
            )),
        }
    }
    failures
}

#[test]
fn info_matches_openmesh_on_shared_meshes() {
    let Some(om_stats) = common::oracle("om_stats") else {
        return;
    };
    let files = common::shared_meshes();
    if files.is_empty() {
        return;
    }
    let failures = compare_all(&om_stats, &files);
    assert!(
        failures.is_empty(),
        "{} of {} shared meshes disagree with OpenMesh:\n{}",
        failures.len(),
        files.len(),
        failures.join("\n")
    );
}

#[test]
fn info_matches_openmesh_on_generated_meshes() {
    let Some(om_stats) = common::oracle("om_stats") else {
        return;
    };
    let dir = tempfile::tempdir().expect("tempdir");
    let files = write_generated(dir.path());
    assert!(files.len() >= 20, "only {} generated files", files.len());
    let failures = compare_all(&om_stats, &files);
    assert!(
        failures.is_empty(),
        "{} of {} generated meshes disagree with OpenMesh:\n{}",
        failures.len(),
        files.len(),
        failures.join("\n")
    );
}

/// The oracle test must be able to fail: a file whose OpenMesh counts we alter by hand
/// (an extra face) must be reported. Guards against comparing a value with itself.
#[test]
fn comparison_detects_a_difference() {
    let Some(om_stats) = common::oracle("om_stats") else {
        return;
    };
    let dir = tempfile::tempdir().expect("tempdir");
    let grid = Soup::grid(3, 3, false);
    let path = dir.path().join("grid.off");
    std::fs::write(&path, grid.off_text(false)).expect("write");
    let theirs = json_of(&om_stats, &[], &path).expect("om_stats runs");
    let ours = ours(&path).expect("shapespace runs");
    assert_eq!(ours, theirs);
    let mut altered = theirs.clone();
    altered["faces"] = Value::from(theirs["faces"].as_u64().expect("faces") + 1);
    assert_ne!(ours, altered);
    assert_eq!(theirs["boundary_loops"], Value::from(1));
}

/// A triangle (or polygon) soup with known topology, for writing in several formats.
#[derive(Clone)]
struct Soup {
    positions: Vec<[f64; 3]>,
    faces: Vec<Vec<u32>>,
}

impl Soup {
    /// An `m`×`n` grid of cells in the plane (a disk: one boundary loop), split into
    /// triangles unless `quads`.
    fn grid(m: u32, n: u32, quads: bool) -> Soup {
        let mut positions = Vec::new();
        for j in 0..=n {
            for i in 0..=m {
                // A small deterministic wobble keeps the coordinates from being all integers.
                let w = f64::from((i * 7 + j * 13) % 11) / 97.0;
                // Quads stay planar (z = 0) so that fan triangulation is allowed.
                let z = if quads { 0.0 } else { w };
                positions.push([f64::from(i) + w * 0.1, f64::from(j) - w * 0.05, z]);
            }
        }
        let id = |i: u32, j: u32| j * (m + 1) + i;
        let mut faces = Vec::new();
        for j in 0..n {
            for i in 0..m {
                let (a, b, c, d) = (id(i, j), id(i + 1, j), id(i + 1, j + 1), id(i, j + 1));
                if quads {
                    faces.push(vec![a, b, c, d]);
                } else {
                    faces.push(vec![a, b, c]);
                    faces.push(vec![a, c, d]);
                }
            }
        }
        Soup { positions, faces }
    }

    /// A triangulated grid with the triangles of some interior cells removed: each
    /// removed cell, not touching another or the border, is one more boundary loop.
    fn grid_with_holes(m: u32, n: u32, holes: &[(u32, u32)]) -> Soup {
        let mut s = Soup::grid(m, n, false);
        let mut faces = Vec::new();
        for (k, f) in s.faces.iter().enumerate() {
            let cell = (k / 2) as u32;
            if !holes.contains(&(cell % m, cell / m)) {
                faces.push(f.clone());
            }
        }
        s.faces = faces;
        s
    }

    /// A surface of revolution with `rings` × `segments` quads (as triangles), periodic
    /// in the segment direction; `close_poles` caps both ends with a pole vertex (a
    /// sphere), `torus` also makes the ring direction periodic. Otherwise an open tube.
    fn revolution(rings: u32, segments: u32, close_poles: bool, torus: bool) -> Soup {
        use std::f64::consts::PI;
        let mut positions = Vec::new();
        let ring_count = if torus { rings } else { rings + 1 };
        for r in 0..ring_count {
            let t = f64::from(r) / f64::from(rings);
            for s in 0..segments {
                let phi = 2.0 * PI * f64::from(s) / f64::from(segments);
                if torus {
                    let theta = 2.0 * PI * t;
                    let rad = 2.0 + 0.7 * theta.cos();
                    positions.push([rad * phi.cos(), rad * phi.sin(), 0.7 * theta.sin()]);
                } else if close_poles {
                    let theta = PI * (f64::from(r) + 1.0) / (f64::from(rings) + 2.0);
                    positions.push([theta.sin() * phi.cos(), theta.sin() * phi.sin(), theta.cos()]);
                } else {
                    positions.push([phi.cos(), phi.sin(), 2.0 * t]);
                }
            }
        }
        let id = |r: u32, s: u32| (r % ring_count) * segments + (s % segments);
        let mut faces = Vec::new();
        for r in 0..rings {
            for s in 0..segments {
                let (a, b, c, d) = (id(r, s), id(r, s + 1), id(r + 1, s + 1), id(r + 1, s));
                faces.push(vec![a, b, c]);
                faces.push(vec![a, c, d]);
            }
        }
        if close_poles && !torus {
            let north = positions.len() as u32;
            positions.push([0.0, 0.0, 1.0]);
            let south = north + 1;
            positions.push([0.0, 0.0, -1.0]);
            for s in 0..segments {
                faces.push(vec![north, id(0, s + 1), id(0, s)]);
                faces.push(vec![south, id(rings, s), id(rings, s + 1)]);
            }
        }
        Soup { positions, faces }
    }

    /// The disjoint union of several soups, each moved along x so they do not overlap.
    fn union(parts: &[Soup]) -> Soup {
        let mut out = Soup {
            positions: Vec::new(),
            faces: Vec::new(),
        };
        for (k, p) in parts.iter().enumerate() {
            let base = out.positions.len() as u32;
            let dx = 10.0 * k as f64;
            out.positions
                .extend(p.positions.iter().map(|q| [q[0] + dx, q[1], q[2]]));
            out.faces
                .extend(p.faces.iter().map(|f| f.iter().map(|v| v + base).collect()));
        }
        out
    }

    /// OFF text; with `comments`, `#` lines after the header and trailing comments (the
    /// OpenMesh pitfall: om_stats must strip them, shapespace must accept them).
    fn off_text(&self, comments: bool) -> String {
        let mut t = String::from("OFF\n");
        if comments {
            t.push_str("# generated by tests/oracle_info.rs\n");
        }
        let _ = writeln!(t, "{} {} 0", self.positions.len(), self.faces.len());
        if comments {
            t.push_str("# vertices\n");
        }
        for p in &self.positions {
            let _ = writeln!(t, "{} {} {}", p[0], p[1], p[2]);
        }
        if comments {
            t.push_str("\n# faces\n");
        }
        for f in &self.faces {
            let _ = write!(t, "{}", f.len());
            for v in f {
                let _ = write!(t, " {v}");
            }
            t.push_str(if comments { " # a face\n" } else { "\n" });
        }
        t
    }

    /// OBJ text; with `extras`, texture coordinates, normals, `v/vt/vn` face corners,
    /// groups, smoothing and material lines that a reader must skip.
    fn obj_text(&self, extras: bool) -> String {
        let mut t = String::new();
        if extras {
            t.push_str("# generated by tests/oracle_info.rs\nmtllib none.mtl\no part\n");
        }
        for p in &self.positions {
            let _ = writeln!(t, "v {} {} {}", p[0], p[1], p[2]);
        }
        if extras {
            for p in &self.positions {
                let _ = writeln!(t, "vt {} {}", p[0].fract().abs(), p[1].fract().abs());
                t.push_str("vn 0 0 1\n");
            }
            t.push_str("g surface\ns 1\nusemtl none\n");
        }
        for f in &self.faces {
            t.push('f');
            for v in f {
                let k = v + 1;
                if extras {
                    let _ = write!(t, " {k}/{k}/{k}");
                } else {
                    let _ = write!(t, " {k}");
                }
            }
            t.push('\n');
        }
        t
    }

    /// Binary little-endian PLY (float64 coordinates, uint8 counts, int32 indices), plus
    /// an ascii variant.
    fn ply_bytes(&self, ascii: bool) -> Vec<u8> {
        let format = if ascii { "ascii" } else { "binary_little_endian" };
        let header = format!(
            "ply\nformat {format} 1.0\ncomment generated by tests/oracle_info.rs\n\
             element vertex {}\nproperty double x\nproperty double y\nproperty double z\n\
             element face {}\nproperty list uchar int vertex_indices\nend_header\n",
            self.positions.len(),
            self.faces.len()
        );
        let mut out = header.into_bytes();
        if ascii {
            let mut t = String::new();
            for p in &self.positions {
                let _ = writeln!(t, "{} {} {}", p[0], p[1], p[2]);
            }
            for f in &self.faces {
                let _ = write!(t, "{}", f.len());
                for v in f {
                    let _ = write!(t, " {v}");
                }
                t.push('\n');
            }
            out.extend_from_slice(t.as_bytes());
        } else {
            for p in &self.positions {
                for c in p {
                    out.extend_from_slice(&c.to_le_bytes());
                }
            }
            for f in &self.faces {
                out.push(f.len() as u8);
                for &v in f {
                    out.extend_from_slice(&(v as i32).to_le_bytes());
                }
            }
        }
        out
    }
}

/// Writes the generated meshes into `dir` in every format; returns the paths.
fn write_generated(dir: &Path) -> Vec<PathBuf> {
    let sphere = Soup::revolution(6, 9, true, false);
    let torus = Soup::revolution(8, 12, false, true);
    let tube = Soup::revolution(4, 10, false, false);
    let disk = Soup::grid(7, 5, false);
    let holes = Soup::grid_with_holes(9, 8, &[(2, 2), (5, 2), (2, 5), (6, 6)]);
    let meshes: Vec<(&str, Soup)> = vec![
        ("triangle", Soup::grid(1, 1, false)),
        ("disk", disk.clone()),
        ("quad_disk", Soup::grid(6, 4, true)),
        ("holes", holes.clone()),
        ("tube", tube.clone()),
        ("sphere", sphere.clone()),
        ("torus", torus.clone()),
        ("two_tori", Soup::union(&[torus.clone(), torus.clone()])),
        ("mixed", Soup::union(&[sphere, torus, tube, disk, holes])),
    ];
    let mut files = Vec::new();
    // The project's own writers too (OFF, OBJ, binary PLY), so OpenMesh checks what they write.
    for (name, soup) in &meshes {
        let Some(triangles) = soup
            .faces
            .iter()
            .map(|f| <[u32; 3]>::try_from(f.as_slice()).ok())
            .collect::<Option<Vec<[u32; 3]>>>()
        else {
            continue; // polygons: only the hand-written formats carry them
        };
        let mesh = shapespace::mesh::Mesh::from_triangles(soup.positions.clone(), &triangles)
            .unwrap_or_else(|e| panic!("generated mesh {name} is invalid: {e}"));
        for ext in ["off", "obj", "ply"] {
            let path = dir.join(format!("{name}_saved.{ext}"));
            shapespace::mesh::io::save(&path, &mesh).unwrap_or_else(|e| panic!("save {name}: {e}"));
            files.push(path);
        }
    }
    let mut put = |name: String, bytes: Vec<u8>| {
        let path = dir.join(name);
        std::fs::write(&path, bytes).expect("write generated mesh");
        files.push(path);
    };
    for (name, soup) in &meshes {
        put(format!("{name}.off"), soup.off_text(false).into_bytes());
        put(format!("{name}_comments.off"), soup.off_text(true).into_bytes());
        put(format!("{name}.obj"), soup.obj_text(false).into_bytes());
        put(format!("{name}_extras.obj"), soup.obj_text(true).into_bytes());
        put(format!("{name}_binary.ply"), soup.ply_bytes(false));
        put(format!("{name}_ascii.ply"), soup.ply_bytes(true));
    }
    files
}
