//! The kernel-gradient correction of Bonet and Lok (1999) for solids
//! (`simulation.gradient_correction = "bonet-lok"`).
//!
//! With `B_i = -(1/rho_i) sum_j w_ij x_ij (x) gW` (the identity for a full kernel support) the
//! corrected gradient is `C_i gW` with `C_i = B_i^-T`, so that `L_i B_i^-1` is exact for every
//! linear velocity field, at free surfaces and corners too. The momentum equation uses the same
//! `C_i` (`T_i = sigma_i C_i`), which keeps the scheme energy-consistent (its work is exactly
//! `sum_i m_i / rho_i sigma_i : L_i` for symmetric stress weights) and the pair force
//! antisymmetric. Where `B_i` is near-singular (det below [`MIN_CORRECTION_DET`]: a particle
//! with few neighbours) `C_i` stays the identity. The correction amplifies the gradient at
//! surface particles, and the stable step shrinks by the square root of that gain (the spectral
//! norm of `C_i`).
//!
//! # References
//! - Bonet J, Lok T-S L, Variational and momentum preservation aspects of Smooth Particle
//!   Hydrodynamic formulations, *Comput. Methods Appl. Mech. Engrg.* 180 (1999) 97-115.
//! - Randles P W, Libersky L D, Smoothed particle hydrodynamics: some recent improvements and
//!   applications, *Comput. Methods Appl. Mech. Engrg.* 139 (1996) 375-408.

use std::marker::PhantomData;

use crate::formulation::Discretisation;
use crate::kernel::Kernel;
use crate::pair::{Input, Own, Pair, PairTerm, Rates};
use crate::types::{block, padded, Matrix, Real};

/// Below this determinant the correction matrix `B_i` is not inverted. A lattice particle has 1
/// in the interior, about 0.5 on a face, 0.25 on an edge and 0.13 at a corner (cubic spline,
/// h = 1.3 dx to 2 dx).
pub const MIN_CORRECTION_DET: Real = 0.05;

/// The sum `-sum_j w_ij x_ij (x) gW` (that is `rho_i B_i`) over the pairs coupled as one
/// continuum, with the formulation's pair weight.
#[derive(Clone, Copy, Debug, Default)]
pub struct BonetLok<F>(PhantomData<F>);

impl<const D: usize, F: Discretisation> PairTerm<D> for BonetLok<F> {
    #[inline(always)]
    fn rates<K: Kernel>(&self, input: &Input<'_, D>, own: &Own<D>, pair: &Pair<D>, sum: &mut Rates<D>) {
        if pair.coupled {
            let w = F::gradient_weight(input.m[pair.j], own.thermo.density, input.thermo[pair.j].density);
            sum.correction -= pair.x_ij * pair.g.transpose() * w;
        }
    }
}

/// `b^-1` where `det b` exceeds [`MIN_CORRECTION_DET`], through the 3 x 3 matrix `diag(b, I)`
/// (which has the same determinant and inverts block by block).
pub fn regular_inverse<const D: usize>(b: &Matrix<D>) -> Option<Matrix<D>> {
    let padded = padded(b);
    if !(padded.determinant() > MIN_CORRECTION_DET) {
        return None;
    }
    Some(block(&padded.try_inverse()?))
}

/// The spectral norm of `c` (its largest singular value; 1 for the identity), through the
/// eigenvalues of the 3 x 3 matrix `diag(c^T c, 1)`.
pub fn spectral_norm<const D: usize>(c: &Matrix<D>) -> Real {
    padded(&(c.transpose() * c)).symmetric_eigenvalues().iter().cloned().fold(0.0, Real::max).sqrt()
}
