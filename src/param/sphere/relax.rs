//! `relax`: Alexa's relaxation on the sphere, guarded so that every accepted move keeps the
//! embedding an embedding; the vertex rings and the exact move guards it rests on.

use rayon::prelude::*;

use super::{require_sphere, verify, SphereError};
use crate::embed::moves::moves_keep_embedding;
use crate::embed::{check_sphere, Rings};
use crate::kernel::{vec, Point3};
use crate::mesh::{Topology, VertexData};
use crate::param::distortion::log_ratio;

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
    /// [`Distortion::area_log`](crate::param::distortion::Distortion::area_log)) improved by less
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

/// [`relax_sphere`] from directions known to be an embedding (not checked again).
pub(crate) fn relax_sphere_embedded(
    topology: &Topology,
    directions: &mut VertexData<Point3>,
    pinned: &[bool],
    opts: &RelaxOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<RelaxReport, SphereError> {
    relax_embedded(topology, None, directions, pinned, opts, progress)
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
        let n = rings.vertex_count();
        let mut inv_len = Vec::with_capacity(rings.slot_count());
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
    /// sphere over its share of the surface (as in [`crate::param::distortion`]). `exact`: the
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
/// [`simultaneous_move_keeps_embedding`](crate::embed::simultaneous_move_keeps_embedding). With `positions` the mean area distortion is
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
    relax(
        topology,
        positions,
        directions,
        pinned,
        opts,
        progress,
        Start::Unchecked,
    )
}

/// [`relax_sphere_with`] from directions the caller has just checked (or built by steps
/// that keep an embedding): the start is not checked again.
pub(crate) fn relax_embedded(
    topology: &Topology,
    positions: Option<&VertexData<Point3>>,
    directions: &mut VertexData<Point3>,
    pinned: &[bool],
    opts: &RelaxOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<RelaxReport, SphereError> {
    debug_assert_eq!(check_sphere(topology, directions), Ok(()));
    relax(
        topology,
        positions,
        directions,
        pinned,
        opts,
        progress,
        Start::Embedding,
    )
}

/// Whether the relaxation's start is known to be an embedding.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Start {
    Unchecked,
    Embedding,
}

fn relax(
    topology: &Topology,
    positions: Option<&VertexData<Point3>>,
    directions: &mut VertexData<Point3>,
    pinned: &[bool],
    opts: &RelaxOptions,
    progress: &mut dyn FnMut(usize, usize),
    start: Start,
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
    if start == Start::Unchecked {
        require_sphere(topology)?;
        check_sphere(topology, directions).map_err(SphereError::InvalidStart)?;
    }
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
                        let inv = &g.inv_len[rings.slots(v)];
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
