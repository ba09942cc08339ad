//! Johnson-Cook damage: the failure strain
//!
//! `eps_f = (D1 + D2 exp(D3 sigma*)) (1 + D4 ln max(rate / rate0, 1)) (1 + D5 T*)`
//!
//! with the stress triaxiality `sigma* = -p / sigma_vm` (positive in tension) and the
//! homologous temperature `T*` of the strength model (zero in a model without temperature),
//! and the damage `D += d eps_p / eps_f`, capped at 1. With the literature's negative `D3` the
//! failure strain falls as the triaxiality rises: a particle in tension fails sooner than one
//! in compression (a port that flips the sign does the opposite; a test pins it). Where the
//! failure strain is not positive the first plastic increment fails the particle.
//!
//! # References
//! - Johnson G R, Cook W H, Fracture characteristics of three metals subjected to various
//!   strains, strain rates, temperatures and pressures, *Eng. Fract. Mech.* 21 (1985) 31-48.

use serde::{Deserialize, Serialize};

use super::{DamageModel, Site};
use crate::parameters::{positive, Check, ParameterError};
use crate::strength::{von_mises, Flow, Point, Tensor};
use crate::types::Real;
use crate::variables::Variable;

fn default_reference_strain_rate() -> Real {
    1.0
}

/// The Johnson-Cook damage constants `D1` to `D5` and the reference strain rate.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct JohnsonCookDamage {
    /// `D1`.
    pub d1: Real,
    /// `D2`.
    pub d2: Real,
    /// `D3` (negative in the literature: the failure strain falls in tension).
    pub d3: Real,
    /// `D4`: the strain-rate coefficient.
    #[serde(default)]
    pub d4: Real,
    /// `D5`: the temperature coefficient.
    #[serde(default)]
    pub d5: Real,
    /// The reference strain rate `rate0` (1/time; default 1).
    #[serde(default = "default_reference_strain_rate")]
    pub reference_strain_rate: Real,
}

impl JohnsonCookDamage {
    /// The failure strain at triaxiality `triaxiality`, plastic strain rate `rate` and
    /// homologous temperature `t_star`.
    #[inline]
    pub fn failure_strain(&self, triaxiality: Real, rate: Real, t_star: Real) -> Real {
        (self.d1 + self.d2 * (self.d3 * triaxiality).exp())
            * (1.0 + self.d4 * (rate / self.reference_strain_rate).max(1.0).ln())
            * (1.0 + self.d5 * t_star)
    }
}

impl DamageModel for JohnsonCookDamage {
    fn update(&self, s: &Tensor, point: &mut Point<'_>, flow: &Flow, _site: &Site, dt: Real) {
        let d_eps = flow.plastic_increment;
        if d_eps <= 0.0 {
            return;
        }
        let equivalent = von_mises(s);
        let triaxiality = if equivalent > 0.0 { -point.pressure / equivalent } else { 0.0 };
        let eps_f = self.failure_strain(triaxiality, d_eps / dt, flow.homologous_temperature);
        let d = point.internal.get(Variable::Damage);
        let next = if eps_f > 0.0 { (d + d_eps / eps_f).min(1.0) } else { 1.0 };
        point.internal.set(Variable::Damage, next);
    }
}

impl Check for JohnsonCookDamage {
    fn check(&self) -> Result<(), ParameterError> {
        for (key, v) in [("d1", self.d1), ("d2", self.d2), ("d3", self.d3), ("d4", self.d4), ("d5", self.d5)] {
            if !v.is_finite() {
                return Err(ParameterError::new(key, "must be a finite number"));
            }
        }
        positive("reference_strain_rate", self.reference_strain_rate)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::Local;

    /// 4340 steel (Johnson and Cook 1985, Table 2).
    fn steel_4340() -> JohnsonCookDamage {
        JohnsonCookDamage { d1: 0.05, d2: 3.44, d3: -2.12, d4: 0.002, d5: 0.61, reference_strain_rate: 1.0 }
    }

    fn damage_after(model: &JohnsonCookDamage, s: &Tensor, pressure: Real, d_eps: Real, d0: Real) -> Real {
        let variables = [Variable::Damage];
        let mut row = [d0];
        let mut point = Point { density: 7830.0, pressure, internal: Local::new(&variables, &mut row) };
        let flow = Flow { plastic_increment: d_eps, homologous_temperature: 0.0 };
        let site = Site { smoothing_length: 1e-3, wave_speed: 5e3, shear_modulus: 8e10 };
        model.update(s, &mut point, &flow, &site, 1e-6);
        row[0]
    }

    /// The failure strain by hand at its reference point (no triaxiality, reference rate, room
    /// temperature): `D1 + D2`.
    #[test]
    fn the_failure_strain_by_hand() {
        let m = steel_4340();
        assert!((m.failure_strain(0.0, 1.0, 0.0) - 3.49).abs() < 1e-14);
        assert_eq!(m.failure_strain(0.0, 0.01, 0.0), m.failure_strain(0.0, 1.0, 0.0));
        let hand = (0.05 + 3.44 * (-2.12f64 * 0.5).exp()) * (1.0 + 0.002 * 1e3f64.ln()) * (1.0 + 0.61 * 0.3);
        assert!((m.failure_strain(0.5, 1e3, 0.3) / hand - 1.0).abs() < 1e-15);
    }

    /// The literature's sign of D3: in tension (p < 0, triaxiality > 0) a particle fails sooner
    /// than at the same plastic strain in compression.
    #[test]
    fn tension_fails_sooner_than_compression() {
        let m = steel_4340();
        let s = Tensor::from_diagonal(&nalgebra::Vector3::new(2e8, -1e8, -1e8));
        let tension = damage_after(&m, &s, -3e8, 0.01, 0.0);
        let compression = damage_after(&m, &s, 3e8, 0.01, 0.0);
        assert!(tension > 2.0 * compression, "{tension} {compression}");
        let sigma_vm = von_mises(&s);
        assert!((tension - 0.01 / m.failure_strain(3e8 / sigma_vm, 1e4, 0.0)).abs() < 1e-15);
    }

    /// The triaxiality is a ratio of stresses, `-p / sigma_vm`: the same state in pascals and in
    /// megabars (every stress times 1e-11) damages alike. (A peer's failure branch compares
    /// `-p < T_crit / sigma_vm`, which mixes a stress with an inverse stress, so its branch
    /// changes with the unit of stress.)
    #[test]
    fn the_triaxiality_is_a_ratio_of_stresses() {
        let m = steel_4340();
        let s = Tensor::from_diagonal(&nalgebra::Vector3::new(2e8, -1e8, -1e8));
        for p in [-3e8, -1e8, 0.0, 2e8] {
            let si = damage_after(&m, &s, p, 0.01, 0.0);
            let mbar = damage_after(&m, &(s * 1e-11), p * 1e-11, 0.01, 0.0);
            assert!((si - mbar).abs() < 1e-12 * si, "p {p}: {si} in Pa, {mbar} in Mbar");
        }
    }

    /// Damage is capped at 1, does not grow without plastic flow, and a failure strain that is
    /// not positive fails the particle at once.
    #[test]
    fn damage_at_its_edges() {
        let m = steel_4340();
        let s = Tensor::from_diagonal(&nalgebra::Vector3::new(2e8, -1e8, -1e8));
        assert_eq!(damage_after(&m, &s, -3e8, 10.0, 0.5), 1.0);
        assert_eq!(damage_after(&m, &s, -3e8, 0.0, 0.5), 0.5);
        let brittle = JohnsonCookDamage { d1: -1.0, d2: 0.0, ..m };
        assert_eq!(damage_after(&brittle, &s, 0.0, 1e-9, 0.0), 1.0);
    }
}
