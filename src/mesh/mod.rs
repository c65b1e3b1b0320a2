//! Triangle and polygon meshes as the pair (K, V) of thesis §1.2: a [`Topology`] (pure
//! connectivity, validated at construction) and geometries stored per element in
//! [`VertexData`] and friends. A shape space is one topology with many geometries.

pub mod cover;
pub(crate) mod data;
pub(crate) mod error;
pub(crate) mod geometry;
pub(crate) mod handles;
pub(crate) mod info;
mod input;
pub mod io;
pub mod operators;
pub(crate) mod query;
pub(crate) mod reorder;
pub(crate) mod sequence;
pub(crate) mod shapes;
pub(crate) mod surgery;
pub(crate) mod topology;
mod validate;

pub use data::{EdgeData, FaceData, HalfedgeData, VertexData};
pub use error::{Element, MeshError};
pub use geometry::{Facing, Mesh};
pub use handles::{EdgeId, FaceId, HalfedgeId, VertexId};
pub use info::MeshInfo;
pub use input::Input;
pub use query::{BoundaryLoop, Components, TopologySummary};
pub use reorder::{is_scattered, z_order, Renumbering};
pub use sequence::{read_same_connectivity, read_same_connectivity_with, SequenceError};
pub use shapes::{ShapeSet, ShapeSetError};
pub use surgery::{FaceRemap, Submesh, VertexRemap};
pub use topology::Topology;
pub use validate::TopologyDefect;
