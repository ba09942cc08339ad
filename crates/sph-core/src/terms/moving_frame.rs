//! The extra momentum term of the moving-referential-frame formulations (Vignjevic et al. 2009,
//! eq. 4.32): `-sum_j (m_j / rho_j) v_ij (v_ij . gW)`. It comes from the convective part of the
//! material derivative in the moving frame; it is quadratic in `v_ij`, and its pair sum
//! `m_i m_j v_ij (v_ij . gW) (1/rho_i - 1/rho_j)` does not vanish where the densities differ, so
//! it does not conserve momentum exactly (docs/theory.md, section 2.2). Present only in the
//! formulations that have it ([`Discretisation::MOVING_FRAME_TERM`]).

use std::marker::PhantomData;

use crate::formulation::Discretisation;
use crate::kernel::Kernel;
use crate::pair::{Input, Own, Pair, PairTerm};
use crate::types::Vector;

/// The moving-frame term, over the pairs coupled as one continuum.
#[derive(Clone, Copy, Debug, Default)]
pub struct MovingFrame<F>(PhantomData<F>);

impl<const D: usize, F: Discretisation> PairTerm<D> for MovingFrame<F> {
    #[inline(always)]
    fn force<K: Kernel>(&self, input: &Input<'_, D>, _own: &Own<D>, pair: &Pair<D>, sum: &mut Vector<D>) {
        if F::MOVING_FRAME_TERM && pair.coupled {
            let j = pair.j;
            *sum -= pair.v_ij * (input.m[j] / input.thermo[j].density * pair.v_ij.dot(&pair.g));
        }
    }
}
