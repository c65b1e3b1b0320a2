//! Vertex paths: endpoints, continuity, rigid motions, twists past half a turn, sweeps.
//! Every expectation is a closed form (a rotation, an angle, an ordering), never a path's
//! own output.

use nalgebra::{Matrix3, Rotation3, Vector3};
use shapespace::gen::sphere::random_sphere;
use shapespace::kernel::{vec, Point3};
use shapespace::mesh::{ShapeSet, Topology, VertexData};
use shapespace::paths::{self, LaplacianOptions, PathKind, PathOptions, Sweep, VertexPath};

/// A closed tube along z: `rings` rings of `around` vertices between z = 0 and z = height,
/// closed by a cap vertex at each end.
fn tube(around: usize, rings: usize, height: f64) -> (Topology, Vec<Point3>) {
    let mut p = Vec::new();
    for r in 0..rings {
        let z = height * r as f64 / (rings - 1) as f64;
        for k in 0..around {
            let a = 2.0 * std::f64::consts::PI * k as f64 / around as f64;
            p.push([a.cos(), a.sin(), z]);
        }
    }
    let bottom = p.len() as u32;
    p.push([0.0, 0.0, -0.5]);
    let top = p.len() as u32;
    p.push([0.0, 0.0, height + 0.5]);
    let id = |r: usize, k: usize| (r * around + k % around) as u32;
    let mut t = Vec::new();
    for r in 0..rings - 1 {
        for k in 0..around {
            t.push([id(r, k), id(r, k + 1), id(r + 1, k + 1)]);
            t.push([id(r, k), id(r + 1, k + 1), id(r + 1, k)]);
        }
    }
    for k in 0..around {
        t.push([bottom, id(0, k + 1), id(0, k)]);
        t.push([top, id(rings - 1, k), id(rings - 1, k + 1)]);
    }
    (Topology::from_triangles(p.len(), &t).expect("closed tube"), p)
}

/// Each point turned about z by `angle(z)`.
fn twisted(p: &[Point3], angle: impl Fn(f64) -> f64) -> Vec<Point3> {
    p.iter()
        .map(|q| {
            let (s, c) = angle(q[2]).sin_cos();
            [c * q[0] - s * q[1], s * q[0] + c * q[1], q[2]]
        })
        .collect()
}

fn set(t: Topology, v0: Vec<Point3>, v1: Vec<Point3>) -> ShapeSet {
    ShapeSet::unnamed(t, vec![VertexData::from_vec(v0), VertexData::from_vec(v1)]).expect("valid set")
}

fn max_dist(a: &[Point3], b: &[Point3]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(p, q)| vec::norm(vec::sub(*p, *q)))
        .fold(0.0, f64::max)
}

/// A bumpy sphere and a rotated, stretched, bumpier copy on the same topology.
fn sphere_pair() -> ShapeSet {
    let m = random_sphere(600, 11).expect("generated sphere");
    let v0: Vec<Point3> = m
        .positions
        .values()
        .iter()
        .map(|p| vec::scale(*p, 1.0 + 0.1 * (3.0 * p[0]).sin()))
        .collect();
    let r = Rotation3::from_euler_angles(0.5, -0.3, 1.0);
    let v1: Vec<Point3> = m
        .positions
        .values()
        .iter()
        .map(|p| {
            let q = vec::scale(*p, 1.0 + 0.2 * (4.0 * p[1]).cos());
            let q = (r * Vector3::new(1.5 * q[0], q[1], 0.8 * q[2])).into();
            vec::add(q, [2.0, 0.0, -1.0])
        })
        .collect();
    set(m.topology, v0, v1)
}

fn all_paths(shapes: &ShapeSet) -> Vec<(PathKind, Box<dyn VertexPath>)> {
    let opts = PathOptions::default();
    PathKind::ALL
        .iter()
        .map(|&k| {
            (
                k,
                paths::build(k, shapes, &opts).unwrap_or_else(|e| panic!("{}: {e}", k.name())),
            )
        })
        .collect()
}

#[test]
fn every_path_meets_both_endpoints_to_rounding() {
    let shapes = sphere_pair();
    let (v0, v1) = (shapes.geometries()[0].values(), shapes.geometries()[1].values());
    for (kind, path) in all_paths(&shapes) {
        let at0 = path.eval(0.0);
        let at1 = path.eval(1.0);
        // Coordinates are of size ~3: rounding is a few 1e-16.
        assert!(
            max_dist(at0.values(), v0) < 1e-14,
            "{}: {}",
            kind.name(),
            max_dist(at0.values(), v0)
        );
        assert!(
            max_dist(at1.values(), v1) < 1e-14,
            "{}: {}",
            kind.name(),
            max_dist(at1.values(), v1)
        );
    }
}

#[test]
fn every_path_is_continuous_in_t() {
    let shapes = sphere_pair();
    for (kind, path) in all_paths(&shapes) {
        for &t in &[0.0, 0.3, 0.5, 0.99] {
            let a = path.eval(t);
            let b = path.eval(t + 1e-7);
            // The shapes are ~3 apart: a step of 1e-7 in t moves vertices by ~1e-6 at most.
            let d = max_dist(a.values(), b.values());
            assert!(
                d < 1e-5,
                "{} at t = {t}: a step of 1e-7 moved a vertex by {d}",
                kind.name()
            );
        }
    }
}

/// The best rotation R and translation c with `R p + c ≈ q`, and the largest residual.
fn rigid_fit(p: &[Point3], q: &[Point3]) -> (Matrix3<f64>, f64) {
    let cp = p.iter().fold(Vector3::zeros(), |a, x| a + Vector3::from(*x)) / p.len() as f64;
    let cq = q.iter().fold(Vector3::zeros(), |a, x| a + Vector3::from(*x)) / q.len() as f64;
    let h = p.iter().zip(q).fold(Matrix3::zeros(), |a, (x, y)| {
        a + (Vector3::from(*y) - cq) * (Vector3::from(*x) - cp).transpose()
    });
    let svd = h.svd(true, true);
    let (u, vt) = (svd.u.expect("u"), svd.v_t.expect("v"));
    let d = (u * vt).determinant().signum();
    let r = u * Matrix3::from_diagonal(&Vector3::new(1.0, 1.0, d)) * vt;
    let worst = p
        .iter()
        .zip(q)
        .map(|(x, y)| (r * (Vector3::from(*x) - cp) + cq - Vector3::from(*y)).norm())
        .fold(0.0, f64::max);
    (r, worst)
}

#[test]
fn affine_and_arap_move_a_rigid_copy_by_rotations_only() {
    let m = random_sphere(400, 5).expect("generated sphere");
    let v0: Vec<Point3> = m
        .positions
        .values()
        .iter()
        .map(|p| [2.0 * p[0], p[1], 0.5 * p[2] + 0.1 * p[0] * p[1]])
        .collect();
    let axis = Vector3::new(1.0, 2.0, 0.5).normalize();
    let angle = 2.0;
    let r = Rotation3::from_axis_angle(&nalgebra::Unit::new_normalize(axis), angle);
    let v1: Vec<Point3> = v0
        .iter()
        .map(|p| vec::add((r * Vector3::from(*p)).into(), [3.0, -1.0, 2.0]))
        .collect();
    let shapes = set(m.topology, v0.clone(), v1);
    for kind in [PathKind::Affine, PathKind::Arap] {
        let path = paths::build(kind, &shapes, &PathOptions::default()).expect("path");
        for &t in &[0.25, 0.5, 0.75] {
            let frame = path.eval(t);
            let (rt, worst) = rigid_fit(&v0, frame.values());
            assert!(
                worst < 1e-9,
                "{} at t = {t}: not rigid, residual {worst}",
                kind.name()
            );
            // The rotation is the rest-to-target rotation by t times the angle.
            let turned = Rotation3::from_matrix_unchecked(rt).angle();
            assert!(
                (turned - t * angle).abs() < 1e-9,
                "{} at t = {t}: angle {turned}",
                kind.name()
            );
        }
    }
    // The linear path is not rigid in the middle.
    let linear = paths::build(PathKind::Linear, &shapes, &PathOptions::default()).expect("path");
    assert!(rigid_fit(&v0, linear.eval(0.5).values()).1 > 0.1);
}

/// The angle (about z) of the top ring's first vertex relative to its rest position.
fn top_angle(frame: &[Point3], around: usize, rings: usize, rest: &[Point3]) -> f64 {
    let i = (rings - 1) * around;
    let (a, b) = (rest[i], frame[i]);
    (a[0] * b[1] - a[1] * b[0]).atan2(a[0] * b[0] + a[1] * b[1])
}

#[test]
fn arap_follows_a_twist_of_270_degrees_instead_of_undoing_it() {
    let (around, rings, height) = (16, 25, 6.0);
    let (t, v0) = tube(around, rings, height);
    let total = 1.5 * std::f64::consts::PI;
    let v1 = twisted(&v0, |z| total * (z / height).clamp(0.0, 1.0));
    let shapes = set(t, v0.clone(), v1);
    let arap = paths::build(PathKind::Arap, &shapes, &PathOptions::default()).expect("arap");
    // The twist shears the triangles, and part of the shear enters each polar rotation, so
    // the top's angle is t · 270° only approximately; what matters is that it grows through
    // 90° and 180° to 270° instead of going the short way (−90°).
    let mut previous = -1.0;
    for k in 1..=6 {
        let frac = k as f64 / 6.0;
        let mut a = top_angle(arap.eval(frac).values(), around, rings, &v0).to_degrees();
        if a < -30.0 {
            a += 360.0;
        }
        let expected = 45.0 * k as f64;
        assert!(
            (a - expected).abs() < 10.0 && a > previous,
            "t = {frac}: top turned by {a}°, expected about {expected}° and more than {previous}°"
        );
        previous = a;
    }
    // The tube keeps its radius: no collapse through the axis, as the linear path has.
    let mid = arap.eval(0.5);
    let i = (rings / 2) * around;
    let radius = mid.values()[i][0].hypot(mid.values()[i][1]);
    assert!((radius - 1.0).abs() < 0.05, "radius {radius}");
}

#[test]
fn a_laplacian_sweep_along_x_changes_the_left_before_the_right() {
    let shapes = sphere_pair();
    let v0 = shapes.geometries()[0].values();
    let v1 = shapes.geometries()[1].values();
    let opts = PathOptions {
        laplacian: LaplacianOptions {
            sweep: Sweep::Axis(0),
            width: 0.3,
            ..LaplacianOptions::default()
        },
    };
    let path = paths::build(PathKind::Laplacian, &shapes, &opts).expect("laplacian");
    let frame = path.eval(0.5);
    // Relative progress towards V1 of the leftmost and rightmost tenth of the vertices.
    let mut order: Vec<usize> = (0..v0.len()).collect();
    order.sort_by(|&a, &b| v0[a][0].total_cmp(&v0[b][0]));
    let tenth = v0.len() / 10;
    let progress = |ids: &[usize]| {
        ids.iter()
            .map(|&i| {
                let d = vec::sub(v1[i], v0[i]);
                vec::dot(vec::sub(frame.values()[i], v0[i]), d) / vec::dot(d, d)
            })
            .sum::<f64>()
            / ids.len() as f64
    };
    let left = progress(&order[..tenth]);
    let right = progress(&order[v0.len() - tenth..]);
    assert!(left > 0.8 && right < 0.2, "left {left}, right {right}");
}

#[test]
fn a_transition_table_of_the_wrong_length_is_an_error() {
    let shapes = sphere_pair();
    let opts = PathOptions {
        laplacian: LaplacianOptions {
            sweep: Sweep::Starts(vec![0.5; 3]),
            ..LaplacianOptions::default()
        },
    };
    let err = paths::build(PathKind::Laplacian, &shapes, &opts)
        .err()
        .expect("3 values for 600 vertices");
    assert!(err.to_string().contains("3 values"), "{err}");
}

#[test]
fn a_path_needs_two_geometries() {
    let m = random_sphere(50, 1).expect("generated sphere");
    let one = ShapeSet::unnamed(m.topology, vec![m.positions]).expect("valid set");
    for kind in PathKind::ALL {
        assert!(
            paths::build(kind, &one, &PathOptions::default()).is_err(),
            "{}",
            kind.name()
        );
    }
}
