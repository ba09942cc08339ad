//! Tensile fracture after Grady and Kipp (1980) as Benz and Asphaug (1994, 1995) put it into
//! SPH: a brittle solid holds flaws whose activation strains follow Weibull's law, the number of
//! flaws per unit volume active at tensile strain `eps` being `n(eps) = k eps^m`; an active
//! flaw grows a crack at the speed `c_g` (a fraction of the longitudinal wave speed `c_l`,
//! 0.4 by default), and the damage of a particle of size `R_s` grows as
//!
//! `d D^(1/3) / dt = n_act^(1/3) c_g / R_s`,
//!
//! with `n_act` its active flaws, `D` capped at `n_act / n_flaws` (a particle with some of its
//! flaws active is only that fraction broken) and at 1. `R_s` is the smoothing length.
//!
//! **The flaws.** Each particle has `n_flaws` flaws (`flaws_per_particle`). Their activation
//! strains are the first `n_flaws` points of a Poisson process in the particle's Weibull count
//! `u = k V eps^m` (`V` the particle's volume at set-up): `u_1, u_2 - u_1, ...` independent
//! exponential draws, so `eps_j = (u_j / (k V))^(1/m)`, `u_j` being `j` on average: Benz and
//! Asphaug's thresholds `(j / (k V))^(1/m)`, and the number of flaws of the body active at
//! `eps` is Weibull's `k V_body eps^m` in distribution. The first draw comes from the project's
//! seeded generator ([`crate::random`]) with the particle's id as its stream, so the flaws are
//! the same on any number of threads or ranks and in any storage order; each later one from a
//! hash of the threshold before it, so a particle keeps only its active count, its next
//! threshold and `k V` (three numbers, restart fields), never a list of flaws.
//!
//! **The local strain** is Benz and Asphaug's: the largest principal stress of the stress that
//! acts, `sigma = (1 - D) S - p I` (`p` the acting pressure, tension already scaled), over the
//! damaged Young's modulus, `eps = sigma_1 / ((1 - D) E)`, with `E = 9 K G / (3 K + G)` from
//! the particle's bulk and shear moduli. The principal stress rather than the pressure, because
//! in uniaxial strain (a plate, a spall) the stress that opens a crack is `sigma_xx = -p +
//! S_xx`, not `-p`: the pressure-based form `-p / ((1 - D) K)` misses the deviator's part (a
//! third of the tension in a yielded metal). A particle activates every flaw whose threshold
//! the strain passes; the flaws it has activated stay active, and its cracks grow while it is
//! in tension (`eps > 0`) and stop in compression. (miluphcuda counts only the flaws below the
//! current strain and grows `D^(1/DIM)` at `n_act c_g / h`; Spheral grows a tensor damage.)
//!
//! The volume is that of the case's units; in 1D and 2D it is per unit cross-section (area or
//! length), so `k` there is per that unit too.
//!
//! # References
//! - Grady D E, Kipp M E, Continuum modelling of explosive fracture in oil shale, *Int. J. Rock
//!   Mech. Min. Sci. Geomech. Abstr.* 17 (1980) 147-157.
//! - Benz W, Asphaug E, Impact simulations with fracture. I. Method and tests, *Icarus* 107
//!   (1994) 98-116.
//! - Benz W, Asphaug E, Simulations of brittle solids using smooth particle hydrodynamics,
//!   *Comput. Phys. Commun.* 87 (1995) 253-265.

use serde::{Deserialize, Serialize};

use super::{DamageModel, Origin, Site};
use crate::parameters::{positive, Check, ParameterError};
use crate::random::SplitMix64;
use crate::strength::{Flow, Point, Tensor};
use crate::types::Real;
use crate::variables::Variable;

fn default_crack_speed_fraction() -> Real {
    0.4
}

fn default_flaws_per_particle() -> u32 {
    10
}

/// Mixed into the seed so that the flaws' streams differ from the lattice jitter's under the
/// same seed.
const FLAW_STREAMS: u64 = 0x6772_6164_795f_6b69;

/// The most flaws a particle may have.
const MAX_FLAWS_PER_PARTICLE: u32 = 1000;

/// The Grady-Kipp parameters: Weibull's `k` and `m`, the crack speed, the flaws per particle
/// and the seed of their draw.
#[derive(Clone, Copy, Debug, PartialEq, Deserialize, Serialize)]
#[serde(deny_unknown_fields)]
pub struct GradyKipp {
    /// Weibull's `k`: flaws per unit volume active at unit strain (`n = k eps^m`).
    pub weibull_k: Real,
    /// Weibull's exponent `m`.
    pub weibull_m: Real,
    /// The crack speed as a fraction of the longitudinal wave speed (default 0.4).
    #[serde(default = "default_crack_speed_fraction")]
    pub crack_speed_fraction: Real,
    /// The flaws each particle has (default 10).
    #[serde(default = "default_flaws_per_particle")]
    pub flaws_per_particle: u32,
    /// The seed of the flaws' draw (default 0).
    #[serde(default)]
    pub seed: u64,
}

/// Variables the model keeps per particle.
const VARIABLES: &[Variable] =
    &[Variable::Damage, Variable::ActiveFlaws, Variable::FlawStrain, Variable::WeibullCount];

/// An exponential draw (mean 1) from a uniform one in `[0, 1)`.
#[inline]
fn exponential(uniform: Real) -> Real {
    -(1.0 - uniform).ln()
}

impl GradyKipp {
    /// The activation strain of the weakest flaw of the particle `origin`, and its Weibull count
    /// `k V`.
    pub fn first_flaw(&self, origin: &Origin) -> (Real, Real) {
        let count = self.weibull_k * origin.volume;
        let u = exponential(SplitMix64::new(self.seed ^ FLAW_STREAMS, origin.id).uniform());
        ((u / count).powf(1.0 / self.weibull_m), count)
    }

    /// The activation strain of flaw `j + 1` (counting from 1) after flaw `j`'s, `eps`, of a
    /// particle with Weibull count `count`: `u_{j+1} = u_j + E`, the exponential draw `E` from
    /// a hash of `eps` and `j`.
    pub fn next_flaw(&self, eps: Real, j: u32, count: Real) -> Real {
        let mut draw = SplitMix64(eps.to_bits() ^ u64::from(j).wrapping_mul(0x9E37_79B9_7F4A_7C15));
        let u = count * eps.powf(self.weibull_m) + exponential(draw.uniform());
        (u / count).powf(1.0 / self.weibull_m)
    }

    /// Young's modulus `9 K G / (3 K + G)` at density `rho` from the site's wave speed and shear
    /// modulus (`K = rho c_l^2 - 4 G / 3`).
    #[inline]
    pub fn youngs_modulus(rho: Real, site: &Site) -> Real {
        let g = site.shear_modulus;
        let k = rho * site.wave_speed * site.wave_speed - 4.0 / 3.0 * g;
        9.0 * k * g / (3.0 * k + g)
    }
}

/// The largest eigenvalue of the symmetric `sigma`.
#[inline]
fn largest_principal(sigma: &Tensor) -> Real {
    sigma.symmetric_eigenvalues().max()
}

impl DamageModel for GradyKipp {
    fn variables(&self) -> &'static [Variable] {
        VARIABLES
    }

    fn initial(&self, variable: Variable, origin: &Origin) -> Real {
        match variable {
            Variable::FlawStrain => self.first_flaw(origin).0,
            Variable::WeibullCount => self.first_flaw(origin).1,
            _ => 0.0,
        }
    }

    fn update(&self, s: &Tensor, point: &mut Point<'_>, _flow: &Flow, site: &Site, dt: Real) {
        let d = point.internal.get(Variable::Damage);
        if d >= 1.0 {
            return;
        }
        let young = Self::youngs_modulus(point.density, site);
        if !(young > 0.0) {
            return;
        }
        // The stress that acts, and a bound on its largest principal value that spares the
        // eigenvalues where the particle is compressed or below its next flaw.
        let s_acting = s * (1.0 - d);
        let bound = -point.pressure + (2.0 / 3.0 * s_acting.norm_squared()).sqrt();
        let scale = (1.0 - d) * young;
        let n_flaws = Real::from(self.flaws_per_particle);
        let mut active = point.internal.get(Variable::ActiveFlaws);
        let mut next = point.internal.get(Variable::FlawStrain);
        if bound <= 0.0 || (active == 0.0 && bound <= next * scale) {
            return;
        }
        let strain = largest_principal(&(s_acting - Tensor::identity() * point.pressure)) / scale;
        if strain <= 0.0 {
            return;
        }
        let count = point.internal.get(Variable::WeibullCount);
        while active < n_flaws && strain > next {
            active += 1.0;
            if active < n_flaws {
                next = self.next_flaw(next, active as u32, count);
            }
        }
        point.internal.set(Variable::ActiveFlaws, active);
        point.internal.set(Variable::FlawStrain, next);
        if active == 0.0 {
            return;
        }
        let growth = active.cbrt() * self.crack_speed_fraction * site.wave_speed / site.smoothing_length;
        let root = d.cbrt() + growth * dt;
        let grown = (root * root * root).min(active / n_flaws);
        point.internal.set(Variable::Damage, grown.max(d).min(1.0));
    }
}

impl Check for GradyKipp {
    fn check(&self) -> Result<(), ParameterError> {
        positive("weibull_k", self.weibull_k)?;
        positive("weibull_m", self.weibull_m)?;
        let c = self.crack_speed_fraction;
        if !(c > 0.0 && c <= 1.0) {
            return Err(ParameterError::new(
                "crack_speed_fraction",
                format!("must be in (0, 1] (a fraction of the longitudinal wave speed), not {c}"),
            ));
        }
        let n = self.flaws_per_particle;
        if !(1..=MAX_FLAWS_PER_PARTICLE).contains(&n) {
            return Err(ParameterError::new(
                "flaws_per_particle",
                format!("must be from 1 to {MAX_FLAWS_PER_PARTICLE}, not {n}"),
            ));
        }
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::variables::Local;

    /// A basalt-like rock in SI units (Benz and Asphaug 1994: k 4e35 /m^3 at m 9 for basalt;
    /// here a smaller k so that strains are of order 1e-3 at millimetre particles).
    fn rock() -> GradyKipp {
        GradyKipp { weibull_k: 1e27, weibull_m: 9.0, crack_speed_fraction: 0.4, flaws_per_particle: 10, seed: 7 }
    }

    /// G 20 GPa, c_l 6 km/s at 2700 kg/m^3, h 1 mm.
    const SITE: Site = Site { smoothing_length: 1e-3, wave_speed: 6e3, shear_modulus: 2e10 };
    const RHO: Real = 2700.0;

    fn young() -> Real {
        GradyKipp::youngs_modulus(RHO, &SITE)
    }

    /// A row of the model's variables: damage, active flaws, next threshold, `k V`.
    fn row_of(model: &GradyKipp, id: usize, volume: Real) -> [Real; 4] {
        let origin = Origin { id, volume };
        let mut row = [0.0; 4];
        for (k, &v) in VARIABLES.iter().enumerate() {
            row[k] = model.initial(v, &origin);
        }
        row
    }

    /// One update under a uniaxial tensile stress `sigma_xx = tension` (pressure `-tension /
    /// 3`, deviator `(2, -1, -1) tension / 3`), undamaged stress given.
    fn pull(model: &GradyKipp, row: &mut [Real; 4], tension: Real, dt: Real) {
        let d = row[0];
        let s = Tensor::from_diagonal(&nalgebra::Vector3::new(2.0, -1.0, -1.0)) * (tension / 3.0);
        // The acting pressure: tension scaled by 1 - D, as the scheme stores it.
        let pressure = -tension / 3.0 * (1.0 - d);
        let mut point = Point { density: RHO, pressure, internal: Local::new(VARIABLES, row) };
        model.update(&s, &mut point, &Flow::default(), &SITE, dt);
    }

    /// Young's modulus by hand: K = rho c^2 - 4G/3 = 97.2e9 - 26.667e9 = 70.533e9;
    /// E = 9 K G / (3 K + G) = 9 * 70.533e9 * 2e10 / (211.6e9 + 2e10) = 12.696e21 / 231.6e9
    /// = 54.819e9.
    #[test]
    fn youngs_modulus_by_hand() {
        let k = 2700.0 * 36e6 - 4.0 / 3.0 * 2e10;
        assert!((young() - 9.0 * k * 2e10 / (3.0 * k + 2e10)).abs() < 1e-3);
        assert!((young() / 54.819e9 - 1.0).abs() < 1e-4, "{}", young());
    }

    /// Below the weakest flaw nothing happens; just above it one flaw activates and the damage
    /// grows by exactly `(1^(1/3) c_g / h dt)^3`, capped at 1 / n_flaws.
    #[test]
    fn the_first_flaw_activates_at_its_threshold() {
        let m = rock();
        let mut row = row_of(&m, 3, 1e-9);
        let (eps_1, count) = (row[2], row[3]);
        assert_eq!(count, 1e27 * 1e-9);
        assert!(eps_1 > 0.0 && eps_1.is_finite());
        // Strain eps = sigma_xx / E (D = 0): just below the threshold.
        pull(&m, &mut row, 0.999 * eps_1 * young(), 1e-9);
        assert_eq!(row[..2], [0.0, 0.0]);
        assert_eq!(row[2], eps_1);
        let dt = 1e-9;
        pull(&m, &mut row, 1.001 * eps_1 * young(), dt);
        assert_eq!(row[1], 1.0);
        assert!(row[2] > eps_1, "the next threshold lies above the first");
        let grown = (0.4 * 6e3 / 1e-3 * dt).powi(3);
        assert!((row[0] / grown - 1.0).abs() < 1e-12, "{} {grown}", row[0]);
        // Long enough, the damage stops at the fraction its active flaws allow.
        pull(&m, &mut row, 1.001 * eps_1 * young(), 1.0);
        assert_eq!(row[0], 0.1);
    }

    /// The local strain is the acting stress over the damaged modulus, `(1 - D) sigma / ((1 - D)
    /// E)`: at D = 0.5 the undamaged stress `E eps_2` still activates the second flaw, just as
    /// at D = 0 (over the undamaged modulus it would need twice the stress).
    #[test]
    fn the_strain_of_a_damaged_particle() {
        let m = rock();
        let mut row = row_of(&m, 3, 1e-9);
        let eps_1 = row[2];
        pull(&m, &mut row, 1.001 * eps_1 * young(), 1e-12);
        assert_eq!(row[1], 1.0);
        let eps_2 = row[2];
        row[0] = 0.05;
        pull(&m, &mut row, 0.999 * eps_2 * young(), 1e-12);
        assert_eq!(row[1], 1.0);
        // In tension, the one active flaw's crack grew: D^(1/3) by c_g / h dt.
        let d1 = (0.05f64.cbrt() + 2.4e6 * 1e-12).powi(3);
        assert!((row[0] - d1).abs() < 1e-14, "{} {d1}", row[0]);
        pull(&m, &mut row, 1.001 * eps_2 * young(), 1e-12);
        assert_eq!(row[1], 2.0);
        // Then at the rate of two flaws.
        let d2 = (d1.cbrt() + 2.0f64.cbrt() * 2.4e6 * 1e-12).powi(3);
        assert!((row[0] - d2).abs() < 1e-14, "{} {d2}", row[0]);
    }

    /// Compression never activates a flaw or grows a crack, even with flaws active.
    #[test]
    fn compression_grows_nothing() {
        let m = rock();
        let mut row = row_of(&m, 0, 1e-9);
        pull(&m, &mut row, -1e10, 1e-6);
        assert_eq!(row[..2], [0.0, 0.0]);
        row[1] = 3.0;
        pull(&m, &mut row, -1e6, 1e-6);
        assert_eq!(row[0], 0.0);
    }

    /// A strain past every threshold activates all flaws; the damage then grows to 1 and a
    /// failed particle (D = 1) is left as it is.
    #[test]
    fn damage_at_one() {
        let m = rock();
        let mut row = row_of(&m, 11, 1e-9);
        pull(&m, &mut row, 1e3 * young(), 1e-9);
        assert_eq!(row[1], 10.0);
        // n^(1/3) c_g / h dt with n = 10 over 1e-9 s: D = (10^(1/3) 2.4e6 1e-9)^3.
        let expected = 10.0 * (2.4e6f64 * 1e-9).powi(3);
        assert!((row[0] / expected - 1.0).abs() < 1e-12);
        pull(&m, &mut row, 1e3 * young(), 1.0);
        assert_eq!(row[0], 1.0);
        let before = row;
        pull(&m, &mut row, 1e3 * young(), 1.0);
        assert_eq!(row, before);
    }

    /// A particle of one flaw is broken by its first activation to D = 1 (the cap n / n_flaws
    /// is 1), never to more.
    #[test]
    fn one_flaw_per_particle() {
        let m = GradyKipp { flaws_per_particle: 1, ..rock() };
        let mut row = row_of(&m, 5, 1e-9);
        let eps_1 = row[2];
        pull(&m, &mut row, 2.0 * eps_1 * young(), 1.0);
        assert_eq!((row[0], row[1], row[2]), (1.0, 1.0, eps_1));
    }

    /// Weibull's count for a known volume: over N particles of volume V, the flaws active at
    /// strain eps number k V N eps^m on average (each particle's count is Poisson with mean
    /// k V eps^m, truncated at n_flaws = 1000, which does not bind here), and the fraction of
    /// particles with a flaw active is 1 - exp(-k V eps^m). Tolerances: 4 standard deviations
    /// of the sums over 20,000 particles.
    #[test]
    fn the_weibull_count_for_a_known_volume() {
        let m = GradyKipp { flaws_per_particle: 1000, ..rock() };
        let (n, volume) = (20_000, 2e-9);
        let count = m.weibull_k * volume;
        for mean in [0.5, 3.0] {
            let eps = (mean / count).powf(1.0 / m.weibull_m);
            let (mut flaws, mut broken) = (0usize, 0usize);
            for id in 0..n {
                let (mut next, kv) = m.first_flaw(&Origin { id, volume });
                assert_eq!(kv, count);
                broken += usize::from(next < eps);
                let mut j = 0;
                while next < eps {
                    j += 1;
                    flaws += 1;
                    next = m.next_flaw(next, j, kv);
                }
            }
            let expected = mean * n as Real;
            assert!((flaws as Real - expected).abs() < 4.0 * expected.sqrt(), "{flaws} against {expected}");
            let p = 1.0 - (-mean).exp();
            let sigma = (n as Real * p * (1.0 - p)).sqrt();
            assert!((broken as Real - p * n as Real).abs() < 4.0 * sigma, "{broken} against {}", p * n as Real);
        }
    }

    /// The draw depends on the particle's id and volume only: the same particles listed in
    /// another order get the same flaws, id by id; another seed gives others.
    #[test]
    fn the_flaws_follow_the_id_not_the_order() {
        let m = rock();
        let ids: Vec<usize> = (0..500).collect();
        let forward: Vec<[Real; 4]> = ids.iter().map(|&id| row_of(&m, id, 1e-9)).collect();
        let mut permuted: Vec<usize> = ids.iter().map(|&i| (i * 7919) % 500).collect();
        permuted.reverse();
        for &id in &permuted {
            assert_eq!(row_of(&m, id, 1e-9), forward[id]);
        }
        // No two particles share their weakest flaw.
        let mut weakest: Vec<Real> = forward.iter().map(|r| r[2]).collect();
        weakest.sort_by(Real::total_cmp);
        assert!(weakest.windows(2).all(|w| w[0] < w[1]));
        let other = GradyKipp { seed: 8, ..m };
        assert_ne!(row_of(&other, 3, 1e-9), forward[3]);
    }

    /// Each parameter out of range names its key.
    #[test]
    fn bad_parameters_name_their_key() {
        let m = rock();
        let key = |g: GradyKipp| g.check().unwrap_err().key;
        assert!(m.check().is_ok());
        assert_eq!(key(GradyKipp { weibull_k: 0.0, ..m }), "weibull_k");
        assert_eq!(key(GradyKipp { weibull_m: -1.0, ..m }), "weibull_m");
        assert_eq!(key(GradyKipp { crack_speed_fraction: 1.5, ..m }), "crack_speed_fraction");
        assert_eq!(key(GradyKipp { flaws_per_particle: 0, ..m }), "flaws_per_particle");
    }
}
