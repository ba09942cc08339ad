//! The XSPH velocity correction (Monaghan 1989, J. Comput. Phys. 82, eq. 2.6; Monaghan 1992,
//! Annu. Rev. Astron. Astrophys. 30, section 4): particles drift with a velocity smoothed over
//! their neighbours,
//!
//! `dx_i/dt = v_i + eps sum_j (m_j / rho_ij) (v_j - v_i) W_ij`,  `rho_ij = (rho_i + rho_j) / 2`,
//!
//! while the momentum equation and the kinetic energy keep `v_i`. It keeps neighbouring particles
//! from streaming through each other and orders the particle motion in a flow with little
//! viscosity. The weight `m_i m_j / rho_ij` is symmetric in `i` and `j`, so `sum_i m_i (dx_i/dt -
//! v_i) = 0`: the mass-weighted drift moves the centre of mass with the total momentum. A uniform
//! velocity field is left exactly as it is, so the correction is Galilean invariant.
//!
//! The correction is taken in the drift of each step, at `x^n` with the kicked velocities
//! `v^{n+1/2}`, so nothing of it is carried from step to step (and restarts hold nothing new).

use crate::kernel::Kernel;
use crate::pair::{Input, Own, Pair, PairTerm};
use crate::types::{Real, Vector};

/// The XSPH correction with the coefficient `eps` (Monaghan uses 0.5; 0 is off).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Xsph {
    /// The coefficient `eps`.
    pub epsilon: Real,
}

impl<const D: usize> PairTerm<D> for Xsph {
    const KERNEL_VALUE: bool = true;

    #[inline(always)]
    fn drift<K: Kernel>(&self, input: &Input<'_, D>, own: &Own<D>, pair: &Pair<D>, sum: &mut Vector<D>) {
        if pair.coupled {
            let rho_ij = 0.5 * (own.thermo.density + input.thermo[pair.j].density);
            *sum -= pair.v_ij * (self.epsilon * input.m[pair.j] / rho_ij * pair.w);
        }
    }
}
