//! Hausdorff distance between two surfaces, sampled at their vertices.

use rayon::prelude::*;

use super::error::BvhError;
use super::scaled::norm;
use super::tree::TriangleBvh;
use crate::kernel::vec::sub;
use crate::kernel::Point3;

/// The two one-sided distances between surfaces A and B and their maximum.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct Hausdorff {
    /// max over the vertices of A of the distance to the surface B.
    pub a_to_b: f64,
    /// max over the vertices of B of the distance to the surface A.
    pub b_to_a: f64,
    /// `max(a_to_b, b_to_a)`.
    pub max: f64,
    /// `max` divided by the diagonal of the bounding box of both surfaces (0 when both
    /// are one point), so meshes of any scale compare.
    pub relative: f64,
}

/// The largest distance from a sample to the surface of `target` (0 for no samples).
///
/// # Errors
/// As [`TriangleBvh::closest_point`].
///
/// # Complexity
/// O(m log n) for m samples, in parallel.
pub fn one_sided(samples: &[Point3], target: &TriangleBvh) -> Result<f64, BvhError> {
    samples
        .par_iter()
        .map(|&p| target.closest_point(p).map(|c| c.distance))
        .try_reduce(|| 0.0, |a, b| Ok(a.max(b)))
}

/// The Hausdorff distance between the surfaces of `a` and `b`, measured from vertices:
/// each one-sided distance is the largest distance from a *vertex* of one mesh to the
/// other *surface* (closest point on any triangle, not nearest vertex). A vertex sample
/// gives a lower bound of the true one-sided distance, which may be attained inside a
/// face; the two agree when the far points are vertices (e.g. a mesh against a copy of
/// itself moved by a translation, or one mesh a refinement of the other).
///
/// # Errors
/// As [`TriangleBvh::closest_point`] for any vertex.
///
/// # Complexity
/// O((n_a + n_b) log n), in parallel.
pub fn hausdorff(a: &TriangleBvh, b: &TriangleBvh) -> Result<Hausdorff, BvhError> {
    let a_to_b = one_sided(a.vertices(), b)?;
    let b_to_a = one_sided(b.vertices(), a)?;
    let max = a_to_b.max(b_to_a);
    let union = a.bounds.union(b.bounds);
    let diagonal = norm(sub(union.hi, union.lo));
    let relative = if max == 0.0 { 0.0 } else { max / diagonal };
    Ok(Hausdorff {
        a_to_b,
        b_to_a,
        max,
        relative,
    })
}
