//! The general fallback: faer's sparse LU with partial pivoting (COLAMD ordering), kept
//! so that it can solve many times. The matrix comes by rows, which faer reads as the
//! columns of `Aᵀ`; the solve is then faer's transposed one.

use super::error::SparseError;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::reborrow::{Reborrow, ReborrowMut};
use faer::sparse::linalg::lu::{factorize_symbolic_lu, LuRef, LuSymbolicParams, NumericLu, SymbolicLu};
use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use faer::{Conj, MatMut, Par};

/// Sequential on purpose: on a 2-core machine faer's parallel supernodal triangular solves
/// were up to 20× slower than the sequential ones when the cores were shared (measured at
/// 100k unknowns), and the factorization gained nothing measurable.
const PAR: Par = Par::Seq;

/// An LU factorization with partial pivoting of a square matrix given by rows.
#[derive(Debug)]
pub struct PivotingLu {
    symbolic: SymbolicLu<usize>,
    numeric: NumericLu<usize, f64>,
}

impl PivotingLu {
    /// Factors the `n × n` matrix whose row `i` is `col[ptr[i]..ptr[i + 1]]` (strictly
    /// increasing) with the values `val` alike.
    ///
    /// # Errors
    /// [`SparseError::Singular`] when faer's factorization fails.
    pub fn new(n: usize, ptr: &[usize], col: &[u32], val: &[f64]) -> Result<PivotingLu, SparseError> {
        let singular = |e: &dyn std::fmt::Debug| SparseError::Singular {
            reason: format!("LU with partial pivoting: {e:?}"),
        };
        let idx: Vec<usize> = col.iter().map(|&c| c as usize).collect();
        let pattern = SymbolicSparseColMat::new_checked(n, n, ptr.to_vec(), None, idx);
        let a = SparseColMat::new(pattern, val.to_vec());
        let symbolic =
            factorize_symbolic_lu(a.symbolic(), LuSymbolicParams::default()).map_err(|e| singular(&e))?;
        let mut numeric = NumericLu::<usize, f64>::new();
        let mut mem = MemBuffer::new(symbolic.factorize_numeric_lu_scratch::<f64>(PAR, Default::default()));
        symbolic
            .factorize_numeric_lu::<f64>(
                &mut numeric,
                a.as_ref(),
                PAR,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .map_err(|e| singular(&e))?;
        Ok(PivotingLu { symbolic, numeric })
    }

    /// Solves `A X = B` in place (`B` with one row per unknown, any number of columns).
    ///
    /// # Errors
    /// [`SparseError::Singular`] when the solution is not finite.
    pub fn solve_in_place(&self, mut rhs: MatMut<'_, f64>) -> Result<(), SparseError> {
        if self.symbolic.nrows() == 0 {
            return Ok(());
        }
        let mut mem = MemBuffer::new(
            self.symbolic
                .solve_transpose_in_place_scratch::<f64>(rhs.ncols(), PAR),
        );
        let lu = LuRef::new_unchecked(&self.symbolic, &self.numeric);
        lu.solve_transpose_in_place_with_conj(Conj::No, rhs.rb_mut(), PAR, MemStack::new(&mut mem));
        if rhs.rb().col_iter().any(|c| c.iter().any(|x| !x.is_finite())) {
            return Err(SparseError::Singular {
                reason: "non-finite solution of the LU with partial pivoting".into(),
            });
        }
        Ok(())
    }
}
