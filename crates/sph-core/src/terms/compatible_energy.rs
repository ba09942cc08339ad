//! The energy equation dual to a formulation's momentum equation (`simulation.energy =
//! "compatible"`, fluids). A momentum equation `dv_i/dt = -sum_j m_j (a_ij P_i + b_ij P_j) gW`
//! whose weights swap with the pair (`a_ji = b_ij`, as every formulation's do) takes from the
//! kinetic energy, pair by pair, exactly
//!
//! `de_i/dt = P_i sum_j m_j a_ij v_ij . gW`
//!
//! (for the conventional formulation `P_i / rho_i^2 sum_j m_j v_ij . gW`, Monaghan 1992, eq. 2.23),
//! so the total energy is kept, and each particle is paid the `p dV` of its own pressure. The
//! symmetric form shares each pair's work equally, which takes a cold particle's energy
//! negative beside a hot one (a point blast); the formulation's own `(P_i / rho_i) div v_i`
//! weighs the pair by its continuity equation's weight instead, which for the conventional
//! formulation (`rho_i m_j / rho_j`) differs from `m_j` wherever the density varies, and
//! created 20% of the energy of a 2D blast (docs/validation.md, "Sedov-Taylor").
//!
//! The term sums `s_i = sum_j m_j rho_i^2 a_ij v_ij . gW` (for the conventional formulation
//! `sum_j m_j v_ij . gW`), at the half step; the scheme's closed-form energy update takes
//! `de_i = dt s_i ((p_i^n + q) / (rho_i^n)^2 + (p_i^{n+1} + q) / (rho_i^{n+1})^2) / 2`: the
//! pressure and the own-density factor time-centred together, as the leapfrog's two force
//! evaluations of the step weigh them (with `P / rho^2` at the start of the step only, the energy
//! of the 2D blast drifts at first order in the step, +5% at Courant number 0.6).
//!
//! # References
//! - Monaghan J J, Smoothed particle hydrodynamics, *Annu. Rev. Astron. Astrophys.* 30 (1992)
//!   543-574, section 2.6.
//! - Owen J M, A compatibly differenced total energy conserving form of SPH, *Int. J. Numer.
//!   Meth. Fluids* 75 (2014) 749-774.

use std::marker::PhantomData;

use crate::formulation::Discretisation;
use crate::kernel::Kernel;
use crate::pair::{Input, Own, Pair, PairTerm, Rates};

/// The compatible energy equation's work per unit `P_i / rho_i^2`, `sum_j m_j rho_i^2 a_ij v_ij . gW`.
#[derive(Clone, Copy, Debug, Default)]
pub struct CompatibleWork<F>(PhantomData<F>);

impl<const D: usize, F: Discretisation> PairTerm<D> for CompatibleWork<F> {
    #[inline(always)]
    fn rates<K: Kernel>(&self, input: &Input<'_, D>, own: &Own<D>, pair: &Pair<D>, sum: &mut Rates<D>) {
        let rho_i = own.thermo.density;
        let (a_ij, _) = F::stress_weights(rho_i, input.thermo[pair.j].density);
        sum.pressure_work += input.m[pair.j] * (a_ij * rho_i * rho_i) * pair.v_ij.dot(&pair.g);
    }
}
