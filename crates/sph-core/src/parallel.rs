//! The one module that knows about rayon.
//!
//! Every parallel loop of the solver is gather-style: iteration `i` computes and writes only the
//! values of particle `i`, reading whatever it likes. The result therefore does not depend on
//! how many threads run the loop, or in which order; a test pins that 1 and N threads give
//! bit-identical runs. The only reductions are `min`, `max` and integer counts, which are exact
//! in any order.
//!
//! All loops go through one driver, `run`, which hands disjoint index ranges to rayon through
//! a trait object. A loop is then compiled as its own body over a range, and rayon's machinery
//! once for the whole solver instead of once per loop, which matters because the schemes are
//! compiled for every combination of dimension, kernel, formulation and pair terms. The cost is
//! one indirect call per range of about `MIN_ITEMS_PER_TASK` (512) items; the cut is `split`.

use std::ops::Range;

use rayon::prelude::*;

use crate::types::Real;

/// Below this many items per task, splitting a loop costs more than it saves.
const MIN_ITEMS_PER_TASK: usize = 512;

/// How `0..n` is cut into tasks: `(tasks, size)`, ranges of `size` items (the last one shorter).
/// The task count is a multiple of the thread count, with at least [`MIN_ITEMS_PER_TASK`] items
/// a task where there are that many, so that every thread gets the same share: 2,132 particles
/// on 2 threads are 6 tasks of 356, where fixed tasks of 512 would give one thread 3 of 5. The
/// cut decides only who computes an item, never what it computes, so the results do not depend
/// on it.
fn split(n: usize) -> (usize, usize) {
    if n == 0 {
        return (0, 1);
    }
    let threads = rayon::current_num_threads().max(1);
    let tasks = threads * n.div_ceil(threads * MIN_ITEMS_PER_TASK);
    let size = n.div_ceil(tasks);
    (n.div_ceil(size), size)
}

/// Calls `body(range)` for disjoint ranges covering `0..n`, in parallel.
fn run(n: usize, body: &(dyn Fn(Range<usize>) + Sync)) {
    let (tasks, size) = split(n);
    (0..tasks).into_par_iter().for_each(|t| {
        let start = t * size;
        body(start..(start + size).min(n));
    });
}

/// Calls `f(i, &mut out[i])` for every `i`, in parallel.
#[inline]
pub fn for_each_mut<T, F>(out: &mut [T], f: F)
where
    T: Send,
    F: Fn(usize, &mut T) + Sync + Send,
{
    let out = SharedMut(out.as_mut_ptr(), out.len());
    run(out.1, &|range| {
        for i in range {
            // SAFETY: `run` hands out disjoint ranges within `0..len`, so each element is
            // borrowed by one iteration only, while the slice is mutably borrowed by this call.
            f(i, unsafe { out.at(i) });
        }
    });
}

/// Calls `f(i, &mut a[i], &mut b[i])` for every `i`, in parallel; `a` and `b` have one length.
#[inline]
pub fn for_each_mut2<A, B, F>(a: &mut [A], b: &mut [B], f: F)
where
    A: Send,
    B: Send,
    F: Fn(usize, &mut A, &mut B) + Sync + Send,
{
    assert_eq!(a.len(), b.len());
    let (a, b) = (SharedMut(a.as_mut_ptr(), a.len()), SharedMut(b.as_mut_ptr(), b.len()));
    run(a.1, &|range| {
        for i in range {
            // SAFETY: as in `for_each_mut`, for each of the two slices.
            unsafe { f(i, a.at(i), b.at(i)) };
        }
    });
}

/// Calls `f(i, &mut a[i], &mut b[i], &mut c[i])` for every `i`, in parallel; the slices have
/// one length.
#[inline]
pub fn for_each_mut3<A, B, C, F>(a: &mut [A], b: &mut [B], c: &mut [C], f: F)
where
    A: Send,
    B: Send,
    C: Send,
    F: Fn(usize, &mut A, &mut B, &mut C) + Sync + Send,
{
    assert!(a.len() == b.len() && b.len() == c.len());
    let (a, b, c) = (
        SharedMut(a.as_mut_ptr(), a.len()),
        SharedMut(b.as_mut_ptr(), b.len()),
        SharedMut(c.as_mut_ptr(), c.len()),
    );
    run(a.1, &|range| {
        for i in range {
            // SAFETY: as in `for_each_mut`, for each of the three slices.
            unsafe { f(i, a.at(i), b.at(i), c.at(i)) };
        }
    });
}

/// Calls `f(i, &mut a[i], &mut b[i], row_i)` for every `i`, in parallel, where `row_i` is
/// `values[i * width..(i + 1) * width]` (empty for a width of zero); `a` and `b` have one length
/// and `values` at least `width` values for each of their elements.
#[inline]
pub fn for_each_mut2_with_rows<A, B, F>(a: &mut [A], b: &mut [B], values: &mut [Real], width: usize, f: F)
where
    A: Send,
    B: Send,
    F: Fn(usize, &mut A, &mut B, &mut [Real]) + Sync + Send,
{
    assert!(a.len() == b.len() && values.len() >= width * a.len());
    let (a, b) = (SharedMut(a.as_mut_ptr(), a.len()), SharedMut(b.as_mut_ptr(), b.len()));
    let v = SharedMut(values.as_mut_ptr(), values.len());
    run(a.1, &|range| {
        for i in range {
            // SAFETY: as in `for_each_mut`; the rows `i * width..(i + 1) * width` of distinct `i`
            // are disjoint and inside `values`.
            unsafe { f(i, a.at(i), b.at(i), v.row(i, width)) };
        }
    });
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
        let a = SharedMut(self.as_mut_ptr(), self.len());
        run(a.1, &|range| {
            for i in range {
                // SAFETY: as in `for_each_mut`; the rows live as long as the slice, `'a`.
                f(i, unsafe { a.at(i) });
            }
        });
    }
}

impl<'a, A: Send, B: Send> Rows for (&'a mut [A], &'a mut [B]) {
    type Row = (&'a mut A, &'a mut B);
    #[inline]
    fn for_each(self, f: impl Fn(usize, Self::Row) + Sync + Send) {
        assert_eq!(self.0.len(), self.1.len());
        let (a, b) =
            (SharedMut(self.0.as_mut_ptr(), self.0.len()), SharedMut(self.1.as_mut_ptr(), self.1.len()));
        run(a.1, &|range| {
            for i in range {
                // SAFETY: as in `for_each_mut`, for each slice.
                f(i, unsafe { (a.at(i), b.at(i)) });
            }
        });
    }
}

impl<'a, A: Send, B: Send, C: Send> Rows for (&'a mut [A], &'a mut [B], &'a mut [C]) {
    type Row = (&'a mut A, &'a mut B, &'a mut C);
    #[inline]
    fn for_each(self, f: impl Fn(usize, Self::Row) + Sync + Send) {
        assert!(self.0.len() == self.1.len() && self.1.len() == self.2.len());
        let a = SharedMut(self.0.as_mut_ptr(), self.0.len());
        let (b, c) =
            (SharedMut(self.1.as_mut_ptr(), self.1.len()), SharedMut(self.2.as_mut_ptr(), self.2.len()));
        run(a.1, &|range| {
            for i in range {
                // SAFETY: as in `for_each_mut`, for each slice.
                f(i, unsafe { (a.at(i), b.at(i), c.at(i)) });
            }
        });
    }
}

/// Calls `f(i, row_i)` for every row of `rows`, in parallel (see [`Rows`]).
#[inline]
pub fn for_each_row<R: Rows>(rows: R, f: impl Fn(usize, R::Row) + Sync + Send) {
    rows.for_each(f);
}

/// The smallest of `f(i)` over `0..n` (infinity for `n = 0`), in parallel.
#[inline]
pub fn min_of<F>(n: usize, f: F) -> Real
where
    F: Fn(usize) -> Real + Sync + Send,
{
    let (tasks, size) = split(n);
    let mut partial = vec![Real::INFINITY; tasks];
    for_each_mut(&mut partial, |t, m| {
        let start = t * size;
        *m = (start..(start + size).min(n)).map(&f).fold(Real::INFINITY, Real::min);
    });
    partial.into_iter().fold(Real::INFINITY, Real::min)
}

/// The largest of `f(i)` over `0..n` (zero for `n = 0`), in parallel.
#[inline]
pub fn max_of<F>(n: usize, f: F) -> Real
where
    F: Fn(usize) -> Real + Sync + Send,
{
    let (tasks, size) = split(n);
    let mut partial = vec![0.0; tasks];
    for_each_mut(&mut partial, |t, m| {
        let start = t * size;
        *m = (start..(start + size).min(n)).map(&f).fold(0.0, Real::max);
    });
    partial.into_iter().fold(0.0, Real::max)
}

/// How many of `0..n` satisfy `f`, in parallel (an integer count, exact in any order).
#[inline]
pub fn count<F>(n: usize, f: F) -> usize
where
    F: Fn(usize) -> bool + Sync + Send,
{
    let (tasks, size) = split(n);
    let mut partial = vec![0usize; tasks];
    for_each_mut(&mut partial, |t, c| {
        let start = t * size;
        *c = (start..(start + size).min(n)).filter(|&i| f(i)).count();
    });
    partial.into_iter().sum()
}

/// Sorts `v` by `key`, stably (equal keys keep their order), in parallel: the result is the one
/// order a stable sort gives, whatever the thread count.
pub fn stable_sort_by_key<T: Send, K: Ord>(v: &mut [T], key: impl Fn(&T) -> K + Sync) {
    v.par_sort_by_key(key);
}

/// The per-task buffers of [`collect_rows`], kept between calls so that a rebuild allocates
/// nothing once they have grown to the largest list seen.
#[derive(Clone, Debug, Default)]
pub struct RowBuffers<T> {
    /// Each task's values and row lengths, in row order.
    parts: Vec<(Vec<T>, Vec<usize>)>,
}

/// Builds a compressed-sparse-row array in one parallel pass: `fill(i, out)` pushes row `i`'s
/// values onto `out` (a task's buffer, rows `i` in increasing order), then the tasks' buffers
/// are joined into `values`, with `offsets[i]..offsets[i + 1]` row `i`. Each row is computed
/// once, by one iteration, so the result does not depend on the thread count. (The two-pass
/// way, counting the rows, then filling them in place, visits every candidate twice; joining
/// the buffers costs one copy of the values instead.)
pub fn collect_rows<T, F>(
    rows: usize,
    buffers: &mut RowBuffers<T>,
    offsets: &mut Vec<usize>,
    values: &mut Vec<T>,
    fill: F,
) where
    T: Copy + Send + Sync,
    F: Fn(usize, &mut Vec<T>) + Sync + Send,
{
    let (tasks, size) = split(rows);
    buffers.parts.resize_with(tasks, Default::default);
    for_each_mut(&mut buffers.parts[..tasks], |t, (part, lengths)| {
        part.clear();
        lengths.clear();
        for i in t * size..((t + 1) * size).min(rows) {
            let before = part.len();
            fill(i, part);
            lengths.push(part.len() - before);
        }
    });
    offsets.clear();
    offsets.reserve(rows + 1);
    offsets.push(0);
    values.clear();
    for (part, lengths) in &buffers.parts[..tasks] {
        for &n in lengths {
            offsets.push(offsets[offsets.len() - 1] + n);
        }
        values.extend_from_slice(part);
    }
}

/// A slice's pointer and length that may cross threads, for loops whose iterations touch
/// disjoint elements.
struct SharedMut<T>(*mut T, usize);

impl<T> Clone for SharedMut<T> {
    fn clone(&self) -> Self {
        *self
    }
}

impl<T> Copy for SharedMut<T> {}

impl<T> SharedMut<T> {
    /// Element `i`.
    ///
    /// # Safety
    /// `i` is in bounds (checked in debug builds), and no other reference to element `i` is
    /// alive while the returned one is.
    #[inline(always)]
    unsafe fn at<'a>(self, i: usize) -> &'a mut T {
        debug_assert!(i < self.1);
        &mut *self.0.add(i)
    }

    /// Elements `i * width..(i + 1) * width`.
    ///
    /// # Safety
    /// The range is in bounds (checked in debug builds), and no other reference to its
    /// elements is alive while the returned one is.
    #[inline(always)]
    unsafe fn row<'a>(self, i: usize, width: usize) -> &'a mut [T] {
        debug_assert!((i + 1) * width <= self.1);
        std::slice::from_raw_parts_mut(self.0.add(i * width), width)
    }
}

// SAFETY: the loops of this module hand each thread disjoint elements behind this pointer.
unsafe impl<T: Send> Send for SharedMut<T> {}
// SAFETY: as above; no two threads touch the same element.
unsafe impl<T: Send> Sync for SharedMut<T> {}

#[cfg(test)]
mod tests {
    use super::*;

    /// Rows of every length (empty ones too) land in order, whatever the row count and so the
    /// task count, and the buffers are reused by a second, shorter call.
    #[test]
    fn collect_rows_joins_each_row_once_in_order() {
        let (mut buffers, mut offsets, mut values) = (RowBuffers::default(), Vec::new(), Vec::new());
        for rows in [5000, 0, 1, 513, 4] {
            collect_rows(rows, &mut buffers, &mut offsets, &mut values, |i, out| {
                out.extend((0..i % 4).map(|_| i))
            });
            assert_eq!(offsets.len(), rows + 1);
            assert_eq!(*offsets.last().unwrap(), values.len());
            for i in 0..rows {
                assert_eq!(&values[offsets[i]..offsets[i + 1]], &vec![i; i % 4][..], "{rows} rows, row {i}");
            }
        }
    }

    #[test]
    fn reductions_of_empty_ranges() {
        assert_eq!(min_of(0, |_| 1.0), Real::INFINITY);
        assert_eq!(max_of(0, |_| 1.0), 0.0);
        assert_eq!(min_of(5000, |i| i as Real), 0.0);
        assert_eq!(max_of(5000, |i| i as Real), 4999.0);
    }

    #[test]
    fn every_index_is_visited_once_whatever_the_length() {
        for n in [0, 1, 511, 512, 513, 5000] {
            let mut v = vec![0u32; n];
            let mut w = vec![0usize; n];
            for_each_mut2(&mut v, &mut w, |i, a, b| {
                *a += 1;
                *b = i;
            });
            assert!(v.iter().all(|&c| c == 1), "{n}");
            assert!(w.iter().enumerate().all(|(i, &j)| i == j), "{n}");
        }
    }

    #[test]
    fn the_split_covers_the_range_in_equal_shares_per_thread() {
        let threads = rayon::current_num_threads();
        for n in [1, 7, 511, 512, 513, 2132, 5000, 100_003] {
            let (tasks, size) = split(n);
            // Covers 0..n with no empty task.
            assert!(tasks * size >= n && (tasks - 1) * size < n, "{n}: {tasks} x {size}");
            // Tasks of at least MIN_ITEMS_PER_TASK where n allows, at most twice as big.
            assert!(size <= 2 * MIN_ITEMS_PER_TASK.max(n.div_ceil(threads)), "{n}: {size}");
            if n >= threads * MIN_ITEMS_PER_TASK {
                assert!(size >= MIN_ITEMS_PER_TASK / 2, "{n}: {size}");
            }
        }
        assert_eq!(split(0).0, 0);
    }
}
