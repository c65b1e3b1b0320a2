//! Glyphs: data mapped to shape-space coordinates (thesis ch. 6, "visualization by
//! examples").
//!
//! A [`Table`] (rows = items, numeric columns = attributes) is mapped to weights `w` of a
//! shape space, so that each row becomes the shape `V(w) = Σ wᵢVᵢ` of the bases. The
//! user pins a few rows to weights ([`Examples`]: "this car should look like base 2"),
//! and a [`Map`] fitted to them fills in every other row: affine (least squares, the
//! stiffest choice, approximating the examples) or radial basis (thin-plate spline or
//! Gaussian with an affine part, meeting the examples exactly). [`sheet`] draws the
//! glyphs in a labelled grid from one camera, so sizes compare; [`write_scene`] writes
//! them as a glTF scene, one node per row.
//!
//! The library works on a [`ShapeSet`](crate::mesh::ShapeSet) (the bases on one topology);
//! synthesis is a plain weighted sum ([`synthesize`]).
//!
//! # Example
//! ```
//! use shapespace::glyph::{Examples, Kernel, Map, Table};
//! let csv = "name,x,y\na,0,0\nb,1,0\nc,0,1\nd,1,1\n";
//! let table = Table::from_reader(csv.as_bytes()).unwrap();
//! // Three examples pin a, b, c to the three bases of a space.
//! let ex = "label,w0,w1,w2\na,1,0,0\nb,0,1,0\nc,0,0,1\n";
//! let examples = Examples::from_reader(ex.as_bytes(), &table, 3).unwrap();
//! let map = Map::affine(&table, &examples).unwrap();
//! // d = b + c − a in the data, so its weights are w(b) + w(c) − w(a).
//! let w = map.weights(3);
//! assert!((w[0] + 1.0).abs() < 1e-12 && (w[1] - 1.0).abs() < 1e-12 && (w[2] - 1.0).abs() < 1e-12);
//! let rbf = Map::rbf(&table, &examples, Kernel::ThinPlate).unwrap();
//! assert!((rbf.weights(1)[1] - 1.0).abs() < 1e-12);
//! ```

mod error;
mod examples;
mod map;
mod sheet;
mod table;

pub use error::GlyphError;
pub use examples::Examples;
pub use map::{mean_example_distance, Kernel, Map, HULL_TOLERANCE};
#[cfg(feature = "png")]
pub use sheet::write_sheet;
pub use sheet::{sheet, synthesize, synthesize_into, write_scene, SheetOptions};
pub use table::{Normalization, Scaling, Table};
