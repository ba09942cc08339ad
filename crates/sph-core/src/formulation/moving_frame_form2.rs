//! Moving-referential-frame SPH, form 2 of the continuity equation: the form of the paper's
//! numerical examples (Vignjevic et al. 2009).
//!
//! - continuity, eq. (4.27): `d rho_i / dt = sum_j ((2 rho_j - rho_i) / rho_j) m_j v_ij . gW`;
//! - momentum, eq. (4.32), as form 1;
//! - velocity gradient: `L_i = -(1 / rho_i) sum_j ((2 rho_j - rho_i) / rho_j) m_j v_ij (x) gW`.
//!
//! Its pair weight is twice form 1's minus the conventional one, an identity the tests use.
//! Where `rho_i > 2 rho_j` the weight is negative: a neighbour much lighter than particle `i`
//! then counts against the divergence, a property the stability study examines.
//!
//! # References
//! - Vignjevic R, Campbell J, Jaric J, Powell S, Derivation of SPH equations in a moving
//!   referential coordinate system, *Comput. Methods Appl. Mech. Engrg.* 198 (2009), section 4,
//!   eqs. (4.21)-(4.27) and (4.32).

use super::Discretisation;
use crate::types::Real;

/// Moving-frame SPH with form 2 of the continuity equation (eqs. 4.27 and 4.32).
#[derive(Clone, Copy, Debug, Default)]
pub struct MovingFrameForm2;

impl Discretisation for MovingFrameForm2 {
    const NAME: &'static str = "moving-frame-form2";
    const MOVING_FRAME_TERM: bool = true;

    #[inline(always)]
    fn gradient_weight(m_j: Real, rho_i: Real, rho_j: Real) -> Real {
        (2.0 * rho_j - rho_i) / rho_j * m_j
    }

    #[inline(always)]
    fn stress_weights(rho_i: Real, rho_j: Real) -> (Real, Real) {
        let w = 1.0 / (rho_i * rho_j);
        (w, w)
    }
}
