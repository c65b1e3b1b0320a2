//! Planar vertex paths on a compatible triangulation (thesis §4.2, §4.4) and the exact
//! count of flipped triangles per frame.
//!
//! - `linear`: every vertex on the straight segment between its two positions.
//! - `intrinsic` (Sederberg, Gao, Wang, Mu 1993): the boundary's edge lengths and turning
//!   angles interpolated, closed by the least weighted change of the lengths (two Lagrange
//!   multipliers); the interior is the mean value embedding of that boundary.
//! - `arap` (Alexa, Cohen-Or, Levin 2000): each triangle's affine map A = R(α)·S (polar),
//!   interpolated as R(tα)·((1 − t)I + tS) with the angles made continuous over the dual
//!   graph; vertices are the least-squares fit of all triangles (weighted by area), one
//!   matrix for every t, factored once. The translation is fixed by moving the vertex centroid linearly.
//! - `arap-symmetric` (§4.4.6): the interpolated triangle R(tα)((1 − t)I + tS)·P is the
//!   same whether one starts from A or from B (a short computation with the polar
//!   decomposition of A⁻¹), but the fit measures errors relative to A's triangles; the
//!   symmetric variant adds the same error relative to B's, so A→B and B→A give the same
//!   frames in reverse.

use super::solver::Spd;
use super::{DissectError, Dissection};
use crate::kernel::linalg::{polar2, rotation2, rotation_angle2, Matrix2};
use crate::kernel::plane::orient2d;
use crate::kernel::{Point2, Point3, Sign};
use crate::mesh::VertexData;
use crate::param::disk::{solve_fixed, Weights};
use std::f64::consts::{PI, TAU};

/// Which vertex paths.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PathKind {
    /// Straight lines.
    Linear,
    /// Intrinsic boundary interpolation, interior by mean value embedding.
    Intrinsic,
    /// As-rigid-as-possible, errors measured against A.
    Arap,
    /// As-rigid-as-possible, symmetric in A and B.
    ArapSymmetric,
}

impl PathKind {
    /// All kinds.
    pub const ALL: [PathKind; 4] = [
        PathKind::Linear,
        PathKind::Intrinsic,
        PathKind::Arap,
        PathKind::ArapSymmetric,
    ];

    /// The command-line name.
    pub fn name(self) -> &'static str {
        match self {
            PathKind::Linear => "linear",
            PathKind::Intrinsic => "intrinsic",
            PathKind::Arap => "arap",
            PathKind::ArapSymmetric => "arap-symmetric",
        }
    }

    /// The kind of a command-line name.
    pub fn from_name(name: &str) -> Option<PathKind> {
        PathKind::ALL.into_iter().find(|k| k.name() == name)
    }
}

/// Triangles whose orientation in `pos` is not counterclockwise (negative or
/// degenerate), decided exactly.
pub fn flipped(triangles: &[[u32; 3]], pos: &[Point2]) -> usize {
    triangles
        .iter()
        .filter(|t| orient2d(pos[t[0] as usize], pos[t[1] as usize], pos[t[2] as usize]) != Sign::Positive)
        .count()
}

/// A path prepared once, evaluated at any t ∈ [0, 1].
pub struct Path2d<'d> {
    d: &'d Dissection,
    kind: PathKind,
    arap: Option<Arap>,
}

impl<'d> Path2d<'d> {
    /// Prepares the path (for `arap`: decomposes every triangle's map, makes the angles
    /// continuous and factors the normal matrix).
    ///
    /// # Errors
    /// [`DissectError::Degenerate`] for a degenerate triangle, [`DissectError::Solver`].
    pub fn new(d: &'d Dissection, kind: PathKind) -> Result<Path2d<'d>, DissectError> {
        let arap = match kind {
            PathKind::Arap => Some(Arap::new(d, false)?),
            PathKind::ArapSymmetric => Some(Arap::new(d, true)?),
            _ => None,
        };
        Ok(Path2d { d, kind, arap })
    }

    /// The vertex positions at `t` (0 gives A, 1 gives B, up to rounding for `arap`).
    ///
    /// # Errors
    /// `intrinsic`: the mean value solve's failure, as [`DissectError::Solver`].
    pub fn frame(&self, t: f64) -> Result<Vec<Point2>, DissectError> {
        let d = self.d;
        let lerp = |p: &Point2, q: &Point2| [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1])];
        match (self.kind, &self.arap) {
            (PathKind::Linear, _) => Ok(d
                .a
                .values()
                .iter()
                .zip(d.b.values())
                .map(|(p, q)| lerp(p, q))
                .collect()),
            (PathKind::Intrinsic, _) => intrinsic(d, t),
            (_, Some(arap)) => Ok(arap.frame(t)),
            (_, None) => Err(DissectError::Solver("path not prepared".into())),
        }
    }
}

/// The boundary (vertices `0..n`) by intrinsic interpolation, closed by the least
/// weighted length change; the interior by the mean value embedding (weights of the
/// linearly interpolated geometry).
fn intrinsic(d: &Dissection, t: f64) -> Result<Vec<Point2>, DissectError> {
    let n = d.boundary;
    let (a, b) = (&d.a.values()[..n], &d.b.values()[..n]);
    let edge = |p: &[Point2], i: usize| {
        let (u, v) = (p[i], p[(i + 1) % n]);
        [v[0] - u[0], v[1] - u[1]]
    };
    let len = |e: [f64; 2]| e[0].hypot(e[1]);
    let dir = |e: [f64; 2]| e[1].atan2(e[0]);
    // Turning angle at vertex i (from edge i − 1 to edge i), in (−π, π].
    let turn = |p: &[Point2], i: usize| {
        let (e0, e1) = (edge(p, (i + n - 1) % n), edge(p, i));
        (e0[0] * e1[1] - e0[1] * e1[0]).atan2(e0[0] * e1[0] + e0[1] * e1[1])
    };
    let mut phi0b = dir(edge(b, 0));
    let phi0a = dir(edge(a, 0));
    phi0b += TAU * ((phi0a - phi0b) / TAU).round();
    let mut phi = (1.0 - t) * phi0a + t * phi0b;
    let mut lens = Vec::with_capacity(n);
    let mut dirs = Vec::with_capacity(n);
    let mean: f64 = (0..n).map(|i| len(edge(a, i)) + len(edge(b, i))).sum::<f64>() / (2 * n) as f64;
    let mut weight = Vec::with_capacity(n);
    for i in 0..n {
        if i > 0 {
            phi += (1.0 - t) * turn(a, i) + t * turn(b, i);
        }
        let (la, lb) = (len(edge(a, i)), len(edge(b, i)));
        lens.push((1.0 - t) * la + t * lb);
        dirs.push(phi.sin_cos());
        weight.push((la - lb).abs().max(1e-3 * mean));
    }
    // Close: minimise Σ ΔL²/S subject to Σ (L + ΔL) u = 0.
    let (mut m, mut e) = ([0.0f64; 3], [0.0f64; 2]);
    for i in 0..n {
        let (s, c) = dirs[i];
        m[0] += weight[i] * c * c;
        m[1] += weight[i] * c * s;
        m[2] += weight[i] * s * s;
        e[0] += lens[i] * c;
        e[1] += lens[i] * s;
    }
    let det = m[0] * m[2] - m[1] * m[1];
    let lam = if det.abs() > 0.0 {
        [
            2.0 * (m[2] * e[0] - m[1] * e[1]) / det,
            2.0 * (m[0] * e[1] - m[1] * e[0]) / det,
        ]
    } else {
        [0.0, 0.0]
    };
    let mut pts = Vec::with_capacity(n);
    let mut p = [0.0, 0.0];
    for i in 0..n {
        pts.push(p);
        let (s, c) = dirs[i];
        let l = lens[i] - weight[i] * (c * lam[0] + s * lam[1]) / 2.0;
        p = [p[0] + l * c, p[1] + l * s];
    }
    // Place the boundary centroid on the linear path of the two centroids.
    let centroid = |q: &[Point2]| {
        let s = q.iter().fold([0.0, 0.0], |s, p| [s[0] + p[0], s[1] + p[1]]);
        [s[0] / q.len() as f64, s[1] / q.len() as f64]
    };
    let (ca, cb, cp) = (centroid(a), centroid(b), centroid(&pts));
    let shift = [
        (1.0 - t) * ca[0] + t * cb[0] - cp[0],
        (1.0 - t) * ca[1] + t * cb[1] - cp[1],
    ];
    let nv = d.topology.vertex_count();
    let mut fixed = VertexData::filled(nv, None);
    for (i, q) in pts.iter().enumerate() {
        fixed.values_mut()[i] = Some([q[0] + shift[0], q[1] + shift[1]]);
    }
    if nv == n {
        return Ok(fixed.values().iter().map(|p| p.unwrap_or([0.0; 2])).collect());
    }
    let lerp3: VertexData<Point3> =
        d.a.values()
            .iter()
            .zip(d.b.values())
            .map(|(p, q)| [p[0] + t * (q[0] - p[0]), p[1] + t * (q[1] - p[1]), 0.0])
            .collect();
    let (uv, _) = solve_fixed(&d.topology, Some(&lerp3), Weights::MeanValue, &fixed)
        .map_err(|e| DissectError::Solver(e.to_string()))?;
    Ok(uv.into_vec())
}

/// The prepared as-rigid-as-possible path.
struct Arap {
    triangles: Vec<[u32; 3]>,
    /// Per triangle, the gradients G (3 × 2, rows per corner) of the linear part
    /// relative to A's triangle, and (symmetric) to B's.
    grad_a: Vec<[[f64; 2]; 3]>,
    grad_b: Vec<[[f64; 2]; 3]>,
    /// Continuous rotation angle and symmetric stretch of each triangle's map A → B.
    angle: Vec<f64>,
    stretch: Vec<Matrix2<f64>>,
    /// The inverse map B → A's linear part (symmetric target relative to B).
    inverse: Vec<Matrix2<f64>>,
    /// √area of each triangle in A and in B (the gradients carry it already).
    weight: Vec<[f64; 2]>,
    centroid: [Point2; 2],
    spd: Spd,
    vertices: usize,
}

/// The gradient rows of the map from triangle `p` to any triangle (linear part
/// = Σ_i v_i ⊗ G_i), each scaled by √area so that the fit weights triangles by their
/// area: the normal matrix is then the cotangent Laplacian, whose entries grow like
/// 1/angle for slivers (unweighted they grow like 1/area², and the factorization fails
/// on the slivers that crossings make).
fn gradients(p: [Point2; 3]) -> Option<([[f64; 2]; 3], Matrix2<f64>, f64)> {
    let m = Matrix2::new(
        p[1][0] - p[0][0],
        p[2][0] - p[0][0],
        p[1][1] - p[0][1],
        p[2][1] - p[0][1],
    );
    let inv = m.try_inverse()?;
    // Linear part = [v1 − v0, v2 − v0] · inv: row r of inv belongs to v_{r+1}.
    let w = (0.5 * m.determinant().abs()).sqrt();
    let g1 = [w * inv[(0, 0)], w * inv[(0, 1)]];
    let g2 = [w * inv[(1, 0)], w * inv[(1, 1)]];
    Some(([[-g1[0] - g2[0], -g1[1] - g2[1]], g1, g2], m, w))
}

impl Arap {
    fn new(d: &Dissection, symmetric: bool) -> Result<Arap, DissectError> {
        let triangles = d.triangles();
        let nv = d.topology.vertex_count();
        let (a, b) = (d.a.values(), d.b.values());
        let mut grad_a = Vec::with_capacity(triangles.len());
        let mut grad_b = Vec::with_capacity(triangles.len());
        let mut angle = Vec::with_capacity(triangles.len());
        let mut stretch = Vec::with_capacity(triangles.len());
        let mut inverse = Vec::with_capacity(triangles.len());
        let mut weight = Vec::with_capacity(triangles.len());
        for (k, t) in triangles.iter().enumerate() {
            let degenerate = |reason| DissectError::Degenerate { triangle: k, reason };
            let pa = t.map(|v| a[v as usize]);
            let pb = t.map(|v| b[v as usize]);
            let (ga, ma, wa) = gradients(pa).ok_or(degenerate("degenerate in A"))?;
            let (gb, mb, wb) = gradients(pb).ok_or(degenerate("degenerate in B"))?;
            weight.push([wa, wb]);
            let inv_a = ma.try_inverse().ok_or(degenerate("degenerate in A"))?;
            let inv_b = mb.try_inverse().ok_or(degenerate("degenerate in B"))?;
            let map = mb * inv_a;
            let polar = polar2(&map).map_err(|_| degenerate("map not finite"))?;
            grad_a.push(ga);
            grad_b.push(gb);
            angle.push(rotation_angle2(&polar.rotation));
            stretch.push(polar.stretch);
            inverse.push(ma * inv_b);
        }
        continuous_angles(d, &triangles, &mut angle);
        // Normal matrix over vertices 1.. (vertex 0 pinned at the origin).
        let mut lower = Vec::new();
        let mut add = |g: &[[f64; 2]; 3], t: &[u32; 3]| {
            for i in 0..3 {
                for j in 0..3 {
                    let (vi, vj) = (t[i] as usize, t[j] as usize);
                    if vi >= vj && vj > 0 {
                        lower.push((vi - 1, vj - 1, g[i][0] * g[j][0] + g[i][1] * g[j][1]));
                    }
                }
            }
        };
        for (k, t) in triangles.iter().enumerate() {
            add(&grad_a[k], t);
            if symmetric {
                add(&grad_b[k], t);
            }
        }
        let spd = Spd::factor(nv - 1, &lower)?;
        let centroid = |g: &[Point2]| {
            let s = g.iter().fold([0.0, 0.0], |s, p| [s[0] + p[0], s[1] + p[1]]);
            [s[0] / g.len() as f64, s[1] / g.len() as f64]
        };
        Ok(Arap {
            triangles,
            grad_a,
            grad_b: if symmetric { grad_b } else { Vec::new() },
            angle,
            stretch,
            inverse,
            weight,
            centroid: [centroid(a), centroid(b)],
            spd,
            vertices: nv,
        })
    }

    fn frame(&self, t: f64) -> Vec<Point2> {
        let nv = self.vertices;
        let m = nv - 1;
        let mut rhs = vec![0.0; 2 * m];
        let id = Matrix2::identity();
        for (k, tri) in self.triangles.iter().enumerate() {
            let target = rotation2(t * self.angle[k]) * (id * (1.0 - t) + self.stretch[k] * t);
            let mut add = |g: &[[f64; 2]; 3], a: &Matrix2<f64>| {
                for i in 0..3 {
                    let v = tri[i] as usize;
                    if v == 0 {
                        continue;
                    }
                    for r in 0..2 {
                        rhs[r * m + v - 1] += g[i][0] * a[(r, 0)] + g[i][1] * a[(r, 1)];
                    }
                }
            };
            let [wa, wb] = self.weight[k];
            add(&self.grad_a[k], &(target * wa));
            if let Some(gb) = self.grad_b.get(k) {
                add(gb, &(target * self.inverse[k] * wb));
            }
        }
        self.spd.solve(&mut rhs, 2);
        let mut pos: Vec<Point2> = std::iter::once([0.0, 0.0])
            .chain((0..m).map(|i| [rhs[i], rhs[m + i]]))
            .collect();
        let c = pos.iter().fold([0.0, 0.0], |s, p| [s[0] + p[0], s[1] + p[1]]);
        let [ca, cb] = self.centroid;
        let shift = [
            (1.0 - t) * ca[0] + t * cb[0] - c[0] / nv as f64,
            (1.0 - t) * ca[1] + t * cb[1] - c[1] / nv as f64,
        ];
        for p in &mut pos {
            p[0] += shift[0];
            p[1] += shift[1];
        }
        pos
    }
}

/// Adds multiples of 2π to the triangles' angles so that each is within π of the
/// neighbour it was reached from (breadth-first over the dual graph from triangle 0).
fn continuous_angles(d: &Dissection, triangles: &[[u32; 3]], angle: &mut [f64]) {
    let topo = &d.topology;
    let mut seen = vec![false; triangles.len()];
    let mut queue = std::collections::VecDeque::new();
    for start in topo.faces() {
        if seen[start.index()] {
            continue;
        }
        seen[start.index()] = true;
        queue.push_back(start);
        while let Some(f) = queue.pop_front() {
            for h in topo.face_halfedges(f) {
                let g = topo.face(h.twin());
                if g.is_none() || seen[g.index()] {
                    continue;
                }
                seen[g.index()] = true;
                let parent = angle[f.index()];
                let x = &mut angle[g.index()];
                *x += TAU * ((parent - *x) / TAU).round();
                debug_assert!((*x - parent).abs() <= PI + 1e-9);
                queue.push_back(g);
            }
        }
    }
}
