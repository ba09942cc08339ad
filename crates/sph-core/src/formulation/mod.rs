//! The semi-discrete SPH equations: one [`Discretisation`] per formulation.
//!
//! All three formulations (docs/theory.md, section 2) share one structure, which is what this trait
//! captures. With `v_ij = v_i - v_j` and `gW = grad_i W_ij`:
//!
//! - a pair weight `w_ij` gives the velocity gradient and, from its trace, the continuity
//!   equation, so both always use the same discrete divergence:
//!   `L_i = -(1 / rho_i) sum_j w_ij v_ij (x) gW` and `d rho_i / dt = -rho_i tr L_i`;
//! - two stress weights `(a_ij, b_ij)` give the stress part of the momentum equation,
//!   `dv_i / dt = sum_j m_j (a_ij sigma_i + b_ij sigma_j) . gW`;
//! - the moving-frame forms add `-sum_j (m_j / rho_j) v_ij (v_ij . gW)` to the momentum equation.
//!
//! The formulation is a type parameter of the solver, so none of this is decided per pair.

use crate::types::Real;

mod conventional;
mod moving_frame_form1;
mod moving_frame_form2;
mod total_lagrangian;

pub use conventional::Conventional;
pub use moving_frame_form1::MovingFrameForm1;
pub use moving_frame_form2::MovingFrameForm2;
pub use total_lagrangian::TotalLagrangian;

/// A spatial semi-discretisation of the conservation equations.
pub trait Discretisation: Copy + Default + Send + Sync + std::fmt::Debug + 'static {
    /// The name used in case files (`simulation.formulation`).
    const NAME: &'static str;
    /// Whether the momentum equation carries the moving-frame term
    /// `-sum_j (m_j / rho_j) v_ij (v_ij . gW)`.
    const MOVING_FRAME_TERM: bool;
    /// Whether the formulation is total-Lagrangian: its kernel on the reference configuration,
    /// in a scheme of its own ([`crate::scheme::total_lagrangian`]) rather than pair weights.
    const TOTAL_LAGRANGIAN: bool = false;

    /// The pair weight `w_ij` of the velocity gradient and the continuity equation.
    fn gradient_weight(m_j: Real, rho_i: Real, rho_j: Real) -> Real;

    /// The stress weights `(a_ij, b_ij)` of `dv_i / dt = sum_j m_j (a_ij sigma_i + b_ij sigma_j) . gW`.
    fn stress_weights(rho_i: Real, rho_j: Real) -> (Real, Real);
}

/// The formulations by name, for listing in help texts and error messages.
pub const NAMES: [&str; 4] =
    [Conventional::NAME, MovingFrameForm1::NAME, MovingFrameForm2::NAME, TotalLagrangian::NAME];

/// The formulations that run fluids (total-Lagrangian is for solids only).
pub const FLUID_NAMES: [&str; 3] = [Conventional::NAME, MovingFrameForm1::NAME, MovingFrameForm2::NAME];
