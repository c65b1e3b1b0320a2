//! Typed index handles.
//!
//! A handle is a `u32` newtype: `Copy`, ordered, hashable, with no lifetime or type
//! parameter, so containers of handles stay small and topology stays apart from
//! geometry. The two half-edges of an edge are `2e` and `2e + 1`: the twin of `h` is
//! `h ^ 1` and its edge is `h >> 1`, so neither needs storage.

use std::fmt;

macro_rules! handle {
    ($(#[$doc:meta])* $name:ident, $prefix:literal) => {
        $(#[$doc])*
        #[repr(transparent)]
        #[derive(Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash, Default)]
        pub struct $name(pub u32);

        impl $name {
            /// The "no element" value (`u32::MAX`).
            pub const NONE: $name = $name(u32::MAX);

            /// The handle of index `i`; `None` if `i` does not fit in `u32` (or is the
            /// reserved `NONE` value).
            #[inline]
            pub fn try_from_index(i: usize) -> Option<$name> {
                u32::try_from(i).ok().filter(|&x| x != u32::MAX).map($name)
            }

            /// The handle of index `i`. Callers guarantee `i < u32::MAX` (the builders
            /// check element counts once, up front).
            #[inline]
            #[allow(dead_code)] // generated for every handle kind; not every kind needs it
            pub(crate) fn new(i: usize) -> $name {
                debug_assert!(i < u32::MAX as usize);
                $name(i as u32)
            }

            /// The index, for indexing `Vec`s.
            #[inline]
            pub fn index(self) -> usize {
                self.0 as usize
            }

            /// True unless this is `NONE`.
            #[inline]
            pub fn is_some(self) -> bool {
                self.0 != u32::MAX
            }

            /// True for `NONE`.
            #[inline]
            pub fn is_none(self) -> bool {
                self.0 == u32::MAX
            }
        }

        impl fmt::Debug for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                if self.is_none() {
                    write!(f, concat!($prefix, "NONE"))
                } else {
                    write!(f, concat!($prefix, "{}"), self.0)
                }
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                fmt::Debug::fmt(self, f)
            }
        }
    };
}

handle!(
    /// A vertex.
    VertexId,
    "v"
);
handle!(
    /// A directed half-edge. Its twin is `h ^ 1`.
    HalfedgeId,
    "h"
);
handle!(
    /// An undirected edge: the pair of half-edges `2e`, `2e + 1`.
    EdgeId,
    "e"
);
handle!(
    /// A face.
    FaceId,
    "f"
);

impl HalfedgeId {
    /// The opposite half-edge of the same edge.
    #[inline]
    pub fn twin(self) -> HalfedgeId {
        HalfedgeId(self.0 ^ 1)
    }

    /// The undirected edge of this half-edge.
    #[inline]
    pub fn edge(self) -> EdgeId {
        EdgeId(self.0 >> 1)
    }
}

impl EdgeId {
    /// The half-edge `2e` (the one the builder created first, in face order).
    #[inline]
    pub fn halfedge(self) -> HalfedgeId {
        HalfedgeId(self.0 << 1)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn twin_and_edge_are_bit_operations() {
        let h = HalfedgeId(7);
        assert_eq!(h.twin(), HalfedgeId(6));
        assert_eq!(h.twin().twin(), h);
        assert_eq!(h.edge(), EdgeId(3));
        assert_eq!(EdgeId(3).halfedge(), HalfedgeId(6));
        assert!(VertexId::NONE.is_none());
        assert_eq!(std::mem::size_of::<Option<VertexId>>(), 8);
        assert_eq!(std::mem::size_of::<VertexId>(), 4);
        assert_eq!(VertexId::try_from_index(u32::MAX as usize), None);
        assert_eq!(VertexId::try_from_index(5), Some(VertexId(5)));
    }
}
