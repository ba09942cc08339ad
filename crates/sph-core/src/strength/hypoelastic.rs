//! Hypoelastic deviatoric stress with the Jaumann (co-rotational) rate,
//! `dS/dt = 2G (D - tr(D)/3 I) + W S - S W`, with `D` and `W` the symmetric and skew parts of
//! the velocity gradient. The Jaumann terms rotate the stress with the material, so a rigid
//! rotation leaves the invariants of `S` unchanged.
//!
//! # References
//! - Libersky L D, Petschek A G et al., High strain Lagrangian hydrodynamics, *J. Comput. Phys.*
//!   109 (1993) 67-75.
//! - Belytschko T, Liu W K, Moran B, *Nonlinear Finite Elements for Continua and Structures*,
//!   Wiley (2000), section 5.4.

use serde::{Deserialize, Serialize};

use super::{deviator, Flow, Point, StrengthModel, Tensor};
use crate::parameters::{positive, Check, ParameterError};
use crate::types::Real;

/// Isotropic hypoelasticity with shear modulus `G`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct Hypoelastic {
    /// Shear modulus `G`.
    pub shear_modulus: Real,
}

/// The Jaumann rate `2G dev(D) + W S - S W` for velocity gradient `l`.
#[inline]
pub fn jaumann_rate(shear_modulus: Real, s: &Tensor, l: &Tensor) -> Tensor {
    let d = (l + l.transpose()) * 0.5;
    let w = (l - l.transpose()) * 0.5;
    deviator(&d) * (2.0 * shear_modulus) + w * s - s * w
}

impl Hypoelastic {
    /// The deviatoric stress after `dt` at velocity gradient `l`.
    #[inline]
    pub fn update(&self, s: &Tensor, l: &Tensor, dt: Real) -> Tensor {
        s + jaumann_rate(self.shear_modulus, s, l) * dt
    }
}

impl StrengthModel for Hypoelastic {
    #[inline]
    fn shear_modulus(&self) -> Real {
        self.shear_modulus
    }

    #[inline]
    fn update(&self, s: &Tensor, _point: &mut Point<'_>, l: &Tensor, dt: Real) -> (Tensor, Flow) {
        (Hypoelastic::update(self, s, l, dt), Flow::default())
    }
}

impl Check for Hypoelastic {
    fn check(&self) -> Result<(), ParameterError> {
        positive("shear_modulus", self.shear_modulus)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pure_shear_grows_at_twice_g() {
        let m = Hypoelastic { shear_modulus: 2.0 };
        let mut l = Tensor::zeros();
        l[(0, 1)] = 1e-3;
        l[(1, 0)] = 1e-3;
        let s = m.update(&Tensor::zeros(), &l, 1.0);
        assert!((s[(0, 1)] - 2.0 * 2.0 * 1e-3).abs() < 1e-15);
        assert!(s.trace().abs() < 1e-18);
    }

    #[test]
    fn a_rigid_rotation_keeps_the_invariants() {
        let m = Hypoelastic { shear_modulus: 1.0 };
        let mut s = Tensor::zeros();
        s[(0, 0)] = 1.0;
        s[(1, 1)] = -1.0;
        let mut l = Tensor::zeros();
        l[(0, 1)] = -1.0;
        l[(1, 0)] = 1.0;
        let norm0 = s.norm();
        for _ in 0..1000 {
            s = m.update(&s, &l, 1e-4);
        }
        // Forward Euler grows the norm by O(dt) per unit time only.
        assert!((s.norm() / norm0 - 1.0).abs() < 1e-3, "{}", s.norm());
        assert!(s[(0, 1)].abs() > 0.1, "the stress did not rotate");
    }
}
