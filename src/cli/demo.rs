//! `shapespace demo [-o DIR]`: the main job, end to end, on built-in input.
//!
//! Two genus-0 shapes are built in code (a bumpy blob and a rounded cube, with different
//! connectivity), embedded on the sphere, their six axis-extreme vertices aligned as
//! features, the embeddings overlaid exactly, and the common mesh written with the
//! geometry of each input, the halfway shape of the linear morph, and a glTF file whose
//! one morph target takes the blob into the cube. Each stage is one `Step` with a
//! short progress line.

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::align::FeaturePair;
use crate::cli::info::{human, print_stdout};
use crate::cli::CliError;
use crate::kernel::{vec, Point3};
use crate::mesh::io::{read_soup, save, write_gltf, write_obj};
use crate::mesh::{Mesh, MeshInfo, VertexData, VertexId};
use crate::morph::{sphere_morph, Correspondence, MorphOptions};
use crate::param::sphere::SphereMethod;
use crate::paths::{Linear, VertexPath};

/// Arguments of `shapespace demo`.
#[derive(Debug, clap::Args)]
pub struct DemoArgs {
    /// Output directory (created if missing); files in it are replaced atomically.
    #[arg(short = 'o', long = "output", value_name = "DIR", default_value = "demo-out")]
    pub output: PathBuf,
    /// Subdivisions of the blob's icosahedron (1 to 7; level k has 20·4^k faces); the
    /// cube has one level less.
    #[arg(long, value_name = "K", default_value_t = 4,
          value_parser = clap::value_parser!(u32).range(1..=7))]
    pub subdivisions: u32,
}

/// Numbered progress lines, one per stage, with the time each took.
struct Step {
    index: usize,
    total: usize,
}

impl Step {
    fn new(total: usize) -> Step {
        Step { index: 0, total }
    }

    /// Runs one stage: prints `[i/n] title …`, runs `work`, and finishes the line with the
    /// stage's one-line result and its duration.
    fn run<T>(
        &mut self,
        title: &str,
        work: impl FnOnce() -> Result<(T, String), CliError>,
    ) -> Result<T, CliError> {
        self.index += 1;
        print_stdout(&format!("[{}/{}] {title} … ", self.index, self.total))?;
        let start = Instant::now();
        let (value, summary) = work()?;
        let ms = start.elapsed().as_secs_f64() * 1e3;
        print_stdout(&format!("{summary} ({ms:.1} ms)\n"))?;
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
    let mut step = Step::new(7);
    let bug = |what: &str, e: &dyn std::fmt::Display| CliError::input(format!("{what} (a bug): {e}"));

    let (a, b) = step.run("building two shapes", || {
        let k = args.subdivisions;
        let a = blob(k).map_err(|e| bug("built-in blob is invalid", &e))?;
        let b = rounded_cube(k.saturating_sub(1)).map_err(|e| bug("built-in cube is invalid", &e))?;
        let summary = format!(
            "blob {} triangles, rounded cube {} triangles",
            a.topology.face_count(),
            b.topology.face_count()
        );
        Ok(((a, b), summary))
    })?;

    let files = step.run(&format!("writing the inputs to {}", dir.display()), || {
        std::fs::create_dir_all(dir).map_err(|e| CliError::input(format!("{}: {e}", dir.display())))?;
        let files = [(dir.join("blob.off"), &a), (dir.join("cube.ply"), &b)];
        for (f, m) in &files {
            save(f, m).map_err(CliError::input)?;
        }
        Ok((files, "blob.off, cube.ply".to_string()))
    })?;

    step.run("reading them back", || {
        for (f, m) in &files {
            check_round_trip(f, m)?;
        }
        Ok(((), "both reproduce the meshes bit for bit".to_string()))
    })?;

    let features = step.run("choosing features", || {
        let f = axis_features(&a, &b);
        Ok((f, "the six axis-extreme vertices of each shape".to_string()))
    })?;

    let opts = MorphOptions {
        method: SphereMethod::Star,
        ..MorphOptions::default()
    };
    let morph = step.run("embedding, aligning and overlaying on the sphere", || {
        let m = sphere_morph(
            &a,
            &b,
            &Correspondence::Features(features),
            &opts,
            &mut |_, _, _| {},
        )
        .map_err(|e| bug("morph failed", &e))?;
        let o = m.overlay;
        let summary = format!(
            "overlay {} vertices, {} edges, {} faces, {} crossings, {} exact fallbacks",
            o.vertices, o.edges, o.faces, o.crossings, o.exact_fallbacks
        );
        Ok((m, summary))
    })?;

    step.run("writing the common mesh and the morph", || {
        let k = morph.topology();
        let halfway = Linear::new(&morph.shapes)
            .map_err(|e| bug("linear path", &e))?
            .eval(0.5);
        write_obj(dir.join("common-blob.obj"), k, morph.v0()).map_err(CliError::input)?;
        write_obj(dir.join("common-cube.obj"), k, morph.v1()).map_err(CliError::input)?;
        write_obj(dir.join("halfway.obj"), k, &halfway).map_err(CliError::input)?;
        let delta: VertexData<Point3> = morph
            .v0()
            .values()
            .iter()
            .zip(morph.v1().values())
            .map(|(&p, &q)| vec::sub(q, p))
            .collect();
        write_gltf(dir.join("morph.glb"), k, morph.v0(), &[delta], &["blob to cube"])
            .map_err(CliError::input)?;
        Ok((
            (),
            "common-blob.obj, common-cube.obj, halfway.obj, morph.glb".to_string(),
        ))
    })?;

    let info = step.run("counting the common mesh", || {
        let info = MeshInfo::of(morph.topology());
        let summary = format!(
            "{} vertices, {} triangles, genus {:?}",
            info.vertices, info.faces, info.genus
        );
        Ok((info, summary))
    })?;
    print_stdout(&human(&info))
}

/// The vertex of each mesh farthest along each of ±x, ±y, ±z, paired: features that
/// correspond on two shapes centred at the origin.
fn axis_features(a: &Mesh, b: &Mesh) -> Vec<FeaturePair> {
    let extreme = |m: &Mesh, axis: usize, sign: f64| -> VertexId {
        let mut best = VertexId(0);
        let mut value = f64::NEG_INFINITY;
        for (v, p) in m.positions.iter() {
            if sign * p[axis] > value {
                value = sign * p[axis];
                best = v;
            }
        }
        best
    };
    let mut pairs = Vec::new();
    for axis in 0..3 {
        for sign in [1.0, -1.0] {
            pairs.push(FeaturePair {
                line: 0,
                a: extreme(a, axis, sign),
                b: extreme(b, axis, sign),
            });
        }
    }
    pairs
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
        })
        .expect("demo runs");
        let blob = read_soup(out.join("blob.off")).expect("readable");
        assert_eq!((blob.positions.len(), blob.triangles.len()), (162, 320));
        let cube = read_soup(out.join("cube.ply")).expect("readable");
        assert_eq!((cube.positions.len(), cube.triangles.len()), (42, 80));
        // The common mesh is a closed genus-0 mesh with both geometries on one topology.
        let c0 = read_soup(out.join("common-blob.obj")).expect("readable");
        let c1 = read_soup(out.join("common-cube.obj")).expect("readable");
        assert_eq!(c0.triangles, c1.triangles);
        let info = MeshInfo::from_triangles(c0.positions.len(), &c0.triangles);
        assert_eq!((info.genus, info.closed, info.manifold), (Some(0), true, true));
        assert!(c0.positions.len() > 162, "the overlay adds crossing vertices");
        assert!(out.join("morph.glb").is_file() && out.join("halfway.obj").is_file());
    }
}
