//! Warping a sphere embedding until its feature vertices sit exactly on target directions
//! (thesis §2.4.3), while every intermediate state stays an embedding.
//!
//! One iteration:
//! 1. **Snap.** Each feature not yet placed is tried at its target, bitwise: accepted when
//!    every triangle around it is positively oriented there (exact). A single-vertex move
//!    is valid along its whole segment because the determinant is linear in the moving
//!    vertex, so the embedding survives. Placed features never move again.
//! 2. **Field step.** Every unplaced feature f turns toward its target about the axis
//!    pᶠ × qᶠ by αᶠ = min(θᶠ, step · rᶠ); other vertices follow with a compactly supported
//!    Wendland weight of their angular distance to pᶠ, of radius rᶠ below the distance to
//!    every other feature (so the field is smooth and leaves the other features alone).
//!    The corners of every triangle that the step leaves non-positive (exact) are then
//!    *held back* at their old directions, repeatedly, until no triangle is
//!    non-positive (this terminates: the old state is an embedding, so every such
//!    triangle has a moved corner). Rejecting the whole step instead lets one sliver
//!    anywhere in a field stall every feature, which is what stereo embeddings of real
//!    meshes do. The result is accepted only if it passes the exact [`check_sphere`]
//!    (every triangle positive, cover count 1: an embedding by definition); otherwise
//!    the step is halved, a bounded number of times.
//! 3. **Relax.** A few guarded relaxation sweeps of the non-feature vertices
//!    ([`relax_sphere`](crate::param::sphere::relax_sphere) with the features pinned) restore the triangles' shape.
//!
//! The number of iterations is bounded; when features remain unplaced the result is
//! [`AlignError::WarpDidNotConverge`] with how far it got (the input is left unchanged).
//!
//! **Order check.** Before warping, [`check_feature_order`] triangulates A's and B's
//! feature directions (convex hulls: spherical Delaunay triangulations) and rejects a
//! triangle of A's that appears mirrored in B's. This is a *policy*, not a theorem: on the
//! sphere any configuration of distinct points can be moved to any other by an
//! orientation-preserving homeomorphism, so a mirrored triple does not make alignment
//! impossible in principle; but it means the features must pass over each other's great
//! circles, which this warp (features moving along their own geodesics, fields that avoid
//! the other features) is not built to do, and it usually signals a wrong correspondence.
//! The true obstructions, checked as such by [`check_feature_triangles`], are a triangle
//! of B whose corners are all features and that is not counterclockwise at A's
//! positions, and an edge between two features with antipodal targets.
//!
//! (Layering: this reuses `param::sphere`'s guard and relaxation, an extension of the
//! DESIGN exception that lets `align` use `param`'s embedding check.)

use super::error::AlignError;
use super::features::FeaturePair;
use super::hull::convex_hull;
use super::rotation::angle;
use crate::embed::Rings;
use crate::embed::{check_sphere, EmbeddingDefect};
use crate::kernel::sphere::orient;
use crate::kernel::{vec, Point3, Sign};
use crate::mesh::Input;
use crate::mesh::{Topology, VertexData, VertexId};
use crate::param::sphere::{relax_sphere_embedded, RelaxOptions};

/// Options of [`warp_features`].
#[derive(Clone, Debug, PartialEq)]
pub struct WarpOptions {
    /// Upper bound on iterations (each: snap, one field step, relaxation).
    pub max_iterations: usize,
    /// Step of a feature per iteration as a fraction of its field radius.
    pub step: f64,
    /// Halvings of a rejected field step before the iteration gives up on it.
    pub max_halvings: u32,
    /// Guarded relaxation sweeps of the non-feature vertices after each field step.
    pub relax_sweeps: usize,
}

impl Default for WarpOptions {
    fn default() -> Self {
        WarpOptions {
            max_iterations: 400,
            step: 0.15,
            max_halvings: 8,
            relax_sweeps: 4,
        }
    }
}

/// What the warp did.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
pub struct WarpReport {
    /// Iterations run.
    pub iterations: usize,
    /// Features placed exactly.
    pub placed: usize,
    /// Field steps accepted.
    pub field_steps: usize,
    /// Field steps halved.
    pub halvings: usize,
    /// Iterations whose field step was rejected after every halving.
    pub stalled: usize,
    /// Vertices held back (left in place) in accepted field steps, summed.
    pub held_back: usize,
}

/// A feature of B and where it must go.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Target {
    /// The vertex of B.
    pub vertex: VertexId,
    /// Its target: A's stored direction, copied bitwise.
    pub direction: Point3,
    /// Its features-file line (for messages).
    pub line: usize,
}

impl Target {
    /// One target per pair: B's vertex, to go to A's direction of its partner.
    pub fn from_pairs(pairs: &[FeaturePair], a_dirs: &VertexData<Point3>) -> Vec<Target> {
        pairs
            .iter()
            .map(|p| Target {
                vertex: p.b,
                direction: a_dirs[p.a],
                line: p.line,
            })
            .collect()
    }
}

/// Rejects feature configurations whose order is reversed between A and B: a triangle of
/// A's feature triangulation (counterclockwise) that appears with the opposite orientation
/// in B's feature triangulation, i.e. B's features are locally a mirror image of A's. Both
/// triangulations are convex hulls of the (normalised) feature directions, the spherical
/// Delaunay triangulations; orientations are exact `orient` signs on the stored
/// directions. Requiring the mirrored triangle to be a Delaunay triangle of B too (rather
/// than just any reversed triple) keeps nearly collinear triples, whose orientation a
/// small difference between the embeddings can reverse, from being reported. With three
/// features, or all features on one plane, every triple is compared instead.
///
/// # Errors
/// [`AlignError::OrderMismatch`] naming the first offending triple.
pub fn check_feature_order(
    features: &[FeaturePair],
    a: &VertexData<Point3>,
    b: &VertexData<Point3>,
) -> Result<(), AlignError> {
    let n = features.len();
    if n < 3 {
        return Ok(());
    }
    let pa: Vec<Point3> = features.iter().map(|f| a[f.a]).collect();
    let pb: Vec<Point3> = features.iter().map(|f| b[f.b]).collect();
    let mismatch = |i: usize, j: usize, k: usize, sb: Sign| {
        let (fi, fj, fk) = (features[i], features[j], features[k]);
        AlignError::OrderMismatch {
            lines: [fi.line, fj.line, fk.line],
            a: [fi.a.0, fj.a.0, fk.a.0],
            b: [fi.b.0, fj.b.0, fk.b.0],
            b_sign: if sb == Sign::Zero {
                "collinear"
            } else {
                "clockwise"
            },
        }
    };
    // Counterclockwise Delaunay triangles of a feature set, as canonical rotations.
    let delaunay = |p: &[Point3]| -> Option<std::collections::HashSet<[usize; 3]>> {
        let unit: Vec<Point3> = p.iter().map(|&x| vec::normalize(x)).collect();
        let tris = convex_hull(&unit)?;
        Some(
            tris.into_iter()
                .map(|t| t.map(|v| v as usize))
                .filter(|t| orient(p[t[0]], p[t[1]], p[t[2]]) == Sign::Positive)
                .map(canonical)
                .collect(),
        )
    };
    match (delaunay(&pa), delaunay(&pb)) {
        (Some(ta), Some(tb)) => {
            let mut sorted: Vec<[usize; 3]> = ta.into_iter().collect();
            sorted.sort_unstable();
            for [i, j, k] in sorted {
                if tb.contains(&canonical([i, k, j])) {
                    return Err(mismatch(i, j, k, orient(pb[i], pb[j], pb[k])));
                }
            }
        }
        _ => {
            for i in 0..n {
                for j in i + 1..n {
                    for k in j + 1..n {
                        let (j, k) = match orient(pa[i], pa[j], pa[k]) {
                            Sign::Positive => (j, k),
                            Sign::Negative => (k, j),
                            Sign::Zero => continue,
                        };
                        let sb = orient(pb[i], pb[j], pb[k]);
                        if sb != Sign::Positive {
                            return Err(mismatch(i, j, k, sb));
                        }
                    }
                }
            }
        }
    }
    Ok(())
}

/// The rotation of a triangle that starts with its smallest index.
fn canonical(t: [usize; 3]) -> [usize; 3] {
    let m = (0..3).min_by_key(|&i| t[i]).unwrap_or(0);
    [t[m], t[(m + 1) % 3], t[(m + 2) % 3]]
}

/// The exact obstructions: every triangle of B with three feature corners must be
/// counterclockwise at the targets, and no edge of B may join two antipodal targets.
///
/// # Errors
/// [`AlignError::FeatureTriangleFlipped`], [`AlignError::AntipodalEdge`].
pub fn check_feature_triangles(topology: &Topology, targets: &[Target]) -> Result<(), AlignError> {
    let mut slot = vec![usize::MAX; topology.vertex_count()];
    for (i, t) in targets.iter().enumerate() {
        if let Some(s) = slot.get_mut(t.vertex.index()) {
            *s = i;
        }
    }
    let of = |v: VertexId| slot.get(v.index()).copied().filter(|&s| s != usize::MAX);
    for f in topology.faces() {
        let tri = topology.triangle(f);
        if let [Some(i), Some(j), Some(k)] = tri.map(of) {
            if orient(targets[i].direction, targets[j].direction, targets[k].direction) != Sign::Positive {
                return Err(AlignError::FeatureTriangleFlipped {
                    face: f,
                    lines: [targets[i].line, targets[j].line, targets[k].line],
                });
            }
        }
    }
    for e in topology.edges() {
        let h = e.halfedge();
        if let (Some(i), Some(j)) = (of(topology.origin(h)), of(topology.target(h))) {
            let (p, q) = (targets[i].direction, targets[j].direction);
            let antipodal = vec::cross(p, q) == [0.0; 3] && vec::dot(p, q) < 0.0;
            if antipodal {
                return Err(AlignError::AntipodalEdge {
                    lines: [targets[i].line, targets[j].line],
                });
            }
        }
    }
    Ok(())
}

/// Rodrigues: `x` turned about the unit `axis` by `angle`.
#[inline]
fn rotate(axis: Point3, angle: f64, x: Point3) -> Point3 {
    let (s, c) = angle.sin_cos();
    let kx = vec::cross(axis, x);
    let kd = vec::dot(axis, x);
    [
        x[0] * c + kx[0] * s + axis[0] * kd * (1.0 - c),
        x[1] * c + kx[1] * s + axis[1] * kd * (1.0 - c),
        x[2] * c + kx[2] * s + axis[2] * kd * (1.0 - c),
    ]
}

/// Wendland's C² weight on [0, 1]: 1 at 0, 0 with two vanishing derivatives at 1.
#[inline]
fn wendland(s: f64) -> f64 {
    if s >= 1.0 {
        0.0
    } else {
        let t = 1.0 - s;
        t * t * t * t * (4.0 * s + 1.0)
    }
}

/// A unit vector perpendicular to `p`.
fn perpendicular(p: Point3) -> Point3 {
    let e = if p[0].abs() <= p[1].abs() && p[0].abs() <= p[2].abs() {
        [1.0, 0.0, 0.0]
    } else if p[1].abs() <= p[2].abs() {
        [0.0, 1.0, 0.0]
    } else {
        [0.0, 0.0, 1.0]
    };
    vec::normalize(vec::cross(p, e))
}

/// One field step (see the module doc): feature `f` of `feats` turned by `alphas[f]`,
/// every other non-feature vertex by the Wendland-weighted sum of the features' turns.
fn field_step(cur: &[Point3], is_feature: &[bool], feats: &[Field], alphas: &[f64]) -> Vec<Point3> {
    let mut next = cur.to_vec();
    for (v, x) in next.iter_mut().enumerate() {
        if is_feature[v] {
            continue;
        }
        let xu = vec::normalize(*x);
        let mut d = [0.0; 3];
        let mut any = false;
        for (f, &alpha) in feats.iter().zip(alphas) {
            let w = f.weight(xu);
            if w > 0.0 && alpha > 0.0 {
                any = true;
                d = vec::add(d, vec::scale(vec::sub(rotate(f.axis, alpha, xu), xu), w));
            }
        }
        if any {
            *x = vec::normalize(vec::add(xu, d));
        }
    }
    for (f, &alpha) in feats.iter().zip(alphas) {
        next[f.vertex] = rotate(f.axis, alpha, f.p);
    }
    next
}

/// Indices of the faces that are not positively oriented (exact).
fn non_positive_faces(faces: &[[u32; 3]], dirs: &[Point3]) -> Vec<usize> {
    faces
        .iter()
        .enumerate()
        .filter(|(_, t)| {
            orient(dirs[t[0] as usize], dirs[t[1] as usize], dirs[t[2] as usize]) != Sign::Positive
        })
        .map(|(i, _)| i)
        .collect()
}

/// Puts back (to `cur`) the corners of every triangle that is not positive in `next`,
/// until none is; returns how many vertices were put back. Terminates: `cur` is an
/// embedding, so a non-positive triangle has a moved corner, and each round puts back at
/// least one.
fn hold_back(faces: &[[u32; 3]], cur: &[Point3], next: &mut [Point3]) -> usize {
    let mut held = 0;
    loop {
        let flipped = non_positive_faces(faces, next);
        if flipped.is_empty() {
            return held;
        }
        for f in flipped {
            for &v in &faces[f] {
                let v = v as usize;
                if next[v] != cur[v] {
                    next[v] = cur[v];
                    held += 1;
                }
            }
        }
    }
}

/// The field of one unplaced feature: it sits at `p` (unit) and turns about `axis` toward
/// its target, which is `theta` away; vertices within `radius` follow.
#[derive(Clone, Copy, Debug)]
struct Field {
    vertex: usize,
    p: Point3,
    axis: Point3,
    theta: f64,
    radius: f64,
}

impl Field {
    /// Wendland weight of the unit direction `x` (0 outside the radius).
    fn weight(&self, x: Point3) -> f64 {
        if vec::dot(x, self.p) <= self.radius.cos() {
            0.0
        } else {
            wendland(angle(x, self.p) / self.radius)
        }
    }
}

/// Moves the features of `dirs` (an embedding of `topology`) exactly onto their targets;
/// see the module doc. On success `dirs[t.vertex] == t.direction` bitwise for every
/// target. `progress(placed, total)` is called once per iteration.
///
/// # Errors
/// [`AlignError::WarpDidNotConverge`] (then `dirs` is unchanged);
/// [`AlignError::NotAnEmbedding`] if `dirs` is not an embedding to begin with.
///
/// # Complexity
/// Per iteration O(V · k) for the field of k features plus O(F) exact tests.
pub fn warp_features(
    topology: &Topology,
    dirs: &mut VertexData<Point3>,
    targets: &[Target],
    opts: &WarpOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<WarpReport, AlignError> {
    let n = topology.vertex_count();
    let bad = |defect: EmbeddingDefect| AlignError::NotAnEmbedding {
        mesh: Input::B,
        defect,
    };
    if dirs.len() != n {
        return Err(bad(EmbeddingDefect::CountMismatch {
            given: dirs.len(),
            vertices: n,
        }));
    }
    check_sphere(topology, dirs).map_err(bad)?;
    let rings = Rings::new(topology);
    let faces: Vec<[u32; 3]> = topology
        .faces()
        .map(|f| topology.triangle(f).map(|v| v.0))
        .collect();
    let mut is_feature = vec![false; n];
    for t in targets {
        if let Some(x) = is_feature.get_mut(t.vertex.index()) {
            *x = true;
        } else {
            return Err(AlignError::FeatureOutOfRange {
                vertex: t.vertex,
                count: n,
            });
        }
    }
    let mut cur: Vec<Point3> = dirs.values().to_vec();
    let mut placed = vec![false; targets.len()];
    let mut report = WarpReport::default();
    let relax_opts = RelaxOptions {
        max_iterations: opts.relax_sweeps,
        tolerance: 0.0,
        recenter: false,
        ..RelaxOptions::default()
    };
    for it in 0..opts.max_iterations {
        report.iterations = it + 1;
        // 1. Snap.
        for (i, t) in targets.iter().enumerate() {
            let v = t.vertex.index();
            if !placed[i] && (cur[v] == t.direction || rings.star_positive(v, t.direction, &cur)) {
                cur[v] = t.direction;
                placed[i] = true;
            }
        }
        report.placed = placed.iter().filter(|&&p| p).count();
        progress(report.placed, targets.len());
        if report.placed == targets.len() {
            *dirs = VertexData::from_vec(cur);
            return Ok(report);
        }
        // 2. Field step.
        let feats: Vec<Field> = targets
            .iter()
            .enumerate()
            .filter(|(i, _)| !placed[*i])
            .map(|(i, t)| {
                let v = t.vertex.index();
                let p = vec::normalize(cur[v]);
                let q = vec::normalize(t.direction);
                let theta = angle(p, q);
                let mut axis = vec::cross(p, q);
                axis = if vec::norm(axis) > 1e-300 {
                    vec::normalize(axis)
                } else {
                    perpendicular(p)
                };
                let mut r = std::f64::consts::FRAC_PI_2;
                for (j, u) in targets.iter().enumerate() {
                    if j != i {
                        r = r.min(0.8 * angle(p, vec::normalize(cur[u.vertex.index()])));
                    }
                }
                Field {
                    vertex: v,
                    p,
                    axis,
                    theta,
                    radius: r,
                }
            })
            .collect();
        // A step whose triangles flip somewhere is not thrown away: the corners of
        // the flipped triangles are held back (left where they are) until no triangle is
        // non-positive, so slivers stay put while healthy triangles around them absorb
        // the shear. Only a step that then fails the exact check (or moves nothing) is
        // halved.
        let mut scale = 1.0;
        let mut accepted = false;
        for _ in 0..=opts.max_halvings {
            let alphas: Vec<f64> = feats
                .iter()
                .map(|f| scale * f.theta.min(opts.step * f.radius))
                .collect();
            let mut next = field_step(&cur, &is_feature, &feats, &alphas);
            let held = hold_back(&faces, &cur, &mut next);
            if next != cur && check_sphere(topology, &VertexData::from_vec(next.clone())).is_ok() {
                cur = next;
                accepted = true;
                report.field_steps += 1;
                report.held_back += held;
                break;
            }
            report.halvings += 1;
            scale *= 0.5;
        }
        if !accepted {
            report.stalled += 1;
        }
        // 3. Relax the others.
        if opts.relax_sweeps > 0 {
            let mut d = VertexData::from_vec(cur);
            relax_sphere_embedded(topology, &mut d, &is_feature, &relax_opts, &mut |_, _| {})
                .map_err(AlignError::Relax)?;
            cur = d.into_vec();
        }
    }
    let (mut max_angle, mut worst_line) = (0.0, 0);
    for (i, t) in targets.iter().enumerate() {
        if !placed[i] {
            let a = angle(vec::normalize(cur[t.vertex.index()]), vec::normalize(t.direction));
            if a >= max_angle {
                max_angle = a;
                worst_line = t.line;
            }
        }
    }
    Err(AlignError::WarpDidNotConverge {
        iterations: report.iterations,
        placed: report.placed,
        total: targets.len(),
        max_angle,
        worst_line,
        layout: None,
    })
}
