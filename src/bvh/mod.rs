//! Closest points and intersections over the triangles of a surface, for the morph's
//! checks: how far apart two shapes are (Hausdorff distance) and whether a shape passes
//! through itself (self-intersections).
//!
//! A [`TriangleBvh`] is built by `obvhs` (PLOC in `f32`) but queried on exact `f64`
//! boxes of its own, so no answer depends on `f32` rounding. Distances are float
//! constructions, computed with power-of-two scaling so that they neither overflow nor
//! underflow for any finite mesh. Self-intersection is a combinatorial question and is
//! decided exactly, by orientation signs of the kernel only (`intersect` states the
//! rule for faces that share a vertex or an edge).
//!
//! # Example
//! ```
//! use shapespace::bvh::{hausdorff, TriangleBvh};
//! use shapespace::mesh::{Topology, VertexData};
//! // A tetrahedron, and the same one moved by 0.5 along x.
//! let faces = [[0, 2, 1], [0, 1, 3], [1, 2, 3], [2, 0, 3]];
//! let topology = Topology::from_triangles(4, &faces).unwrap();
//! let p = vec![[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]];
//! let a = TriangleBvh::new(&topology, &VertexData::from_vec(p.clone())).unwrap();
//! let near = a.closest_point([0.2, 0.2, -3.0]).unwrap();
//! assert_eq!(near.distance, 3.0);
//! assert!((near.point[0] - 0.2).abs() < 1e-15 && near.point[2] == 0.0);
//! assert!(a.self_intersections().is_clean());
//! let moved: Vec<_> = p.iter().map(|q| [q[0] + 0.5, q[1], q[2]]).collect();
//! let b = TriangleBvh::new(&topology, &VertexData::from_vec(moved)).unwrap();
//! assert!(hausdorff(&a, &b).unwrap().max > 0.0);
//! ```

mod closest;
mod error;
mod hausdorff;
pub mod intersect;
mod scaled;
mod selfx;
mod tree;

pub use closest::ClosestPoint;
pub use error::BvhError;
pub use hausdorff::{hausdorff, one_sided, Hausdorff};
pub use intersect::{faces_intersect, segment_meets_triangle_closed, triangles_intersect};
pub use selfx::{self_intersection_count, self_intersections, SelfIntersections};
pub use tree::TriangleBvh;
