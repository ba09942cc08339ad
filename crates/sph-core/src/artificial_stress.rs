//! Monaghan's artificial stress, the standard remedy for the tensile instability of SPH.
//!
//! Where a particle is in tension its neighbours attract each other more strongly the closer
//! they are, and the lattice clumps into pairs (Swegle, Hicks and Attaway 1995). The artificial
//! stress adds to the momentum equation a small repulsion that acts only in tension and only
//! between close pairs:
//!
//! `dv_i/dt += sum_j m_j (R_i + R_j) f_ij^n grad_i W_ij`,   `f_ij = W(r_ij, h_ij) / W(dp, h_ij)`,
//!
//! with `dp` the initial particle spacing. `R_i` is built in the principal frame of the Cauchy
//! stress: each principal component `s_a > 0` (tension) gives `R_aa = -epsilon s_a / rho_i^2`,
//! compressive components give zero; then `R_i` is rotated back. Because `f^n` falls steeply with
//! distance, pairs at the lattice spacing feel `R` fully and pairs at the kernel's edge hardly at
//! all. The term is symmetric in `i` and `j`, so momentum stays conserved. Typical values are
//! `epsilon = 0.3` and `n = 4` for solids (Gray, Monaghan and Swift 2001).
//!
//! # References
//! - Monaghan J J, SPH without a tensile instability, *J. Comput. Phys.* 159 (2000) 290-311.
//! - Gray J P, Monaghan J J, Swift R P, SPH elastic dynamics, *Comput. Methods Appl. Mech.
//!   Engrg.* 190 (2001) 6641-6662, section 4 (the principal-axis form used here).
//! - Swegle J W, Hicks D L, Attaway S W, Smoothed particle hydrodynamics stability analysis,
//!   *J. Comput. Phys.* 116 (1995) 123-134.

use crate::kernel::Kernel;
use crate::pair::{Input, Own, Pair, PairTerm};
use crate::strength::Tensor;
use crate::types::{Matrix, Real, Vector};

/// The parameters of the artificial stress.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ArtificialStress {
    /// The fraction `epsilon` of the tensile stress that turns into repulsion.
    pub epsilon: Real,
    /// The exponent `n` of `f_ij^n`.
    pub exponent: i32,
    /// The initial particle spacing `dp`.
    pub spacing: Real,
}

impl Default for ArtificialStress {
    /// Gray, Monaghan and Swift's values for solids, at unit spacing.
    fn default() -> Self {
        Self { epsilon: 0.3, exponent: 4, spacing: 1.0 }
    }
}

impl ArtificialStress {
    /// `R_i` (the `D x D` block) for the Cauchy stress `sigma` (3 x 3) at density `rho`.
    pub fn tensor<const D: usize>(&self, sigma: &Tensor, rho: Real) -> Matrix<D> {
        let eigen = sigma.symmetric_eigen();
        let mut principal = Tensor::zeros();
        for a in 0..3 {
            let s = eigen.eigenvalues[a];
            if s > 0.0 {
                principal[(a, a)] = -self.epsilon * s / (rho * rho);
            }
        }
        let q = eigen.eigenvectors;
        let r = q * principal * q.transpose();
        Matrix::<D>::from_fn(|i, j| r[(i, j)])
    }

    /// `f_ij^n` for the kernel value `w = W(r_ij, h_ij)` and the reference `w_spacing = W(dp, h_ij)`.
    #[inline(always)]
    pub fn factor(&self, w: Real, w_spacing: Real) -> Real {
        (w / w_spacing).powi(self.exponent)
    }
}

/// The artificial stress force `sum_j m_j (R_i + R_j) f_ij^n gW` over the pairs coupled as one
/// continuum, from the scheme's tensors `R_i` ([`Input::artificial`]).
impl<const D: usize> PairTerm<D> for ArtificialStress {
    const KERNEL_VALUE: bool = true;

    #[inline(always)]
    fn force<K: Kernel>(&self, input: &Input<'_, D>, own: &Own<D>, pair: &Pair<D>, sum: &mut Vector<D>) {
        if pair.coupled {
            let f = self.factor(pair.w, K::value::<D>(self.spacing, pair.h_ij));
            *sum += (input.artificial[own.i] + pair.mirrored(input.artificial[pair.j]))
                * pair.g
                * (input.m[pair.j] * f);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use approx::assert_relative_eq;

    fn model() -> ArtificialStress {
        ArtificialStress { epsilon: 0.3, exponent: 4, spacing: 0.1 }
    }

    #[test]
    fn compression_gives_no_artificial_stress() {
        let sigma = Tensor::new(-2.0, 0.3, 0.0, 0.3, -1.0, 0.0, 0.0, 0.0, -0.5);
        assert_eq!(model().tensor::<3>(&sigma, 2.0), Matrix::<3>::zeros());
    }

    #[test]
    fn uniaxial_tension_is_opposed_along_its_axis() {
        let sigma = Tensor::new(4.0, 0.0, 0.0, 0.0, -1.0, 0.0, 0.0, 0.0, -1.0);
        let r = model().tensor::<2>(&sigma, 2.0);
        assert_relative_eq!(r[(0, 0)], -0.3 * 4.0 / 4.0, max_relative = 1e-12);
        assert_relative_eq!(r[(1, 1)], 0.0, epsilon = 1e-15);
        assert_relative_eq!(r[(0, 1)], 0.0, epsilon = 1e-15);
    }

    #[test]
    fn is_built_in_the_principal_frame_and_rotated_back() {
        // Pure shear tau in x-y: principal stresses +tau along (1, 1)/sqrt 2, -tau along (1, -1).
        let tau = 2.0;
        let sigma = Tensor::new(0.0, tau, 0.0, tau, 0.0, 0.0, 0.0, 0.0, 0.0);
        let r = model().tensor::<2>(&sigma, 1.0);
        // R = -eps tau n n^T with n = (1, 1)/sqrt 2.
        let expected = -0.3 * tau * 0.5;
        for (i, j) in [(0, 0), (0, 1), (1, 0), (1, 1)] {
            assert_relative_eq!(r[(i, j)], expected, max_relative = 1e-12);
        }
    }

    #[test]
    fn the_factor_is_one_at_the_spacing_and_falls_with_distance() {
        let m = model();
        assert_relative_eq!(m.factor(0.7, 0.7), 1.0);
        assert_relative_eq!(m.factor(0.35, 0.7), 0.0625);
    }
}
