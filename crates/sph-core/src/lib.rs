//! `sph-core`: a smoothed particle hydrodynamics solver for compressible gas dynamics and
//! elastic-plastic solids, with the conventional SPH equations and the moving-referential-frame
//! equations of Vignjevic, Campbell, Jaric and Powell (CMAME 2009) side by side.
#![deny(missing_docs)]
// `!(x > 0.0)` is how the checks reject NaN along with non-positive values.
#![allow(clippy::neg_cmp_op_on_partial_ord)]

pub mod artificial_stress;
pub mod boundary;
pub mod case;
pub mod conductivity;
pub mod contact;
pub mod crack;
pub mod damage;
pub mod diagnostics;
pub mod distributed;
pub mod domain;
pub mod eos;
pub mod error;
pub mod estimate;
pub mod exact;
pub mod fields;
pub mod formulation;
pub mod geometry;
pub mod gradient_correction;
pub mod hourglass;
pub mod interface;
pub mod kernel;
pub mod neighbours;
pub mod pair;
pub mod pairing;
pub mod parallel;
pub mod parameters;
pub mod particle_order;
pub mod particle_table;
pub mod particles;
pub mod random;
pub mod reference;
pub mod restart;
pub mod scene;
pub mod scheme;
pub mod settings;
pub mod simulation;
pub mod state;
pub mod strength;
pub mod summation;
pub mod terms;
pub mod types;
pub mod variables;
pub mod viscosity;
pub mod wall;

pub use diagnostics::Diagnostics;
pub use error::Instability;
pub use particles::{Particles, Thermo};
pub use settings::{EnergyForm, Settings};
pub use simulation::Simulation;
pub use types::{Matrix, Real, Vector};
