//! Total-Lagrangian SPH: the kernel lives on the reference configuration.
//!
//! This type only names the formulation in case files and in the solver's type; its equations
//! are not pair weights on the current configuration, so they live in their own scheme,
//! [`crate::scheme::total_lagrangian`], chosen where [`Discretisation::TOTAL_LAGRANGIAN`] is set.
//! The weights below are the conventional ones: they serve the terms that stay on the current
//! configuration (contact between bodies, Monaghan's viscosity, XSPH), which do not read them.
//!
//! # References
//! - Vignjevic R, Reveles J R, Campbell J, SPH in a total Lagrangian formalism, *CMES* 14 (2006)
//!   181-198.

use super::{Conventional, Discretisation};
use crate::types::Real;

/// Total-Lagrangian SPH (see [`crate::scheme::total_lagrangian`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct TotalLagrangian;

impl Discretisation for TotalLagrangian {
    const NAME: &'static str = "total-lagrangian";
    const MOVING_FRAME_TERM: bool = false;
    const TOTAL_LAGRANGIAN: bool = true;

    #[inline(always)]
    fn gradient_weight(m_j: Real, rho_i: Real, rho_j: Real) -> Real {
        Conventional::gradient_weight(m_j, rho_i, rho_j)
    }

    #[inline(always)]
    fn stress_weights(rho_i: Real, rho_j: Real) -> (Real, Real) {
        Conventional::stress_weights(rho_i, rho_j)
    }
}
