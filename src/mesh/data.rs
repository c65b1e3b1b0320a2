//! Per-element containers: a `Vec<T>` indexed by a typed handle.
//!
//! A geometry is a `VertexData<Point3>` made for one topology; many geometries can share
//! one [`Topology`](super::Topology).

use super::handles::{EdgeId, FaceId, HalfedgeId, VertexId};
use std::ops::{Index, IndexMut};

macro_rules! element_data {
    ($(#[$doc:meta])* $name:ident, $handle:ident) => {
        $(#[$doc])*
        #[derive(Clone, Debug, PartialEq, Default)]
        pub struct $name<T> {
            values: Vec<T>,
        }

        impl<T> $name<T> {
            /// Wraps a vector whose `i`-th entry belongs to element `i`.
            pub fn from_vec(values: Vec<T>) -> Self {
                Self { values }
            }
            /// `count` copies of `value`.
            pub fn filled(count: usize, value: T) -> Self
            where
                T: Clone,
            {
                Self { values: vec![value; count] }
            }
            /// Number of elements.
            pub fn len(&self) -> usize {
                self.values.len()
            }
            /// True when there are no elements.
            pub fn is_empty(&self) -> bool {
                self.values.is_empty()
            }
            /// The value of element `id`, if in range.
            pub fn get(&self, id: $handle) -> Option<&T> {
                self.values.get(id.index())
            }
            /// `(handle, &value)` pairs in index order.
            pub fn iter(&self) -> impl ExactSizeIterator<Item = ($handle, &T)> + '_ {
                self.values.iter().enumerate().map(|(i, v)| ($handle(i as u32), v))
            }
            /// Values in index order.
            pub fn values(&self) -> &[T] {
                &self.values
            }
            /// Mutable values in index order.
            pub fn values_mut(&mut self) -> &mut [T] {
                &mut self.values
            }
            /// The underlying vector (the dense index is the handle index).
            pub fn into_vec(self) -> Vec<T> {
                self.values
            }
            /// A new container with `f` applied to every value.
            pub fn map<U>(&self, f: impl FnMut(&T) -> U) -> $name<U> {
                $name { values: self.values.iter().map(f).collect() }
            }
        }

        impl<T> Index<$handle> for $name<T> {
            type Output = T;
            #[inline]
            fn index(&self, id: $handle) -> &T {
                &self.values[id.index()]
            }
        }

        impl<T> IndexMut<$handle> for $name<T> {
            #[inline]
            fn index_mut(&mut self, id: $handle) -> &mut T {
                &mut self.values[id.index()]
            }
        }

        impl<T> FromIterator<T> for $name<T> {
            fn from_iter<I: IntoIterator<Item = T>>(iter: I) -> Self {
                Self { values: iter.into_iter().collect() }
            }
        }
    };
}

element_data!(
    /// One value per vertex.
    VertexData,
    VertexId
);
element_data!(
    /// One value per half-edge.
    HalfedgeData,
    HalfedgeId
);
element_data!(
    /// One value per edge.
    EdgeData,
    EdgeId
);
element_data!(
    /// One value per face.
    FaceData,
    FaceId
);
