//! The one place the dissection paths factor a sparse SPD matrix: faer's sparse
//! Cholesky, factored once, solved per frame (to be swapped for the crate's `sparse`
//! module when it lands).

use super::DissectError;
use faer::linalg::solvers::SolveCore;
use faer::sparse::{SparseColMat, Triplet};
use faer::{Conj, Mat, Side};

/// A factored symmetric positive definite matrix.
pub(crate) struct Spd {
    llt: faer::sparse::linalg::solvers::Llt<usize, f64>,
    n: usize,
}

impl Spd {
    /// Factors the n × n matrix given by lower-triangle triplets `(row ≥ col, value)`
    /// (repeated entries add up).
    pub fn factor(n: usize, lower: &[(usize, usize, f64)]) -> Result<Spd, DissectError> {
        let triplets: Vec<Triplet<usize, usize, f64>> =
            lower.iter().map(|&(r, c, v)| Triplet::new(r, c, v)).collect();
        let m = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &triplets)
            .map_err(|e| DissectError::Solver(format!("{e:?}")))?;
        let llt = m
            .sp_cholesky(Side::Lower)
            .map_err(|e| DissectError::Solver(format!("{e:?}")))?;
        Ok(Spd { llt, n })
    }

    /// Solves for `columns` right-hand sides stored one after the other in `rhs`.
    pub fn solve(&self, rhs: &mut [f64], columns: usize) {
        let n = self.n;
        let mut b = Mat::<f64>::from_fn(n, columns, |i, j| rhs[j * n + i]);
        self.llt.solve_in_place_with_conj(Conj::No, b.as_mut());
        for j in 0..columns {
            for i in 0..n {
                rhs[j * n + i] = b[(i, j)];
            }
        }
    }
}
