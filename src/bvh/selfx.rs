//! Self-intersections of one surface: BVH broad phase, exact narrow phase
//! ([`super::intersect`]'s rule).

use rayon::prelude::*;

use super::error::BvhError;
use super::intersect::{faces_intersect, projection_axis};
use super::tree::{Bounds, TriangleBvh};
use crate::kernel::Point3;
use crate::mesh::{FaceId, Topology, VertexData};

/// The intersecting face pairs of a surface, by the rule of the
/// [`intersect`](super::intersect) module doc.
#[derive(Clone, Debug, Default, PartialEq, Eq)]
pub struct SelfIntersections {
    /// Each intersecting pair once, `(f, g)` with `f < g`, sorted.
    pub pairs: Vec<(FaceId, FaceId)>,
    /// The zero-area faces (collinear or coincident corners, decided exactly), sorted.
    /// They are left out of the pair test: a zero-area face is reported here instead.
    pub degenerate: Vec<FaceId>,
}

impl SelfIntersections {
    /// The distinct faces that occur in some pair, sorted.
    pub fn faces(&self) -> Vec<FaceId> {
        let mut faces: Vec<FaceId> = self.pairs.iter().flat_map(|&(f, g)| [f, g]).collect();
        faces.sort_unstable();
        faces.dedup();
        faces
    }

    /// True when no pair intersects and no face is degenerate.
    pub fn is_clean(&self) -> bool {
        self.pairs.is_empty() && self.degenerate.is_empty()
    }
}

impl TriangleBvh {
    /// All intersecting pairs of faces and all zero-area faces.
    ///
    /// # Complexity
    /// One box query per face (in parallel), then the exact test on each pair of
    /// triangles whose boxes overlap: O(n log n + k) on a well-shaped mesh with k
    /// overlapping pairs.
    pub fn self_intersections(&self) -> SelfIntersections {
        let good: Vec<bool> = self
            .triangles
            .par_iter()
            .map(|&t| projection_axis(t).is_some())
            .collect();
        let mut pairs: Vec<(FaceId, FaceId)> = (0..self.triangles.len())
            .into_par_iter()
            .filter(|&k| good[k])
            .flat_map_iter(|k| {
                let query = Bounds::of(&self.triangles[k]);
                let mut found = Vec::new();
                self.for_each_overlap(&query, |l| {
                    if good[l]
                        && self.faces[k] < self.faces[l]
                        && faces_intersect(
                            self.triangles[k],
                            self.corners[k],
                            self.triangles[l],
                            self.corners[l],
                        )
                    {
                        found.push((self.faces[k], self.faces[l]));
                    }
                });
                found
            })
            .collect();
        pairs.sort_unstable();
        let mut degenerate: Vec<FaceId> = (0..self.triangles.len())
            .filter(|&k| !good[k])
            .map(|k| self.faces[k])
            .collect();
        degenerate.sort_unstable();
        SelfIntersections { pairs, degenerate }
    }
}

/// [`TriangleBvh::self_intersections`] of one geometry, building the hierarchy first.
///
/// # Errors
/// As [`TriangleBvh::new`].
pub fn self_intersections(
    topology: &Topology,
    positions: &VertexData<Point3>,
) -> Result<SelfIntersections, BvhError> {
    Ok(TriangleBvh::new(topology, positions)?.self_intersections())
}

/// The number of intersecting face pairs of [`self_intersections`].
///
/// # Errors
/// As [`TriangleBvh::new`].
pub fn self_intersection_count(
    topology: &Topology,
    positions: &VertexData<Point3>,
) -> Result<usize, BvhError> {
    Ok(self_intersections(topology, positions)?.pairs.len())
}
