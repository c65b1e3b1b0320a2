//! `shapespace dissect A B [--offset K | --pairs FILE] -o common.off [--other b.off]
//! [--stats FILE] [--raw]`: compatible triangulations of two simple polygons.
//!
//! A polygon file holds one `x y` per line (or is a flat disk mesh, taken by its
//! boundary). Vertex i of A corresponds to vertex i + K of B (counterclockwise from each
//! file's first vertex), or the pairs file lists corresponding `i j` per line (input
//! indices; the boundaries are subdivided so the chains between pairs match). `-o`
//! writes the common triangulation with A's geometry (z = 0), `--other` with B's. The
//! Steiner vertices are reduced and the triangles improved unless `--raw`. Prints one
//! line of JSON: the dissection's counts and seconds and, unless `--raw`, the
//! before/after figures of the improvement. Bad input: one line on stderr, exit 2, no
//! output written.

use std::path::{Path, PathBuf};

use crate::cli::info::print_stdout;
use crate::cli::{CliError, Staged};
use crate::dissect::{
    compatible_triangulation, improve, read_polygon, Correspondence, DissectStats, Dissection,
    ImproveOptions, ImproveStats,
};
use crate::mesh::io::save;
use crate::mesh::Input;
use crate::mesh::{Mesh, VertexData};

/// Arguments of `shapespace dissect`.
#[derive(Debug, clap::Args)]
pub struct DissectArgs {
    /// Polygon A (`x y` per line, or a flat disk mesh .off/.obj/.ply).
    pub a: PathBuf,
    /// Polygon B.
    pub b: PathBuf,
    /// Vertex i of A ↔ vertex i + K of B.
    #[arg(long, default_value_t = 0, conflicts_with = "pairs")]
    pub offset: usize,
    /// File of corresponding vertex pairs `i j`, one per line.
    #[arg(long)]
    pub pairs: Option<PathBuf>,
    /// Output: the common triangulation with A's geometry (.off, .obj, .ply).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Output: the common triangulation with B's geometry.
    #[arg(long)]
    pub other: Option<PathBuf>,
    /// Also write the JSON line to this file.
    #[arg(long)]
    pub stats: Option<PathBuf>,
    /// Keep the construction as it is (no Steiner reduction, no improvement).
    #[arg(long)]
    pub raw: bool,
}

#[derive(serde::Serialize)]
struct Report {
    dissection: DissectStats,
    improve: Option<ImproveStats>,
    vertices: usize,
    steiner: usize,
    triangles: usize,
}

/// Reads a pairs file: `i j` per line (blank and `#` lines skipped).
///
/// # Errors
/// [`CliError::input`] naming the file and line.
pub fn read_pairs(path: &Path) -> Result<Vec<(usize, usize)>, CliError> {
    let text =
        std::fs::read_to_string(path).map_err(|e| CliError::input(format!("{}: {e}", path.display())))?;
    let mut out = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let mut it = line.split_whitespace().map(str::parse::<usize>);
        match (it.next(), it.next(), it.next()) {
            (Some(Ok(i)), Some(Ok(j)), None) => out.push((i, j)),
            _ => {
                return Err(CliError::input(format!(
                    "{}: line {}: expected two vertex indices `i j`",
                    path.display(),
                    k + 1
                )))
            }
        }
    }
    Ok(out)
}

/// Reads both polygons and dissects them, improved unless `raw`.
///
/// # Errors
/// [`CliError::input`] for unreadable or invalid polygons and correspondences.
pub fn dissect_files(
    a: &Path,
    b: &Path,
    offset: usize,
    pairs: Option<&Path>,
    raw: bool,
) -> Result<(Dissection, Option<ImproveStats>), CliError> {
    let pa = read_polygon(a, Input::A).map_err(|e| CliError::input(format!("{}: {e}", a.display())))?;
    let pb = read_polygon(b, Input::B).map_err(|e| CliError::input(format!("{}: {e}", b.display())))?;
    let corr = match pairs {
        Some(p) => Correspondence::Pairs(read_pairs(p)?),
        None => Correspondence::Offset(offset),
    };
    let d =
        compatible_triangulation(&pa, &pb, &corr).map_err(|e| CliError::input(format!("dissect: {e}")))?;
    if raw {
        return Ok((d, None));
    }
    let (d, s) =
        improve(&d, &ImproveOptions::default()).map_err(|e| CliError::input(format!("improve: {e}")))?;
    Ok((d, Some(s)))
}

fn lifted(d: &Dissection, g: &VertexData<[f64; 2]>) -> Result<Mesh, CliError> {
    Mesh::new(d.topology.clone(), g.map(|p| [p[0], p[1], 0.0])).map_err(CliError::input)
}

/// Runs `shapespace dissect`.
///
/// # Errors
/// [`CliError::input`] for bad input or a failed write.
pub fn run(args: &DissectArgs) -> Result<(), CliError> {
    let (d, improved) = dissect_files(&args.a, &args.b, args.offset, args.pairs.as_deref(), args.raw)?;
    let report = Report {
        dissection: d.stats,
        improve: improved,
        vertices: d.topology.vertex_count(),
        steiner: d.steiner(),
        triangles: d.topology.face_count(),
    };
    let json = serde_json::to_string(&report).map_err(CliError::input)? + "\n";
    // All outputs or none.
    let mut staged = Staged::default();
    save(staged.path(&args.output)?, &lifted(&d, &d.a)?).map_err(CliError::input)?;
    if let Some(o) = &args.other {
        save(staged.path(o)?, &lifted(&d, &d.b)?).map_err(CliError::input)?;
    }
    if let Some(s) = &args.stats {
        write_atomically(&staged.path(s)?, json.as_bytes())?;
    }
    staged.commit()?;
    print_stdout(&json)
}

/// Writes a file through a temporary file in the same directory and a rename.
///
/// # Errors
/// [`CliError::input`] naming the file.
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    use std::io::Write;
    let fail = |e: std::io::Error| CliError::input(format!("{}: {e}", path.display()));
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    let mut tmp = tempfile::NamedTempFile::new_in(dir).map_err(fail)?;
    tmp.write_all(bytes).map_err(fail)?;
    tmp.persist(path).map_err(|e| fail(e.error))?;
    Ok(())
}
