//! The split made (and made again): the partition along the Morton curve, the migration of
//! whole particles to their owners, and each rank's ghosts.

use std::sync::Arc;
use std::time::Instant;

use super::{bounding_box, global_box, Split, Transport, BALANCE_EVERY, IMBALANCE, MAX_SKIN, SPLIT_EVERY};
use crate::case::CaseError;
use crate::domain::{self, Domain};
use crate::fields::{Field, FieldData};
use crate::restart::Restart;
use crate::scene;
use crate::types::Real;

use super::gather::in_id_order;

impl<T: Transport> Split<T> {
    /// Makes the split from the particles this rank owns now (`rows`, their global ids and
    /// weights): every rank calls it together.
    pub(super) fn make(&mut self, rows: Restart, gids: Vec<u64>, weights: Vec<u64>) -> Result<(), CaseError> {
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
        let (glo, mut ghi) = global_box(&self.transport, &lo, &hi);
        // A cube, so that the curve's cells are cubes and its first cuts cross the longest side
        // (a bar cut along its length would make every particle near the cut a ghost).
        let side = (0..dim).map(|d| ghi[d] - glo[d]).fold(0.0, Real::max);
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
        let total = self.transport.sum_each(&hist);
        let owner = domain::split_bins(&total, self.size);
        // Migration: whole rows to their new owners.
        let mut picks: Vec<Vec<usize>> = vec![Vec::new(); self.size];
        for (k, &bin) in keys.iter().enumerate() {
            picks[owner[bin] as usize].push(k);
        }
        let pack = |rows: &Restart, gids: &[u64], weights: &[u64], pick: &[usize]| {
            let part = rows.select(pick);
            let mut buf = Vec::with_capacity(pick.len() * (width + 2) + 2);
            buf.push(pick.len() as Real);
            buf.push(part.active as Real);
            buf.extend(pick.iter().map(|&k| gids[k] as Real));
            buf.extend(pick.iter().map(|&k| weights[k] as Real));
            buf.extend(part.to_flat());
            buf
        };
        let out: Vec<Vec<Real>> = picks.iter().map(|p| pack(&rows, &gids, &weights, p)).collect();
        let unpack = |buf: &[Real]| {
            let (n, active) = (buf[0] as usize, buf[1] as usize);
            let gids: Vec<u64> = buf[2..2 + n].iter().map(|&g| g as u64).collect();
            let weights: Vec<u64> = buf[2 + n..2 + 2 * n].iter().map(|&g| g as u64).collect();
            (gids, weights, Restart::from_flat(&rows, n, active, &buf[2 + 2 * n..]))
        };
        let parts: Vec<_> = self.transport.all_to_all(&out).iter().map(|b| unpack(b)).collect();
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
        let boxes = self.transport.all_gather(&[lo, hi].concat());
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
        let out: Vec<Vec<Real>> =
            ghost_picks.iter().map(|p| pack(&owned_rows, &owned_gids, &no_weights, p)).collect();
        let ghosts: Vec<_> = self.transport.all_to_all(&out).iter().map(|b| unpack(b)).collect();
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
            collective: Arc::new(self.transport.clone()),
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
    pub(super) fn period(&self) -> Vec<Real> {
        let axes = self.case.domain.periodic.axes();
        (0..self.local.dimension()).map(|d| axes[d].map_or(Real::INFINITY, |[lo, hi]| hi - lo)).collect()
    }

    /// After a step: makes the split again where the halo no longer covers what the next step
    /// needs, or the work is out of balance (every rank together).
    pub(super) fn maybe_split(&mut self) -> Result<(), CaseError> {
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
        let displacements: Vec<Real> = moves()
            .flat_map(|(a, b)| {
                let period = &period;
                a.iter().zip(b).enumerate().map(move |(d, (a, b))| match period[d] {
                    l if l.is_finite() => (a - b) - l * ((a - b) / l).round(),
                    _ => a - b,
                })
            })
            .collect();
        let (lo, hi) = bounding_box(displacements.chunks_exact(dim), dim);
        let (glo, ghi) = global_box(&self.transport, &lo, &hi);
        let middle: Vec<Real> = glo.iter().zip(&ghi).map(|(a, b)| 0.5 * (a + b)).collect();
        let farthest = (displacements.chunks_exact(dim))
            .map(|d| (0..dim).map(|k| (d[k] - middle[k]).powi(2)).sum::<Real>())
            .fold(0.0, Real::max)
            .sqrt();
        let moved = self.transport.max(farthest);
        let support = self.transport.max(self.local.largest_support());
        let steps = self.local.steps();
        let moved_out = 2.0 * moved > self.skin;
        if moved_out && steps < self.last_split + SPLIT_EVERY {
            self.skin_factor = (2.0 * self.skin_factor).min(MAX_SKIN);
        }
        let mut due = moved_out || support > 1.1 * self.support;
        if !due && steps >= self.last_balance + BALANCE_EVERY {
            self.last_balance = steps;
            let lengths = self.local.row_lengths();
            let work: Real =
                (lengths.iter().zip(&self.owned)).filter(|(_, &o)| o).map(|(&l, _)| l as Real + 1.0).sum();
            let (most, mean) = (self.transport.max(work), self.transport.sum(work) / self.size as Real);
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
}
