//! The tree: `obvhs` builds it, we keep exact `f64` boxes beside it.
//!
//! `obvhs` works in `f32`. Its boxes decide only the *shape* of the tree (which triangles
//! share a subtree); every query here walks our own `f64` boxes, the exact bounding boxes
//! of the `f64` triangles under each node, so no answer depends on `f32` rounding. The
//! `f32` input is the mesh moved to its box centre and scaled by a power of two to unit
//! size, which fits `f32` for every finite mesh.

use std::time::Duration;

use obvhs::aabb::Aabb;
use obvhs::bvh2::builder::build_bvh2;
use obvhs::BvhBuildParams;

use super::error::BvhError;
use super::scaled::pow2_below;
use crate::kernel::Point3;
use crate::mesh::geometry::check_finite;
use crate::mesh::{FaceId, MeshError, Topology, VertexData};

/// An axis-aligned box with exact `f64` corners.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct Bounds {
    pub(crate) lo: Point3,
    pub(crate) hi: Point3,
}

impl Bounds {
    pub(crate) const EMPTY: Bounds = Bounds {
        lo: [f64::INFINITY; 3],
        hi: [f64::NEG_INFINITY; 3],
    };

    pub(crate) fn of(points: &[Point3]) -> Bounds {
        points.iter().fold(Bounds::EMPTY, |b, &p| b.with(p))
    }

    pub(crate) fn with(self, p: Point3) -> Bounds {
        Bounds {
            lo: [0, 1, 2].map(|i| self.lo[i].min(p[i])),
            hi: [0, 1, 2].map(|i| self.hi[i].max(p[i])),
        }
    }

    pub(crate) fn union(self, o: Bounds) -> Bounds {
        Bounds {
            lo: [0, 1, 2].map(|i| self.lo[i].min(o.lo[i])),
            hi: [0, 1, 2].map(|i| self.hi[i].max(o.hi[i])),
        }
    }

    /// Closed boxes overlap (touching counts): exact comparisons.
    #[inline]
    pub(crate) fn overlaps(&self, o: &Bounds) -> bool {
        (0..3).all(|i| self.lo[i] <= o.hi[i] && o.lo[i] <= self.hi[i])
    }

    /// Per-axis distance from `p` to the box (0 inside).
    #[inline]
    pub(crate) fn gap(&self, p: Point3) -> Point3 {
        [0, 1, 2].map(|i| (self.lo[i] - p[i]).max(p[i] - self.hi[i]).max(0.0))
    }
}

/// A node: `count == 0` is inner with children `first`, `first + 1`; else a leaf holding
/// triangles `first .. first + count` of the leaf-ordered arrays.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Node {
    pub(crate) bounds: Bounds,
    pub(crate) first: u32,
    pub(crate) count: u32,
}

/// A bounding volume hierarchy over the triangles of one geometry of a topology.
///
/// Built once (PLOC with reinsertion, by `obvhs`), queried many times:
/// [`closest_point`](TriangleBvh::closest_point),
/// [`self_intersections`](TriangleBvh::self_intersections), and [`super::hausdorff`]
/// between two of them. It copies the triangles it needs, so it borrows nothing.
#[derive(Clone, Debug)]
pub struct TriangleBvh {
    pub(crate) nodes: Vec<Node>,
    /// Triangles in leaf order.
    pub(crate) triangles: Vec<[Point3; 3]>,
    /// Their corner vertex indices (to tell which faces share a vertex).
    pub(crate) corners: Vec<[u32; 3]>,
    /// Their face handles.
    pub(crate) faces: Vec<FaceId>,
    /// All vertex positions, the samples of [`super::hausdorff`].
    pub(crate) vertices: Vec<Point3>,
    pub(crate) bounds: Bounds,
}

impl TriangleBvh {
    /// Builds the hierarchy over the faces of `topology` placed at `positions`.
    ///
    /// # Errors
    /// [`BvhError::Mesh`] for a vertex-count mismatch, a non-finite coordinate or no faces;
    /// [`BvhError::NotTriangle`] for a polygon; [`BvhError::CoordinateRange`] when an
    /// axis spans more than `f64::MAX`.
    ///
    /// # Complexity
    /// O(n log n) for n faces.
    pub fn new(topology: &Topology, positions: &VertexData<Point3>) -> Result<TriangleBvh, BvhError> {
        if positions.len() != topology.vertex_count() {
            return Err(MeshError::VertexCountMismatch {
                positions: positions.len(),
                vertices: topology.vertex_count(),
            }
            .into());
        }
        check_finite(positions.values())?;
        if topology.face_count() == 0 {
            return Err(MeshError::Empty.into());
        }
        let mut corners = Vec::with_capacity(topology.face_count());
        for f in topology.faces() {
            let corner_count = topology.face_halfedges(f).count();
            if corner_count != 3 {
                return Err(BvhError::NotTriangle {
                    face: f,
                    corners: corner_count,
                });
            }
            corners.push(topology.triangle(f).map(|v| v.0));
        }
        let vertices = positions.values().to_vec();
        let triangles: Vec<[Point3; 3]> = corners.iter().map(|c| c.map(|v| vertices[v as usize])).collect();
        let faces: Vec<FaceId> = topology.faces().collect();
        let bounds = triangles
            .iter()
            .fold(Bounds::EMPTY, |b, t| b.union(Bounds::of(t)));
        for axis in 0..3 {
            if !(bounds.hi[axis] - bounds.lo[axis]).is_finite() {
                return Err(BvhError::CoordinateRange { axis });
            }
        }
        Ok(TriangleBvh::build(triangles, corners, faces, vertices, bounds))
    }

    fn build(
        triangles: Vec<[Point3; 3]>,
        corners: Vec<[u32; 3]>,
        faces: Vec<FaceId>,
        vertices: Vec<Point3>,
        bounds: Bounds,
    ) -> TriangleBvh {
        // Unit-size f32 copy of each triangle's box for the builder.
        let centre = [0, 1, 2].map(|i| bounds.lo[i] * 0.5 + bounds.hi[i] * 0.5);
        let half = (0..3).fold(0.0f64, |m, i| m.max(bounds.hi[i] * 0.5 - bounds.lo[i] * 0.5));
        let s = 1.0 / pow2_below(half);
        let to_f32 = |p: Point3| {
            glam::Vec3A::new(
                ((p[0] - centre[0]) * s) as f32,
                ((p[1] - centre[1]) * s) as f32,
                ((p[2] - centre[2]) * s) as f32,
            )
        };
        let boxes: Vec<Aabb> = triangles
            .iter()
            .map(|t| Aabb::from_points(&t.map(to_f32)))
            .collect();
        let tree = build_bvh2(&boxes, BvhBuildParams::medium_build(), &mut Duration::default());

        // Reorder the triangles to leaf order and refit exact f64 boxes, children first.
        let order = &tree.primitive_indices;
        let pick = |k: usize| order[k] as usize;
        let triangles_l: Vec<[Point3; 3]> = (0..order.len()).map(|k| triangles[pick(k)]).collect();
        let corners_l: Vec<[u32; 3]> = (0..order.len()).map(|k| corners[pick(k)]).collect();
        let faces_l: Vec<FaceId> = (0..order.len()).map(|k| faces[pick(k)]).collect();
        let mut nodes: Vec<Node> = tree
            .nodes
            .iter()
            .map(|n| Node {
                bounds: Bounds::EMPTY,
                first: n.first_index,
                count: n.prim_count,
            })
            .collect();
        let mut preorder = Vec::with_capacity(nodes.len());
        let mut stack = vec![0usize];
        while let Some(i) = stack.pop() {
            preorder.push(i);
            if nodes[i].count == 0 {
                stack.push(nodes[i].first as usize);
                stack.push(nodes[i].first as usize + 1);
            }
        }
        for &i in preorder.iter().rev() {
            let n = nodes[i];
            nodes[i].bounds = if n.count == 0 {
                let (a, b) = (n.first as usize, n.first as usize + 1);
                nodes[a].bounds.union(nodes[b].bounds)
            } else {
                let range = n.first as usize..(n.first + n.count) as usize;
                triangles_l[range]
                    .iter()
                    .fold(Bounds::EMPTY, |b, t| b.union(Bounds::of(t)))
            };
        }
        TriangleBvh {
            nodes,
            triangles: triangles_l,
            corners: corners_l,
            faces: faces_l,
            vertices,
            bounds,
        }
    }

    /// Number of triangles.
    pub fn len(&self) -> usize {
        self.triangles.len()
    }

    /// Always false: a BVH is built over at least one face.
    pub fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }

    /// The vertex positions the hierarchy was built from (the samples of
    /// [`super::hausdorff`]).
    pub fn vertices(&self) -> &[Point3] {
        &self.vertices
    }

    /// The exact bounding box of the triangles, as `(min, max)` corners.
    pub fn bounding_box(&self) -> (Point3, Point3) {
        (self.bounds.lo, self.bounds.hi)
    }

    /// Calls `visit(k)` for every leaf-ordered triangle `k` whose box overlaps `query`
    /// (closed boxes, exact comparisons).
    pub(crate) fn for_each_overlap(&self, query: &Bounds, mut visit: impl FnMut(usize)) {
        let mut stack = vec![0usize];
        while let Some(i) = stack.pop() {
            let n = &self.nodes[i];
            if !n.bounds.overlaps(query) {
                continue;
            }
            if n.count == 0 {
                stack.push(n.first as usize);
                stack.push(n.first as usize + 1);
            } else {
                for k in n.first as usize..(n.first + n.count) as usize {
                    if Bounds::of(&self.triangles[k]).overlaps(query) {
                        visit(k);
                    }
                }
            }
        }
    }
}
