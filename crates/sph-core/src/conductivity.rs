//! Artificial conductivity for fluids (Price 2008): a diffusion of internal energy between
//! neighbours, the energy equation's counterpart of artificial viscosity. At a contact
//! discontinuity the pressure is continuous but the internal energy jumps; SPH's smooth kernels
//! then give a pressure blip there and, where the jump meets a wall, a hot spot ("wall
//! heating"). The conductivity smooths the jump in `e` over a few smoothing lengths:
//!
//! `de_i/dt += sum_j (m_j / rho_ij) alpha_u v_ij^u (e_i - e_j) (x_ij / r_ij) . gW`,
//!
//! with `rho_ij` the pair's mean density and the signal speed `v_ij^u = sqrt(|p_i - p_j| /
//! rho_ij)`, so that it acts where the pressure jumps (shocks) and vanishes where it is
//! continuous, as across an isolated contact in equilibrium. Since `(x_ij / r_ij) . gW = dW/dr
//! <= 0`, heat flows from the hotter particle to the colder one; the pair's two parts are equal
//! and opposite (`m_i de_i = -m_j de_j`), so the total energy is conserved. Boundary particles
//! hold their state and take no heat: walls are adiabatic.
//!
//! # References
//! - Price D J, Modelling discontinuities and Kelvin-Helmholtz instabilities in SPH, *J. Comput.
//!   Phys.* 227 (2008) 10040-10057, section 4 (the conductivity term and its signal speed).

use crate::kernel::Kernel;
use crate::pair::{Input, Own, Pair, PairTerm, Rates};
use crate::types::Real;

/// Price's artificial conductivity with coefficient `alpha_u` (`simulation.conductivity`).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Conductivity {
    /// The coefficient `alpha_u` (dimensionless; Price uses 1).
    pub alpha: Real,
}

impl<const D: usize> PairTerm<D> for Conductivity {
    #[inline(always)]
    fn rates<K: Kernel>(&self, input: &Input<'_, D>, own: &Own<D>, pair: &Pair<D>, sum: &mut Rates<D>) {
        let j = pair.j;
        if j >= input.active || pair.r == 0.0 {
            return;
        }
        let (ti, tj) = (own.thermo, input.thermo[j]);
        let rho = 0.5 * (ti.density + tj.density);
        let signal = ((ti.pressure - tj.pressure).abs() / rho).sqrt();
        let dw_dr = pair.g.dot(&pair.x_ij) / pair.r;
        sum.energy +=
            input.m[j] / rho * self.alpha * signal * (ti.internal_energy - tj.internal_energy) * dw_dr;
    }
}
