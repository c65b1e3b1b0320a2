//! `shapespace align A_EMB.off B_EMB.off --features F.txt -o B_ALIGNED.off [--stats]`:
//! rotate B's sphere embedding, then lay it out on A's feature triangulation (or, when
//! that does not apply, warp it) so that B's feature vertices land bitwise on A's.
//!
//! Both inputs are sphere embeddings (e.g. from `shapespace param --domain sphere`). The
//! output has B's faces and the aligned directions. `--stats` prints one JSON line to
//! stdout: `seconds`, `features`, `rotation`, `rotation_fraction`, `rms_angle_before`,
//! `rms_angle_rotated` (radians), `placed`, `method` (`"layout"` or `"warp"`), the
//! layout's counters (`layout`) or why it did not apply (`layout_failure`), and the
//! warp's counters (`warp`, when it ran).
//!
//! `--refine B_MESH --refined-mesh OUT_MESH`: B's 3-D mesh (the one B_EMB embeds, same
//! faces) may be refined where the patch layout needs more edges at a feature (see
//! `crate::align::refine`: edges split at their midpoints, so the shape is the same).
//! Then B_ALIGNED has B's faces with those splits, and OUT_MESH is B's mesh with the same
//! splits, written even when none was needed, so that the pair always matches. `--stats`
//! then also has `splits`.
//!
//! Exit codes: 2 for unreadable input, a bad features file (with its line), inputs that are
//! not embeddings, or a feature configuration that cannot be matched; 1 when the warp ran
//! but did not converge.

use std::path::PathBuf;
use std::time::Instant;

use crate::align::{align_refining, AlignError, AlignOptions, AlignReport, Split};
use crate::cli::progress::Bar;
use crate::cli::{read_features, save_numbered_like_input, CliError, Staged};
use crate::embed::SphereEmbedding;
use crate::mesh::{Input, Mesh};

/// Arguments of `shapespace align`.
#[derive(Debug, clap::Args)]
pub struct AlignArgs {
    /// Sphere embedding of mesh A (the reference; not changed).
    pub a: PathBuf,
    /// Sphere embedding of mesh B (the one that moves).
    pub b: PathBuf,
    /// Feature pairs `ia ib`, one per line (`#` comments, blank lines allowed).
    #[arg(long)]
    pub features: PathBuf,
    /// Output: B's aligned embedding (`.off`, `.obj`, `.ply`, `.gltf` or `.glb`, by extension).
    #[arg(short, long)]
    pub output: PathBuf,
    /// Skip the least-squares rotation.
    #[arg(long)]
    pub no_rotation: bool,
    /// Do not try the patch layout; warp only.
    #[arg(long)]
    pub no_layout: bool,
    /// Upper bound on warp iterations.
    #[arg(long, default_value_t = 400)]
    pub max_iterations: usize,
    /// B's 3-D mesh (same faces as B's embedding): allows refining B where the layout
    /// needs more edges at a feature.
    #[arg(long, value_name = "B_MESH", requires = "refined_mesh")]
    pub refine: Option<PathBuf>,
    /// Output: B's 3-D mesh with the splits of the aligned embedding (with `--refine`;
    /// `.off`, `.obj` or `.ply` by extension).
    #[arg(long, value_name = "OUT_MESH", requires = "refine")]
    pub refined_mesh: Option<PathBuf>,
    /// Print one JSON line of statistics.
    #[arg(long = "json", visible_alias = "stats")]
    pub stats: bool,
    /// How the mesh files are read.
    #[command(flatten)]
    pub read: crate::cli::ReadArgs,
}

#[derive(serde::Serialize)]
struct Stats {
    seconds: f64,
    #[serde(flatten)]
    report: AlignReport,
    /// Edges of B split (with `--refine`).
    #[serde(skip_serializing_if = "Option::is_none")]
    splits: Option<usize>,
}

/// Runs `shapespace align`.
///
/// # Errors
/// See the module doc for the exit codes.
pub fn run(args: &AlignArgs) -> Result<(), CliError> {
    let t0 = Instant::now();
    // Vertices no face uses are dropped for the work; the features file and the outputs
    // keep the files' numbering.
    let (a, a_dropped) = args.read.load_remembering_dropped(&args.a)?;
    let (b, b_dropped) = args.read.load_remembering_dropped(&args.b)?;
    let pairs = read_features(&args.features, (&a, a_dropped.as_ref()), (&b, b_dropped.as_ref()))?;
    let opts = AlignOptions {
        rotate: !args.no_rotation,
        layout: if args.no_layout {
            None
        } else {
            Some(crate::align::LayoutOptions::default())
        },
        warp: crate::align::WarpOptions {
            max_iterations: args.max_iterations,
            ..Default::default()
        },
        max_refinements: if args.refine.is_some() {
            crate::align::MAX_REFINEMENTS
        } else {
            0
        },
        ..Default::default()
    };
    // B's 3-D mesh, read before the work so that a mismatch fails early.
    let b_mesh = match &args.refine {
        Some(path) => {
            let (mesh, dropped) = args.read.load_remembering_dropped(path)?;
            let same = mesh.topology.vertex_count() == b.topology.vertex_count()
                && mesh.topology.triangles() == b.topology.triangles();
            if !same {
                return Err(CliError::input(format!(
                    "{}: not the mesh that {} embeds (its vertices or faces differ)",
                    path.display(),
                    args.b.display()
                )));
            }
            Some((mesh, dropped))
        }
        None => None,
    };
    let embedding = |mesh: Mesh, input: Input| {
        SphereEmbedding::from_mesh(mesh)
            .map_err(|defect| CliError::input(AlignError::NotAnEmbedding { mesh: input, defect }))
    };
    let (a, b) = (embedding(a, Input::A)?, embedding(b, Input::B)?);
    let bar = Bar::new("align", "features placed");
    let result = align_refining(&a, &b, &pairs, &opts, &mut |done, total| bar.set(done, total));
    bar.finish();
    let (refined, report) = result.map_err(|e| match e {
        AlignError::WarpDidNotConverge { .. } => CliError::negative(e),
        e => CliError::input(e),
    })?;
    // Both outputs or neither.
    let mut staged = Staged::default();
    if let (Some((mesh, dropped)), Some(out_mesh)) = (b_mesh, &args.refined_mesh) {
        let positions = Split::midpoints(&mesh.positions, &refined.splits);
        let path = staged.path(out_mesh)?;
        save_numbered_like_input(&path, dropped.as_ref(), refined.embedding.topology(), &positions)?;
    }
    let out = refined.embedding.as_mesh();
    let path = staged.path(&args.output)?;
    save_numbered_like_input(&path, b_dropped.as_ref(), &out.topology, &out.positions)?;
    staged.commit()?;
    if args.stats {
        let stats = Stats {
            seconds: t0.elapsed().as_secs_f64(),
            report,
            splits: args.refine.is_some().then_some(refined.splits.len()),
        };
        println!("{}", serde_json::to_string(&stats).map_err(CliError::input)?);
    }
    Ok(())
}
