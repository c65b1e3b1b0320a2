//! Disk and sphere parameterizations (thesis §2.1, §2.2), their exact embedding check and
//! their distortion.
//!
//! Every morph starts by embedding each mesh on a common domain: the unit disk for meshes
//! with one boundary loop ([`disk`]), the unit sphere for closed genus-0 meshes ([`sphere`]).
//! The embeddings are floating-point constructions; whether one *is* an embedding is decided
//! exactly by [`check`](crate::embed) (kernel predicates only), because the overlay downstream relies on it.
//! [`distortion`] measures how far an embedding is from the mesh's own metric.

pub mod disk;
pub mod distortion;
pub(crate) mod error;
mod pipelined;
pub mod solve;
pub mod sphere;

pub use disk::{parameterize_disk, tutte_disk, DiskOptions, DiskParam, FlipPolicy, Spacing, Weights};
pub use error::ParamError;
pub use pipelined::{parameterize_disk_triangles, DiskFromTriangles, PipelineError};

/// Which domain a mesh can be embedded on; counted by `mesh::query`, refused here with a
/// [`ParamError`].
pub use crate::mesh::TopologySummary;

impl TopologySummary {
    /// `Ok` for a disk, else [`ParamError::WrongTopology`] naming χ and the boundary count.
    ///
    /// # Errors
    /// [`ParamError::WrongTopology`].
    pub fn require_disk(&self) -> Result<(), ParamError> {
        if self.is_disk() {
            Ok(())
        } else {
            Err(self.wrong("a disk (one component, one boundary loop, Euler characteristic 1)"))
        }
    }

    /// `Ok` for a sphere, else [`ParamError::WrongTopology`] naming χ and the boundary count.
    ///
    /// # Errors
    /// [`ParamError::WrongTopology`].
    pub fn require_sphere(&self) -> Result<(), ParamError> {
        if self.is_sphere() {
            Ok(())
        } else {
            Err(self.wrong("a closed genus-0 surface (one component, no boundary, Euler characteristic 2)"))
        }
    }

    fn wrong(&self, expected: &'static str) -> ParamError {
        ParamError::WrongTopology {
            euler: self.euler,
            boundary_loops: self.boundary_loops,
            components: self.components,
            expected,
        }
    }
}
