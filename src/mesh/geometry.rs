//! A mesh: one topology K with one geometry V (positions in space).

use super::data::VertexData;
use super::error::MeshError;
use super::handles::VertexId;
use super::topology::Topology;
use crate::kernel::Point3;

/// A topology with vertex positions. Positions are finite (checked at construction).
#[derive(Clone, Debug, PartialEq)]
pub struct Mesh {
    /// Connectivity.
    pub topology: Topology,
    /// One position per vertex of `topology`.
    pub positions: VertexData<Point3>,
}

impl Mesh {
    /// Pairs a topology with positions.
    ///
    /// # Errors
    /// [`MeshError::VertexCountMismatch`] or [`MeshError::NonFiniteCoordinate`].
    pub fn new(topology: Topology, positions: VertexData<Point3>) -> Result<Mesh, MeshError> {
        if positions.len() != topology.vertex_count() {
            return Err(MeshError::VertexCountMismatch {
                positions: positions.len(),
                vertices: topology.vertex_count(),
            });
        }
        check_finite(positions.values())?;
        Ok(Mesh { topology, positions })
    }

    /// Builds and validates a triangle mesh from positions and counterclockwise triangles.
    ///
    /// # Errors
    /// Any [`MeshError`]: non-finite coordinates first, then the topology checks.
    pub fn from_triangles(positions: Vec<Point3>, triangles: &[[u32; 3]]) -> Result<Mesh, MeshError> {
        check_finite(&positions)?;
        let topology = Topology::from_triangles(positions.len(), triangles)?;
        Ok(Mesh {
            topology,
            positions: VertexData::from_vec(positions),
        })
    }

    /// Position of vertex `v`.
    #[inline]
    pub fn position(&self, v: VertexId) -> Point3 {
        self.positions[v]
    }
}

/// Checks that every coordinate is finite.
///
/// # Errors
/// [`MeshError::NonFiniteCoordinate`] for the first NaN or infinity.
pub fn check_finite(positions: &[Point3]) -> Result<(), MeshError> {
    for (i, p) in positions.iter().enumerate() {
        for (axis, &value) in p.iter().enumerate() {
            if !value.is_finite() {
                return Err(MeshError::NonFiniteCoordinate {
                    vertex: VertexId(i as u32),
                    axis,
                    value,
                });
            }
        }
    }
    Ok(())
}
