//! Conserved quantities of the active (moving) particles; boundary particles are held and their
//! constant mass is left out. (In a solid scene the boundary particles' stress evolves, and
//! `Simulation::diagnostics` adds their internal energy.)

use crate::particles::Particles;
use crate::types::{Real, Vector};

/// Totals over the active particles at one time.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Diagnostics {
    /// Total mass.
    pub mass: Real,
    /// Linear momentum, padded with zeros beyond the dimension.
    pub momentum: [Real; 3],
    /// Kinetic energy `sum m v^2 / 2`.
    pub kinetic_energy: Real,
    /// Internal energy `sum m e`.
    pub internal_energy: Real,
    /// The closest pair's distance over its local spacing ([`crate::pairing`]; infinite where
    /// no pair was measured).
    pub closest_pair: Real,
}

impl Diagnostics {
    /// The totals over the particles at `slots` of `particles`, with velocities `velocity`
    /// (synchronised to the current time). Summed serially in the order of `slots` (the
    /// simulation passes the evolving particles in id order), so the figures depend neither on
    /// the thread count nor on how the particles are stored.
    pub fn of<const D: usize>(
        particles: &Particles<D>,
        velocity: &[Vector<D>],
        slots: impl Iterator<Item = usize>,
    ) -> Self {
        let mut d = Self { closest_pair: Real::INFINITY, ..Self::default() };
        for i in slots {
            let (m, v, th) = (particles.mass[i], &velocity[i], &particles.thermo[i]);
            d.mass += m;
            for (total, component) in d.momentum.iter_mut().zip(v.iter()) {
                *total += m * component;
            }
            d.kinetic_energy += 0.5 * m * v.norm_squared();
            d.internal_energy += m * th.internal_energy;
        }
        d
    }

    /// Kinetic plus internal energy.
    pub fn total_energy(&self) -> Real {
        self.kinetic_energy + self.internal_energy
    }
}
