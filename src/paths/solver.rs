//! The one sparse factorization the paths use: a symmetric positive definite matrix,
//! factored once, solved for three columns (x, y, z) per frame.

use faer::linalg::solvers::Solve;
use faer::sparse::linalg::solvers::Llt;
use faer::sparse::{SparseColMat, Triplet};
use faer::{Mat, Side};

use super::PathError;
use crate::kernel::Point3;

/// A factored symmetric positive definite matrix.
pub(crate) struct SpdFactor {
    n: usize,
    llt: Llt<usize, f64>,
}

impl SpdFactor {
    /// Factors the `n × n` matrix with entries `triplets` (duplicates summed; both
    /// triangles given).
    pub(crate) fn new(n: usize, triplets: &[(u32, u32, f64)]) -> Result<SpdFactor, PathError> {
        let entries: Vec<Triplet<usize, usize, f64>> = triplets
            .iter()
            .map(|&(r, c, v)| Triplet::new(r as usize, c as usize, v))
            .collect();
        let a = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &entries)
            .map_err(|e| PathError::Solver(format!("{e:?}")))?;
        let llt = a
            .sp_cholesky(Side::Lower)
            .map_err(|e| PathError::Solver(format!("not positive definite ({e:?})")))?;
        Ok(SpdFactor { n, llt })
    }

    /// Solves `A X = B` in place, one point per unknown.
    pub(crate) fn solve(&self, b: &mut [Point3]) {
        debug_assert_eq!(b.len(), self.n);
        let mut m = Mat::<f64>::from_fn(self.n, 3, |i, k| b[i][k]);
        self.llt.solve_in_place(m.as_mut());
        for (i, p) in b.iter_mut().enumerate() {
            *p = [m[(i, 0)], m[(i, 1)], m[(i, 2)]];
        }
    }
}
