//! `shapespace demo [-o DIR]`: the main job, end to end, on built-in input.
//!
//! For now the job is small: build a mesh in code (an icosphere), write it as OFF and
//! binary PLY with the atomic writers, read both files back through the readers, check
//! that they reproduce the mesh bit for bit, and print its info. Later issues grow this
//! into the full morph demo (embed, align, overlay, common mesh, paths, outputs); each
//! stage is one [`Step`] with a short progress line, so a new stage is one more call.

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::cli::info::{human, print_stdout};
use crate::cli::CliError;
use crate::kernel::{vec, Point3};
use crate::mesh::io::{read_soup, save};
use crate::mesh::{Mesh, MeshInfo};

/// Arguments of `shapespace demo`.
#[derive(Debug, clap::Args)]
pub struct DemoArgs {
    /// Output directory (created if missing); files in it are replaced atomically.
    #[arg(short = 'o', long = "output", value_name = "DIR", default_value = "demo-out")]
    pub output: PathBuf,
    /// Subdivisions of the icosahedron (0 to 7; level k has 20·4^k faces).
    #[arg(long, value_name = "K", default_value_t = 4,
          value_parser = clap::value_parser!(u32).range(0..=7))]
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
/// [`CliError::input`] when the output directory or a file cannot be written, or when a
/// written file does not read back as the same mesh (a bug in a reader or writer).
pub fn run(args: &DemoArgs) -> Result<(), CliError> {
    let dir = args.output.as_path();
    let mut step = Step::new(4);

    let mesh = step.run("building an icosphere", || {
        let mesh = icosphere(args.subdivisions)
            .map_err(|e| CliError::input(format!("built-in icosphere is invalid (a bug): {e}")))?;
        let summary = format!(
            "{} subdivisions: {} vertices, {} triangles",
            args.subdivisions,
            mesh.topology.vertex_count(),
            mesh.topology.face_count()
        );
        Ok((mesh, summary))
    })?;

    let files = step.run(&format!("writing {}", dir.display()), || {
        std::fs::create_dir_all(dir).map_err(|e| CliError::input(format!("{}: {e}", dir.display())))?;
        let files = [dir.join("icosphere.off"), dir.join("icosphere.ply")];
        for f in &files {
            save(f, &mesh).map_err(CliError::input)?;
        }
        let names = files
            .iter()
            .map(|f| f.display().to_string())
            .collect::<Vec<_>>()
            .join(", ");
        Ok((files, names))
    })?;

    step.run("reading the files back", || {
        for f in &files {
            check_round_trip(f, &mesh)?;
        }
        Ok(((), "both reproduce the mesh exactly".to_string()))
    })?;

    let info = step.run("counting", || {
        let info = MeshInfo::of(&mesh.topology);
        let summary = format!(
            "genus {}, {} boundary loops",
            info.genus.map_or("n/a".to_string(), |g| g.to_string()),
            info.boundary_loops.map_or("n/a".to_string(), |b| b.to_string())
        );
        Ok((info, summary))
    })?;
    print_stdout(&human(&info))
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
        for name in ["icosphere.off", "icosphere.ply"] {
            let soup = read_soup(out.join(name)).expect("readable");
            assert_eq!(soup.positions.len(), 162);
            assert_eq!(soup.triangles.len(), 320);
        }
    }
}
