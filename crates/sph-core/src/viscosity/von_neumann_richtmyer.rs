//! The von Neumann-Richtmyer artificial viscous pressure, per particle, in the form of the
//! paper's section 5 (and of LS-DYNA's bulk viscosity):
//! `q_i = rho_i l (C_Q l (div v_i)^2 - C_L c_i div v_i)` where `div v_i < 0`, else `0`.
//!
//! The length `l` is the particle's smoothing length `h_i`: it is the SPH resolution length, the
//! distance over which the discrete divergence is measured, as the element size is in finite
//! elements. `q` adds to the pressure in the momentum and energy equations.
//!
//! # References
//! - von Neumann J, Richtmyer R D, A method for the numerical calculation of hydrodynamic shocks,
//!   *J. Appl. Phys.* 21 (1950) 232-237.
//! - Vignjevic et al., *CMAME* 198 (2009), section 5: `C_L = 0.06`, `C_Q = 1.5`.

use crate::types::Real;

/// Von Neumann-Richtmyer viscosity with linear and quadratic coefficients.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VonNeumannRichtmyer {
    /// Linear coefficient `C_L`.
    pub linear: Real,
    /// Quadratic coefficient `C_Q`.
    pub quadratic: Real,
}

impl Default for VonNeumannRichtmyer {
    fn default() -> Self {
        Self { linear: 0.06, quadratic: 1.5 }
    }
}

impl VonNeumannRichtmyer {
    /// The viscous pressure `q` at density `rho`, sound speed `c`, velocity divergence `div_v`
    /// and length `l`; zero in expansion.
    #[inline]
    pub fn pressure(&self, rho: Real, c: Real, div_v: Real, l: Real) -> Real {
        if div_v < 0.0 {
            rho * l * (self.quadratic * l * div_v * div_v - self.linear * c * div_v)
        } else {
            0.0
        }
    }

    /// The viscous signal speed `Q = C_L c + C_Q l |div v|` in compression (zero in expansion),
    /// entering the stable step as `l / (Q + sqrt(Q^2 + c^2))`.
    #[inline]
    pub fn signal_speed(&self, c: Real, div_v: Real, l: Real) -> Real {
        if div_v < 0.0 {
            self.linear * c - self.quadratic * l * div_v
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn acts_only_in_compression_and_is_positive() {
        let q = VonNeumannRichtmyer::default();
        assert_eq!(q.pressure(1.0, 1.0, 0.5, 0.01), 0.0);
        let p = q.pressure(2.0, 1.0, -10.0, 0.01);
        assert!((p - 2.0 * 0.01 * (1.5 * 0.01 * 100.0 + 0.06 * 10.0)).abs() < 1e-15);
    }
}
