//! Errors of the sparse solver.

/// Why a sparse matrix could not be built, factored or solved with. Each variant names the
/// offending entry, unknown or length.
#[derive(Clone, Debug, PartialEq, Eq, thiserror::Error)]
pub enum SparseError {
    /// A triplet's row or column is not below the matrix order.
    #[error("entry ({row}, {col}) is outside the {n}×{n} matrix")]
    IndexOutOfRange {
        /// Its row.
        row: u32,
        /// Its column.
        col: u32,
        /// The matrix order.
        n: usize,
    },
    /// A matrix entry (after summing duplicates) is not finite.
    #[error("matrix entry ({row}, {col}) is not finite")]
    NonFiniteEntry {
        /// Its row.
        row: usize,
        /// Its column.
        col: usize,
    },
    /// A right-hand side value is not finite.
    #[error("right-hand side value in row {row}, column {column} is not finite")]
    NonFiniteRhs {
        /// The unknown.
        row: usize,
        /// The right-hand side.
        column: usize,
    },
    /// The matrix factored is not of the pattern the analysis was made for.
    #[error("the matrix does not have the analysed pattern: {reason}")]
    PatternMismatch {
        /// What differs, in words.
        reason: &'static str,
    },
    /// Cholesky was asked for a matrix that is not symmetric.
    #[error("not symmetric: entry ({row}, {col}) differs from ({col}, {row}) or has no partner")]
    NotSymmetric {
        /// Row of the entry.
        row: usize,
        /// Column of the entry.
        col: usize,
    },
    /// A Cholesky pivot is not positive and finite: the matrix is not numerically
    /// positive definite.
    #[error("not positive definite: the pivot of unknown {unknown} is not positive")]
    NotPositiveDefinite {
        /// The unknown (original numbering) whose pivot failed.
        unknown: usize,
    },
    /// Even the LU with partial pivoting failed, or its solution is not finite.
    #[error("singular matrix ({reason})")]
    Singular {
        /// What showed it.
        reason: String,
    },
    /// A right-hand side block does not have one row per unknown.
    #[error("right-hand side has {given} values, expected {expected}")]
    RhsLength {
        /// Values given.
        given: usize,
        /// Unknowns × columns.
        expected: usize,
    },
    /// The matrix order does not fit the solver's 32-bit indices.
    #[error("a {n}×{n} matrix is too large (the order must be below 2³² − 1)")]
    TooLarge {
        /// The order asked for.
        n: usize,
    },
}
