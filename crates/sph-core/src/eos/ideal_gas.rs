//! The ideal (perfect) gas, `p = (gamma - 1) rho e`, `c = sqrt(gamma p / rho)`.
//!
//! # References
//! - Toro E F, *Riemann Solvers and Numerical Methods for Fluid Dynamics*, 3rd ed., Springer
//!   (2009), section 1.2.

use super::EquationOfState;
use crate::types::Real;

/// Ideal gas with ratio of specific heats `gamma > 1`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IdealGas {
    /// Ratio of specific heats.
    pub gamma: Real,
}

impl EquationOfState for IdealGas {
    #[inline]
    fn affine(&self, rho: Real) -> (Real, Real) {
        (0.0, (self.gamma - 1.0) * rho)
    }

    #[inline]
    fn sound_speed(&self, rho: Real, _e: Real, p: Real) -> Real {
        (self.gamma * p.max(0.0) / rho).sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sod_left_state() {
        let gas = IdealGas { gamma: 1.4 };
        let p = gas.pressure(1.0, 2.5);
        assert!((p - 1.0).abs() < 1e-15);
        assert!((gas.sound_speed(1.0, 2.5, p) - 1.4f64.sqrt()).abs() < 1e-15);
    }
}
