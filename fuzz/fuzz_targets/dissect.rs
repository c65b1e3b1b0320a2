//! Fuzzes the polygon reader and the compatible triangulation: the bytes are read as a
//! polygon text (any bytes: most are rejected with a typed error), or two polygons are
//! made of small integer points (so collinear vertices, touching edges and repeated
//! points are common) with an offset or a pairs list.
//!
//! Invariants: no panic; every result passes the exact check of `Dissection::new` (it is
//! re-run here on the improved dissection too), every triangle is counterclockwise in
//! both geometries (exact `orient2d`), and the boundary is the input polygons' points.
#![no_main]

use arbitrary::Arbitrary;
use libfuzzer_sys::fuzz_target;
use shapespace::mesh::Input as Which;
use shapespace::dissect::{
    compatible_triangulation, corresponding_boundaries, improve, parse_points, Correspondence, ImproveOptions, Polygon,
};
use shapespace::kernel::plane::orient2d;
use shapespace::kernel::Sign;

#[derive(Arbitrary, Debug)]
enum Input {
    Text(Vec<u8>),
    Grid {
        a: Vec<(i8, i8)>,
        b: Vec<(i8, i8)>,
        offset: u8,
        pairs: Option<Vec<(u8, u8)>>,
    },
}

fuzz_target!(|input: Input| {
    match input {
        Input::Text(bytes) => {
            if let Ok(points) = parse_points(&bytes) {
                let _ = Polygon::new(points, Which::A);
            }
        }
        Input::Grid { a, b, offset, pairs } => {
            let pts = |v: &[(i8, i8)]| v.iter().map(|&(x, y)| [x as f64, y as f64]).collect::<Vec<_>>();
            let (Ok(pa), Ok(pb)) = (Polygon::new(pts(&a), Which::A), Polygon::new(pts(&b), Which::B)) else {
                return;
            };
            let corr = match pairs {
                Some(p) => Correspondence::Pairs(p.iter().map(|&(i, j)| (i as usize, j as usize)).collect()),
                None => Correspondence::Offset(offset as usize),
            };
            let Ok(d) = compatible_triangulation(&pa, &pb, &corr) else {
                return;
            };
            let (ba, bb) = corresponding_boundaries(&pa, &pb, &corr).expect("boundaries worked once");
            let (d2, _) = improve(&d, &ImproveOptions::default()).expect("improvement keeps validity");
            for d in [&d, &d2] {
                for t in d.triangles() {
                    let [i, j, k] = t.map(|v| v as usize);
                    assert_eq!(orient2d(d.a.values()[i], d.a.values()[j], d.a.values()[k]), Sign::Positive);
                    assert_eq!(orient2d(d.b.values()[i], d.b.values()[j], d.b.values()[k]), Sign::Positive);
                }
                assert_eq!(&d.a.values()[..d.boundary], ba.points());
                assert_eq!(&d.b.values()[..d.boundary], bb.points());
            }
        }
    }
});
