//! Embeddings, decided exactly (thesis §2.1, §2.2): is a planar or spherical straight-line
//! drawing of a triangle mesh an embedding? Below `param`, `align`, `overlay` and `gen`,
//! which all ask.
//!
//! Both checks rest on one degree argument. A piecewise-linear map that is orientation
//! preserving on every triangle covers every generic point (one on no edge image) by as
//! many triangles as its degree; so it is a homeomorphism onto its image exactly when that
//! count is 1 everywhere, and it suffices to know it at one generic point:
//!
//! - **disk**: every triangle positively oriented (`orient2d`) and the boundary polygon
//!   simple. The count at a generic point is then the winding number of the boundary
//!   curve, 1 inside and 0 outside — no point is covered twice;
//! - **sphere**: every spherical triangle positively oriented (`det(a, b, c) > 0`,
//!   [`crate::kernel::sphere::orient`]) and exactly one triangle containing a chosen
//!   direction `d`. `d` lies in the cone of `a b c` iff `det(a, b, d)`, `det(b, c, d)` and
//!   `det(c, a, d)` are all ≥ 0 (they are the barycentric signs times `det(a, b, c)`); a
//!   `d` making any of them zero lies on an arc, so a new random `d` is drawn.
//!
//! Every decision is an exact predicate or a comparison of input coordinates; nothing is
//! computed and then compared.
//!
//! [`SphereEmbedding`] and [`DiskEmbedding`] carry a positive answer as a type, so that a
//! pipeline (embed, align, overlay) checks each drawing once. The guarded moves
//! ([`simultaneous_move_keeps_embedding`] and the vertex rings behind the relaxation and
//! the alignment) decide which steps keep one.

mod check;
mod defect;
mod embedding;
pub(crate) mod moves;

pub use check::{
    check_disk, check_sphere, flipped_faces_plane, flipped_faces_sphere, segments_meet, simple_polygon,
    GENERIC_TRIES,
};
pub use defect::{EmbeddingDefect, MAX_LISTED};
pub use embedding::{DiskEmbedding, SphereEmbedding};
pub use moves::simultaneous_move_keeps_embedding;
pub(crate) use moves::Rings;
