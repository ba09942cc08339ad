//! The linear equation of state `p = K (rho / rho0 - 1)`, independent of energy; a solid's bulk
//! response at small volumetric strain. Its sound speed is the bulk wave speed `sqrt(K / rho0)`.
//!
//! # References
//! - Belytschko T, Liu W K, Moran B, *Nonlinear Finite Elements for Continua and Structures*,
//!   Wiley (2000), section 5.4.

use serde::{Deserialize, Serialize};

use super::EquationOfState;
use crate::parameters::{positive, Check, ParameterError};
use crate::types::Real;

/// Linear bulk law with bulk modulus `K` and reference density `rho0`.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct LinearPolynomial {
    /// Bulk modulus `K`.
    pub bulk_modulus: Real,
    /// Reference density `rho0`, at which the pressure is zero.
    pub reference_density: Real,
}

impl EquationOfState for LinearPolynomial {
    #[inline]
    fn tangent(&self, rho: Real, _e: Real) -> (Real, Real) {
        (self.bulk_modulus * (rho / self.reference_density - 1.0), 0.0)
    }

    #[inline]
    fn sound_speed(&self, _rho: Real, _e: Real, _p: Real) -> Real {
        (self.bulk_modulus / self.reference_density).sqrt()
    }
}

impl Check for LinearPolynomial {
    fn check(&self) -> Result<(), ParameterError> {
        positive("bulk_modulus", self.bulk_modulus)?;
        positive("reference_density", self.reference_density)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// By hand, `K = 0.5`, `rho0 = 2`: compressed to 2.2, `p = 0.5 (1.1 - 1) = 0.05`; expanded to
    /// 1.8, `p = 0.5 (0.9 - 1) = -0.05`; whatever the energy; `c = sqrt(0.5 / 2) = 0.5`.
    #[test]
    fn pressures_by_hand_in_compression_and_expansion() {
        let m = LinearPolynomial { bulk_modulus: 0.5, reference_density: 2.0 };
        assert!((m.pressure(2.2, 0.0) - 0.05).abs() < 1e-15);
        assert!((m.pressure(1.8, 3.0) + 0.05).abs() < 1e-15);
        assert_eq!(m.pressure(2.0, 7.0), 0.0);
        assert_eq!(m.tangent(2.2, 1.0).1, 0.0);
        assert_eq!(m.sound_speed(2.2, 0.0, 0.05), 0.5);
        assert_eq!(LinearPolynomial { bulk_modulus: 0.0, ..m }.check().unwrap_err().key, "bulk_modulus");
    }
}
