//! The one sparse factorization the paths use: a symmetric positive definite matrix,
//! analysed and factored once by [`crate::sparse`], solved for three columns (x, y, z)
//! per frame.

use super::PathError;
use crate::kernel::Point3;
use crate::sparse::{Analysis, CsrMatrix, Factor};

/// A factored symmetric positive definite matrix.
pub(crate) struct SpdFactor {
    factor: Factor,
}

impl SpdFactor {
    /// Factors the `n × n` matrix with entries `triplets` (duplicates summed; both
    /// triangles given).
    pub(crate) fn new(n: usize, triplets: &[(u32, u32, f64)]) -> Result<SpdFactor, PathError> {
        let a = CsrMatrix::from_triplets(n, triplets)?;
        let factor = Factor::cholesky(&Analysis::new(&a)?, &a)?;
        Ok(SpdFactor { factor })
    }

    /// Solves `A X = B` in place, one point per unknown.
    pub(crate) fn solve(&self, b: &mut [Point3]) -> Result<(), PathError> {
        Ok(self.factor.solve(b)?)
    }
}
