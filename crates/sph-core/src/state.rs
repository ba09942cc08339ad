//! The state a run continues from, as data: the solid state the strength models evolve
//! ([`SolidState`]) and a simulation's [`Checkpoint`] (the particles, the caps and the clock).
//! Below the field table, the schemes and the integrator, which fill and read it.

use crate::particles::{permute, Particles};
use crate::strength::Tensor;
use crate::types::{Real, Vector};
use crate::variables::{Internal, Variable};

/// The state only a solid scene carries: per particle, the 3 x 3 deviatoric stress (plane or
/// uniaxial strain) and the variables its materials' models declare (plastic strain,
/// temperature, damage: [`crate::variables`]).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SolidState {
    /// Deviatoric stress `S` as the strength model evolves it (undamaged; the stress that acts
    /// is [`SolidState::acting_deviatoric`]).
    pub deviatoric: Vec<Tensor>,
    /// The models' per-particle variables.
    pub internal: Internal,
    /// The density in the reference configuration, `rho_0`, of the total-Lagrangian scheme
    /// (empty in the others): `rho = rho_0 / det F`.
    pub reference_density: Vec<Real>,
}

impl SolidState {
    /// Reorders every particle's state as [`Particles::permute`] does.
    pub fn permute(&mut self, order: &[usize]) {
        permute(&mut self.deviatoric, order);
        self.internal.permute(order);
        permute(&mut self.reference_density, order);
    }

    /// The state of the particles in `slots`, as a set of its own.
    pub fn select(&self, slots: &[usize]) -> Self {
        let pick = |v: &[Real]| if v.is_empty() { vec![] } else { slots.iter().map(|&s| v[s]).collect() };
        Self {
            deviatoric: slots.iter().map(|&s| self.deviatoric[s]).collect(),
            internal: self.internal.select(slots),
            reference_density: pick(&self.reference_density),
        }
    }

    /// Makes particle `slot`'s state that of particle `k` of `from`.
    pub fn copy_row(&mut self, slot: usize, from: &Self, k: usize) {
        self.deviatoric[slot] = from.deviatoric[k];
        self.internal.copy_row(slot, &from.internal, k);
        if !self.reference_density.is_empty() && !from.reference_density.is_empty() {
            self.reference_density[slot] = from.reference_density[k];
        }
    }
}

impl SolidState {
    /// The deviatoric stress that acts on particle `i`: `(1 - D) S` with its damage `D` (`S`
    /// in a scene without damage).
    #[inline]
    pub fn acting_deviatoric(&self, i: usize) -> Tensor {
        match self.internal.get(i, Variable::Damage) {
            Some(d) => self.deviatoric[i] * (1.0 - d),
            None => self.deviatoric[i],
        }
    }
}

/// The state a run continues from: the particles (with the leapfrog's half-step velocities and
/// current accelerations), the smoothing-length caps, and the integrator's clock.
#[derive(Clone, Debug)]
pub struct Checkpoint<const D: usize> {
    /// The particles.
    pub particles: Particles<D>,
    /// The largest smoothing length each particle may adapt to (a boundary particle's own h).
    pub smoothing_length_cap: Vec<Real>,
    /// Simulated time.
    pub time: Real,
    /// Steps taken.
    pub steps: u64,
    /// The last step taken.
    pub last_dt: Real,
    /// The stable step for the next step.
    pub next_dt: Real,
    /// The stable step at the start of the run.
    pub initial_dt: Real,
    /// Deviatoric stress and plastic strain (solid scenes).
    pub solid: Option<SolidState>,
    /// The reference (initial) positions of a solid scene (empty otherwise, or where a restart
    /// file has none: the positions at the restart are then the reference).
    pub reference: Vec<Vector<D>>,
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The deviator that acts is `(1 - D) S` where the scene carries damage, `S` where not.
    #[test]
    fn damage_scales_the_acting_deviator() {
        let s = Tensor::from_diagonal(&nalgebra::Vector3::new(2.0, -1.0, -1.0));
        let mut state = SolidState { deviatoric: vec![s; 2], ..Default::default() };
        state.internal = Internal::new(&[], 2, |_, _| 0.0);
        assert_eq!(state.acting_deviatoric(1), s);
        state.internal = Internal::new(&[Variable::Damage], 2, |i, _| [0.25, 1.0][i]);
        assert_eq!(state.acting_deviatoric(0), s * 0.75);
        assert_eq!(state.acting_deviatoric(1), Tensor::zeros());
    }
}
