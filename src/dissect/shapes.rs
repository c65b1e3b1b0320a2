//! Seeded polygon generators for tests, benchmarks and fuzzing: star-shaped, spiral and
//! comb polygons, and rectilinear combs on the integer grid with collinear boundary
//! vertices. Every output is simple by construction (and [`super::Polygon::new`] checks
//! it exactly).

use crate::kernel::Point2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::TAU;

/// The generated classes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shape {
    /// Star-shaped from the origin: sorted random angles, random radii in [0.3, 1].
    Star,
    /// A strip wound three times around the origin.
    Spiral,
    /// Teeth of random depth on a base bar.
    Comb,
    /// A rectilinear comb on the integer grid whose sides carry extra collinear vertices.
    Collinear,
}

impl Shape {
    /// All classes.
    pub const ALL: [Shape; 4] = [Shape::Star, Shape::Spiral, Shape::Comb, Shape::Collinear];

    /// The class's name.
    pub fn name(self) -> &'static str {
        match self {
            Shape::Star => "star",
            Shape::Spiral => "spiral",
            Shape::Comb => "comb",
            Shape::Collinear => "collinear",
        }
    }
}

/// A counterclockwise polygon of the class with about `n` (≥ 8) vertices (exactly `n`
/// for `Star` and `Spiral`), from `seed`.
pub fn polygon(shape: Shape, n: usize, seed: u64) -> Vec<Point2> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let n = n.max(8);
    match shape {
        Shape::Star => {
            let mut angles: Vec<f64> = (0..n)
                .map(|i| (i as f64 + rng.random_range(0.1..0.9)) / n as f64)
                .collect();
            angles.sort_by(f64::total_cmp);
            angles
                .iter()
                .map(|&a| {
                    let r = rng.random_range(0.3..1.0);
                    let (s, c) = (TAU * a).sin_cos();
                    [r * c, r * s]
                })
                .collect()
        }
        Shape::Spiral => {
            // Outer arm out, inner arm back; radius grows 1 per turn, strip width 0.5.
            let m = n / 2;
            let turns = 3.0;
            let phase = rng.random_range(0.0..TAU);
            let arm = |u: f64, inner: bool| {
                let th = turns * TAU * u;
                let r = 1.0 + th / TAU + if inner { 0.0 } else { 0.5 };
                let (s, c) = (th + phase).sin_cos();
                [r * c, r * s]
            };
            let mut pts: Vec<Point2> = (0..m).map(|k| arm(k as f64 / (m - 1) as f64, true)).collect();
            let o = n - m;
            pts.extend((0..o).rev().map(|k| arm(k as f64 / (o - 1) as f64, false)));
            // Outer arm first reversed makes the loop clockwise; fix the orientation.
            pts.reverse();
            pts
        }
        Shape::Comb => {
            let teeth = (n / 4).max(2);
            let mut pts = vec![[teeth as f64, -1.0], [teeth as f64, 0.0]];
            // Teeth from right to left, on top of the bar [0, teeth] × [−1, 0].
            for k in (0..teeth).rev() {
                let h = rng.random_range(1.0..4.0);
                let x = k as f64;
                pts.push([x + 0.8, h]);
                pts.push([x + 0.2, h]);
                pts.push([x + 0.2, 0.0]);
                if k > 0 {
                    pts.push([x, 0.0]);
                }
            }
            pts.push([0.0, 0.0]);
            pts.push([0.0, -1.0]);
            pts.dedup();
            pts
        }
        Shape::Collinear => {
            // Integer rectilinear comb; every side split into unit steps (collinear
            // vertices, exactly), teeth of height 1..4.
            let teeth = (n / 12).max(2) as i64;
            let mut corners: Vec<(i64, i64)> = vec![(2 * teeth, -2), (2 * teeth, 0)];
            for k in (0..teeth).rev() {
                let h = rng.random_range(1..5);
                corners.push((2 * k + 1, 0));
                corners.push((2 * k + 1, h));
                corners.push((2 * k, h));
                corners.push((2 * k, 0));
            }
            corners.push((0, -2));
            corners.dedup();
            let mut pts = Vec::new();
            let c = corners.len();
            for i in 0..c {
                let (p, q) = (corners[i], corners[(i + 1) % c]);
                let steps = (q.0 - p.0).abs().max((q.1 - p.1).abs());
                for s in 0..steps {
                    pts.push([
                        (p.0 + (q.0 - p.0) * s / steps) as f64,
                        (p.1 + (q.1 - p.1) * s / steps) as f64,
                    ]);
                }
            }
            pts.dedup();
            pts
        }
    }
}
