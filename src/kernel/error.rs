//! Errors of the kernel: invalid input directions and violated arc preconditions.

/// Why a kernel input was refused. Small and `Copy`, so it can be returned from hot paths.
#[derive(Clone, Copy, Debug, PartialEq, Eq, thiserror::Error)]
pub enum KernelError {
    /// A coordinate is NaN or infinite (`axis` 0, 1 or 2).
    #[error("direction has a non-finite coordinate on axis {axis}")]
    NonFiniteDirection {
        /// The offending axis.
        axis: usize,
    },
    /// The zero vector is not a direction.
    #[error("the zero vector is not a direction")]
    ZeroDirection,
    /// The endpoints of a great arc are antipodal, so no minor arc joins them: the arc
    /// (`0` = first, `1` = second argument pair) is undefined.
    #[error("great arc {arc} has antipodal endpoints, so its minor arc is undefined")]
    AntipodalArc {
        /// Which arc: `0` for `a b`, `1` for `c d`.
        arc: usize,
    },
    /// A matrix handed to the polar decomposition has a NaN or infinite entry.
    #[error("matrix has a non-finite entry")]
    NonFiniteMatrix,
    /// The SVD behind the polar decomposition did not converge.
    #[error("singular value decomposition did not converge")]
    NoConvergence,
    /// The polar decomposition could not produce a rotation orthonormal to rounding that
    /// reproduces the matrix to rounding.
    #[error("polar decomposition found no rotation accurate to rounding")]
    InaccurateRotation,
    /// The stretch factor of the polar decomposition has an entry beyond the finite
    /// range (the matrix's entries are within a factor 3 of `f64::MAX`).
    #[error("polar decomposition's stretch factor overflows")]
    StretchOverflow,
}
