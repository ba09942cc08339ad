//! The stiffened gas, `p = (gamma - 1) rho e - gamma p_inf`, `c^2 = gamma (p + p_inf) / rho`: an
//! ideal gas under a constant attraction `p_inf` that holds a liquid or a solid together (water:
//! `gamma = 4.4`, `p_inf = 6e8 Pa`); `p_inf = 0` is the ideal gas. Affine in `e`, so the energy
//! update solves it exactly in one step.
//!
//! # References
//! - Harlow F H, Amsden A A, *Fluid Dynamics*, LANL monograph LA-4700 (1971).
//! - Menikoff R, Plohr B J, The Riemann problem for fluid flow of real materials,
//!   *Rev. Mod. Phys.* 61 (1989) 75-130, section IV.

use serde::{Deserialize, Serialize};

use super::EquationOfState;
use crate::parameters::{non_negative, Check, ParameterError};
use crate::types::Real;

/// Stiffened gas with ratio of specific heats `gamma > 1` and stiffening pressure `p_inf >= 0`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct StiffenedGas {
    /// Ratio of specific heats `gamma`.
    pub gamma: Real,
    /// The stiffening pressure `p_inf`.
    pub p_inf: Real,
}

impl EquationOfState for StiffenedGas {
    #[inline]
    fn tangent(&self, rho: Real, _e: Real) -> (Real, Real) {
        (-self.gamma * self.p_inf, (self.gamma - 1.0) * rho)
    }

    #[inline]
    fn sound_speed(&self, rho: Real, _e: Real, p: Real) -> Real {
        (self.gamma * (p + self.p_inf).max(0.0) / rho).sqrt()
    }
}

impl Check for StiffenedGas {
    fn check(&self) -> Result<(), ParameterError> {
        if !(self.gamma > 1.0 && self.gamma.is_finite()) {
            return Err(ParameterError::new("gamma", format!("must be greater than 1, not {}", self.gamma)));
        }
        non_negative("p_inf", self.p_inf)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Water at rest (`rho = 1000`, `p = 1e5 Pa`) by hand: `e = (p + gamma p_inf) / ((gamma - 1)
    /// rho)` and `c = sqrt(gamma (p + p_inf) / rho)`, about 1625 m/s; in compression and in
    /// expansion the pressure follows `(gamma - 1) rho e - gamma p_inf` term by term.
    #[test]
    fn water_by_hand() {
        let water = StiffenedGas { gamma: 4.4, p_inf: 6e8 };
        let e = (1e5 + 4.4 * 6e8) / (3.4 * 1000.0);
        assert!((water.pressure(1000.0, e) / 1e5 - 1.0).abs() < 1e-9);
        let c = water.sound_speed(1000.0, e, 1e5);
        assert!((c - (4.4f64 * (6e8 + 1e5) / 1000.0).sqrt()).abs() < 1e-9 && (c - 1625.0).abs() < 1.0);
        // Compressed by 10% at the same energy: 3.4 x 1100 x e - 2.64e9.
        assert!((water.pressure(1100.0, e) - (3.4 * 1100.0 * e - 2.64e9)).abs() < 1e-3);
        // Expanded by 10%: tension.
        let p = water.pressure(900.0, e);
        assert!((p - (3.4 * 900.0 * e - 2.64e9)).abs() < 1e-3 && p < 0.0);
        // p_inf = 0 is the ideal gas.
        let gas = StiffenedGas { gamma: 1.4, p_inf: 0.0 };
        assert_eq!(gas.pressure(1.0, 2.5), super::super::IdealGas { gamma: 1.4 }.pressure(1.0, 2.5));
    }

    #[test]
    fn bad_parameters_name_their_key() {
        assert_eq!(StiffenedGas { gamma: 1.0, p_inf: 0.0 }.check().unwrap_err().key, "gamma");
        assert_eq!(StiffenedGas { gamma: 2.0, p_inf: -1.0 }.check().unwrap_err().key, "p_inf");
    }
}
