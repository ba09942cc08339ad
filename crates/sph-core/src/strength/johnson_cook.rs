//! Johnson-Cook strength: a von Mises yield stress that hardens with plastic strain and strain
//! rate and softens with temperature,
//!
//! `sigma_y = (A + B eps_p^n) (1 + C ln max(rate / rate0, 1)) (1 - T*^m)`,
//! `T* = (T - T_room) / (T_melt - T_room)` clamped to [0, 1],
//!
//! by radial return: an elastic Jaumann trial deviator, and where its von Mises stress exceeds
//! the yield stress at no flow, the plastic increment `d` with
//! `sigma_trial - 3 G d = sigma_y(eps_p + d, d / dt, T)`, the rate being the increment's own
//! (the "equivalent plastic strain rate from the radial return"). The left side falls and the
//! right one rises with `d`, so the root in `(0, sigma_trial / 3G)` is unique; it is found by
//! Newton's method on the analytic slope, kept inside a shrinking bracket (the slopes of the
//! rate term, `C / d`, and of the hardening at `eps_p = 0` are unbounded at `d -> 0`). The deviator is then scaled by `sigma_y / sigma_trial` (the ratio itself: one peer
//! code scales by its square).
//!
//! Temperature is a per-particle variable: plastic work heats the particle by
//! `rho c_p dT = beta sigma_y d` with the Taylor-Quinney fraction `beta` (0.9 by default), and the
//! temperature of the start of the step softens the step. The shock and compression heating of
//! the equation of state is not in `T` (a documented choice, as in the adiabatic references of
//! the Taylor bar: the heat of plastic work dominates in the metals this model is for). No
//! energy is moved by the temperature: the plastic work is already in the internal energy
//! through the deviatoric power; `T` says how much of it is heat. A melted particle (`T* = 1`)
//! has no strength.
//!
//! # References
//! - Johnson G R, Cook W H, A constitutive model and data for metals subjected to large strains,
//!   high strain rates and high temperatures, *7th Int. Symp. Ballistics* (1983) 541-547.
//! - Taylor G I, Quinney H, The latent energy remaining in a metal after cold working,
//!   *Proc. R. Soc. A* 143 (1934) 307-326.

use serde::{Deserialize, Serialize};

use super::{von_mises, Flow, Point, StrengthModel, Tensor};
use crate::parameters::{non_negative, positive, Check, ParameterError};
use crate::strength::hypoelastic::jaumann_rate;
use crate::types::Real;
use crate::variables::Variable;

/// The most iterations of the return's root search; Newton's steps inside the bracket
/// converge in 3 to 6.
const MAX_RETURN_ITERATIONS: usize = 60;

fn default_reference_strain_rate() -> Real {
    1.0
}

fn default_taylor_quinney() -> Real {
    0.9
}

/// The Johnson-Cook constants and the thermal ones its temperature needs.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct JohnsonCook {
    /// Young's modulus `E`.
    pub youngs_modulus: Real,
    /// Poisson's ratio `nu`, in (-1, 0.5).
    pub poisson_ratio: Real,
    /// `A`: the yield stress at no plastic strain.
    pub a: Real,
    /// `B`: the strain-hardening modulus.
    pub b: Real,
    /// `n`: the strain-hardening exponent.
    pub n: Real,
    /// `C`: the strain-rate coefficient.
    pub c: Real,
    /// `m`: the thermal-softening exponent.
    pub m: Real,
    /// The reference strain rate `rate0` (1/time; default 1).
    #[serde(default = "default_reference_strain_rate")]
    pub reference_strain_rate: Real,
    /// `T_room`: the temperature below which there is no softening.
    pub room_temperature: Real,
    /// `T_melt`: the temperature at which the strength vanishes.
    pub melt_temperature: Real,
    /// The temperature a particle starts at (default: `room_temperature`).
    #[serde(default)]
    pub initial_temperature: Option<Real>,
    /// Specific heat `c_p` (energy / mass / temperature).
    pub specific_heat: Real,
    /// The Taylor-Quinney fraction `beta` of the plastic work that becomes heat (default 0.9).
    #[serde(default = "default_taylor_quinney")]
    pub taylor_quinney: Real,
}

impl JohnsonCook {
    /// The shear modulus `G = E / (2 (1 + nu))`.
    #[inline]
    pub fn shear(&self) -> Real {
        self.youngs_modulus / (2.0 * (1.0 + self.poisson_ratio))
    }

    /// The homologous temperature `T*` of `temperature`, clamped to [0, 1].
    #[inline]
    pub fn homologous(&self, temperature: Real) -> Real {
        ((temperature - self.room_temperature) / (self.melt_temperature - self.room_temperature)).clamp(0.0, 1.0)
    }

    /// The yield stress at plastic strain `eps_p`, plastic strain rate `rate` and homologous
    /// temperature `t_star`.
    #[inline]
    pub fn yield_stress(&self, eps_p: Real, rate: Real, t_star: Real) -> Real {
        let hardening = self.a + self.b * eps_p.max(0.0).powf(self.n);
        let rate = 1.0 + self.c * (rate / self.reference_strain_rate).max(1.0).ln();
        hardening * rate * self.softening(t_star)
    }

    /// `1 - T*^m` (zero at and above melt).
    #[inline]
    fn softening(&self, t_star: Real) -> Real {
        if t_star >= 1.0 {
            0.0
        } else {
            1.0 - t_star.powf(self.m)
        }
    }

    /// The residual `trial - 3 G d - sigma_y(eps_p + d, d / dt)` of the return and its slope in
    /// `d` (one `powf` and one `ln`).
    #[inline]
    fn residual(&self, trial: Real, eps_p: Real, softening: Real, dt: Real, d: Real) -> (Real, Real) {
        let strain = eps_p + d;
        let power = strain.powf(self.n);
        let hardening = self.a + self.b * power;
        let hardening_slope = if strain > 0.0 { self.b * self.n * power / strain } else { Real::INFINITY };
        let ratio = d / (dt * self.reference_strain_rate);
        let (rate, rate_slope) = if ratio > 1.0 { (1.0 + self.c * ratio.ln(), self.c / d) } else { (1.0, 0.0) };
        let three_g = 3.0 * self.shear();
        let value = trial - three_g * d - hardening * rate * softening;
        let slope = -three_g - softening * (hardening_slope * rate + hardening * rate_slope);
        (value, slope)
    }

    /// The plastic increment `d` of a trial von Mises stress `trial` above the yield stress:
    /// the root of the residual (see the module's doc), by Newton's steps kept inside the
    /// bracket that the residual's sign narrows (bisection where a step would leave it).
    fn return_increment(&self, trial: Real, eps_p: Real, t_star: Real, dt: Real) -> Real {
        let softening = self.softening(t_star);
        let (mut low, mut high) = (0.0, trial / (3.0 * self.shear()));
        let mut d = 0.5 * high;
        for _ in 0..MAX_RETURN_ITERATIONS {
            let (r, slope) = self.residual(trial, eps_p, softening, dt, d);
            if r > 0.0 {
                low = d;
            } else {
                high = d;
            }
            let newton = d - r / slope;
            let next = if newton > low && newton < high { newton } else { 0.5 * (low + high) };
            if (next - d).abs() <= 1e-13 * next.abs() || high - low <= 1e-15 * high {
                return next;
            }
            d = next;
        }
        d
    }
}

impl StrengthModel for JohnsonCook {
    #[inline]
    fn shear_modulus(&self) -> Real {
        self.shear()
    }

    fn variables(&self) -> &'static [Variable] {
        &[Variable::PlasticStrain, Variable::Temperature]
    }

    fn initial(&self, variable: Variable) -> Real {
        match variable {
            Variable::Temperature => self.initial_temperature.unwrap_or(self.room_temperature),
            _ => 0.0,
        }
    }

    fn update(&self, s: &Tensor, point: &mut Point<'_>, l: &Tensor, dt: Real) -> (Tensor, Flow) {
        let eps_p = point.internal.get(Variable::PlasticStrain);
        let temperature = point.internal.get(Variable::Temperature);
        let t_star = self.homologous(temperature);
        let mut flow = Flow { plastic_increment: 0.0, homologous_temperature: t_star };
        if t_star >= 1.0 {
            return (Tensor::zeros(), flow);
        }
        let trial = s + jaumann_rate(self.shear(), s, l) * dt;
        let equivalent = von_mises(&trial);
        if equivalent <= self.yield_stress(eps_p, 0.0, t_star) {
            return (trial, flow);
        }
        let d = self.return_increment(equivalent, eps_p, t_star, dt);
        let flow_stress = self.yield_stress(eps_p + d, d / dt, t_star);
        point.internal.set(Variable::PlasticStrain, eps_p + d);
        let heating = self.taylor_quinney * flow_stress * d / (point.density * self.specific_heat);
        point.internal.set(Variable::Temperature, temperature + heating);
        flow.plastic_increment = d;
        (trial * (flow_stress / equivalent), flow)
    }
}

impl Check for JohnsonCook {
    fn check(&self) -> Result<(), ParameterError> {
        positive("youngs_modulus", self.youngs_modulus)?;
        let nu = self.poisson_ratio;
        if !(nu > -1.0 && nu < 0.5) {
            return Err(ParameterError::new("poisson_ratio", format!("must be in (-1, 0.5), not {nu}")));
        }
        positive("a", self.a)?;
        non_negative("b", self.b)?;
        positive("n", self.n)?;
        non_negative("c", self.c)?;
        positive("m", self.m)?;
        positive("reference_strain_rate", self.reference_strain_rate)?;
        positive("specific_heat", self.specific_heat)?;
        if !(self.room_temperature.is_finite() && self.melt_temperature > self.room_temperature) {
            return Err(ParameterError::new("melt_temperature", "must be a number above room_temperature"));
        }
        if let Some(t) = self.initial_temperature {
            if !t.is_finite() {
                return Err(ParameterError::new("initial_temperature", "must be a finite number"));
            }
        }
        if !(0.0..=1.0).contains(&self.taylor_quinney) {
            return Err(ParameterError::new("taylor_quinney", "must be in [0, 1]"));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::Local;

    /// 42CrMo4 steel of the Johnson-Cook Taylor bar (SI, kelvin).
    fn steel() -> JohnsonCook {
        JohnsonCook {
            youngs_modulus: 206.9e9,
            poisson_ratio: 0.3,
            a: 806e6,
            b: 614e6,
            n: 0.168,
            c: 0.0089,
            m: 1.1,
            reference_strain_rate: 1.0,
            room_temperature: 293.15,
            melt_temperature: 1813.15,
            initial_temperature: None,
            specific_heat: 460.0,
            taylor_quinney: 0.9,
        }
    }

    /// Uniaxial-strain rate `rate` along x for one step of `dt` from `s`, with row `row`
    /// (plastic strain, temperature).
    fn step(model: &JohnsonCook, s: &Tensor, row: &mut [Real; 2], rate: Real, dt: Real) -> (Tensor, Flow) {
        let variables = [Variable::PlasticStrain, Variable::Temperature];
        let mut point = Point { density: 7830.0, pressure: 0.0, internal: Local::new(&variables, row) };
        let mut l = Tensor::zeros();
        l[(0, 0)] = rate;
        model.update(s, &mut point, &l, dt)
    }

    /// The formula at its edges: no softening at or below room temperature, none left at and
    /// above melt, no rate hardening below the reference rate.
    #[test]
    fn the_yield_stress_at_its_edges() {
        let m = steel();
        assert_eq!(m.yield_stress(0.0, 0.0, 0.0), 806e6);
        assert_eq!(m.homologous(200.0), 0.0);
        assert_eq!(m.homologous(2000.0), 1.0);
        assert_eq!(m.yield_stress(0.5, 0.0, 1.0), 0.0);
        assert_eq!(m.yield_stress(0.1, 0.5, 0.0), m.yield_stress(0.1, 1.0, 0.0));
        let hand = (806e6 + 614e6 * 0.2f64.powf(0.168)) * (1.0 + 0.0089 * 1e4f64.ln()) * (1.0 - 0.25f64.powf(1.1));
        assert!((m.yield_stress(0.2, 1e4, 0.25) / hand - 1.0).abs() < 1e-15);
    }

    /// Softening acts between room and melt: at half way the stress is `1 - 0.5^m` of the cold
    /// one (a peer caps `T - T_room` at 1 K before dividing, which turns softening off: here a
    /// particle at 400 K must be measurably softer than at room temperature).
    #[test]
    fn temperature_softens() {
        let m = steel();
        let cold = m.yield_stress(0.1, 1.0, m.homologous(293.15));
        let warm = m.yield_stress(0.1, 1.0, m.homologous(400.0));
        let t_star: Real = (400.0 - 293.15) / 1520.0;
        assert!((warm / cold - (1.0 - t_star.powf(1.1))).abs() < 1e-14, "{}", warm / cold);
        assert!(warm < 0.95 * cold);
    }

    /// The radial return puts the stress on the yield surface at the rate of its own increment,
    /// with the plastic strain and the heat of that increment: von Mises of the result equals
    /// `sigma_y(eps_p + d, d / dt, T*)` to round-off (scaling by the squared ratio, a peer's bug,
    /// misses it by the ratio itself), and `rho c_p dT = beta sigma_y d`.
    #[test]
    fn the_return_lands_on_the_rate_dependent_yield_surface() {
        let m = steel();
        let (rate, dt) = (1e4, 1e-7);
        let mut row = [0.0, 293.15];
        let mut s = Tensor::zeros();
        let mut flow = Flow::default();
        for _ in 0..40 {
            (s, flow) = step(&m, &s, &mut row, rate, dt);
        }
        let d = flow.plastic_increment;
        assert!(d > 0.0, "the bar yields within 40 steps of 1e-7 at 1e4 /s");
        let on = m.yield_stress(row[0], d / dt, flow.homologous_temperature);
        assert!((von_mises(&s) / on - 1.0).abs() < 1e-12, "{} {on}", von_mises(&s));
        // In uniaxial strain the plastic strain rate approaches the imposed 2/3 of the rate.
        assert!((d / dt / (2.0 / 3.0 * rate) - 1.0).abs() < 0.05, "{}", d / dt);
        assert!(row[1] > 293.15);
    }

    /// The heat of the plastic work: over a loading, `rho c_p (T - T0)` equals `beta` times the
    /// sum of `sigma_y d` to round-off, and with `beta = 0` the temperature stays put.
    #[test]
    fn plastic_work_heats() {
        let mut m = steel();
        let (rate, dt) = (1e3, 1e-6);
        let (mut row, mut s, mut work) = ([0.0, 293.15], Tensor::zeros(), 0.0);
        for _ in 0..500 {
            let before = row;
            let (next, flow) = step(&m, &s, &mut row, rate, dt);
            let d = flow.plastic_increment;
            work += m.yield_stress(before[0] + d, d / dt, flow.homologous_temperature) * d;
            s = next;
        }
        let heat = 7830.0 * m.specific_heat * (row[1] - 293.15);
        assert!((heat / (0.9 * work) - 1.0).abs() < 1e-12, "{heat} {work}");
        m.taylor_quinney = 0.0;
        let mut cold = [0.0, 293.15];
        step(&m, &Tensor::zeros(), &mut cold, 1e5, 1e-5);
        assert_eq!(cold[1], 293.15);
        assert!(cold[0] > 0.0);
    }

    /// A melted particle has no strength and no further flow.
    #[test]
    fn a_melted_particle_has_no_strength() {
        let m = steel();
        let mut row = [0.3, 1900.0];
        let s = Tensor::from_diagonal(&nalgebra::Vector3::new(2e8, -1e8, -1e8));
        let (s, flow) = step(&m, &s, &mut row, 1e3, 1e-6);
        assert_eq!(s, Tensor::zeros());
        assert_eq!((flow.plastic_increment, flow.homologous_temperature), (0.0, 1.0));
        assert_eq!(row, [0.3, 1900.0]);
    }
}
