//! J2 (von Mises) plasticity with linear isotropic hardening, by radial return: an elastic
//! Jaumann trial stress, and where its von Mises stress exceeds `sigma_y = sigma_y0 + H eps_p`,
//! a return to the yield surface along the trial deviator with
//! `d eps_p = (sigma_trial - sigma_y) / (3G + H)`. The bilinear model of the paper's Table 1
//! takes `H = E E_t / (E - E_t)` from the tangent modulus; `E_t = 0` is perfect plasticity.
//!
//! # References
//! - Wilkins M L, Calculation of elastic-plastic flow, *Methods in Computational Physics* 3 (1964).
//! - Simo J C, Hughes T J R, *Computational Inelasticity*, Springer (1998), section 3.3.

use super::hypoelastic::jaumann_rate;
use serde::{Deserialize, Serialize};

use super::{von_mises, Flow, Point, StrengthModel, Tensor};
use crate::parameters::{positive, Check, ParameterError};
use crate::types::Real;
use crate::variables::Variable;

/// Elastic-plastic material: shear modulus, yield stress and linear hardening modulus.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct J2Plasticity {
    /// Shear modulus `G`.
    pub shear_modulus: Real,
    /// Initial yield stress `sigma_y0`.
    pub yield_stress: Real,
    /// Plastic (hardening) modulus `H` (0: perfectly plastic).
    pub hardening_modulus: Real,
}

impl J2Plasticity {
    /// From Young's modulus `E`, Poisson's ratio `nu`, yield stress and tangent modulus `E_t`.
    pub fn bilinear(
        youngs_modulus: Real,
        poisson_ratio: Real,
        yield_stress: Real,
        tangent_modulus: Real,
    ) -> Self {
        Self {
            shear_modulus: youngs_modulus / (2.0 * (1.0 + poisson_ratio)),
            yield_stress,
            hardening_modulus: youngs_modulus * tangent_modulus / (youngs_modulus - tangent_modulus),
        }
    }

    /// The deviatoric stress and plastic strain after `dt` at velocity gradient `l`.
    #[inline]
    pub fn update(&self, s: &Tensor, plastic_strain: Real, l: &Tensor, dt: Real) -> (Tensor, Real) {
        let trial = s + jaumann_rate(self.shear_modulus, s, l) * dt;
        let equivalent = von_mises(&trial);
        let flow = self.yield_stress + self.hardening_modulus * plastic_strain;
        if equivalent <= flow {
            return (trial, plastic_strain);
        }
        let increment = (equivalent - flow) / (3.0 * self.shear_modulus + self.hardening_modulus);
        let scale = (flow + self.hardening_modulus * increment) / equivalent;
        (trial * scale, plastic_strain + increment)
    }
}

impl StrengthModel for J2Plasticity {
    #[inline]
    fn shear_modulus(&self) -> Real {
        self.shear_modulus
    }

    fn variables(&self) -> &'static [Variable] {
        &[Variable::PlasticStrain]
    }

    #[inline]
    fn update(&self, s: &Tensor, point: &mut Point<'_>, l: &Tensor, dt: Real) -> (Tensor, Flow) {
        let before = point.internal.get(Variable::PlasticStrain);
        let (s, after) = J2Plasticity::update(self, s, before, l, dt);
        point.internal.set(Variable::PlasticStrain, after);
        (s, Flow { plastic_increment: after - before, homologous_temperature: 0.0 })
    }
}

impl Check for J2Plasticity {
    fn check(&self) -> Result<(), ParameterError> {
        positive("shear_modulus", self.shear_modulus)?;
        positive("yield_stress", self.yield_stress)?;
        if !(self.hardening_modulus >= 0.0 && self.hardening_modulus.is_finite()) {
            return Err(ParameterError::new("hardening_modulus", "must be a non-negative number"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Uniaxial strain at a constant rate, against the analytic bilinear curve: the von Mises
    /// stress rises at `2G` per unit strain to the yield stress, then at `2G H / (3G + H)`.
    #[test]
    fn uniaxial_strain_follows_the_bilinear_curve() {
        // Steel of the paper's Table 1 (Mbar).
        let m = J2Plasticity::bilinear(2.1, 0.3, 0.01, 0.21);
        let (g, h) = (m.shear_modulus, m.hardening_modulus);
        assert!((g - 0.807_692_307_7).abs() < 1e-9 && (h - 0.233_333_333_3).abs() < 1e-9);
        let rate = -1.0; // compression, per unit time
        let mut l = Tensor::zeros();
        l[(0, 0)] = rate;
        let dt = 1e-6;
        let (mut s, mut eps_p) = (Tensor::zeros(), 0.0);
        let yield_strain = m.yield_stress / (2.0 * g);
        for k in 1..=40_000 {
            (s, eps_p) = m.update(&s, eps_p, &l, dt);
            let strain = (k as Real * dt * rate).abs();
            let expected = if strain <= yield_strain {
                2.0 * g * strain
            } else {
                m.yield_stress + 2.0 * g * h / (3.0 * g + h) * (strain - yield_strain)
            };
            // One step of slack where the curve bends at yield.
            assert!(
                (von_mises(&s) - expected).abs() < 2.0 * g * dt + 1e-12,
                "strain {strain}: {} vs {expected}",
                von_mises(&s)
            );
        }
        let strain = 40_000.0 * dt;
        // d eps_p = d sigma_eq / H past yield.
        let expected_plastic = (strain - yield_strain) * 2.0 * g / (3.0 * g + h);
        assert!((eps_p - expected_plastic).abs() < 1e-6, "{eps_p} vs {expected_plastic}");
        // The deviator stays deviatoric and axisymmetric: S_yy = S_zz = -S_xx / 2.
        assert!(s.trace().abs() < 1e-14 && (s[(1, 1)] - s[(2, 2)]).abs() < 1e-14);
    }

    #[test]
    fn perfect_plasticity_caps_the_von_mises_stress() {
        let m = J2Plasticity::bilinear(2.1, 0.3, 0.01, 0.0);
        let mut l = Tensor::zeros();
        l[(0, 1)] = 0.5;
        let (mut s, mut e) = (Tensor::zeros(), 0.0);
        for _ in 0..10_000 {
            (s, e) = m.update(&s, e, &l, 1e-5);
        }
        assert!((von_mises(&s) - 0.01).abs() < 1e-12 && e > 0.0);
    }
}
