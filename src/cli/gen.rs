//! `shapespace gen plane|sphere N SEED -o X.off [--snap K] [--share-vertices OTHER.off
//! --fraction F | --share-edges OTHER.off --fraction F | --refine OTHER.off]`: seeded random
//! triangulations and their degenerate companions (see [`crate::gen`]), as inputs for
//! overlay tests, benchmarks and users. The OFF is written atomically with shortest
//! round-trip decimals, so reading it back gives the generated doubles bit-exactly.

use std::path::PathBuf;

use crate::cli::{print_json, CliError, ReadArgs};
use crate::gen::{self, GenOptions, Relation};
use crate::mesh::io::save;

/// The domain to generate on.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum GenDomain {
    /// The unit square [0, 1)², z = 0.
    Plane,
    /// The unit sphere (directions).
    Sphere,
}

/// Arguments of `shapespace gen`.
#[derive(Debug, clap::Args)]
pub struct GenArgs {
    /// plane or sphere.
    #[arg(value_enum)]
    pub domain: GenDomain,
    /// Number of new random points (ignored with --refine).
    pub n: usize,
    /// Seed: the same arguments always give the same file (ignored with --refine).
    pub seed: u64,
    /// Output embedding (`.off`, `.obj`, `.ply`, `.gltf` or `.glb`, by extension).
    #[arg(short = 'o', long = "output")]
    pub output: PathBuf,
    /// Round new coordinates to multiples of 1/K (a power of two keeps them exact and makes
    /// the result refinable).
    #[arg(long, value_name = "K")]
    pub snap: Option<u32>,
    /// Include a fraction (--fraction) of this mesh's vertices bit-exactly.
    #[arg(long, value_name = "OTHER.off", conflicts_with_all = ["share_edges", "refine"])]
    pub share_vertices: Option<PathBuf>,
    /// Keep a fraction (--fraction) of this mesh's edges as edges.
    #[arg(long, value_name = "OTHER.off", conflicts_with = "refine")]
    pub share_edges: Option<PathBuf>,
    /// Share of the other mesh's vertices or edges to use, in [0, 1].
    #[arg(long, default_value_t = 0.5)]
    pub fraction: f64,
    /// Write the exact 1-to-4 midpoint refinement of this mesh instead (needs coordinates
    /// whose midpoints are representable, e.g. snapped to a power-of-two grid).
    #[arg(long, value_name = "OTHER.off")]
    pub refine: Option<PathBuf>,
    /// How the mesh files are read.
    #[command(flatten)]
    pub read: ReadArgs,
    /// Print one line of JSON: `output`, `vertices`, `faces`.
    #[arg(long)]
    pub json: bool,
}

/// Runs `shapespace gen`.
///
/// # Errors
/// [`CliError::input`] for unreadable or invalid other meshes, bad options, or a failed
/// write.
pub fn run(args: &GenArgs) -> Result<(), CliError> {
    if args.refine.is_none() {
        // Before reading any other mesh, so that the message names the count.
        gen::check_point_count(args.n).map_err(CliError::input)?;
    }
    let other = match (&args.share_vertices, &args.share_edges, &args.refine) {
        (Some(p), _, _) | (_, Some(p), _) | (_, _, Some(p)) => Some(args.read.load(p)?),
        _ => None,
    };
    let relation = match (&other, &args.share_vertices, &args.share_edges) {
        (Some(o), Some(_), _) => Relation::ShareVertices {
            other: o,
            fraction: args.fraction,
        },
        (Some(o), _, Some(_)) => Relation::ShareEdges {
            other: o,
            fraction: args.fraction,
        },
        _ => Relation::None,
    };
    let opts = GenOptions {
        snap: args.snap,
        relation,
    };
    let context = |e: gen::GenError| match (&args.refine, &args.share_vertices, &args.share_edges) {
        (Some(p), _, _) | (_, Some(p), _) | (_, _, Some(p)) => {
            CliError::input(format!("{}: {e}", p.display()))
        }
        _ => CliError::input(e),
    };
    let mesh = match (args.domain, &args.refine, &other) {
        (GenDomain::Plane, Some(_), Some(o)) => gen::refine_plane(o),
        (GenDomain::Sphere, Some(_), Some(o)) => gen::refine_sphere(o),
        (GenDomain::Plane, _, _) => gen::plane(args.n, args.seed, &opts),
        (GenDomain::Sphere, _, _) => gen::sphere(args.n, args.seed, &opts),
    }
    .map_err(context)?;
    save(&args.output, &mesh).map_err(CliError::input)?;
    if args.json {
        print_json(&serde_json::json!({
            "output": args.output,
            "vertices": mesh.topology.vertex_count(),
            "faces": mesh.topology.face_count(),
        }))?;
    }
    Ok(())
}
