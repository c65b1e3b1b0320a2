//! `shapespace morph2d A B [--offset K | --pairs FILE] [--paths KIND] --frames N -o DIR`:
//! morph two simple polygons through their compatible triangulation.
//!
//! Writes into DIR: `frame_000.svg` … (the chosen path's frames), `strip.svg` and
//! `strip.png` (all frames side by side, flipped triangles red), and `stats.json`: the
//! dissection's counts and per-stage seconds, the improvement's before/after figures,
//! and for every path kind the number of flipped triangles per frame (exact
//! `orient2d`) and its seconds. The files are made in a temporary directory beside DIR
//! and moved in at the end, so a failure leaves no partial output.

use std::path::PathBuf;
use std::time::Instant;

use crate::cli::dissect::dissect_files;
use crate::cli::CliError;
use crate::dissect::render::{png_strip, svg_strip};
use crate::dissect::{flipped, DissectStats, ImproveStats, Path2d, PathKind};
use crate::kernel::plane::orient2d;
use crate::kernel::Sign;

/// Arguments of `shapespace morph2d`.
#[derive(Debug, clap::Args)]
pub struct Morph2dArgs {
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
    /// Vertex paths: linear, intrinsic, arap or arap-symmetric.
    #[arg(long, default_value = "arap-symmetric")]
    pub paths: String,
    /// Number of frames (at least 2: t = 0 and t = 1 included).
    #[arg(long, default_value_t = 9)]
    pub frames: usize,
    /// Output directory.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Keep the construction as it is (no Steiner reduction, no improvement).
    #[arg(long)]
    pub raw: bool,
    /// Also print `stats.json`'s record as one line of JSON on stdout.
    #[arg(long)]
    pub json: bool,
}

#[derive(serde::Serialize)]
struct PathReport {
    paths: &'static str,
    flipped_per_frame: Vec<usize>,
    seconds: f64,
}

#[derive(serde::Serialize)]
struct Report {
    dissection: DissectStats,
    improve: Option<ImproveStats>,
    steiner: usize,
    triangles: usize,
    frames: usize,
    paths: Vec<PathReport>,
    seconds_render: f64,
}

/// Runs `shapespace morph2d`.
///
/// # Errors
/// [`CliError::input`] for bad input or usage, or a failed write.
pub fn run(args: &Morph2dArgs) -> Result<(), CliError> {
    let kind = PathKind::from_name(&args.paths).ok_or_else(|| {
        CliError::input(format!(
            "unknown --paths '{}' (linear, intrinsic, arap, arap-symmetric)",
            args.paths
        ))
    })?;
    if args.frames < 2 {
        return Err(CliError::input("--frames must be at least 2"));
    }
    let (d, improved) = dissect_files(&args.a, &args.b, args.offset, args.pairs.as_deref(), args.raw)?;
    let tris = d.triangles();
    let ts: Vec<f64> = (0..args.frames)
        .map(|k| k as f64 / (args.frames - 1) as f64)
        .collect();
    let mut reports = Vec::new();
    let mut chosen = Vec::new();
    for k in PathKind::ALL {
        let t0 = Instant::now();
        let path = Path2d::new(&d, k).map_err(|e| CliError::input(format!("{}: {e}", k.name())))?;
        let mut frames = Vec::with_capacity(ts.len());
        for &t in &ts {
            frames.push(
                path.frame(t)
                    .map_err(|e| CliError::input(format!("{}: {e}", k.name())))?,
            );
        }
        let seconds = t0.elapsed().as_secs_f64();
        reports.push(PathReport {
            paths: k.name(),
            flipped_per_frame: frames.iter().map(|f| flipped(&tris, f)).collect(),
            seconds,
        });
        if k == kind {
            chosen = frames;
        }
    }
    let t0 = Instant::now();
    let flags: Vec<Vec<bool>> = chosen
        .iter()
        .map(|f| {
            tris.iter()
                .map(|t| orient2d(f[t[0] as usize], f[t[1] as usize], f[t[2] as usize]) != Sign::Positive)
                .collect()
        })
        .collect();
    let mut files: Vec<(String, Vec<u8>)> = Vec::new();
    for (i, f) in chosen.iter().enumerate() {
        let svg = svg_strip(&tris, std::slice::from_ref(f), std::slice::from_ref(&flags[i]));
        files.push((format!("frame_{i:03}.svg"), svg.into_bytes()));
    }
    files.push(("strip.svg".into(), svg_strip(&tris, &chosen, &flags).into_bytes()));
    files.push((
        "strip.png".into(),
        png_strip(&tris, &chosen, &flags).map_err(CliError::input)?,
    ));
    let report = Report {
        dissection: d.stats,
        improve: improved,
        steiner: d.steiner(),
        triangles: tris.len(),
        frames: args.frames,
        paths: reports,
        seconds_render: t0.elapsed().as_secs_f64(),
    };
    let json = serde_json::to_string_pretty(&report).map_err(CliError::input)? + "\n";
    files.push(("stats.json".into(), json.into_bytes()));
    write_dir(&args.output, &files)?;
    if args.json {
        crate::cli::print_json(&serde_json::to_value(&report).map_err(CliError::input)?)?;
    }
    Ok(())
}

/// Writes the files into a fresh temporary directory beside `dir`, then moves them in.
fn write_dir(dir: &std::path::Path, files: &[(String, Vec<u8>)]) -> Result<(), CliError> {
    let fail = |e: std::io::Error| CliError::input(format!("{}: {e}", dir.display()));
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => std::path::Path::new("."),
    };
    let tmp = tempfile::Builder::new()
        .prefix(".morph2d")
        .tempdir_in(parent)
        .map_err(fail)?;
    for (name, bytes) in files {
        std::fs::write(tmp.path().join(name), bytes).map_err(fail)?;
    }
    if dir.exists() {
        for (name, _) in files {
            std::fs::rename(tmp.path().join(name), dir.join(name)).map_err(fail)?;
        }
    } else {
        let path = tmp.keep();
        std::fs::rename(&path, dir).map_err(|e| {
            let _ = std::fs::remove_dir_all(&path);
            fail(e)
        })?;
    }
    Ok(())
}
