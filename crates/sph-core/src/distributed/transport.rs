//! [`Transport`]: what a split run needs of the processes' communication, beyond the
//! reductions of [`Collective`] that a process's simulation makes itself. `sph-cli`'s `mpi`
//! feature implements it with rsmpi; [`super::Threads`] implements it in one process, with a
//! thread a rank, so that the split can be tested and used without MPI.
//!
//! Every process calls each operation at the same point, in the same order.

use crate::domain::Collective;
use crate::types::Real;

/// The exchanges of a split run (see the module documentation). The methods with a body are
/// written once in terms of [`Transport::all_gather`] and [`Transport::all_to_all`]; an MPI
/// implementation replaces them with the library's own.
pub trait Transport: Collective + Clone + 'static {
    /// This process's rank, `0..size`.
    fn rank(&self) -> usize;
    /// The number of processes.
    fn size(&self) -> usize;
    /// Every process's `mine`, by rank, on every process.
    fn all_gather(&self, mine: &[Real]) -> Vec<Vec<Real>>;
    /// Sends `out[r]` to rank `r`, for every `r`; what each rank sent here, by rank.
    fn all_to_all(&self, out: &[Vec<Real>]) -> Vec<Vec<Real>>;

    /// The element-wise smallest of the processes' `x` (exact in any order).
    fn min_each(&self, x: &[Real]) -> Vec<Real> {
        fold_each(self.all_gather(x), Real::min)
    }
    /// The element-wise largest of the processes' `x`.
    fn max_each(&self, x: &[Real]) -> Vec<Real> {
        fold_each(self.all_gather(x), Real::max)
    }
    /// The element-wise sum of the processes' counts. The default goes through `Real`, exact
    /// for totals below 2^53 (a partition's weights: neighbour counts of at most 10^15 pairs).
    fn sum_each(&self, x: &[u64]) -> Vec<u64> {
        let mine: Vec<Real> = x.iter().map(|&c| c as Real).collect();
        fold_each(self.all_gather(&mine), |a, b| a + b).into_iter().map(|c| c as u64).collect()
    }
    /// Sends each `(rank, buffer)` of `sends` and fills each `(rank, buffer)` of `recvs` (its
    /// length known) from that rank: the ghosts' refresh.
    fn exchange(&self, sends: &[(usize, Vec<Real>)], recvs: &mut [(usize, Vec<Real>)]) {
        let mut out = vec![Vec::new(); self.size()];
        for (q, buf) in sends {
            out[*q].clone_from(buf);
        }
        let mut got = self.all_to_all(&out);
        for (q, buf) in recvs.iter_mut() {
            *buf = std::mem::take(&mut got[*q]);
        }
    }
    /// Every process's `mine`, by rank, on rank 0 (`None` on the others): the output's gather.
    fn gather(&self, mine: &[Real]) -> Option<Vec<Vec<Real>>> {
        let all = self.all_gather(mine);
        (self.rank() == 0).then_some(all)
    }
}

/// `op` over the ranks' vectors, element by element, in rank order.
fn fold_each(all: Vec<Vec<Real>>, op: impl Fn(Real, Real) -> Real) -> Vec<Real> {
    let mut it = all.into_iter();
    let first = it.next().unwrap_or_default();
    it.fold(first, |acc, v| acc.iter().zip(&v).map(|(&a, &b)| op(a, b)).collect())
}

/// The smallest box holding every point of `points` (`dim` values each): `(lo, hi)`, empty
/// (`lo = inf`) where there are none.
pub fn bounding_box<'a>(points: impl Iterator<Item = &'a [Real]>, dim: usize) -> (Vec<Real>, Vec<Real>) {
    let (mut lo, mut hi) = (vec![Real::INFINITY; dim], vec![Real::NEG_INFINITY; dim]);
    for p in points {
        for d in 0..dim {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    (lo, hi)
}

/// The box of every rank's box.
pub fn global_box<T: Transport>(transport: &T, lo: &[Real], hi: &[Real]) -> (Vec<Real>, Vec<Real>) {
    (transport.min_each(lo), transport.max_each(hi))
}
