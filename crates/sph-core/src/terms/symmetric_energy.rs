//! The symmetric energy equation of conventional SPH for fluids,
//! `de_i/dt = 1/2 sum_j m_j (P_i / rho_i^2 + P_j / rho_j^2) v_ij . gW` with `P = p + q`, the
//! alternative to the formulation's own `(1 / rho_i) (sigma_i - q_i I) : D_i` (`simulation.energy
//! = "symmetric"`). Its pair sum is antisymmetric with the conventional momentum equation, so
//! the pair's work is exactly accounted.

use crate::kernel::Kernel;
use crate::pair::{Input, Own, Pair, PairTerm, Rates};

/// The symmetric energy equation's pair sum.
#[derive(Clone, Copy, Debug, Default)]
pub struct SymmetricEnergy;

impl<const D: usize> PairTerm<D> for SymmetricEnergy {
    #[inline(always)]
    fn rates<K: Kernel>(&self, input: &Input<'_, D>, own: &Own<D>, pair: &Pair<D>, sum: &mut Rates<D>) {
        let (ti, tj) = (own.thermo, input.thermo[pair.j]);
        let pi_over_rho2 = ti.total_pressure() / (ti.density * ti.density);
        let pj_over_rho2 = tj.total_pressure() / (tj.density * tj.density);
        sum.energy += 0.5 * input.m[pair.j] * (pi_over_rho2 + pj_over_rho2) * pair.v_ij.dot(&pair.g);
    }
}
