//! Writes `predicate_map.png` (or the path given): the sign of orient2d(p, (12, 12),
//! (24, 24)) for p on a 256 × 256 grid of spacing 2⁻⁵³ from (0.5, 0.5), naive `f64` on
//! the left, shapespace's exact predicate on the right. Blue: left of the line, red:
//! right, yellow: on it. The exact map is two half-planes split by one diagonal line;
//! the naive one is a scatter of wrong signs around it.

use shapespace::render::signmap::predicate_map;

fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "predicate_map.png".into());
    let (image, wrong) = predicate_map(256);
    match image.write_png(&path) {
        Ok(()) => println!("{path}: naive sign wrong at {wrong} of {} points", 256 * 256),
        Err(e) => {
            eprintln!("shapespace: {e}");
            std::process::exit(2);
        }
    }
}
