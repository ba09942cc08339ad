//! Distributed runs: `mpirun -np N sph CASE.toml` (the `mpi` feature). The split itself (the
//! partition along a Morton curve, the migration, the halo refresh, the output gathered to rank
//! 0) is [`sph_core::distributed`]'s, over any transport; this module is MPI's transport for
//! it, through rsmpi, and the launch: one rank writes, all agree on errors.

use mpi::collective::SystemOperation;
use mpi::datatype::{Partition, PartitionMut};
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use mpi::Count;

use sph_core::case::Case;
use sph_core::distributed::{self, Split, Transport};
use sph_core::domain::Collective;
use sph_core::scene::Solver;

use crate::run::{RunError, Spread};

/// The reductions over `MPI_COMM_WORLD`.
#[derive(Clone, Copy, Debug, Default)]
pub struct World;

fn world() -> SimpleCommunicator {
    SimpleCommunicator::world()
}

impl World {
    fn reduce(x: f64, op: SystemOperation) -> f64 {
        let mut y = 0.0;
        world().all_reduce_into(&x, &mut y, op);
        y
    }
}

impl Collective for World {
    fn min(&self, x: f64) -> f64 {
        Self::reduce(x, SystemOperation::min())
    }
    fn max(&self, x: f64) -> f64 {
        Self::reduce(x, SystemOperation::max())
    }
    fn sum(&self, x: f64) -> f64 {
        Self::reduce(x, SystemOperation::sum())
    }
    fn min_key(&self, key: u64) -> u64 {
        let mut y = 0u64;
        world().all_reduce_into(&key, &mut y, SystemOperation::min());
        y
    }
    fn share(&self, text: Option<String>) -> String {
        let bytes = text.unwrap_or_default().into_bytes();
        let all = all_gather_varcount(&bytes);
        all.into_iter()
            .find(|b| !b.is_empty())
            .map(|b| String::from_utf8_lossy(&b).into_owned())
            .unwrap_or_default()
    }
}

/// This process's rank and the number of ranks.
pub fn rank_and_size() -> (usize, usize) {
    let w = world();
    (w.rank() as usize, w.size() as usize)
}

fn displacements(counts: &[Count]) -> Vec<Count> {
    counts.iter().scan(0, |at, &c| Some(std::mem::replace(at, *at + c))).collect()
}

/// Every rank's `mine`, on every rank.
fn all_gather_varcount<T: Equivalence + Copy + Default>(mine: &[T]) -> Vec<Vec<T>> {
    let w = world();
    let n = w.size() as usize;
    let mut counts = vec![0 as Count; n];
    w.all_gather_into(&(mine.len() as Count), &mut counts[..]);
    let displs = displacements(&counts);
    let mut buf = vec![T::default(); counts.iter().map(|&c| c as usize).sum()];
    {
        let mut part = PartitionMut::new(&mut buf[..], &counts[..], &displs[..]);
        w.all_gather_varcount_into(mine, &mut part);
    }
    split_by(&buf, &counts)
}

fn split_by<T: Copy>(buf: &[T], counts: &[Count]) -> Vec<Vec<T>> {
    let mut at = 0;
    counts
        .iter()
        .map(|&c| {
            let part = buf[at..at + c as usize].to_vec();
            at += c as usize;
            part
        })
        .collect()
}

/// Sends `out[r]` to rank `r`, for every `r`; returns what each rank sent here.
fn all_to_all(out: &[Vec<f64>]) -> Vec<Vec<f64>> {
    let w = world();
    let send_counts: Vec<Count> = out.iter().map(|b| b.len() as Count).collect();
    let mut recv_counts = vec![0 as Count; out.len()];
    w.all_to_all_into(&send_counts[..], &mut recv_counts[..]);
    let flat: Vec<f64> = out.concat();
    let (sd, rd) = (displacements(&send_counts), displacements(&recv_counts));
    let mut buf = vec![0.0; recv_counts.iter().map(|&c| c as usize).sum()];
    {
        let send = Partition::new(&flat[..], &send_counts[..], &sd[..]);
        let mut recv = PartitionMut::new(&mut buf[..], &recv_counts[..], &rd[..]);
        w.all_to_all_varcount_into(&send, &mut recv);
    }
    split_by(&buf, &recv_counts)
}

impl Transport for World {
    fn rank(&self) -> usize {
        world().rank() as usize
    }
    fn size(&self) -> usize {
        world().size() as usize
    }
    fn all_gather(&self, mine: &[f64]) -> Vec<Vec<f64>> {
        all_gather_varcount(mine)
    }
    fn all_to_all(&self, out: &[Vec<f64>]) -> Vec<Vec<f64>> {
        all_to_all(out)
    }
    fn min_each(&self, x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; x.len()];
        world().all_reduce_into(x, &mut y[..], SystemOperation::min());
        y
    }
    fn max_each(&self, x: &[f64]) -> Vec<f64> {
        let mut y = vec![0.0; x.len()];
        world().all_reduce_into(x, &mut y[..], SystemOperation::max());
        y
    }
    fn sum_each(&self, x: &[u64]) -> Vec<u64> {
        let mut y = vec![0u64; x.len()];
        world().all_reduce_into(x, &mut y[..], SystemOperation::sum());
        y
    }
    fn exchange(&self, sends: &[(usize, Vec<f64>)], recvs: &mut [(usize, Vec<f64>)]) {
        let w = world();
        mpi::request::scope(|scope| {
            let requests: Vec<_> = (sends.iter())
                .map(|(q, buf)| w.process_at_rank(*q as i32).immediate_send(scope, &buf[..]))
                .collect();
            for (q, buf) in recvs.iter_mut() {
                w.process_at_rank(*q as i32).receive_into(&mut buf[..]);
            }
            for r in requests {
                r.wait();
            }
        });
    }
    fn gather(&self, mine: &[f64]) -> Option<Vec<Vec<f64>>> {
        let w = world();
        let root = w.process_at_rank(0);
        if w.rank() == 0 {
            let mut counts = vec![0 as Count; w.size() as usize];
            root.gather_into_root(&(mine.len() as Count), &mut counts[..]);
            let displs = displacements(&counts);
            let mut all = vec![0.0; counts.iter().map(|&c| c as usize).sum()];
            {
                let mut part = PartitionMut::new(&mut all[..], &counts[..], &displs[..]);
                root.gather_varcount_into_root(mine, &mut part);
            }
            Some(split_by(&all, &counts))
        } else {
            root.gather_into(&(mine.len() as Count));
            root.gather_varcount_into(mine);
            None
        }
    }
}

/// The MPI launch: one rank writes, all agree on errors, and the solver is split.
pub struct Ranks {
    rank: usize,
    size: usize,
}

impl Ranks {
    /// The ranks of `MPI_COMM_WORLD` (MPI must be initialized).
    pub fn new() -> Self {
        let (rank, size) = rank_and_size();
        Self { rank, size }
    }
}

impl Default for Ranks {
    fn default() -> Self {
        Self::new()
    }
}

impl Spread for Ranks {
    fn writes(&self) -> bool {
        self.rank == 0
    }
    fn all(&self, ok: bool) -> bool {
        World.min(if ok { 1.0 } else { 0.0 }) > 0.0
    }
    fn any(&self, flag: bool) -> bool {
        World.max(if flag { 1.0 } else { 0.0 }) > 0.0
    }
    fn refuse(&self, case: &Case) -> Result<(), RunError> {
        Ok(distributed::refuse(case, self.size)?)
    }
    fn split(&self, case: &Case, whole: Box<dyn Solver>) -> Result<Box<dyn Solver>, RunError> {
        Ok(Box::new(Split::new(case, whole, World)?))
    }
}
