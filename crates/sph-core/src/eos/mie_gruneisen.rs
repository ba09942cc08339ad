//! The Mie-Grueneisen equation of state referenced to the principal Hugoniot, for metals at
//! impact speeds, with Steinberg's nonlinear shock-velocity relation
//! `U_s = c0 + s1 u_p + s2 (u_p / U_s) u_p + s3 (u_p / U_s)^2 u_p` (`s2 = s3 = 0`: the linear
//! `U_s = c0 + s u_p`): with `mu = rho / rho0 - 1`,
//! `p = rho0 c0^2 mu (1 + (1 - Gamma0/2) mu) / q^2 + Gamma0 rho0 e`,
//! `q = 1 - (s1 - 1) mu - s2 mu^2 / (1 + mu) - s3 mu^3 / (1 + mu)^2`, in compression and
//! `p = rho0 c0^2 mu + Gamma0 rho0 e` in tension (the form of LS-DYNA's `*EOS_GRUNEISEN`
//! without the volume correction `a`). Affine in `e`, as every model here.
//!
//! # References
//! - Meyers M A, *Dynamic Behavior of Materials*, Wiley (1994), section 4.4.
//! - Hallquist J O, *LS-DYNA Theory Manual*, LSTC (2006), section 19.4.
//! - Steinberg D J, *Equation of state and strength properties of selected materials*, report
//!   UCRL-MA-106439, Lawrence Livermore National Laboratory (1996): the tables of `s1, s2, s3`.

use serde::{Deserialize, Serialize};

use super::EquationOfState;
use crate::parameters::{positive, Check, ParameterError};
use crate::types::Real;

/// Mie-Grueneisen with reference density, bulk sound speed, Hugoniot slope and Grueneisen
/// coefficient.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct MieGruneisen {
    /// Reference density `rho0`.
    pub reference_density: Real,
    /// Bulk sound speed `c0` (the intercept of `U_s(u_p)`).
    pub sound_speed: Real,
    /// Slope `s` (Steinberg's `s1`) of `U_s(u_p)`.
    pub slope: Real,
    /// Steinberg's `s2` (default 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub s2: Real,
    /// Steinberg's `s3` (default 0).
    #[serde(default, skip_serializing_if = "is_zero")]
    pub s3: Real,
    /// Grueneisen coefficient `Gamma0`.
    pub gamma: Real,
}

fn is_zero(x: &Real) -> bool {
    *x == 0.0
}

impl MieGruneisen {
    /// `(A, dA/drho)` of the cold (Hugoniot) part.
    #[inline]
    fn cold(&self, rho: Real) -> (Real, Real) {
        let (rho0, c2) = (self.reference_density, self.sound_speed * self.sound_speed);
        let mu = rho / rho0 - 1.0;
        if mu <= 0.0 {
            return (rho0 * c2 * mu, c2);
        }
        let a = 1.0 - 0.5 * self.gamma;
        let (b, eta) = (self.slope - 1.0, 1.0 + mu);
        let q = 1.0 - b * mu - self.s2 * mu * mu / eta - self.s3 * mu * mu * mu / (eta * eta);
        // dq/dmu.
        let dq = -b - self.s2 * mu * (2.0 + mu) / (eta * eta) - self.s3 * mu * mu * (3.0 + mu) / (eta * eta * eta);
        let value = rho0 * c2 * mu * (1.0 + a * mu) / (q * q);
        let slope = c2 * ((1.0 + 2.0 * a * mu) * q - 2.0 * dq * mu * (1.0 + a * mu)) / (q * q * q);
        (value, slope)
    }
}

impl EquationOfState for MieGruneisen {
    #[inline]
    fn tangent(&self, rho: Real, _e: Real) -> (Real, Real) {
        (self.cold(rho).0, self.gamma * self.reference_density)
    }

    #[inline]
    fn sound_speed(&self, rho: Real, _e: Real, p: Real) -> Real {
        // c^2 = dp/drho at constant entropy = dA/drho + B p / rho^2 (B constant).
        let c2 = self.cold(rho).1 + self.gamma * self.reference_density * p / (rho * rho);
        c2.max(0.0).sqrt()
    }
}

impl Check for MieGruneisen {
    fn check(&self) -> Result<(), ParameterError> {
        positive("reference_density", self.reference_density)?;
        positive("sound_speed", self.sound_speed)?;
        positive("slope", self.slope)?;
        for (key, v) in [("s2", self.s2), ("s3", self.s3)] {
            if !v.is_finite() {
                return Err(ParameterError::new(key, format!("must be a finite number, not {v}")));
            }
        }
        positive("gamma", self.gamma)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    const COPPER: MieGruneisen =
        MieGruneisen { reference_density: 8.93, sound_speed: 0.394, slope: 1.49, s2: 0.0, s3: 0.0, gamma: 2.0 };

    /// Every term by hand, with `Gamma0 = 1.5` so that `1 - Gamma0 / 2 = 0.25` counts (at
    /// `Gamma0 = 2` it vanishes and a sign error there survives): `rho0 = 8`, `c0 = 0.4`,
    /// `s1 = 1.5`, `s2 = 0.5`, `s3 = 0.2`, `e = 0.01`, so `Gamma0 rho0 e = 0.12`.
    ///
    /// Compression, `rho = 8.8`, `mu = 0.1`:
    /// `q = 1 - 0.5 (0.1) - 0.5 (0.01) / 1.1 - 0.2 (0.001) / 1.21 = 1 - 0.05 - 0.0045454545
    /// - 0.0001652893 = 0.9452892562`, `q^2 = 0.8935717779`;
    /// `rho0 c0^2 mu (1 + 0.25 mu) = 8 (0.16) (0.1) (1.025) = 0.1312`;
    /// `p = 0.1312 / 0.8935717779 + 0.12 = 0.1468264814 + 0.12 = 0.2668264814`.
    /// With `s2 = s3 = 0`: `q = 0.95`, `p = 0.1312 / 0.9025 + 0.12 = 0.1453739612 + 0.12`.
    ///
    /// Expansion, `rho = 7.2`, `mu = -0.1`: `p = 8 (0.16) (-0.1) + 0.12 = -0.128 + 0.12 = -0.008`.
    #[test]
    fn pressures_by_hand_in_compression_and_expansion() {
        let m = MieGruneisen { reference_density: 8.0, sound_speed: 0.4, slope: 1.5, s2: 0.5, s3: 0.2, gamma: 1.5 };
        assert!((m.pressure(8.8, 0.01) - 0.2668264814).abs() < 1e-10, "{}", m.pressure(8.8, 0.01));
        let linear = MieGruneisen { s2: 0.0, s3: 0.0, ..m };
        assert!((linear.pressure(8.8, 0.01) - 0.2653739612).abs() < 1e-10, "{}", linear.pressure(8.8, 0.01));
        assert!((m.pressure(7.2, 0.01) + 0.008).abs() < 1e-15, "{}", m.pressure(7.2, 0.01));
        assert_eq!(m.pressure(7.2, 0.01), linear.pressure(7.2, 0.01));
        // The energy term alone at the reference density.
        assert!((m.pressure(8.0, 0.01) - 0.12).abs() < 1e-15);
        // The cold slope with s2 and s3 against a finite difference (the sound speed's part).
        for rho in [8.4, 8.8, 10.0] {
            let d = 1e-6;
            let fd = (m.cold(rho + d).0 - m.cold(rho - d).0) / (2.0 * d);
            assert!((m.cold(rho).1 - fd).abs() < 1e-6 * fd.abs(), "rho {rho}: {} against {fd}", m.cold(rho).1);
        }
    }

    #[test]
    fn reference_state_has_zero_pressure_and_the_bulk_sound_speed() {
        assert_eq!(COPPER.pressure(8.93, 0.0), 0.0);
        assert!((COPPER.sound_speed(8.93, 0.0, 0.0) - 0.394).abs() < 1e-15);
    }

    #[test]
    fn the_cold_slope_matches_a_finite_difference_on_both_sides() {
        for rho in [8.0, 8.9, 9.5, 11.0] {
            let d = 1e-6;
            let fd = (COPPER.cold(rho + d).0 - COPPER.cold(rho - d).0) / (2.0 * d);
            assert!((COPPER.cold(rho).1 - fd).abs() < 1e-6 * fd.abs().max(1.0), "rho {rho}");
        }
    }

    #[test]
    fn compression_stiffens() {
        // The Hugoniot form is stiffer than the linear law in compression.
        let linear = 8.93 * 0.394 * 0.394 * 0.2;
        assert!(COPPER.pressure(8.93 * 1.2, 0.0) > linear);
    }
}
