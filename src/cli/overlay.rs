//! `shapespace overlay --domain sphere|plane A B [-o OVERLAY.off] [--common COMMON.off]
//! [--stats]`: the exact map overlay of two embeddings (see [`crate::overlay`]).

use std::io::Write;
use std::path::PathBuf;

use crate::cli::{CliError, ReadArgs, Staged};
use crate::mesh::io::{save_polygons, save_positions};
use crate::overlay::{overlay_plane, overlay_sphere};

/// The domain both inputs are embedded in.
#[derive(Clone, Copy, Debug, PartialEq, Eq, clap::ValueEnum)]
pub enum OverlayDomain {
    /// The plane: every z coordinate is 0.
    Plane,
    /// The sphere: vertex coordinates are directions (any non-zero length).
    Sphere,
}

/// Arguments of `shapespace overlay`.
#[derive(Debug, clap::Args)]
pub struct OverlayArgs {
    /// The domain of both embeddings.
    #[arg(long, value_enum)]
    pub domain: OverlayDomain,
    /// First embedding (A).
    pub a: PathBuf,
    /// Second embedding (B).
    pub b: PathBuf,
    /// Write the overlay subdivision (`.off`, `.obj` or `.ply`, by extension): every
    /// vertex, and every bounded face (covered by an input or not) as a polygon.
    #[arg(short = 'o', long = "output", value_name = "OVERLAY.off")]
    pub output: Option<PathBuf>,
    /// Write the triangulated common mesh (faces inside both inputs), with its positions in
    /// the domain (`.off`, `.obj`, `.ply`, `.gltf` or `.glb`, by extension).
    #[arg(long, value_name = "COMMON.off")]
    pub common: Option<PathBuf>,
    /// Print one JSON line: vertices, edges, faces (the unbounded face counts in the
    /// plane), crossings, exact_fallbacks, seconds (overlay only, no I/O).
    #[arg(long = "json", visible_alias = "stats")]
    pub stats: bool,
    /// How the inputs are read (vertices no face uses are dropped with a warning: the
    /// overlay numbers its own vertices).
    #[command(flatten)]
    pub read: ReadArgs,
}

/// Runs `shapespace overlay`.
///
/// # Errors
/// [`CliError::input`] for unreadable files, invalid meshes, or inputs that are not
/// embeddings in the domain; also when an output cannot be written.
pub fn run(args: &OverlayArgs) -> Result<(), CliError> {
    // The two files are independent: read them on both cores.
    let read = &args.read;
    let (a, b) = rayon::join(
        || read.load_dropping_unreferenced(&args.a),
        || read.load_dropping_unreferenced(&args.b),
    );
    let (a, b) = (a?.mesh, b?.mesh);
    let result = match args.domain {
        OverlayDomain::Plane => overlay_plane(&a, &b),
        OverlayDomain::Sphere => overlay_sphere(&a, &b),
    };
    let o = result.map_err(CliError::input)?;
    // Both outputs or neither.
    let mut staged = Staged::default();
    if let Some(path) = &args.output {
        let faces: Vec<Vec<u32>> = o
            .bounded_faces()
            .map(|f| o.topology.face_vertices(f).map(|v| v.0).collect())
            .collect();
        save_polygons(staged.path(path)?, o.positions.values(), &faces).map_err(CliError::input)?;
    }
    if let Some(path) = &args.common {
        let c = o.common_mesh().map_err(CliError::input)?;
        save_positions(staged.path(path)?, &c.topology, &c.domain_positions).map_err(CliError::input)?;
    }
    staged.commit()?;
    let s = o.stats;
    let line = if args.stats {
        serde_json::json!({
            "vertices": s.vertices,
            "edges": s.edges,
            "faces": s.faces,
            "crossings": s.crossings,
            "exact_fallbacks": s.exact_fallbacks,
            "seconds": s.seconds,
        })
        .to_string()
    } else {
        format!(
            "overlay: {} vertices, {} edges, {} faces, {} crossings ({:.3} s)",
            s.vertices, s.edges, s.faces, s.crossings, s.seconds
        )
    };
    let mut out = std::io::stdout().lock();
    writeln!(out, "{line}").map_err(|e| CliError::input(format!("cannot write to standard output: {e}")))
}
