//! A picture of why the kernel is exact: the sign of orient2d on a fine grid near three
//! almost collinear points, computed naively in `f64` (left) and by the crate's exact
//! [`orient2d`] (right).

use super::image::Image;
use crate::kernel::plane::orient2d;
use crate::kernel::{Point2, Sign};

/// The fixed points of the map: the grid point `p` is tested against the line `q r`,
/// which passes exactly through (0.5, 0.5), the grid's corner.
pub const LINE: [Point2; 2] = [[12.0, 12.0], [24.0, 24.0]];

/// The grid spacing: one ulp of 0.5 (2⁻⁵³).
pub const STEP: f64 = 1.0 / 9_007_199_254_740_992.0;

/// Colours of the three signs: positive (left of q → r), zero, negative.
pub const COLOURS: [[u8; 3]; 3] = [[66, 110, 230], [250, 220, 60], [220, 60, 50]];

/// The grid point of column `i`, row `j` (row 0 at the top, y growing upwards).
pub fn grid_point(i: u32, j: u32, size: u32) -> Point2 {
    [0.5 + i as f64 * STEP, 0.5 + (size - 1 - j) as f64 * STEP]
}

/// orient2d(p, q, r) as the textbook formula in `f64`, which rounds.
pub fn naive_orient2d(p: Point2, q: Point2, r: Point2) -> Sign {
    Sign::of((q[0] - p[0]) * (r[1] - p[1]) - (q[1] - p[1]) * (r[0] - p[0]))
}

fn colour(s: Sign) -> [u8; 3] {
    match s {
        Sign::Positive => COLOURS[0],
        Sign::Zero => COLOURS[1],
        Sign::Negative => COLOURS[2],
    }
}

/// The two maps of `size × size` grid points side by side (8 grey columns apart), and
/// the number of grid points where the naive sign is wrong.
pub fn predicate_map(size: u32) -> (Image, usize) {
    let mut naive = Image::filled(size, size, [0; 3]);
    let mut exact = naive.clone();
    let mut wrong = 0;
    for j in 0..size {
        for i in 0..size {
            let p = grid_point(i, j, size);
            let (sn, se) = (naive_orient2d(p, LINE[0], LINE[1]), orient2d(p, LINE[0], LINE[1]));
            wrong += usize::from(sn != se);
            naive.set(i, j, colour(sn));
            exact.set(i, j, colour(se));
        }
    }
    (Image::hstack(&[naive, exact], 8, [128, 128, 128]), wrong)
}
