//! Exact solutions used to validate the solver.

pub mod riemann;
pub mod sedov;
