//! Distributed runs: `mpirun -np N sph CASE.toml` (the `mpi` feature). Each rank steps the
//! particles of one region of space plus a halo of copies of its neighbours' particles
//! ([`sph_core::domain`] says why the halo is thick and how the result stays that of one
//! process, bit for bit); this module is the transport, through rsmpi: the split along a Morton
//! curve weighted by each particle's neighbour count, the migration of whole particles, the
//! halo refresh before every step, and the gathering of the output to rank 0.
//!
//! The split is made again when particles have moved far enough to use up the halo's skin, when
//! a kernel support has grown past what the halo holds, or when the ranks' work is more than
//! [`IMBALANCE`] out of balance.

use std::cell::RefCell;
use std::sync::Arc;
use std::time::Instant;

use mpi::collective::SystemOperation;
use mpi::datatype::{Partition, PartitionMut};
use mpi::topology::SimpleCommunicator;
use mpi::traits::*;
use mpi::Count;

use sph_core::case::Case;
use sph_core::domain::{self, Collective, Domain};
use sph_core::fields::{Field, FieldData, State};
use sph_core::scene::{self, Restart, Solver};
use sph_core::settings::EnergyGuard;
use sph_core::{Diagnostics, Instability};

use crate::run::{RunError, Spread};

/// The work of the busiest rank over the mean that makes the split be made again.
pub const IMBALANCE: f64 = 1.1;

/// Steps between the checks of the balance.
const BALANCE_EVERY: u64 = 50;

/// The first steps of a run, left out of [`Stats::step_seconds`] (first-touch and cache warm-up).
pub const WARMUP_STEPS: u64 = 2;

/// The halo's skin as a fraction of the largest support: how far particles may move relative
/// to each other before the split is made again. It starts at [`SKIN`] and doubles, up to
/// [`MAX_SKIN`], whenever the motion uses it up in fewer than [`SPLIT_EVERY`] steps: a fast
/// flow trades a thicker halo for fewer re-splits (each costs several steps).
const SKIN: f64 = 0.5;

/// The largest skin, in supports.
const MAX_SKIN: f64 = 2.0;

/// The fewest steps between re-splits for motion that the skin aims at.
const SPLIT_EVERY: u64 = 20;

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

/// The smallest box holding every point of `points` (`dim` values each): `(lo, hi)`, empty
/// (`lo = inf`) where there are none.
fn bounding_box<'a>(points: impl Iterator<Item = &'a [f64]>, dim: usize) -> (Vec<f64>, Vec<f64>) {
    let (mut lo, mut hi) = (vec![f64::INFINITY; dim], vec![f64::NEG_INFINITY; dim]);
    for p in points {
        for d in 0..dim {
            lo[d] = lo[d].min(p[d]);
            hi[d] = hi[d].max(p[d]);
        }
    }
    (lo, hi)
}

/// The box of every rank's box.
fn global_box(lo: &[f64], hi: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let w = world();
    let (mut glo, mut ghi) = (vec![0.0; lo.len()], vec![0.0; hi.len()]);
    w.all_reduce_into(lo, &mut glo[..], SystemOperation::min());
    w.all_reduce_into(hi, &mut ghi[..], SystemOperation::max());
    (glo, ghi)
}

/// The rows of `parts` (each its particles' global ids and rows) put together in global-id
/// order, with the ids.
fn in_id_order(parts: &[(&[u64], &Restart)]) -> (Vec<u64>, Restart) {
    let mut order: Vec<(u64, usize, usize)> = (parts.iter().enumerate())
        .flat_map(|(p, (g, _))| g.iter().enumerate().map(move |(r, &g)| (g, p, r)))
        .collect();
    order.sort_unstable();
    let states: Vec<Restart> = parts.iter().map(|(_, s)| (*s).clone()).collect();
    let rows = Restart::assemble(&states, &order.iter().map(|&(_, p, r)| (p, r)).collect::<Vec<_>>());
    (order.iter().map(|&(g, _, _)| g).collect(), rows)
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
        if !case.domain.symmetry.is_empty() && self.size > 1 {
            return Err(RunError::Case(sph_core::case::CaseError::at(
                "domain.symmetry",
                "symmetry planes do not run on more than one MPI rank yet (the mirror images of \
                 another rank's particles are not in the halo): run on one rank",
            )));
        }
        if case.simulation.formulation == sph_core::case::FormulationName::TotalLagrangian && self.size > 1 {
            return Err(RunError::Case(sph_core::case::CaseError::at(
                "simulation.formulation",
                "total-lagrangian does not run on more than one MPI rank yet (its reference pairs and \
                 its re-referencing are not split): run it on one rank",
            )));
        }
        Ok(())
    }
    fn split(&self, case: &Case, whole: Box<dyn Solver>) -> Result<Box<dyn Solver>, RunError> {
        Ok(Box::new(Split::new(case, whole, self.rank, self.size)?))
    }
}

/// The run as one solver, made of this rank's part.
pub struct Split {
    case: Case,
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
    anchor: Vec<f64>,
    /// The largest support at the split, and the halo's skin.
    support: f64,
    skin: f64,
    /// The pair loops a step chains (the halo holds this many supports).
    loops: usize,
    total: usize,
    active_total: usize,
    guard: Option<EnergyGuard>,
    /// The particles that no ghost refresh is due for: the split was just made.
    fresh: bool,
    last_balance: u64,
    /// The skin in supports, and the step of the last split.
    skin_factor: f64,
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
    pub refresh_seconds: f64,
    /// Seconds in splits.
    pub split_seconds: f64,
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
    pub step_seconds: f64,
}

impl Split {
    fn new(case: &Case, whole: Box<dyn Solver>, rank: usize, size: usize) -> Result<Self, RunError> {
        let state = whole.restart();
        let n = state.particles;
        // Each rank starts from a contiguous share of the ids; the first split moves them.
        let (a, b) = (rank * n / size, (rank + 1) * n / size);
        let ids: Vec<usize> = (a..b).collect();
        let weights: Vec<u64> = whole.row_lengths()[a..b].iter().map(|&w| w as u64 + 1).collect();
        let rows = state.select(&ids);
        let support = World.max(whole.largest_support());
        let loops = whole.chained_loops();
        let mut split = Self {
            case: case.clone(),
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

    /// Makes the split from the particles this rank owns now (`rows`, their global ids and
    /// weights): every rank calls it together.
    fn make(&mut self, rows: Restart, gids: Vec<u64>, weights: Vec<u64>) -> Result<(), RunError> {
        let start = Instant::now();
        let dim = rows.dimension;
        let width = rows.row_width();
        let position = |r: &Restart| match r.fields.iter().find(|(f, _)| *f == Field::Position) {
            Some((_, FieldData::Real(v))) => v.clone(),
            _ => Vec::new(),
        };
        let x = position(&rows);
        // The box of the whole run.
        let (lo, hi) = bounding_box(x.chunks_exact(dim), dim);
        let (glo, mut ghi) = global_box(&lo, &hi);
        // A cube, so that the curve's cells are cubes and its first cuts cross the longest side
        // (a bar cut along its length would make every particle near the cut a ghost).
        let side = (0..dim).map(|d| ghi[d] - glo[d]).fold(0.0, f64::max);
        for d in 0..dim {
            ghi[d] = glo[d] + side;
        }
        // Weights per bin of the curve, over all ranks.
        let keys: Vec<usize> =
            x.chunks_exact(dim).map(|p| domain::bin_of(domain::morton_key(p, &glo, &ghi), dim)).collect();
        let mut hist = vec![0u64; domain::bins(dim)];
        for (&k, &wt) in keys.iter().zip(&weights) {
            hist[k] += wt;
        }
        let mut total = vec![0u64; hist.len()];
        world().all_reduce_into(&hist[..], &mut total[..], SystemOperation::sum());
        let owner = domain::split_bins(&total, self.size);
        // Migration: whole rows to their new owners.
        let mut picks: Vec<Vec<usize>> = vec![Vec::new(); self.size];
        for (k, &bin) in keys.iter().enumerate() {
            picks[owner[bin] as usize].push(k);
        }
        let pack = |rows: &Restart, gids: &[u64], weights: &[u64], pick: &[usize]| {
            let part = rows.select(pick);
            let mut buf = Vec::with_capacity(pick.len() * (width + 2) + 2);
            buf.push(pick.len() as f64);
            buf.push(part.active as f64);
            buf.extend(pick.iter().map(|&k| gids[k] as f64));
            buf.extend(pick.iter().map(|&k| weights[k] as f64));
            buf.extend(part.to_flat());
            buf
        };
        let out: Vec<Vec<f64>> = picks.iter().map(|p| pack(&rows, &gids, &weights, p)).collect();
        let unpack = |buf: &[f64]| {
            let (n, active) = (buf[0] as usize, buf[1] as usize);
            let gids: Vec<u64> = buf[2..2 + n].iter().map(|&g| g as u64).collect();
            let weights: Vec<u64> = buf[2 + n..2 + 2 * n].iter().map(|&g| g as u64).collect();
            (gids, weights, Restart::from_flat(&rows, n, active, &buf[2 + 2 * n..]))
        };
        let parts: Vec<_> = all_to_all(&out).iter().map(|b| unpack(b)).collect();
        if self.stats.splits > 0 {
            self.stats.migrated += parts
                .iter()
                .enumerate()
                .filter(|&(q, _)| q != self.rank)
                .map(|(_, (g, _, _))| g.len())
                .sum::<usize>();
        }
        let (owned_gids, owned_rows) =
            in_id_order(&parts.iter().map(|(g, _, r)| (&g[..], r)).collect::<Vec<_>>());
        // Ghosts: every owned particle within the halo of another rank's box.
        let ox = position(&owned_rows);
        let (lo, hi) = bounding_box(ox.chunks_exact(dim), dim);
        let boxes = all_gather_varcount(&[lo, hi].concat());
        let halo = domain::halo_width(1.1 * self.support, self.loops, self.skin);
        // A periodic axis: the boxes' images across the faces are near too (the local run sees
        // every ghost at its nearest image).
        let period = self.period();
        let mut ghost_picks: Vec<Vec<usize>> = vec![Vec::new(); self.size];
        for (q, b) in boxes.iter().enumerate().filter(|&(q, _)| q != self.rank) {
            let (qlo, qhi) = b.split_at(dim);
            ghost_picks[q] = (0..owned_gids.len())
                .filter(|&k| domain::near_box_in(&ox[k * dim..(k + 1) * dim], qlo, qhi, halo, &period))
                .collect();
        }
        let no_weights = vec![0u64; owned_gids.len()];
        let out: Vec<Vec<f64>> =
            ghost_picks.iter().map(|p| pack(&owned_rows, &owned_gids, &no_weights, p)).collect();
        let ghosts: Vec<_> = all_to_all(&out).iter().map(|b| unpack(b)).collect();
        // The local set in global-id order.
        let mut all: Vec<(u64, usize, usize, bool)> =
            owned_gids.iter().enumerate().map(|(r, &g)| (g, 0, r, true)).collect();
        for (q, (g, _, _)) in ghosts.iter().enumerate() {
            all.extend(g.iter().enumerate().map(|(r, &g)| (g, q + 1, r, false)));
        }
        all.sort_unstable();
        let mut states = vec![owned_rows];
        states.extend(ghosts.iter().map(|(_, _, s)| s.clone()));
        let local_rows =
            Restart::assemble(&states, &all.iter().map(|&(_, p, r, _)| (p, r)).collect::<Vec<_>>());
        self.gid = all.iter().map(|&(g, _, _, _)| g).collect();
        self.owned = all.iter().map(|&(_, _, _, o)| o).collect();
        let local_of = |g: u64| self.gid.binary_search(&g).expect("every ghost is local");
        self.sends = (0..self.size)
            .filter(|&q| !ghost_picks[q].is_empty())
            .map(|q| (q, ghost_picks[q].iter().map(|&k| local_of(owned_gids[k])).collect()))
            .collect();
        self.recvs = (ghosts.iter().enumerate())
            .filter(|(_, (g, _, _))| !g.is_empty())
            .map(|(q, (g, _, _))| (q, g.iter().map(|&g| local_of(g)).collect()))
            .collect();
        self.anchor = position(&local_rows);
        let mut local = scene::resume(&self.case, &local_rows)?;
        local.join(Domain {
            global_id: self.gid.clone(),
            owned: self.owned.clone(),
            active: self.active_total,
            energy_guard: self.guard,
            collective: Arc::new(World),
        });
        self.local = local;
        self.fresh = true;
        self.whole.replace(None);
        self.gathered_at.set(None);
        let owned = self.owned.iter().filter(|&&o| o).count();
        self.stats.splits += 1;
        self.stats.owned = owned;
        self.stats.ghosts = self.owned.len() - owned;
        self.stats.reals_per_step = self.sends.iter().map(|(_, ids)| ids.len() * width).sum();
        let seconds = start.elapsed().as_secs_f64();
        self.stats.split_seconds += seconds;
        self.stats.refresh_seconds += seconds;
        Ok(())
    }

    /// The period along each axis (infinite where the case's space is open).
    fn period(&self) -> Vec<f64> {
        let axes = self.case.domain.periodic.axes();
        (0..self.local.dimension()).map(|d| axes[d].map_or(f64::INFINITY, |[lo, hi]| hi - lo)).collect()
    }

    /// Refreshes the ghosts from their owners (every rank together).
    fn refresh(&mut self) {
        if std::mem::take(&mut self.fresh) {
            return;
        }
        let start = Instant::now();
        let w = world();
        let outgoing: Vec<Vec<f64>> =
            self.sends.iter().map(|(_, ids)| self.local.rows(ids).to_flat()).collect();
        let like = self.local.rows(&[]);
        let width = like.row_width();
        let mut incoming: Vec<Vec<f64>> =
            self.recvs.iter().map(|(_, ids)| vec![0.0; ids.len() * width]).collect();
        mpi::request::scope(|scope| {
            let requests: Vec<_> = (self.sends.iter().zip(&outgoing))
                .map(|((q, _), buf)| w.process_at_rank(*q as i32).immediate_send(scope, &buf[..]))
                .collect();
            for ((q, _), buf) in self.recvs.iter().zip(incoming.iter_mut()) {
                w.process_at_rank(*q as i32).receive_into(&mut buf[..]);
            }
            for r in requests {
                r.wait();
            }
        });
        for ((_, ids), buf) in self.recvs.iter().zip(&incoming) {
            let active = ids.iter().filter(|&&id| (self.gid[id] as usize) < self.active_total).count();
            let rows = Restart::from_flat(&like, ids.len(), active, buf);
            self.local.overwrite(ids, &rows).expect("the ranks' rows agree");
        }
        self.stats.refresh_seconds += start.elapsed().as_secs_f64();
    }

    /// After a step: makes the split again where the halo no longer covers what the next step
    /// needs, or the work is out of balance (every rank together).
    fn maybe_split(&mut self) -> Result<(), RunError> {
        let x = match self.local.field(Field::Position) {
            Some(FieldData::Real(v)) => v,
            _ => Vec::new(),
        };
        // How far two particles can have moved relative to each other: twice the largest
        // distance of a displacement from the middle of all of them (a body that only
        // translates uses up nothing).
        let dim = self.local.dimension();
        let moves = || {
            (x.chunks_exact(dim).zip(self.anchor.chunks_exact(dim)))
                .zip(&self.owned)
                .filter(|(_, &o)| o)
                .map(|((a, b), _)| (a, b))
        };
        // Along a periodic axis to the nearest image: a particle wrapped across a face has
        // moved by what it travelled, not by the period.
        let period = self.period();
        let displacements: Vec<f64> = moves()
            .flat_map(|(a, b)| {
                let period = &period;
                a.iter().zip(b).enumerate().map(move |(d, (a, b))| match period[d] {
                    l if l.is_finite() => (a - b) - l * ((a - b) / l).round(),
                    _ => a - b,
                })
            })
            .collect();
        let (lo, hi) = bounding_box(displacements.chunks_exact(dim), dim);
        let (glo, ghi) = global_box(&lo, &hi);
        let middle: Vec<f64> = glo.iter().zip(&ghi).map(|(a, b)| 0.5 * (a + b)).collect();
        let farthest = (displacements.chunks_exact(dim))
            .map(|d| (0..dim).map(|k| (d[k] - middle[k]).powi(2)).sum::<f64>())
            .fold(0.0, f64::max)
            .sqrt();
        let moved = World.max(farthest);
        let support = World.max(self.local.largest_support());
        let steps = self.local.steps();
        let moved_out = 2.0 * moved > self.skin;
        if moved_out && steps < self.last_split + SPLIT_EVERY {
            self.skin_factor = (2.0 * self.skin_factor).min(MAX_SKIN);
        }
        let mut due = moved_out || support > 1.1 * self.support;
        if !due && steps >= self.last_balance + BALANCE_EVERY {
            self.last_balance = steps;
            let lengths = self.local.row_lengths();
            let work: f64 =
                (lengths.iter().zip(&self.owned)).filter(|(_, &o)| o).map(|(&l, _)| l as f64 + 1.0).sum();
            let (most, mean) = (World.max(work), World.sum(work) / self.size as f64);
            due = most > IMBALANCE * mean;
            self.stats.balance_splits += u64::from(due);
        }
        if !due {
            return Ok(());
        }
        self.support = support;
        self.skin = self.skin_factor * support;
        self.last_split = steps;
        let ids: Vec<usize> = (0..self.gid.len()).filter(|&i| self.owned[i]).collect();
        let rows = self.local.rows(&ids);
        let lengths = self.local.row_lengths();
        let weights: Vec<u64> = ids.iter().map(|&i| lengths[i] as u64 + 1).collect();
        let gids: Vec<u64> = ids.iter().map(|&i| self.gid[i]).collect();
        self.make(rows, gids, weights)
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

    /// Rank 0's solver of the whole run at this step (gathered from every rank; `None` on the
    /// others). Every rank calls it together.
    fn whole(&self) -> Option<std::cell::Ref<'_, Box<dyn Solver>>> {
        let steps = self.local.steps();
        if self.gathered_at.get() != Some(steps) {
            self.gathered_at.set(Some(steps));
            let ids: Vec<usize> = (0..self.gid.len()).filter(|&i| self.owned[i]).collect();
            let rows = self.local.rows(&ids);
            let mut buf: Vec<f64> = vec![ids.len() as f64, rows.active as f64];
            buf.extend(ids.iter().map(|&i| self.gid[i] as f64));
            buf.extend(rows.to_flat());
            let w = world();
            let root = w.process_at_rank(0);
            if self.rank == 0 {
                let mut counts = vec![0 as Count; self.size];
                root.gather_into_root(&(buf.len() as Count), &mut counts[..]);
                let displs = displacements(&counts);
                let mut all = vec![0.0; counts.iter().map(|&c| c as usize).sum()];
                {
                    let mut part = PartitionMut::new(&mut all[..], &counts[..], &displs[..]);
                    root.gather_varcount_into_root(&buf[..], &mut part);
                }
                let parts: Vec<(Vec<u64>, Restart)> = split_by(&all, &counts)
                    .iter()
                    .map(|b| {
                        let (n, active) = (b[0] as usize, b[1] as usize);
                        let g = b[2..2 + n].iter().map(|&g| g as u64).collect();
                        (g, Restart::from_flat(&rows, n, active, &b[2 + n..]))
                    })
                    .collect();
                let (_, state) = in_id_order(&parts.iter().map(|(g, r)| (&g[..], r)).collect::<Vec<_>>());
                let solver = scene::resume(&self.case, &state).expect("the gathered state is the run's");
                self.whole.replace(Some((steps, solver)));
            } else {
                root.gather_into(&(buf.len() as Count));
                root.gather_varcount_into(&buf[..]);
            }
        }
        let whole = self.whole.borrow();
        if whole.is_some() {
            Some(std::cell::Ref::map(whole, |w| &w.as_ref().expect("checked").1))
        } else {
            None
        }
    }

    /// What the split costs on this rank.
    pub fn stats(&self) -> Stats {
        self.stats
    }
}

/// With `SPH_MPI_STATS=FILE`, each rank appends to FILE what its split cost at the end.
impl Drop for Split {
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
                s.ghosts as f64 / s.owned.max(1) as f64,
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

impl Solver for Split {
    fn dimension(&self) -> usize {
        self.local.dimension()
    }
    fn formulation(&self) -> &'static str {
        self.local.formulation()
    }
    fn kernel(&self) -> &'static str {
        self.local.kernel()
    }
    fn time(&self) -> f64 {
        self.local.time()
    }
    fn steps(&self) -> u64 {
        self.local.steps()
    }
    fn next_dt(&self) -> f64 {
        self.local.next_dt()
    }
    fn len(&self) -> usize {
        self.total
    }
    fn active(&self) -> usize {
        self.active_total
    }
    fn pairs(&self) -> usize {
        self.local.pairs()
    }
    fn list_builds(&self) -> u64 {
        self.local.list_builds()
    }
    fn particle_sorts(&self) -> u64 {
        self.local.particle_sorts()
    }
    fn step(&mut self) -> Result<(), Instability> {
        self.stepped(|s| s.step().map(|_| true)).map(|_| ())
    }
    fn step_towards(&mut self, t_end: f64) -> Result<bool, Instability> {
        if self.local.time() >= t_end {
            return Ok(false);
        }
        self.stepped(|s| s.step_towards(t_end))
    }
    fn diagnostics(&self) -> Diagnostics {
        match self.whole() {
            Some(w) => w.diagnostics(),
            None => self.local.diagnostics(),
        }
    }
    fn closest_pair(&self) -> Option<sph_core::pairing::ClosestPair> {
        match self.whole() {
            Some(w) => w.closest_pair(),
            None => None,
        }
    }
    fn state(&self) -> State {
        match self.whole() {
            Some(w) => w.state(),
            None => self.local.state(),
        }
    }
    fn field(&self, field: Field) -> Option<FieldData> {
        match self.whole() {
            Some(w) => w.field(field),
            None => self.local.field(field),
        }
    }
    fn set_velocity(&mut self, _velocity: &[f64]) -> Result<(), String> {
        Err("velocities cannot be set on a run split over MPI ranks".into())
    }
    fn restart(&self) -> Restart {
        match self.whole() {
            Some(w) => w.restart(),
            None => self.local.rows(&[]),
        }
    }
    fn rows(&self, ids: &[usize]) -> Restart {
        self.local.rows(ids)
    }
    fn overwrite(&mut self, ids: &[usize], rows: &Restart) -> Result<(), String> {
        self.local.overwrite(ids, rows)
    }
    fn join(&mut self, domain: Domain) {
        self.local.join(domain)
    }
    fn row_lengths(&self) -> Vec<u32> {
        self.local.row_lengths()
    }
    fn energy_guard(&self) -> Option<EnergyGuard> {
        self.guard
    }
    fn largest_support(&self) -> f64 {
        self.support
    }
    fn chained_loops(&self) -> usize {
        self.loops
    }
}
