//! The one place where the dimension, kernel and formulation a case names become type parameters.

use crate::case::{CaseError, FormulationName, KernelName, SimulationSection};
use crate::formulation::{Conventional, Discretisation, MovingFrameForm1, MovingFrameForm2, TotalLagrangian};
use crate::kernel::{CubicSpline, Kernel, QuinticSpline, WendlandC2, WendlandC4};

/// The one place where the dimension, kernel and formulation a case names become type
/// parameters: [`dispatch`] calls a [`Visitor`] with them.
pub trait Visitor {
    /// What the visit gives.
    type Output;
    /// Called with the case's dimension `D`, kernel `K` and formulation `F`.
    fn visit<const D: usize, K: Kernel, F: Discretisation>(self) -> Self::Output;
}

/// Calls `visitor` with the dimension, kernel and formulation `simulation` names (every pairing
/// of them is compiled here, once); an error names `simulation.dimension` when it is not 1, 2 or 3.
pub fn dispatch<V: Visitor>(simulation: &SimulationSection, visitor: V) -> Result<V::Output, CaseError> {
    fn kernel<const D: usize, V: Visitor>(s: &SimulationSection, v: V) -> V::Output {
        match s.kernel {
            KernelName::CubicSpline => formulation::<D, CubicSpline, V>(s, v),
            KernelName::QuinticSpline => formulation::<D, QuinticSpline, V>(s, v),
            KernelName::WendlandC2 => formulation::<D, WendlandC2, V>(s, v),
            KernelName::WendlandC4 => formulation::<D, WendlandC4, V>(s, v),
        }
    }
    fn formulation<const D: usize, K: Kernel, V: Visitor>(s: &SimulationSection, v: V) -> V::Output {
        match s.formulation {
            FormulationName::Conventional => v.visit::<D, K, Conventional>(),
            FormulationName::MovingFrameForm1 => v.visit::<D, K, MovingFrameForm1>(),
            FormulationName::MovingFrameForm2 => v.visit::<D, K, MovingFrameForm2>(),
            FormulationName::TotalLagrangian => v.visit::<D, K, TotalLagrangian>(),
        }
    }
    match simulation.dimension {
        1 => Ok(kernel::<1, V>(simulation, visitor)),
        2 => Ok(kernel::<2, V>(simulation, visitor)),
        3 => Ok(kernel::<3, V>(simulation, visitor)),
        d => Err(CaseError::at("simulation.dimension", format!("must be 1, 2 or 3, not {d}"))),
    }
}
