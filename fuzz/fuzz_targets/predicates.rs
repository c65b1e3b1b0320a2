//! Differential fuzzing of the exact kernel: every filtered predicate must equal its rug
//! reference in `shapespace::kernel::exact`, and the crossing classifications must equal
//! the brute-force rug constructions, on any finite input; nothing may panic.
//!
//! Coordinates are raw f64 bits (non-finite ones replaced by zero: the full exponent
//! range, where underflow and overflow guards matter), or small integers scaled by a
//! power of two (grids, where degeneracies are common); points may be copies, negations
//! or integer combinations of earlier ones, to force shared endpoints, antipodes and
//! collinear / co-circular configurations.
#![no_main]

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use shapespace::kernel::{exact, linalg, plane, space, sphere, Point2, Point3, Sign};

#[derive(Arbitrary, Debug, Clone, Copy)]
enum Coord {
    Raw(u64),
    Small(i8, i8),
}

#[derive(Arbitrary, Debug, Clone, Copy)]
enum Make {
    Fresh,
    Copy(u8),
    Negate(u8),
    Combine(u8, u8, i8, i8),
    ScaleBy(u8, i8),
}

#[derive(Arbitrary, Debug)]
struct Input {
    coords: [[Coord; 3]; 4],
    make: [Make; 4],
    /// Common power-of-two scale of grid coordinates.
    scale: i8,
}

fn pow2(e: i32) -> f64 {
    let e = e.clamp(-1022, 1023);
    f64::from_bits(((e + 1023) as u64) << 52)
}

fn value(c: Coord, scale: i8) -> f64 {
    match c {
        Coord::Raw(bits) => {
            let x = f64::from_bits(bits);
            if x.is_finite() {
                x
            } else {
                0.0
            }
        }
        Coord::Small(m, e) => f64::from(m) * pow2(i32::from(scale) * 4 + i32::from(e % 16)),
    }
}

fn finite(p: Point3) -> bool {
    p.iter().all(|x| x.is_finite())
}

fn build(input: &Input) -> [Point3; 4] {
    let mut pts = [[0.0; 3]; 4];
    for i in 0..4 {
        let fresh = input.coords[i].map(|c| value(c, input.scale));
        let pick = |k: u8| pts[usize::from(k) % i.max(1)];
        let p = match input.make[i] {
            Make::Fresh => fresh,
            _ if i == 0 => fresh,
            Make::Copy(k) => pick(k),
            Make::Negate(k) => pick(k).map(|x| -x),
            Make::Combine(k, l, s, t) => {
                let (p, q) = (pick(k), pick(l));
                let (s, t) = (f64::from(s % 5), f64::from(t % 5));
                [0, 1, 2].map(|j| s * p[j] + t * q[j])
            }
            Make::ScaleBy(k, e) => pick(k).map(|x| x * pow2(i32::from(e))),
        };
        pts[i] = if finite(p) { p } else { fresh };
    }
    pts
}

fn flat(p: Point3) -> Point2 {
    [p[0], p[1]]
}

fuzz_target!(|input: Input| {
    let [a, b, c, d] = build(&input);
    let ctx = || format!("points {:?}", [a, b, c, d]);

    // Orientation predicates.
    let (a2, b2, c2, d2) = (flat(a), flat(b), flat(c), flat(d));
    assert_eq!(
        plane::orient2d(a2, b2, c2),
        exact::orient2d(a2, b2, c2),
        "orient2d {}",
        ctx()
    );
    assert_eq!(
        space::orient3d(a, b, c, d),
        exact::orient3d(a, b, c, d),
        "orient3d {}",
        ctx()
    );
    assert_eq!(
        sphere::orient(a, b, c),
        exact::sphere_orient(a, b, c),
        "sphere::orient {}",
        ctx()
    );
    assert_eq!(
        sphere::orient(b, d, a),
        exact::sphere_orient(b, d, a),
        "sphere::orient {}",
        ctx()
    );

    // Direction predicates.
    for (p, q) in [(a, b), (a, c), (c, d)] {
        let dot = exact::dot_sign(p, q);
        let parallel = exact::cross_signs(p, q) == [Sign::Zero; 3];
        assert_eq!(sphere::dot_sign(p, q), dot, "dot_sign {}", ctx());
        assert_eq!(sphere::parallel(p, q), parallel, "parallel {}", ctx());
        assert_eq!(
            sphere::same_direction(p, q),
            parallel && dot == Sign::Positive,
            "same_direction {}",
            ctx()
        );
        assert_eq!(
            sphere::antipodal(p, q),
            parallel && dot == Sign::Negative,
            "antipodal {}",
            ctx()
        );
    }

    // Crossing classifications against the brute-force constructions.
    assert_eq!(
        plane::segment_crossing(a2, b2, c2, d2),
        exact::segment_crossing(a2, b2, c2, d2),
        "segment_crossing {}",
        ctx()
    );
    assert_eq!(
        plane::segment_crossing(c2, d2, a2, b2),
        plane::segment_crossing(a2, b2, c2, d2).swapped(),
        "segment_crossing symmetry {}",
        ctx()
    );
    assert_eq!(
        sphere::arc_crossing(a, b, c, d),
        exact::arc_crossing(a, b, c, d),
        "arc_crossing {}",
        ctx()
    );

    // Polar decomposition: never panics; a result is a proper rotation reproducing M.
    let m = linalg::Matrix3::new(a[0], a[1], a[2], b[0], b[1], b[2], c[0], c[1], c[2]);
    if let Ok(p) = linalg::polar3(&m) {
        let err = (p.rotation.transpose() * p.rotation - linalg::Matrix3::identity())
            .abs()
            .max();
        assert!(err < 1e-9, "R not orthonormal ({err}) {}", ctx());
        assert!(p.rotation.determinant() > 0.0, "det R <= 0 {}", ctx());
        assert_eq!(p.stretch, p.stretch.transpose(), "S not symmetric {}", ctx());
    }
});
