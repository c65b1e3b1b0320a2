//! The result of a crossing classification of two segments (plane) or two minor great
//! arcs (sphere): [`Crossing`].

/// Where on a segment `p q` the common point of a touch lies.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Part {
    /// At the first endpoint (`a` of `a b`, `c` of `c d`).
    Start,
    /// Strictly between the endpoints.
    Interior,
    /// At the second endpoint (`b` of `a b`, `d` of `c d`).
    End,
}

impl Part {
    /// The same place seen on the reversed segment (`Start ↔ End`).
    #[inline]
    pub fn reversed(self) -> Part {
        match self {
            Part::Start => Part::End,
            Part::Interior => Part::Interior,
            Part::End => Part::Start,
        }
    }
}

/// How two closed segments (or minor arcs) `a b` and `c d` meet.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Crossing {
    /// No common point.
    Disjoint,
    /// The interiors cross in exactly one point, transversally.
    Proper,
    /// Exactly one common point, and it is an endpoint of at least one of the two:
    /// `first` says where it lies on `a b`, `second` where on `c d` (never both
    /// [`Part::Interior`]). Two shared endpoints are `Touch { first: Start | End,
    /// second: Start | End }`; an endpoint of `c d` inside `a b` is
    /// `Touch { first: Interior, second: Start | End }`.
    Touch {
        /// The common point on `a b`.
        first: Part,
        /// The common point on `c d`.
        second: Part,
    },
    /// Collinear (plane) or co-circular (sphere) with a common piece of positive length.
    Overlap,
}

impl Crossing {
    /// `Proper` for two interior parts, else a `Touch`.
    #[inline]
    pub fn at(first: Part, second: Part) -> Crossing {
        if first == Part::Interior && second == Part::Interior {
            Crossing::Proper
        } else {
            Crossing::Touch { first, second }
        }
    }

    /// The classification of `(c d, a b)` given that of `(a b, c d)`.
    #[inline]
    pub fn swapped(self) -> Crossing {
        match self {
            Crossing::Touch { first, second } => Crossing::Touch {
                first: second,
                second: first,
            },
            other => other,
        }
    }

    /// The classification after reversing `a b` (`reverse_first`) and/or `c d`.
    #[inline]
    pub fn reversed(self, reverse_first: bool, reverse_second: bool) -> Crossing {
        match self {
            Crossing::Touch { first, second } => Crossing::Touch {
                first: if reverse_first { first.reversed() } else { first },
                second: if reverse_second { second.reversed() } else { second },
            },
            other => other,
        }
    }

    /// True unless `Disjoint`.
    #[inline]
    pub fn intersects(self) -> bool {
        self != Crossing::Disjoint
    }
}
