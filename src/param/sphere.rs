//! Sphere embeddings of closed genus-0 meshes (thesis §2.2): star, stereo, relax.
//!
//! An embedding is one direction per vertex ([`VertexData<Point3>`]) such that every
//! triangle, drawn with great arcs, is positively oriented (exact sign of det(a, b, c)) and
//! the triangles cover the sphere once. The directions are floating-point constructions;
//! every decision about them (does this move flip a triangle, is this an embedding) is
//! made by exact kernel predicates on the *stored* coordinates, never on the values before
//! rounding.
//!
//! Three methods:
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
//!
//! Orientation: the combinatorial triangles keep their order, so a mesh whose faces point
//! inward (negative signed volume, like the shared `horse.obj`) gets, under `star`, the
//! mirror image of the central projection (x negated), which is an orientation-preserving
//! embedding of its topology. `stereo` and `relax` use no geometry and need nothing.

use rayon::prelude::*;

use super::disk::{boundary_loop, circle_positions, tutte_disk, Spacing};
use super::distortion::{log_ratio, sphere_distortion, Distortion};
use super::{ParamError, TopologySummary};
use crate::embed::{check_sphere, EmbeddingDefect, SphereEmbedding};
use crate::kernel::space::orient3d;
use crate::kernel::sphere::orient;
use crate::kernel::{vec, Point2, Point3, Sign};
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
}

impl SphereMethod {
    /// The name used on the command line.
    pub fn name(self) -> &'static str {
        match self {
            SphereMethod::Star => "star",
            SphereMethod::Stereo => "stereo",
            SphereMethod::Relax => "relax",
        }
    }

    /// Parses a command-line name (`star`, `stereo`, `relax`).
    pub fn from_name(name: &str) -> Option<SphereMethod> {
        match name {
            "star" => Some(SphereMethod::Star),
            "stereo" => Some(SphereMethod::Stereo),
            "relax" => Some(SphereMethod::Relax),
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
}

/// How [`relax_sphere_with`] weights the neighbours of a vertex in their centroid.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum RelaxWeights {
    /// Plain centroid of the neighbours (Alexa's relaxation as such). It evens out the
    /// triangles but does not move area between regions: starting from `stereo` it barely
    /// changes the area distortion.
    Uniform,
    /// Neighbour `j` of `v` weighted by `|d_v − d_j| / (s · |p_v − p_j|)`, its edge's chord
    /// on the unit sphere over its 3-D length (`s` scales the mesh's area to the sphere's
    /// 4π): an edge stretched on the sphere relative to the mesh pulls harder, one that is
    /// compressed gives way, so the spherical metric approaches the mesh's up to one scale,
    /// and with it the triangles' relative areas. The step toward the weighted centroid is
    /// scaled by `over_relaxation` (1 = to the centroid; the guard halves it when it would
    /// flip a triangle). Needs the mesh's positions.
    Stretch {
        /// Step length as a multiple of the distance to the centroid. 1 by default: larger
        /// values move area faster (on the shared horse, 100 sweeps at 1.6 reach a mean
        /// `|ln r|` of 5.9 against 7.6 at 1.0, from 9.4) but oscillate into slivers (the
        /// median angle distortion of the bumpy cube goes from 1.45 to 2.8 at 1.6, and down
        /// to 1.32 at 1.0).
        over_relaxation: f64,
    },
}

/// Options of [`relax_sphere_with`] and [`relax_sphere`].
#[derive(Clone, Debug, PartialEq)]
pub struct RelaxOptions {
    /// Upper bound on the number of sweeps (each sweep moves every free vertex once).
    pub max_iterations: usize,
    /// Stop when the largest move of a sweep (chord length on the unit sphere) is below
    /// this.
    pub tolerance: f64,
    /// Stop when the mean area distortion `mean |ln r_f|` (see
    /// [`Distortion::area_log`](super::distortion::Distortion::area_log)) improved by less
    /// than this fraction over the last [`DISTORTION_CHECK_EVERY`] sweeps. Needs the mesh's
    /// positions (ignored by [`relax_sphere`]).
    pub distortion_tolerance: f64,
    /// Neighbour weights; [`relax_sphere`], which has no geometry, always uses
    /// [`RelaxWeights::Uniform`].
    pub weights: RelaxWeights,
    /// After the [`RelaxWeights::Stretch`] sweeps, this many uniform sweeps (step 1) to even
    /// out the triangles' shapes again. Useful after over-relaxed stretch sweeps (on the
    /// shared bunny, 60 sweeps at 1.6 leave a median angle distortion of 3.3, 10 uniform
    /// sweeps bring it to 1.9); after plain ones (the default) they cost area and gain
    /// little, hence 0 by default.
    pub smoothing_sweeps: usize,
    /// Every [`RECENTER_EVERY`] sweeps, move all vertices by x ↦ (x − g)/|x − g| with g
    /// the mean of the unit directions (guarded). This keeps the relaxation from collapsing the mesh into
    /// a small cap, the known failure of plain spherical Laplacian smoothing. Disabled
    /// automatically when vertices are pinned (a global move would move them).
    pub recenter: bool,
    /// Halvings of a rejected step before the vertex is left where it is.
    pub max_halvings: u32,
    /// Compute the moves of one colour class in parallel (rayon). The result does not
    /// depend on the thread count: within a class no two vertices are adjacent.
    pub parallel: bool,
}

impl Default for RelaxOptions {
    fn default() -> Self {
        RelaxOptions {
            max_iterations: 100,
            tolerance: 1e-6,
            distortion_tolerance: 2e-3,
            weights: RelaxWeights::Stretch { over_relaxation: 1.0 },
            smoothing_sweeps: 0,
            recenter: true,
            max_halvings: 4,
            parallel: true,
        }
    }
}

/// Sweeps between two distortion measurements of [`relax_sphere_with`].
pub const DISTORTION_CHECK_EVERY: usize = 5;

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
}

/// Smallest scale of the disk in the plane z = 1 for the gnomonic map (the unit circle then
/// goes to the circle at atan 2 ≈ 63.4° from the north pole). Scales are powers of two, so
/// the scaling is exact and the orientation determinants stay exactly the planar ones.
pub const GNOMONIC_SCALE: f64 = 2.0;

/// Sweeps between two re-centring steps of [`relax_sphere`].
pub const RECENTER_EVERY: usize = 10;

/// What a relaxation did.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct RelaxReport {
    /// Sweeps run.
    pub iterations: usize,
    /// True when the last sweep's largest move was below the tolerance.
    pub converged: bool,
    /// Largest move (chord on the unit sphere) of the last sweep.
    pub last_max_move: f64,
    /// Proposed vertex moves rejected after all halvings (the vertex stayed).
    pub rejected_moves: usize,
    /// Re-centring steps accepted.
    pub recentered: usize,
    /// True when the run stopped because the area distortion stopped improving.
    pub distortion_converged: bool,
    /// True when the result had a larger mean area distortion than the start and the start
    /// was returned instead (with the mesh's geometry only).
    pub reverted: bool,
    /// Mean area distortion `mean |ln r_f|` of the start and of the result (with the
    /// mesh's geometry only).
    pub area_log_start: Option<f64>,
    /// See `area_log_start`.
    pub area_log_end: Option<f64>,
}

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
            let r = relax_sphere_with(
                &mesh.topology,
                Some(&mesh.positions),
                &mut d,
                &pinned,
                &opts.relax,
                progress,
            )?;
            (d, m, Some(r))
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

// ---- star ----------------------------------------------------------------------------

/// Factors `(down, up)`, each a pair of powers of two applied in turn (one factor cannot
/// reach 2^±1074), with `p · down` having its largest |coordinate| in [1, 2) over all `p`
/// and `up` the inverse (`[1, 1]` pairs for all-zero or non-finite input).
fn power_of_two_scale(points: &[Point3]) -> ([f64; 2], [f64; 2]) {
    let max = points
        .iter()
        .flatten()
        .fold(0.0f64, |m, x| if x.is_finite() { m.max(x.abs()) } else { m });
    if max == 0.0 {
        return ([1.0, 1.0], [1.0, 1.0]);
    }
    let e = max.log2().floor() as i32;
    let half = -e / 2;
    (
        [2f64.powi(half), 2f64.powi(-e - half)],
        [2f64.powi(-half), 2f64.powi(e + half)],
    )
}

/// Central projection from a kernel point: see the module doc.
///
/// # Errors
/// As [`embed_sphere`].
pub fn star(mesh: &Mesh) -> Result<(VertexData<Point3>, SphereMap), SphereError> {
    let topo = &mesh.topology;
    require_sphere(topo)?;
    let pos = &mesh.positions;
    let n = pos.len() as f64;
    // The centroid's sum and the volume's triple products are formed in coordinates
    // scaled by a power of two (exact up to subnormals) that brings the largest |coordinate|
    // to [1, 2), so they neither overflow nor underflow at any input scale.
    let (down, up) = power_of_two_scale(pos.values());
    let scaled = |p: Point3| vec::scale(vec::scale(p, down[0]), down[1]);
    let mut centroid = [0.0; 3];
    for p in pos.values() {
        centroid = vec::add(centroid, scaled(*p));
    }
    let centroid_scaled = vec::scale(centroid, 1.0 / n);
    let centroid = vec::scale(vec::scale(centroid_scaled, up[0]), up[1]);
    // Orientation of the surface: signed volume relative to the centroid. This float only
    // picks which half-spaces to ask for; every face is then tested exactly.
    let mut volume = 0.0;
    for f in topo.faces() {
        let [a, b, c] = topo
            .triangle(f)
            .map(|v| vec::sub(scaled(pos[v]), centroid_scaled));
        volume += vec::dot(a, vec::cross(b, c));
    }
    let inward = volume < 0.0;
    // A point x is a strict kernel point when every face (a, b, c) has x strictly on its
    // inner side: orient3d(a, b, c, x) is Negative for outward faces, Positive for inward.
    let inner = if inward { Sign::Positive } else { Sign::Negative };
    let outside_faces = |x: Point3| -> Vec<FaceId> {
        topo.faces()
            .collect::<Vec<_>>()
            .par_iter()
            .copied()
            .filter(|&f| {
                let [a, b, c] = topo.triangle(f).map(|v| pos[v]);
                orient3d(a, b, c, x) != inner
            })
            .collect()
    };
    let (center, from_lp, margin) = if outside_faces(centroid).is_empty() {
        (centroid, false, None)
    } else {
        let (x, t) = chebyshev_center(mesh, centroid, inward)?;
        let bad = outside_faces(x);
        if t.is_nan() || t <= 0.0 || !bad.is_empty() {
            return Err(SphereError::NotStarShaped {
                count: bad.len(),
                faces: bad.into_iter().take(8).collect(),
                total: topo.face_count(),
                margin: t,
            });
        }
        (x, true, Some(t))
    };
    let dirs: VertexData<Point3> = pos.map(|&p| {
        let d = vec::normalize(vec::sub(p, center));
        if inward {
            [-d[0], d[1], d[2]]
        } else {
            d
        }
    });
    verify(topo, &dirs, "central projection")?;
    Ok((
        dirs,
        SphereMap::Central {
            center,
            from_lp,
            margin,
            mirrored: inward,
        },
    ))
}

/// The Chebyshev centre of the kernel: maximise t subject to n̂ᵢ·(x − aᵢ) ≤ −t for every
/// face (n̂ᵢ its unit outward normal, aᵢ a corner), i.e. the centre of the largest ball
/// inside all inner half-spaces. Coordinates are shifted to the centroid and scaled by the
/// bounding-box diagonal for conditioning; x is confined to twice the bounding box (the
/// kernel lies inside the hull). Solved with `microlp` (pure-Rust simplex; 4 variables and
/// F rows: about 0.5 s for 100k rows here). Returns (x, t) in mesh units.
fn chebyshev_center(mesh: &Mesh, centroid: Point3, inward: bool) -> Result<(Point3, f64), SphereError> {
    use microlp::{ComparisonOp, OptimizationDirection, Problem, SolveOutcome};
    let pos = &mesh.positions;
    let topo = &mesh.topology;
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in pos.values() {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let scale = vec::norm(vec::sub(hi, lo));
    if !(scale > 0.0 && scale.is_finite()) {
        return Err(SphereError::LinearProgram("degenerate bounding box".into()));
    }
    let mut lp = Problem::new(OptimizationDirection::Maximize);
    let var: [microlp::Variable; 3] = std::array::from_fn(|k| {
        let (l, h) = ((lo[k] - centroid[k]) / scale, (hi[k] - centroid[k]) / scale);
        lp.add_var(0.0, (2.0 * l.min(0.0) - 0.01, 2.0 * h.max(0.0) + 0.01))
    });
    let t = lp.add_var(1.0, (f64::NEG_INFINITY, 1.0));
    for f in topo.faces() {
        let [a, b, c] = topo
            .triangle(f)
            .map(|v| vec::scale(vec::sub(pos[v], centroid), 1.0 / scale));
        let mut nrm = vec::cross(vec::sub(b, a), vec::sub(c, a));
        if inward {
            nrm = vec::scale(nrm, -1.0);
        }
        let len = vec::norm(nrm);
        if len.is_nan() || len <= 0.0 {
            continue; // a zero-area face; the exact test reports it
        }
        let u = vec::scale(nrm, 1.0 / len);
        // −u·y − t ≥ −u·a
        lp.add_constraint(
            [(var[0], -u[0]), (var[1], -u[1]), (var[2], -u[2]), (t, -1.0)],
            ComparisonOp::Ge,
            -vec::dot(u, a),
        );
    }
    let sol = match lp.solve() {
        Ok(SolveOutcome::Solution(s)) => s,
        Ok(other) => return Err(SphereError::LinearProgram(format!("{other:?}"))),
        Err(e) => return Err(SphereError::LinearProgram(e.to_string())),
    };
    let y = [sol[var[0]], sol[var[1]], sol[var[2]]];
    let x = vec::add(centroid, vec::scale(y, scale));
    Ok((x, sol[t] * scale))
}

// ---- stereo --------------------------------------------------------------------------

/// Cut, Tutte disk, inverse stereographic map (gnomonic if that is not an embedding).
///
/// # Errors
/// As [`embed_sphere`].
pub fn stereo(
    topology: &Topology,
    pole: Option<VertexId>,
) -> Result<(VertexData<Point3>, SphereMap), SphereError> {
    require_sphere(topology)?;
    let pole = match pole {
        Some(p) if p.index() < topology.vertex_count() => p,
        Some(p) => {
            return Err(SphereError::Mesh(MeshError::VertexOutOfRange {
                vertex: p,
                vertex_count: topology.vertex_count(),
            }))
        }
        None => topology
            .vertices()
            .max_by_key(|&v| (topology.degree(v), std::cmp::Reverse(v.0)))
            .unwrap_or(VertexId(0)),
    };
    let (disk, remap) = topology.remove_vertex_star(pole)?;
    let boundary = boundary_loop(&disk).ok_or(ParamError::DegenerateBoundary)?;
    // Uniform spacing needs no positions; pass an empty geometry of the right length.
    let no_positions = VertexData::filled(disk.vertex_count(), [0.0; 3]);
    let circle = circle_positions(&boundary, &no_positions, Spacing::Uniform)?;
    let mut fixed: VertexData<Option<Point2>> = VertexData::filled(disk.vertex_count(), None);
    for (&v, &p) in boundary.iter().zip(&circle) {
        fixed[v] = Some(p);
    }
    let uv = tutte_disk(&disk, &fixed)?;
    let place = |f: &dyn Fn(Point2) -> Point3| -> VertexData<Point3> {
        topology
            .vertices()
            .map(|v| match remap.to_new(v) {
                Some(w) if v != pole => f(uv[w]),
                _ => [0.0, 0.0, -1.0],
            })
            .collect()
    };
    // Inverse stereographic projection from the south pole, counterclockwise seen from
    // outside. The disk is first scaled by k = 1 / (median radius) so that half of the
    // vertices land in each hemisphere: a Möbius normalisation (scaling is conformal) that
    // keeps the pole's star from covering a whole hemisphere.
    let mut radii: Vec<f64> = uv
        .values()
        .iter()
        .map(|p| (p[0] * p[0] + p[1] * p[1]).sqrt())
        .collect();
    let mid = radii.len() / 2;
    let median = if radii.is_empty() {
        1.0
    } else {
        *radii.select_nth_unstable_by(mid, f64::total_cmp).1
    };
    let k = if median > 1e-150 && median < 1.0 {
        1.0 / median
    } else {
        1.0
    };
    // Stereographic images of straight edges are circular arcs, so a scale can fail the
    // exact check; try a few before giving up on the stereographic map.
    let mut defects = 0;
    for scale in [k, 2.0 * k, 0.5 * k, 1.0] {
        let stereographic = place(&|[u, v]: Point2| {
            let (u, v) = (scale * u, scale * v);
            let r2 = u * u + v * v;
            let d = 1.0 + r2;
            [2.0 * u / d, 2.0 * v / d, (1.0 - r2) / d]
        });
        if check_sphere(topology, &stereographic).is_ok() {
            return Ok((stereographic, SphereMap::Stereographic { pole, scale }));
        }
        if scale == k {
            defects = non_positive_faces(topology, &stereographic);
        }
    }
    // Gnomonic: a power of two near 2k (exact scaling), at least GNOMONIC_SCALE, so that
    // the median radius lands about 63° from the north pole.
    let e = ((2.0 * k).log2().round() as i32).clamp(GNOMONIC_SCALE.log2() as i32, 60);
    let s = 2f64.powi(e);
    let gnomonic = place(&|[u, v]: Point2| [s * u, s * v, 1.0]);
    verify(topology, &gnomonic, "gnomonic")?;
    Ok((
        gnomonic,
        SphereMap::Gnomonic {
            pole,
            scale: s,
            stereographic_defects: defects,
        },
    ))
}

fn non_positive_faces(topology: &Topology, dirs: &VertexData<Point3>) -> usize {
    topology
        .faces()
        .filter(|&f| {
            let [a, b, c] = topology.triangle(f);
            orient(dirs[a], dirs[b], dirs[c]) != Sign::Positive
        })
        .count()
}

// ---- relax ---------------------------------------------------------------------------

/// Vertex rings in CSR form: `ring(v)` lists v's neighbours counterclockwise, and the
/// faces around v are exactly (v, ring[i], ring[i + 1]) cyclically (closed triangle mesh).
pub(crate) struct Rings {
    start: Vec<u32>,
    nbr: Vec<u32>,
}

impl Rings {
    pub(crate) fn new(topology: &Topology) -> Rings {
        let mut start = Vec::with_capacity(topology.vertex_count() + 1);
        let mut nbr = Vec::with_capacity(topology.halfedge_count());
        start.push(0);
        for v in topology.vertices() {
            nbr.extend(topology.neighbors(v).map(|w| w.0));
            start.push(nbr.len() as u32);
        }
        Rings { start, nbr }
    }

    #[inline]
    pub(crate) fn ring(&self, v: usize) -> &[u32] {
        &self.nbr[self.start[v] as usize..self.start[v + 1] as usize]
    }

    /// True when every triangle (q, ring[i], ring[i+1]) is positively oriented, i.e. v may
    /// sit at q with its neighbours where they are (exact).
    #[inline]
    pub(crate) fn star_positive(&self, v: usize, q: Point3, dirs: &[Point3]) -> bool {
        let r = self.ring(v);
        let k = r.len();
        (0..k).all(|i| orient(q, dirs[r[i] as usize], dirs[r[(i + 1) % k] as usize]) == Sign::Positive)
    }

    /// Greedy colouring: no two adjacent vertices share a colour. Returns the classes.
    pub(crate) fn colour_classes(&self, skip: &[bool]) -> Vec<Vec<u32>> {
        let n = self.start.len() - 1;
        let mut colour = vec![u32::MAX; n];
        let mut classes: Vec<Vec<u32>> = Vec::new();
        let mut used: Vec<bool> = Vec::new();
        for v in 0..n {
            if skip[v] {
                continue;
            }
            used.clear();
            used.resize(classes.len() + 1, false);
            for &w in self.ring(v) {
                let c = colour[w as usize];
                if (c as usize) < used.len() {
                    used[c as usize] = true;
                }
            }
            let c = used.iter().position(|&u| !u).unwrap_or(classes.len());
            if c == classes.len() {
                classes.push(Vec::new());
            }
            colour[v] = c as u32;
            classes[c].push(v as u32);
        }
        classes
    }
}

/// True when moving every vertex from `old` to `new` keeps an embedding an embedding.
///
/// Exact and rigorous: imagine the vertices moving one at a time in index order, each
/// along the segment from its old to its new direction. A triangle's determinant is linear
/// in any one of its corners, so it stays positive along a single move when it is positive
/// before and after; hence it suffices that each triangle is positive in the four states
/// "none / its lowest / its two lowest / all of its corners moved" (the first is given).
/// All triangles positive along a continuous path keeps the cover count, so the result is
/// again an embedding. 3 orientation tests per face, in parallel.
pub fn simultaneous_move_keeps_embedding(topology: &Topology, old: &[Point3], new: &[Point3]) -> bool {
    let faces: Vec<[u32; 3]> = topology
        .faces()
        .map(|f| topology.triangle(f).map(|v| v.0))
        .collect();
    moves_keep_embedding(&faces, old, new)
}

/// [`simultaneous_move_keeps_embedding`] on a prepared triangle list.
fn moves_keep_embedding(faces: &[[u32; 3]], old: &[Point3], new: &[Point3]) -> bool {
    faces.par_iter().all(|&tri| {
        let mut order = [0usize, 1, 2];
        order.sort_by_key(|&i| tri[i]);
        let mut cur = tri.map(|v| old[v as usize]);
        order.iter().all(|&i| {
            let v = tri[i] as usize;
            if new[v] == old[v] {
                return true;
            }
            cur[i] = new[v];
            orient(cur[0], cur[1], cur[2]) == Sign::Positive
        })
    })
}

/// Alexa's relaxation on the sphere, guarded, without the mesh's geometry: uniform
/// neighbour weights; see [`relax_sphere_with`].
///
/// # Errors
/// As [`relax_sphere_with`].
///
/// # Complexity
/// O(iterations · (V + F)) exact orientation tests.
pub fn relax_sphere(
    topology: &Topology,
    directions: &mut VertexData<Point3>,
    pinned: &[bool],
    opts: &RelaxOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<RelaxReport, SphereError> {
    relax_sphere_with(topology, None, directions, pinned, opts, progress)
}

/// The mesh data [`relax_sphere_with`] needs for stretch weights and the distortion
/// measure: per ring entry the inverse scaled 3-D edge length, per face its share of the
/// surface.
struct Geometry {
    inv_len: Vec<f64>,
    faces: Vec<[u32; 3]>,
    share: Vec<f64>,
}

impl Geometry {
    fn new(rings: &Rings, faces: &[[u32; 3]], p: &[Point3]) -> Geometry {
        let area = |t: &[u32; 3]| {
            let [a, b, c] = t.map(|v| p[v as usize]);
            0.5 * vec::norm(vec::cross(vec::sub(b, a), vec::sub(c, a)))
        };
        let areas: Vec<f64> = faces.par_iter().map(area).collect();
        let total: f64 = areas.iter().sum();
        // Scale lengths so that the mesh's area becomes the sphere's 4π.
        let s = if total > 0.0 {
            (4.0 * std::f64::consts::PI / total).sqrt()
        } else {
            1.0
        };
        let n = rings.start.len() - 1;
        let mut inv_len = Vec::with_capacity(rings.nbr.len());
        for v in 0..n {
            for &w in rings.ring(v) {
                let l = s * vec::norm(vec::sub(p[v], p[w as usize]));
                inv_len.push(if l > 0.0 { 1.0 / l } else { 0.0 });
            }
        }
        let share = areas
            .iter()
            .map(|&a| if total > 0.0 { a / total } else { 0.0 })
            .collect();
        Geometry {
            inv_len,
            faces: faces.to_vec(),
            share,
        }
    }

    /// `mean |ln r_f|` over the faces of positive 3-D area, `r_f` the face's share of the
    /// sphere over its share of the surface (as in [`super::distortion`]). `exact`: the
    /// spherical triangles' areas; else the flat triangles of the unit directions (no
    /// `atan2`; close for small triangles, used for the stopping rule only).
    fn area_log(&self, dirs: &[Point3], exact: bool) -> f64 {
        let sphere: Vec<f64> = self
            .faces
            .par_iter()
            .map(|t| {
                let [a, b, c] = t.map(|v| vec::normalize(dirs[v as usize]));
                if exact {
                    let det = vec::dot(a, vec::cross(b, c));
                    let den = 1.0 + vec::dot(a, b) + vec::dot(b, c) + vec::dot(c, a);
                    (2.0 * det.atan2(den)).max(0.0)
                } else {
                    let n = vec::cross(vec::sub(b, a), vec::sub(c, a));
                    if vec::dot(n, a) > 0.0 {
                        0.5 * vec::norm(n)
                    } else {
                        0.0
                    }
                }
            })
            .collect();
        let total: f64 = sphere.iter().sum();
        let (sum, count) = sphere
            .iter()
            .zip(&self.share)
            .filter(|(_, &s)| s > 0.0)
            .fold((0.0, 0usize), |(acc, k), (&a, &s)| {
                (acc + log_ratio((a / total) / s), k + 1)
            });
        if count == 0 {
            0.0
        } else {
            sum / count as f64
        }
    }
}

/// Alexa's relaxation on the sphere, guarded: repeatedly move each free vertex toward the
/// normalised, weighted centroid of its neighbours' unit directions ([`RelaxWeights`]; the
/// stretch weights need `positions`, the mesh's geometry, and fall back to uniform
/// without). A move is accepted only if all triangles around the vertex stay positively
/// oriented (exact), else the step is halved (up to `max_halvings` times) and finally
/// skipped. Vertices move colour class by colour class (no two adjacent vertices in a
/// class), so every accepted move is a single-vertex move against fixed neighbours; since
/// the determinant is linear in the moving vertex, the whole segment of the move is valid
/// and the cover count cannot change. The optional re-centring is checked by
/// [`simultaneous_move_keeps_embedding`]. With `positions` the mean area distortion is
/// measured every [`DISTORTION_CHECK_EVERY`] sweeps and the run stops once it improves by
/// less than `distortion_tolerance` (relative). The result is verified by
/// [`check_sphere`] at the end.
///
/// `pinned[v]` vertices never move. `progress(sweep, max_iterations)` is called after each
/// sweep.
///
/// # Errors
/// [`SphereError::CountMismatch`]; [`SphereError::InvalidStart`] when `directions` is not an
/// embedding to begin with; [`SphereError::NotAnEmbedding`] if the final check fails
/// (which the guards exclude).
///
/// # Complexity
/// O(iterations · (V + F)) exact orientation tests.
pub fn relax_sphere_with(
    topology: &Topology,
    positions: Option<&VertexData<Point3>>,
    directions: &mut VertexData<Point3>,
    pinned: &[bool],
    opts: &RelaxOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<RelaxReport, SphereError> {
    let n = topology.vertex_count();
    if directions.len() != n || pinned.len() != n || positions.is_some_and(|p| p.len() != n) {
        return Err(SphereError::CountMismatch {
            given: directions
                .len()
                .min(pinned.len())
                .min(positions.map_or(n, |p| p.len())),
            vertices: n,
        });
    }
    require_sphere(topology)?;
    check_sphere(topology, directions).map_err(SphereError::InvalidStart)?;
    let rings = Rings::new(topology);
    let classes = rings.colour_classes(pinned);
    let recenter = opts.recenter && !pinned.iter().any(|&p| p);
    let faces: Vec<[u32; 3]> = topology
        .faces()
        .map(|f| topology.triangle(f).map(|v| v.0))
        .collect();
    let geometry = positions.map(|p| Geometry::new(&rings, &faces, p.values()));
    let (stretch, omega) = match (opts.weights, &geometry) {
        (RelaxWeights::Stretch { over_relaxation }, Some(_)) => (true, over_relaxation),
        _ => (false, 1.0),
    };
    let mut report = RelaxReport::default();
    // Work on unit directions. Normalising every vertex at once is a simultaneous move:
    // accept it only if it is safe (it always is for the unit-length maps).
    let mut dirs: Vec<Point3> = directions.values().to_vec();
    let unit: Vec<Point3> = dirs
        .iter()
        .zip(pinned)
        .map(|(&d, &pin)| if pin { d } else { vec::normalize(d) })
        .collect();
    // With every direction unit length (no pins, normalisation accepted) the neighbours
    // need no normalising in the sweeps.
    let all_unit = if moves_keep_embedding(&faces, &dirs, &unit) {
        dirs = unit;
        !pinned.iter().any(|&p| p)
    } else {
        false
    };
    let start_dirs = geometry.as_ref().map(|_| dirs.clone());
    let start_log = geometry.as_ref().map(|g| g.area_log(&dirs, true));
    let start_estimate = geometry.as_ref().map(|g| g.area_log(&dirs, false));
    report.area_log_start = start_log;
    // The best state of the stretch phase (by mean area distortion) and when it was seen.
    let mut best: Option<(f64, Vec<Point3>)> = start_estimate.map(|l| (l, dirs.clone()));
    let mut last_gain_check = 0usize;
    let smoothing = if stretch { opts.smoothing_sweeps } else { 0 };
    let total = opts.max_iterations + smoothing;
    let mut it = 0;
    let mut sweeps = 0;
    while it < total {
        let smoothing_phase = it >= opts.max_iterations;
        if smoothing_phase && it == opts.max_iterations {
            if let Some((_, b)) = best.take() {
                dirs = b; // restore the best stretch state before smoothing
            }
        }
        let (use_stretch, omega) = if smoothing_phase {
            (false, 1.0)
        } else {
            (stretch, omega)
        };
        let mut max_move: f64 = 0.0;
        for class in &classes {
            let propose = |&v: &u32| -> (u32, Option<Point3>, f64) {
                let v = v as usize;
                let p = dirs[v];
                let pu = vec::normalize(p);
                let mut c = [0.0; 3];
                let ring = rings.ring(v);
                match (&geometry, use_stretch) {
                    (Some(g), true) => {
                        let inv = &g.inv_len[rings.start[v] as usize..rings.start[v + 1] as usize];
                        for (&w, &il) in ring.iter().zip(inv) {
                            let q = dirs[w as usize];
                            let q = if all_unit { q } else { vec::normalize(q) };
                            let weight = vec::norm(vec::sub(q, pu)) * il;
                            c = vec::add(c, vec::scale(q, weight));
                        }
                    }
                    _ => {
                        for &w in ring {
                            c = vec::add(c, vec::normalize(dirs[w as usize]));
                        }
                    }
                }
                let cn = vec::norm(c);
                if cn.is_nan() || cn <= 1e-12 {
                    return (v as u32, None, 0.0);
                }
                let target = vec::scale(c, 1.0 / cn);
                let step = vec::sub(target, pu);
                let mut lambda = omega;
                for _ in 0..=opts.max_halvings {
                    let q = vec::normalize(vec::add(pu, vec::scale(step, lambda)));
                    if q != p && rings.star_positive(v, q, &dirs) {
                        return (v as u32, Some(q), vec::norm(vec::sub(q, pu)));
                    }
                    lambda *= 0.5;
                }
                (v as u32, None, 0.0)
            };
            let moves: Vec<(u32, Option<Point3>, f64)> = if opts.parallel {
                class.par_iter().map(propose).collect()
            } else {
                class.iter().map(propose).collect()
            };
            for (v, q, m) in moves {
                match q {
                    Some(q) => {
                        dirs[v as usize] = q;
                        max_move = max_move.max(m);
                    }
                    None => report.rejected_moves += 1,
                }
            }
        }
        if recenter && !smoothing_phase && it % RECENTER_EVERY == 0 {
            let mut g = [0.0; 3];
            for &d in &dirs {
                g = vec::add(g, vec::normalize(d));
            }
            let mut g = vec::scale(g, 1.0 / n as f64);
            for _ in 0..=opts.max_halvings {
                if vec::norm(g).is_nan() || vec::norm(g) <= 1e-9 {
                    break;
                }
                let moved: Vec<Point3> = dirs
                    .par_iter()
                    .map(|&d| vec::normalize(vec::sub(vec::normalize(d), g)))
                    .collect();
                if moves_keep_embedding(&faces, &dirs, &moved) {
                    for (a, b) in dirs.iter().zip(&moved) {
                        max_move = max_move.max(vec::norm(vec::sub(*a, *b)));
                    }
                    dirs = moved;
                    report.recentered += 1;
                    break;
                }
                g = vec::scale(g, 0.5);
            }
        }
        it += 1;
        sweeps += 1;
        report.iterations = sweeps;
        report.last_max_move = max_move;
        progress(it, total);
        if smoothing_phase {
            continue;
        }
        if max_move < opts.tolerance {
            report.converged = true;
            it = opts.max_iterations; // go on with the smoothing sweeps, if any
            continue;
        }
        if let (Some(g), Some((best_log, _))) = (&geometry, &best) {
            if it % DISTORTION_CHECK_EVERY == 0 {
                let now = g.area_log(&dirs, false);
                let best_log = *best_log;
                if now < best_log {
                    if best_log - now >= opts.distortion_tolerance * best_log {
                        last_gain_check = it;
                    }
                    best = Some((now, dirs.clone()));
                }
                // Stop once two checks in a row brought less than the tolerance.
                if it - last_gain_check >= 2 * DISTORTION_CHECK_EVERY {
                    report.distortion_converged = true;
                    it = opts.max_iterations;
                }
            }
        }
    }
    if let Some((_, b)) = best.take() {
        dirs = b; // no smoothing sweeps ran: the best stretch state is the result
    }
    if let (Some(g), Some(start), Some(d0)) = (&geometry, start_log, start_dirs) {
        if g.area_log(&dirs, true) > start {
            dirs = d0;
            report.reverted = true;
        }
    }
    report.area_log_end = geometry.as_ref().map(|g| g.area_log(&dirs, true));
    let result = VertexData::from_vec(dirs);
    verify(topology, &result, "relaxed")?;
    *directions = result;
    Ok(report)
}
