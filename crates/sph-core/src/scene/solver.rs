//! [`Solver`]: a running simulation behind a trait object, whatever its dimension, kernel and
//! formulation, and its one implementation, by [`Simulation`].

use crate::diagnostics::Diagnostics;
use crate::error::Instability;
use crate::fields::{Field, FieldData, State};
use crate::formulation::Discretisation;
use crate::kernel::Kernel;
use crate::restart::Restart;
use crate::simulation::Simulation;
use crate::types::{Real, Vector};

/// A running simulation behind a trait object, whatever its dimension, kernel and formulation.
pub trait Solver: Send {
    /// Spatial dimension.
    fn dimension(&self) -> usize;
    /// Formulation name.
    fn formulation(&self) -> &'static str;
    /// Kernel name.
    fn kernel(&self) -> &'static str;
    /// Simulated time.
    fn time(&self) -> Real;
    /// Steps taken.
    fn steps(&self) -> u64;
    /// The stable step of the next step.
    fn next_dt(&self) -> Real;
    /// Number of particles, boundary particles included.
    fn len(&self) -> usize;
    /// Whether there are no particles.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Number of evolving particles.
    fn active(&self) -> usize;
    /// Directed neighbour pairs in the current list.
    fn pairs(&self) -> usize;
    /// How many times the neighbour list has been built since the solver was made (the first
    /// build included): the skin's trade of rebuilds against listed pairs, as a run sees it.
    fn list_builds(&self) -> u64;
    /// How many times the particles were re-sorted by cell since the solver was made (the sort
    /// at its start included; [`crate::particle_order`]).
    fn particle_sorts(&self) -> u64;
    /// One step of the stable size.
    fn step(&mut self) -> Result<(), Instability>;
    /// One step towards `t_end`, landing on it exactly; whether `t_end` is still ahead.
    fn step_towards(&mut self, t_end: Real) -> Result<bool, Instability>;
    /// Advances to exactly `t_end`.
    fn advance_to(&mut self, t_end: Real) -> Result<(), Instability> {
        while self.step_towards(t_end)? {}
        Ok(())
    }
    /// Conserved quantities of the evolving particles.
    fn diagnostics(&self) -> Diagnostics;
    /// The closest pair of particles over their local spacing ([`crate::pairing`]).
    fn closest_pair(&self) -> Option<crate::pairing::ClosestPair>;
    /// A copy of the state: every snapshot field the scene has.
    fn state(&self) -> State;
    /// A copy of one field; `None` where the scene has no such field.
    fn field(&self, field: Field) -> Option<FieldData>;
    /// Sets the velocities at the current time from a flat `N x D` array.
    fn set_velocity(&mut self, velocity: &[Real]) -> Result<(), String>;
    /// Everything needed to continue this run exactly (see [`super::resume`]).
    fn restart(&self) -> Restart;

    /// The restart state of the particles of ids `ids` (ascending) only: the rows the
    /// processes of a split run exchange ([`crate::domain`]).
    fn rows(&self, ids: &[usize]) -> Restart;
    /// Writes `rows` (from [`Solver::rows`] of another process) over the particles of ids `ids`.
    fn overwrite(&mut self, ids: &[usize], rows: &Restart) -> Result<(), String>;
    /// Makes this solver one process's part of a split run ([`crate::domain::Domain`]).
    fn join(&mut self, domain: crate::domain::Domain);
    /// Each particle's neighbour count (its row in the list), in id order: its cost in a step.
    fn row_lengths(&self) -> Vec<u32>;
    /// The energy guard in force, if any.
    fn energy_guard(&self) -> Option<crate::settings::EnergyGuard>;
    /// Whether nothing outside the evolving particles does work on them (every boundary
    /// particle at rest; rigid walls are conservative), so that the total energy should be kept.
    /// By default: where the energy guard is in force (a split run's).
    fn closed(&self) -> bool {
        self.energy_guard().is_some()
    }
    /// The largest kernel support `K h` of the particles.
    fn largest_support(&self) -> Real;
    /// How many pair loops a step chains ([`crate::scheme::Scheme::chained_loops`]): a particle's
    /// step depends on the particles within this many supports (the MPI halo's width,
    /// [`crate::domain::halo_width`]).
    fn chained_loops(&self) -> usize;
}

/// The restart state of `view`'s particles (in its order) at the clock of `sim`.
fn restart_of<const D: usize, K: Kernel, F: Discretisation>(
    sim: &Simulation<D, K, F>,
    view: &crate::fields::View<'_, D>,
) -> Restart {
    Restart {
        dimension: D,
        particles: view.particles.len(),
        active: view.particles.active,
        time: Simulation::time(sim),
        steps: Simulation::steps(sim),
        step_sizes: [sim.last_dt(), Simulation::next_dt(sim), sim.initial_dt()],
        fields: Field::restart().filter_map(|f| Some((f, f.read(view)?))).collect(),
    }
}

impl<const D: usize, K: Kernel, F: Discretisation> Solver for Simulation<D, K, F> {
    fn dimension(&self) -> usize {
        D
    }
    fn formulation(&self) -> &'static str {
        F::NAME
    }
    fn kernel(&self) -> &'static str {
        K::NAME
    }
    fn time(&self) -> Real {
        Simulation::time(self)
    }
    fn steps(&self) -> u64 {
        Simulation::steps(self)
    }
    fn next_dt(&self) -> Real {
        Simulation::next_dt(self)
    }
    fn len(&self) -> usize {
        self.particles().len()
    }
    fn active(&self) -> usize {
        self.particles().active
    }
    fn pairs(&self) -> usize {
        self.neighbours().list().pairs()
    }
    fn list_builds(&self) -> u64 {
        self.neighbours().builds()
    }
    fn particle_sorts(&self) -> u64 {
        self.order().sorts()
    }
    fn step(&mut self) -> Result<(), Instability> {
        Simulation::step(self)
    }
    fn step_towards(&mut self, t_end: Real) -> Result<bool, Instability> {
        Simulation::step_towards(self, t_end)
    }
    fn closest_pair(&self) -> Option<crate::pairing::ClosestPair> {
        Simulation::closest_pair(self)
    }
    fn diagnostics(&self) -> Diagnostics {
        Simulation::diagnostics(self)
    }
    fn state(&self) -> State {
        State::of(&self.view())
    }
    fn field(&self, field: Field) -> Option<FieldData> {
        field.read(&self.view())
    }
    fn set_velocity(&mut self, velocity: &[Real]) -> Result<(), String> {
        let n = self.particles().len();
        if velocity.len() != n * D {
            return Err(format!("velocity needs {n} x {D} = {} values, got {}", n * D, velocity.len()));
        }
        let v: Vec<Vector<D>> = velocity.chunks_exact(D).map(Vector::<D>::from_column_slice).collect();
        self.set_synchronised_velocity(&v);
        Ok(())
    }
    fn restart(&self) -> Restart {
        restart_of(self, &self.view())
    }
    fn rows(&self, ids: &[usize]) -> Restart {
        let c = Simulation::rows(self, ids);
        let view = crate::fields::View {
            particles: &c.particles,
            last_dt: self.last_dt(),
            solid: c.solid.as_ref(),
            reference: &c.reference,
            smoothing_length_cap: &c.smoothing_length_cap,
            viscosity_switch: self.settings().viscosity_switch.is_some(),
            slots: &[],
        };
        restart_of(self, &view)
    }
    fn overwrite(&mut self, ids: &[usize], rows: &Restart) -> Result<(), String> {
        if rows.particles != ids.len() {
            return Err(format!("{} rows for {} particles", rows.particles, ids.len()));
        }
        let c = rows.checkpoint::<D>(u16::MAX as usize)?;
        Simulation::overwrite(self, ids, &c);
        Ok(())
    }
    fn join(&mut self, domain: crate::domain::Domain) {
        Simulation::join(self, domain)
    }
    fn row_lengths(&self) -> Vec<u32> {
        let list = self.neighbours().list();
        let lengths: Vec<u32> = (0..self.particles().len())
            .map(|slot| if slot < list.rows() { list.of(slot).len() as u32 } else { 0 })
            .collect();
        crate::particle_order::in_id_order(lengths, self.order().slots())
    }
    fn energy_guard(&self) -> Option<crate::settings::EnergyGuard> {
        Simulation::energy_guard(self)
    }
    fn closed(&self) -> bool {
        let p = self.particles();
        p.velocity[p.active..].iter().all(|v| v.norm_squared() == 0.0)
    }
    fn largest_support(&self) -> Real {
        K::SUPPORT * self.particles().smoothing_length.iter().cloned().fold(0.0, Real::max)
    }
    fn chained_loops(&self) -> usize {
        self.scheme().chained_loops()
    }
}
