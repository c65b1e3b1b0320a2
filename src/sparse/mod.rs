//! Sparse direct solves: analyse a pattern once, factor each matrix of that pattern once,
//! solve for any number of right-hand sides many times.
//!
//! ```
//! use shapespace::sparse::{Analysis, CsrMatrix, Factor};
//! // tridiag(−1, 2, −1) of order 3; x = (1, 2, 3) in one column, (2, 4, 6) in another.
//! let a = CsrMatrix::from_triplets(3, &[
//!     (0, 0, 2.0), (0, 1, -1.0), (1, 0, -1.0), (1, 1, 2.0),
//!     (1, 2, -1.0), (2, 1, -1.0), (2, 2, 2.0),
//! ])?;
//! let factor = Factor::cholesky(&Analysis::new(&a)?, &a)?;
//! let mut b = [[0.0, 0.0], [0.0, 0.0], [4.0, 8.0]];
//! factor.solve(&mut b)?;
//! assert!((b[2][0] - 3.0).abs() < 1e-14 && (b[2][1] - 6.0).abs() < 1e-14);
//! # Ok::<(), shapespace::sparse::SparseError>(())
//! ```
//!
//! The solver is multifrontal: supernodal Cholesky for symmetric positive definite
//! matrices, and LU *without pivoting* for matrices with a symmetric pattern whose pivots
//! stay positive (M-matrices, such as mean value weights give), both on one symbolic
//! analysis of the matrix graph; faer's sparse LU with partial pivoting takes over when a
//! pivot of the LU fails. Files by responsibility: `symbolic` (ordering, elimination
//! tree, supernodes), `matrix` (the matrix as the factorization reads it), `numeric`
//! (the factorization), `triangular` (the solves), `pivoting` (the fallback);
//! `csr` and `factor` are the public face: [`CsrMatrix`], [`Analysis`], [`Factor`].
//!
//! # Why not faer's sparse factorizations
//! On a 100k-vertex disk the factor has about 50k supernodes, 46k of them tiny (front
//! order below 16). faer's supernodal Cholesky spends a few µs of set-up per supernode,
//! more than the arithmetic of all small fronts together, and its sparse LU (partial
//! pivoting, COLAMD) takes several times the Cholesky time. Here small fronts cost little
//! more than their arithmetic, large fronts go through faer's dense kernels (`matmul`,
//! triangular solves: that is where the flops are), and a structurally symmetric matrix is
//! factored on the Cholesky pattern. `benches/sparse.rs` times each phase beside faer's: on
//! 100k-unknown systems the factor is 1.5–11× and the solve 1.2–46× faster than faer's
//! (parallel or sequential); the analysis is as fast, its ordering being faer's AMD.
//!
//! # Why no pivoting is safe for M-matrices
//! A row diagonally dominant M-matrix `M` (the mean value matrix: rows `Σ_j w_ij (x_i −
//! x_j)` with `w_ij > 0`, fixed neighbours moved to the right-hand side, strictly dominant
//! next to the boundary) stays one under any symmetric permutation `P M Pᵀ`. Gaussian
//! elimination without pivoting keeps every Schur complement of such a matrix an M-matrix:
//! pivots stay positive and the entries do not grow. Pivots are checked anyway: one that
//! is not positive and finite makes `numeric::factor` fail, and the caller falls back to
//! a pivoting LU.
//!
//! # Layout
//! `symbolic::Symbolic` holds a fill-reducing permutation (AMD from faer, or one given),
//! the elimination tree in postorder, relaxed supernodes and their row structures.
//! `numeric::factor` runs the multifrontal method in postorder with the update matrices
//! on one stack. Per supernode of `k` columns and `r` rows below its diagonal block the
//! factor keeps the `(k + r) × k` column panel of `L` (column-major; its top `k × k` block
//! holds `L₁₁` and, for LU, `U₁₁` above the diagonal) and, for LU, the `k × r` row panel
//! of `U` (column-major).

pub(crate) mod csr;
pub(crate) mod error;
pub(crate) mod factor;
pub(crate) mod matrix;
pub(crate) mod numeric;
pub(crate) mod pivoting;
pub(crate) mod symbolic;
pub(crate) mod triangular;

#[cfg(test)]
mod tests;

pub use csr::CsrMatrix;
pub use error::SparseError;
pub use factor::{Analysis, Factor, Method};
