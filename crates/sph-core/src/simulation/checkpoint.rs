//! A simulation as data and back: the checkpoint a restart writes and the run resumed from it.

use crate::contact::ContactPairs;
use crate::damage::Failure;
use crate::eos::Eos;
use crate::formulation::Discretisation;
use crate::kernel::Kernel;
use crate::settings::Settings;
use crate::state::Checkpoint;
use crate::strength::Strength;
use crate::wall::Wall;

use super::setup::{build_scheme, Models};
use super::Simulation;

impl<const D: usize, K: Kernel, F: Discretisation> Simulation<D, K, F> {
    /// Everything needed to continue this run bit for bit (see [`Simulation::resume`]).
    /// It is in id order ([`crate::particle_order`]), as the restart folders are.
    pub fn checkpoint(&self) -> Checkpoint<D> {
        let by_id: Vec<usize> = self.order.slots_in_id_order(self.particles.len()).collect();
        let mut particles = self.particles.clone();
        particles.permute(&by_id);
        let mut h_cap = self.h_cap.clone();
        crate::particles::permute(&mut h_cap, &by_id);
        let mut solid = self.scheme.solid().cloned();
        if let Some(s) = &mut solid {
            s.permute(&by_id);
        }
        let mut reference = self.scheme.reference().to_vec();
        crate::particles::permute(&mut reference, &by_id);
        Checkpoint {
            particles,
            smoothing_length_cap: h_cap,
            time: self.time,
            steps: self.steps,
            last_dt: self.last_dt,
            next_dt: self.next_dt,
            initial_dt: self.initial_dt,
            solid,
            reference,
        }
    }

    /// Continues a run from a checkpoint (in id order). The neighbour list is rebuilt; its rows
    /// are in id order whenever built, so the run repeats the uninterrupted one exactly, however
    /// either stores its particles.
    #[allow(clippy::too_many_arguments)]
    pub fn resume(
        checkpoint: Checkpoint<D>,
        materials: Vec<Eos>,
        strength: Vec<Strength>,
        failure: Vec<Failure>,
        contact: ContactPairs,
        walls: Vec<Wall<D>>,
        settings: Settings,
    ) -> Self {
        let particles = checkpoint.particles;
        let n = particles.len();
        let reference = match &checkpoint.solid {
            Some(_) if checkpoint.reference.len() == n => checkpoint.reference,
            Some(_) => particles.position.clone(),
            None => vec![],
        };
        let models = Models { materials, strength, failure, contact };
        let scheme = build_scheme::<D, K, F>(&particles, models, checkpoint.solid, reference, &settings);
        let mut sim = Self::around(particles, scheme, walls, settings, checkpoint.smoothing_length_cap);
        (sim.time, sim.steps) = (checkpoint.time, checkpoint.steps);
        (sim.last_dt, sim.next_dt, sim.initial_dt) =
            (checkpoint.last_dt, checkpoint.next_dt, checkpoint.initial_dt);
        sim.scheme.resumed(&sim.particles, sim.search.list());
        sim.energy_guard = sim.new_energy_guard();
        sim
    }
}
