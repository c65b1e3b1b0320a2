//! `shapespace morph A B [--features F] [--paths linear|affine|laplacian|arap] [--frames N]
//! [--sweep x|y|z|FILE] [-o DIR] [--json]`: the whole job on a user's own meshes.
//!
//! Two closed genus-0 meshes are morphed over the sphere, two disks over the unit disk.
//! The stages (validate, embed, align, overlay, common mesh, path, outputs) each print
//! one line on stderr, with a bar where they report progress; an inward-facing input is
//! turned outward with a warning. DIR (default `morph-out`) then holds `morph.glb`,
//! `preview.png`, `stats.json` and `frames/0000.obj` …, all written together: a failed
//! run leaves DIR as it was. The last lines on stdout name what was written and what to
//! open; `--json` prints `stats.json`'s content as one line instead.
//!
//! Exit codes: 2 for unreadable or unsuitable input (wrong genus, a disk with a closed
//! mesh, a features file that does not fit, an unwritable DIR), 1 when the alignment ran
//! but did not converge.

use std::path::PathBuf;
use std::time::Instant;

use crate::align::AlignError;
use crate::cli::info::print_stdout;
use crate::cli::progress::{self, Bar};
use crate::cli::{read_features, CliError};
use crate::morph::output::{write_dir, OutputOptions};
use crate::morph::{domain_of, morph, Correspondence, Input, MorphError, MorphOptions, Stage};
use crate::param::sphere::SphereMethod;
use crate::paths::{self, LaplacianOptions, PathKind, PathOptions, Sweep};

/// Arguments of `shapespace morph`.
#[derive(Debug, clap::Args)]
pub struct MorphArgs {
    /// The start shape (`.off`, `.obj`, `.ply`).
    pub a: PathBuf,
    /// The end shape.
    pub b: PathBuf,
    /// Corresponding vertices `ia ib`, one pair per line; without it the correspondence is
    /// automatic (principal axes and their extreme vertices).
    #[arg(long, value_name = "F")]
    pub features: Option<PathBuf>,
    /// How vertices move.
    #[arg(long, value_name = "PATH", default_value = "arap", value_parser = ["linear", "affine", "laplacian", "arap"])]
    pub paths: String,
    /// Number of frames sampled (the first is A, the last B).
    #[arg(long, value_name = "N", default_value_t = 30,
          value_parser = clap::value_parser!(u32).range(2..=10_000))]
    pub frames: u32,
    /// With `--paths laplacian`: let the change travel along an axis (`x`, `y`, `z`) or
    /// by per-vertex start times in [0, 1] read from FILE (one per common vertex).
    #[arg(long, value_name = "x|y|z|FILE")]
    pub sweep: Option<String>,
    /// With `--sweep`: each vertex's transition takes this fraction of the morph.
    #[arg(long, value_name = "W", default_value_t = 0.5)]
    pub blend: f64,
    /// Sphere embedding method.
    #[arg(long, default_value = "stereo", value_parser = ["star", "stereo", "relax"])]
    pub method: String,
    /// Output directory.
    #[arg(short, long, value_name = "DIR", default_value = "morph-out")]
    pub output: PathBuf,
    /// Count the self-intersecting triangle pairs of every frame (exact) into stats.json.
    #[arg(long)]
    pub check_intersections: bool,
    /// Print the statistics as one JSON line instead of the summary.
    #[arg(long)]
    pub json: bool,
    /// How the mesh files are read.
    #[command(flatten)]
    pub read: crate::cli::ReadArgs,
}

fn kind_of(name: &str) -> PathKind {
    PathKind::ALL
        .into_iter()
        .find(|k| k.name() == name)
        .unwrap_or(PathKind::Arap)
}

/// The `--sweep` option as a [`Sweep`].
fn sweep_of(args: &MorphArgs) -> Result<Sweep, CliError> {
    let Some(s) = &args.sweep else {
        return Ok(Sweep::Uniform);
    };
    if args.paths != "laplacian" {
        return Err(CliError::input("--sweep applies only to --paths laplacian"));
    }
    Ok(match s.as_str() {
        "x" => Sweep::Axis(0),
        "y" => Sweep::Axis(1),
        "z" => Sweep::Axis(2),
        file => {
            let text = std::fs::read_to_string(file).map_err(|e| CliError::input(format!("{file}: {e}")))?;
            let mut starts = Vec::new();
            for (i, line) in text.lines().enumerate() {
                let line = line.trim();
                if line.is_empty() || line.starts_with('#') {
                    continue;
                }
                let v: f64 = line.parse().map_err(|_| {
                    CliError::input(format!(
                        "{file}: line {}: expected a number, found {line:?}",
                        i + 1
                    ))
                })?;
                starts.push(v);
            }
            Sweep::Starts(starts)
        }
    })
}

/// One line per stage on stderr, and a bar for the stages that count their work (none
/// with `--json`, whose stdout is the record).
struct Stages {
    current: Option<Stage>,
    bar: Option<Bar>,
    quiet: bool,
}

impl Stages {
    fn report(&mut self, stage: Stage, done: usize, total: usize) {
        if self.current != Some(stage) {
            self.finish();
            self.current = Some(stage);
            if !self.quiet {
                progress::stage(stage.describe());
            }
        }
        if total > 0 && !self.quiet {
            self.bar.get_or_insert_with(|| Bar::new(" ", "")).set(done, total);
        }
    }

    fn line(&mut self, text: &str) {
        self.finish();
        if !self.quiet {
            progress::stage(text);
        }
    }

    fn finish(&mut self) {
        self.bar = None;
    }
}

/// Fails unless a directory can be created beside `dir` (where the outputs are staged);
/// missing parent directories are created.
fn probe_output(dir: &std::path::Path) -> Result<(), CliError> {
    let parent = match dir.parent() {
        Some(p) if !p.as_os_str().is_empty() => p,
        _ => std::path::Path::new("."),
    };
    std::fs::create_dir_all(parent)
        .and_then(|()| {
            tempfile::Builder::new()
                .prefix(".shapespace-probe-")
                .tempdir_in(parent)
        })
        .map(drop)
        .map_err(|e| CliError::input(format!("{}: cannot write here: {e}", dir.display())))
}

fn morph_error(e: MorphError) -> CliError {
    match &e {
        MorphError::Align {
            source: AlignError::WarpDidNotConverge { .. },
        } => CliError::negative(e),
        _ => CliError::input(e),
    }
}

/// Runs `shapespace morph`.
///
/// # Errors
/// See the module doc for the exit codes.
pub fn run(args: &MorphArgs) -> Result<(), CliError> {
    let t0 = Instant::now();
    let kind = kind_of(&args.paths);
    let sweep = sweep_of(args)?;
    if !(args.blend > 0.0 && args.blend <= 1.0) {
        return Err(CliError::input(format!(
            "--blend {} is not in (0, 1]",
            args.blend
        )));
    }
    if args.output.exists() && !args.output.is_dir() {
        return Err(CliError::input(format!(
            "{}: exists and is not a directory",
            args.output.display()
        )));
    }
    // Vertices no face uses are dropped with a warning; a features file keeps the files'
    // numbering.
    let (a, a_dropped) = args.read.load_remembering_dropped(&args.a)?;
    let (b, b_dropped) = args.read.load_remembering_dropped(&args.b)?;
    // Everything a user can get wrong is checked before the first progress line, so a bad
    // input gives exactly one line on stderr.
    domain_of(&a, &b).map_err(CliError::input)?;
    probe_output(&args.output)?;
    let correspondence = match &args.features {
        Some(f) => Correspondence::Features(read_features(
            f,
            (&a, a_dropped.as_ref()),
            (&b, b_dropped.as_ref()),
        )?),
        None => Correspondence::Automatic,
    };
    let opts = MorphOptions {
        method: SphereMethod::from_name(&args.method).unwrap_or(SphereMethod::Stereo),
        ..MorphOptions::default()
    };
    let mut stages = Stages {
        current: None,
        bar: None,
        quiet: args.json,
    };
    let m = morph(&a, &b, &correspondence, &opts, &mut |s, i, n| {
        stages.report(s, i, n)
    })
    .map_err(morph_error)?;
    for input in &m.reversed {
        let path = if *input == Input::A { &args.a } else { &args.b };
        eprintln!(
            "shapespace: warning: {} faces inward (negative volume); its faces were reversed \
             (`shapespace orient` writes the outward mesh)",
            path.display()
        );
    }

    stages.line(&format!("building the {} path", kind.name()));
    let start = Instant::now();
    let path_opts = PathOptions {
        laplacian: LaplacianOptions {
            sweep,
            width: args.blend,
            ..LaplacianOptions::default()
        },
    };
    let path = paths::build(kind, &m.shapes, &path_opts).map_err(CliError::input)?;
    let path_seconds = start.elapsed().as_secs_f64();

    let out_opts = OutputOptions {
        kind,
        frames: args.frames as usize,
        check_intersections: args.check_intersections,
        ..OutputOptions::default()
    };
    let stats = write_dir(
        &args.output,
        &m,
        path.as_ref(),
        path_seconds,
        &out_opts,
        &mut |what| stages.line(what),
        &mut |_, _| Ok(()),
    )
    .map_err(CliError::input)?;
    stages.finish();

    if args.json {
        return print_stdout(&(serde_json::to_string(&stats).map_err(CliError::input)? + "\n"));
    }
    let dir = args.output.display();
    let last = stats.quality.last();
    print_stdout(&format!(
        "common mesh: {} vertices, {} triangles ({} domain{})\n\
         V(0) and V(1) lie within {:.1e} and {:.1e} (relative) of A and B\n\
         wrote {dir}/morph.glb (open it in any glTF viewer: it plays the morph), {dir}/preview.png \
         (the frames in a row), {dir}/stats.json and {dir}/frames/0000.obj … {:04}.obj \
         ({} frames, {} path)\n\
         median rigidity distortion at the end: {:.3}; total {:.2} s\n",
        stats.common_vertices,
        stats.common_faces,
        if stats.domain == crate::morph::Domain::Sphere {
            "sphere"
        } else {
            "disk"
        },
        if m.splits.is_empty() {
            String::new()
        } else {
            format!(", B refined by {} splits", m.splits.len())
        },
        stats.fidelity.a.relative,
        stats.fidelity.b.relative,
        stats.frames - 1,
        stats.frames,
        kind.name(),
        last.map_or(0.0, |q| q.rigidity_median),
        t0.elapsed().as_secs_f64()
    ))
}
