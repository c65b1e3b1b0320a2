//! The exact geometry kernel: every combinatorial decision of shapespace is made here.
//!
//! Rules (see `ARCHITECTURE.md`): predicates take **input** coordinates (`f64`, never a
//! constructed point) and return a [`Sign`], never a float. Each predicate first
//! evaluates in floating point with a forward error bound (the filter); only when the
//! filter cannot decide does an exact evaluation run, and [`stats`] counts it.
//! Constructions (intersection points, barycentric coordinates) are floating point and
//! live apart from the predicates, named as constructions.

pub mod plane;
pub mod sign;
pub mod space;
pub mod sphere;
pub mod stats;
pub mod vec;

pub use sign::Sign;

/// A point of the plane.
pub type Point2 = [f64; 2];
/// A point of space, or a direction (a point of the sphere; need not be unit length).
pub type Point3 = [f64; 3];

/// Machine epsilon as Shewchuk defines it: half an ulp of 1, 2⁻⁵³.
pub(crate) const EPSILON: f64 = f64::EPSILON * 0.5;
