//! The stress part of the momentum equation, with each formulation's stress weights `(a_ij,
//! b_ij)` ([`Discretisation::stress_weights`]): `dv_i/dt = sum_j m_j (a_ij sigma_i + b_ij
//! sigma_j) . gW`. For a fluid `sigma = -(p + q) I`; for a solid the scheme hands the loop `T_i =
//! sigma_i C_i`, the stress times the kernel-gradient correction (the identity without it).

use std::marker::PhantomData;

use crate::formulation::Discretisation;
use crate::kernel::Kernel;
use crate::pair::{Input, Own, Pair, PairTerm};
use crate::types::Vector;

/// The pressure force of a fluid, `-sum_j m_j (a_ij P_i + b_ij P_j) gW` with `P = p + q`.
#[derive(Clone, Copy, Debug, Default)]
pub struct PressureForce<F>(PhantomData<F>);

impl<const D: usize, F: Discretisation> PairTerm<D> for PressureForce<F> {
    #[inline(always)]
    fn force<K: Kernel>(&self, input: &Input<'_, D>, own: &Own<D>, pair: &Pair<D>, sum: &mut Vector<D>) {
        let tj = input.thermo[pair.j];
        let (wa, wb) = F::stress_weights(own.thermo.density, tj.density);
        let coefficient = -input.m[pair.j] * (wa * own.thermo.total_pressure() + wb * tj.total_pressure());
        *sum += pair.g * coefficient;
    }
}

/// The stress force of a solid over the pairs coupled as one continuum, from the scheme's
/// `T_i = sigma_i C_i` ([`Input::stress`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct StressForce<F>(PhantomData<F>);

impl<const D: usize, F: Discretisation> PairTerm<D> for StressForce<F> {
    #[inline(always)]
    fn force<K: Kernel>(&self, input: &Input<'_, D>, own: &Own<D>, pair: &Pair<D>, sum: &mut Vector<D>) {
        if pair.coupled {
            let (wa, wb) = F::stress_weights(own.thermo.density, input.thermo[pair.j].density);
            *sum += (own.stress * wa + pair.mirrored(input.stress[pair.j]) * wb) * pair.g * input.m[pair.j];
        }
    }
}
