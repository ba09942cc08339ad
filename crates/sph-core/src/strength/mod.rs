//! Material strength: the deviatoric stress `S` of a solid, updated from the velocity gradient
//! `L` of the particle's own formulation. Materials know nothing about neighbours: they map
//! `(S, L, dt)` and the particle's own variables (plastic strain, temperature: whatever the
//! model declares in `variables()`, [`crate::variables`]) to the new `S` and variables. Each
//! model is a file of its own, listed once in `strength_models!` below, which makes the
//! [`Strength`] a case names by `type`.
//!
//! A scheme that tracks the deformation gradient `F` instead of `L` (a total-Lagrangian one)
//! reaches the same models through [`Strength::update_from_deformation`], which takes the
//! velocity gradient of the step from `F`, and turns the Cauchy stress into the first
//! Piola-Kirchhoff stress its momentum equation needs with [`first_piola`].
//!
//! Stress and rate tensors are 3 x 3 in every dimension: a 2D run is in plane strain and a 1D
//! run in uniaxial strain, so the out-of-plane components (`S_zz`, which yields in plane strain)
//! are carried exactly; [`embed`] pads a `D x D` velocity gradient with zeros.

use serde::{Deserialize, Serialize};

use crate::parameters::{Check, ParameterError};
use crate::types::{Matrix, Real};
use crate::variables::{Local, Variable};

pub use hypoelastic::jaumann_rate;

/// A 3 x 3 tensor.
pub type Tensor = Matrix<3>;

/// The `D x D` tensor `a` as a 3 x 3 one, zero beyond `D` (plane or uniaxial strain).
#[inline]
pub fn embed<const D: usize>(a: &Matrix<D>) -> Tensor {
    let mut t = Tensor::zeros();
    for r in 0..D {
        for c in 0..D {
            t[(r, c)] = a[(r, c)];
        }
    }
    t
}

/// The deviatoric part `a - tr(a)/3 I`.
#[inline]
pub fn deviator(a: &Tensor) -> Tensor {
    a - Tensor::identity() * (a.trace() / 3.0)
}

/// The von Mises equivalent of a deviatoric stress, `sqrt(3/2 S:S)`.
#[inline]
pub fn von_mises(s: &Tensor) -> Real {
    (1.5 * s.component_mul(s).sum()).sqrt()
}

/// What a model's update sees of one particle besides its stress: the density and the
/// pressure at the start of the step, and the particle's row of the variables its scene's
/// models declare ([`crate::variables`]).
pub struct Point<'a> {
    /// Density `rho` (the heating of a thermal model is per unit mass: `rho c_p dT`).
    pub density: Real,
    /// The pressure of the equation of state, compression positive.
    pub pressure: Real,
    /// The declared variables.
    pub internal: Local<'a>,
}

/// What a strength update tells a damage model of the step's plastic flow.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Flow {
    /// The increment of equivalent plastic strain.
    pub plastic_increment: Real,
    /// The homologous temperature `T* = (T - T_room) / (T_melt - T_room)` in [0, 1] (zero in a
    /// model without temperature).
    pub homologous_temperature: Real,
}

/// A strength model: the shear modulus (for the wave speed), the per-particle variables it
/// needs, and the update of the deviatoric stress (and of those variables) over a step at
/// velocity gradient `l`.
pub trait StrengthModel {
    /// The shear modulus `G`.
    fn shear_modulus(&self) -> Real;
    /// The per-particle variables the model reads and updates (none by default).
    fn variables(&self) -> &'static [Variable] {
        &[]
    }
    /// The value a variable starts from (zero by default).
    fn initial(&self, _variable: Variable) -> Real {
        0.0
    }
    /// The deviatoric stress after `dt` at velocity gradient `l`, the particle's variables
    /// updated in `point`, and what the step's plastic flow was.
    fn update(&self, s: &Tensor, point: &mut Point<'_>, l: &Tensor, dt: Real) -> (Tensor, Flow);
}

/// Declares the strength models: each line a case's `type` name, a variant of [`Strength`] and
/// the model's module and type (the module is declared here too).
macro_rules! strength_models {
    ($($(#[doc = $doc:literal])+ $name:literal => $variant:ident($module:ident :: $model:ident),)+) => {
        $(mod $module; pub use $module::$model;)+

        /// The strength model of a material (`materials.strength`, by `type`), chosen once per
        /// material at set-up and dispatched per particle, never per pair.
        #[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
        #[serde(tag = "type")]
        pub enum Strength {
            /// A fluid: no deviatoric stress (a material without `strength`).
            #[serde(skip)]
            None,
            $($(#[doc = $doc])+ #[serde(rename = $name)] $variant($model),)+
        }

        impl Strength {
            /// The `type` names a case can give, in the list's order.
            pub const NAMES: &'static [&'static str] = &[$($name),+];

            /// The shear modulus (zero for a fluid).
            #[inline]
            pub fn shear_modulus(&self) -> Real {
                match self {
                    Strength::None => 0.0,
                    $(Strength::$variant(m) => StrengthModel::shear_modulus(m),)+
                }
            }

            /// The per-particle variables the model declares (none for a fluid).
            pub fn variables(&self) -> &'static [Variable] {
                match self {
                    Strength::None => &[],
                    $(Strength::$variant(m) => StrengthModel::variables(m),)+
                }
            }

            /// The value the model's variable `v` starts from.
            pub fn initial(&self, v: Variable) -> Real {
                match self {
                    Strength::None => 0.0,
                    $(Strength::$variant(m) => StrengthModel::initial(m, v),)+
                }
            }

            /// The deviatoric stress after `dt` at velocity gradient `l`, with the particle's
            /// variables updated in `point` (a fluid's deviator is zero).
            #[inline]
            pub fn update(&self, s: &Tensor, point: &mut Point<'_>, l: &Tensor, dt: Real) -> (Tensor, Flow) {
                match self {
                    Strength::None => (Tensor::zeros(), Flow::default()),
                    $(Strength::$variant(m) => StrengthModel::update(m, s, point, l, dt),)+
                }
            }
        }

        impl Check for Strength {
            fn check(&self) -> Result<(), ParameterError> {
                match self {
                    Strength::None => Ok(()),
                    $(Strength::$variant(m) => m.check(),)+
                }
            }
        }
    };
}

strength_models! {
    /// Hypoelastic solid (Jaumann rate).
    "elastic" => Elastic(hypoelastic::Hypoelastic),
    /// Elastic-plastic solid (J2, linear isotropic hardening).
    "elastic-plastic" => Plastic(j2_plasticity::J2Plasticity),
    /// The bilinear J2 model from Young's modulus, Poisson's ratio, yield stress and tangent
    /// modulus.
    "bilinear" => Bilinear(bilinear::Bilinear),
    /// Johnson-Cook: strain hardening, strain-rate hardening and thermal softening, with the
    /// temperature of plastic heating.
    "johnson-cook" => JohnsonCook(johnson_cook::JohnsonCook),
}

impl Strength {
    /// The update of [`Strength::update`] over a step in which the deformation gradient went
    /// from `f_old` to `f_new` (3 x 3, as [`embed`] pads them): the step's velocity gradient is
    /// `L = (F_new - F_old) / dt F_mid^-1` with `F_mid = (F_old + F_new) / 2`, the midpoint rule,
    /// exact for a constant `L` to second order. `None` where `F_mid` is singular.
    pub fn update_from_deformation(
        &self,
        s: &Tensor,
        point: &mut Point<'_>,
        f_old: &Tensor,
        f_new: &Tensor,
        dt: Real,
    ) -> Option<(Tensor, Flow)> {
        let mid = ((f_old + f_new) * 0.5).try_inverse()?;
        let l = (f_new - f_old) / dt * mid;
        Some(self.update(s, point, &l, dt))
    }
}

/// The first Piola-Kirchhoff stress `P = J sigma F^-T` of the Cauchy stress `sigma` at the
/// deformation gradient `f` (`J = det F`), the stress of a momentum equation written on the
/// reference configuration; `None` where `F` is singular.
pub fn first_piola(sigma: &Tensor, f: &Tensor) -> Option<Tensor> {
    let inverse = f.try_inverse()?;
    Some(sigma * inverse.transpose() * f.determinant())
}

#[cfg(test)]
mod deformation_tests {
    use super::*;
    use Real;

    /// A particle at unit density and zero pressure carrying no variables.
    fn bare(row: &mut [Real; 0]) -> Point<'_> {
        Point { density: 1.0, pressure: 0.0, internal: Local::new(&[], row) }
    }

    fn rotation(angle: Real) -> Tensor {
        let (s, c) = angle.sin_cos();
        Tensor::new(c, -s, 0.0, s, c, 0.0, 0.0, 0.0, 1.0)
    }

    /// A rigid rotation does no work on the material: the stress is carried round with it
    /// (objectivity of the Jaumann rate), to second order in the step.
    #[test]
    fn a_rigid_rotation_rotates_the_stress() {
        let model = Strength::Elastic(Hypoelastic { shear_modulus: 0.8 });
        let s0 = Tensor::new(0.01, 0.002, 0.0, 0.002, -0.004, 0.0, 0.0, 0.0, -0.006);
        let (omega, steps) = (0.3, 2000);
        let dt = 1.0 / steps as Real;
        let mut s = s0;
        for k in 0..steps {
            let (f_old, f_new) = (rotation(omega * k as Real * dt), rotation(omega * (k + 1) as Real * dt));
            (s, _) = model.update_from_deformation(&s, &mut bare(&mut []), &f_old, &f_new, dt).unwrap();
        }
        let q = rotation(omega);
        let expected = q * s0 * q.transpose();
        // L is exactly skew here, so the only error is the explicit update's: the fastest mode of
        // S' = WS - SW turns at 2 omega, and forward Euler grows its amplitude by 2 omega^2 dt^2 a
        // step, 2 omega^2 dt (9e-5) over the unit time; 1.5 times that is the bound.
        let bound = 1.5 * 2.0 * omega * omega * dt;
        assert!((s - expected).norm() < bound * s0.norm(), "{}", (s - expected).norm() / s0.norm());
    }

    /// For a constant velocity gradient the deformation-gradient entry gives the rate update's
    /// stress: a uniaxial stretch at rate 1e-3 per unit time, elastic.
    #[test]
    fn a_stretch_matches_the_rate_form() {
        let model = Strength::Elastic(Hypoelastic { shear_modulus: 0.8 });
        let mut l = Tensor::zeros();
        l[(0, 0)] = 1e-3;
        let dt = 0.01;
        let (mut by_f, mut by_l) = (Tensor::zeros(), Tensor::zeros());
        let mut f = Tensor::identity();
        for _ in 0..100 {
            let f_new = f + l * f * dt;
            (by_f, _) = model.update_from_deformation(&by_f, &mut bare(&mut []), &f, &f_new, dt).unwrap();
            (by_l, _) = model.update(&by_l, &mut bare(&mut []), &l, dt);
            f = f_new;
        }
        // With F_new = (I + L dt) F the recovered gradient is L (I + L dt / 2)^-1: relative
        // difference L dt / 2 = 5e-6; the bound is twice that.
        assert!((by_f - by_l).norm() < 1e-5 * by_l.norm(), "{by_f} {by_l}");
    }

    /// `P = J sigma F^-T`: for a pure stretch F = diag(2, 1, 1), P_xx = sigma_xx (J / 2 = 1) and
    /// P_yy = 2 sigma_yy.
    #[test]
    fn the_first_piola_stress_of_a_stretch() {
        let f = Tensor::from_diagonal(&nalgebra::Vector3::new(2.0, 1.0, 1.0));
        let sigma = Tensor::from_diagonal(&nalgebra::Vector3::new(3.0, 5.0, 7.0));
        let p = first_piola(&sigma, &f).unwrap();
        assert!(
            (p[(0, 0)] - 3.0).abs() < 1e-15
                && (p[(1, 1)] - 10.0).abs() < 1e-15
                && (p[(2, 2)] - 14.0).abs() < 1e-15
        );
    }
}
