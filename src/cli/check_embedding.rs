//! `shapespace check-embedding --domain disk|sphere EMB.off`: is this an embedding?
//!
//! Exit 0 and "valid embedding" when it is, 1 with the first defect when it is not
//! (folded triangles, a self-intersecting boundary, a double cover, or a mesh of the wrong
//! topology for the domain), 2 when the file cannot be read or is not a valid mesh, or (disk)
//! has a vertex off the plane z = 0. The decision is exact ([`crate::embed`]).

use std::path::PathBuf;

use crate::cli::param::Domain;
use crate::cli::CliError;
use crate::embed::{check_disk, check_sphere};
use crate::mesh::io::load;

/// Arguments of `shapespace check-embedding`.
#[derive(Debug, clap::Args)]
pub struct CheckEmbeddingArgs {
    /// Domain of the embedding.
    #[arg(long, value_enum)]
    pub domain: Domain,
    /// Embedding file: positions (u, v, 0) for the disk, directions for the sphere.
    pub embedding: PathBuf,
}

/// Runs `shapespace check-embedding`.
///
/// # Errors
/// [`CliError::negative`] with the defect; [`CliError::input`] for bad input.
pub fn run(args: &CheckEmbeddingArgs) -> Result<(), CliError> {
    let mesh = load(&args.embedding).map_err(CliError::input)?;
    let name = args.embedding.display();
    let verdict = match args.domain {
        Domain::Disk => {
            if let Some((v, p)) = mesh.positions.iter().find(|(_, p)| p[2] != 0.0) {
                return Err(CliError::input(format!(
                    "{name}: vertex {v} has z = {:?}; a disk embedding has z = 0",
                    p[2]
                )));
            }
            let uv = mesh.positions.map(|p| [p[0], p[1]]);
            check_disk(&mesh.topology, &uv)
        }
        Domain::Sphere => check_sphere(&mesh.topology, &mesh.positions),
    };
    match verdict {
        Ok(()) => {
            println!("valid embedding");
            Ok(())
        }
        Err(defect) => Err(CliError::negative(format!("{name}: not an embedding: {defect}"))),
    }
}
