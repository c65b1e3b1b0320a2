//! Sphere embeddings of closed genus-0 meshes (thesis §2.2): star, axis, stereo, relax,
//! simplify.
//!
//! An embedding is one direction per vertex ([`VertexData<Point3>`]) such that every
//! triangle, drawn with great arcs, is positively oriented (exact sign of det(a, b, c)) and
//! the triangles cover the sphere once. The directions are floating-point constructions;
//! every decision about them (does this move flip a triangle, is this an embedding) is
//! made by exact kernel predicates on the *stored* coordinates, never on the values before
//! rounding.
//!
//! Five methods:
//! - [`SphereMethod::Star`]: central projection from a point of the kernel of the solid
//!   (Kent et al.). The vertex centroid is tried first (exact `orient3d` of every face
//!   against it); otherwise a Chebyshev-centre linear program over the faces' half-spaces
//!   finds the kernel point deepest inside; an empty kernel is
//!   [`SphereError::NotStarShaped`].
//! - [`SphereMethod::Stereo`]: cut out the star of one vertex (the rest is a disk), embed
//!   the disk by Tutte's barycentric method on the unit circle, and map it back to the
//!   sphere by inverse stereographic projection. Stereographic projection maps straight
//!   segments to circles through the pole, not to great arcs, so its image need not be a
//!   geodesic embedding; it is checked exactly and, if it is not one, the gnomonic map
//!   (central projection of the plane `z = 1`) is used instead, which maps segments to
//!   great arcs and whose orientation determinants equal the planar ones *exactly* on the
//!   stored coordinates (see [`SphereMap::Gnomonic`]). [`SphereParam::map`] says
//!   which one ran.
//! - [`SphereMethod::Relax`]: Alexa's relaxation (each vertex toward the centroid of its
//!   neighbours, back on the sphere) started from `stereo`, guarded so that no move ever
//!   makes a triangle non-positive; see [`relax_sphere_with`]. With the mesh's geometry the
//!   neighbours are weighted by how much their edge is stretched on the sphere against the
//!   mesh ([`RelaxWeights::Stretch`]), so that the triangles' spherical areas approach
//!   their share of the surface; the relaxation stops at a distortion tolerance.
//! - [`SphereMethod::Axis`]: cylindrical projection around an axis (thesis §2.2.2), for
//!   shapes that every ray perpendicular to the axis leaves once; see [`axis`].
//! - [`SphereMethod::Simplify`]: edge collapses down to a tetrahedron and the vertices
//!   inserted back inside the kernels of their stars (thesis §2.2.4); see [`simplify`].
//!
//! Orientation: the combinatorial triangles keep their order, so a mesh whose faces point
//! inward (negative signed volume, like the shared `horse.obj`) gets, under `star`, the
//! mirror image of the central projection (x negated), which is an orientation-preserving
//! embedding of its topology. `stereo` and `relax` use no geometry and need nothing.

mod axis;
mod relax;
mod simplify;
mod star;
mod stereo;

pub use axis::{axis, principal_axis};
pub(crate) use relax::{relax_embedded, relax_sphere_embedded};
pub use relax::{
    relax_sphere, relax_sphere_with, RelaxOptions, RelaxReport, RelaxWeights, DISTORTION_CHECK_EVERY,
    RECENTER_EVERY,
};
pub use simplify::{simplify, SimplifyReport, MAX_RELAX_ROUNDS};
pub use star::star;
pub use stereo::stereo;

use super::distortion::{sphere_distortion, Distortion};
use super::{ParamError, TopologySummary};
use crate::embed::{check_sphere, EmbeddingDefect, SphereEmbedding};
use crate::kernel::Point3;
use crate::mesh::{FaceId, Mesh, MeshError, Topology, VertexData, VertexId};

/// Which sphere embedding to compute.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum SphereMethod {
    /// Central projection from a kernel point (star-shaped meshes only).
    Star,
    /// Vertex star removed, Tutte disk, inverse stereographic (or gnomonic) map.
    Stereo,
    /// `Stereo`, then guarded relaxation on the sphere.
    Relax,
    /// Cylindrical projection around an axis (shapes star-shaped around it only).
    Axis,
    /// Edge collapses to a tetrahedron, vertices inserted back in their stars' kernels.
    Simplify,
}

impl SphereMethod {
    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            SphereMethod::Star => "star",
            SphereMethod::Stereo => "stereo",
            SphereMethod::Relax => "relax",
            SphereMethod::Axis => "axis",
            SphereMethod::Simplify => "simplify",
        }
    }

    /// Parses a command-line name (`star`, `stereo`, `relax`, `axis`, `simplify`).
    pub fn from_name(name: &str) -> Option<SphereMethod> {
        match name {
            "star" => Some(SphereMethod::Star),
            "stereo" => Some(SphereMethod::Stereo),
            "relax" => Some(SphereMethod::Relax),
            "axis" => Some(SphereMethod::Axis),
            "simplify" => Some(SphereMethod::Simplify),
            _ => None,
        }
    }
}

/// Options of [`embed_sphere`].
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SphereOptions {
    /// The vertex whose star `stereo` removes; `None` picks a vertex of largest degree
    /// (the longest boundary polygon, hence the roundest disk).
    pub pole: Option<VertexId>,
    /// Relaxation settings (used by [`SphereMethod::Relax`]).
    pub relax: RelaxOptions,
    /// The axis of [`SphereMethod::Axis`] (any non-zero length); `None` takes the principal
    /// axis of the vertices ([`principal_axis`]).
    pub axis: Option<Point3>,
}

/// Which map produced the directions (before any relaxation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum SphereMap {
    /// Central projection from `center` (a strict kernel point, verified exactly).
    Central {
        /// The projection centre.
        center: Point3,
        /// True when the vertex centroid was not in the kernel and the linear program
        /// found `center`.
        from_lp: bool,
        /// Chebyshev margin of the LP (distance of `center` to the nearest face plane, in
        /// mesh units); `None` when the centroid was used.
        margin: Option<f64>,
        /// True when the mesh faces inward and the projection was mirrored (x negated).
        mirrored: bool,
    },
    /// Inverse stereographic projection of the Tutte disk scaled by `scale`; `pole` went to
    /// (0, 0, −1).
    Stereographic {
        /// The removed vertex.
        pole: VertexId,
        /// The disk's scale before projection (1 / median radius of the Tutte disk).
        scale: f64,
    },
    /// Gnomonic map (u, v) ↦ (s·u, s·v, 1), `pole` at (0, 0, −1), with s = `scale` a power
    /// of two: det((s·u_a, s·v_a, 1), …) = s²·orient2d exactly, so the stored directions are
    /// exactly as valid as the planar disk (and the pole's triangles are positive exactly
    /// when the origin is strictly inside the boundary polygon).
    Gnomonic {
        /// The removed vertex.
        pole: VertexId,
        /// The disk's scale in the plane z = 1 (a power of two, at least
        /// [`GNOMONIC_SCALE`]).
        scale: f64,
        /// Triangles that the stereographic map had left non-positive (why it was not
        /// used).
        stereographic_defects: usize,
    },
    /// Cylindrical projection around the line through `center` along `axis` (unit):
    /// longitude from the angle around the axis, latitude from the height along it.
    Cylindrical {
        /// A point of the axis (the vertex centroid).
        center: Point3,
        /// The axis direction (unit length).
        axis: Point3,
        /// True when the axis was the principal axis of the vertices (no axis given).
        principal: bool,
        /// True when the mesh faces inward and the projection was mirrored (x negated).
        mirrored: bool,
    },
    /// Edge collapses to a tetrahedron and insertions back into the stars' kernels.
    Simplified {
        /// How it went.
        report: SimplifyReport,
    },
}

/// Smallest scale of the disk in the plane z = 1 for the gnomonic map (the unit circle then
/// goes to the circle at atan 2 ≈ 63.4° from the north pole). Scales are powers of two, so
/// the scaling is exact and the orientation determinants stay exactly the planar ones.
pub const GNOMONIC_SCALE: f64 = 2.0;

/// A sphere embedding and how it was made.
#[derive(Clone, Debug, PartialEq)]
pub struct SphereParam {
    /// The mesh's topology with one direction per vertex (unit length except for the
    /// gnomonic map, whose directions are kept unnormalised so that they stay exact),
    /// checked by [`check_sphere`].
    pub embedding: SphereEmbedding,
    /// The method asked for.
    pub method: SphereMethod,
    /// The map that produced the starting directions.
    pub map: SphereMap,
    /// The relaxation, for [`SphereMethod::Relax`].
    pub relax: Option<RelaxReport>,
    /// Area and angle distortion against the mesh.
    pub distortion: Distortion,
}

/// Why a sphere embedding could not be computed.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
pub enum SphereError {
    /// Wrong topology, non-triangle faces, a failed disk solve…
    #[error(transparent)]
    Param(#[from] ParamError),
    /// Cutting the mesh open failed.
    #[error("cutting out the pole's star failed: {0}")]
    Mesh(#[from] MeshError),
    /// No point sees every face from its inner side.
    #[error(
        "the mesh is not star-shaped: no point lies strictly inside all {total} face planes \
         (at the best point found, {count} faces are not, first: {faces:?}; LP margin {margin:e})"
    )]
    NotStarShaped {
        /// The first few faces that the best point found does not see from inside.
        faces: Vec<FaceId>,
        /// How many faces it does not see from inside.
        count: usize,
        /// The face count.
        total: usize,
        /// The LP's optimal margin (≤ 0 means the kernel is empty up to rounding).
        margin: f64,
    },
    /// The LP solver failed.
    #[error("linear program for a kernel point failed: {0}")]
    LinearProgram(String),
    /// A construction that should be an embedding is not (rounding, or invalid input).
    #[error("the {map} directions are not an embedding: {defect}")]
    NotAnEmbedding {
        /// Which construction.
        map: &'static str,
        /// What the exact check found.
        #[source]
        defect: EmbeddingDefect,
    },
    /// Directions given to the relaxation are not an embedding.
    #[error("the starting directions are not an embedding: {0}")]
    InvalidStart(#[source] EmbeddingDefect),
    /// Wrong number of directions or pins.
    #[error("{given} values given for a topology of {vertices} vertices")]
    CountMismatch {
        /// Given.
        given: usize,
        /// Expected.
        vertices: usize,
    },
    /// The simplification found no legal collapse with more than four vertices left (a
    /// triangulated sphere always has one; this would be a bug).
    #[error("the simplification got stuck with {vertices} vertices left (no collapsible edge)")]
    SimplificationStuck {
        /// Vertices left.
        vertices: usize,
    },
    /// No point of the kernel of a reinserted vertex's star was found, even after relaxing
    /// its neighbours.
    #[error(
        "vertex {vertex}: no representable point inside the kernel of its star, even after \
         {rounds} rounds of relaxing its neighbours"
    )]
    EmptyKernel {
        /// The vertex being reinserted.
        vertex: VertexId,
        /// Relaxation rounds tried.
        rounds: usize,
    },
    /// A face is not seen from the axis: the mesh is not star-shaped around it.
    #[error(
        "the mesh is not star-shaped around the axis {axis:?} through {center:?}: face {face} \
         is crossed from outside by a ray perpendicular to the axis ({count} of {total} faces are)"
    )]
    NotStarShapedAroundAxis {
        /// The first (lowest-numbered) violating face.
        face: FaceId,
        /// How many faces violate.
        count: usize,
        /// The face count.
        total: usize,
        /// The axis direction.
        axis: Point3,
        /// The axis' point.
        center: Point3,
    },
    /// The axis given is zero or not finite, or the vertices have no principal axis.
    #[error("no usable axis: {0}")]
    BadAxis(&'static str),
}

/// Embeds a closed genus-0 triangle mesh on the sphere.
///
/// `progress(done, total)` is called during the relaxation (once per sweep).
///
/// # Errors
/// [`ParamError::WrongTopology`] (naming χ, the boundary count and the component count)
/// unless the mesh is one closed genus-0 component; [`ParamError::NotTriangleMesh`];
/// [`SphereError::NotStarShaped`] for `star` on a mesh with an empty kernel;
/// [`SphereError::NotAnEmbedding`] if rounding broke a construction (not seen on the
/// shared meshes).
///
/// # Complexity
/// `star`: O(F) exact tests, plus an LP with F constraints in 4 variables when the centroid
/// fails. `stereo`: one sparse Cholesky solve. `relax`: O(iterations · F).
pub fn embed_sphere(
    mesh: &Mesh,
    method: SphereMethod,
    opts: &SphereOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<SphereParam, SphereError> {
    require_sphere(&mesh.topology)?;
    let (directions, map, relax) = match method {
        SphereMethod::Star => {
            let (d, m) = star(mesh)?;
            (d, m, None)
        }
        SphereMethod::Stereo => {
            let (d, m) = stereo(&mesh.topology, opts.pole)?;
            (d, m, None)
        }
        SphereMethod::Relax => {
            let (mut d, m) = stereo(&mesh.topology, opts.pole)?;
            let pinned = vec![false; mesh.topology.vertex_count()];
            let r = relax_embedded(
                &mesh.topology,
                Some(&mesh.positions),
                &mut d,
                &pinned,
                &opts.relax,
                progress,
            )?;
            (d, m, Some(r))
        }
        SphereMethod::Axis => {
            let (d, m) = axis(mesh, opts.axis)?;
            (d, m, None)
        }
        SphereMethod::Simplify => {
            let (d, report) = simplify(mesh)?;
            (d, SphereMap::Simplified { report }, None)
        }
    };
    let distortion = sphere_distortion(mesh, &directions);
    // Every method's last step is the exact check of its result.
    Ok(SphereParam {
        embedding: SphereEmbedding::trusted(mesh.topology.clone(), directions),
        method,
        map,
        relax,
        distortion,
    })
}

/// `Ok` for one closed genus-0 triangle mesh.
///
/// # Errors
/// [`ParamError::WrongTopology`] or [`ParamError::NotTriangleMesh`].
pub fn require_sphere(topology: &Topology) -> Result<(), ParamError> {
    TopologySummary::of(topology).require_sphere()?;
    for f in topology.faces() {
        let corners = topology.face_halfedges(f).take(4).count();
        if corners != 3 {
            return Err(ParamError::NotTriangleMesh { face: f, corners });
        }
    }
    Ok(())
}

fn verify(topology: &Topology, dirs: &VertexData<Point3>, map: &'static str) -> Result<(), SphereError> {
    check_sphere(topology, dirs).map_err(|defect| SphereError::NotAnEmbedding { map, defect })
}
