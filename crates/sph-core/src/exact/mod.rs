//! Exact solutions used to validate the solver.

pub mod gresho;
pub mod noh;
pub mod riemann;
pub mod sedov;
