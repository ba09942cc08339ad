//! The split run as one [`Solver`]: steps, diagnostics and outputs of the whole run.

use super::{Split, Transport};
use crate::diagnostics::Diagnostics;
use crate::domain::Domain;
use crate::error::Instability;
use crate::fields::{Field, FieldData, State};
use crate::restart::Restart;
use crate::scene::Solver;
use crate::settings::EnergyGuard;
use crate::types::Real;

impl<T: Transport> Solver for Split<T> {
    fn dimension(&self) -> usize {
        self.local.dimension()
    }
    fn formulation(&self) -> &'static str {
        self.local.formulation()
    }
    fn kernel(&self) -> &'static str {
        self.local.kernel()
    }
    fn time(&self) -> Real {
        self.local.time()
    }
    fn steps(&self) -> u64 {
        self.local.steps()
    }
    fn next_dt(&self) -> Real {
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
    fn step_towards(&mut self, t_end: Real) -> Result<bool, Instability> {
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
    fn closest_pair(&self) -> Option<crate::pairing::ClosestPair> {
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
    fn set_velocity(&mut self, _velocity: &[Real]) -> Result<(), String> {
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
    fn largest_support(&self) -> Real {
        self.support
    }
    fn chained_loops(&self) -> usize {
        self.loops
    }
}
