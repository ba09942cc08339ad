//! The continuity equation and the velocity gradient, in each formulation's own discrete form
//! (its pair weight `w_ij`, [`Discretisation::gradient_weight`]): `d rho_i / dt = sum_j w_ij v_ij
//! . gW` for a fluid, `L_i = -(1 / rho_i) sum_j w_ij v_ij (x) gW` for a solid (whose continuity
//! rate is then `-rho_i tr L_i`), so continuity and strain rate share one discrete divergence.

use std::marker::PhantomData;

use crate::formulation::Discretisation;
use crate::kernel::Kernel;
use crate::pair::{Input, Own, Pair, PairTerm, Rates};

/// The continuity rate of a fluid.
#[derive(Clone, Copy, Debug, Default)]
pub struct Divergence<F>(PhantomData<F>);

impl<const D: usize, F: Discretisation> PairTerm<D> for Divergence<F> {
    #[inline(always)]
    fn rates<K: Kernel>(&self, input: &Input<'_, D>, own: &Own<D>, pair: &Pair<D>, sum: &mut Rates<D>) {
        let w = F::gradient_weight(input.m[pair.j], own.thermo.density, input.thermo[pair.j].density);
        sum.density_rate += w * pair.v_ij.dot(&pair.g);
    }
}

/// The velocity gradient of a solid, over the pairs coupled as one continuum (summed as `rho_i
/// L_i`; the scheme divides by `rho_i`).
#[derive(Clone, Copy, Debug, Default)]
pub struct VelocityGradient<F>(PhantomData<F>);

impl<const D: usize, F: Discretisation> PairTerm<D> for VelocityGradient<F> {
    #[inline(always)]
    fn rates<K: Kernel>(&self, input: &Input<'_, D>, own: &Own<D>, pair: &Pair<D>, sum: &mut Rates<D>) {
        if pair.coupled {
            let w = F::gradient_weight(input.m[pair.j], own.thermo.density, input.thermo[pair.j].density);
            sum.gradient -= pair.v_ij * pair.g.transpose() * w;
        }
    }
}
