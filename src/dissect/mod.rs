//! Isomorphic dissections (thesis §2.3) and planar morph paths on them (§4.2, §4.4).
//!
//! Two simple polygons with corresponding boundary vertices get one common
//! triangulation with a geometry in each ([`compatible_triangulation`]): both polygons
//! are triangulated by diagonals, drawn on one convex polygon in the unit circle, and
//! overlaid exactly with [`crate::overlay::overlay_plane`]; the provenance of every
//! vertex carries it back. Validity is decided by exact predicates only
//! ([`crate::kernel::plane::orient2d`]); floating point makes the Steiner positions.

mod compatible;
mod error;
mod improve;
mod paths;
mod polygon;
pub mod render;
pub mod shapes;
mod solver;
mod triangulate;

pub use compatible::{
    circle_polygon, compatible_triangulation, corresponding_boundaries, Correspondence, DissectStats,
    Dissection,
};
pub use error::DissectError;
pub use improve::{improve, ImproveOptions, ImproveStats};
pub use paths::{flipped, Path2d, PathKind};
pub use polygon::{parse_points, read_polygon, Polygon};
pub use triangulate::triangulate;
