//! The three-valued result of every predicate.

/// Sign of a determinant. For orientation predicates `Positive` means counterclockwise
/// (plane) or "c is to the left of the great circle a→b" (sphere).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum Sign {
    /// Clockwise / right side.
    Negative = -1,
    /// Degenerate: collinear, coplanar, on the circle.
    Zero = 0,
    /// Counterclockwise / left side.
    Positive = 1,
}

impl Sign {
    /// The sign of a float that is known to be exact in sign (e.g. from an exact
    /// predicate). NaN maps to `Zero`; callers validate input so NaN never arrives.
    #[inline]
    pub fn of(x: f64) -> Sign {
        if x > 0.0 {
            Sign::Positive
        } else if x < 0.0 {
            Sign::Negative
        } else {
            Sign::Zero
        }
    }

    /// The opposite sign (`Zero` stays `Zero`).
    #[inline]
    pub fn reversed(self) -> Sign {
        match self {
            Sign::Negative => Sign::Positive,
            Sign::Zero => Sign::Zero,
            Sign::Positive => Sign::Negative,
        }
    }

    /// `-1`, `0` or `1`.
    #[inline]
    pub fn as_i32(self) -> i32 {
        self as i32
    }

    /// True for `Zero`.
    #[inline]
    pub fn is_zero(self) -> bool {
        self == Sign::Zero
    }

    /// True for `Positive`.
    #[inline]
    pub fn is_positive(self) -> bool {
        self == Sign::Positive
    }

    /// True for `Negative`.
    #[inline]
    pub fn is_negative(self) -> bool {
        self == Sign::Negative
    }

    /// Product of two signs.
    #[inline]
    pub fn times(self, other: Sign) -> Sign {
        match self.as_i32() * other.as_i32() {
            1 => Sign::Positive,
            -1 => Sign::Negative,
            _ => Sign::Zero,
        }
    }
}

impl std::ops::Neg for Sign {
    type Output = Sign;
    fn neg(self) -> Sign {
        self.reversed()
    }
}
