//! Feature alignment by construction: a patch layout (after Praun, Sweldens and Schröder,
//! "Consistent mesh parameterizations", 2001), tried before the iterative [`super::warp`].
//!
//! Why: the warp moves features by small guarded steps, and on real meshes whose features
//! must travel far (or sit a few edges apart on B's sphere) those steps flip triangles of
//! the features' own stars and stall. The layout builds the result in one go instead:
//! 1. `corners`: T, a triangulation of A's feature directions that is an exact sphere
//!    embedding (every triangle positive by [`orient`](crate::kernel::sphere::orient),
//!    cover count 1), so each of its spherical triangles is less than a hemisphere and
//!    they tile the sphere. It starts as the convex hull; when the features leave part
//!    of the sphere uncovered (all in one hemisphere, as axis-extreme vertices of
//!    `stereo` embeddings are), auxiliary corners are added there, each at a free vertex
//!    of B. Edges are then flipped (where A allows) so that no feature needs more paths
//!    than it has edges in B, and so that as many triangles as possible also turn the
//!    right way at B's corners: then T's arcs drawn on B's sphere hardly cross, and
//!    paths along them hardly compete.
//! 2. `trace_paths`: for every edge of T a path of B's edges between its corners,
//!    vertex-disjoint from the others, through no other corner, leaving and entering its
//!    corners between the right neighbouring paths (so the cyclic order around each
//!    corner is T's), with room left there for the paths still to come. Dijkstra on B's
//!    edge graph, lengths the angles between B's directions (pulled toward A's features
//!    by a least-squares linear map, or, when that fails, by a smooth interpolant that
//!    puts each feature on its target, or part of the way toward it; only as guidance),
//!    longer next to traced paths; a
//!    spanning tree of T first, then the edges that close faces; on failure the failing
//!    edge goes first and tracing restarts. A path meets its own corners only with its
//!    end edges and has no chords, so no patch gets a *dividing edge* (an edge of B
//!    joining two vertices of one side), which would make the Tutte solve degenerate.
//! 3. `patches`: B's faces between the paths, one disk per triangle of T, bounded by
//!    exactly its three paths (checked).
//! 4. `place`: corners go to their targets (features bitwise), path vertices onto the
//!    great arcs between them (spaced by the path's angle fractions), and each patch's
//!    interior by a Tutte embedding in the gnomonic image of its triangle (great arcs map
//!    to straight segments, so the boundary is a convex triangle), mapped back.
//!
//! B's connectivity is never changed, so when no such paths are found (B too coarse
//! around a feature, B's features adjacent where T forbids it, or an arrangement of B's
//! features far from A's, e.g. mirrored, where the paths must wind around each other)
//! the layout fails with a [`LayoutFailure`] and [`super::align`] falls back to the warp.
//! The result is accepted only if it passes the exact [`check_sphere`]; then a few
//! guarded relaxation sweeps with the features pinned improve the triangles' shapes.
//!
//! Each step has its own file (`corners`, `paths`, `patches`, `place`), the guides theirs
//! (`guide`); this one drives them.

mod corners;
mod guide;
mod patches;
mod paths;
mod place;

pub use corners::{Corners, FeatureGraph};
pub use guide::{Guide, PARTIAL_GUIDES};
pub use patches::Patch;
pub use paths::{Path, MAX_ATTEMPTS};

use super::warp::Target;
use crate::embed::{check_sphere, flipped_faces_sphere};
use crate::kernel::{vec, Point3};
use crate::mesh::{Topology, VertexData};
use crate::param::sphere::{relax_sphere_embedded, RelaxOptions};
use corners::corners;
use guide::{guide_map, interpolating_guide};
use patches::patches;
use paths::trace_paths;
use place::place;

/// Options of [`layout`].
#[derive(Clone, Debug, PartialEq)]
pub struct LayoutOptions {
    /// Guarded relaxation sweeps of the non-feature vertices after the layout (0: none).
    pub relax_sweeps: usize,
}

impl Default for LayoutOptions {
    fn default() -> Self {
        LayoutOptions { relax_sweeps: 10 }
    }
}

/// What [`layout`] did.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct LayoutReport {
    /// Corners added to the features (see `corners`).
    pub auxiliary_corners: usize,
    /// Paths traced (edges of T).
    pub paths: usize,
    /// Patches (triangles of T).
    pub patches: usize,
    /// Vertices of B on paths, features excluded.
    pub path_vertices: usize,
    /// Vertices of B placed by a Tutte solve (patch interiors).
    pub interior_vertices: usize,
    /// Relaxation sweeps run after the layout.
    pub relax_sweeps: usize,
    /// The guide under which the paths were found (see [`plan`]).
    pub guide: Guide,
}

/// Why the layout did not apply or failed. Lines are the features file's; line 0 is an
/// auxiliary corner (see `corners`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, thiserror::Error)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum LayoutFailure {
    /// The targets or directions do not fit B (a vertex out of range or used twice, a
    /// direction count other than B's vertex count).
    #[error("the targets or directions do not fit mesh B")]
    BadInput,
    /// Fewer than four features: no triangulation of the sphere.
    #[error("{features} features, the layout needs at least 4")]
    TooFewFeatures {
        /// Number of features.
        features: usize,
    },
    /// The hull of A's features is not an exact sphere embedding (the origin is not
    /// strictly inside it, a feature is not a hull corner, or a triangle is degenerate).
    #[error("the convex hull of A's features does not triangulate the sphere")]
    DegenerateHull,
    /// A feature with fewer edges in B than neighbours in T (after flips): its paths
    /// cannot all leave it.
    #[error("the feature on line {line} has {degree} edges in B but needs {needed}")]
    CrowdedFeature {
        /// Its line.
        line: usize,
        /// Its vertex of B (lines need not be distinct in pairs made in code).
        vertex: u32,
        /// Its degree in B.
        degree: usize,
        /// Its degree in T.
        needed: usize,
    },
    /// Two features joined by an edge of B whose targets are not joined in T: the edge
    /// would cross T's paths.
    #[error("features on lines {lines:?} are adjacent in B but not neighbours in the feature triangulation")]
    AdjacentNotInT {
        /// The two features' lines.
        lines: [usize; 2],
    },
    /// No path of B between two features that respects the paths already traced.
    #[error("no path in B between the corners on lines {lines:?} (0: auxiliary) in the required order")]
    NoPath {
        /// The two features' lines.
        lines: [usize; 2],
    },
    /// A given path is not made of B's edges.
    #[error("the path between the corners on lines {lines:?} is not made of edges of B")]
    NotAPath {
        /// The two features' lines.
        lines: [usize; 2],
    },
    /// The paths do not cut B into one disk per triangle of T.
    #[error("the paths do not cut B into a disk for the triangle of corners on lines {lines:?}")]
    BadPatch {
        /// The triangle's features' lines.
        lines: [usize; 3],
    },
    /// An edge of B joins two vertices of the same side of a patch.
    #[error("an edge of B joins two vertices of the path between the corners on lines {lines:?}")]
    DividingEdge {
        /// The side's features' lines.
        lines: [usize; 2],
    },
    /// The Tutte solve of a patch failed.
    #[error("the Tutte solve of the patch of the corners on lines {lines:?} failed")]
    Solve {
        /// The triangle's features' lines.
        lines: [usize; 3],
    },
    /// The constructed directions are not an exact sphere embedding (rounding in
    /// slivers).
    #[error("the layout is not an exact embedding ({flipped} triangles not positive)")]
    NotAnEmbedding {
        /// Triangles not positively oriented (0: the cover count failed).
        flipped: usize,
    },
}

/// [`LayoutFailure::BadInput`] unless `dirs` has one direction per vertex of B and the
/// targets are distinct vertices of B.
fn check_input(
    topology: &Topology,
    dirs: &VertexData<Point3>,
    targets: &[Target],
) -> Result<(), LayoutFailure> {
    let n = topology.vertex_count();
    let mut seen = vec![false; n];
    for t in targets {
        match seen.get_mut(t.vertex.index()) {
            Some(s) if !*s => *s = true,
            _ => return Err(LayoutFailure::BadInput),
        }
    }
    if dirs.len() != n {
        return Err(LayoutFailure::BadInput);
    }
    Ok(())
}

/// A constructed layout, before relaxation.
#[derive(Clone, Debug, PartialEq)]
pub struct Plan {
    /// The corners and T.
    pub corners: Corners,
    /// One path per edge of T, indexed like its edges.
    pub paths: Vec<Path>,
    /// One patch per triangle of T.
    pub patches: Vec<Patch>,
    /// B's new directions: an exact sphere embedding with the features bitwise on
    /// their targets.
    pub directions: VertexData<Point3>,
    /// Vertices placed by a Tutte solve.
    pub interior_vertices: usize,
    /// The guide the paths were measured in.
    pub guide: Guide,
}

/// Steps 1 to 4 of the module doc, checked exactly: first with B's directions `dirs`
/// pulled toward A's feature arrangement by the least-squares linear map (when it
/// preserves orientation), then, if that fails, with `dirs` as they are, and last with
/// the interpolating guide, which puts every feature on its target (for features that
/// travel far and in different directions), and with `dirs` moved part of the way toward
/// it ([`PARTIAL_GUIDES`]).
///
/// # Errors
/// The first attempt's [`LayoutFailure`].
///
/// # Complexity
/// Up to five constructions; one that fails costs at most [`MAX_ATTEMPTS`] tracings.
pub fn plan(
    topology: &Topology,
    dirs: &VertexData<Point3>,
    targets: &[Target],
) -> Result<Plan, LayoutFailure> {
    check_input(topology, dirs, targets)?;
    let from: Vec<Point3> = targets.iter().map(|t| dirs[t.vertex]).collect();
    let to: Vec<Point3> = targets.iter().map(|t| t.direction).collect();
    let mut guides = Vec::with_capacity(3 + PARTIAL_GUIDES.len());
    if let Some(m) = guide_map(&from, &to) {
        let fit = dirs.map(|&p| vec::normalize([vec::dot(m[0], p), vec::dot(m[1], p), vec::dot(m[2], p)]));
        guides.push((Guide::LinearFit, fit));
    }
    guides.push((Guide::Own, dirs.clone()));
    if let Some(g) = interpolating_guide(dirs, &from, &to) {
        // Part of the way there too: which guide lets every path through depends on B's
        // finer geometry (measured on the shared meshes: each of these adds pairs the
        // others miss), and a failed one costs only its tracing.
        let partial: Vec<(Guide, VertexData<Point3>)> = PARTIAL_GUIDES
            .iter()
            .map(|&t| {
                let mix = dirs.values().iter().zip(g.values());
                let moved = mix.map(|(&d, &x)| {
                    vec::normalize(vec::add(vec::scale(vec::normalize(d), 1.0 - t), vec::scale(x, t)))
                });
                (
                    Guide::TowardInterpolant { t },
                    VertexData::from_vec(moved.collect()),
                )
            })
            .collect();
        guides.push((Guide::Interpolant, g));
        guides.extend(partial);
    }
    let mut first_failure = None;
    for (kind, guide) in &guides {
        match construct(topology, guide, *kind, targets) {
            Ok(plan) => return Ok(plan),
            Err(e) => {
                first_failure.get_or_insert(e);
            }
        }
    }
    Err(first_failure.unwrap_or(LayoutFailure::DegenerateHull))
}

/// The steps with `guide` (of the given kind) as B's geometry.
fn construct(
    topology: &Topology,
    guide: &VertexData<Point3>,
    kind: Guide,
    targets: &[Target],
) -> Result<Plan, LayoutFailure> {
    let corners = corners(topology, guide, targets)?;
    let paths = trace_paths(topology, guide, &corners.targets, &corners.graph)?;
    let patches = patches(topology, &corners.targets, &corners.graph, &paths)?;
    let (directions, interior_vertices) = place(topology, guide, &corners.targets, &paths, &patches)?;
    if check_sphere(topology, &directions).is_err() {
        let flipped = flipped_faces_sphere(topology, &directions).len();
        return Err(LayoutFailure::NotAnEmbedding { flipped });
    }
    Ok(Plan {
        corners,
        paths,
        patches,
        directions,
        interior_vertices,
        guide: kind,
    })
}

/// Lays B out on T (see the module doc): [`plan`], then a few guarded relaxation sweeps
/// with the features pinned. Returns B's new directions, every target vertex bitwise at
/// its target and the whole an exact sphere embedding.
///
/// # Errors
/// A [`LayoutFailure`] naming why the layout does not apply (the caller keeps `dirs`
/// for its fallback).
pub fn layout(
    topology: &Topology,
    dirs: &VertexData<Point3>,
    targets: &[Target],
    opts: &LayoutOptions,
) -> Result<(VertexData<Point3>, LayoutReport), LayoutFailure> {
    let plan = plan(topology, dirs, targets)?;
    let mut out = plan.directions;
    let mut report = LayoutReport {
        auxiliary_corners: plan.corners.targets.len() - targets.len(),
        paths: plan.paths.len(),
        patches: plan.patches.len(),
        path_vertices: plan.paths.iter().map(|p| p.vertices.len() - 2).sum(),
        interior_vertices: plan.interior_vertices,
        relax_sweeps: 0,
        guide: plan.guide,
    };
    if opts.relax_sweeps > 0 {
        let mut pinned = vec![false; topology.vertex_count()];
        for t in targets {
            pinned[t.vertex.index()] = true;
        }
        let relax_opts = RelaxOptions {
            max_iterations: opts.relax_sweeps,
            tolerance: 0.0,
            recenter: false,
            ..RelaxOptions::default()
        };
        let mut relaxed = out.clone();
        if let Ok(r) = relax_sphere_embedded(topology, &mut relaxed, &pinned, &relax_opts, &mut |_, _| {}) {
            // Pinned vertices never move; the relaxation verified the embedding.
            out = relaxed;
            report.relax_sweeps = r.iterations;
        }
    }
    debug_assert!(targets.iter().all(|t| out[t.vertex] == t.direction));
    Ok((out, report))
}
