//! The geometries of B in which [`plan`](super::plan) measures paths.

use crate::align::rotation::angle;
use crate::kernel::{vec, Point3};
use crate::mesh::VertexData;

/// The geometry of B in which [`plan`](super::plan) measured the paths that worked.
#[derive(Clone, Copy, Debug, Default, PartialEq, serde::Serialize)]
#[serde(tag = "kind", rename_all = "snake_case")]
pub enum Guide {
    /// B's directions under the least-squares linear map toward A's features.
    LinearFit,
    /// B's directions as given.
    #[default]
    Own,
    /// The interpolant that puts every feature on its target.
    Interpolant,
    /// B's directions moved the fraction `t` of the way toward the interpolant.
    TowardInterpolant {
        /// The fraction (one of [`PARTIAL_GUIDES`]).
        t: f64,
    },
}

/// How far B's directions are moved toward the interpolating guide in the last guides
/// [`plan`](super::plan) tries (1 is the interpolating guide itself, tried before these).
pub const PARTIAL_GUIDES: [f64; 2] = [0.5, 0.25];

/// The map x ↦ N x / |N x| with N the linear least-squares fit N b̂ᵢ ≈ âᵢ from B's unit
/// feature directions `from` to A's `to`, if N is orientation preserving (det > 0) and
/// sends every feature into its target's hemisphere. For invertible N this is a
/// homeomorphism of the sphere with 9 degrees of freedom against the rotation's 3, so it
/// can pull B's features much closer to A's arrangement; the layout uses it only as
/// guidance (path lengths, auxiliary corners), never for its result.
pub(super) fn guide_map(from: &[Point3], to: &[Point3]) -> Option<[[f64; 3]; 3]> {
    if from.len() < 4 || from.len() != to.len() {
        return None;
    }
    let mut ab = nalgebra::Matrix3::<f64>::zeros();
    let mut bb = nalgebra::Matrix3::<f64>::zeros();
    for (&b, &a) in from.iter().zip(to) {
        let (b, a) = (vec::normalize(b), vec::normalize(a));
        let (vb, va) = (nalgebra::Vector3::from(b), nalgebra::Vector3::from(a));
        ab += va * vb.transpose();
        bb += vb * vb.transpose();
    }
    let n = ab * bb.try_inverse()?;
    let m = [
        [n[(0, 0)], n[(0, 1)], n[(0, 2)]],
        [n[(1, 0)], n[(1, 1)], n[(1, 2)]],
        [n[(2, 0)], n[(2, 1)], n[(2, 2)]],
    ];
    let apply = |p: Point3| [vec::dot(m[0], p), vec::dot(m[1], p), vec::dot(m[2], p)];
    let det = n.determinant();
    let ok = det > 0.0
        && det.is_finite()
        && m.iter().flatten().all(|x| x.is_finite())
        && from.iter().zip(to).all(|(&b, &a)| vec::dot(apply(b), a) > 0.0);
    ok.then_some(m)
}

/// The map x ↦ f(x̂) / |f(x̂)| with f the polyharmonic interpolant (φ(r) = r, plus an
/// affine part) of B's unit feature directions `from` onto A's `to`: every feature lands
/// on its target, and f is smooth and as little bent as interpolation allows in
/// between. Where features must travel far and in different directions, no linear map
/// comes close, and paths measured in B's own geometry (or the linear map's) wind around
/// each other; in this guide T's arcs are short again. It need not be injective: it only
/// measures path lengths. `None` when the features are coplanar (the affine part is not
/// determined) or the map degenerates (a vertex sent to 0 or a non-finite value, or a
/// feature more than 1e-9 rad from its target).
pub(super) fn interpolating_guide(
    dirs: &VertexData<Point3>,
    from: &[Point3],
    to: &[Point3],
) -> Option<VertexData<Point3>> {
    let k = from.len();
    if k < 4 || k != to.len() {
        return None;
    }
    let (b, a): (Vec<Point3>, Vec<Point3>) = (
        from.iter().map(|&x| vec::normalize(x)).collect(),
        to.iter().map(|&x| vec::normalize(x)).collect(),
    );
    // [Φ P; Pᵀ 0] [w; c] = [A; 0] with Φᵢⱼ = |b̂ᵢ − b̂ⱼ|, P = [1 b̂ᵢᵀ].
    let m = k + 4;
    let mut sys = nalgebra::DMatrix::<f64>::zeros(m, m);
    let mut rhs = nalgebra::DMatrix::<f64>::zeros(m, 3);
    for i in 0..k {
        for j in 0..k {
            sys[(i, j)] = vec::norm(vec::sub(b[i], b[j]));
        }
        let p = [1.0, b[i][0], b[i][1], b[i][2]];
        for (c, &x) in p.iter().enumerate() {
            sys[(i, k + c)] = x;
            sys[(k + c, i)] = x;
        }
        for c in 0..3 {
            rhs[(i, c)] = a[i][c];
        }
    }
    let coef = sys.lu().solve(&rhs)?;
    if coef.iter().any(|x| !x.is_finite()) {
        return None;
    }
    let row = |r: usize| [coef[(r, 0)], coef[(r, 1)], coef[(r, 2)]];
    let map = |x: Point3| -> Option<Point3> {
        let mut y = row(k);
        for (c, &xc) in x.iter().enumerate() {
            y = vec::add(y, vec::scale(row(k + 1 + c), xc));
        }
        for (i, &bi) in b.iter().enumerate() {
            y = vec::add(y, vec::scale(row(i), vec::norm(vec::sub(x, bi))));
        }
        let n = vec::norm(y);
        (n > 1e-9 && n.is_finite()).then(|| vec::scale(y, 1.0 / n))
    };
    // A nearly singular system solves to large, finite nonsense: the interpolation
    // itself is the test.
    if b.iter()
        .zip(&a)
        .any(|(&bi, &ai)| map(bi).is_none_or(|y| angle(y, ai) > 1e-9))
    {
        return None;
    }
    dirs.values()
        .iter()
        .map(|&d| map(vec::normalize(d)))
        .collect::<Option<Vec<_>>>()
        .map(VertexData::from_vec)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_guide_map_preserves_orientation_or_is_refused() {
        let to: Vec<Point3> = vec![
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [-0.6, -0.5, 0.1],
            [0.2, -0.7, -0.6],
        ];
        // B's features: A's under a shear and a scale (orientation preserving). The fit
        // works on unit vectors, so it undoes the map only approximately, but it brings
        // every feature closer to its target.
        let from: Vec<Point3> = to
            .iter()
            .map(|p| vec::normalize([p[0] + 0.3 * p[1], 0.8 * p[1], p[2] - 0.2 * p[0]]))
            .collect();
        let m = guide_map(&from, &to).expect("orientation preserving");
        let (mut before, mut after) = (0.0, 0.0);
        for (b, a) in from.iter().zip(&to) {
            let x = vec::normalize([vec::dot(m[0], *b), vec::dot(m[1], *b), vec::dot(m[2], *b)]);
            before += angle(*b, vec::normalize(*a));
            after += angle(x, vec::normalize(*a));
        }
        assert!(after < 0.5 * before, "{after} vs {before}");
        // Mirrored features: no orientation-preserving linear map fits them.
        let mirrored: Vec<Point3> = to.iter().map(|p| [-p[0], p[1], p[2]]).collect();
        assert_eq!(guide_map(&mirrored, &to), None);
    }

    #[test]
    fn the_interpolating_guide_puts_features_on_their_targets() {
        let to: Vec<Point3> = [
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
            [-0.6, -0.5, 0.1],
            [0.2, -0.7, -0.6],
            [-0.3, 0.4, -0.8],
        ]
        .map(vec::normalize)
        .to_vec();
        // B's features far from A's and moving in different directions: a twist about z
        // by an angle that grows with height, unlike any linear map.
        let twist = |p: Point3| {
            let (s, c) = (1.5 * (p[2] + 1.0)).sin_cos();
            [c * p[0] - s * p[1], s * p[0] + c * p[1], p[2]]
        };
        let from: Vec<Point3> = to.iter().map(|&p| twist(p)).collect();
        // The features and a few other directions.
        let mut dirs = from.clone();
        dirs.extend([[0.3, 0.3, 0.9], [-0.9, 0.1, -0.1]].map(vec::normalize));
        let g = interpolating_guide(&VertexData::from_vec(dirs.clone()), &from, &to).expect("guide");
        for (i, a) in to.iter().enumerate() {
            assert!(
                angle(g.values()[i], *a) < 1e-12,
                "feature {i}: {:?} vs {a:?}",
                g.values()[i]
            );
        }
        assert!(g.values().iter().all(|p| (vec::norm(*p) - 1.0).abs() < 1e-12));
        // Coplanar features leave the affine part undetermined.
        let flat: Vec<Point3> = (0..5)
            .map(|i| {
                let t = i as f64;
                [t.cos(), t.sin(), 0.0]
            })
            .collect();
        assert_eq!(
            interpolating_guide(&VertexData::from_vec(flat.clone()), &flat, &to[..5]),
            None
        );
    }
}
