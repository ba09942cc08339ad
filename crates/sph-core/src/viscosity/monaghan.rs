//! Monaghan's pairwise artificial viscosity,
//! `Pi_ij = (-alpha c_ij mu_ij + beta mu_ij^2) / rho_ij` for approaching pairs
//! (`v_ij . x_ij < 0`), with `mu_ij = h_ij v_ij . x_ij / (r_ij^2 + eps h_ij^2)` and bars for pair
//! means. It adds `-sum_j m_j Pi_ij gW` to the acceleration and
//! `1/2 sum_j m_j Pi_ij v_ij . gW` to the energy rate, so it conserves momentum and energy.
//!
//! # References
//! - Monaghan J J, Smoothed particle hydrodynamics, *Annu. Rev. Astron. Astrophys.* 30 (1992)
//!   543-574.

use crate::kernel::Kernel;
use crate::pair::{Input, Own, Pair, PairTerm, Rates};
use crate::types::{Real, Vector};

/// Monaghan (1992) viscosity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Monaghan {
    /// Linear (bulk) coefficient `alpha`.
    pub alpha: Real,
    /// Quadratic (von Neumann-Richtmyer-like) coefficient `beta`.
    pub beta: Real,
    /// Regularisation `eps` of `mu_ij` at small separations.
    pub epsilon: Real,
}

impl Default for Monaghan {
    fn default() -> Self {
        Self { alpha: 1.0, beta: 2.0, epsilon: 0.01 }
    }
}

impl Monaghan {
    /// `Pi_ij` for a pair with `v_ij . x_ij = vx`, `r^2 = r2`, mean smoothing length `h`, mean
    /// sound speed `c` and mean density `rho`.
    #[inline(always)]
    pub fn pi(&self, vx: Real, r2: Real, h: Real, c: Real, rho: Real) -> Real {
        if vx < 0.0 {
            let mu = h * vx / (r2 + self.epsilon * h * h);
            (-self.alpha * c * mu + self.beta * mu * mu) / rho
        } else {
            0.0
        }
    }
}

impl Monaghan {
    /// `Pi_ij` of a pair from the two particles' states (mean sound speed and density) and the
    /// relative velocity `v_ij`.
    #[inline(always)]
    fn pair_pi<const D: usize>(
        &self,
        own: &Own<D>,
        input: &Input<'_, D>,
        pair: &Pair<D>,
        v_ij: &Vector<D>,
    ) -> Real {
        let (ti, tj) = (own.thermo, input.thermo[pair.j]);
        let c = 0.5 * (ti.sound_speed + tj.sound_speed);
        self.pi(v_ij.dot(&pair.x_ij), pair.r2, pair.h_ij, c, 0.5 * (ti.density + tj.density))
    }
}

/// The viscous heating `1/2 sum_j m_j Pi_ij v_ij . gW` (at the half step) and the viscous force
/// `-sum_j m_j Pi_ij gW`, over the pairs coupled as one continuum. The force's `Pi_ij` is taken
/// at the force's time, with the predicted velocities of [`Input::predicted`] where the scheme
/// gives them: the kinetic energy a step loses is then the mean of the `Pi_ij` at its two ends,
/// to second order the half step's `Pi_ij` that heats. With the half-step velocities in the
/// force instead (one half step late), the 2D Sedov blast lost energy at first order in the
/// step (docs/validation.md, "Sedov-Taylor").
impl<const D: usize> PairTerm<D> for Monaghan {
    #[inline(always)]
    fn rates<K: Kernel>(&self, input: &Input<'_, D>, own: &Own<D>, pair: &Pair<D>, sum: &mut Rates<D>) {
        if pair.coupled {
            let pi = self.pair_pi(own, input, pair, &pair.v_ij);
            sum.energy += 0.5 * input.m[pair.j] * pi * pair.v_ij.dot(&pair.g);
        }
    }

    #[inline(always)]
    fn force<K: Kernel>(&self, input: &Input<'_, D>, own: &Own<D>, pair: &Pair<D>, sum: &mut Vector<D>) {
        if pair.coupled {
            let p = input.predicted;
            // A mirror image's predicted velocity is its particle's, reflected.
            let v_ij = match (p.is_empty(), pair.mirror) {
                (true, _) => pair.v_ij,
                (false, 0) => p[own.i] - p[pair.j],
                (false, m) => p[own.i] - crate::boundary::symmetry::reflect_vector(m, p[pair.j]),
            };
            *sum -= pair.g * (input.m[pair.j] * self.pair_pi(own, input, pair, &v_ij));
        }
    }
}
