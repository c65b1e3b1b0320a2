//! A shape set: one topology K with n named geometries V₀ … Vₙ₋₁ (thesis §1.2, §5).
//!
//! This is the type the morph, shape spaces and animations share. Every geometry is
//! checked against the topology once, at construction (one position per vertex, every
//! coordinate finite), so code that takes a [`ShapeSet`] does not check again.

use std::sync::Arc;

use rayon::prelude::*;

use super::data::VertexData;
use super::error::MeshError;
use super::geometry::{check_finite, Mesh};
use super::topology::Topology;
use crate::kernel::Point3;

/// Why geometries cannot form a [`ShapeSet`] with a topology.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum ShapeSetError {
    /// A shape set needs at least one geometry.
    #[error("a shape set needs at least one geometry")]
    Empty,
    /// Names and geometries differ in number.
    #[error("{names} names for {geometries} geometries")]
    NameCount {
        /// Number of names.
        names: usize,
        /// Number of geometries.
        geometries: usize,
    },
    /// Weights or output buffer of [`ShapeSet::blend_into`] that do not fit the set.
    #[error("{weights} weights and {points} points for {geometries} geometries of {vertices} vertices")]
    Blend {
        /// Weights given.
        weights: usize,
        /// Output points given.
        points: usize,
        /// Geometries in the set.
        geometries: usize,
        /// Vertices of the topology.
        vertices: usize,
    },
    /// A geometry does not fit the topology (vertex count, or a non-finite coordinate).
    #[error("geometry {index} ({name}): {source}")]
    Geometry {
        /// Position of the geometry in the set.
        index: usize,
        /// Its name.
        name: String,
        /// What is wrong with it.
        #[source]
        source: MeshError,
    },
}

/// One topology with n geometries, each validated against it.
///
/// The topology is shared (`Arc`), so a set and the meshes or spaces made from it do not
/// copy connectivity.
#[derive(Clone, Debug, PartialEq)]
pub struct ShapeSet {
    topology: Arc<Topology>,
    names: Vec<String>,
    geometries: Vec<VertexData<Point3>>,
}

impl ShapeSet {
    /// A set of `geometries` on `topology`, named `names` (one per geometry).
    ///
    /// # Errors
    /// [`ShapeSetError::Empty`], [`ShapeSetError::NameCount`], or
    /// [`ShapeSetError::Geometry`] naming the first geometry with the wrong vertex count or
    /// a non-finite coordinate.
    pub fn new(
        topology: impl Into<Arc<Topology>>,
        names: Vec<String>,
        geometries: Vec<VertexData<Point3>>,
    ) -> Result<ShapeSet, ShapeSetError> {
        let topology = topology.into();
        if geometries.is_empty() {
            return Err(ShapeSetError::Empty);
        }
        if names.len() != geometries.len() {
            return Err(ShapeSetError::NameCount {
                names: names.len(),
                geometries: geometries.len(),
            });
        }
        for (index, (name, g)) in names.iter().zip(&geometries).enumerate() {
            let fits = if g.len() != topology.vertex_count() {
                Err(MeshError::VertexCountMismatch {
                    positions: g.len(),
                    vertices: topology.vertex_count(),
                })
            } else {
                check_finite(g.values())
            };
            fits.map_err(|source| ShapeSetError::Geometry {
                index,
                name: name.clone(),
                source,
            })?;
        }
        Ok(ShapeSet {
            topology,
            names,
            geometries,
        })
    }

    /// A set of geometries named `"0"`, `"1"`, ….
    ///
    /// # Errors
    /// As [`ShapeSet::new`].
    pub fn unnamed(
        topology: impl Into<Arc<Topology>>,
        geometries: Vec<VertexData<Point3>>,
    ) -> Result<ShapeSet, ShapeSetError> {
        let names = (0..geometries.len()).map(|i| i.to_string()).collect();
        ShapeSet::new(topology, names, geometries)
    }

    /// The shared topology K.
    pub fn topology(&self) -> &Topology {
        &self.topology
    }

    /// The shared topology, to share further without copying.
    pub fn topology_arc(&self) -> &Arc<Topology> {
        &self.topology
    }

    /// `out = Σ wᵢ Vᵢ`, the shape with weights `w` (an affine combination when they sum to
    /// one), in parallel chunks of vertices: each chunk is written by the first geometry
    /// and accumulated by the others, so every geometry is read once and the output stays
    /// in cache (flat `f64` slices, which the compiler vectorises).
    ///
    /// # Errors
    /// [`ShapeSetError::Blend`] unless there is one weight per geometry and one output
    /// point per vertex.
    pub fn blend_into(&self, w: &[f64], out: &mut [Point3]) -> Result<(), ShapeSetError> {
        if w.len() != self.len() || out.len() != self.vertex_count() {
            return Err(ShapeSetError::Blend {
                weights: w.len(),
                points: out.len(),
                geometries: self.len(),
                vertices: self.vertex_count(),
            });
        }
        const CHUNK: usize = 3 * 2048;
        out.as_flattened_mut()
            .par_chunks_mut(CHUNK)
            .enumerate()
            .for_each(|(c, o)| {
                let start = c * CHUNK;
                let end = start + o.len();
                for (i, (g, &wi)) in self.geometries.iter().zip(w).enumerate() {
                    let src = &g.values().as_flattened()[start..end];
                    if i == 0 {
                        for (x, &s) in o.iter_mut().zip(src) {
                            *x = wi * s;
                        }
                    } else {
                        for (x, &s) in o.iter_mut().zip(src) {
                            *x += wi * s;
                        }
                    }
                }
            });
        Ok(())
    }

    /// Number of geometries (at least one).
    pub fn len(&self) -> usize {
        self.geometries.len()
    }

    /// Always false: a set has at least one geometry.
    pub fn is_empty(&self) -> bool {
        false
    }

    /// Number of vertices of K (and of every geometry).
    pub fn vertex_count(&self) -> usize {
        self.topology.vertex_count()
    }

    /// Geometry `i`, or `None` past the end.
    pub fn geometry(&self, i: usize) -> Option<&VertexData<Point3>> {
        self.geometries.get(i)
    }

    /// All geometries in order.
    pub fn geometries(&self) -> &[VertexData<Point3>] {
        &self.geometries
    }

    /// The name of geometry `i`, or `None` past the end.
    pub fn name(&self, i: usize) -> Option<&str> {
        self.names.get(i).map(String::as_str)
    }

    /// All names in order.
    pub fn names(&self) -> &[String] {
        &self.names
    }

    /// Geometry `i` as a mesh (the topology is copied), or `None` past the end.
    pub fn mesh(&self, i: usize) -> Option<Mesh> {
        self.geometries.get(i).map(|g| Mesh {
            topology: (*self.topology).clone(),
            positions: g.clone(),
        })
    }

    /// The names and geometries, giving the set up.
    pub fn into_parts(self) -> (Arc<Topology>, Vec<String>, Vec<VertexData<Point3>>) {
        (self.topology, self.names, self.geometries)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::mesh::VertexId;

    fn tetrahedron() -> Topology {
        Topology::from_triangles(4, &[[0, 2, 1], [0, 1, 3], [0, 3, 2], [1, 2, 3]]).expect("valid")
    }

    fn corners(scale: f64) -> VertexData<Point3> {
        VertexData::from_vec(vec![
            [0.0, 0.0, 0.0],
            [scale, 0.0, 0.0],
            [0.0, scale, 0.0],
            [0.0, 0.0, scale],
        ])
    }

    #[test]
    fn a_valid_set_keeps_its_geometries_and_names() {
        let set = ShapeSet::new(
            tetrahedron(),
            vec!["small".into(), "large".into()],
            vec![corners(1.0), corners(2.0)],
        )
        .expect("valid set");
        assert_eq!(set.len(), 2);
        assert_eq!(set.vertex_count(), 4);
        assert_eq!(set.name(1), Some("large"));
        assert_eq!(set.geometry(1).expect("present")[VertexId(3)], [0.0, 0.0, 2.0]);
        assert!(set.geometry(2).is_none());
        assert_eq!(set.mesh(0).expect("present").positions, corners(1.0));
    }

    #[test]
    fn a_wrong_vertex_count_names_the_geometry() {
        let mut short = corners(1.0).into_vec();
        short.pop();
        let err = ShapeSet::unnamed(tetrahedron(), vec![corners(1.0), VertexData::from_vec(short)])
            .expect_err("three positions for four vertices");
        assert_eq!(
            err,
            ShapeSetError::Geometry {
                index: 1,
                name: "1".into(),
                source: MeshError::VertexCountMismatch {
                    positions: 3,
                    vertices: 4
                },
            }
        );
    }

    #[test]
    fn a_non_finite_coordinate_is_refused() {
        let mut g = corners(1.0);
        g[VertexId(2)][1] = f64::NAN;
        let err = ShapeSet::unnamed(tetrahedron(), vec![g]).expect_err("NaN");
        assert!(matches!(
            err,
            ShapeSetError::Geometry {
                index: 0,
                source: MeshError::NonFiniteCoordinate { axis: 1, .. },
                ..
            }
        ));
    }

    #[test]
    fn empty_and_miscounted_sets_are_refused() {
        assert_eq!(
            ShapeSet::unnamed(tetrahedron(), vec![]),
            Err(ShapeSetError::Empty)
        );
        assert_eq!(
            ShapeSet::new(tetrahedron(), vec![], vec![corners(1.0)]),
            Err(ShapeSetError::NameCount {
                names: 0,
                geometries: 1
            })
        );
    }
}
