//! The one module that knows about rayon.
//!
//! Every parallel loop of the solver is gather-style: iteration `i` computes and writes only the
//! values of particle `i`, reading whatever it likes. The result therefore does not depend on
//! how many threads run the loop, or in which order; a test pins that 1 and N threads give
//! bit-identical runs. The only reductions are `min` and `max`, which are exact in any order.

use rayon::prelude::*;

use crate::types::Real;

/// Below this many items per task, splitting a loop costs more than it saves.
const MIN_ITEMS_PER_TASK: usize = 512;

/// Calls `f(i, &mut out[i])` for every `i`, in parallel.
#[inline]
pub fn for_each_mut<T, F>(out: &mut [T], f: F)
where
    T: Send,
    F: Fn(usize, &mut T) + Sync + Send,
{
    out.par_iter_mut().with_min_len(MIN_ITEMS_PER_TASK).enumerate().for_each(|(i, o)| f(i, o));
}

/// Calls `f(i, &mut a[i], &mut b[i])` for every `i`, in parallel; `a` and `b` have equal length.
#[inline]
pub fn for_each_mut2<A, B, F>(a: &mut [A], b: &mut [B], f: F)
where
    A: Send,
    B: Send,
    F: Fn(usize, &mut A, &mut B) + Sync + Send,
{
    debug_assert_eq!(a.len(), b.len());
    a.par_iter_mut()
        .zip(b.par_iter_mut())
        .with_min_len(MIN_ITEMS_PER_TASK)
        .enumerate()
        .for_each(|(i, (x, y))| f(i, x, y));
}

/// Calls `f(i, &mut a[i], &mut b[i], &mut c[i])` for every `i`, in parallel; equal lengths.
#[inline]
pub fn for_each_mut3<A, B, C, F>(a: &mut [A], b: &mut [B], c: &mut [C], f: F)
where
    A: Send,
    B: Send,
    C: Send,
    F: Fn(usize, &mut A, &mut B, &mut C) + Sync + Send,
{
    debug_assert!(a.len() == b.len() && b.len() == c.len());
    a.par_iter_mut()
        .zip(b.par_iter_mut())
        .zip(c.par_iter_mut())
        .with_min_len(MIN_ITEMS_PER_TASK)
        .enumerate()
        .for_each(|(i, ((x, y), z))| f(i, x, y, z));
}

/// The output rows of a gather loop: one slice, or two or three slices of one length zipped,
/// so that iteration `i` writes row `i` of each.
pub trait Rows: Send {
    /// What iteration `i` writes.
    type Row: Send;
    /// Calls `f(i, row_i)` for every row, in parallel.
    fn for_each(self, f: impl Fn(usize, Self::Row) + Sync + Send);
}

impl<'a, A: Send> Rows for &'a mut [A] {
    type Row = &'a mut A;
    #[inline]
    fn for_each(self, f: impl Fn(usize, Self::Row) + Sync + Send) {
        self.par_iter_mut().with_min_len(MIN_ITEMS_PER_TASK).enumerate().for_each(|(i, a)| f(i, a));
    }
}

impl<'a, A: Send, B: Send> Rows for (&'a mut [A], &'a mut [B]) {
    type Row = (&'a mut A, &'a mut B);
    #[inline]
    fn for_each(self, f: impl Fn(usize, Self::Row) + Sync + Send) {
        debug_assert_eq!(self.0.len(), self.1.len());
        self.0
            .par_iter_mut()
            .zip(self.1.par_iter_mut())
            .with_min_len(MIN_ITEMS_PER_TASK)
            .enumerate()
            .for_each(|(i, row)| f(i, row));
    }
}

impl<'a, A: Send, B: Send, C: Send> Rows for (&'a mut [A], &'a mut [B], &'a mut [C]) {
    type Row = (&'a mut A, &'a mut B, &'a mut C);
    #[inline]
    fn for_each(self, f: impl Fn(usize, Self::Row) + Sync + Send) {
        debug_assert!(self.0.len() == self.1.len() && self.1.len() == self.2.len());
        self.0
            .par_iter_mut()
            .zip(self.1.par_iter_mut())
            .zip(self.2.par_iter_mut())
            .with_min_len(MIN_ITEMS_PER_TASK)
            .enumerate()
            .for_each(|(i, ((a, b), c))| f(i, (a, b, c)));
    }
}

/// Calls `f(i, row_i)` for every row of `rows`, in parallel (see [`Rows`]).
#[inline]
pub fn for_each_row<R: Rows>(rows: R, f: impl Fn(usize, R::Row) + Sync + Send) {
    rows.for_each(f);
}

/// The minimum of `f(i)` over `0..n` (`+inf` for `n = 0`).
#[inline]
pub fn min_of<F>(n: usize, f: F) -> Real
where
    F: Fn(usize) -> Real + Sync + Send,
{
    (0..n).into_par_iter().with_min_len(MIN_ITEMS_PER_TASK).map(f).reduce(|| Real::INFINITY, Real::min)
}

/// The maximum of `f(i)` over `0..n` (`0` for `n = 0`; `f` must be non-negative).
#[inline]
pub fn max_of<F>(n: usize, f: F) -> Real
where
    F: Fn(usize) -> Real + Sync + Send,
{
    (0..n).into_par_iter().with_min_len(MIN_ITEMS_PER_TASK).map(f).reduce(|| 0.0, Real::max)
}

/// Fills the rows of a compressed-sparse-row array in parallel: row `i` occupies
/// `values[offsets[i]..offsets[i + 1]]` and is written by `fill(i, row)` alone.
pub fn fill_rows<T, F>(values: &mut [T], offsets: &[usize], fill: F)
where
    T: Send + Sync,
    F: Fn(usize, &mut [T]) + Sync + Send,
{
    let rows = offsets.len().saturating_sub(1);
    assert!(offsets.windows(2).all(|w| w[0] <= w[1]) && offsets.last().is_none_or(|&e| e <= values.len()));
    let base = SharedMut(values.as_mut_ptr());
    (0..rows).into_par_iter().with_min_len(MIN_ITEMS_PER_TASK).for_each(|i| {
        let (start, end) = (offsets[i], offsets[i + 1]);
        // SAFETY: the offsets are non-decreasing and bounded by `values.len()` (asserted
        // above), so the rows are disjoint, in-bounds ranges and each is handed to exactly
        // one iteration; `values` is mutably borrowed for the whole call.
        let row = unsafe { std::slice::from_raw_parts_mut(base.get().add(start), end - start) };
        fill(i, row);
    });
}

/// A raw pointer that may cross threads; used only by [`fill_rows`] for disjoint rows.
struct SharedMut<T>(*mut T);

impl<T> Clone for SharedMut<T> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<T> Copy for SharedMut<T> {}

impl<T> SharedMut<T> {
    #[inline(always)]
    fn get(self) -> *mut T {
        self.0
    }
}

// SAFETY: `fill_rows` hands each thread a disjoint range behind this pointer.
unsafe impl<T: Send> Send for SharedMut<T> {}
// SAFETY: as above; no two threads touch the same element.
unsafe impl<T: Send> Sync for SharedMut<T> {}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fill_rows_writes_each_row_once() {
        let offsets = [0usize, 0, 3, 4, 10];
        let mut v = vec![usize::MAX; 10];
        fill_rows(&mut v, &offsets, |i, row| row.iter_mut().for_each(|x| *x = i));
        assert_eq!(v, vec![1, 1, 1, 2, 3, 3, 3, 3, 3, 3]);
    }

    #[test]
    fn reductions_of_empty_ranges() {
        assert_eq!(min_of(0, |_| 1.0), Real::INFINITY);
        assert_eq!(max_of(0, |_| 1.0), 0.0);
        assert_eq!(min_of(5000, |i| i as Real), 0.0);
        assert_eq!(max_of(5000, |i| i as Real), 4999.0);
    }
}
