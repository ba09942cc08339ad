//! Damage and failure: how a material loses its strength. A damage model evolves each
//! particle's damage `D` (0 intact, 1 failed; a declared variable, [`crate::variables`]) from
//! the step's plastic flow and stress; each model is a file of its own, listed once in
//! `damage_models!` below, which makes the [`Damage`] a case names by `type`.
//!
//! What damage does is the same for every model ([`Failure`]): a damaged particle keeps its
//! compressive pressure, its tension and its deviatoric stress act scaled by `1 - D`, so a
//! failed particle carries no tension and no shear. A material may also have a pressure cutoff
//! (its spall strength: the least pressure it carries): a particle whose pressure would fall
//! below it fails at once, as a spall plane opens.
//!
//! # Adding a damage model
//! A file `damage/<name>.rs` with a `Copy` parameter type (serde, `deny_unknown_fields`),
//! `impl DamageModel` (the variables it needs besides `damage`, if any, their initial values,
//! and its update) and `impl Check`, and one line in the list below.
//!
//! Where failed particles meet, the material has cracked: the solid scheme's pair loops treat a
//! pair of failed particles as two bodies in contact ([`crate::crack::Cracks`]), so the pair
//! carries no tension and only the contact force keeps the two from passing through each other.

use serde::{Deserialize, Serialize};

use crate::parameters::{Check, ParameterError};
use crate::strength::{Flow, Point, Tensor};
use crate::types::Real;
use crate::variables::Variable;

/// What a damage model sees of a particle besides its stress and its variables, at the start of
/// the step: its size (the smoothing length, the scale over which a crack grows) and its elastic
/// moduli (the longitudinal wave speed `c_l` with the shear modulus `G` give the bulk modulus
/// `rho c_l^2 - 4 G / 3` and Young's modulus).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Site {
    /// The smoothing length `h`.
    pub smoothing_length: Real,
    /// The longitudinal (elastic) wave speed `c_l`.
    pub wave_speed: Real,
    /// The shear modulus `G`.
    pub shear_modulus: Real,
}

/// What a model's initial values may depend on: the particle's id (its index when the scene was
/// made, the same on any number of threads and ranks) and its volume `m / rho` then.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Origin {
    /// The particle's id.
    pub id: usize,
    /// Its volume at set-up (per unit cross-section in 1D and 2D, in the case's units).
    pub volume: Real,
}

/// A damage model: the variables it needs and the update of the particle's damage after the
/// strength update of a step.
pub trait DamageModel {
    /// The per-particle variables the model reads and updates.
    fn variables(&self) -> &'static [Variable] {
        &[Variable::Damage]
    }
    /// The value a variable starts from at `origin` (zero by default).
    fn initial(&self, _variable: Variable, _origin: &Origin) -> Real {
        0.0
    }
    /// Updates the particle's damage (and any variable of its own) in `point`, given the new
    /// deviatoric stress `s` (undamaged), the step's plastic `flow` and the particle's `site`.
    fn update(&self, s: &Tensor, point: &mut Point<'_>, flow: &Flow, site: &Site, dt: Real);
}

/// Declares the damage models: each line a case's `type` name, a variant of [`Damage`] and
/// the model's module and type (the module is declared here too).
macro_rules! damage_models {
    ($($(#[doc = $doc:literal])+ $name:literal => $variant:ident($module:ident :: $model:ident),)+) => {
        $(mod $module; pub use $module::$model;)+

        /// The damage model of a material (`materials.damage`, by `type`).
        #[derive(Clone, Copy, Debug, Default, PartialEq, Deserialize, Serialize)]
        #[serde(tag = "type")]
        pub enum Damage {
            /// No damage: the material never fails (a material without `damage`).
            #[default]
            #[serde(skip)]
            None,
            $($(#[doc = $doc])+ #[serde(rename = $name)] $variant($model),)+
        }

        impl Damage {
            /// The `type` names a case can give, in the list's order.
            pub const NAMES: &'static [&'static str] = &[$($name),+];

            /// The per-particle variables the model declares (none without damage).
            pub fn variables(&self) -> &'static [Variable] {
                match self {
                    Damage::None => &[],
                    $(Damage::$variant(m) => DamageModel::variables(m),)+
                }
            }

            /// The value the model's variable `v` starts from at `origin`.
            pub fn initial(&self, v: Variable, origin: &Origin) -> Real {
                match self {
                    Damage::None => 0.0,
                    $(Damage::$variant(m) => DamageModel::initial(m, v, origin),)+
                }
            }

            /// Updates the particle's damage in `point` (nothing without damage).
            #[inline]
            pub fn update(&self, s: &Tensor, point: &mut Point<'_>, flow: &Flow, site: &Site, dt: Real) {
                match self {
                    Damage::None => {}
                    $(Damage::$variant(m) => DamageModel::update(m, s, point, flow, site, dt),)+
                }
            }
        }

        impl Check for Damage {
            fn check(&self) -> Result<(), ParameterError> {
                match self {
                    Damage::None => Ok(()),
                    $(Damage::$variant(m) => m.check(),)+
                }
            }
        }
    };
}

damage_models! {
    /// Johnson-Cook's failure strain, from the stress triaxiality, the plastic strain rate and
    /// the temperature; damage accumulates as `dD = d eps_p / eps_f`.
    "johnson-cook" => JohnsonCook(johnson_cook::JohnsonCookDamage),
    /// Tensile fracture after Grady and Kipp and Benz and Asphaug: Weibull flaws activated by
    /// the local tensile strain, cracks growing at a fraction of the wave speed.
    "grady-kipp" => GradyKipp(grady_kipp::GradyKipp),
}

/// How a material fails: its damage model and its pressure cutoff.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Failure {
    /// The damage model.
    pub damage: Damage,
    /// The spall strength as a pressure (negative: tension), if any: the least pressure the
    /// material carries; a particle whose pressure would fall below it fails.
    pub pressure_cutoff: Option<Real>,
}

impl Failure {
    /// The per-particle variables: the damage model's, and the damage where there is a cutoff
    /// (its failures are damage).
    pub fn variables(&self) -> &'static [Variable] {
        match (self.damage, self.pressure_cutoff) {
            (Damage::None, Some(_)) => &[Variable::Damage],
            (damage, _) => damage.variables(),
        }
    }

    /// The pressure that acts at the equation of state's pressure `p` and damage `d`, and the
    /// damage after it: tension scaled by `1 - d` (compression kept); where that tension
    /// passes the cutoff, the particle fails (damage 1) and carries no tension.
    #[inline]
    pub fn acting_pressure(&self, p: Real, d: Real) -> (Real, Real) {
        let p = if p < 0.0 { p * (1.0 - d) } else { p };
        match self.pressure_cutoff {
            Some(floor) if p < floor => (0.0, 1.0),
            _ => (p, d),
        }
    }

    /// Whether this failure changes anything (a damage model or a cutoff).
    pub fn is_on(&self) -> bool {
        self.damage != Damage::None || self.pressure_cutoff.is_some()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Compression passes whatever the damage; tension is scaled by `1 - D` and gone at
    /// failure; past the cutoff the particle fails.
    #[test]
    fn the_acting_pressure() {
        let f = Failure { damage: Damage::None, pressure_cutoff: Some(-1e9) };
        assert_eq!(f.acting_pressure(5e9, 1.0), (5e9, 1.0));
        assert_eq!(f.acting_pressure(-4e9, 0.0), (0.0, 1.0));
        assert_eq!(f.acting_pressure(-0.5e9, 0.0), (-0.5e9, 0.0));
        assert_eq!(f.acting_pressure(-4e9, 1.0), (0.0, 1.0));
        assert_eq!(f.variables(), &[Variable::Damage]);
        let g = Failure::default();
        assert_eq!(g.acting_pressure(-4e9, 0.25), (-3e9, 0.25));
        assert!(!g.is_on() && g.variables().is_empty());
    }
}
