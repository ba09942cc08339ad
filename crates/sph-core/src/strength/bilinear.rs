//! The bilinear elastic-plastic model of the paper's Table 1: J2 plasticity with linear
//! isotropic hardening ([`J2Plasticity`]) given by the engineering constants of a tensile test,
//! Young's modulus `E`, Poisson's ratio `nu`, the yield stress and the plastic tangent modulus
//! `E_t`: `G = E / (2 (1 + nu))` and `H = E E_t / (E - E_t)` (`E_t = 0` is perfect plasticity).
//!
//! # References
//! - Vignjevic R, Campbell J, Jaric J, Powell S, Derivation of SPH equations in a moving
//!   referential coordinate system, *Comput. Methods Appl. Mech. Engrg.* 198 (2009), Table 1.
//! - Simo J C, Hughes T J R, *Computational Inelasticity*, Springer (1998), section 2.2.

use serde::{Deserialize, Serialize};

use super::{Flow, J2Plasticity, Point, StrengthModel, Tensor};
use crate::parameters::{positive, Check, ParameterError};
use crate::types::Real;
use crate::variables::Variable;

/// The bilinear model's constants.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Bilinear {
    /// Young's modulus `E`.
    pub youngs_modulus: Real,
    /// Poisson's ratio `nu`, in (-1, 0.5).
    pub poisson_ratio: Real,
    /// Initial yield stress.
    pub yield_stress: Real,
    /// Plastic tangent modulus `E_t`, in [0, E).
    pub tangent_modulus: Real,
}

impl Bilinear {
    /// The J2 model these constants describe.
    #[inline]
    pub fn j2(&self) -> J2Plasticity {
        J2Plasticity::bilinear(self.youngs_modulus, self.poisson_ratio, self.yield_stress, self.tangent_modulus)
    }
}

impl StrengthModel for Bilinear {
    #[inline]
    fn shear_modulus(&self) -> Real {
        self.j2().shear_modulus
    }

    fn variables(&self) -> &'static [Variable] {
        &[Variable::PlasticStrain]
    }

    #[inline]
    fn update(&self, s: &Tensor, point: &mut Point<'_>, l: &Tensor, dt: Real) -> (Tensor, Flow) {
        StrengthModel::update(&self.j2(), s, point, l, dt)
    }
}

impl Check for Bilinear {
    fn check(&self) -> Result<(), ParameterError> {
        positive("youngs_modulus", self.youngs_modulus)?;
        positive("yield_stress", self.yield_stress)?;
        let nu = self.poisson_ratio;
        if !(nu > -1.0 && nu < 0.5) {
            return Err(ParameterError::new("poisson_ratio", format!("must be in (-1, 0.5), not {nu}")));
        }
        if !(self.tangent_modulus >= 0.0 && self.tangent_modulus < self.youngs_modulus) {
            return Err(ParameterError::new("tangent_modulus", "must be at least 0 and below youngs_modulus"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The paper's steel (Table 1): E 2.1, nu 0.3, E_t 0.21 Mbar give G = 2.1 / 2.6 and
    /// H = 2.1 * 0.21 / 1.89 = 0.2333 Mbar.
    #[test]
    fn the_papers_steel_gives_its_shear_and_plastic_moduli() {
        let steel = Bilinear { youngs_modulus: 2.1, poisson_ratio: 0.3, yield_stress: 0.01, tangent_modulus: 0.21 };
        let j2 = steel.j2();
        assert!((j2.shear_modulus - 2.1 / 2.6).abs() < 1e-15);
        assert!((j2.hardening_modulus - 0.7 / 3.0).abs() < 1e-15);
        assert!(steel.check().is_ok());
        let soft = Bilinear { tangent_modulus: 2.1, ..steel };
        assert_eq!(soft.check().unwrap_err().key, "tangent_modulus");
    }
}
