//! The pair terms of the SPH equations, one small type each (see [`crate::pair`] for the loops
//! that sum them). A scheme builds its term list once, from the case, as a tuple of these:
//!
//! | term | loop | what it adds | where |
//! |---|---|---|---|
//! | [`Divergence`] | rates | the continuity rate `sum_j w_ij v_ij . gW` of a fluid | [`continuity`] |
//! | [`VelocityGradient`] | rates | `-sum_j w_ij v_ij (x) gW`, a solid's `rho_i L_i` | [`continuity`] |
//! | [`MaxSpeed`] | rates | the largest `|v_ij|` within the support, for the stable step | [`max_speed`] |
//! | [`SymmetricEnergy`] | rates | the symmetric energy equation's pair sum (fluids) | [`symmetric_energy`] |
//! | [`CompatibleWork`] | rates | the compatible energy equation's `sum_j m_j a_ij v_ij . gW` (fluids) | [`compatible_energy`] |
//! | [`PressureForce`] | force | `-sum_j m_j (a_ij P_i + b_ij P_j) gW` (fluids) | [`momentum`] |
//! | [`StressForce`] | force | `sum_j m_j (a_ij T_i + b_ij T_j) gW`, `T = sigma C` (solids) | [`momentum`] |
//! | [`MovingFrame`] | force | the moving-frame term `-sum_j (m_j/rho_j) v_ij (v_ij . gW)` | [`moving_frame`] |
//! | [`crate::gradient_correction::BonetLok`] | rates | `-sum_j w_ij x_ij (x) gW`, the correction matrix | [`crate::gradient_correction`] |
//! | [`crate::viscosity::Monaghan`] | rates, force | Monaghan's viscous heating and force | [`crate::viscosity`] |
//! | [`crate::contact::ContactForce`] | force | the repulsion between bodies in contact | [`crate::contact`] |
//! | [`crate::artificial_stress::ArtificialStress`] | force | Monaghan's artificial stress | [`crate::artificial_stress`] |
//! | [`crate::hourglass::Hourglass`] | heating, force | the hourglass viscosity and its heat | [`crate::hourglass`] |
//! | [`crate::conductivity::Conductivity`] | rates | artificial conductivity (Price 2008) | [`crate::conductivity`] |
//! | [`axisymmetric::RingDivergence`], [`axisymmetric::RingPressureForce`] | rates, force | a gas's RZ continuity, compatible work and pressure force | [`axisymmetric`] |
//! | [`axisymmetric::RingGradient`], [`axisymmetric::RingStressForce`] | rates, force | a solid's RZ velocity gradient and stress force | [`axisymmetric`] |
//! | [`Xsph`] | drift | the XSPH velocity correction (Monaghan 1989) | [`xsph`] |
//!
//! Adding a term: a type implementing [`crate::pair::PairTerm`] for the loops it takes part in,
//! in a file of its own; one line in the scheme builder that appends it to the list when the case
//! asks for it ([`crate::scheme`]); its case key. See ARCHITECTURE.md.

pub mod axisymmetric;
pub mod compatible_energy;
pub mod continuity;
pub mod max_speed;
pub mod momentum;
pub mod moving_frame;
pub mod symmetric_energy;
pub mod xsph;

pub use compatible_energy::CompatibleWork;
pub use continuity::{Divergence, VelocityGradient};
pub use max_speed::MaxSpeed;
pub use momentum::{PressureForce, StressForce};
pub use moving_frame::MovingFrame;
pub use symmetric_energy::SymmetricEnergy;
pub use xsph::Xsph;
