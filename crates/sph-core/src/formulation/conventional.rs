//! The conventional SPH equations, as used in practice and as written in the paper's section 3.
//!
//! - continuity, eq. (3.6): `d rho_i / dt = rho_i sum_j (m_j / rho_j) v_ij . gW`;
//! - momentum, eq. (3.11): `dv_i / dt = sum_j m_j (sigma_i / rho_i^2 + sigma_j / rho_j^2) . gW`;
//! - velocity gradient: `L_i = -sum_j (m_j / rho_j) v_ij (x) gW`.
//!
//! The momentum equation is pairwise antisymmetric, so linear momentum is conserved to round-off.
//! (Signs follow docs/theory.md, section 1: `gW = grad_i W_ij`, `v_ij = v_i - v_j`.)
//!
//! # References
//! - Vignjevic R, Campbell J, Jaric J, Powell S, Derivation of SPH equations in a moving
//!   referential coordinate system, *Comput. Methods Appl. Mech. Engrg.* 198 (2009), section 3.
//! - Libersky L D, Petschek A G et al., High strain Lagrangian hydrodynamics, *J. Comput. Phys.*
//!   109 (1993) 67-75.

use super::Discretisation;
use crate::types::Real;

/// Conventional SPH (eqs. 3.6 and 3.11).
#[derive(Clone, Copy, Debug, Default)]
pub struct Conventional;

impl Discretisation for Conventional {
    const NAME: &'static str = "conventional";
    const MOVING_FRAME_TERM: bool = false;

    #[inline(always)]
    fn gradient_weight(m_j: Real, rho_i: Real, rho_j: Real) -> Real {
        rho_i * m_j / rho_j
    }

    #[inline(always)]
    fn stress_weights(rho_i: Real, rho_j: Real) -> (Real, Real) {
        (1.0 / (rho_i * rho_i), 1.0 / (rho_j * rho_j))
    }
}
