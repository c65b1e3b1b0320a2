//! Closest point on the surface: depth-first descent, nearer child first, pruned by the
//! distance to each node's exact box.

use super::error::BvhError;
use super::scaled::{closest_on_triangle, norm};
use super::tree::TriangleBvh;
use crate::kernel::vec::sub;
use crate::kernel::Point3;
use crate::mesh::FaceId;

/// The answer of [`TriangleBvh::closest_point`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ClosestPoint {
    /// Euclidean distance from the query to `point`.
    pub distance: f64,
    /// A face on which the nearest point lies.
    pub face: FaceId,
    /// The nearest point of the surface.
    pub point: Point3,
}

impl TriangleBvh {
    /// The point of the surface (the union of the closed triangles) nearest to `p`.
    ///
    /// The distance is a float construction: it is the minimum over all triangles up to
    /// rounding (a few ulps), and `face` is one attaining it; on a tie (a point nearest
    /// to an edge or a vertex) any of the faces there may be named.
    ///
    /// # Errors
    /// [`BvhError::QueryNotFinite`]; [`BvhError::QueryOutOfRange`] when `p` minus a
    /// corner of the mesh's box overflows.
    ///
    /// # Complexity
    /// O(log n) for a query near a well-shaped surface; O(n) in the worst case.
    pub fn closest_point(&self, p: Point3) -> Result<ClosestPoint, BvhError> {
        if p.iter().any(|x| !x.is_finite()) {
            return Err(BvhError::QueryNotFinite { point: p });
        }
        // Every vertex lies in the box, so finite differences to its corners bound all
        // differences `p − vertex` the triangle code forms.
        if !(sub(p, self.bounds.lo).iter().all(|x| x.is_finite())
            && sub(p, self.bounds.hi).iter().all(|x| x.is_finite()))
        {
            return Err(BvhError::QueryOutOfRange { point: p });
        }
        let mut best = ClosestPoint {
            distance: f64::INFINITY,
            face: self.faces[0],
            point: self.triangles[0][0],
        };
        let mut stack: Vec<(usize, f64)> = vec![(0, norm(self.nodes[0].bounds.gap(p)))];
        while let Some((i, bound)) = stack.pop() {
            if bound > best.distance {
                continue;
            }
            let n = &self.nodes[i];
            if n.count == 0 {
                let (a, b) = (n.first as usize, n.first as usize + 1);
                let da = norm(self.nodes[a].bounds.gap(p));
                let db = norm(self.nodes[b].bounds.gap(p));
                // Nearer child on top of the stack.
                if da <= db {
                    stack.push((b, db));
                    stack.push((a, da));
                } else {
                    stack.push((a, da));
                    stack.push((b, db));
                }
            } else {
                for k in n.first as usize..(n.first + n.count) as usize {
                    let q = closest_on_triangle(p, self.triangles[k]);
                    let d = norm(sub(p, q));
                    if d < best.distance {
                        best = ClosestPoint {
                            distance: d,
                            face: self.faces[k],
                            point: q,
                        };
                    }
                }
            }
        }
        Ok(best)
    }
}
