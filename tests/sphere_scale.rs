//! Sphere overlay constructions at every scale (issue 22): inputs whose vertices are not
//! unit length — lengths 2^-1000 … 2^1000 mixed within one mesh — give unit positions,
//! and crossing positions, edge parameters and barycentrics agree with directions
//! computed in exact rational arithmetic from the input coordinates.

use rand::{Rng, SeedableRng};
use rug::Rational;
use shapespace::gen;
use shapespace::kernel::Point3;
use shapespace::mesh::{Mesh, VertexId};
use shapespace::overlay::{overlay_sphere, Location, Overlay};

type Exact = [Rational; 3];

fn exact(p: Point3) -> Exact {
    p.map(|x| Rational::from_f64(x).expect("finite coordinate"))
}

fn cross(a: &Exact, b: &Exact) -> Exact {
    [
        Rational::from(&a[1] * &b[2]) - Rational::from(&a[2] * &b[1]),
        Rational::from(&a[2] * &b[0]) - Rational::from(&a[0] * &b[2]),
        Rational::from(&a[0] * &b[1]) - Rational::from(&a[1] * &b[0]),
    ]
}

fn dot(a: &Exact, b: &Exact) -> Rational {
    Rational::from(&a[0] * &b[0]) + Rational::from(&a[1] * &b[1]) + Rational::from(&a[2] * &b[2])
}

/// Whether float `p` points along exact `x` within angle `tol` (as sin): p·x > 0 and
/// |p × x|² ≤ tol² |p|² |x|², decided exactly.
fn along(p: Point3, x: &Exact, tol: f64) -> bool {
    let p = exact(p);
    let c = cross(&p, x);
    let bound = Rational::from_f64(tol * tol).expect("finite") * dot(&p, &p) * dot(x, x);
    dot(&p, x) > 0 && dot(&c, &c) <= bound
}

/// |p|² within 8 ulps of 1, decided exactly.
fn unit(p: Point3) -> bool {
    if !p.iter().all(|x| x.is_finite()) {
        return false;
    }
    let p = exact(p);
    let err = (dot(&p, &p) - 1u32).abs();
    err <= Rational::from_f64(8.0 * f64::EPSILON).expect("finite")
}

/// The unit vector of `p` computed independently of the crate: the exponent of the
/// largest component from `log2`, two exact power-of-two steps, then the plain norm.
fn unit_of(p: Point3) -> Point3 {
    let m = p.iter().fold(0.0f64, |acc, x| acc.max(x.abs()));
    let k = m.log2().floor() as i32;
    let (h1, h2) = (-k / 2, -k - (-k / 2));
    let q = p.map(|x| x * 2f64.powi(h1) * 2f64.powi(h2));
    let n = (q[0] * q[0] + q[1] * q[1] + q[2] * q[2]).sqrt();
    q.map(|x| x / n)
}

fn lerp(a: Point3, b: Point3, t: f64) -> Point3 {
    [0, 1, 2].map(|i| (1.0 - t) * a[i] + t * b[i])
}

/// The exact direction of an overlay vertex from the inputs: an input vertex, or the
/// crossing of two great arcs (a0 × a1) × (b0 × b1), signed to lie on the minor arc
/// of `a` (the side its unit endpoints' sum points to).
fn exact_direction(a: &Mesh, b: &Mesh, o: &Overlay, v: VertexId) -> Exact {
    let p = o.provenance[v];
    match (p.a, p.b) {
        (Location::Vertex(x), _) => exact(a.positions[x]),
        (_, Location::Vertex(y)) => exact(b.positions[y]),
        (Location::Edge { halfedge: ha, .. }, Location::Edge { halfedge: hb, .. }) => {
            let end = |m: &Mesh, h, target: bool| {
                let t = &m.topology;
                m.positions[if target { t.target(h) } else { t.origin(h) }]
            };
            let (a0, a1) = (end(a, ha, false), end(a, ha, true));
            let na = cross(&exact(a0), &exact(a1));
            let nb = cross(&exact(end(b, hb, false)), &exact(end(b, hb, true)));
            let x = cross(&na, &nb);
            let mid = exact([0, 1, 2].map(|i| unit_of(a0)[i] + unit_of(a1)[i]));
            if dot(&x, &mid) < 0 {
                x.map(|c| -c)
            } else {
                x
            }
        }
        other => panic!("{v}: provenance {other:?} is neither a vertex nor a crossing"),
    }
}

/// Every output position is unit and along its exact direction; every edge parameter
/// and barycentric, evaluated on the inputs' unit vectors, points there too.
fn check(a: &Mesh, b: &Mesh) {
    let o = overlay_sphere(a, b).unwrap_or_else(|e| panic!("valid embeddings refused: {e}"));
    for v in o.topology.vertices() {
        let p = o.positions[v];
        assert!(unit(p), "{v}: position {p:?} is not unit length");
        let x = exact_direction(a, b, &o, v);
        assert!(along(p, &x, 1e-12), "{v}: position {p:?} off its exact direction");
        let prov = o.provenance[v];
        for (m, loc) in [(a, prov.a), (b, prov.b)] {
            let t = &m.topology;
            let at = |w: VertexId| unit_of(m.positions[w]);
            let q = match loc {
                Location::Edge { halfedge, t: s } => {
                    assert!((0.0..=1.0).contains(&s), "{v}: edge parameter {s}");
                    lerp(at(t.origin(halfedge)), at(t.target(halfedge)), s)
                }
                Location::Face { face, bary } => {
                    let c = t.triangle(face).map(at);
                    [0, 1, 2].map(|i| bary[0] * c[0][i] + bary[1] * c[1][i] + bary[2] * c[2][i])
                }
                _ => continue,
            };
            assert!(
                along(q, &x, 1e-9),
                "{v}: {loc:?} evaluates off its exact direction"
            );
        }
    }
}

/// `m` with every vertex scaled by its own power of two 2^k, k in −1000..=1000.
fn rescaled(m: &Mesh, rng: &mut impl Rng) -> Mesh {
    let mut m = m.clone();
    for p in m.positions.values_mut() {
        let k = rng.random_range(-1000..=1000);
        let s = 2f64.powi(k / 2) * 2f64.powi(k - k / 2);
        *p = p.map(|x| x * s);
    }
    m
}

#[test]
fn octahedron_with_a_vertex_at_1e200() {
    // Before the fix 7 of the 30 output vertices came out at 0 0 0.
    let mut a = gen::octahedron();
    a.positions.values_mut()[0] = a.positions.values()[0].map(|x| x * 1e200);
    let b = gen::random_sphere(12, 5).expect("random sphere");
    check(&a, &b);
    let mut tiny = gen::octahedron();
    tiny.positions.values_mut()[3] = tiny.positions.values()[3].map(|x| x * 1e-200);
    check(&tiny, &b);
}

#[test]
fn lengths_over_the_whole_finite_range_mixed_within_a_mesh() {
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(22);
    for round in 0..40u64 {
        let (n1, n2) = (rng.random_range(4..40), rng.random_range(4..40));
        let (Ok(a), Ok(b)) = (
            gen::random_sphere(n1, round),
            gen::random_sphere(n2, 1000 + round),
        ) else {
            continue;
        };
        check(&rescaled(&a, &mut rng), &rescaled(&b, &mut rng));
    }
}
