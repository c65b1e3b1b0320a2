//! `shapespace space …`: build a shape space (`.ssp`), synthesize shapes from weights,
//! analyse a shape into weights, describe a space (thesis ch. 5).
//!
//! Outputs go through a temporary file renamed over the target, so a failure leaves
//! nothing partial; errors are one line and exit code 2.

use std::path::{Path, PathBuf};

use crate::cli::info::print_stdout;
use crate::cli::{print_json, CliError, ReadArgs};
use crate::kernel::Point3;
use crate::mesh::io::{write_obj, write_off, write_ply};
use crate::mesh::{Topology, VertexData};
use crate::space::{bounding_diagonal, Fit, NonLinear, Space};

/// Arguments of `shapespace space`.
#[derive(Debug, clap::Args)]
pub struct SpaceArgs {
    /// What to do.
    #[command(subcommand)]
    pub command: SpaceCommand,
}

/// The `space` subcommands.
#[derive(Debug, clap::Subcommand)]
pub enum SpaceCommand {
    /// Build a space from base meshes into an .ssp file.
    Build(BuildArgs),
    /// Synthesize the shape of given weights as a mesh file.
    Synth(SynthArgs),
    /// The weights of a shape on the space's topology, and the residual.
    Analyze(AnalyzeArgs),
    /// Bases, vertices, faces, origin and features of an .ssp file.
    Info(SpaceInfoArgs),
}

/// Arguments of `space build`.
#[derive(Debug, clap::Args)]
#[command(group(clap::ArgGroup::new("mode").required(true).args(["same_connectivity", "level", "overlay"])))]
pub struct BuildArgs {
    /// Base meshes (OBJ, OFF, PLY), in weight order.
    #[arg(required = true)]
    pub bases: Vec<PathBuf>,
    /// The bases already share one connectivity (checked exactly).
    #[arg(long)]
    pub same_connectivity: bool,
    /// Common mesh by L refinements of an icosahedron, every base (closed, genus 0)
    /// embedded on the sphere, aligned to the first by principal axes and sampled.
    #[arg(long, value_name = "L")]
    pub level: Option<u32>,
    /// Common mesh by repeated overlay (not available yet).
    #[arg(long)]
    pub overlay: bool,
    /// Output .ssp file.
    #[arg(short, long)]
    pub output: PathBuf,
    /// Print one line of JSON (bases, vertices, faces, bytes) instead of text.
    #[arg(long)]
    pub json: bool,
    /// How the mesh files are read.
    #[command(flatten)]
    pub read: ReadArgs,
}

/// Arguments of `space synth`.
#[derive(Debug, clap::Args)]
pub struct SynthArgs {
    /// The .ssp file.
    pub space: PathBuf,
    /// One weight per base, comma-separated (e.g. 0.2,0.5,0.3). Linear synthesis takes
    /// any weights; --nonlinear needs them to sum to 1.
    #[arg(long, required = true, value_delimiter = ',', allow_negative_numbers = true)]
    pub weights: Vec<f64>,
    /// Blend per-triangle rotations and stretches instead of positions.
    #[arg(long)]
    pub nonlinear: bool,
    /// Output mesh (.obj, .off or .ply).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Print one line of JSON instead of text: `output`, `vertices`, `weights`, `nonlinear`.
    #[arg(long)]
    pub json: bool,
}

/// Arguments of `space analyze`.
#[derive(Debug, clap::Args)]
pub struct AnalyzeArgs {
    /// The .ssp file.
    pub space: PathBuf,
    /// A mesh on the space's topology (same vertex count and faces).
    pub shape: PathBuf,
    /// Weights of any sum (the linear span) instead of affine ones (sum 1).
    #[arg(long, conflicts_with = "nonlinear")]
    pub general: bool,
    /// Gauss–Newton in the non-linear space, from the linear fit.
    #[arg(long)]
    pub nonlinear: bool,
    /// Print one line of JSON instead of text.
    #[arg(long)]
    pub json: bool,
    /// How the mesh files are read.
    #[command(flatten)]
    pub read: ReadArgs,
}

/// Arguments of `space info`.
#[derive(Debug, clap::Args)]
pub struct SpaceInfoArgs {
    /// The .ssp file.
    pub space: PathBuf,
    /// Print one line of JSON instead of text.
    #[arg(long)]
    pub json: bool,
}

/// Runs `shapespace space`.
///
/// # Errors
/// [`CliError::input`] for unreadable or invalid input and out-of-range parameters.
pub fn run(args: &SpaceArgs) -> Result<(), CliError> {
    match &args.command {
        SpaceCommand::Build(a) => run_build(a),
        SpaceCommand::Synth(a) => run_synth(a),
        SpaceCommand::Analyze(a) => run_analyze(a),
        SpaceCommand::Info(a) => run_info(a),
    }
}

fn run_build(a: &BuildArgs) -> Result<(), CliError> {
    if a.overlay {
        return Err(CliError::input(
            "--overlay (a common mesh by repeated overlay) is not available yet; use --level L \
             (refinement of an icosahedron) or --same-connectivity",
        ));
    }
    let space = match a.level {
        Some(level) => refined_space(&a.bases, level, &a.read)?,
        None => {
            let (space, reports) =
                Space::from_same_connectivity_with(&a.bases, &a.read.options()).map_err(CliError::input)?;
            a.read.warn_each(&a.bases, &reports);
            space
        }
    };
    let bytes = space.to_bytes().map_err(CliError::input)?;
    crate::mesh::io::write::atomically(&a.output, |w| std::io::Write::write_all(w, &bytes))
        .map_err(CliError::input)?;
    let (n, v, f) = (
        space.base_count(),
        space.vertex_count(),
        space.topology().face_count(),
    );
    let text = if a.json {
        format!(
            "{}\n",
            serde_json::json!({"output": a.output.display().to_string(), "bases": n,
                "vertices": v, "faces": f, "bytes": bytes.len()})
        )
    } else {
        format!(
            "{}: {n} bases × {v} vertices, {f} faces, {} bytes\n",
            a.output.display(),
            bytes.len()
        )
    };
    print_stdout(&text)
}

/// The bases sampled on the icosahedron refined `level` times (remesh), automatic
/// correspondence by principal axes.
fn refined_space(paths: &[PathBuf], level: u32, read: &ReadArgs) -> Result<Space, CliError> {
    use rayon::prelude::*;
    let meshes: Vec<crate::mesh::Mesh> = paths.par_iter().map(|p| read.load(p)).collect::<Result<_, _>>()?;
    let names: Vec<String> = paths
        .iter()
        .map(|p| {
            p.file_stem()
                .map_or_else(String::new, |s| s.to_string_lossy().into_owned())
        })
        .collect();
    let (shapes, _) = crate::remesh::refined_shapes(
        &meshes,
        &names,
        level as usize,
        &crate::remesh::Correspondence::Automatic,
        &crate::remesh::RemeshOptions::default(),
        &mut |_, _, _, _| {},
    )
    .map_err(CliError::input)?;
    Ok(Space::new(shapes, crate::space::Origin::Refinement { level }))
}

fn read_space(path: &Path) -> Result<Space, CliError> {
    Space::read(path).map_err(|e| match e {
        crate::space::FileError::Read { .. } => CliError::input(e),
        e => CliError::input(format!("{}: {e}", path.display())),
    })
}

fn run_synth(a: &SynthArgs) -> Result<(), CliError> {
    let space = read_space(&a.space)?;
    let g = if a.nonlinear {
        NonLinear::new(&space)
            .and_then(|nl| nl.synthesize(&a.weights))
            .map_err(CliError::input)?
    } else {
        space.synthesize(&a.weights).map_err(CliError::input)?
    };
    save_geometry(&a.output, space.topology(), &g)?;
    if a.json {
        return print_json(&serde_json::json!({
            "output": a.output,
            "vertices": g.len(),
            "weights": a.weights,
            "nonlinear": a.nonlinear,
        }));
    }
    print_stdout(&format!(
        "{}: {} vertices, weights {:?}{}\n",
        a.output.display(),
        g.len(),
        a.weights,
        if a.nonlinear { " (non-linear)" } else { "" }
    ))
}

/// Writes `positions` on `topology` in the format of `path`'s extension.
fn save_geometry(path: &Path, topology: &Topology, positions: &VertexData<Point3>) -> Result<(), CliError> {
    let ext = path
        .extension()
        .and_then(|e| e.to_str())
        .unwrap_or("")
        .to_ascii_lowercase();
    match ext.as_str() {
        "obj" => write_obj(path, topology, positions),
        "off" => write_off(path, topology, positions),
        "ply" => write_ply(path, topology, positions),
        _ => {
            return Err(CliError::input(format!(
                "{}: unknown mesh format {ext:?}: expected .obj, .off or .ply",
                path.display()
            )))
        }
    }
    .map_err(CliError::input)
}

fn run_analyze(a: &AnalyzeArgs) -> Result<(), CliError> {
    let space = read_space(&a.space)?;
    let (soup, _) = a.read.read_soup(&a.shape)?;
    let k = space.topology();
    let on_k = soup.positions.len() == k.vertex_count() && soup.triangles == k.triangles();
    if !on_k {
        return Err(CliError::input(format!(
            "{}: not on the space's topology ({} vertices and {} faces, the space has {} and {}, \
             or the faces differ): bring it onto the space's topology first",
            a.shape.display(),
            soup.positions.len(),
            soup.triangles.len(),
            k.vertex_count(),
            k.face_count()
        )));
    }
    let g = VertexData::from_vec(soup.positions);
    let analysis = space.analysis().map_err(CliError::input)?;
    let (fit, kind): (Fit, &str) = if a.nonlinear {
        let nl = NonLinear::new(&space).map_err(CliError::input)?;
        (
            nl.analyze(&analysis, &g, 20).map_err(CliError::input)?,
            "non-linear",
        )
    } else if a.general {
        (analysis.general_weights(&g).map_err(CliError::input)?, "general")
    } else {
        (analysis.weights(&g).map_err(CliError::input)?, "affine")
    };
    let diag = bounding_diagonal(g.values());
    let rel = |x: f64| if diag > 0.0 { x / diag } else { x };
    let names = space.shapes().names();
    let text = if a.json {
        let weights: serde_json::Map<String, serde_json::Value> = names
            .iter()
            .zip(&fit.weights)
            .map(|(n, w)| (n.clone(), serde_json::json!(w)))
            .collect();
        format!(
            "{}\n",
            serde_json::json!({"kind": kind, "weights": fit.weights, "by_name": weights,
                "sum": fit.weights.iter().sum::<f64>(),
                "rms": fit.residual.rms, "max": fit.residual.max, "max_vertex": fit.residual.max_vertex,
                "diagonal": diag, "relative_rms": rel(fit.residual.rms), "relative_max": rel(fit.residual.max)})
        )
    } else {
        let mut s = format!("{} weights of {}:\n", kind, a.shape.display());
        for (n, w) in names.iter().zip(&fit.weights) {
            s.push_str(&format!("  {n:>12}  {w:+.9}\n"));
        }
        s.push_str(&format!(
            "residual: RMS {:.3e} ({:.3e} of the diagonal), max {:.3e} at vertex {} ({:.3e})\n",
            fit.residual.rms,
            rel(fit.residual.rms),
            fit.residual.max,
            fit.residual.max_vertex,
            rel(fit.residual.max)
        ));
        s
    };
    print_stdout(&text)
}

fn run_info(a: &SpaceInfoArgs) -> Result<(), CliError> {
    let space = read_space(&a.space)?;
    let bytes = std::fs::metadata(&a.space).map(|m| m.len()).unwrap_or(0);
    let origin = space.origin();
    let level = match origin {
        crate::space::Origin::Refinement { level } => Some(level),
        _ => None,
    };
    let names = space.shapes().names();
    let text = if a.json {
        format!(
            "{}\n",
            serde_json::json!({"bases": space.base_count(), "names": names,
                "vertices": space.vertex_count(), "faces": space.topology().face_count(),
                "origin": origin.name(), "level": level,
                "features": space.features().iter().map(|v| v.0).collect::<Vec<_>>(),
                "bytes": bytes})
        )
    } else {
        format!(
            "{}: {} bases ({}), {} vertices, {} faces, origin {}{}, {} feature vertices, {bytes} bytes\n",
            a.space.display(),
            space.base_count(),
            names.join(", "),
            space.vertex_count(),
            space.topology().face_count(),
            origin.name(),
            level.map_or_else(String::new, |l| format!(" (level {l})")),
            space.features().len()
        )
    };
    print_stdout(&text)
}
