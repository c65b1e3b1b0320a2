//! Per-vertex transition times (thesis 4.3): the change from V0 to V1 can travel across
//! the shape instead of happening everywhere at once.
//!
//! Vertex i has a start `sᵢ ∈ [0, 1]` (where it sits along the sweep) and the blend width
//! `w ∈ (0, 1]`; its progress at time t is `τᵢ(t) = clamp((t − (1 − w) sᵢ) / w, 0, 1)`.
//! So every vertex is at 0 when t = 0 and at 1 when t = 1, a vertex with s = 0 starts at
//! once, one with s = 1 finishes last, and two vertices whose starts differ by Δs are at
//! most `(1 − w) Δs / w` apart in progress.

use super::PathError;
use crate::kernel::Point3;

/// Where the transition starts and where it ends.
#[derive(Clone, Debug, PartialEq)]
pub enum Sweep {
    /// Everywhere at once: `τᵢ(t) = t`.
    Uniform,
    /// Along a coordinate axis of V0 (0 = x, 1 = y, 2 = z): from the smallest coordinate
    /// to the largest.
    Axis(usize),
    /// One start per vertex, in [0, 1].
    Starts(Vec<f64>),
}

/// Transition progress per vertex and time.
#[derive(Clone, Debug, PartialEq)]
pub struct Transitions {
    starts: Vec<f64>,
    width: f64,
}

impl Transitions {
    /// The transitions of `sweep` over rest positions `v0`, with blend width `width`
    /// (ignored for [`Sweep::Uniform`]).
    ///
    /// # Errors
    /// [`PathError::Transitions`] for a width outside (0, 1], an axis past 2, or starts
    /// that are not one finite value in [0, 1] per vertex.
    pub fn new(sweep: &Sweep, v0: &[Point3], width: f64) -> Result<Transitions, PathError> {
        let bad = |m: String| Err(PathError::Transitions(m));
        match sweep {
            Sweep::Uniform => Ok(Transitions {
                starts: vec![0.0; v0.len()],
                width: 1.0,
            }),
            _ if !(width > 0.0 && width <= 1.0) => bad(format!("blend width {width} is not in (0, 1]")),
            Sweep::Axis(axis) if *axis > 2 => bad(format!("axis {axis} is not 0, 1 or 2")),
            Sweep::Axis(axis) => {
                let (lo, hi) = v0.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
                    (lo.min(p[*axis]), hi.max(p[*axis]))
                });
                let span = hi - lo;
                let starts = v0
                    .iter()
                    .map(|p| {
                        if span > 0.0 {
                            ((p[*axis] - lo) / span).clamp(0.0, 1.0)
                        } else {
                            0.0
                        }
                    })
                    .collect();
                Ok(Transitions { starts, width })
            }
            Sweep::Starts(s) => {
                if s.len() != v0.len() {
                    return bad(format!("{} values for {} vertices", s.len(), v0.len()));
                }
                if let Some(i) = s.iter().position(|x| !(0.0..=1.0).contains(x)) {
                    return bad(format!("value {} of vertex {i} is not in [0, 1]", s[i]));
                }
                Ok(Transitions {
                    starts: s.clone(),
                    width,
                })
            }
        }
    }

    /// The progress `τᵢ(t)` of vertex `i`.
    #[inline]
    pub fn progress(&self, i: usize, t: f64) -> f64 {
        if self.width == 1.0 {
            // No sweep: τ = t, which also extrapolates outside [0, 1].
            return t;
        }
        if t <= 0.0 {
            0.0
        } else if t >= 1.0 {
            1.0
        } else {
            ((t - (1.0 - self.width) * self.starts[i]) / self.width).clamp(0.0, 1.0)
        }
    }

    /// True when every vertex moves with progress t (no sweep, or a blend width of 1).
    pub fn is_uniform(&self) -> bool {
        self.width == 1.0
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_sweep_along_x_starts_at_the_left_and_ends_at_the_right() {
        let v0 = vec![[0.0, 5.0, 1.0], [1.0, 0.0, 0.0], [2.0, -1.0, 3.0]];
        let tr = Transitions::new(&Sweep::Axis(0), &v0, 0.5).expect("valid");
        // Starts 0, 0.5, 1 → begin at t = 0, 0.25, 0.5 and end at t = 0.5, 0.75, 1.
        assert_eq!(tr.progress(0, 0.25), 0.5);
        assert_eq!(tr.progress(1, 0.25), 0.0);
        assert_eq!(tr.progress(1, 0.5), 0.5);
        assert_eq!(tr.progress(2, 0.5), 0.0);
        assert_eq!(tr.progress(2, 0.75), 0.5);
        for i in 0..3 {
            assert_eq!(tr.progress(i, 0.0), 0.0);
            assert_eq!(tr.progress(i, 1.0), 1.0);
        }
        assert!(!tr.is_uniform());
    }

    #[test]
    fn bad_tables_are_refused() {
        let v0 = vec![[0.0; 3]; 2];
        assert!(Transitions::new(&Sweep::Axis(3), &v0, 0.5).is_err());
        assert!(Transitions::new(&Sweep::Axis(0), &v0, 0.0).is_err());
        assert!(Transitions::new(&Sweep::Starts(vec![0.5]), &v0, 0.5).is_err());
        assert!(Transitions::new(&Sweep::Starts(vec![0.5, 1.5]), &v0, 0.5).is_err());
        assert!(Transitions::new(&Sweep::Starts(vec![0.5, f64::NAN]), &v0, 0.5).is_err());
        let u = Transitions::new(&Sweep::Uniform, &v0, 0.0).expect("width ignored");
        assert_eq!(u.progress(1, 0.3), 0.3);
        assert!(u.is_uniform());
    }
}
