//! [`Threads`]: a split run in one process, a thread a rank, the messages passed through shared
//! memory. It runs the same partition, halo and migration as an MPI run, so the tests check
//! rank-count independence without `mpirun`, and Python or the studies can split a run without
//! an MPI library. It is not a way to run faster: the ranks' threads share the process's cores
//! and its one rayon pool.

use std::sync::{Arc, Barrier, Mutex};

use super::Transport;
use crate::domain::Collective;
use crate::types::Real;

/// The board the ranks post their messages on: slot `from * size + to`, as bits.
struct Board {
    slots: Mutex<Vec<Vec<u64>>>,
    barrier: Barrier,
}

/// One rank of a split run inside one process ([`Threads::ranks`]); every rank's thread calls
/// each operation at the same point, as MPI ranks do.
#[derive(Clone)]
pub struct Threads {
    rank: usize,
    size: usize,
    board: Arc<Board>,
}

impl Threads {
    /// The `size` ranks of one run, to be moved each into its own thread.
    pub fn ranks(size: usize) -> Vec<Threads> {
        let size = size.max(1);
        let board =
            Arc::new(Board { slots: Mutex::new(vec![Vec::new(); size * size]), barrier: Barrier::new(size) });
        (0..size).map(|rank| Threads { rank, size, board: board.clone() }).collect()
    }

    /// Posts `out[r]` for rank `r` and takes what each rank posted here (every rank together).
    fn post(&self, out: Vec<Vec<u64>>) -> Vec<Vec<u64>> {
        let n = self.size;
        {
            let mut slots = self.board.slots.lock().expect("no rank panicked");
            for (to, buf) in out.into_iter().enumerate() {
                slots[self.rank * n + to] = buf;
            }
        }
        self.board.barrier.wait();
        let got = {
            let mut slots = self.board.slots.lock().expect("no rank panicked");
            (0..n).map(|from| std::mem::take(&mut slots[from * n + self.rank])).collect()
        };
        // No rank posts again before every rank has taken its messages.
        self.board.barrier.wait();
        got
    }

    fn gather_bits(&self, mine: Vec<u64>) -> Vec<Vec<u64>> {
        self.post(vec![mine; self.size])
    }
}

fn bits(x: &[Real]) -> Vec<u64> {
    x.iter().map(|v| v.to_bits()).collect()
}

fn reals(b: &[u64]) -> Vec<Real> {
    b.iter().map(|&v| Real::from_bits(v)).collect()
}

impl Collective for Threads {
    fn min(&self, x: Real) -> Real {
        self.all_gather(&[x]).iter().map(|v| v[0]).fold(Real::INFINITY, Real::min)
    }
    fn max(&self, x: Real) -> Real {
        self.all_gather(&[x]).iter().map(|v| v[0]).fold(Real::NEG_INFINITY, Real::max)
    }
    fn sum(&self, x: Real) -> Real {
        // In rank order, as MPI's reduction on a few ranks adds them.
        self.all_gather(&[x]).iter().map(|v| v[0]).sum()
    }
    fn min_key(&self, key: u64) -> u64 {
        self.gather_bits(vec![key]).iter().map(|v| v[0]).min().unwrap_or(u64::MAX)
    }
    fn share(&self, text: Option<String>) -> String {
        let mine: Vec<u64> = text.unwrap_or_default().into_bytes().into_iter().map(u64::from).collect();
        let all = self.gather_bits(mine);
        let first = all.into_iter().find(|b| !b.is_empty()).unwrap_or_default();
        String::from_utf8_lossy(&first.into_iter().map(|b| b as u8).collect::<Vec<u8>>()).into_owned()
    }
}

impl Transport for Threads {
    fn rank(&self) -> usize {
        self.rank
    }
    fn size(&self) -> usize {
        self.size
    }
    fn all_gather(&self, mine: &[Real]) -> Vec<Vec<Real>> {
        self.gather_bits(bits(mine)).iter().map(|b| reals(b)).collect()
    }
    fn all_to_all(&self, out: &[Vec<Real>]) -> Vec<Vec<Real>> {
        self.post(out.iter().map(|b| bits(b)).collect()).iter().map(|b| reals(b)).collect()
    }
    fn sum_each(&self, x: &[u64]) -> Vec<u64> {
        let all = self.gather_bits(x.to_vec());
        (0..x.len()).map(|k| all.iter().map(|v| v[k]).sum()).collect()
    }
}
