//! Compatible triangulations on generated polygon pairs: exactly valid (an independent
//! exact check of every triangle's orientation and of the boundary), counts in range.

use shapespace::dissect::shapes::{polygon, Shape};
use shapespace::dissect::{compatible_triangulation, Correspondence, Dissection, Polygon};
use shapespace::kernel::plane::orient2d;
use shapespace::kernel::Sign;
use shapespace::mesh::Input;

/// Independent exact check: every triangle counterclockwise in both geometries, and
/// the boundary vertices sit exactly at the polygon's points.
fn assert_valid(d: &Dissection, pa: &[[f64; 2]], pb: &[[f64; 2]]) {
    for t in d.triangles() {
        let [i, j, k] = t.map(|v| v as usize);
        for (g, name) in [(d.a.values(), Input::A), (d.b.values(), Input::B)] {
            assert_eq!(
                orient2d(g[i], g[j], g[k]),
                Sign::Positive,
                "triangle {t:?} in {name}"
            );
        }
    }
    assert_eq!(d.boundary, pa.len());
    for i in 0..d.boundary {
        assert_eq!(d.a.values()[i], pa[i]);
        assert_eq!(d.b.values()[i], pb[i]);
    }
    // A disk of n boundary and s interior vertices has n + 2s − 2 triangles.
    assert_eq!(d.topology.face_count(), d.boundary + 2 * d.steiner() - 2);
}

#[test]
fn generated_pairs_are_exactly_valid() {
    let mut runs = 0;
    for (ka, &sa) in Shape::ALL.iter().enumerate() {
        for &sb in &Shape::ALL[ka..] {
            for seed in 0..6u64 {
                let n = 40 + 13 * seed as usize;
                let a = Polygon::new(polygon(sa, n, seed), Input::A).expect("generated A is simple");
                let b = Polygon::new(polygon(sb, n, seed + 100), Input::B).expect("generated B is simple");
                let corr = if a.len() == b.len() {
                    Correspondence::Offset(seed as usize)
                } else {
                    Correspondence::Pairs(vec![(0, 0), (a.len() / 2, b.len() / 3)])
                };
                let d = compatible_triangulation(&a, &b, &corr).expect("dissection");
                let (pa, pb) =
                    shapespace::dissect::corresponding_boundaries(&a, &b, &corr).expect("boundaries");
                assert_valid(&d, pa.points(), pb.points());
                assert!(d.steiner() <= d.stats.steiner_bound);
                runs += 1;
            }
        }
    }
    assert_eq!(runs, 60);
}

#[test]
fn improvement_keeps_both_geometries_valid_and_never_adds_steiner_vertices() {
    use shapespace::dissect::{improve, ImproveOptions};
    for (k, &sa) in Shape::ALL.iter().enumerate() {
        let sb = Shape::ALL[(k + 1) % 4];
        for seed in 0..3u64 {
            let a = Polygon::new(polygon(sa, 50, seed), Input::A).expect("A");
            let b = Polygon::new(polygon(sb, 50, seed + 9), Input::B).expect("B");
            let corr = Correspondence::Pairs(vec![(0, 0), (5, 7)]);
            let d = compatible_triangulation(&a, &b, &corr).expect("dissection");
            let (e, s) = improve(&d, &ImproveOptions::default()).expect("improve");
            let (pa, pb) = shapespace::dissect::corresponding_boundaries(&a, &b, &corr).expect("boundaries");
            assert_valid(&e, pa.points(), pb.points());
            assert_eq!(s.steiner_before, d.steiner());
            assert_eq!(s.steiner_after, e.steiner());
            assert!(e.steiner() <= d.steiner());
        }
    }
}

#[test]
fn a_polygon_with_itself_needs_no_steiner_vertex() {
    // Every diagonal of A's image overlaps the same diagonal of B's: the overlay's
    // overlapping-edge case, with no crossing.
    for shape in Shape::ALL {
        let a = Polygon::new(polygon(shape, 60, 4), Input::A).expect("A");
        let d = compatible_triangulation(&a, &a, &Correspondence::Offset(0)).expect("dissection");
        assert_eq!(d.steiner(), 0, "{}", shape.name());
        assert_valid(&d, a.points(), a.points());
    }
}

#[test]
fn pairs_subdivide_the_shorter_chains() {
    // A square of 4 vertices against a 9-gon: pairs (0,0), (2,5) → chains of 2 and 2
    // edges in A against 5 and 4 in B: A gets 3 + 2 new vertices on its edges.
    let square = vec![[0.0, 0.0], [1.0, 0.0], [1.0, 1.0], [0.0, 1.0]];
    let a = Polygon::new(square.clone(), Input::A).expect("square");
    let nine: Vec<[f64; 2]> = (0..9)
        .map(|i| {
            let (s, c) = (std::f64::consts::TAU * i as f64 / 9.0).sin_cos();
            [c, s]
        })
        .collect();
    let b = Polygon::new(nine.clone(), Input::B).expect("9-gon");
    let corr = Correspondence::Pairs(vec![(0, 0), (2, 5)]);
    let (pa, pb) = shapespace::dissect::corresponding_boundaries(&a, &b, &corr).expect("boundaries");
    assert_eq!((pa.len(), pb.len()), (9, 9));
    assert_eq!(pb.points(), &nine[..]);
    // The square's corners stay, at the positions of the pairs and between them.
    assert_eq!(pa.points()[0], square[0]);
    assert_eq!(pa.points()[5], square[2]);
    assert!(square.iter().all(|p| pa.points().contains(p)));
    let d = compatible_triangulation(&a, &b, &corr).expect("dissection");
    assert_valid(&d, pa.points(), pb.points());
}

#[test]
fn bad_input_is_a_typed_error() {
    use shapespace::dissect::DissectError;
    let bowtie = vec![[0.0, 0.0], [1.0, 1.0], [1.0, 0.0], [0.0, 1.0]];
    assert!(matches!(
        Polygon::new(bowtie, Input::A),
        Err(DissectError::NotSimple {
            polygon: Input::A,
            ..
        })
    ));
    // A vertex exactly on a non-adjacent edge.
    let touching = vec![[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [1.0, 0.0], [0.0, 2.0]];
    assert!(matches!(
        Polygon::new(touching, Input::B),
        Err(DissectError::NotSimple { .. })
    ));
    assert!(matches!(
        Polygon::new(vec![[0.0, 0.0], [1.0, 0.0]], Input::A),
        Err(DissectError::TooFew { count: 2 })
    ));
    let a = Polygon::new(polygon(Shape::Star, 20, 1), Input::A).expect("A");
    let b = Polygon::new(polygon(Shape::Star, 24, 2), Input::B).expect("B");
    let r = compatible_triangulation(&a, &b, &Correspondence::Offset(0));
    assert!(matches!(r, Err(DissectError::CountMismatch { a: 20, b: 24 })));
    let crossed = Correspondence::Pairs(vec![(0, 0), (5, 10), (10, 5)]);
    assert!(matches!(
        compatible_triangulation(&a, &b, &crossed),
        Err(DissectError::BadPair { .. })
    ));
    assert!(matches!(
        shapespace::dissect::parse_points(b"1 2\n3 x\n"),
        Err(DissectError::BadLine { line: 2 })
    ));
}
