//! Hourglass control for solids: a pairwise viscosity on the part of the relative velocity that
//! the velocity gradient does not explain.
//!
//! SPH sums differentiate the velocity with a smooth kernel, so a lattice can deform in
//! zig-zag patterns that leave `L_i` (and with it the stress) unchanged: zero-energy or
//! hourglass modes. They make a bent plate too soft, more so on finer lattices
//! (docs/stability.md, section 5). Ganzenmüller (2015) measures each pair's deviation from the
//! deformation the particles' own gradients predict and penalises it. The same idea in rate
//! form, for an updated-Lagrangian scheme: with `L_i` the velocity gradient of the step,
//!
//! `e_ij = v_ij - (L_i + L_j) x_ij / 2`
//!
//! is zero for every linear velocity field when `L` is exact (with the kernel-gradient
//! correction: rigid rotation included) and, since the trapezoidal rule is exact for linear
//! `L`, for quadratic fields too, such as a beam's bending; it is the pair's hourglass rate. It
//! enters as a viscous pair pressure, like Monaghan's viscosity but on `e_ij` and in tension as
//! in compression:
//!
//! `Pi_ij = alpha c_ij mu_ij / rho_ij`, `mu_ij = -h_ij e_ij . x_ij / (r_ij^2 + eps h_ij^2)`,
//!
//! `dv_i/dt -= sum_j m_j Pi_ij gW`, `de_i/dt += 1/2 sum_j m_j Pi_ij v_ij . gW`.
//!
//! The force is central and antisymmetric (momentum and angular momentum are conserved) and its
//! work goes into the internal energy, so the total energy is conserved too; what it takes out of
//! the hourglass modes is heat.
//!
//! A viscosity resists hourglass rates, not hourglass displacements: at a bending frequency
//! `omega` its force is `alpha omega h / c` (about 1e-3 in the clamped plate) times that of a
//! spring, so a pattern driven quasi-statically, as at a clamped root, still grows. The
//! stiffness form is Ganzenmüller's own, on the reference configuration `X` (the initial
//! positions): with `F_i` the corrected deformation gradient of the pairs in the neighbour list,
//!
//! `delta_ij = ((F_i + F_j) X_ij / 2 - x_ij) . x_ij / r_ij`,
//!
//! the pair's stretch error along its current direction, a spring force on `i`
//!
//! `f_ij = beta M_ij V_i V_j W(X_ij, h_ij) / |X_ij|^2 delta_ij x_ij / r_ij`,
//!
//! with `M_ij` the pair's mean P-wave modulus `rho c^2`. It is zero for every affine motion,
//! rotation included, central and antisymmetric. It depends on positions only, and its work
//! `-f_i . v_i` is put into the particle's internal energy at each kick (as the hourglass
//! energy of finite element codes is part of the internal energy), so the total energy is
//! conserved. It suits deformations small enough that the reference neighbours stay in the
//! list (vibration, the plate); at large strains it only weakens.
//!
//! # References
//! - Ganzenmüller G C, An hourglass control algorithm for Lagrangian Smooth Particle
//!   Hydrodynamics, *Comput. Methods Appl. Mech. Engrg.* 286 (2015) 87-106.
//! - Monaghan J J, Smoothed particle hydrodynamics, *Annu. Rev. Astron. Astrophys.* 30 (1992)
//!   543-574 (the pair viscosity this borrows its form from).

use crate::kernel::Kernel;
use crate::pair::{Input, Own, Pair, PairTerm};
use crate::types::{Matrix, Real, Vector};

/// The hourglass viscosity.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hourglass {
    /// The coefficient `alpha` (dimensionless, like Monaghan's).
    pub alpha: Real,
    /// Regularisation `eps` of `mu_ij` at small separations.
    pub epsilon: Real,
}

impl Default for Hourglass {
    fn default() -> Self {
        Self { alpha: 0.5, epsilon: 0.01 }
    }
}

impl Hourglass {
    /// `Pi_ij` for the pair with relative velocity `v_ij`, separation `x_ij` (both at the time
    /// `L` was computed), gradients `l_i`, `l_j`, mean smoothing length `h`, mean sound speed `c`
    /// and mean density `rho`.
    #[inline(always)]
    #[allow(clippy::too_many_arguments)]
    pub fn pi<const D: usize>(
        &self,
        v_ij: &Vector<D>,
        x_ij: &Vector<D>,
        l_i: &Matrix<D>,
        l_j: &Matrix<D>,
        h: Real,
        c: Real,
        rho: Real,
    ) -> Real {
        let e = v_ij - (l_i + l_j) * x_ij * 0.5;
        let mu = -h * e.dot(x_ij) / (x_ij.norm_squared() + self.epsilon * h * h);
        self.alpha * c * mu / rho
    }
}

impl Hourglass {
    /// `Pi_ij` of a pair whose rate is taken at the separation `x_ij`, from the scheme's
    /// velocity gradients ([`Input::gradient`]).
    #[inline(always)]
    fn pair_pi<const D: usize>(
        &self,
        input: &Input<'_, D>,
        own: &Own<D>,
        pair: &Pair<D>,
        x_ij: &Vector<D>,
    ) -> Real {
        let (ti, tj) = (own.thermo, input.thermo[pair.j]);
        let c = 0.5 * (ti.sound_speed + tj.sound_speed);
        let rho = 0.5 * (ti.density + tj.density);
        let l = input.gradient;
        self.pi(&pair.v_ij, x_ij, &l[own.i], &pair.mirrored(l[pair.j]), pair.h_ij, c, rho)
    }
}

/// The hourglass viscosity: its own signal speed for the stable step is `1.2 alpha c` (as
/// Monaghan's linear term); its heat `1/2 sum_j m_j Pi_ij v_ij . gW` in the heating loop, at the
/// half step where the velocity gradients were computed, and its force `-sum_j m_j Pi_ij gW`,
/// with the rate taken at that same half-step separation; over the pairs coupled as one
/// continuum.
impl<const D: usize> PairTerm<D> for Hourglass {
    #[inline(always)]
    fn heating<K: Kernel>(&self, input: &Input<'_, D>, own: &Own<D>, pair: &Pair<D>, sum: &mut Real) {
        if pair.coupled {
            let pi = self.pair_pi(input, own, pair, &pair.x_ij);
            *sum += 0.5 * input.m[pair.j] * pi * pair.v_ij.dot(&pair.g);
        }
    }

    #[inline(always)]
    fn force<K: Kernel>(&self, input: &Input<'_, D>, own: &Own<D>, pair: &Pair<D>, sum: &mut Vector<D>) {
        if pair.coupled {
            let x_mid = pair.x_ij - pair.v_ij * input.half_dt;
            let pi = self.pair_pi(input, own, pair, &x_mid);
            *sum -= pair.g * (input.m[pair.j] * pi);
        }
    }

    #[inline(always)]
    fn signal_factor(&self) -> Real {
        1.2 * self.alpha
    }
}

/// The hourglass stiffness (see the module documentation).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HourglassStiffness {
    /// The coefficient `beta` (dimensionless).
    pub beta: Real,
}

impl HourglassStiffness {
    /// The pair's P-wave modulus `M_ij`, the mean of `rho c^2` of the two particles.
    #[inline(always)]
    pub fn modulus(ti: &crate::particles::Thermo, tj: &crate::particles::Thermo) -> Real {
        0.5 * (ti.density * ti.sound_speed.powi(2) + tj.density * tj.sound_speed.powi(2))
    }

    /// The force on `i` per `V_i V_j W(X_ij) / |X_ij|^2`, for the pair at `x_ij` (current) and
    /// `big_x_ij` (reference) with deformation gradients `f_i`, `f_j` and mean P-wave modulus
    /// `modulus`.
    #[inline(always)]
    pub fn force<const D: usize>(
        &self,
        x_ij: &Vector<D>,
        big_x_ij: &Vector<D>,
        f_i: &Matrix<D>,
        f_j: &Matrix<D>,
        modulus: Real,
    ) -> Vector<D> {
        let r = x_ij.norm();
        if r == 0.0 {
            return Vector::<D>::zeros();
        }
        let unit = x_ij / r;
        let delta = ((f_i + f_j) * big_x_ij * 0.5 - x_ij).dot(&unit);
        unit * (self.beta * modulus * delta)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// A linear field `v = A x` explained by `L = A` at both particles has no hourglass rate.
    #[test]
    fn a_linear_field_has_no_hourglass_pressure() {
        let a = Matrix::<2>::new(0.3, -1.1, 0.7, 0.2);
        let x = Vector::<2>::new(0.013, -0.004);
        let pi = Hourglass::default().pi(&(a * x), &x, &a, &a, 0.02, 0.5, 7.8);
        assert!(pi.abs() < 1e-15, "{pi}");
    }

    /// An affine motion `x = A X` gives no hourglass force; a pair squeezed closer than `F`
    /// predicts is pushed apart.
    #[test]
    fn the_stiffness_acts_on_the_non_affine_part_only() {
        let a = Matrix::<2>::new(1.1, -0.3, 0.25, 0.9);
        let big_x = Vector::<2>::new(0.013, -0.004);
        let model = HourglassStiffness { beta: 1.0 };
        let f = model.force(&(a * big_x), &big_x, &a, &a, 2.8);
        assert!(f.norm() < 1e-15, "{f}");
        let squeezed = a * big_x * 0.9;
        let f = model.force(&squeezed, &big_x, &a, &a, 2.8);
        assert!(f.dot(&squeezed) > 0.0, "pushed apart: {f}");
    }

    /// A pair separating faster than `L` predicts is held together: `Pi < 0`, so
    /// `-m_j Pi gW` points from `i` to `j` (gW is along `x_ij` times a negative factor).
    #[test]
    fn a_pair_separating_beyond_the_gradient_is_pulled_together() {
        let x = Vector::<2>::new(0.01, 0.0);
        let v = Vector::<2>::new(0.001, 0.0);
        let zero = Matrix::<2>::zeros();
        let pi = Hourglass::default().pi(&v, &x, &zero, &zero, 0.02, 0.5, 7.8);
        assert!(pi < 0.0, "{pi}");
        let quadratic = Hourglass::default().pi(&(v * 2.0), &x, &zero, &zero, 0.02, 0.5, 7.8);
        assert!((quadratic - 2.0 * pi).abs() < 1e-15 * pi.abs(), "linear in the rate");
    }
}
