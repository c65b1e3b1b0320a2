//! `param --method star` at every scale (issue 22): a convex tetrahedron with coordinates
//! of 1e154 and more was refused as "not positively oriented" (its directions normalised
//! to the zero vector), though `check-embedding` accepted it. Here tetrahedra and an
//! octahedron, off-centre and in both orientations, scaled by 2^k for k from -1070 to
//! 1023, must give unit directions whose every face is positive by the exact predicate.

use rug::Rational;
use shapespace::kernel::sphere::orient;
use shapespace::kernel::{Point3, Sign};
use shapespace::mesh::Mesh;
use shapespace::param::sphere::star;

const TETRA: [[f64; 3]; 4] = [
    [3.0, 2.0, 2.0],
    [1.0, -1.0, -1.0],
    [-1.0, 1.0, -1.0],
    [-1.0, -1.0, 5.0],
];
const TETRA_FACES: [[u32; 3]; 4] = [[0, 1, 2], [0, 3, 1], [0, 2, 3], [1, 3, 2]];

fn scaled(points: &[Point3], k: i32) -> Vec<Point3> {
    let (a, b) = (2f64.powi(k / 2), 2f64.powi(k - k / 2));
    points.iter().map(|p| p.map(|x| x * a * b)).collect()
}

/// |d|² within 8 ulps of 1, decided in exact rationals.
fn unit(d: Point3) -> bool {
    if !d.iter().all(|x| x.is_finite()) {
        return false;
    }
    let mut sum = Rational::new();
    for x in d {
        let q = Rational::from_f64(x).expect("finite");
        sum += Rational::from(&q * &q);
    }
    (sum - 1u32).abs() <= Rational::from_f64(8.0 * f64::EPSILON).expect("finite")
}

fn check(name: &str, mesh: &Mesh) {
    let (dirs, _) = star(mesh).unwrap_or_else(|e| panic!("{name}: star refused: {e}"));
    for (v, d) in dirs.iter() {
        assert!(unit(*d), "{name}: {v} maps to {d:?}, not a unit direction");
    }
    for f in mesh.topology.faces() {
        let [a, b, c] = mesh.topology.triangle(f).map(|v| dirs[v]);
        assert_eq!(orient(a, b, c), Sign::Positive, "{name}: {f} is not positive");
    }
}

#[test]
fn star_on_convex_polyhedra_at_every_scale() {
    let flipped: Vec<[u32; 3]> = TETRA_FACES.iter().map(|&[a, b, c]| [a, c, b]).collect();
    let octa = shapespace::gen::octahedron();
    let octa_faces: Vec<[u32; 3]> = octa
        .topology
        .faces()
        .map(|f| octa.topology.triangle(f).map(|v| v.0))
        .collect();
    // Off-centre: the octahedron shifted by a third of its radius.
    let octa_points: Vec<Point3> = octa
        .positions
        .values()
        .iter()
        .map(|p| [p[0] + 0.25, p[1] - 0.375, p[2] + 0.125])
        .collect();
    for k in [-1070, -1000, -600, -512, -511, 0, 511, 512, 600, 1000, 1020] {
        for (name, points, faces) in [
            ("tetrahedron", &TETRA[..], &TETRA_FACES[..]),
            ("inward tetrahedron", &TETRA[..], &flipped[..]),
            ("octahedron", &octa_points[..], &octa_faces[..]),
        ] {
            let mesh = Mesh::from_triangles(scaled(points, k), faces).expect("valid mesh");
            check(&format!("{name} × 2^{k}"), &mesh);
        }
    }
    // Far from the origin at the top of the range: the plain sum of the x coordinates
    // (3.25 · 2^1023 after two vertices) overflows, so the centroid must be formed scaled.
    let far = [
        [1.75, 0.0, 0.0],
        [1.5, 0.25, 0.0],
        [1.5, 0.0, 0.25],
        [1.5, -0.125, -0.125],
    ];
    for faces in [&TETRA_FACES[..], &flipped[..]] {
        let mesh = Mesh::from_triangles(scaled(&far, 1023), faces).expect("valid mesh");
        check("tetrahedron at 1.5 · 2^1023", &mesh);
    }
}
