//! Equations of state `p(rho, e)`, each a model in a file of its own, listed once in
//! `equations_of_state!` below: the list makes the [`Eos`] a case names by `type`, its
//! dispatch and its checks.
//!
//! The integrator updates energy and pressure together with the time-centred (trapezoidal) work
//! `de = -(p^n + p^{n+1}) / 2 dV`, implicit in `p^{n+1}`. It solves that on the tangent
//! `p = A + B e` of the model at the particle's density ([`solve_energy`]): for the models affine
//! in `e` (ideal gas, linear, Tait, Mie-Grüneisen) the tangent is the model, and one solve is
//! exact, as explicit finite element codes do it; for the others (Tillotson) it is Newton's
//! method on `e`, a few iterations to round-off.
//!
//! # Adding an equation of state
//! A file `eos/<name>.rs` with a `Copy` parameter type (serde, `deny_unknown_fields`, defaults
//! written there), `impl EquationOfState` and `impl Check`, and one line in the list below. The
//! case schema, `--set`, the docs test of docs/cases.md and Python reach it through [`Eos`].

use serde::{Deserialize, Serialize};

use crate::parameters::{Check, ParameterError};
use crate::types::Real;

pub mod hugoniot;

/// An equation of state: the pressure, its tangent in `e`, and the sound speed.
pub trait EquationOfState {
    /// The pressure at density `rho` and specific internal energy `e` (by default from the
    /// tangent, which is the model where it is affine in `e`).
    #[inline]
    fn pressure(&self, rho: Real, e: Real) -> Real {
        let (a, b) = self.tangent(rho, e);
        a + b * e
    }
    /// The coefficients `(A, B)` of the tangent `p ~ A + B e` at `(rho, e)`, `B = dp/de` at
    /// constant `rho`. For models affine in `e` they do not depend on `e`.
    fn tangent(&self, rho: Real, e: Real) -> (Real, Real);
    /// Whether `p` is affine in `e` (the energy update is then exact in one solve; otherwise it
    /// iterates on the tangent).
    fn is_affine(&self) -> bool {
        true
    }
    /// The sound speed at `(rho, e)` and pressure `p = pressure(rho, e)`.
    fn sound_speed(&self, rho: Real, e: Real, p: Real) -> Real;
}

/// The most Newton iterations of [`solve_energy`] and [`energy_for_pressure`] for a model not
/// affine in `e`; they converge quadratically, in 3 to 5 from the previous step's energy.
pub const MAX_ENERGY_ITERATIONS: usize = 20;

/// Solves an energy update that is affine in the new pressure, `e = update(A, B)` with
/// `p(rho, e) = A + B e`, starting from the tangent at `e_start` (the step's old energy): once for
/// a model affine in `e`, Newton's iterations to a relative change of 1e-14 otherwise.
#[inline]
pub fn solve_energy<E: EquationOfState + ?Sized>(
    eos: &E,
    rho: Real,
    e_start: Real,
    update: impl Fn(Real, Real) -> Real,
) -> Real {
    let (a, b) = eos.tangent(rho, e_start);
    let mut e = update(a, b);
    if eos.is_affine() {
        return e;
    }
    for _ in 0..MAX_ENERGY_ITERATIONS {
        let (a, b) = eos.tangent(rho, e);
        let next = update(a, b);
        let converged = (next - e).abs() <= 1e-14 * next.abs().max(e.abs());
        e = next;
        if converged || !e.is_finite() {
            break;
        }
    }
    e
}

/// The specific internal energy with pressure `p` at density `rho`, from the tangent at `e = 0`
/// (Newton's iterations where the model is not affine in `e`); `None` where the pressure does
/// not depend on the energy (`B = 0`).
pub fn energy_for_pressure<E: EquationOfState + ?Sized>(eos: &E, rho: Real, p: Real) -> Option<Real> {
    if eos.tangent(rho, 0.0).1 == 0.0 {
        return None;
    }
    Some(solve_energy(eos, rho, 0.0, |a, b| (p - a) / b))
}

/// Declares the equations of state: each line a case's `type` name, a variant of [`Eos`] and
/// the model's module and type (the module is declared here too).
macro_rules! equations_of_state {
    ($($(#[doc = $doc:literal])+ $name:literal => $variant:ident($module:ident :: $model:ident),)+) => {
        $(mod $module; pub use $module::$model;)+

        /// The equations of state a case can choose (`materials.eos`, by `type`); dispatched per
        /// particle, never per pair.
        #[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
        #[serde(tag = "type")]
        pub enum Eos {
            $($(#[doc = $doc])+ #[serde(rename = $name)] $variant($model),)+
        }

        impl Eos {
            /// The `type` names a case can give, in the list's order.
            pub const NAMES: &'static [&'static str] = &[$($name),+];

            /// The model's `type` name.
            pub fn name(&self) -> &'static str {
                match self { $(Eos::$variant(_) => $name,)+ }
            }
        }

        impl EquationOfState for Eos {
            #[inline]
            fn pressure(&self, rho: Real, e: Real) -> Real {
                match self { $(Eos::$variant(m) => m.pressure(rho, e),)+ }
            }
            #[inline]
            fn tangent(&self, rho: Real, e: Real) -> (Real, Real) {
                match self { $(Eos::$variant(m) => m.tangent(rho, e),)+ }
            }
            #[inline]
            fn is_affine(&self) -> bool {
                match self { $(Eos::$variant(m) => m.is_affine(),)+ }
            }
            #[inline]
            fn sound_speed(&self, rho: Real, e: Real, p: Real) -> Real {
                match self { $(Eos::$variant(m) => m.sound_speed(rho, e, p),)+ }
            }
        }

        impl Check for Eos {
            fn check(&self) -> Result<(), ParameterError> {
                match self { $(Eos::$variant(m) => m.check(),)+ }
            }
        }
    };
}

equations_of_state! {
    /// Ideal gas, `p = (gamma - 1) rho e`.
    "ideal-gas" => IdealGas(ideal_gas::IdealGas),
    /// Linear (bulk modulus) law, `p = K (rho / rho0 - 1)`.
    "linear" => Linear(linear::LinearPolynomial),
    /// Tait's law for weakly compressible liquids.
    "tait" => Tait(tait::Tait),
    /// Mie-Grüneisen (linear `U_s(u_p)` Hugoniot) for metals at impact speeds.
    "mie-gruneisen" => MieGruneisen(mie_gruneisen::MieGruneisen),
    /// Tillotson (1962) for rock and metals from impacts to vaporisation.
    "tillotson" => Tillotson(tillotson::Tillotson),
    /// Stiffened gas, `p = (gamma - 1) rho e - gamma p_inf`, for liquids and shocked solids.
    "stiffened-gas" => StiffenedGas(stiffened_gas::StiffenedGas),
}
