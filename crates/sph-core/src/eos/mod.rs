//! Equations of state `p(rho, e)`.
//!
//! Every model here is affine in the specific internal energy, `p = A(rho) + B(rho) e`. That is
//! what lets the integrator update energy and pressure together with the time-centred
//! (trapezoidal) work `de = -(p^n + p^{n+1}) / 2 dV` in closed form, as explicit finite element
//! codes do, instead of lagging the pressure by half a step.

use crate::types::Real;

mod ideal_gas;
mod linear;
mod mie_gruneisen;
mod tait;

pub use ideal_gas::IdealGas;
pub use linear::LinearPolynomial;
pub use mie_gruneisen::MieGruneisen;
pub use tait::Tait;

/// An equation of state affine in the specific internal energy.
pub trait EquationOfState {
    /// The coefficients `(A, B)` of `p = A + B e` at density `rho`.
    fn affine(&self, rho: Real) -> (Real, Real);
    /// The sound speed at density `rho`, specific energy `e` and pressure `p`.
    fn sound_speed(&self, rho: Real, e: Real, p: Real) -> Real;

    /// The pressure at `(rho, e)`.
    #[inline]
    fn pressure(&self, rho: Real, e: Real) -> Real {
        let (a, b) = self.affine(rho);
        a + b * e
    }
}

/// The equations of state a case can choose; dispatched per particle, never per pair.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Eos {
    /// Ideal gas, `p = (gamma - 1) rho e`.
    IdealGas(IdealGas),
    /// Linear (bulk modulus) law, `p = K (rho / rho0 - 1)`.
    Linear(LinearPolynomial),
    /// Tait's law for weakly compressible liquids.
    Tait(Tait),
    /// Mie-Grueneisen (linear `U_s(u_p)` Hugoniot) for metals at impact speeds.
    MieGruneisen(MieGruneisen),
}

impl EquationOfState for Eos {
    #[inline]
    fn affine(&self, rho: Real) -> (Real, Real) {
        match self {
            Eos::IdealGas(m) => m.affine(rho),
            Eos::Linear(m) => m.affine(rho),
            Eos::Tait(m) => m.affine(rho),
            Eos::MieGruneisen(m) => m.affine(rho),
        }
    }

    #[inline]
    fn sound_speed(&self, rho: Real, e: Real, p: Real) -> Real {
        match self {
            Eos::IdealGas(m) => m.sound_speed(rho, e, p),
            Eos::Linear(m) => m.sound_speed(rho, e, p),
            Eos::Tait(m) => m.sound_speed(rho, e, p),
            Eos::MieGruneisen(m) => m.sound_speed(rho, e, p),
        }
    }
}
