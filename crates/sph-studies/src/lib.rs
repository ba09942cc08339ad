//! The studies of the solver, kept apart from the user's command and the solver library:
//! run time against error on a 1D Riemann problem ([`convergence`], `sph convergence`), parallel
//! scaling ([`scaling`], `sph scaling`), both writing marked sections of a docs page
//! ([`page`]), and the numerical stability study ([`stability`]: the runs and measurements shared
//! by the root's `tests/stability_*.rs` and the `sph-stability` report binary).
#![deny(missing_docs)]

pub mod convergence;
pub mod page;
pub mod scaling;
pub mod stability;
