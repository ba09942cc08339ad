//! Moving-referential-frame SPH, form 1 of the continuity equation (Vignjevic et al. 2009).
//!
//! - continuity, eq. (4.20) with consistent signs: `d rho_i / dt = sum_j m_j v_ij . gW`;
//! - momentum, eq. (4.32): `dv_i / dt = (1 / rho_i) sum_j (m_j / rho_j) (sigma_i + sigma_j) . gW
//!   - sum_j (m_j / rho_j) v_ij (v_ij . gW)`;
//! - velocity gradient: `L_i = -(1 / rho_i) sum_j m_j v_ij (x) gW`.
//!
//! The stress part conserves linear momentum; the moving-frame term does not where
//! `rho_i != rho_j` (its pair sum is `m_i m_j v_ij (v_ij . gW) (1/rho_i - 1/rho_j)`).
//!
//! # References
//! - Vignjevic R, Campbell J, Jaric J, Powell S, Derivation of SPH equations in a moving
//!   referential coordinate system, *Comput. Methods Appl. Mech. Engrg.* 198 (2009), section 4,
//!   eqs. (4.14)-(4.20) and (4.28)-(4.32). The paper's eq. (4.19) has a sign slip and its
//!   `nabla W` changes meaning; the signs here are those of docs/theory.md,
//!   section 1.

use super::Discretisation;
use crate::types::Real;

/// Moving-frame SPH with form 1 of the continuity equation (eqs. 4.20 and 4.32).
#[derive(Clone, Copy, Debug, Default)]
pub struct MovingFrameForm1;

impl Discretisation for MovingFrameForm1 {
    const NAME: &'static str = "moving-frame-form1";
    const MOVING_FRAME_TERM: bool = true;

    #[inline(always)]
    fn gradient_weight(m_j: Real, _rho_i: Real, _rho_j: Real) -> Real {
        m_j
    }

    #[inline(always)]
    fn stress_weights(rho_i: Real, rho_j: Real) -> (Real, Real) {
        let w = 1.0 / (rho_i * rho_j);
        (w, w)
    }
}
