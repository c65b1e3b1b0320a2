//! `shapespace anim …`: compress, decompress, export and build animations (thesis ch. 7).
//!
//! Frames are taken in the order given on the command line (a shell glob sorts names, so
//! `frames/*.obj` with names `0001.obj …` is in order). Output files are written through a
//! temporary file (or directory) and renamed, so a failure leaves nothing partial.

use std::path::{Path, PathBuf};
use std::time::Instant;

use crate::anim::compress::Analysis;
use crate::anim::curve::{write_curve_gltf, Keys};
use crate::anim::gltf::export_gltf;
use crate::anim::metrics::{bpvf, kg_error, max_error};
use crate::anim::report::{plot_png, prefix_curve, rate_curve, Curve, Point};
use crate::anim::{compress, decompress, read_frames_with, AnimError, Layout, Options, Quality};
use crate::cli::info::print_stdout;
use crate::cli::{print_json, progress, CliError, ReadArgs};
use crate::mesh::io::write::atomically;
use crate::mesh::io::write_obj;
use crate::mesh::ShapeSet;

/// Arguments of `shapespace anim`.
#[derive(Debug, clap::Args)]
pub struct AnimArgs {
    /// What to do.
    #[command(subcommand)]
    pub command: AnimCommand,
}

/// The `anim` subcommands.
#[derive(Debug, clap::Subcommand)]
pub enum AnimCommand {
    /// Compress frames (OBJ/OFF/PLY, one connectivity, or one glTF) into an .ssa stream.
    Compress(CompressArgs),
    /// Decode an .ssa stream (or a prefix of its bases) into DIR/0001.obj, ….
    Decompress(DecompressArgs),
    /// Export an .ssa stream as glTF 2.0 morph targets with a weight animation.
    Gltf(GltfArgs),
    /// Play a Catmull–Rom curve through key weights of base shapes, as glTF.
    Curve(CurveArgs),
    /// Measure error against rate (table on stdout, plot as PNG).
    Report(ReportArgs),
}

/// Arguments of `anim compress`.
#[derive(Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("amount").required(true).args(["bases", "kg_error"])))]
pub struct CompressArgs {
    /// Frame files, in animation order.
    #[arg(required = true)]
    pub frames: Vec<PathBuf>,
    /// Keep at most K bases (with the step of --bits).
    #[arg(long, value_name = "K")]
    pub bases: Option<usize>,
    /// Reach this KG error (percent) with the fewest bits.
    #[arg(long, value_name = "E", conflicts_with = "bits")]
    pub kg_error: Option<f64>,
    /// Quantization: the most important basis gets about B + 1 bits per value.
    #[arg(long, value_name = "B", default_value_t = 12)]
    pub bits: u32,
    /// PCA of shapes (one coefficient per frame) instead of vertex trajectories.
    #[arg(long)]
    pub shapes: bool,
    /// Normalize frames to centroid and principal axes first.
    #[arg(long)]
    pub normalize: bool,
    /// Output stream.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Print one line of JSON: frames, vertices, bases, kg_error, max_error, bpvf, bytes,
    /// seconds.
    #[arg(long)]
    pub json: bool,
    /// How the mesh files are read.
    #[command(flatten)]
    pub read: ReadArgs,
}

/// Arguments of `anim decompress`.
#[derive(Debug, clap::Args)]
pub struct DecompressArgs {
    /// The .ssa stream.
    pub input: PathBuf,
    /// Decode only the first k bases.
    #[arg(long)]
    pub bases: Option<usize>,
    /// Output directory (created; must not exist or be empty).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Print one line of JSON instead of text: `output`, `frames`, `vertices`.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `anim gltf`.
#[derive(Debug, clap::Args)]
pub struct GltfArgs {
    /// The .ssa stream.
    pub input: PathBuf,
    /// Morph targets (shape bases) to write (default: as many as the stream has bases).
    #[arg(long)]
    pub bases: Option<usize>,
    /// Frames per second of the weight animation.
    #[arg(long, default_value_t = 30.0)]
    pub fps: f64,
    /// Output (.glb binary, .gltf embedded JSON).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Print one line of JSON instead of text: `output`, `frames`, `morph_targets`.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `anim curve`.
#[derive(Debug, clap::Args)]
pub struct CurveArgs {
    /// Base shapes (an .ssa stream, a glTF, or frame files) followed by KEYS.csv
    /// (`time,w1,…,wn` per line, weights summing to 1).
    #[arg(required = true, num_args = 2..)]
    pub inputs: Vec<PathBuf>,
    /// Samples per second.
    #[arg(long, default_value_t = 30.0)]
    pub fps: f64,
    /// Output (.glb or .gltf).
    #[arg(short, long)]
    pub output: PathBuf,
    /// How the mesh files are read.
    #[command(flatten)]
    pub read: ReadArgs,
    /// Print one line of JSON instead of text: `output`, `bases`, `keys`, `samples`, `fps`.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `anim report`.
#[derive(Debug, clap::Args)]
pub struct ReportArgs {
    /// Frame files, in animation order.
    #[arg(required = true)]
    pub frames: Vec<PathBuf>,
    /// Largest number of bases in the per-k table.
    #[arg(long, default_value_t = 64)]
    pub max_bases: usize,
    /// PNG plot of KG error against bpvf.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Print JSON instead of tables.
    #[arg(long)]
    pub json: bool,
    /// How the mesh files are read.
    #[command(flatten)]
    pub read: ReadArgs,
}

/// Runs `shapespace anim`.
///
/// # Errors
/// [`CliError::input`] for unreadable or invalid input and out-of-range parameters.
pub fn run(args: &AnimArgs) -> Result<(), CliError> {
    match &args.command {
        AnimCommand::Compress(a) => run_compress(a),
        AnimCommand::Decompress(a) => run_decompress(a),
        AnimCommand::Gltf(a) => run_gltf(a),
        AnimCommand::Curve(a) => run_curve(a),
        AnimCommand::Report(a) => run_report(a),
    }
}

fn input(e: AnimError) -> CliError {
    CliError::input(e)
}

fn read_bytes(path: &Path) -> Result<Vec<u8>, CliError> {
    std::fs::read(path).map_err(|e| CliError::input(format!("{}: {e}", path.display())))
}

fn write_bytes(path: &Path, bytes: &[u8]) -> Result<(), CliError> {
    atomically(path, |w| std::io::Write::write_all(w, bytes)).map_err(CliError::input)
}

fn run_compress(a: &CompressArgs) -> Result<(), CliError> {
    if a.bases == Some(0) {
        return Err(CliError::input("--bases must be at least 1"));
    }
    let set = read_frames(&a.frames, &a.read)?;
    progress::stage(&format!(
        "compressing {} frames × {} vertices",
        set.len(),
        set.vertex_count()
    ));
    let start = Instant::now();
    let options = Options {
        layout: if a.shapes {
            Layout::Shapes
        } else {
            Layout::Trajectories
        },
        normalized: a.normalize,
        max_bases: a.bases,
        quality: a.kg_error.map_or(Quality::Bits(a.bits), Quality::KgError),
    };
    let c = compress(&set, &options).map_err(input)?;
    let seconds = start.elapsed().as_secs_f64();
    write_bytes(&a.output, &c.bytes)?;
    let decoded = c.quantized.model(usize::MAX).play();
    let (f, v) = (set.len(), set.vertex_count());
    let kg = kg_error(set.geometries(), &decoded);
    let max = max_error(set.geometries(), &decoded);
    let rate = bpvf(c.bytes.len(), v, f);
    let text = if a.json {
        format!(
            "{}\n",
            serde_json::json!({"frames": f, "vertices": v, "bases": c.quantized.bases.len(),
                "kg_error": kg, "max_error": max, "bpvf": rate, "bytes": c.bytes.len(),
                "seconds": seconds})
        )
    } else {
        format!(
            "{}: {f} frames × {v} vertices, {} bases, KG error {kg:.4} %, max error {max:.3e} of the diagonal, \
             {rate:.3} bpvf ({} bytes), {seconds:.2} s\n",
            a.output.display(),
            c.quantized.bases.len(),
            c.bytes.len()
        )
    };
    print_stdout(&text)
}

fn run_decompress(a: &DecompressArgs) -> Result<(), CliError> {
    let set = decompress(&read_bytes(&a.input)?, a.bases)
        .map_err(|e| CliError::input(format!("{}: {e}", a.input.display())))?;
    let out = &a.output;
    if out.exists()
        && std::fs::read_dir(out)
            .map(|mut d| d.next().is_some())
            .unwrap_or(true)
    {
        return Err(CliError::input(format!(
            "{}: exists and is not an empty directory",
            out.display()
        )));
    }
    let parent = match out.parent() {
        Some(p) if !p.as_os_str().is_empty() => p.to_path_buf(),
        _ => PathBuf::from("."),
    };
    let fail = |e: std::io::Error| CliError::input(format!("{}: {e}", out.display()));
    let tmp = tempfile::Builder::new()
        .prefix(".anim-")
        .tempdir_in(&parent)
        .map_err(fail)?;
    for (i, g) in set.geometries().iter().enumerate() {
        write_obj(tmp.path().join(format!("{:04}.obj", i + 1)), set.topology(), g)
            .map_err(CliError::input)?;
    }
    if out.exists() {
        std::fs::remove_dir(out).map_err(fail)?;
    }
    let kept = tmp.keep();
    std::fs::rename(&kept, out).map_err(|e| {
        let _ = std::fs::remove_dir_all(&kept);
        fail(e)
    })?;
    if a.json {
        return print_json(&serde_json::json!({
            "output": out,
            "frames": set.len(),
            "vertices": set.topology().vertex_count(),
        }));
    }
    print_stdout(&format!("{}: {} frames\n", out.display(), set.len()))
}

fn run_gltf(a: &GltfArgs) -> Result<(), CliError> {
    let bytes = read_bytes(&a.input)?;
    let wrap = |e: AnimError| CliError::input(format!("{}: {e}", a.input.display()));
    let (q, _) = crate::anim::stream::read(&bytes, a.bases).map_err(wrap)?;
    let set = decompress(&bytes, a.bases).map_err(wrap)?;
    let k = a.bases.unwrap_or(q.bases.len()).min(set.len());
    let name = a
        .input
        .file_stem()
        .map_or_else(|| "animation".into(), |s| s.to_string_lossy().into_owned());
    let k = export_gltf(&a.output, &set, k, a.fps, &name).map_err(input)?;
    if a.json {
        return print_json(&serde_json::json!({
            "output": a.output,
            "frames": set.len(),
            "morph_targets": k,
        }));
    }
    print_stdout(&format!(
        "{}: {} frames, {k} morph targets\n",
        a.output.display(),
        set.len()
    ))
}

/// Base shapes from an .ssa stream, a glTF, or frame files.
fn base_shapes(paths: &[PathBuf], read: &ReadArgs) -> Result<ShapeSet, CliError> {
    if let [one] = paths {
        if one.extension().is_some_and(|e| e.eq_ignore_ascii_case("ssa")) {
            return decompress(&read_bytes(one)?, None)
                .map_err(|e| CliError::input(format!("{}: {e}", one.display())));
        }
    }
    read_frames(paths, read)
}

/// The frames of `paths` (see [`read_frames_with`]), warning about ear-clipped faces.
fn read_frames(paths: &[PathBuf], read: &ReadArgs) -> Result<ShapeSet, CliError> {
    let (frames, reports) = read_frames_with(paths, &read.options()).map_err(input)?;
    read.warn_each(paths, &reports);
    Ok(frames)
}

fn run_curve(a: &CurveArgs) -> Result<(), CliError> {
    let (keys_path, shapes) = a
        .inputs
        .split_last()
        .ok_or_else(|| CliError::input("no KEYS.csv given"))?;
    let bases = base_shapes(shapes, &a.read)?;
    let keys = Keys::read_csv(keys_path, bases.len()).map_err(input)?;
    let name = keys_path
        .file_stem()
        .map_or_else(|| "curve".into(), |s| s.to_string_lossy().into_owned());
    let samples = write_curve_gltf(&a.output, &bases, &keys, a.fps, &name).map_err(input)?;
    if a.json {
        return print_json(&serde_json::json!({
            "output": a.output,
            "bases": bases.len(),
            "keys": keys.times.len(),
            "samples": samples,
            "fps": a.fps,
        }));
    }
    print_stdout(&format!(
        "{}: {} base shapes, {} keys, {samples} samples at {} fps\n",
        a.output.display(),
        bases.len(),
        keys.times.len(),
        a.fps
    ))
}

/// The measured configurations of the report: label, layout, normalization.
const CONFIGS: [(&str, Layout, bool); 3] = [
    ("trajectory PCA", Layout::Trajectories, false),
    ("shape PCA, normalized", Layout::Shapes, true),
    ("shape PCA, not normalized", Layout::Shapes, false),
];

/// Bit settings of the rate curves.
const BITS: [u32; 12] = [3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 14, 16];

fn run_report(a: &ReportArgs) -> Result<(), CliError> {
    let set = read_frames(&a.frames, &a.read)?;
    progress::stage(&format!(
        "rate curves of {} frames × {} vertices",
        set.len(),
        set.vertex_count()
    ));
    let mut curves = Vec::new();
    let mut targets = Vec::new();
    let mut per_k = None;
    for (label, layout, normalized) in CONFIGS {
        let analysis = Analysis::new(&set, layout, normalized).map_err(input)?;
        let points = rate_curve(&analysis, &BITS, None).map_err(input)?;
        curves.push(Curve {
            label: label.to_string(),
            points,
        });
        let mut at = Vec::new();
        for target in [1.0, 0.1] {
            let (q, _) = analysis.step_for_kg(target, None).map_err(input)?;
            at.push((target, crate::anim::report::point(&analysis, &q)));
        }
        targets.push((label, at));
        if per_k.is_none() {
            let q = analysis
                .quantize(analysis.step_for_bits(12), Some(a.max_bases))
                .map_err(input)?;
            per_k = Some(prefix_curve(&analysis, &q, a.max_bases));
        }
    }
    plot_png(&a.output, &curves).map_err(input)?;
    let per_k = per_k.unwrap_or_default();
    if a.json {
        let t: Vec<_> = targets
            .iter()
            .map(|(l, at)| serde_json::json!({"label": l, "points": at.iter().map(|(t, p)| serde_json::json!({"target": t, "point": p})).collect::<Vec<_>>()}))
            .collect();
        let doc = serde_json::json!({"frames": set.len(), "vertices": set.vertex_count(),
            "curves": curves, "kg_targets": t, "per_k_trajectory_bits12": per_k});
        return print_stdout(&format!("{doc}\n"));
    }
    let mut s = format!(
        "{} frames × {} vertices; plot: {} (KG error, log scale, against bpvf; {})\n\n",
        set.len(),
        set.vertex_count(),
        a.output.display(),
        CONFIGS
            .iter()
            .zip(["red", "blue", "green"])
            .map(|((l, _, _), c)| format!("{c}: {l}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    s += "| configuration | bpvf at KG 1 % (KG) | bpvf at KG 0.1 % (KG) |\n|---|---|---|\n";
    for (label, at) in &targets {
        s += &format!(
            "| {label} | {:.3} ({:.3}) | {:.3} ({:.4}) |\n",
            at[0].1.bpvf, at[0].1.kg_error, at[1].1.bpvf, at[1].1.kg_error
        );
    }
    for c in &curves {
        s += &format!("\n{} over bits {BITS:?}:\n\n{}", c.label, table(&c.points));
    }
    s += &format!(
        "\ntrajectory PCA, 12 bits, prefixes of k bases:\n\n{}",
        table(&per_k)
    );
    print_stdout(&s)
}

fn table(points: &[Point]) -> String {
    let mut s = String::from("| bases | KG error % | max error | bpvf | bytes |\n|---|---|---|---|---|\n");
    for p in points {
        s += &format!(
            "| {} | {:.4} | {:.3e} | {:.3} | {} |\n",
            p.bases, p.kg_error, p.max_error, p.bpvf, p.bytes
        );
    }
    s
}
