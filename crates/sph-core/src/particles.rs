//! The particle state, stored as one array per field.
//!
//! Particles `0..active` evolve; the rest are boundary particles, held at their initial state
//! (they move only with their initial velocity). Boundary particles take part in every pair sum
//! of the active particles near them, which is how a tube end or a wall is modelled.

use crate::boundary::{Mirrors, Periodic};
use crate::types::{Real, Vector};

/// The thermodynamic state of one particle, stored together because the pair loops read a
/// neighbour's density, pressure and sound speed at once.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Thermo {
    /// Density.
    pub density: Real,
    /// Specific internal energy.
    pub internal_energy: Real,
    /// Thermodynamic pressure from the equation of state.
    pub pressure: Real,
    /// Sound speed from the equation of state.
    pub sound_speed: Real,
    /// Artificial viscous pressure `q` (von Neumann-Richtmyer), zero without it.
    pub viscous_pressure: Real,
}

impl Thermo {
    /// The pressure that acts in the momentum equation: thermodynamic plus viscous.
    #[inline(always)]
    pub fn total_pressure(&self) -> Real {
        self.pressure + self.viscous_pressure
    }
}

/// The state of every particle.
#[derive(Clone, Debug, Default)]
pub struct Particles<const D: usize> {
    /// Position `x` at the current time.
    pub position: Vec<Vector<D>>,
    /// Velocity at the last half step (`v^{n-1/2}` between steps: the integrator is a leapfrog).
    pub velocity: Vec<Vector<D>>,
    /// Acceleration at the current time (`a^n`).
    pub acceleration: Vec<Vector<D>>,
    /// Mass.
    pub mass: Vec<Real>,
    /// Density, energy, pressure: the fields a particle's neighbours read together.
    pub thermo: Vec<Thermo>,
    /// Smoothing length `h`.
    pub smoothing_length: Vec<Real>,
    /// Body id.
    pub body: Vec<i32>,
    /// Index into the scene's materials.
    pub material: Vec<u16>,
    /// Each particle's Monaghan `alpha` under the viscosity switch
    /// ([`crate::viscosity::MorrisMonaghan`]); empty where the switch is off.
    pub viscosity_alpha: Vec<Real>,
    /// Number of evolving particles; they come first.
    pub active: usize,
    /// The axes along which the space is periodic ([`crate::boundary::periodic`]), if any: the
    /// pair loops then see each neighbour's nearest image. It belongs to the positions, which is
    /// why it is here: every pair loop reads them through these particles.
    pub periodic: Option<Periodic<D>>,
    /// The symmetry planes ([`crate::boundary::symmetry`]), if any: the pair loops then see the
    /// mirror images of the neighbours near them.
    pub symmetry: Option<Mirrors<D>>,
}

impl<const D: usize> Particles<D> {
    /// Number of particles, boundary particles included.
    pub fn len(&self) -> usize {
        self.position.len()
    }

    /// Whether there are no particles.
    pub fn is_empty(&self) -> bool {
        self.position.is_empty()
    }

    /// Appends one particle with zero acceleration; its pressure and sound speed are set when the
    /// simulation starts.
    #[allow(clippy::too_many_arguments)]
    pub fn push(
        &mut self,
        position: Vector<D>,
        velocity: Vector<D>,
        mass: Real,
        density: Real,
        internal_energy: Real,
        smoothing_length: Real,
        body: i32,
        material: u16,
    ) {
        self.position.push(position);
        self.velocity.push(velocity);
        self.acceleration.push(Vector::<D>::zeros());
        self.mass.push(mass);
        self.thermo.push(Thermo { density, internal_energy, ..Thermo::default() });
        self.smoothing_length.push(smoothing_length);
        self.body.push(body);
        self.material.push(material);
    }

    /// Reorders the particles so that the boundary particles (where `is_boundary` is true) come
    /// last, keeping the relative order of each group, and sets `active`.
    pub fn partition_boundary(&mut self, is_boundary: &[bool]) {
        assert_eq!(is_boundary.len(), self.len());
        let mut order: Vec<usize> = (0..self.len()).filter(|&i| !is_boundary[i]).collect();
        self.active = order.len();
        order.extend((0..self.len()).filter(|&i| is_boundary[i]));
        self.permute(&order);
    }

    /// Reorders the particles so that particle `k` becomes the one that was `order[k]`
    /// (`order` a permutation of `0..len`); `active` is kept, so a permutation must keep the
    /// evolving particles first.
    pub fn permute(&mut self, order: &[usize]) {
        assert_eq!(order.len(), self.len());
        permute(&mut self.position, order);
        permute(&mut self.velocity, order);
        permute(&mut self.acceleration, order);
        permute(&mut self.mass, order);
        permute(&mut self.thermo, order);
        permute(&mut self.smoothing_length, order);
        permute(&mut self.body, order);
        permute(&mut self.material, order);
        permute(&mut self.viscosity_alpha, order);
    }

    /// The particles in `slots` (ascending, so the evolving ones stay first), as a set of their
    /// own.
    pub fn select(&self, slots: &[usize]) -> Self {
        fn pick<T: Clone>(v: &[T], slots: &[usize]) -> Vec<T> {
            if v.is_empty() {
                return Vec::new();
            }
            slots.iter().map(|&s| v[s].clone()).collect()
        }
        Self {
            position: pick(&self.position, slots),
            velocity: pick(&self.velocity, slots),
            acceleration: pick(&self.acceleration, slots),
            mass: pick(&self.mass, slots),
            thermo: pick(&self.thermo, slots),
            smoothing_length: pick(&self.smoothing_length, slots),
            body: pick(&self.body, slots),
            material: pick(&self.material, slots),
            viscosity_alpha: pick(&self.viscosity_alpha, slots),
            active: slots.iter().filter(|&&s| s < self.active).count(),
            periodic: self.periodic,
            symmetry: self.symmetry,
        }
    }

    /// Makes particle `slot` the particle `k` of `from` (every field `from` has).
    pub fn copy_row(&mut self, slot: usize, from: &Self, k: usize) {
        self.position[slot] = from.position[k];
        self.velocity[slot] = from.velocity[k];
        self.acceleration[slot] = from.acceleration[k];
        self.mass[slot] = from.mass[k];
        self.thermo[slot] = from.thermo[k];
        self.smoothing_length[slot] = from.smoothing_length[k];
        self.body[slot] = from.body[k];
        self.material[slot] = from.material[k];
        if !self.viscosity_alpha.is_empty() && !from.viscosity_alpha.is_empty() {
            self.viscosity_alpha[slot] = from.viscosity_alpha[k];
        }
    }
}

/// Reorders `v` so that `v[k]` becomes the value that was `v[order[k]]`, over the first
/// `min(v.len(), order.len())` values: an array of the evolving particles only is permuted by
/// the part of `order` that maps them among themselves. An empty array (a field a scene does not
/// have) stays empty.
pub fn permute<T: Clone>(v: &mut Vec<T>, order: &[usize]) {
    let n = v.len().min(order.len());
    let head: Vec<T> = order[..n].iter().map(|&i| v[i].clone()).collect();
    v.splice(..n, head);
}
