//! The Sedov-Taylor similarity solution of a point blast in a uniform ideal gas at rest and zero
//! pressure, in planar, cylindrical and spherical geometry, for any `gamma` of the standard case.
//!
//! An energy `E` released at `r = 0` at `t = 0` into gas of density `rho0` drives a strong shock
//! at `R(t) = (E t^2 / (alpha rho0))^(1/(j+2))`, `j` = 1, 2, 3 (planar, cylindrical, spherical).
//! Behind it the flow is self-similar in `lambda = r / R`. We follow Kamm and Timmes (2007): the
//! profiles are closed-form functions of the velocity variable `V` between `V0 = 2 / ((j+2)
//! gamma)` (the centre, `lambda = 0`) and `V2 = 4 / ((j+2) (gamma+1))` (the shock):
//!
//! ```text
//! x1 = a V,  x2 = b (c V - 1),  x3 = d (1 - e V),  x4 = b (1 - c V / gamma)
//! lambda = x1^-a0 x2^-a2 x3^-a1,   u / u2 = x1 lambda,
//! rho / rho2 = x2^a3 x3^a4 x4^a5,  p / p2 = x1^(a0 j) x3^(a4 - 2 a1) x4^(1 + a5)
//! ```
//!
//! (the uniform-density case, `w = 0`, of their eqs. 5-12), with the strong-shock state
//! `u2 = 2 R' / (gamma+1)`, `rho2 = rho0 (gamma+1)/(gamma-1)`, `p2 = 2 rho0 R'^2 / (gamma+1)`,
//! `R' = 2 R / ((j+2) t)`. The constant `alpha` is the energy integral
//! `E = int_0^R (rho u^2 / 2 + p / (gamma-1)) dV`, computed here by Gauss-Legendre quadrature in
//! `lambda` (each node's `V` found by bisection, `lambda` being monotone in `V`), with
//! `dV = 2 pi r dr` (cylindrical: `E` per unit length), `4 pi r^2 dr` (spherical) and `dr`
//! (planar: the energy of the half-space `x > 0`, as Kamm and Timmes tabulate it; a slab
//! blast of total energy `E` has `E / 2` on each side).
//!
//! The closed form is singular at `gamma = 2` (every geometry: `j (2 - gamma) = 0`) and at
//! `gamma = 7` (spherical), where Kamm and Timmes give other forms; those are refused.
//!
//! # References
//! - Kamm J R, Timmes F X, On efficient generation of numerically robust Sedov solutions, Los
//!   Alamos report LA-UR-07-2849 (2007): the closed form and Table 2 (`alpha` at gamma = 1.4:
//!   0.5385, 0.9840, 0.8510 for j = 1, 2, 3).
//! - Sedov L I, *Similarity and Dimensional Methods in Mechanics*, Academic Press (1959), ch. IV.

use super::riemann::Primitive;
use crate::types::Real;

/// The geometry of the blast.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Geometry {
    /// A plane source (`j = 1`).
    Planar,
    /// A line source (`j = 2`): a 2D blast.
    Cylindrical,
    /// A point source (`j = 3`): a 3D blast.
    Spherical,
}

impl Geometry {
    /// The geometry of a blast in `dimension` dimensions (1, 2 or 3).
    pub fn of_dimension(dimension: usize) -> Option<Self> {
        match dimension {
            1 => Some(Self::Planar),
            2 => Some(Self::Cylindrical),
            3 => Some(Self::Spherical),
            _ => None,
        }
    }

    /// `j`: 1, 2 or 3.
    pub fn j(self) -> Real {
        match self {
            Self::Planar => 1.0,
            Self::Cylindrical => 2.0,
            Self::Spherical => 3.0,
        }
    }

    /// The measure of the shell `dV = factor r^(j-1) dr`.
    fn shell_factor(self) -> Real {
        match self {
            Self::Planar => 1.0,
            Self::Cylindrical => 2.0 * std::f64::consts::PI,
            Self::Spherical => 4.0 * std::f64::consts::PI,
        }
    }
}

/// Why a blast has no solution here.
#[derive(Clone, Copy, Debug, PartialEq, thiserror::Error)]
pub enum SedovError {
    /// A parameter out of its range.
    #[error("the Sedov solution needs {0}")]
    Range(&'static str),
    /// A singular `gamma` of the closed form.
    #[error("gamma = {0} is a singular case of Kamm and Timmes' closed form (gamma = 2, or 7 in spherical geometry)")]
    Singular(Real),
}

/// The exponents and coefficients of the closed form for one geometry and `gamma`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Coefficients {
    a: Real,
    b: Real,
    c: Real,
    d: Real,
    e: Real,
    a0: Real,
    a1: Real,
    a2: Real,
    a3: Real,
    a4: Real,
    a5: Real,
    v0: Real,
    v2: Real,
}

impl Coefficients {
    fn new(j: Real, g: Real) -> Self {
        let n = j + 2.0;
        let a2 = -(g - 1.0) / (2.0 * (g - 1.0) + j);
        let a1 = n * g / (2.0 + j * (g - 1.0)) * (2.0 * j * (2.0 - g) / (g * n * n) - a2);
        Self {
            a: 0.25 * n * (g + 1.0),
            b: (g + 1.0) / (g - 1.0),
            c: 0.5 * n * g,
            d: n * (g + 1.0) / (n * (g + 1.0) - 2.0 * (2.0 + j * (g - 1.0))),
            e: 0.5 * (2.0 + j * (g - 1.0)),
            a0: 2.0 / n,
            a1,
            a2,
            a3: j / (2.0 * (g - 1.0) + j),
            a4: n * j / (j * (2.0 - g)) * a1,
            a5: -2.0 * j / (j * (2.0 - g)),
            v0: 2.0 / (n * g),
            v2: 4.0 / (n * (g + 1.0)),
        }
    }

    /// `(lambda, u/u2, rho/rho2, p/p2)` at the velocity variable `v` in `(V0, V2]`.
    fn profile(&self, v: Real, j: Real, g: Real) -> (Real, Real, Real, Real) {
        let x1 = self.a * v;
        let x2 = self.b * (self.c * v - 1.0);
        let x3 = self.d * (1.0 - self.e * v);
        let x4 = self.b * (1.0 - self.c * v / g);
        let lambda = x1.powf(-self.a0) * x2.powf(-self.a2) * x3.powf(-self.a1);
        let rho = x2.powf(self.a3) * x3.powf(self.a4) * x4.powf(self.a5);
        let p = x1.powf(self.a0 * j) * x3.powf(self.a4 - 2.0 * self.a1) * x4.powf(1.0 + self.a5);
        (lambda, x1 * lambda, rho, p)
    }
}

/// The blast of energy `E` in gas of density `rho0`: [`Sedov::shock_radius`], the profiles
/// ([`Sedov::sample`]) and the energy constant [`Sedov::alpha`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sedov {
    geometry: Geometry,
    gamma: Real,
    energy: Real,
    density: Real,
    alpha: Real,
    coefficients: Coefficients,
}

/// Gauss-Legendre nodes and weights of order 8 on [-1, 1].
const GAUSS_8: [(Real, Real); 8] = [
    (-0.960_289_856_497_536_2, 0.101_228_536_290_376_26),
    (-0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (-0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (-0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.183_434_642_495_649_8, 0.362_683_783_378_362),
    (0.525_532_409_916_329, 0.313_706_645_877_887_3),
    (0.796_666_477_413_626_7, 0.222_381_034_453_374_47),
    (0.960_289_856_497_536_2, 0.101_228_536_290_376_26),
];

/// Panels of the energy quadrature in `lambda` (graded towards the shock, where the density
/// rises steeply).
const PANELS: usize = 400;

impl Sedov {
    /// The blast of `energy` in gas of `density` with `gamma`, in `geometry`.
    pub fn new(geometry: Geometry, gamma: Real, energy: Real, density: Real) -> Result<Self, SedovError> {
        if !(gamma > 1.0 && gamma.is_finite()) {
            return Err(SedovError::Range("gamma > 1"));
        }
        if !(energy > 0.0 && energy.is_finite() && density > 0.0 && density.is_finite()) {
            return Err(SedovError::Range("a positive energy and density"));
        }
        if (gamma - 2.0).abs() < 1e-6 || (geometry == Geometry::Spherical && (gamma - 7.0).abs() < 1e-6) {
            return Err(SedovError::Singular(gamma));
        }
        let coefficients = Coefficients::new(geometry.j(), gamma);
        let mut s = Self { geometry, gamma, energy, density, alpha: 0.0, coefficients };
        s.alpha = s.energy_integral();
        Ok(s)
    }

    /// `alpha` of `E = alpha rho0 R^(j+2) / t^2`.
    pub fn alpha(&self) -> Real {
        self.alpha
    }

    /// `xi0 = alpha^(-1/(j+2))`: `R = xi0 (E t^2 / rho0)^(1/(j+2))`.
    pub fn xi0(&self) -> Real {
        self.alpha.powf(-1.0 / (self.geometry.j() + 2.0))
    }

    /// The shock radius at time `t`.
    pub fn shock_radius(&self, t: Real) -> Real {
        (self.energy * t * t / (self.alpha * self.density)).powf(1.0 / (self.geometry.j() + 2.0))
    }

    /// The shock speed `R'` at time `t`.
    pub fn shock_speed(&self, t: Real) -> Real {
        2.0 * self.shock_radius(t) / ((self.geometry.j() + 2.0) * t)
    }

    /// The density just behind the shock, `rho0 (gamma + 1) / (gamma - 1)`: the profile's peak.
    pub fn peak_density(&self) -> Real {
        self.density * (self.gamma + 1.0) / (self.gamma - 1.0)
    }

    /// Density, radial velocity and pressure at radius `r >= 0` and time `t > 0` (the gas at
    /// rest ahead of the shock, at zero pressure).
    pub fn sample(&self, r: Real, t: Real) -> Primitive {
        let radius = self.shock_radius(t);
        let lambda = r / radius;
        if lambda > 1.0 {
            return Primitive { density: self.density, velocity: 0.0, pressure: 0.0 };
        }
        let (_, f, g, h) = self.at_lambda(lambda);
        let speed = self.shock_speed(t);
        let gp1 = self.gamma + 1.0;
        Primitive {
            density: self.peak_density() * g,
            velocity: 2.0 / gp1 * speed * f,
            pressure: 2.0 / gp1 * self.density * speed * speed * h,
        }
    }

    /// The profile `(V, u/u2, rho/rho2, p/p2)` at `lambda` in `[0, 1]`, by bisection on `V`.
    fn at_lambda(&self, lambda: Real) -> (Real, Real, Real, Real) {
        let (c, j, g) = (&self.coefficients, self.geometry.j(), self.gamma);
        let (mut lo, mut hi) = (c.v0, c.v2);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            if mid <= lo || mid >= hi {
                break;
            }
            if c.profile(mid, j, g).0 < lambda {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        // `u / u2 = a V lambda` with the requested lambda: near the centre `V - V0` falls as a
        // high power of lambda (below round-off within lambda ~ 1e-3), where only `V` is lost.
        let (_, _, rho, p) = c.profile(hi, j, g);
        (hi, c.a * hi * lambda, rho, p)
    }

    /// `alpha` from the energy integral over `lambda` in `[0, 1]`.
    fn energy_integral(&self) -> Real {
        let (j, g) = (self.geometry.j(), self.gamma);
        let b = self.coefficients.b;
        let integrand = |lambda: Real| {
            let (_, f, rho, p) = self.at_lambda(lambda);
            let u = 2.0 / (g + 1.0) * f;
            (0.5 * b * rho * u * u + 2.0 / (g + 1.0) * p / (g - 1.0)) * lambda.powf(j - 1.0)
        };
        let mut sum = 0.0;
        for k in 0..PANELS {
            // Panels graded as 1 - (1 - s)^2: finer towards the shock.
            let edge = |s: Real| 1.0 - (1.0 - s) * (1.0 - s);
            let (l0, l1) = (edge(k as Real / PANELS as Real), edge((k + 1) as Real / PANELS as Real));
            let (mid, half) = (0.5 * (l0 + l1), 0.5 * (l1 - l0));
            sum += GAUSS_8.iter().map(|&(x, w)| w * integrand(mid + half * x)).sum::<Real>() * half;
        }
        4.0 / ((j + 2.0) * (j + 2.0)) * self.geometry.shell_factor() * sum
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn alpha(geometry: Geometry, gamma: Real) -> Real {
        Sedov::new(geometry, gamma, 1.0, 1.0).unwrap().alpha()
    }

    /// Kamm and Timmes' Table 2 at gamma = 1.4, to its four decimals (1e-4: the computed
    /// cylindrical 0.98407 and spherical 0.85108 are 7e-5 above the table, as if it truncated).
    /// The planar value computed here is 0.53874, 2.4e-4 above the table's 0.5385; an
    /// independent trapezoidal quadrature in `V` (200,000 points) gives the same 0.53874, so the
    /// planar bound is 3e-4.
    #[test]
    fn alpha_matches_kamm_and_timmes_at_gamma_1_4() {
        for (geometry, published, bound) in [
            (Geometry::Planar, 0.5385, 3e-4),
            (Geometry::Cylindrical, 0.9840, 1e-4),
            (Geometry::Spherical, 0.8510, 1e-4),
        ] {
            let a = alpha(geometry, 1.4);
            assert!((a - published).abs() < bound, "{geometry:?}: alpha {a} against {published}");
        }
    }

    /// At gamma = 5/3 the spherical blast's `xi0` is the well-known 1.152 (alpha 0.4936), and
    /// the cylindrical 1.1538 (alpha 0.5643, the 2D blast of cases/sedov_2d.toml).
    #[test]
    fn xi0_at_gamma_five_thirds() {
        let s = Sedov::new(Geometry::Spherical, 5.0 / 3.0, 1.0, 1.0).unwrap();
        assert!((s.alpha() - 0.4936).abs() < 1e-4, "{}", s.alpha());
        assert!((s.xi0() - 1.1517).abs() < 1e-3, "{}", s.xi0());
        let c = Sedov::new(Geometry::Cylindrical, 5.0 / 3.0, 1.0, 1.0).unwrap();
        assert!((c.alpha() - 0.5643).abs() < 1e-4, "{}", c.alpha());
    }

    /// The profiles are the strong-shock state at the shock, the gas at rest ahead of it, and an
    /// empty centre (density to zero, finite pressure, velocity to zero); near the centre the
    /// velocity is `V0 r / t` (Sedov's `V = u t / r` at its inner limit).
    #[test]
    fn profiles_meet_the_jump_conditions_and_the_centre() {
        let (gamma, t) = (1.4, 0.1);
        let s = Sedov::new(Geometry::Cylindrical, gamma, 1.0, 1.0).unwrap();
        let (radius, speed) = (s.shock_radius(t), s.shock_speed(t));
        let behind = s.sample(radius * (1.0 - 1e-12), t);
        assert!((behind.density - 6.0).abs() < 1e-6, "{behind:?}");
        assert!((behind.velocity - 2.0 / 2.4 * speed).abs() < 1e-6 * speed, "{behind:?}");
        assert!((behind.pressure - 2.0 / 2.4 * speed * speed).abs() < 1e-6 * speed * speed);
        assert_eq!(s.sample(1.01 * radius, t).density, 1.0);
        let centre = s.sample(1e-3 * radius, t);
        assert!(centre.density < 1e-6 && centre.pressure > 0.1 * behind.pressure, "{centre:?}");
        let inner = s.sample(1e-4 * radius, t);
        let v0 = 2.0 / (4.0 * gamma);
        assert!((inner.velocity * t / (1e-4 * radius) / v0 - 1.0).abs() < 0.01, "{inner:?}");
    }

    /// The profiles integrate back to the energy they were given, from a quadrature of their own
    /// over r (the trapezoidal rule on a fine grid), in each geometry.
    #[test]
    fn profiles_carry_the_energy() {
        for geometry in [Geometry::Planar, Geometry::Cylindrical, Geometry::Spherical] {
            let (gamma, energy, t) = (5.0 / 3.0, 2.5, 0.3);
            let s = Sedov::new(geometry, gamma, energy, 1.5).unwrap();
            let radius = s.shock_radius(t);
            let n = 20_000;
            let density_of = |k: usize| {
                let r = radius * k as Real / n as Real;
                let w = s.sample(r, t);
                (0.5 * w.density * w.velocity * w.velocity + w.pressure / (gamma - 1.0))
                    * geometry.shell_factor()
                    * r.powf(geometry.j() - 1.0)
            };
            let dr = radius / n as Real;
            let total: Real =
                (1..n).map(density_of).sum::<Real>() * dr + 0.5 * (density_of(0) + density_of(n)) * dr;
            assert!((total / energy - 1.0).abs() < 2e-3, "{geometry:?}: {total}");
        }
    }

    #[test]
    fn refuses_the_singular_and_unphysical_cases() {
        assert_eq!(Sedov::new(Geometry::Cylindrical, 2.0, 1.0, 1.0), Err(SedovError::Singular(2.0)));
        assert_eq!(Sedov::new(Geometry::Spherical, 7.0, 1.0, 1.0), Err(SedovError::Singular(7.0)));
        assert!(Sedov::new(Geometry::Spherical, 1.0, 1.0, 1.0).is_err());
        assert!(Sedov::new(Geometry::Spherical, 1.4, -1.0, 1.0).is_err());
    }
}
