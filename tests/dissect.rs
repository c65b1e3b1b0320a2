//! Compatible triangulations on generated polygon pairs: exactly valid (an independent
//! exact check of every triangle's orientation and of the boundary), counts in range.

use shapespace::dissect::shapes::{polygon, Shape};
use shapespace::dissect::{compatible_triangulation, Correspondence, Dissection, Polygon};
use shapespace::kernel::plane::orient2d;
use shapespace::kernel::Sign;

/// Independent exact check: every triangle counterclockwise in both geometries, and
/// the boundary vertices sit exactly at the polygon's points.
fn assert_valid(d: &Dissection, pa: &[[f64; 2]], pb: &[[f64; 2]]) {
    for t in d.triangles() {
        let [i, j, k] = t.map(|v| v as usize);
        for (g, name) in [(d.a.values(), 'A'), (d.b.values(), 'B')] {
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
                let a = Polygon::new(polygon(sa, n, seed), 'A').expect("generated A is simple");
                let b = Polygon::new(polygon(sb, n, seed + 100), 'B').expect("generated B is simple");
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
