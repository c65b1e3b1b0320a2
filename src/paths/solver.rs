//! The one sparse factorization the paths use: a symmetric positive definite matrix,
//! factored once, solved for three columns (x, y, z) per frame.
//!
//! Sequential on purpose, as in `param`: faer's parallel supernodal triangular solves are
//! many times slower than the sequential ones when the two cores of this machine are
//! shared, and a frame is one solve.

use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, LltRef, SymbolicCholesky, SymmetricOrdering,
};
use faer::sparse::{SparseColMat, Triplet};
use faer::{Conj, Mat, Par, Side};

use super::PathError;
use crate::kernel::Point3;

const PAR: Par = Par::Seq;

/// A factored symmetric positive definite matrix.
pub(crate) struct SpdFactor {
    n: usize,
    symbolic: SymbolicCholesky<usize>,
    values: Vec<f64>,
}

impl SpdFactor {
    /// Factors the `n × n` matrix with entries `triplets` (duplicates summed; both
    /// triangles given, only the lower one is read).
    pub(crate) fn new(n: usize, triplets: &[(u32, u32, f64)]) -> Result<SpdFactor, PathError> {
        let fail = |what: &str, e: &dyn std::fmt::Debug| PathError::Solver(format!("{what} ({e:?})"));
        let entries: Vec<Triplet<usize, usize, f64>> = triplets
            .iter()
            .filter(|t| t.0 >= t.1)
            .map(|&(r, c, v)| Triplet::new(r as usize, c as usize, v))
            .collect();
        let a = SparseColMat::<usize, f64>::try_new_from_triplets(n, n, &entries)
            .map_err(|e| fail("assembling", &e))?;
        let symbolic = factorize_symbolic_cholesky(
            a.symbolic(),
            Side::Lower,
            SymmetricOrdering::Amd,
            CholeskySymbolicParams::default(),
        )
        .map_err(|e| fail("ordering", &e))?;
        let mut values = vec![0.0f64; symbolic.len_val()];
        let mut mem =
            MemBuffer::try_new(symbolic.factorize_numeric_llt_scratch::<f64>(PAR, Default::default()))
                .map_err(|e| fail("allocating", &e))?;
        symbolic
            .factorize_numeric_llt::<f64>(
                &mut values,
                a.as_ref(),
                Side::Lower,
                Default::default(),
                PAR,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .map_err(|e| fail("not positive definite", &e))?;
        Ok(SpdFactor { n, symbolic, values })
    }

    /// Solves `A X = B` in place, one point per unknown.
    pub(crate) fn solve(&self, b: &mut [Point3]) {
        debug_assert_eq!(b.len(), self.n);
        let mut m = Mat::<f64>::from_fn(self.n, 3, |i, k| b[i][k]);
        let mut mem = MemBuffer::new(self.symbolic.solve_in_place_scratch::<f64>(3, PAR));
        LltRef::new(&self.symbolic, &self.values).solve_in_place_with_conj(
            Conj::No,
            m.as_mut(),
            PAR,
            MemStack::new(&mut mem),
        );
        for (i, p) in b.iter_mut().enumerate() {
            *p = [m[(i, 0)], m[(i, 1)], m[(i, 2)]];
        }
    }
}
