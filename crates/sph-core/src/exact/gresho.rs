//! The Gresho-Chan vortex (Gresho and Chan, Int. J. Numer. Meth. Fluids 11 (1990) 621-659; in
//! the form of Liska and Wendroff, SIAM J. Sci. Comput. 25 (2003) 995-1017): a steady rotation
//! of uniform density in which the pressure gradient holds every ring on its circle,
//! `dp/dr = rho v_phi^2 / r`. The azimuthal velocity rises linearly to 1 at `r = 0.2`, falls
//! linearly to 0 at `r = 0.4` and is zero beyond; with `rho = 1` the pressure is the integral of
//! `v_phi^2 / r` from the centre plus `p0 = 5`, the standard choice that gives a Mach number
//! of about 0.35 at the peak at `gamma = 5/3`.
//!
//! The exact solution does not change in time: whatever moves the velocity profile off it is
//! the numerics' (the artificial viscosity in a shear flow, the kernel's noise), which is what
//! the vortex measures.

use crate::types::Real;

/// The vortex of peak speed 1 at radius 0.2 in a gas of density `density` (1 in the standard
/// problem) and central pressure `central_pressure` (5 in the standard problem).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Gresho {
    /// The uniform density.
    pub density: Real,
    /// The pressure at the centre.
    pub central_pressure: Real,
}

impl Default for Gresho {
    fn default() -> Self {
        Gresho { density: 1.0, central_pressure: 5.0 }
    }
}

impl Gresho {
    /// The azimuthal velocity at radius `r`.
    pub fn velocity(&self, r: Real) -> Real {
        if r < 0.2 {
            5.0 * r
        } else if r < 0.4 {
            2.0 - 5.0 * r
        } else {
            0.0
        }
    }

    /// The pressure at radius `r`: `p0 + rho * integral_0^r v^2 / s ds`, in closed form on each
    /// piece (`25 r^2 / 2` on the inner one; `4 ln(r / 0.2) - 20 (r - 0.2) + 25 (r^2 - 0.04) / 2`
    /// added on the outer one).
    pub fn pressure(&self, r: Real) -> Real {
        let inner = |r: Real| 12.5 * r * r;
        let outer = |r: Real| 4.0 * (r / 0.2).ln() - 20.0 * (r - 0.2) + 12.5 * (r * r - 0.04);
        let rise = if r < 0.2 {
            inner(r)
        } else if r < 0.4 {
            inner(0.2) + outer(r)
        } else {
            inner(0.2) + outer(0.4)
        };
        self.central_pressure + self.density * rise
    }

    /// The velocity `(vx, vy)` at `(x, y)` about the vortex's centre `c`: counter-clockwise.
    pub fn velocity_at(&self, x: [Real; 2], c: [Real; 2]) -> [Real; 2] {
        let (dx, dy) = (x[0] - c[0], x[1] - c[1]);
        let r = dx.hypot(dy);
        if r == 0.0 {
            return [0.0, 0.0];
        }
        let v = self.velocity(r);
        [-v * dy / r, v * dx / r]
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The radial balance `dp/dr = rho v^2 / r`, by central differences of the closed form,
    /// on both pieces and beyond (where both sides are zero).
    #[test]
    fn the_pressure_gradient_holds_every_ring_on_its_circle() {
        let g = Gresho { density: 1.3, central_pressure: 5.0 };
        for k in 1..60 {
            let r = 0.0077 * k as Real;
            let e = 1e-6;
            let dpdr = (g.pressure(r + e) - g.pressure(r - e)) / (2.0 * e);
            let v = g.velocity(r);
            assert!((dpdr - g.density * v * v / r).abs() < 1e-6, "r = {r}: {dpdr}");
        }
    }

    /// The velocity and the pressure are continuous at the pieces' joins; the standard values:
    /// peak 1 at 0.2, p(0.2) = 5.5, and `3 + 4 ln 2` outside.
    #[test]
    fn the_profile_is_continuous_and_has_the_standard_values() {
        let g = Gresho::default();
        let e = 1e-12;
        for r in [0.2, 0.4] {
            assert!((g.velocity(r - e) - g.velocity(r + e)).abs() < 1e-9);
            assert!((g.pressure(r - e) - g.pressure(r + e)).abs() < 1e-9);
        }
        assert!((g.velocity(0.2) - 1.0).abs() < 1e-15);
        assert!((g.pressure(0.2) - 5.5).abs() < 1e-12);
        assert!((g.pressure(0.7) - (3.0 + 4.0 * Real::ln(2.0))).abs() < 1e-12);
        let [vx, vy] = g.velocity_at([0.5, 0.6], [0.5, 0.5]);
        assert!((vx + 0.5).abs() < 1e-15 && vy.abs() < 1e-15, "counter-clockwise");
    }
}
