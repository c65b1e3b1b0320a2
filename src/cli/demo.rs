//! `shapespace demo [-o DIR]`: the main job, end to end, on built-in input.
//!
//! Two genus-0 shapes are built in code with different connectivity: a bumpy blob
//! (star-shaped) and a bent capsule (not star-shaped: no point sees all of it). They are
//! written and read back bit for bit, embedded on the sphere, put in correspondence
//! automatically (principal axes, axis-extreme vertices aligned exactly), overlaid
//! exactly, and morphed along the as-rigid-as-possible path. DIR then holds what
//! `shapespace morph` writes (`morph.glb`, `preview.png`, `stats.json`, `frames/`) plus
//! the inputs (`blob.off`, `bent.ply`), the common mesh with each input's geometry
//! (`common-blob.obj`, `common-bent.obj`) and the halfway frame (`halfway.obj`), all
//! committed together. Each stage prints one line.

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::cli::info::{human, print_stdout};
use crate::cli::CliError;
use crate::kernel::{vec, Point3};
use crate::mesh::io::{read_soup, save, write_obj};
use crate::mesh::{Mesh, MeshInfo};
use crate::morph::output::{write_dir, OutputError, OutputOptions};
use crate::morph::{morph, Correspondence, MorphOptions};
use crate::paths::{Arap, PathKind, VertexPath};

/// Arguments of `shapespace demo`.
#[derive(Debug, clap::Args)]
pub struct DemoArgs {
    /// Output directory (created if missing; replaced as a whole when the run succeeds).
    #[arg(short = 'o', long = "output", value_name = "DIR", default_value = "demo-out")]
    pub output: PathBuf,
    /// Subdivisions of the blob's icosahedron (1 to 7; level k has 20·4^k faces); the
    /// bent capsule has one level less.
    #[arg(long, value_name = "K", default_value_t = 4,
          value_parser = clap::value_parser!(u32).range(1..=7))]
    pub subdivisions: u32,
    /// Number of frames of the morph.
    #[arg(long, value_name = "N", default_value_t = 24,
          value_parser = clap::value_parser!(u32).range(2..=1000))]
    pub frames: u32,
    /// Print one line of JSON instead of the stage lines: `output`, `frames`,
    /// `frame_ms`, `features`, `overlay_vertices`, `crossings`, `exact_fallbacks`,
    /// `common_vertices`, `common_faces`, `genus`, and `stages` (each stage's `title`
    /// and `ms`).
    #[arg(long)]
    pub json: bool,
}

/// Numbered progress lines, one per stage, with the time each took (kept for the JSON
/// line instead of printed, with `--json`).
struct Step {
    index: usize,
    total: usize,
    json: bool,
    times: Vec<serde_json::Value>,
}

impl Step {
    fn new(total: usize, json: bool) -> Step {
        Step {
            index: 0,
            total,
            json,
            times: Vec::new(),
        }
    }

    /// Runs one stage: prints `[i/n] title …`, runs `work`, and finishes the line with the
    /// stage's one-line result and its duration.
    fn run<T>(
        &mut self,
        title: &str,
        work: impl FnOnce() -> Result<(T, String), CliError>,
    ) -> Result<T, CliError> {
        self.index += 1;
        if !self.json {
            print_stdout(&format!("[{}/{}] {title} … ", self.index, self.total))?;
        }
        let start = Instant::now();
        let (value, summary) = work()?;
        let ms = start.elapsed().as_secs_f64() * 1e3;
        if self.json {
            self.times.push(serde_json::json!({ "title": title, "ms": ms }));
        } else {
            print_stdout(&format!("{summary} ({ms:.1} ms)\n"))?;
        }
        Ok(value)
    }
}

/// Runs `shapespace demo`.
///
/// # Errors
/// [`CliError::input`] when the output directory or a file cannot be written, when a
/// written file does not read back as the same mesh, or when a pipeline step fails on the
/// built-in shapes (a bug).
pub fn run(args: &DemoArgs) -> Result<(), CliError> {
    let dir = args.output.as_path();
    let mut step = Step::new(5, args.json);
    let bug = |what: &str, e: &dyn std::fmt::Display| CliError::input(format!("{what} (a bug): {e}"));

    let (a, b) = step.run("building two shapes", || {
        let k = args.subdivisions;
        let a = blob(k).map_err(|e| bug("built-in blob is invalid", &e))?;
        let b = bent_capsule(k.saturating_sub(1)).map_err(|e| bug("built-in capsule is invalid", &e))?;
        let summary = format!(
            "blob {} triangles (star-shaped), bent capsule {} triangles (not star-shaped)",
            a.topology.face_count(),
            b.topology.face_count()
        );
        Ok(((a, b), summary))
    })?;

    let m = step.run(
        "embedding, aligning automatically and overlaying on the sphere",
        || {
            let m = morph(
                &a,
                &b,
                &Correspondence::Automatic,
                &MorphOptions::default(),
                &mut |_, _, _| {},
            )
            .map_err(|e| bug("morph failed", &e))?;
            let o = m.overlay;
            let summary = format!(
                "{} features aligned, overlay {} vertices, {} crossings, {} exact fallbacks",
                m.alignment.map_or(0, |r| r.features),
                o.vertices,
                o.crossings,
                o.exact_fallbacks
            );
            Ok((m, summary))
        },
    )?;

    let (path, path_seconds) = step.run("factoring the as-rigid-as-possible path", || {
        let start = Instant::now();
        let path = Arap::new(&m.shapes).map_err(|e| bug("ARAP path", &e))?;
        let s = start.elapsed().as_secs_f64();
        Ok((
            (path, s),
            format!("{} common vertices", m.topology().vertex_count()),
        ))
    })?;

    let stats = step.run(&format!("writing the morph to {}", dir.display()), || {
        let opts = OutputOptions {
            kind: PathKind::Arap,
            frames: args.frames as usize,
            ..OutputOptions::default()
        };
        let mut extra =
            |root: &Path, frames: &[crate::mesh::VertexData<Point3>]| -> Result<(), OutputError> {
                let inputs = [(root.join("blob.off"), &a), (root.join("bent.ply"), &b)];
                for (f, mesh) in &inputs {
                    save(f, mesh)?;
                    check_round_trip(f, mesh).map_err(|e| OutputError::Io {
                        path: f.clone(),
                        source: std::io::Error::other(e.message),
                    })?;
                }
                let k = m.topology();
                write_obj(root.join("common-blob.obj"), k, m.v0())?;
                write_obj(root.join("common-bent.obj"), k, m.v1())?;
                write_obj(root.join("halfway.obj"), k, &path.eval(0.5))?;
                let _ = frames;
                Ok(())
            };
        let stats = write_dir(dir, &m, &path, path_seconds, &opts, &mut |_| {}, &mut extra)
            .map_err(CliError::input)?;
        let summary = format!(
            "{} frames, {:.2} ms per frame, largest rigidity distortion {:.3}",
            stats.frames,
            stats.frame_ms,
            stats.quality.iter().map(|q| q.rigidity_max).fold(0.0, f64::max)
        );
        Ok((stats, summary))
    })?;

    let info = step.run("counting the common mesh", || {
        let info = MeshInfo::of(m.topology());
        let summary = format!(
            "{} vertices, {} triangles, genus {:?}",
            info.vertices, info.faces, info.genus
        );
        Ok((info, summary))
    })?;
    if args.json {
        return crate::cli::print_json(&serde_json::json!({
            "output": dir.display().to_string(),
            "frames": stats.frames,
            "frame_ms": stats.frame_ms,
            "features": m.alignment.map_or(0, |r| r.features),
            "overlay_vertices": m.overlay.vertices,
            "crossings": m.overlay.crossings,
            "exact_fallbacks": m.overlay.exact_fallbacks,
            "common_vertices": info.vertices,
            "common_faces": info.faces,
            "genus": info.genus,
            "stages": step.times,
        }));
    }
    print_stdout(&human(&info))?;
    let d = dir.display();
    print_stdout(&format!(
        "open {d}/morph.glb in any glTF viewer to play the morph ({} frames); {d}/preview.png shows them in a row\n",
        stats.frames
    ))
}

/// An icosphere with smooth radial bumps: star-shaped about the origin, not convex.
///
/// # Errors
/// A [`MeshError`](crate::mesh::MeshError) only if the construction is wrong.
pub fn blob(levels: u32) -> Result<Mesh, crate::mesh::MeshError> {
    let s = icosphere(levels)?;
    let positions = s.positions.map(|&p| {
        let r = 1.0 + 0.15 * (3.0 * p[0]).sin() * (2.0 * p[1]).cos() + 0.1 * (4.0 * p[2]).cos();
        vec::scale(p, r)
    });
    Mesh::new(s.topology, positions)
}

/// An icosphere pushed towards a cube (|x|⁴ + |y|⁴ + |z|⁴ = 1): a rounded cube.
///
/// # Errors
/// A [`MeshError`](crate::mesh::MeshError) only if the construction is wrong.
pub fn rounded_cube(levels: u32) -> Result<Mesh, crate::mesh::MeshError> {
    let s = icosphere(levels)?;
    let positions = s.positions.map(|&p| {
        let n4 = p.iter().map(|c| c.powi(4)).sum::<f64>().powf(0.25);
        vec::scale(p, 1.0 / n4)
    });
    Mesh::new(s.topology, positions)
}

/// An icosphere stretched into a capsule along x and bent through 240° about the z axis:
/// a C shape that is not star-shaped (the two ends hide each other's inner side).
///
/// # Errors
/// A [`MeshError`](crate::mesh::MeshError) only if the construction is wrong.
pub fn bent_capsule(levels: u32) -> Result<Mesh, crate::mesh::MeshError> {
    let s = icosphere(levels)?;
    let (half_length, radius) = (3.0, 0.6);
    let bend = 240f64.to_radians();
    let r = 2.0 * half_length / bend;
    let positions = s.positions.map(|&p| {
        let (x, y, z) = (p[0] * half_length, p[1] * radius, p[2] * radius);
        let theta = x / r;
        let (sin, cos) = theta.sin_cos();
        [(r + y) * sin, r - (r + y) * cos, z]
    });
    Mesh::new(s.topology, positions)
}

/// Reads `path` and checks that it has the positions and triangles of `mesh`.
fn check_round_trip(path: &Path, mesh: &Mesh) -> Result<(), CliError> {
    let soup = read_soup(path).map_err(CliError::input)?;
    let triangles = mesh.topology.triangles();
    let same_positions = soup.positions.len() == mesh.positions.len()
        && soup
            .positions
            .iter()
            .zip(mesh.positions.values())
            .all(|(a, b)| bits(*a) == bits(*b));
    if !same_positions || soup.triangles != triangles {
        return Err(CliError::input(format!(
            "{}: reading the written file back gives a different mesh (a bug)",
            path.display()
        )));
    }
    Ok(())
}

/// Bit patterns of a point: "the same number" for a round trip, with no float comparison.
fn bits(p: Point3) -> [u64; 3] {
    p.map(f64::to_bits)
}

/// The regular icosahedron's vertices (0, ±1, ±φ) and cyclic permutations, and its 20
/// faces, counterclockwise seen from outside.
fn icosahedron() -> (Vec<Point3>, Vec<[u32; 3]>) {
    let t = (1.0 + 5f64.sqrt()) / 2.0;
    let positions = vec![
        [-1.0, t, 0.0],
        [1.0, t, 0.0],
        [-1.0, -t, 0.0],
        [1.0, -t, 0.0],
        [0.0, -1.0, t],
        [0.0, 1.0, t],
        [0.0, -1.0, -t],
        [0.0, 1.0, -t],
        [t, 0.0, -1.0],
        [t, 0.0, 1.0],
        [-t, 0.0, -1.0],
        [-t, 0.0, 1.0],
    ];
    let faces = vec![
        [0, 11, 5],
        [0, 5, 1],
        [0, 1, 7],
        [0, 7, 10],
        [0, 10, 11],
        [1, 5, 9],
        [5, 11, 4],
        [11, 10, 2],
        [10, 7, 6],
        [7, 1, 8],
        [3, 9, 4],
        [3, 4, 2],
        [3, 2, 6],
        [3, 6, 8],
        [3, 8, 9],
        [4, 9, 5],
        [2, 4, 11],
        [6, 2, 10],
        [8, 6, 7],
        [9, 8, 1],
    ];
    (positions.into_iter().map(vec::normalize).collect(), faces)
}

/// The icosahedron with each triangle split into four `levels` times, new vertices
/// pushed out to the unit sphere: a closed genus-0 mesh with 10·4^k + 2 vertices.
///
/// # Errors
/// A [`MeshError`](crate::mesh::MeshError) only if the construction is wrong (the tests
/// check it is not).
pub fn icosphere(levels: u32) -> Result<Mesh, crate::mesh::MeshError> {
    let (mut positions, mut faces) = icosahedron();
    for _ in 0..levels {
        let mut midpoint = std::collections::HashMap::new();
        let mut split = |a: u32, b: u32, positions: &mut Vec<Point3>| -> u32 {
            *midpoint.entry((a.min(b), a.max(b))).or_insert_with(|| {
                let m = vec::normalize(vec::lerp(positions[a as usize], positions[b as usize], 0.5));
                positions.push(m);
                (positions.len() - 1) as u32
            })
        };
        let mut next = Vec::with_capacity(faces.len() * 4);
        for [a, b, c] in faces {
            let ab = split(a, b, &mut positions);
            let bc = split(b, c, &mut positions);
            let ca = split(c, a, &mut positions);
            next.extend([[a, ab, ca], [b, bc, ab], [c, ca, bc], [ab, bc, ca]]);
        }
        faces = next;
    }
    Mesh::from_triangles(positions, &faces)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::kernel::sphere::orient;
    use crate::kernel::Sign;

    #[test]
    fn icosphere_is_a_closed_outward_sphere() {
        for k in 0..4 {
            let mesh = icosphere(k).expect("valid icosphere");
            let info = MeshInfo::of(&mesh.topology);
            let v = 10 * 4usize.pow(k) + 2;
            assert_eq!((info.vertices, info.faces, info.edges), (v, 2 * v - 4, 3 * v - 6));
            assert_eq!(
                (info.genus, info.boundary_loops, info.components),
                (Some(0), Some(0), 1)
            );
            assert!(info.closed && info.manifold);
            // Every face is counterclockwise seen from outside: det(a, b, c) > 0, exactly.
            for [a, b, c] in mesh.topology.triangles() {
                let p = |i: u32| mesh.positions.values()[i as usize];
                assert_eq!(orient(p(a), p(b), p(c)), Sign::Positive);
            }
        }
    }

    #[test]
    fn demo_writes_files_that_read_back() {
        let dir = tempfile::tempdir().expect("tempdir");
        let out = dir.path().join("nested").join("out");
        run(&DemoArgs {
            output: out.clone(),
            subdivisions: 2,
            frames: 4,
            json: false,
        })
        .expect("demo runs");
        let blob = read_soup(out.join("blob.off")).expect("readable");
        assert_eq!((blob.positions.len(), blob.triangles.len()), (162, 320));
        let bent = read_soup(out.join("bent.ply")).expect("readable");
        assert_eq!((bent.positions.len(), bent.triangles.len()), (42, 80));
        // The common mesh is a closed genus-0 mesh with both geometries on one topology.
        let c0 = read_soup(out.join("common-blob.obj")).expect("readable");
        let c1 = read_soup(out.join("common-bent.obj")).expect("readable");
        assert_eq!(c0.triangles, c1.triangles);
        let info = MeshInfo::from_triangles(c0.positions.len(), &c0.triangles);
        assert_eq!((info.genus, info.closed, info.manifold), (Some(0), true, true));
        assert!(c0.positions.len() > 162, "the overlay adds crossing vertices");
        assert!(out.join("morph.glb").is_file() && out.join("halfway.obj").is_file());
        // The frames are the common mesh: the first is the blob's geometry, the last the capsule's.
        let first = read_soup(out.join("frames").join("0000.obj")).expect("readable");
        let last = read_soup(out.join("frames").join("0003.obj")).expect("readable");
        assert_eq!(first.triangles, c0.triangles);
        let close =
            |a: &[Point3], b: &[Point3]| a.iter().zip(b).all(|(p, q)| vec::norm(vec::sub(*p, *q)) < 1e-12);
        assert!(close(&first.positions, &c0.positions) && close(&last.positions, &c1.positions));
        assert!(out.join("stats.json").is_file());
    }
}
