//! Property tests of the exact kernel against the rug references in `kernel::exact`.
//!
//! Inputs come in three flavours: random floats (mostly decided by the filter), points
//! on small integer grids (collinear / coplanar / co-circular by construction, shared
//! endpoints, so the exact paths run), and either of those scaled by powers of two far
//! into the underflow and overflow ranges (where only the range-checked rug path is
//! exact), plus one-ulp perturbations via `f64::from_bits`.

use proptest::prelude::*;
use shapespace::kernel::{exact, plane, space, sphere, Crossing, KernelError, Point2, Point3, Sign};

/// `x · 2^e`, exact unless it leaves the finite range (e in [-1074, 1023] works in two
/// steps of normal powers of two).
fn scale2(x: f64, e: i32) -> f64 {
    let pow2 = |k: i32| f64::from_bits(((k + 1023) as u64) << 52);
    let h = e / 2;
    x * pow2(h) * pow2(e - h)
}

/// The neighbouring float `steps` ulps away (towards +∞ for positive steps on
/// positive x).
fn ulp_step(x: f64, steps: i64) -> f64 {
    if x == 0.0 {
        return f64::from_bits(steps.unsigned_abs()) * steps.signum() as f64;
    }
    let bits = x.to_bits() as i64 + steps;
    let y = f64::from_bits(bits as u64);
    if y.is_finite() {
        y
    } else {
        x
    }
}

fn float() -> impl Strategy<Value = f64> {
    prop_oneof![
        4 => -1.0..1.0f64,
        2 => (-4i32..=4).prop_map(f64::from),
        1 => (-1.0..1.0f64, -400i32..400).prop_map(|(x, e)| scale2(x, e)),
    ]
}

fn pt2() -> impl Strategy<Value = Point2> {
    [float(), float()]
}

fn pt3() -> impl Strategy<Value = Point3> {
    [float(), float(), float()]
}

fn grid2(r: i32) -> impl Strategy<Value = Point2> {
    [(-r..=r).prop_map(f64::from), (-r..=r).prop_map(f64::from)]
}

fn grid3(r: i32) -> impl Strategy<Value = Point3> {
    [
        (-r..=r).prop_map(f64::from),
        (-r..=r).prop_map(f64::from),
        (-r..=r).prop_map(f64::from),
    ]
}

fn nonzero_grid3(r: i32) -> impl Strategy<Value = Point3> {
    grid3(r).prop_filter("non-zero direction", |p| *p != [0.0; 3])
}

fn dir() -> impl Strategy<Value = Point3> {
    pt3().prop_filter("non-zero direction", |p| *p != [0.0; 3])
}

fn scale_pt2(p: Point2, e: i32) -> Point2 {
    [scale2(p[0], e), scale2(p[1], e)]
}

fn scale_pt3(p: Point3, e: i32) -> Point3 {
    [scale2(p[0], e), scale2(p[1], e), scale2(p[2], e)]
}

fn neg3(p: Point3) -> Point3 {
    [-p[0], -p[1], -p[2]]
}

/// Four segment endpoints with many degeneracies: picked (with repetition) from a pool
/// of grid points, or collinear points on one grid line, then scaled by 2^e.
fn segment_config() -> impl Strategy<Value = [Point2; 4]> {
    let pooled = (
        prop::collection::vec(grid2(3), 4),
        [0usize..4, 0usize..4, 0usize..4, 0usize..4],
    )
        .prop_map(|(pool, ix)| ix.map(|i| pool[i]));
    let collinear = (grid2(20), grid2(3), [-4i32..=4, -4i32..=4, -4i32..=4, -4i32..=4])
        .prop_map(|(p, v, ks)| ks.map(|k| [p[0] + f64::from(k) * v[0], p[1] + f64::from(k) * v[1]]));
    let random = [pt2(), pt2(), pt2(), pt2()];
    let base =
        prop_oneof![3 => pooled, 2 => collinear, 2 => random, 1 => [grid2(2), grid2(2), grid2(2), grid2(2)]];
    (base, prop_oneof![3 => Just(0i32), 1 => -900i32..900])
        .prop_map(|(ps, e)| ps.map(|p| scale_pt2(p, e)))
        .prop_filter("finite", |ps| ps.iter().flatten().all(|x| x.is_finite()))
}

/// Four arc endpoints: from a pool of grid directions (shared endpoints, antipodes),
/// co-circular combinations i·u + j·v, or random; each scaled independently by 2^e
/// (which changes no direction).
fn arc_config() -> impl Strategy<Value = [Point3; 4]> {
    let pooled = (
        prop::collection::vec(nonzero_grid3(2), 4),
        [0usize..4, 0usize..4, 0usize..4, 0usize..4],
    )
        .prop_map(|(pool, ix)| ix.map(|i| pool[i]));
    let cocircular = (
        nonzero_grid3(3),
        nonzero_grid3(3),
        prop::collection::vec((-3i32..=3, -3i32..=3), 4),
    )
        .prop_map(|(u, v, ks)| {
            [0, 1, 2, 3].map(|k| {
                let (i, j) = (f64::from(ks[k].0), f64::from(ks[k].1));
                [i * u[0] + j * v[0], i * u[1] + j * v[1], i * u[2] + j * v[2]]
            })
        });
    let random = [dir(), dir(), dir(), dir()];
    let base = prop_oneof![3 => pooled, 2 => cocircular, 2 => random, 1 => [nonzero_grid3(1), nonzero_grid3(1), nonzero_grid3(1), nonzero_grid3(1)]];
    let exponent = || prop_oneof![2 => Just(0i32), 1 => -300i32..300];
    (base, [exponent(), exponent(), exponent(), exponent()])
        .prop_map(|(ps, es)| [0, 1, 2, 3].map(|k| scale_pt3(ps[k], es[k])))
        .prop_filter("finite non-zero directions", |ps| {
            ps.iter()
                .all(|p| *p != [0.0; 3] && p.iter().all(|x| x.is_finite()))
        })
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 2000, ..ProptestConfig::default() })]

    #[test]
    fn orient2d_antisymmetric_and_cyclic(a in pt2(), b in pt2(), c in prop_oneof![pt2(), grid2(2)]) {
        let s = plane::orient2d(a, b, c);
        prop_assert_eq!(plane::orient2d(b, c, a), s);
        prop_assert_eq!(plane::orient2d(c, a, b), s);
        prop_assert_eq!(plane::orient2d(b, a, c), -s);
        prop_assert_eq!(plane::orient2d(a, c, b), -s);
        prop_assert_eq!(s, exact::orient2d(a, b, c));
    }

    #[test]
    fn orient3d_antisymmetric_and_cyclic(a in pt3(), b in pt3(), c in pt3(), d in prop_oneof![pt3(), grid3(1)]) {
        let s = space::orient3d(a, b, c, d);
        // Even permutations keep the sign, odd ones flip it.
        prop_assert_eq!(space::orient3d(b, c, a, d), s);
        prop_assert_eq!(space::orient3d(a, c, d, b), s);
        prop_assert_eq!(space::orient3d(b, a, c, d), -s);
        prop_assert_eq!(space::orient3d(a, b, d, c), -s);
        prop_assert_eq!(space::orient3d(d, b, c, a), -s);
        prop_assert_eq!(s, exact::orient3d(a, b, c, d));
    }

    #[test]
    fn sphere_orient_antisymmetric_cyclic_and_scale_invariant(
        a in pt3(), b in pt3(), c in pt3(), e in [-500i32..500, -500i32..500, -500i32..500],
    ) {
        let s = sphere::orient(a, b, c);
        prop_assert_eq!(sphere::orient(b, c, a), s);
        prop_assert_eq!(sphere::orient(c, a, b), s);
        prop_assert_eq!(sphere::orient(b, a, c), -s);
        prop_assert_eq!(sphere::orient(a, c, b), -s);
        prop_assert_eq!(s, exact::sphere_orient(a, b, c));
        let scaled = [scale_pt3(a, e[0]), scale_pt3(b, e[1]), scale_pt3(c, e[2])];
        if scaled.iter().flatten().all(|x| x.is_finite()) {
            let t = exact::sphere_orient(scaled[0], scaled[1], scaled[2]);
            prop_assert_eq!(sphere::orient(scaled[0], scaled[1], scaled[2]), t);
        }
    }

    #[test]
    fn collinear_grid_points_and_ulp_neighbours(
        p in grid2(1000), q in grid2(1000), k in -50i32..50, e in -1000i32..900, axis in 0usize..2, step in -2i64..=2,
    ) {
        let k = f64::from(k);
        let r = [p[0] + k * (q[0] - p[0]), p[1] + k * (q[1] - p[1])];
        let (p, q, r) = (scale_pt2(p, e), scale_pt2(q, e), scale_pt2(r, e));
        prop_assert_eq!(plane::orient2d(p, q, r), Sign::Zero);
        prop_assert_eq!(exact::orient2d(p, q, r), Sign::Zero);
        let mut r2 = r;
        r2[axis] = ulp_step(r[axis], step);
        prop_assert_eq!(plane::orient2d(p, q, r2), exact::orient2d(p, q, r2));
        prop_assert_eq!(plane::orient2d(r2, p, q), exact::orient2d(p, q, r2));
    }

    #[test]
    fn coplanar_grid_points_and_ulp_neighbours(
        a in grid3(300), b in grid3(300), c in grid3(300), ij in (-20i32..20, -20i32..20),
        e in -400i32..300, axis in 0usize..3, step in -2i64..=2,
    ) {
        let (i, j) = (f64::from(ij.0), f64::from(ij.1));
        let d = [0, 1, 2].map(|t| a[t] + i * (b[t] - a[t]) + j * (c[t] - a[t]));
        let [a, b, c, d] = [a, b, c, d].map(|p| scale_pt3(p, e));
        prop_assert_eq!(space::orient3d(a, b, c, d), Sign::Zero);
        prop_assert_eq!(exact::orient3d(a, b, c, d), Sign::Zero);
        let mut d2 = d;
        d2[axis] = ulp_step(d[axis], step);
        prop_assert_eq!(space::orient3d(a, b, c, d2), exact::orient3d(a, b, c, d2));
    }

    #[test]
    fn cocircular_directions_and_ulp_neighbours(
        u in nonzero_grid3(1000), v in nonzero_grid3(1000), ij in (-30i32..30, -30i32..30),
        e in [-330i32..330, -330i32..330, -330i32..330], axis in 0usize..3, step in -2i64..=2,
    ) {
        let (i, j) = (f64::from(ij.0), f64::from(ij.1));
        let w = [0, 1, 2].map(|t| i * u[t] + j * v[t]);
        let (u, v, w) = (scale_pt3(u, e[0]), scale_pt3(v, e[1]), scale_pt3(w, e[2]));
        prop_assert_eq!(sphere::orient(u, v, w), Sign::Zero);
        prop_assert_eq!(exact::sphere_orient(u, v, w), Sign::Zero);
        let mut w2 = w;
        w2[axis] = ulp_step(w[axis], step);
        prop_assert_eq!(sphere::orient(u, v, w2), exact::sphere_orient(u, v, w2));
        prop_assert_eq!(sphere::orient(w2, v, u), -exact::sphere_orient(u, v, w2));
    }

    #[test]
    fn direction_equality_matches_rug(
        p in nonzero_grid3(1 << 20), k in 1i32..8, e in [-500i32..500, -500i32..500],
        axis in 0usize..3, step in -1i64..=1, other in dir(),
    ) {
        // q = k·p is exact for small integer coordinates; scaling by 2^e changes no direction.
        let q = p.map(|x| x * f64::from(k));
        let (p, q) = (scale_pt3(p, e[0]), scale_pt3(q, e[1]));
        prop_assert!(sphere::same_direction(p, q));
        prop_assert!(sphere::same_direction(q, p));
        prop_assert!(!sphere::antipodal(p, q));
        prop_assert!(sphere::antipodal(p, neg3(q)));
        prop_assert!(!sphere::same_direction(p, neg3(q)));
        let mut q2 = q;
        q2[axis] = ulp_step(q[axis], step);
        for (x, y) in [(p, q2), (p, other), (other, q)] {
            let parallel = exact::cross_signs(x, y) == [Sign::Zero; 3];
            let dot = exact::dot_sign(x, y);
            prop_assert_eq!(sphere::dot_sign(x, y), dot);
            prop_assert_eq!(sphere::same_direction(x, y), parallel && dot == Sign::Positive);
            prop_assert_eq!(sphere::antipodal(x, y), parallel && dot == Sign::Negative);
        }
    }

    #[test]
    fn dot_sign_of_orthogonal_grid_vectors(u in nonzero_grid3(1000), v in nonzero_grid3(1000), e in [-500i32..500, -500i32..500], step in -1i64..=1) {
        // w = u × v is orthogonal to u exactly (small integers).
        let w = [u[1] * v[2] - u[2] * v[1], u[2] * v[0] - u[0] * v[2], u[0] * v[1] - u[1] * v[0]];
        let (u, w) = (scale_pt3(u, e[0]), scale_pt3(w, e[1]));
        prop_assert_eq!(sphere::dot_sign(u, w), Sign::Zero);
        let w2 = [ulp_step(w[0], step), w[1], w[2]];
        prop_assert_eq!(sphere::dot_sign(u, w2), exact::dot_sign(u, w2));
    }

    #[test]
    fn segment_crossing_matches_reference(ps in segment_config()) {
        let [a, b, c, d] = ps;
        let got = plane::segment_crossing(a, b, c, d);
        prop_assert_eq!(got, exact::segment_crossing(a, b, c, d), "{:?}", ps);
    }

    #[test]
    fn segment_crossing_symmetries(ps in segment_config()) {
        let [a, b, c, d] = ps;
        let x = plane::segment_crossing(a, b, c, d);
        // A zero-length segment reads the same reversed (its part stays Start).
        let r1 = a != b;
        let r2 = c != d;
        prop_assert_eq!(plane::segment_crossing(c, d, a, b), x.swapped());
        prop_assert_eq!(plane::segment_crossing(b, a, c, d), x.reversed(r1, false));
        prop_assert_eq!(plane::segment_crossing(a, b, d, c), x.reversed(false, r2));
        prop_assert_eq!(plane::segment_crossing(d, c, b, a), x.reversed(r1, r2).swapped());
    }

    #[test]
    fn arc_crossing_matches_reference(ps in arc_config()) {
        let [a, b, c, d] = ps;
        let got = sphere::arc_crossing(a, b, c, d);
        prop_assert_eq!(got, exact::arc_crossing(a, b, c, d), "{:?}", ps);
    }

    #[test]
    fn arc_crossing_symmetries(ps in arc_config()) {
        let [a, b, c, d] = ps;
        let x = sphere::arc_crossing(a, b, c, d);
        let swapped = sphere::arc_crossing(c, d, a, b);
        match x {
            Ok(x) => {
                let r1 = !sphere::same_direction(a, b);
                let r2 = !sphere::same_direction(c, d);
                prop_assert_eq!(swapped, Ok(x.swapped()));
                prop_assert_eq!(sphere::arc_crossing(b, a, c, d), Ok(x.reversed(r1, false)));
                prop_assert_eq!(sphere::arc_crossing(a, b, d, c), Ok(x.reversed(false, r2)));
                prop_assert_eq!(sphere::arc_crossing(d, c, b, a), Ok(x.reversed(r1, r2).swapped()));
            }
            Err(KernelError::AntipodalArc { arc }) => {
                prop_assert!(sphere::antipodal(ps[2 * arc], ps[2 * arc + 1]));
                prop_assert!(swapped.is_err());
            }
            Err(e) => prop_assert!(false, "unexpected error {e}"),
        }
    }
}

#[test]
fn crossing_fixtures() {
    use shapespace::kernel::Part::{End, Interior, Start};
    let t = |first, second| Crossing::Touch { first, second };
    let o = [0.0, 0.0];
    let cases: [([Point2; 4], Crossing); 9] = [
        ([o, [2.0, 2.0], [0.0, 2.0], [2.0, 0.0]], Crossing::Proper),
        ([o, [2.0, 0.0], [1.0, 0.0], [1.0, 5.0]], t(Interior, Start)),
        ([o, [2.0, 0.0], [2.0, 0.0], [3.0, 5.0]], t(End, Start)),
        ([o, [2.0, 0.0], [1.0, 0.0], [3.0, 0.0]], Crossing::Overlap),
        ([o, [2.0, 0.0], [2.0, 0.0], [3.0, 0.0]], t(End, Start)),
        ([o, [2.0, 0.0], [3.0, 0.0], [4.0, 0.0]], Crossing::Disjoint),
        ([o, [2.0, 0.0], [3.0, 1.0], [3.0, -1.0]], Crossing::Disjoint),
        ([o, o, [-1.0, 0.0], [1.0, 0.0]], t(Start, Interior)),
        ([o, [2.0, 0.0], [0.0, 2.0], [2.0, 0.0]], t(End, End)),
    ];
    for (ps, want) in cases {
        let [a, b, c, d] = ps;
        assert_eq!(plane::segment_crossing(a, b, c, d), want, "{ps:?}");
        assert_eq!(exact::segment_crossing(a, b, c, d), want, "{ps:?}");
    }
    // Sphere: the arc and its antipodal copy meet the same two circles but only one
    // of them meets the arc.
    let (x, y, z) = ([1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, 0.0, 1.0]);
    let arcs: [([Point3; 4], Result<Crossing, KernelError>); 7] = [
        ([x, y, [1.0, 1.0, 1.0], [1.0, 1.0, -1.0]], Ok(Crossing::Proper)),
        (
            [x, y, [-1.0, -1.0, 1.0], [-1.0, -1.0, -1.0]],
            Ok(Crossing::Disjoint),
        ),
        ([x, y, [1.0, 1.0, 0.0], z], Ok(t(Interior, Start))),
        ([x, y, [-1.0, -1.0, 0.0], z], Ok(Crossing::Disjoint)),
        ([x, y, [3.0, 3.0, 0.0], [-1.0, 4.0, 0.0]], Ok(Crossing::Overlap)),
        ([x, y, [0.0, 7.0, 0.0], [-1.0, 4.0, 0.0]], Ok(t(End, Start))),
        ([x, neg3(x), y, z], Err(KernelError::AntipodalArc { arc: 0 })),
    ];
    for (ps, want) in arcs {
        let [a, b, c, d] = ps;
        assert_eq!(sphere::arc_crossing(a, b, c, d), want, "{ps:?}");
        assert_eq!(exact::arc_crossing(a, b, c, d), want, "{ps:?}");
    }
}

#[test]
fn filter_fails_rarely_on_random_input() {
    use rand::{Rng, SeedableRng};
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(11);
    let mut p3 = || {
        [
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
            rng.random_range(-1.0..1.0),
        ]
    };
    let pts: Vec<Point3> = (0..3000).map(|_| p3()).collect();
    // This thread's counters only: tests running beside it on other threads (some of them
    // degenerate on purpose) do not count.
    let before = shapespace::kernel::stats::this_thread();
    let mut positive = 0;
    for w in pts.windows(4) {
        positive += usize::from(sphere::orient(w[0], w[1], w[2]).is_positive());
        positive += usize::from(space::orient3d(w[0], w[1], w[2], w[3]).is_positive());
        positive += usize::from(
            plane::orient2d([w[0][0], w[0][1]], [w[1][0], w[1][1]], [w[2][0], w[2][1]]).is_positive(),
        );
        positive += usize::from(sphere::dot_sign(w[0], w[1]).is_positive());
    }
    let used = shapespace::kernel::stats::this_thread().since(before);
    assert_eq!(used.calls, 4 * 2997, "one counted call per predicate");
    assert!(positive > 0);
    assert!(used.fallback_rate() < 0.01, "{used:?}");
}

/// The generators above are only useful if they hit every outcome: count them.
#[test]
fn generators_cover_every_outcome() {
    use proptest::strategy::ValueTree;
    use proptest::test_runner::TestRunner;
    use std::collections::HashMap;
    let mut runner = TestRunner::deterministic();
    let mut seg: HashMap<String, usize> = HashMap::new();
    let mut arc: HashMap<String, usize> = HashMap::new();
    let key = |c: &Crossing| match c {
        Crossing::Touch { first, second } => format!("Touch({first:?},{second:?})"),
        other => format!("{other:?}"),
    };
    for _ in 0..4000 {
        let [a, b, c, d] = segment_config()
            .new_tree(&mut runner)
            .map(|t| t.current())
            .unwrap_or([[0.0; 2]; 4]);
        *seg.entry(key(&plane::segment_crossing(a, b, c, d))).or_default() += 1;
        let [a, b, c, d] = arc_config()
            .new_tree(&mut runner)
            .map(|t| t.current())
            .unwrap_or([[1.0, 0.0, 0.0]; 4]);
        let k = match sphere::arc_crossing(a, b, c, d) {
            Ok(c) => key(&c),
            Err(e) => format!("Err({e:?})"),
        };
        *arc.entry(k).or_default() += 1;
    }
    eprintln!("segments: {seg:?}\narcs: {arc:?}");
    for k in [
        "Disjoint",
        "Proper",
        "Overlap",
        "Touch(Start,Start)",
        "Touch(Interior,End)",
        "Touch(End,Interior)",
    ] {
        assert!(
            seg.get(k).copied().unwrap_or(0) >= 5,
            "segments: {k} rare: {seg:?}"
        );
        assert!(arc.get(k).copied().unwrap_or(0) >= 5, "arcs: {k} rare: {arc:?}");
    }
    assert!(arc.keys().any(|k| k.starts_with("Err(AntipodalArc")), "{arc:?}");
}
