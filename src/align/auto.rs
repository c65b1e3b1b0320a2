//! Automatic correspondence (thesis 2.4.2): the principal axes of both shapes are
//! matched, each proper rotation that takes B's axes onto A's is a candidate, and the
//! candidates' axis-extreme vertices become feature pairs.
//!
//! This lives in `align` (not in the morph) because every driver that aligns closed
//! meshes uses it: the two-mesh morph and the many-base remesh (`crate::remesh`).
//!
//! A shape's principal axes are the eigenvectors of its vertices' covariance, ordered by
//! decreasing variance and made right-handed. Their signs are arbitrary, and two shapes
//! need not order their axes alike (a cow is longer than high, a standing figure higher
//! than long), so every proper rotation that maps axes onto axes is tried: 24 of them
//! (6 orders × 4 sign patterns of determinant +1). Each pairs the six extreme vertices of
//! A (largest and smallest coordinate along each axis) with B's extremes along the matched
//! axes. A pair whose feature triangle turns the other way on B's sphere than on A's
//! cannot be aligned; such pairs are dropped (the one named by the exact order check,
//! until the rest agree). Candidates are ranked by how many pairs they keep, then by how
//! far apart their pairs are on the sphere after the best rotation of B's embedding onto
//! A's (the RMS angle the layout or warp must still close); [`align_automatic`] tries
//! them in that order.

use nalgebra::{Matrix3, SymmetricEigen, Vector3};

use crate::align::warp::check_feature_order;
use crate::align::{
    align_refining, rotation, AlignError, AlignOptions, AlignReport, FeaturePair, Refined, WarpOptions,
};
use crate::embed::SphereEmbedding;
use crate::kernel::Point3;
use crate::mesh::{VertexData, VertexId};

/// One candidate correspondence.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct Candidate {
    /// For A's axis k, the axis of B matched with it.
    pub axes: [usize; 3],
    /// The signs of B's matched axes (the rotation is proper).
    pub signs: [i8; 3],
    /// Pairs dropped because their order disagreed between the embeddings.
    pub dropped: usize,
    /// The feature pairs (duplicates removed: a vertex extreme along two axes is used once).
    #[serde(skip)]
    pub pairs: Vec<FeaturePair>,
    /// RMS angle (radians) between A's features and B's after the best rotation of B's
    /// embedding.
    pub rms_angle: f64,
}

/// Principal axes of `points` as the columns of a right-handed orthonormal matrix, by
/// decreasing variance, and the centroid.
pub fn principal_axes(points: &[Point3]) -> (Matrix3<f64>, Vector3<f64>) {
    let n = points.len().max(1) as f64;
    let c = points
        .iter()
        .fold(Vector3::zeros(), |acc, p| acc + Vector3::from(*p))
        / n;
    let cov = points.iter().fold(Matrix3::zeros(), |acc, p| {
        let d = Vector3::from(*p) - c;
        acc + d * d.transpose()
    });
    let eig = SymmetricEigen::new(cov);
    let mut order = [0usize, 1, 2];
    order.sort_by(|&i, &j| eig.eigenvalues[j].total_cmp(&eig.eigenvalues[i]));
    let e0 = eig.eigenvectors.column(order[0]).into_owned();
    let e1 = eig.eigenvectors.column(order[1]).into_owned();
    (Matrix3::from_columns(&[e0, e1, e0.cross(&e1)]), c)
}

/// The vertices with the largest and smallest coordinate along column `order[k]` of
/// `axes` (scaled by `signs[k]`), for k = 0, 1, 2, as `[max₀, min₀, max₁, min₁, max₂, min₂]`; ties go to the smaller id.
fn extremes(
    points: &[Point3],
    axes: &Matrix3<f64>,
    c: &Vector3<f64>,
    order: [usize; 3],
    signs: [i8; 3],
) -> [VertexId; 6] {
    let mut out = [VertexId(0); 6];
    for k in 0..3 {
        let axis = axes.column(order[k]) * f64::from(signs[k]);
        let (mut hi, mut lo) = ((f64::NEG_INFINITY, 0usize), (f64::INFINITY, 0usize));
        for (i, p) in points.iter().enumerate() {
            let s = (Vector3::from(*p) - c).dot(&axis);
            if s > hi.0 {
                hi = (s, i);
            }
            if s < lo.0 {
                lo = (s, i);
            }
        }
        out[2 * k] = VertexId(hi.1 as u32);
        out[2 * k + 1] = VertexId(lo.1 as u32);
    }
    out
}

/// The proper rotations that map axes onto axes: an order of B's axes and their signs.
fn axis_rotations() -> Vec<([usize; 3], [i8; 3])> {
    let orders = [[0, 1, 2], [1, 2, 0], [2, 0, 1], [0, 2, 1], [2, 1, 0], [1, 0, 2]];
    let mut out = Vec::new();
    for (i, order) in orders.into_iter().enumerate() {
        // The first three orders are even permutations, the last three odd.
        let parity: i8 = if i < 3 { 1 } else { -1 };
        for s0 in [1i8, -1] {
            for s1 in [1i8, -1] {
                out.push((order, [s0, s1, parity * s0 * s1]));
            }
        }
    }
    out
}

/// Drops pairs until the exact order check agrees: each time, of the triple it names, the
/// pair whose removal lets the check pass, or else the triple's last.
fn order_consistent(
    mut pairs: Vec<FeaturePair>,
    a_dirs: &VertexData<Point3>,
    b_dirs: &VertexData<Point3>,
) -> (Vec<FeaturePair>, usize) {
    let mut dropped = 0;
    while let Err(AlignError::OrderMismatch { a, .. }) = check_feature_order(&pairs, a_dirs, b_dirs) {
        let without = |v: u32| -> Vec<FeaturePair> { pairs.iter().copied().filter(|p| p.a.0 != v).collect() };
        let pick = a
            .iter()
            .copied()
            .find(|&v| check_feature_order(&without(v), a_dirs, b_dirs).is_ok())
            .unwrap_or(a[2]);
        pairs = without(pick);
        dropped += 1;
    }
    (pairs, dropped)
}

/// The 24 candidates for meshes with 3-D positions `a`, `b` and sphere embeddings
/// `a_dirs`, `b_dirs`, best first.
pub fn candidates(
    a: &[Point3],
    b: &[Point3],
    a_dirs: &VertexData<Point3>,
    b_dirs: &VertexData<Point3>,
) -> Vec<Candidate> {
    let (axes_a, ca) = principal_axes(a);
    let (axes_b, cb) = principal_axes(b);
    let fa = extremes(a, &axes_a, &ca, [0, 1, 2], [1, 1, 1]);
    let mut out: Vec<Candidate> = axis_rotations()
        .into_iter()
        .map(|(axes, signs)| {
            let fb = extremes(b, &axes_b, &cb, axes, signs);
            let mut pairs: Vec<FeaturePair> = Vec::new();
            for (&va, &vb) in fa.iter().zip(&fb) {
                if pairs.iter().all(|p| p.a != va && p.b != vb) {
                    pairs.push(FeaturePair {
                        line: pairs.len() + 1,
                        a: va,
                        b: vb,
                    });
                }
            }
            let (pairs, dropped) = order_consistent(pairs, a_dirs, b_dirs);
            let da: Vec<Point3> = pairs.iter().map(|p| unit(a_dirs[p.a])).collect();
            let db: Vec<Point3> = pairs.iter().map(|p| unit(b_dirs[p.b])).collect();
            let r = rotation::best_rotation(&da, &db);
            let turned: Vec<Point3> = db.iter().map(|&d| rotation::apply(&r, d)).collect();
            Candidate {
                axes,
                signs,
                dropped,
                rms_angle: rotation::rms_angle(&da, &turned),
                pairs,
            }
        })
        .collect();
    out.sort_by(|x, y| {
        y.pairs
            .len()
            .cmp(&x.pairs.len())
            .then(x.rms_angle.total_cmp(&y.rms_angle))
    });
    out
}

/// What [`align_automatic`] found: B aligned by one candidate.
#[derive(Clone, Debug)]
pub struct Automatic {
    /// B, possibly refined, with the aligned directions.
    pub refined: Refined,
    /// The alignment report.
    pub report: AlignReport,
    /// The candidate that was used.
    pub candidate: Candidate,
    /// Candidate attempts that failed before it.
    pub failed: usize,
}

/// Why [`align_automatic`] found no alignment.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error(
    "automatic alignment failed for all {tried} pairings of the principal axes; the best \
     ({pairs}) failed with: {source}; give the corresponding vertices in a features \
     file (lines `ia ib`)"
)]
pub struct AutomaticFailure {
    /// Candidates tried.
    pub tried: usize,
    /// The best candidate's pairs, in words.
    pub pairs: String,
    /// Why the first candidate tried failed.
    #[source]
    pub source: AlignError,
}

/// Aligns B's embedding to A's by the automatic `candidates`: first the patch layout
/// alone (with refinement, no warp) for every candidate, best first; then the best
/// candidate once more with `opts` as given (the warp as the fallback).
///
/// # Errors
/// [`AutomaticFailure`] when no candidate aligns, with the first failure as its source.
pub fn align_automatic(
    a_positions: &VertexData<Point3>,
    a: &SphereEmbedding,
    b_positions: &VertexData<Point3>,
    b: &SphereEmbedding,
    opts: &AlignOptions,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Automatic, AutomaticFailure> {
    let all = candidates(
        a_positions.values(),
        b_positions.values(),
        a.directions(),
        b.directions(),
    );
    let layout_only = AlignOptions {
        warp: WarpOptions {
            max_iterations: 0,
            ..opts.warp.clone()
        },
        ..opts.clone()
    };
    let mut run =
        |pairs: &[FeaturePair], options: &AlignOptions| align_refining(a, b, pairs, options, &mut *progress);
    let mut first_error = None;
    for (failed, c) in all.iter().enumerate() {
        match run(&c.pairs, &layout_only) {
            Ok((refined, report)) => {
                return Ok(Automatic {
                    refined,
                    report,
                    candidate: c.clone(),
                    failed,
                })
            }
            Err(e) => {
                first_error.get_or_insert(e);
            }
        }
    }
    // `candidates` always returns the 24 axis rotations, so there is a best one.
    let best = &all[0];
    match run(&best.pairs, opts) {
        Ok((refined, report)) => Ok(Automatic {
            refined,
            report,
            candidate: best.clone(),
            failed: all.len(),
        }),
        Err(e) => {
            let pairs = best
                .pairs
                .iter()
                .enumerate()
                .map(|(i, p)| format!("pair {}: A {} ~ B {}", i + 1, p.a.0, p.b.0))
                .collect::<Vec<_>>()
                .join(", ");
            Err(AutomaticFailure {
                tried: all.len(),
                pairs,
                source: first_error.unwrap_or(e),
            })
        }
    }
}

fn unit(p: Point3) -> Point3 {
    crate::kernel::vec::normalize(p)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_axis_rotations_are_the_24_proper_ones() {
        let rotations = axis_rotations();
        assert_eq!(rotations.len(), 24);
        let mut seen = std::collections::HashSet::new();
        for (order, signs) in rotations {
            let m = Matrix3::from_fn(|r, c| if order[r] == c { f64::from(signs[r]) } else { 0.0 });
            assert_eq!(m.determinant(), 1.0, "{order:?} {signs:?}");
            assert!(seen.insert((order, signs)));
        }
    }

    #[test]
    fn principal_axes_of_a_box_are_its_edges_by_length() {
        // Corners of a 4 × 2 × 1 box, rotated by 90° about z: the longest axis is y.
        let mut pts = Vec::new();
        for &x in &[-1.0, 1.0] {
            for &y in &[-2.0, 2.0] {
                for &z in &[-0.5, 0.5] {
                    pts.push([x, y, z]);
                }
            }
        }
        let (axes, c) = principal_axes(&pts);
        assert!(c.norm() < 1e-15);
        assert!((axes.column(0).dot(&Vector3::y()).abs() - 1.0).abs() < 1e-12);
        assert!((axes.column(1).dot(&Vector3::x()).abs() - 1.0).abs() < 1e-12);
        assert!((axes.determinant() - 1.0).abs() < 1e-12, "right-handed");
    }

    #[test]
    fn a_rotated_copy_pairs_every_extreme_with_itself() {
        // An irregular point set and its copy turned by a rotation: the best candidate pairs
        // vertex i with vertex i, with sphere directions the centred points themselves.
        let a: Vec<Point3> = vec![
            [3.0, 0.1, 0.2],
            [-2.5, 0.3, -0.1],
            [0.2, 1.6, 0.1],
            [0.1, -1.4, 0.3],
            [0.3, 0.2, 0.8],
            [-0.1, 0.1, -0.7],
            [0.5, 0.4, 0.1],
        ];
        let r = nalgebra::Rotation3::from_euler_angles(0.4, -1.1, 2.0);
        let b: Vec<Point3> = a.iter().map(|p| (r * Vector3::from(*p)).into()).collect();
        let dirs = |v: &[Point3]| VertexData::from_vec(v.to_vec());
        let all = candidates(&a, &b, &dirs(&a), &dirs(&b));
        assert_eq!(all.len(), 24);
        let best = &all[0];
        assert!(best.rms_angle < 1e-9, "{}", best.rms_angle);
        assert_eq!(best.dropped, 0);
        assert_eq!(best.pairs.len(), 6);
        assert!(best.pairs.iter().all(|p| p.a == p.b), "{:?}", best.pairs);
    }
}
