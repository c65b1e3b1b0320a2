//! Sparse linear solves for fixed-boundary parameterizations, on `faer`.
//!
//! A fixed-boundary parameterization solves `A x = b` for the free vertices, where row `i`
//! is `Σ_j w_ij (x_i − x_j) = 0` with the fixed neighbours moved to `b`. The matrix is
//! assembled row by row straight from the half-edge structure into compressed columns
//! (no triplet sort): column `i` of the stored matrix holds row `i` of `A`, i.e. the stored
//! matrix is `Aᵀ`. For symmetric weights `Aᵀ = A` and only its lower triangle is stored for
//! a sparse Cholesky (`LLᵀ`, AMD ordering); otherwise the stored `Aᵀ` is factored by sparse
//! LU (partial pivoting, COLAMD ordering) and the transposed solve gives `A⁻¹ b`. Both
//! right-hand sides (u and v) are solved with one factorization.

use super::error::ParamError;
use faer::dyn_stack::{MemBuffer, MemStack};
use faer::sparse::linalg::cholesky::{
    factorize_symbolic_cholesky, CholeskySymbolicParams, SymmetricOrdering,
};
use faer::sparse::linalg::lu::{factorize_symbolic_lu, LuSymbolicParams, NumericLu};
use faer::sparse::{SparseColMat, SymbolicSparseColMat};
use faer::{Conj, Mat, Par, Side};

/// Sequential on purpose: on this 2-core machine faer's parallel supernodal triangular
/// solves were up to 20× slower than the sequential ones when the cores were shared
/// (measured at 100k unknowns), and the factorization gained nothing measurable.
const PAR: Par = Par::Seq;

/// Which factorization solved a system.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub enum Factorization {
    /// Sparse Cholesky of a symmetric positive definite matrix.
    Cholesky,
    /// Sparse LU with partial pivoting.
    Lu,
}

/// A square sparse matrix stored by compressed columns; column `i` holds the equation of
/// unknown `i` (see the module doc). Row indices within a column are strictly increasing.
#[derive(Clone, Debug, Default)]
pub struct ColumnSystem {
    n: usize,
    col_ptr: Vec<usize>,
    row_idx: Vec<usize>,
    values: Vec<f64>,
}

impl ColumnSystem {
    /// An empty system that will have `n` unknowns and about `nnz` stored entries.
    pub fn with_capacity(n: usize, nnz: usize) -> ColumnSystem {
        let mut col_ptr = Vec::with_capacity(n + 1);
        col_ptr.push(0);
        ColumnSystem {
            n,
            col_ptr,
            row_idx: Vec::with_capacity(nnz),
            values: Vec::with_capacity(nnz),
        }
    }

    /// Appends the next column; `entries` are `(row, value)` pairs in any order with
    /// distinct rows (sorted here).
    pub fn push_column(&mut self, entries: &mut [(usize, f64)]) {
        entries.sort_unstable_by_key(|e| e.0);
        for &(r, x) in entries.iter() {
            debug_assert!(r < self.n);
            self.row_idx.push(r);
            self.values.push(x);
        }
        self.col_ptr.push(self.row_idx.len());
    }

    /// Number of unknowns.
    pub fn len(&self) -> usize {
        self.n
    }

    /// True when there are no unknowns.
    pub fn is_empty(&self) -> bool {
        self.n == 0
    }

    fn matrix(self) -> SparseColMat<usize, f64> {
        debug_assert_eq!(self.col_ptr.len(), self.n + 1);
        let symbolic = SymbolicSparseColMat::new_checked(self.n, self.n, self.col_ptr, None, self.row_idx);
        SparseColMat::new(symbolic, self.values)
    }

    /// Solves `A x = rhs` in place for a symmetric positive definite `A` whose lower
    /// triangle was pushed (column `i` holds rows `≥ i`). AMD ordering, sequential.
    ///
    /// # Errors
    /// [`ParamError::Solver`] when the matrix is not positive definite.
    pub fn solve_cholesky_lower(self, rhs: &mut Mat<f64>) -> Result<(), ParamError> {
        if self.n == 0 {
            return Ok(());
        }
        let fail = |message: String| ParamError::Solver {
            solver: "Cholesky",
            message,
        };
        let a = self.matrix();
        let symbolic = factorize_symbolic_cholesky(
            a.symbolic(),
            Side::Lower,
            SymmetricOrdering::Amd,
            CholeskySymbolicParams::default(),
        )
        .map_err(|e| fail(format!("{e:?}")))?;
        let mut values = vec![0.0f64; symbolic.len_val()];
        let mut mem =
            MemBuffer::try_new(symbolic.factorize_numeric_llt_scratch::<f64>(PAR, Default::default()))
                .map_err(|e| fail(format!("{e:?}")))?;
        let llt = symbolic
            .factorize_numeric_llt::<f64>(
                &mut values,
                a.as_ref(),
                Side::Lower,
                Default::default(),
                PAR,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .map_err(|e| fail(format!("{e:?}")))?;
        let mut mem = MemBuffer::try_new(symbolic.solve_in_place_scratch::<f64>(rhs.ncols(), PAR))
            .map_err(|e| fail(format!("{e:?}")))?;
        llt.solve_in_place_with_conj(Conj::No, rhs.as_mut(), PAR, MemStack::new(&mut mem));
        Ok(())
    }

    /// Solves `A x = rhs` in place where column `i` pushed holds row `i` of `A` (the stored
    /// matrix is `Aᵀ`). COLAMD ordering, partial pivoting, sequential.
    ///
    /// # Errors
    /// [`ParamError::Solver`] when the matrix is singular.
    pub fn solve_lu_rows(self, rhs: &mut Mat<f64>) -> Result<(), ParamError> {
        if self.n == 0 {
            return Ok(());
        }
        let fail = |message: String| ParamError::Solver {
            solver: "LU",
            message,
        };
        let a = self.matrix();
        let symbolic = factorize_symbolic_lu(a.symbolic(), LuSymbolicParams::default())
            .map_err(|e| fail(format!("{e:?}")))?;
        let mut numeric = NumericLu::<usize, f64>::new();
        let mut mem =
            MemBuffer::try_new(symbolic.factorize_numeric_lu_scratch::<f64>(PAR, Default::default()))
                .map_err(|e| fail(format!("{e:?}")))?;
        let lu = symbolic
            .factorize_numeric_lu::<f64>(
                &mut numeric,
                a.as_ref(),
                PAR,
                MemStack::new(&mut mem),
                Default::default(),
            )
            .map_err(|e| fail(format!("{e:?}")))?;
        let mut mem = MemBuffer::try_new(symbolic.solve_transpose_in_place_scratch::<f64>(rhs.ncols(), PAR))
            .map_err(|e| fail(format!("{e:?}")))?;
        lu.solve_transpose_in_place_with_conj(Conj::No, rhs.as_mut(), PAR, MemStack::new(&mut mem));
        if rhs.col_iter().any(|c| c.iter().any(|x| !x.is_finite())) {
            return Err(fail("singular matrix (non-finite solution)".into()));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The 1-D Laplacian tridiag(−1, 2, −1) with x = (1, 2, 3): b = (0, 0, 4).
    #[test]
    fn cholesky_and_lu_solve_a_small_laplacian() {
        let build = |lower_only: bool| {
            let mut s = ColumnSystem::with_capacity(3, 9);
            for i in 0..3usize {
                let mut col = vec![(i, 2.0)];
                if i > 0 && !lower_only {
                    col.push((i - 1, -1.0));
                }
                if i < 2 {
                    col.push((i + 1, -1.0));
                }
                s.push_column(&mut col);
            }
            s
        };
        let rhs0 = Mat::from_fn(3, 2, |i, j| if i == 2 { 4.0 * (j + 1) as f64 } else { 0.0 });
        let mut a = rhs0.clone();
        build(true).solve_cholesky_lower(&mut a).expect("spd");
        let mut b = rhs0.clone();
        build(false).solve_lu_rows(&mut b).expect("nonsingular");
        for i in 0..3 {
            for j in 0..2 {
                let want = (i + 1) as f64 * (j + 1) as f64;
                assert!((a[(i, j)] - want).abs() < 1e-14, "cholesky {i},{j}");
                assert!((b[(i, j)] - want).abs() < 1e-14, "lu {i},{j}");
            }
        }
    }

    /// A nonsymmetric 2×2 system: rows (2, 1; 0, 1) x = (3, 1) gives x = (1, 1); a wrong
    /// transpose would give (1, 1/2 ...) instead.
    #[test]
    fn lu_solves_rows_not_columns() {
        let mut s = ColumnSystem::with_capacity(2, 3);
        s.push_column(&mut [(0, 2.0), (1, 1.0)]); // row 0: 2 x0 + 1 x1
        s.push_column(&mut [(1, 1.0)]); // row 1: x1
        let mut rhs = Mat::from_fn(2, 1, |i, _| if i == 0 { 3.0 } else { 1.0 });
        s.solve_lu_rows(&mut rhs).expect("nonsingular");
        assert!((rhs[(0, 0)] - 1.0).abs() < 1e-15 && (rhs[(1, 0)] - 1.0).abs() < 1e-15);
    }
}
