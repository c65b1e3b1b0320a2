//! `shapespace check-embedding --domain disk|sphere EMB.off`: is this an embedding?
//!
//! Exit 0 and "valid embedding" (or with `--json` one line of JSON) when it is, 1 with the first defect when it is not
//! (folded triangles, a self-intersecting boundary, a double cover, or a mesh of the wrong
//! topology for the domain), 2 when the file cannot be read or is not a valid mesh, or (disk)
//! has a vertex off the plane z = 0. The decision is exact ([`crate::embed`]).

use std::path::PathBuf;

use crate::cli::info::print_stdout;
use crate::cli::param::Domain;
use crate::cli::{print_json, CliError, ReadArgs};
use crate::embed::{check_disk, check_sphere};

/// Arguments of `shapespace check-embedding`.
#[derive(Debug, clap::Args)]
pub struct CheckEmbeddingArgs {
    /// Domain of the embedding.
    #[arg(long, value_enum)]
    pub domain: Domain,
    /// Embedding file: positions (u, v, 0) for the disk, directions for the sphere.
    /// Vertices no face uses are dropped with a warning (`param` writes them, so that its
    /// output keeps the input's numbering).
    pub embedding: PathBuf,
    /// How the file is read.
    #[command(flatten)]
    pub read: ReadArgs,
    /// Print one line of JSON instead: `embedding` (true or false), `domain`, `vertices`, `faces`, and `defect` when it is not one.
    #[arg(long)]
    pub json: bool,
}

/// Runs `shapespace check-embedding`.
///
/// # Errors
/// [`CliError::negative`] with the defect; [`CliError::input`] for bad input.
pub fn run(args: &CheckEmbeddingArgs) -> Result<(), CliError> {
    let loaded = args.read.load_dropping_unreferenced(&args.embedding)?;
    let mesh = loaded.mesh;
    // Name vertices as the file numbers them.
    let file_vertex = |v: usize| {
        loaded
            .remap
            .as_ref()
            .and_then(|r| r.input_index(v))
            .map_or(v, |k| k as usize)
    };
    let name = args.embedding.display();
    let verdict = match args.domain {
        Domain::Disk => {
            if let Some((v, p)) = mesh.positions.iter().find(|(_, p)| p[2] != 0.0) {
                return Err(CliError::input(format!(
                    "{name}: vertex {} has z = {:?}; a disk embedding has z = 0",
                    file_vertex(v.index()),
                    p[2]
                )));
            }
            let uv = mesh.positions.map(|p| [p[0], p[1]]);
            check_disk(&mesh.topology, &uv)
        }
        Domain::Sphere => check_sphere(&mesh.topology, &mesh.positions),
    };
    if args.json {
        let mut line = serde_json::json!({
            "embedding": verdict.is_ok(),
            "domain": match args.domain {
                Domain::Disk => "disk",
                Domain::Sphere => "sphere",
            },
            "vertices": mesh.topology.vertex_count(),
            "faces": mesh.topology.face_count(),
        });
        if let Err(defect) = &verdict {
            line["defect"] = defect.to_string().into();
        }
        print_json(&line)?;
    }
    match verdict {
        Ok(()) if args.json => Ok(()),
        Ok(()) => print_stdout("valid embedding\n"),
        Err(defect) => Err(CliError::negative(format!("{name}: not an embedding: {defect}"))),
    }
}
