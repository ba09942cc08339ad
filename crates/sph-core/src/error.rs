//! Errors of the solver.

use crate::types::Real;

/// A run became unphysical: the step, time and particle where it was found, and what was wrong.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error("the run went unstable at step {step}, time {time:e}, particle {particle}: {reason}")]
pub struct Instability {
    /// Step at which the bad state was found.
    pub step: u64,
    /// Simulated time of that step.
    pub time: Real,
    /// Index of the first bad particle.
    pub particle: usize,
    /// What was wrong with it.
    pub reason: String,
}
