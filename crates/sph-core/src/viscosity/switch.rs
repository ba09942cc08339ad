//! The viscosity switch of Morris and Monaghan (1997, J. Comput. Phys. 136), with the source
//! limited as Rosswog et al. (2000, Mon. Not. R. Astron. Soc. 311) do: each particle carries its
//! own Monaghan coefficient `alpha_i`, which rises where the flow is compressed and decays
//! elsewhere,
//!
//! `d alpha_i / dt = -(alpha_i - alpha_min) / tau_i + max(-div v_i, 0) (alpha_max - alpha_i)`,
//! `tau_i = h_i / (l c_i)`,
//!
//! so the viscosity is on at shocks and falls to `alpha_min` within a few `h / c` of smooth flow.
//! The pair viscosity uses `alpha_ij = (alpha_i + alpha_j) / 2` and `beta_ij = (beta / alpha_max)
//! alpha_ij` (Monaghan's `beta = 2 alpha` when the case keeps his ratio). The equation is linear
//! in `alpha`, `d alpha / dt = A - B alpha`, and is stepped implicitly, `alpha^{n+1} = (alpha^n +
//! dt A) / (1 + dt B)`, which keeps `alpha` between `alpha_min` and `alpha_max` at any step.

use super::Monaghan;
use crate::kernel::Kernel;
use crate::pair::{Input, Own, Pair, PairTerm, Rates};
use crate::types::{Real, Vector};

/// The switch's parameters.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MorrisMonaghan {
    /// The floor `alpha_min` (Morris and Monaghan use 0.1).
    pub alpha_min: Real,
    /// The ceiling `alpha_max`: the case's Monaghan `alpha`.
    pub alpha_max: Real,
    /// The decay constant `l` of `tau = h / (l c)` (they use 0.2).
    pub decay: Real,
}

impl MorrisMonaghan {
    /// `alpha^{n+1}` from `alpha^n` over `dt`, for a particle with divergence `div_v`, smoothing
    /// length `h` and sound speed `c`.
    #[inline]
    pub fn step(&self, alpha: Real, div_v: Real, h: Real, c: Real, dt: Real) -> Real {
        let inverse_tau = self.decay * c / h;
        let source = (-div_v).max(0.0);
        let a = self.alpha_min * inverse_tau + source * self.alpha_max;
        let b = inverse_tau + source;
        (alpha + dt * a) / (1.0 + dt * b)
    }
}

/// Monaghan's pair viscosity with each pair's coefficients from the particles' switches
/// ([`Input::alpha`]).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SwitchedMonaghan {
    /// The viscosity at `alpha_max` (its `beta / alpha` ratio and `epsilon` are kept).
    pub viscosity: Monaghan,
}

impl SwitchedMonaghan {
    /// Monaghan's viscosity of the pair, with `alpha_ij = (alpha_i + alpha_j) / 2`.
    #[inline(always)]
    fn of_pair<const D: usize>(&self, own: &Own<D>, input: &Input<'_, D>, pair: &Pair<D>) -> Monaghan {
        let m = &self.viscosity;
        let alpha = 0.5 * (input.alpha[own.i] + input.alpha[pair.j]);
        let ratio = if m.alpha > 0.0 { m.beta / m.alpha } else { 0.0 };
        Monaghan { alpha, beta: ratio * alpha, epsilon: m.epsilon }
    }
}

/// The heating and force of [`Monaghan`], with the pair's switched coefficients.
impl<const D: usize> PairTerm<D> for SwitchedMonaghan {
    #[inline(always)]
    fn rates<K: Kernel>(&self, input: &Input<'_, D>, own: &Own<D>, pair: &Pair<D>, sum: &mut Rates<D>) {
        self.of_pair(own, input, pair).rates::<K>(input, own, pair, sum);
    }

    #[inline(always)]
    fn force<K: Kernel>(&self, input: &Input<'_, D>, own: &Own<D>, pair: &Pair<D>, sum: &mut Vector<D>) {
        self.of_pair(own, input, pair).force::<K>(input, own, pair, sum);
    }
}
