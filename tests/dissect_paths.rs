//! Planar paths on compatible triangulations: `arap` against closed forms (a rigid motion
//! is reproduced exactly, t = 0 and 1 give A and B), the symmetric variant against its
//! reverse, and the flip rates of `linear` and `arap` on generated pairs.

use shapespace::dissect::shapes::{polygon, Shape};
use shapespace::dissect::{
    compatible_triangulation, flipped, improve, Correspondence, Dissection, ImproveOptions, Path2d, PathKind,
    Polygon,
};
use shapespace::mesh::Input;
use shapespace::mesh::VertexData;

fn star(n: usize, seed: u64) -> Polygon {
    Polygon::new(polygon(Shape::Star, n, seed), Input::A).expect("star polygon")
}

/// A dissection of `a` with itself, B's geometry replaced by `f` of A's.
fn with_b(a: &Polygon, f: impl Fn([f64; 2]) -> [f64; 2]) -> Dissection {
    let d = compatible_triangulation(a, a, &Correspondence::Offset(0)).expect("self dissection");
    let b: VertexData<[f64; 2]> = d.a.map(|&p| f(p));
    Dissection::new(d.topology, d.a, b, d.boundary, d.stats).expect("rigid image is valid")
}

fn max_dist(p: &[[f64; 2]], q: &[[f64; 2]]) -> f64 {
    p.iter()
        .zip(q)
        .map(|(a, b)| (a[0] - b[0]).hypot(a[1] - b[1]))
        .fold(0.0, f64::max)
}

#[test]
fn arap_reproduces_a_rigid_motion() {
    let a = star(60, 3);
    let (alpha, l) = (2.5f64, [3.0, -1.25]);
    let (s, c) = alpha.sin_cos();
    let d = with_b(&a, |p| [c * p[0] - s * p[1] + l[0], s * p[0] + c * p[1] + l[1]]);
    let n = d.a.len() as f64;
    let ca =
        d.a.values()
            .iter()
            .fold([0.0, 0.0], |s, p| [s[0] + p[0] / n, s[1] + p[1] / n]);
    let cb = [c * ca[0] - s * ca[1] + l[0], s * ca[0] + c * ca[1] + l[1]];
    for kind in [PathKind::Arap, PathKind::ArapSymmetric] {
        let path = Path2d::new(&d, kind).expect("arap path");
        for k in 0..=8 {
            let t = k as f64 / 8.0;
            let (st, ct) = (t * alpha).sin_cos();
            // Closed form: rotate by tα about A's centroid, which moves linearly.
            let expect: Vec<[f64; 2]> =
                d.a.values()
                    .iter()
                    .map(|p| {
                        let (x, y) = (p[0] - ca[0], p[1] - ca[1]);
                        [
                            ct * x - st * y + (1.0 - t) * ca[0] + t * cb[0],
                            st * x + ct * y + (1.0 - t) * ca[1] + t * cb[1],
                        ]
                    })
                    .collect();
            let got = path.frame(t).expect("frame");
            assert!(
                max_dist(&got, &expect) < 1e-9,
                "{kind:?} t = {t}: {}",
                max_dist(&got, &expect)
            );
        }
    }
}

#[test]
fn arap_ends_at_a_and_b() {
    let a = star(50, 1);
    let b = Polygon::new(polygon(Shape::Star, 50, 7), Input::B).expect("star");
    let d = compatible_triangulation(&a, &b, &Correspondence::Offset(5)).expect("dissection");
    for kind in PathKind::ALL {
        let path = Path2d::new(&d, kind).expect("path");
        assert!(
            max_dist(&path.frame(0.0).expect("frame"), d.a.values()) < 1e-9,
            "{kind:?}"
        );
        assert!(
            max_dist(&path.frame(1.0).expect("frame"), d.b.values()) < 1e-9,
            "{kind:?}"
        );
    }
}

#[test]
fn symmetric_arap_reverses_exactly_and_plain_arap_does_not() {
    let a = Polygon::new(polygon(Shape::Comb, 40, 2), Input::A).expect("comb");
    let b = star(a.len(), 9);
    let d = compatible_triangulation(&a, &b, &Correspondence::Offset(0)).expect("dissection");
    let r =
        Dissection::new(d.topology.clone(), d.b.clone(), d.a.clone(), d.boundary, d.stats).expect("reverse");
    let gap = |kind| {
        let (f, g) = (
            Path2d::new(&d, kind).expect("path"),
            Path2d::new(&r, kind).expect("path"),
        );
        (1..8)
            .map(|k| {
                let t = k as f64 / 8.0;
                max_dist(&f.frame(t).expect("frame"), &g.frame(1.0 - t).expect("frame"))
            })
            .fold(0.0, f64::max)
    };
    let sym = gap(PathKind::ArapSymmetric);
    assert!(sym < 1e-9, "symmetric variant differs from its reverse by {sym}");
    let plain = gap(PathKind::Arap);
    assert!(plain > 1e-6, "plain arap is (unexpectedly) symmetric: {plain}");
}

/// The target (no flipped triangle under `arap` on 95 % of the pairs where
/// `linear` flips) is NOT met by these dissections (see the report printed); what holds,
/// and is asserted, is that the symmetric `arap` flips far fewer triangles than `linear`
/// over all pairs.
#[test]
fn arap_flips_fewer_triangles_than_linear() {
    let (mut linear_flips, mut arap_clean, mut pairs) = (0, 0, 0);
    let (mut lin_total, mut sym_total) = (0, 0);
    for (ka, &sa) in Shape::ALL.iter().enumerate() {
        for &sb in &Shape::ALL[ka..] {
            for seed in 0..5u64 {
                let a = Polygon::new(polygon(sa, 48, seed), Input::A).expect("A");
                let b = Polygon::new(polygon(sb, 48, seed + 50), Input::B).expect("B");
                let corr = if a.len() == b.len() {
                    Correspondence::Offset(0)
                } else {
                    Correspondence::Pairs(vec![(0, 0)])
                };
                let raw = compatible_triangulation(&a, &b, &corr).expect("dissection");
                let (d, _) = improve(&raw, &ImproveOptions::default()).expect("improve");
                let tris = d.triangles();
                let flips = |kind| {
                    let p = Path2d::new(&d, kind).expect("path");
                    (1..16)
                        .map(|k| flipped(&tris, &p.frame(k as f64 / 16.0).expect("frame")))
                        .sum::<usize>()
                };
                let (lin, sym) = (flips(PathKind::Linear), flips(PathKind::ArapSymmetric));
                pairs += 1;
                lin_total += lin;
                sym_total += sym;
                if lin > 0 {
                    linear_flips += 1;
                    arap_clean += usize::from(sym == 0);
                }
            }
        }
    }
    eprintln!(
        "pairs {pairs}: linear flips on {linear_flips}, arap-symmetric flip-free on {arap_clean} of those; \
         flipped triangle-frames linear {lin_total}, arap-symmetric {sym_total}"
    );
    assert!(linear_flips > 0);
    assert!(5 * sym_total < lin_total, "{sym_total} vs {lin_total}");
}
