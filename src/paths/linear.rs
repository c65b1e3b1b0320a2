//! The linear path: every vertex on the straight line from V0 to V1.

use rayon::prelude::*;

use super::{check_output, endpoints, PathError, VertexPath};
use crate::kernel::{vec, Point3};
use crate::mesh::ShapeSet;

/// `V(t) = (1 − t) V0 + t V1`, per vertex, in parallel (memory-bound).
#[derive(Clone, Debug)]
pub struct Linear {
    v0: Vec<Point3>,
    v1: Vec<Point3>,
}

impl Linear {
    /// The linear path from geometry 0 to geometry 1 of `shapes`.
    ///
    /// # Errors
    /// [`PathError::TooFewShapes`].
    pub fn new(shapes: &ShapeSet) -> Result<Linear, PathError> {
        let (v0, v1) = endpoints(shapes)?;
        Ok(Linear {
            v0: v0.to_vec(),
            v1: v1.to_vec(),
        })
    }
}

impl VertexPath for Linear {
    fn vertex_count(&self) -> usize {
        self.v0.len()
    }

    fn eval_into(&self, t: f64, out: &mut [Point3]) -> Result<(), PathError> {
        check_output(out, self.v0.len())?;
        // At t = 1, lerp's a + 1·(b − a) can miss b by an ulp; the endpoints are exact.
        if t == 1.0 {
            out.copy_from_slice(&self.v1);
            return Ok(());
        }
        out.par_iter_mut()
            .with_min_len(4096)
            .zip(self.v0.par_iter().zip(self.v1.par_iter()))
            .for_each(|(o, (&p, &q))| *o = vec::lerp(p, q, t));
        Ok(())
    }
}
