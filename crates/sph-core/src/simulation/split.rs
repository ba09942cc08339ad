//! A simulation as one process's part of a split run ([`crate::domain`]): the particles it
//! counts, the ids its outputs use, and the rows the processes exchange.

use crate::domain::Domain;
use crate::formulation::Discretisation;
use crate::kernel::Kernel;
use crate::state::Checkpoint;

use super::Simulation;

impl<const D: usize, K: Kernel, F: Discretisation> Simulation<D, K, F> {
    /// Whether the particle in `slot` counts in this process's sums and checks: every particle,
    /// unless the simulation is one process's part of a split run, where only its own do.
    #[inline]
    pub(super) fn counted(&self, slot: usize) -> bool {
        self.domain.as_ref().is_none_or(|d| d.owned[self.order.id(slot)])
    }

    /// The id the run's outputs name the particle in `slot` by: its id, or in a split run its
    /// global id.
    pub(super) fn global_id(&self, slot: usize) -> usize {
        let id = self.order.id(slot);
        self.domain.as_ref().map_or(id, |d| d.global_id[id] as usize)
    }

    /// Makes this simulation one process's part of a split run ([`crate::domain`]): from now on
    /// its stable step and its checks are those of the whole run.
    pub fn join(&mut self, domain: Domain) {
        self.energy_guard = domain.energy_guard;
        self.domain = Some(domain);
    }

    /// The state of the particles of ids `ids` (ascending), as a checkpoint of their own.
    pub fn rows(&self, ids: &[usize]) -> Checkpoint<D> {
        let slots: Vec<usize> = ids.iter().map(|&id| self.order.slot(id)).collect();
        let reference = self.scheme.reference();
        Checkpoint {
            particles: self.particles.select(&slots),
            smoothing_length_cap: slots.iter().map(|&s| self.h_cap[s]).collect(),
            time: self.time,
            steps: self.steps,
            last_dt: self.last_dt,
            next_dt: self.next_dt,
            initial_dt: self.initial_dt,
            solid: self.scheme.solid().map(|s| s.select(&slots)),
            reference: if reference.is_empty() {
                vec![]
            } else {
                slots.iter().map(|&s| reference[s]).collect()
            },
        }
    }

    /// Writes `rows` (as [`Simulation::rows`] gives them) over the particles of ids `ids`, in
    /// place: a process's ghosts refreshed from their owners. The scheme's scratch that depends
    /// on positions only is then recomputed, as at a resumption.
    pub fn overwrite(&mut self, ids: &[usize], rows: &Checkpoint<D>) {
        let mut solid = self.scheme.solid_mut();
        for (k, &id) in ids.iter().enumerate() {
            let slot = self.order.slot(id);
            self.particles.copy_row(slot, &rows.particles, k);
            self.h_cap[slot] = rows.smoothing_length_cap[k];
            if let (Some((state, reference)), Some(from)) = (&mut solid, &rows.solid) {
                state.copy_row(slot, from, k);
                if !reference.is_empty() && !rows.reference.is_empty() {
                    reference[slot] = rows.reference[k];
                }
            }
        }
        if !ids.is_empty() {
            self.scheme.resumed(&self.particles, self.search.list());
        }
    }
}
