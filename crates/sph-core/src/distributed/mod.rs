//! A run split over processes: each steps the particles of one region of space plus a halo of
//! copies of its neighbours' particles ([`crate::domain`] says why the halo is thick and how
//! the result stays that of one process, bit for bit). This module is the split itself, over
//! any [`Transport`]: the partition along a Morton curve weighted by each particle's neighbour
//! count, the migration of whole particles, the halo refresh before every step, and the
//! gathering of the output to rank 0. `sph-cli`'s `mpi` feature gives it MPI's transport;
//! [`Threads`] runs it in one process.
//!
//! The split is made again when particles have moved far enough to use up the halo's skin, when
//! a kernel support has grown past what the halo holds, or when the ranks' work is more than
//! [`IMBALANCE`] out of balance.

mod gather;
mod halo;
mod partition;
mod solver;
mod threads;
mod transport;

pub use threads::Threads;
pub use transport::{bounding_box, global_box, Transport};

use std::cell::RefCell;
use std::time::Instant;

use crate::case::{Case, CaseError, FormulationName};
use crate::error::Instability;
use crate::scene::Solver;
use crate::settings::EnergyGuard;
use crate::types::Real;

/// The work of the busiest rank over the mean that makes the split be made again.
pub const IMBALANCE: Real = 1.1;

/// Steps between the checks of the balance.
const BALANCE_EVERY: u64 = 50;

/// The first steps of a run, left out of [`Stats::step_seconds`] (first-touch and cache warm-up).
pub const WARMUP_STEPS: u64 = 2;

/// The halo's skin as a fraction of the largest support: how far particles may move relative
/// to each other before the split is made again. It starts at [`SKIN`] and doubles, up to
/// [`MAX_SKIN`], whenever the motion uses it up in fewer than [`SPLIT_EVERY`] steps: a fast
/// flow trades a thicker halo for fewer re-splits (each costs several steps).
const SKIN: Real = 0.5;

/// The largest skin, in supports.
const MAX_SKIN: Real = 2.0;

/// The fewest steps between re-splits for motion that the skin aims at.
const SPLIT_EVERY: u64 = 20;

/// What a split over `size` processes cannot run yet, refused before anything is written.
pub fn refuse(case: &Case, size: usize) -> Result<(), CaseError> {
    if case.domain.axisymmetric && size > 1 {
        return Err(CaseError::at(
            "domain.axisymmetric",
            "axisymmetric runs do not run on more than one MPI rank yet (the axis is a mirror, and \
             the mirror images of another rank's particles are not in the halo): run on one rank",
        ));
    }
    if !case.domain.symmetry.is_empty() && size > 1 {
        return Err(CaseError::at(
            "domain.symmetry",
            "symmetry planes do not run on more than one MPI rank yet (the mirror images of \
             another rank's particles are not in the halo): run on one rank",
        ));
    }
    if case.simulation.formulation == FormulationName::TotalLagrangian && size > 1 {
        return Err(CaseError::at(
            "simulation.formulation",
            "total-lagrangian does not run on more than one MPI rank yet (its reference pairs and \
             its re-referencing are not split): run it on one rank",
        ));
    }
    Ok(())
}

/// The run as one solver, made of this rank's part.
pub struct Split<T: Transport> {
    case: Case,
    /// The processes of the run.
    transport: T,
    rank: usize,
    size: usize,
    local: Box<dyn Solver>,
    /// Global ids of the local particles, by local id (ascending).
    gid: Vec<u64>,
    owned: Vec<bool>,
    /// The local ids of the owned particles each rank holds as ghosts.
    sends: Vec<(usize, Vec<usize>)>,
    /// The local ids of the ghosts from each rank, in the order it sends them.
    recvs: Vec<(usize, Vec<usize>)>,
    /// Positions of the local particles at the split, by local id (flat).
    anchor: Vec<Real>,
    /// The largest support at the split, and the halo's skin.
    support: Real,
    skin: Real,
    /// The pair loops a step chains (the halo holds this many supports).
    loops: usize,
    total: usize,
    active_total: usize,
    guard: Option<EnergyGuard>,
    /// The particles that no ghost refresh is due for: the split was just made.
    fresh: bool,
    last_balance: u64,
    /// The skin in supports, and the step of the last split.
    skin_factor: Real,
    last_split: u64,
    /// Rank 0's view of the whole run at a step, made for the outputs.
    whole: RefCell<Option<(u64, Box<dyn Solver>)>>,
    /// The step of the last gathering (on every rank).
    gathered_at: std::cell::Cell<Option<u64>>,
    stats: Stats,
}

/// What the split costs, for `sph scaling` and the notes.
#[derive(Clone, Copy, Debug, Default)]
pub struct Stats {
    /// Splits made (the first included).
    pub splits: u64,
    /// Ghosts and owned particles on this rank at the last split.
    pub ghosts: usize,
    /// Owned particles on this rank at the last split.
    pub owned: usize,
    /// Reals sent per step by the refresh.
    pub reals_per_step: usize,
    /// Seconds in refreshes and splits.
    pub refresh_seconds: Real,
    /// Seconds in splits.
    pub split_seconds: Real,
    /// Splits made because the work was out of balance.
    pub balance_splits: u64,
    /// Particles this rank received from another at the splits after the first.
    pub migrated: usize,
    /// Steps taken.
    pub steps: u64,
    /// The steps after the first [`WARMUP_STEPS`], and the seconds they took (refreshes and
    /// re-splits included).
    pub timed_steps: u64,
    /// See `timed_steps`.
    pub step_seconds: Real,
}

impl<T: Transport> Split<T> {
    /// This process's part of the run of `case` whose whole scene is `whole` (every process
    /// builds it; [`Split`] keeps only the particles of its own region and its halo), split
    /// over the processes of `transport`. Every process calls it together.
    pub fn new(case: &Case, whole: Box<dyn Solver>, transport: T) -> Result<Self, CaseError> {
        let (rank, size) = (transport.rank(), transport.size());
        let state = whole.restart();
        let n = state.particles;
        // Each rank starts from a contiguous share of the ids; the first split moves them.
        let (a, b) = (rank * n / size, (rank + 1) * n / size);
        let ids: Vec<usize> = (a..b).collect();
        let weights: Vec<u64> = whole.row_lengths()[a..b].iter().map(|&w| w as u64 + 1).collect();
        let rows = state.select(&ids);
        let support = transport.max(whole.largest_support());
        let loops = whole.chained_loops();
        let mut split = Self {
            case: case.clone(),
            transport,
            rank,
            size,
            local: whole,
            gid: Vec::new(),
            owned: Vec::new(),
            sends: Vec::new(),
            recvs: Vec::new(),
            anchor: Vec::new(),
            support,
            skin: SKIN * support,
            loops,
            total: n,
            active_total: state.active,
            guard: None,
            fresh: true,
            last_balance: state.steps,
            skin_factor: SKIN,
            last_split: state.steps,
            whole: RefCell::new(None),
            gathered_at: std::cell::Cell::new(None),
            stats: Stats::default(),
        };
        split.guard = split.local.energy_guard();
        split.make(rows, ids.iter().map(|&i| i as u64).collect(), weights)?;
        Ok(split)
    }

    /// One step of the local solver between the refresh and the split's check.
    fn stepped(
        &mut self,
        step: impl FnOnce(&mut dyn Solver) -> Result<bool, Instability>,
    ) -> Result<bool, Instability> {
        let start = Instant::now();
        self.refresh();
        let more = step(self.local.as_mut())?;
        if let Err(e) = self.maybe_split() {
            // The split of a state every rank could step: it cannot fail on good input.
            panic!("the split failed: {e}");
        }
        self.stats.steps += 1;
        if self.stats.steps > WARMUP_STEPS {
            self.stats.timed_steps += 1;
            self.stats.step_seconds += start.elapsed().as_secs_f64();
        }
        Ok(more)
    }

    /// What the split costs on this rank.
    pub fn stats(&self) -> Stats {
        self.stats
    }
}

/// With `SPH_MPI_STATS=FILE`, each rank appends to FILE what its split cost at the end.
impl<T: Transport> Drop for Split<T> {
    fn drop(&mut self) {
        if std::env::var_os("SPH_MPI_STATS").is_some() {
            let s = self.stats;
            // Straight to the terminal: the other ranks' stderr may be silenced.
            let line = format!(
                "rank {}: splits {} ({} for balance), migrated {}, owned {}, ghosts {} ({:.3} a owned particle), {} reals sent a step, {:.3} s refreshing and {:.3} s splitting, timed steps {} in {:.6} s\n",
                self.rank,
                s.splits,
                s.balance_splits,
                s.migrated,
                s.owned,
                s.ghosts,
                s.ghosts as Real / s.owned.max(1) as Real,
                s.reals_per_step,
                s.refresh_seconds - s.split_seconds,
                s.split_seconds,
                s.timed_steps,
                s.step_seconds
            );
            // To a file: the other ranks' output is silenced.
            let path = std::env::var("SPH_MPI_STATS").unwrap_or_default();
            if let Ok(mut f) = std::fs::OpenOptions::new().create(true).append(true).open(&path) {
                let _ = std::io::Write::write_all(&mut f, line.as_bytes());
            }
        }
    }
}
