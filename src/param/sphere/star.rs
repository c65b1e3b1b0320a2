//! `star`: central projection from a point of the solid's kernel (Kent et al.), with a
//! Chebyshev-centre linear program when the vertex centroid is not in the kernel.

use rayon::prelude::*;

use super::{require_sphere, verify, SphereError, SphereMap};
use crate::kernel::space::orient3d;
use crate::kernel::{vec, Point3, Sign};
use crate::mesh::{FaceId, Mesh, VertexData};

/// Factors `(down, up)`, each a pair of powers of two applied in turn (one factor cannot
/// reach 2^±1074), with `p · down` having its largest |coordinate| in [1, 2) over all `p`
/// and `up` the inverse (`[1, 1]` pairs for all-zero or non-finite input).
pub(super) fn power_of_two_scale(points: &[Point3]) -> ([f64; 2], [f64; 2]) {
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
/// As [`embed_sphere`](super::embed_sphere).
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
