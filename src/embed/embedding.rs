//! Embeddings as types: a topology with coordinates that the exact check accepted.
//!
//! The only public constructors run the check, so a function that takes a
//! [`SphereEmbedding`] or a [`DiskEmbedding`] knows it has one and need not check again;
//! steps inside the crate that provably keep an embedding (a move every triangle of whose
//! star stays positive and whose result was checked, say) hand theirs on with
//! `trusted`, which re-checks only in debug builds.

use super::check::{check_disk, check_sphere};
use super::defect::EmbeddingDefect;
use crate::kernel::{Point2, Point3};
use crate::mesh::{Mesh, Topology, VertexData};

/// A closed genus-0 triangle mesh whose vertex directions embed it on the sphere, as
/// [`check_sphere`] decided exactly. The directions need not be unit length.
#[derive(Clone, Debug, PartialEq)]
pub struct SphereEmbedding {
    /// The topology, with the directions as its positions.
    mesh: Mesh,
}

impl SphereEmbedding {
    /// Checks `directions` on `topology` exactly and keeps both.
    ///
    /// # Errors
    /// The [`EmbeddingDefect`] [`check_sphere`] finds.
    pub fn new(topology: Topology, directions: VertexData<Point3>) -> Result<Self, EmbeddingDefect> {
        check_sphere(&topology, &directions)?;
        Ok(SphereEmbedding {
            mesh: Mesh {
                topology,
                positions: directions,
            },
        })
    }

    /// As [`SphereEmbedding::new`], with a mesh whose positions are the directions.
    ///
    /// # Errors
    /// The [`EmbeddingDefect`] [`check_sphere`] finds.
    pub fn from_mesh(mesh: Mesh) -> Result<Self, EmbeddingDefect> {
        SphereEmbedding::new(mesh.topology, mesh.positions)
    }

    /// For a construction that keeps an embedding by proof or by a check it has just
    /// made; checked again in debug builds only.
    pub(crate) fn trusted(topology: Topology, directions: VertexData<Point3>) -> Self {
        debug_assert_eq!(check_sphere(&topology, &directions), Ok(()));
        SphereEmbedding {
            mesh: Mesh {
                topology,
                positions: directions,
            },
        }
    }

    /// The mesh's connectivity.
    pub fn topology(&self) -> &Topology {
        &self.mesh.topology
    }

    /// One direction per vertex.
    pub fn directions(&self) -> &VertexData<Point3> {
        &self.mesh.positions
    }

    /// The topology with the directions as positions, as the overlay and the writers take it.
    pub fn as_mesh(&self) -> &Mesh {
        &self.mesh
    }

    /// The topology with the directions as positions.
    pub fn into_mesh(self) -> Mesh {
        self.mesh
    }
}

/// A triangulated disk whose vertex coordinates embed it in the plane, as [`check_disk`]
/// decided exactly.
#[derive(Clone, Debug, PartialEq)]
pub struct DiskEmbedding {
    /// The topology, with the coordinates as positions (z = 0).
    mesh: Mesh,
    uv: VertexData<Point2>,
}

impl DiskEmbedding {
    /// Checks `uv` on `topology` exactly and keeps both.
    ///
    /// # Errors
    /// The [`EmbeddingDefect`] [`check_disk`] finds.
    pub fn new(topology: Topology, uv: VertexData<Point2>) -> Result<Self, EmbeddingDefect> {
        check_disk(&topology, &uv)?;
        let positions = uv.map(|p| [p[0], p[1], 0.0]);
        Ok(DiskEmbedding {
            mesh: Mesh { topology, positions },
            uv,
        })
    }

    /// The mesh's connectivity.
    pub fn topology(&self) -> &Topology {
        &self.mesh.topology
    }

    /// One point of the plane per vertex.
    pub fn uv(&self) -> &VertexData<Point2> {
        &self.uv
    }

    /// The topology with the coordinates as positions (z = 0), as the overlay and the
    /// writers take it.
    pub fn as_mesh(&self) -> &Mesh {
        &self.mesh
    }
}
