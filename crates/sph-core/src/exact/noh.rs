//! Noh's implosion (Noh, J. Comput. Phys. 72 (1987) 78-120): cold ideal gas of density `rho0`
//! flows at speed `v0` towards a plane, an axis or a point. A shock leaves it at the speed
//! `u_s = (gamma - 1) v0 / 2`; behind it the gas is at rest, with all its kinetic energy turned
//! into heat (`e = v0^2 / 2`) and the density `rho0 ((gamma + 1) / (gamma - 1))^nu`, `nu` the
//! dimension; ahead of it the converging flow compresses the gas as
//! `rho0 (1 + v0 t / r)^(nu - 1)` (mass conservation of a uniform inflow), at zero pressure.
//!
//! The problem has no length scale, so its solution is a function of `r / t` alone, which is
//! what the shock's and the plateau's exactness in any SPH run depends on: the errors at the
//! centre (the "wall heating", an excess of internal energy and a deficit of density where the
//! shock formed) are the numerics', not the problem's.

use crate::types::Real;

/// Noh's problem in `dimension` 1, 2 or 3 (plane, cylinder, sphere).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Noh {
    /// 1, 2 or 3.
    pub dimension: usize,
    /// The ratio of specific heats.
    pub gamma: Real,
    /// The density of the inflowing gas at `t = 0`.
    pub density: Real,
    /// The inflow speed (positive).
    pub speed: Real,
}

/// The exact state at a radius and time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NohState {
    /// Density.
    pub density: Real,
    /// The radial velocity (negative: inwards).
    pub velocity: Real,
    /// Pressure.
    pub pressure: Real,
    /// Specific internal energy.
    pub internal_energy: Real,
}

impl Noh {
    /// The shock's speed, `(gamma - 1) v0 / 2`.
    pub fn shock_speed(&self) -> Real {
        0.5 * (self.gamma - 1.0) * self.speed
    }

    /// The shock's radius at `t`.
    pub fn shock_radius(&self, t: Real) -> Real {
        self.shock_speed() * t
    }

    /// The density behind the shock, `rho0 ((gamma + 1) / (gamma - 1))^nu`.
    pub fn plateau_density(&self) -> Real {
        self.density * ((self.gamma + 1.0) / (self.gamma - 1.0)).powi(self.dimension as i32)
    }

    /// The state at radius `r` and time `t > 0`.
    pub fn at(&self, r: Real, t: Real) -> NohState {
        if r < self.shock_radius(t) {
            let e = 0.5 * self.speed * self.speed;
            let rho = self.plateau_density();
            NohState {
                density: rho,
                velocity: 0.0,
                pressure: (self.gamma - 1.0) * rho * e,
                internal_energy: e,
            }
        } else {
            let rho = self.density * (1.0 + self.speed * t / r).powi(self.dimension as i32 - 1);
            NohState { density: rho, velocity: -self.speed, pressure: 0.0, internal_energy: 0.0 }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Noh's own numbers at gamma 5/3, v0 = 1, t = 0.6: the shock at r = 0.2; behind it
    /// rho = 4, 16, 64 in 1, 2, 3D and p = 4/3, 16/3, 64/3; just ahead of it in 2D rho = 1 + 0.6
    /// / 0.2 = 4, in 3D (1 + 3)^2 = 16.
    #[test]
    fn noh_s_numbers() {
        for (d, plateau) in [(1, 4.0), (2, 16.0), (3, 64.0)] {
            let n = Noh { dimension: d, gamma: 5.0 / 3.0, density: 1.0, speed: 1.0 };
            assert!((n.shock_radius(0.6) - 0.2).abs() < 1e-15);
            let inside = n.at(0.1, 0.6);
            assert!((inside.density - plateau).abs() < 1e-12 * plateau, "{d}D {inside:?}");
            assert!((inside.pressure - plateau / 3.0).abs() < 1e-12 * plateau, "{d}D {inside:?}");
            assert_eq!(inside.velocity, 0.0);
            let ahead = n.at(0.2 + 1e-12, 0.6);
            let expected = [1.0, 4.0, 16.0][d - 1];
            assert!((ahead.density - expected).abs() < 1e-9, "{d}D {ahead:?}");
            assert_eq!((ahead.velocity, ahead.pressure), (-1.0, 0.0));
        }
    }

    /// Mass: in 2D the mass within the shock equals the inflowing mass that has crossed it,
    /// `pi R^2 rho_2 = pi (R + v0 t)^2 rho0`, since the gas ahead of the shock moves at `v0`.
    #[test]
    fn the_plateau_holds_the_mass_that_flowed_in() {
        let n = Noh { dimension: 2, gamma: 1.4, density: 2.0, speed: 3.0 };
        let t = 0.7;
        let r = n.shock_radius(t);
        let inside = r * r * n.plateau_density();
        let swept = (r + n.speed * t).powi(2) * n.density;
        assert!((inside / swept - 1.0).abs() < 1e-12, "{inside} {swept}");
    }
}
