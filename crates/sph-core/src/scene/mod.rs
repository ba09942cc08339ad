//! From a [`Case`] to a running solver: particles on lattices, materials, settings, and the one
//! place where the dimension, kernel and formulation named in the case become type parameters.
//! What follows is a [`Solver`] trait object; behind it everything is monomorphised.

mod boundaries;
mod dispatch;
mod initial;
mod lattice;
mod models;
mod solver;

pub use boundaries::periodic;
pub use dispatch::{dispatch, Visitor};
pub use initial::Initial;
pub use lattice::{particles, start_from_summation_density};
pub use models::{contact_pairs, failures, materials, settings, strengths, walls, CRACK_CONTACT};
pub use solver::Solver;

pub use crate::fields::State;
pub use crate::restart::Restart;

use crate::case::{Case, CaseError, InitialDensityName};
use crate::damage::Failure;
use crate::eos::Eos;
use crate::error::Instability;
use crate::formulation::Discretisation;
use crate::kernel::Kernel;
use crate::particles::Particles;
use crate::simulation::Simulation;
use crate::state::Checkpoint;
use crate::strength::Strength;
use boundaries::{check_periodic_radius, check_walls, symmetry};

/// Builds the solver a case describes.
pub fn build(case: &Case) -> Result<Box<dyn Solver>, CaseError> {
    build_with(case, &Initial::default())
}

/// Builds the solver a case describes, with the particles' initial values of `initial` in
/// place of the case's.
pub fn build_with(case: &Case, initial: &Initial) -> Result<Box<dyn Solver>, CaseError> {
    case.validate()?;
    if case.bodies.is_empty() {
        return Err(CaseError::at("bodies", "the case defines no body: add a [[bodies]] table"));
    }
    dispatch(&case.simulation, Start { case, initial })?
}

/// [`build_with`]'s visit: a new run.
struct Start<'a> {
    case: &'a Case,
    initial: &'a Initial,
}

impl Visitor for Start<'_> {
    type Output = Result<Box<dyn Solver>, CaseError>;
    fn visit<const D: usize, K: Kernel, F: Discretisation>(self) -> Self::Output {
        start::<D, K, F>(self.case, self.initial)
    }
}

fn start<const D: usize, K: Kernel, F: Discretisation>(
    case: &Case,
    initial: &Initial,
) -> Result<Box<dyn Solver>, CaseError> {
    let (mut particles, materials) = particles::<D>(case)?;
    if case.simulation.initial_density == InitialDensityName::Summation {
        start_from_summation_density::<D, K>(case, &mut particles, &materials);
    }
    let strength = strengths(case);
    let solid = strength.iter().any(|s| *s != Strength::None);
    let deviatoric = initial.apply(&mut particles, &materials, solid)?;
    let walls = walls::<D>(case);
    check_walls(case, &particles, &walls)?;
    let settings = settings(case);
    check_periodic_radius::<D, K>(&particles, &settings)?;
    let sim = Simulation::<D, K, F>::with_initial_stress(
        particles,
        materials,
        strength,
        failures(case),
        contact_pairs(case),
        walls,
        settings,
        deviatoric,
    )
    .map_err(|e| CaseError {
        key: None,
        line: None,
        message: format!("the initial state is not physical: {e}"),
        set: None,
    })?;
    Ok(Box::new(sim))
}

/// A concrete simulation of `case`'s materials, strength, contact, walls and settings from
/// `particles` built (and perhaps changed) by the caller: what [`build`] does after its
/// particles, for code that needs the typed simulation (the studies, benches, experiments on
/// particle order). The caller validates the case and applies any summation start.
pub fn simulation_of<const D: usize, K: Kernel, F: Discretisation>(
    case: &Case,
    particles: Particles<D>,
    materials: Vec<Eos>,
) -> Result<Simulation<D, K, F>, Instability> {
    Simulation::with_initial_stress(
        particles,
        materials,
        strengths(case),
        failures(case),
        contact_pairs(case),
        walls::<D>(case),
        settings(case),
        None,
    )
}

/// Whether a restart state carries every variable the case's models declare.
fn check_variables<const D: usize>(
    checkpoint: &Checkpoint<D>,
    strength: &[Strength],
    failure: &[Failure],
) -> Result<(), CaseError> {
    let Some(solid) = &checkpoint.solid else { return Ok(()) };
    let needed = crate::simulation::initial_variables(&[], &[], strength, failure);
    match needed.variables().iter().find(|v| solid.internal.slot(**v).is_none()) {
        Some(v) => Err(CaseError::at(
            "restart",
            format!("the restart state lacks the field `{}` that the case's materials need", v.name()),
        )),
        None => Ok(()),
    }
}

/// Continues the run of `case` from `state` (written by [`Solver::restart`]).
pub fn resume(case: &Case, state: &Restart) -> Result<Box<dyn Solver>, CaseError> {
    case.validate()?;
    dispatch(&case.simulation, Resume { case, state })?
}

/// [`resume`]'s visit: a run continued from a restart state.
struct Resume<'a> {
    case: &'a Case,
    state: &'a Restart,
}

impl Visitor for Resume<'_> {
    type Output = Result<Box<dyn Solver>, CaseError>;
    fn visit<const D: usize, K: Kernel, F: Discretisation>(self) -> Self::Output {
        let (case, state) = (self.case, self.state);
        let materials = materials(case);
        let mut checkpoint =
            state.checkpoint::<D>(materials.len()).map_err(|m| CaseError::at("restart", m))?;
        checkpoint.particles.periodic = periodic::<D>(case);
        checkpoint.particles.symmetry = symmetry::<D>(case, &mut checkpoint.particles)?;
        check_periodic_radius::<D, K>(&checkpoint.particles, &settings(case))?;
        let strength = strengths(case);
        let failure = failures(case);
        check_variables(&checkpoint, &strength, &failure)?;
        Ok(Box::new(Simulation::<D, K, F>::resume(
            checkpoint,
            materials,
            strength,
            failure,
            contact_pairs(case),
            walls::<D>(case),
            settings(case),
        )))
    }
}
