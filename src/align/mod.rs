//! Feature alignment of sphere embeddings (thesis §2.4).
//!
//! Given sphere embeddings of meshes A and B and corresponding vertex pairs (a features
//! file, `features`), B's embedding is changed so that each of B's feature vertices has
//! *bitwise* the direction of its A partner, which lets the overlay merge them into one
//! vertex. Two steps:
//! 1. [`rotation`]: the proper rotation that aligns B's features to A's in least squares
//!    (Kabsch). Rotating rounds, so the rotated directions are accepted only if they pass
//!    the exact [`check_sphere`]; otherwise a fraction of the rotation is tried (down to
//!    none).
//! 2. [`layout`]: a patch layout built by construction: paths of B's edges between the
//!    features along a triangulation of A's features, each patch embedded by Tutte in
//!    the gnomonic image of its spherical triangle.
//! 3. [`warp`]: when the layout does not apply (fewer than four features, a feature with
//!    too few edges, no paths found in B's connectivity, rounding; the report says why),
//!    an iterative warp moves the features the rest of the way from the rotated state
//!    while every intermediate state stays an embedding, with a bounded number of
//!    iterations.
//!
//! 4. `refine` (only through [`align_refining`]): where the layout finds a feature with
//!    fewer edges in B than paths to send out, edges of its link are split and the layout
//!    is tried again, so B comes back finer (same shape) with the splits listed.
//!
//! Before either, the feature configuration is checked (order of features, triangles of
//! B made only of features); see [`warp`] for what those checks mean.

use crate::mesh::Input;
pub(crate) mod auto;
pub(crate) mod error;
pub(crate) mod features;
pub mod hull;
pub mod layout;
pub(crate) mod refine;
pub mod rotation;
pub mod warp;

pub use auto::{align_automatic, Automatic, AutomaticFailure, Candidate};
pub use error::AlignError;
pub use features::{parse_features, FeaturePair};
pub use layout::{Guide, LayoutFailure, LayoutOptions, LayoutReport};
pub use refine::Split;
pub use warp::{WarpOptions, WarpReport};

use crate::embed::{check_sphere, SphereEmbedding};
use crate::kernel::Point3;
use crate::mesh::{Topology, VertexData, VertexId};
use rotation::Rotation;
use warp::Target;

/// Options of [`align`].
#[derive(Clone, Debug, PartialEq)]
pub struct AlignOptions {
    /// Apply the best rotation before warping.
    pub rotate: bool,
    /// Run [`warp::check_feature_order`] (a policy check, see [`warp`]).
    pub check_order: bool,
    /// Try the patch [`layout`] before the warp (`None`: warp only).
    pub layout: Option<LayoutOptions>,
    /// Warp settings.
    pub warp: WarpOptions,
    /// Rounds of refinement [`align_refining`] may run (0: it is [`align`]); `align`
    /// itself never changes B's connectivity.
    pub max_refinements: usize,
}

impl Default for AlignOptions {
    fn default() -> Self {
        AlignOptions {
            rotate: true,
            check_order: true,
            layout: Some(LayoutOptions::default()),
            warp: WarpOptions::default(),
            max_refinements: MAX_REFINEMENTS,
        }
    }
}

/// Which construction placed the features.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Method {
    /// The patch [`layout`].
    Layout,
    /// The iterative [`warp`].
    Warp,
}

/// What [`align`] did.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct AlignReport {
    /// Number of feature pairs.
    pub features: usize,
    /// The least-squares rotation (row-major).
    pub rotation: Rotation,
    /// Fraction of that rotation applied (1 unless rounding would have flipped a
    /// triangle).
    pub rotation_fraction: f64,
    /// RMS angle (radians) between A's and B's features before anything.
    pub rms_angle_before: f64,
    /// RMS angle after the rotation.
    pub rms_angle_rotated: f64,
    /// Features placed bitwise on their targets (all of them on success).
    pub placed: usize,
    /// Which construction produced the result.
    pub method: Method,
    /// The layout, when it produced the result.
    pub layout: Option<LayoutReport>,
    /// Why the layout was not used, when it was tried and the warp ran instead.
    pub layout_failure: Option<LayoutFailure>,
    /// The warp, when it ran.
    pub warp: Option<WarpReport>,
}

/// Aligns B's sphere embedding to A's at the given features; returns B's new directions.
///
/// # Errors
/// [`AlignError::NotAnEmbedding`] if either input is not a sphere embedding;
/// [`AlignError::IndexOutOfRange`] / [`AlignError::DuplicateVertex`] for bad pairs made in
/// code; [`AlignError::OrderMismatch`], [`AlignError::FeatureTriangleFlipped`],
/// [`AlignError::AntipodalEdge`] for configurations the warp cannot (or will not) match;
/// [`AlignError::WarpDidNotConverge`] (naming why the layout was not used).
pub fn align(
    a_topology: &Topology,
    a_dirs: &VertexData<Point3>,
    b_topology: &Topology,
    b_dirs: &VertexData<Point3>,
    pairs: &[FeaturePair],
    opts: &AlignOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<(VertexData<Point3>, AlignReport), AlignError> {
    for (mesh, topo, dirs) in [(Input::A, a_topology, a_dirs), (Input::B, b_topology, b_dirs)] {
        check_sphere(topo, dirs).map_err(|defect| AlignError::NotAnEmbedding { mesh, defect })?;
    }
    align_embedded(a_dirs, b_topology, b_dirs, pairs, opts, progress)
}

/// [`align`] of inputs known to be sphere embeddings (checked by the caller or carried
/// as [`SphereEmbedding`]s); only the result is checked.
fn align_embedded(
    a_dirs: &VertexData<Point3>,
    b_topology: &Topology,
    b_dirs: &VertexData<Point3>,
    pairs: &[FeaturePair],
    opts: &AlignOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<(VertexData<Point3>, AlignReport), AlignError> {
    validate_pairs(pairs, a_dirs.len(), b_dirs.len())?;
    if opts.check_order {
        warp::check_feature_order(pairs, a_dirs, b_dirs)?;
    }
    let targets = Target::from_pairs(pairs, a_dirs);
    warp::check_feature_triangles(b_topology, &targets)?;

    let fa: Vec<Point3> = pairs.iter().map(|p| a_dirs[p.a]).collect();
    let fb: Vec<Point3> = pairs.iter().map(|p| b_dirs[p.b]).collect();
    let rms_angle_before = rotation::rms_angle(&norm_all(&fa), &norm_all(&fb));
    let r = if opts.rotate {
        rotation::best_rotation(&fa, &fb)
    } else {
        rotation::IDENTITY
    };
    let mut dirs = b_dirs.clone();
    let mut rotation_fraction = 0.0;
    if opts.rotate && !pairs.is_empty() {
        for s in [1.0, 0.5, 0.25, 0.125] {
            let rs = if s == 1.0 { r } else { rotation::fraction(&r, s) };
            let moved: VertexData<Point3> = b_dirs.map(|&p| rotation::apply(&rs, p));
            if check_sphere(b_topology, &moved).is_ok() {
                dirs = moved;
                rotation_fraction = s;
                break;
            }
        }
    }
    let fb_rot: Vec<Point3> = pairs.iter().map(|p| dirs[p.b]).collect();
    let rms_angle_rotated = rotation::rms_angle(&norm_all(&fa), &norm_all(&fb_rot));
    let tried = opts
        .layout
        .as_ref()
        .map(|lo| layout::layout(b_topology, &dirs, &targets, lo));
    let (method, layout, layout_failure, warp) = match tried {
        Some(Ok((laid, report))) => {
            dirs = laid;
            progress(targets.len(), targets.len());
            (Method::Layout, Some(report), None, None)
        }
        tried => {
            let failure = tried.and_then(|t| t.err());
            let warp = warp::warp_features(b_topology, &mut dirs, &targets, &opts.warp, progress).map_err(
                |mut e| {
                    if let AlignError::WarpDidNotConverge { layout, .. } = &mut e {
                        *layout = failure;
                    }
                    e
                },
            )?;
            (Method::Warp, None, failure, Some(warp))
        }
    };
    // Every step kept the embedding and said so by an exact check of its own: the
    // rotation (tried fraction by fraction), the layout's plan and its guarded relaxation,
    // each accepted warp step and sweep. So the result needs no check of its own.
    debug_assert_eq!(check_sphere(b_topology, &dirs), Ok(()));
    let placed = targets.iter().filter(|t| dirs[t.vertex] == t.direction).count();
    Ok((
        dirs,
        AlignReport {
            features: pairs.len(),
            rotation: r,
            rotation_fraction,
            rms_angle_before,
            rms_angle_rotated,
            placed,
            method,
            layout,
            layout_failure,
            warp,
        },
    ))
}

/// B as [`align_refining`] returns it: possibly finer than the input, with the aligned
/// directions.
#[derive(Clone, Debug, PartialEq)]
pub struct Refined {
    /// B's topology (the input's, or the input's with `splits` applied: old vertex ids
    /// kept, new ones appended) with the aligned directions, checked.
    pub embedding: SphereEmbedding,
    /// The edges split, in order; [`Split::midpoints`] carries B's 3-D positions over.
    pub splits: Vec<Split>,
}

/// Default [`AlignOptions::max_refinements`] (each round makes one feature less crowded).
pub const MAX_REFINEMENTS: usize = 16;

/// [`align`], but where the patch layout stops at a feature with too few edges in B
/// ([`LayoutFailure::CrowdedFeature`]), edges of that feature's link are split
/// (`refine::split_link_edges`) and the layout is tried again, up to
/// [`AlignOptions::max_refinements`] times. The layout is probed without the warp; the last attempt
/// runs with `opts` as given, so the result (or error) is [`align`]'s on the refined B.
///
/// The inputs arrive checked, as [`SphereEmbedding`]s, and are not checked again; only
/// each construction's result is.
///
/// # Errors
/// As [`align`], except [`AlignError::NotAnEmbedding`] for the inputs.
pub fn align_refining(
    a: &SphereEmbedding,
    b: &SphereEmbedding,
    pairs: &[FeaturePair],
    opts: &AlignOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<(Refined, AlignReport), AlignError> {
    let a_dirs = a.directions();
    let (mut topology, mut dirs, mut splits) = (b.topology().clone(), b.directions().clone(), Vec::new());
    let probe = AlignOptions {
        warp: WarpOptions {
            max_iterations: 0,
            ..opts.warp.clone()
        },
        ..opts.clone()
    };
    for _ in 0..opts.max_refinements {
        if opts.layout.is_none() {
            break;
        }
        match align_embedded(a_dirs, &topology, &dirs, pairs, &probe, &mut |_, _| {}) {
            Ok((directions, report)) if report.method == Method::Layout => {
                progress(pairs.len(), pairs.len());
                let refined = Refined {
                    embedding: SphereEmbedding::trusted(topology, directions),
                    splits,
                };
                return Ok((refined, report));
            }
            Err(AlignError::WarpDidNotConverge {
                layout:
                    Some(LayoutFailure::CrowdedFeature {
                        vertex,
                        degree,
                        needed,
                        ..
                    }),
                ..
            }) if needed > degree => {
                let split = refine::split_link_edges(&topology, &dirs, VertexId(vertex), needed - degree);
                let Some((t, d, s)) = split else { break };
                (topology, dirs) = (t, d);
                splits.extend(s);
            }
            _ => break,
        }
    }
    let (directions, report) = align_embedded(a_dirs, &topology, &dirs, pairs, opts, progress)?;
    let refined = Refined {
        embedding: SphereEmbedding::trusted(topology, directions),
        splits,
    };
    Ok((refined, report))
}

fn norm_all(p: &[Point3]) -> Vec<Point3> {
    p.iter().map(|&x| crate::kernel::vec::normalize(x)).collect()
}

/// Range and uniqueness of pairs made in code (the parser checks the same).
fn validate_pairs(pairs: &[FeaturePair], a_count: usize, b_count: usize) -> Result<(), AlignError> {
    let mut first_a = std::collections::HashMap::new();
    let mut first_b = std::collections::HashMap::new();
    for p in pairs {
        for (mesh, v, count, seen) in [
            (Input::A, p.a, a_count, &mut first_a),
            (Input::B, p.b, b_count, &mut first_b),
        ] {
            if v.index() >= count {
                return Err(AlignError::IndexOutOfRange {
                    line: p.line,
                    mesh,
                    index: u64::from(v.0),
                    count,
                });
            }
            if let Some(&first_line) = seen.get(&v) {
                return Err(AlignError::DuplicateVertex {
                    line: p.line,
                    first_line,
                    mesh,
                    vertex: v.0,
                });
            }
            seen.insert(v, p.line);
        }
    }
    Ok(())
}
