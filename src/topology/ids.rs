//! Typed mesh elements and per-element data (geometry-central's `FaceData<T>`).
//!
//! A face, a vertex and a half-edge are each a `u32` index with its own type, so that a
//! vertex's number cannot index a face's value by mistake. Half-edge `4 f + k` is face
//! `f`'s local edge `k`, from corner `k` to corner `k + 1 (mod 4)` — the numbering
//! [`super::Topology`] is built on. Per-element values ([`FaceData`], [`VertexData`],
//! [`HalfedgeData`]) are indexed by their element's id (or, for loops over all of them, by
//! its position); a value that is undefined there is NaN, on purpose.

use std::fmt;
use std::marker::PhantomData;
use std::ops::{Deref, DerefMut, Index, IndexMut};

macro_rules! element_id {
    ($(#[$doc:meta])* $name:ident, $what:literal) => {
        $(#[$doc])*
        #[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
        #[repr(transparent)]
        pub struct $name(pub u32);

        impl $name {
            #[doc = concat!("The ", $what, " at position `i` (meshes hold under 2³² of them: [`super::Topology::build`] checks).")]
            #[inline]
            pub const fn new(i: usize) -> Self {
                $name(i as u32)
            }

            #[doc = concat!("This ", $what, "'s position in its mesh's list, for indexing a slice.")]
            #[inline]
            pub const fn index(self) -> usize {
                self.0 as usize
            }

            #[doc = concat!("Every ", $what, " of a mesh with `n` of them, in order.")]
            pub fn all(n: usize) -> impl DoubleEndedIterator<Item = $name> + ExactSizeIterator {
                (0..n as u32).map($name)
            }
        }

        impl From<$name> for usize {
            #[inline]
            fn from(id: $name) -> usize {
                id.index()
            }
        }

        impl fmt::Display for $name {
            fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
                self.0.fmt(f)
            }
        }
    };
}

element_id!(
    /// A face of a quad mesh (0-based, the order of [`crate::mesh::QuadMesh::faces`]).
    FaceId,
    "face"
);
element_id!(
    /// A vertex of a quad mesh (0-based, the order of [`crate::mesh::QuadMesh::positions`]).
    VertexId,
    "vertex"
);
element_id!(
    /// Half-edge `4 f + k`: face `f`'s local edge `k`, from corner `k` to corner `k + 1`.
    HalfedgeId,
    "half-edge"
);

impl HalfedgeId {
    /// Face `f`'s local edge `k` (taken mod 4).
    #[inline]
    pub const fn of(f: FaceId, k: usize) -> HalfedgeId {
        HalfedgeId(f.0 * 4 + (k & 3) as u32)
    }

    /// The face this half-edge belongs to.
    #[inline]
    pub const fn face(self) -> FaceId {
        FaceId(self.0 / 4)
    }

    /// Its local index in its face, 0–3 (it starts at that corner).
    #[inline]
    pub const fn local(self) -> usize {
        (self.0 % 4) as usize
    }

    /// The next half-edge round the same face (`k + 1 mod 4`).
    #[inline]
    pub const fn next(self) -> HalfedgeId {
        HalfedgeId((self.0 & !3) | ((self.0 + 1) & 3))
    }

    /// The previous half-edge round the same face (`k + 3 mod 4`).
    #[inline]
    pub const fn prev(self) -> HalfedgeId {
        HalfedgeId((self.0 & !3) | ((self.0 + 3) & 3))
    }
}

/// One value per element of kind `I` ([`FaceId`], [`VertexId`], [`HalfedgeId`]), stored in
/// the elements' order. Indexed by the id, or by position in loops over all elements; reads
/// as a slice (`iter`, `len`, `as_slice`) for code that wants every value at once.
pub struct ElementData<I, T> {
    values: Vec<T>,
    element: PhantomData<fn(I) -> I>,
}

/// One value per face.
pub type FaceData<T> = ElementData<FaceId, T>;
/// One value per vertex.
pub type VertexData<T> = ElementData<VertexId, T>;
/// One value per half-edge.
pub type HalfedgeData<T> = ElementData<HalfedgeId, T>;

impl<I, T> ElementData<I, T> {
    /// The values of elements 0, 1, … in order.
    pub fn from_vec(values: Vec<T>) -> Self {
        ElementData {
            values,
            element: PhantomData,
        }
    }

    /// `n` copies of `value`.
    pub fn filled(n: usize, value: T) -> Self
    where
        T: Clone,
    {
        Self::from_vec(vec![value; n])
    }

    /// As [`ElementData::filled`], written in parallel: a serial fill of a large column
    /// faults in every page on one thread (measured: as long as some stages).
    pub fn par_filled(n: usize, value: T) -> Self
    where
        T: Clone + Send,
    {
        use rayon::prelude::*;
        let mut values = Vec::with_capacity(n);
        values.par_extend(rayon::iter::repeat_n(value, n));
        Self::from_vec(values)
    }

    /// `f` of every value, in parallel, as a column of the same elements.
    pub fn par_column<U: Send>(&self, f: impl Fn(&T) -> U + Sync + Send) -> ElementData<I, U>
    where
        T: Sync,
    {
        use rayon::prelude::*;
        ElementData::from_vec(self.values.par_iter().map(f).collect())
    }

    /// The values as a plain vector, in the elements' order.
    pub fn into_vec(self) -> Vec<T> {
        self.values
    }

    /// The values as a slice, in the elements' order.
    pub fn as_slice(&self) -> &[T] {
        &self.values
    }

    /// The values as a mutable slice.
    pub fn as_mut_slice(&mut self) -> &mut [T] {
        &mut self.values
    }
}

impl<I: From<u32>, T> ElementData<I, T> {
    /// Each element with its value.
    pub fn enumerate(&self) -> impl Iterator<Item = (I, &T)> {
        self.values
            .iter()
            .enumerate()
            .map(|(i, v)| (I::from(i as u32), v))
    }
}

impl From<u32> for FaceId {
    fn from(i: u32) -> Self {
        FaceId(i)
    }
}
impl From<u32> for VertexId {
    fn from(i: u32) -> Self {
        VertexId(i)
    }
}
impl From<u32> for HalfedgeId {
    fn from(i: u32) -> Self {
        HalfedgeId(i)
    }
}

impl<I, T> Default for ElementData<I, T> {
    fn default() -> Self {
        Self::from_vec(Vec::new())
    }
}

impl<I, T: Clone> Clone for ElementData<I, T> {
    fn clone(&self) -> Self {
        Self::from_vec(self.values.clone())
    }
    fn clone_from(&mut self, source: &Self) {
        self.values.clone_from(&source.values);
    }
}

impl<I, T: fmt::Debug> fmt::Debug for ElementData<I, T> {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        self.values.fmt(f)
    }
}

impl<I, T: PartialEq> PartialEq for ElementData<I, T> {
    fn eq(&self, other: &Self) -> bool {
        self.values == other.values
    }
}

impl<I, T> From<Vec<T>> for ElementData<I, T> {
    fn from(values: Vec<T>) -> Self {
        Self::from_vec(values)
    }
}

impl<I, T> FromIterator<T> for ElementData<I, T> {
    fn from_iter<It: IntoIterator<Item = T>>(iter: It) -> Self {
        Self::from_vec(iter.into_iter().collect())
    }
}

impl<I, T> Deref for ElementData<I, T> {
    type Target = [T];
    fn deref(&self) -> &[T] {
        &self.values
    }
}

impl<I, T> DerefMut for ElementData<I, T> {
    fn deref_mut(&mut self) -> &mut [T] {
        &mut self.values
    }
}

impl<'a, I, T> IntoIterator for &'a ElementData<I, T> {
    type Item = &'a T;
    type IntoIter = std::slice::Iter<'a, T>;
    fn into_iter(self) -> Self::IntoIter {
        self.values.iter()
    }
}

impl<'a, I, T> IntoIterator for &'a mut ElementData<I, T> {
    type Item = &'a mut T;
    type IntoIter = std::slice::IterMut<'a, T>;
    fn into_iter(self) -> Self::IntoIter {
        self.values.iter_mut()
    }
}

macro_rules! index_by {
    ($id:ident) => {
        impl<T> Index<$id> for ElementData<$id, T> {
            type Output = T;
            #[inline]
            fn index(&self, id: $id) -> &T {
                &self.values[id.index()]
            }
        }
        impl<T> IndexMut<$id> for ElementData<$id, T> {
            #[inline]
            fn index_mut(&mut self, id: $id) -> &mut T {
                &mut self.values[id.index()]
            }
        }
    };
}
index_by!(FaceId);
index_by!(VertexId);
index_by!(HalfedgeId);

/// By position, for loops over every element (`for f in 0..n`); a typed id is the safer
/// index where one is at hand.
impl<I, T> Index<usize> for ElementData<I, T> {
    type Output = T;
    #[inline]
    fn index(&self, i: usize) -> &T {
        &self.values[i]
    }
}

impl<I, T> IndexMut<usize> for ElementData<I, T> {
    #[inline]
    fn index_mut(&mut self, i: usize) -> &mut T {
        &mut self.values[i]
    }
}

macro_rules! index_by_range {
    ($($range:ty),*) => {$(
        impl<I, T> Index<$range> for ElementData<I, T> {
            type Output = [T];
            #[inline]
            fn index(&self, r: $range) -> &[T] {
                &self.values[r]
            }
        }
    )*};
}
index_by_range!(
    std::ops::Range<usize>,
    std::ops::RangeFrom<usize>,
    std::ops::RangeTo<usize>,
    std::ops::RangeFull
);

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_halfedge_knows_its_face_corner_and_neighbours() {
        let h = HalfedgeId::of(FaceId(7), 3);
        assert_eq!(h, HalfedgeId(31));
        assert_eq!((h.face(), h.local()), (FaceId(7), 3));
        assert_eq!(h.next(), HalfedgeId::of(FaceId(7), 0));
        assert_eq!(h.prev(), HalfedgeId::of(FaceId(7), 2));
        assert_eq!(h.next().prev(), h);
        assert_eq!(HalfedgeId::of(FaceId(2), 5), HalfedgeId::of(FaceId(2), 1));
    }

    #[test]
    fn element_data_is_indexed_by_its_own_id() {
        let mut r: FaceData<f64> = FaceData::filled(3, f64::NAN);
        r[FaceId(1)] = 2.0;
        r[2] = 3.0;
        assert!(r[FaceId(0)].is_nan());
        assert_eq!(&r.as_slice()[1..], &[2.0, 3.0]);
        let ids: Vec<FaceId> = r.enumerate().map(|(f, _)| f).collect();
        assert_eq!(ids, FaceId::all(3).collect::<Vec<_>>());
        assert_eq!(r.len(), 3);
    }
}
