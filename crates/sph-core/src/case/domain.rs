//! `[domain]`: the boundaries of the space the bodies are in (periodic axes, symmetry planes),
//! and their checks.
//!
//! ```toml
//! [domain]
//! symmetry = [{ axis = "y", at = 0.0 }]   # the bodies are half of a problem symmetric about y = 0
//!
//! [domain.periodic]
//! x = [0.0, 1.0]   # x and x + 1 are the same point
//! ```

use serde::{Deserialize, Serialize};

use super::{Case, CaseError, FormulationName};
use crate::types::Real;

/// `[domain]`: the boundaries of the space the bodies are in.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct DomainSection {
    /// `[domain.periodic]`: the axes along which the space is periodic, each with its faces.
    #[serde(default, skip_serializing_if = "PeriodicSection::is_open")]
    pub periodic: PeriodicSection,
    /// `symmetry = [{ axis, at }, ...]`: planes of mirror symmetry, normal to an axis.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub symmetry: Vec<SymmetryPlane>,
    /// `axisymmetric = true`: the 2D bodies are the (r, z) section of bodies of revolution about
    /// the y axis (x is the radius, every particle at x > 0 a ring), solved with the hoop terms.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub axisymmetric: bool,
}

impl DomainSection {
    /// Whether the space is open along every axis with no plane (nothing to write).
    pub fn is_open(&self) -> bool {
        self.periodic.is_open() && self.symmetry.is_empty() && !self.axisymmetric
    }
}

/// A symmetry plane, `axis = at`: the bodies are on one side, and the run is that of the bodies
/// and their mirror images.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SymmetryPlane {
    /// The axis normal to the plane.
    pub axis: Axis,
    /// Where the plane crosses it.
    pub at: Real,
}

/// An axis by name.
#[derive(Clone, Copy, Debug, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    /// x.
    X,
    /// y.
    Y,
    /// z.
    Z,
}

impl Axis {
    /// Its index, 0 to 2.
    pub fn index(self) -> usize {
        self as usize
    }
}

/// `[domain.periodic]`: `x = [min, max]` makes the space periodic along x with period
/// `max - min` (likewise `y`, `z`); an axis not named stays open.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct PeriodicSection {
    /// The faces along x.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub x: Option<[Real; 2]>,
    /// The faces along y.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub y: Option<[Real; 2]>,
    /// The faces along z.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub z: Option<[Real; 2]>,
}

impl PeriodicSection {
    /// Whether no axis is periodic.
    pub fn is_open(&self) -> bool {
        self.axes().iter().all(Option::is_none)
    }

    /// The faces along x, y and z (`None` where open).
    pub fn axes(&self) -> [Option<[Real; 2]>; 3] {
        [self.x, self.y, self.z]
    }
}

/// The axes' names in keys.
const AXES: [&str; 3] = ["x", "y", "z"];

impl Case {
    /// The checks of `[domain]` that need only the case: axes within the dimension, faces in
    /// order, and the formulations that support a periodic axis. (Where the particles are against
    /// the faces is checked when they are made, [`crate::scene`].)
    pub(super) fn validate_domain(&self) -> Result<(), CaseError> {
        let d = self.simulation.dimension;
        for (a, faces) in self.domain.periodic.axes().iter().enumerate() {
            let Some([min, max]) = *faces else { continue };
            let key = format!("domain.periodic.{}", AXES[a]);
            if a >= d {
                return Err(CaseError::at(
                    key,
                    format!(
                        "names an axis a {d}D case does not have: remove it or raise simulation.dimension"
                    ),
                ));
            }
            if !(min.is_finite() && max.is_finite() && min < max) {
                return Err(CaseError::at(
                    key,
                    format!("must be [min, max] with min < max, finite, not [{min}, {max}]"),
                ));
            }
        }
        for (k, plane) in self.domain.symmetry.iter().enumerate() {
            let (a, key) = (plane.axis.index(), format!("domain.symmetry[{k}]"));
            if a >= d {
                return Err(CaseError::at(
                    format!("{key}.axis"),
                    format!("names an axis a {d}D case does not have"),
                ));
            }
            if !plane.at.is_finite() {
                return Err(CaseError::at(format!("{key}.at"), format!("must be finite, not {}", plane.at)));
            }
            if self.domain.periodic.axes()[a].is_some() {
                return Err(CaseError::at(
                    format!("{key}.axis"),
                    format!("{} is periodic: a symmetry plane needs an open axis", AXES[a]),
                ));
            }
            if self.domain.symmetry.iter().filter(|p| p.axis == plane.axis).count() > 2 {
                return Err(CaseError::at(
                    format!("{key}.axis"),
                    format!(
                        "more than two planes normal to {}: at most one on each side of the bodies",
                        AXES[a]
                    ),
                ));
            }
        }
        if !self.domain.symmetry.is_empty() {
            if self.simulation.formulation == FormulationName::TotalLagrangian {
                return Err(CaseError::at(
                    "domain.symmetry",
                    "the total-Lagrangian formulation keeps its pairs on the reference configuration, \
                     which has no mirror images yet: use \"conventional\" or a moving-frame form",
                ));
            }
            if self.simulation.hourglass_stiffness > 0.0 {
                return Err(CaseError::at(
                    "simulation.hourglass_stiffness",
                    "the hourglass stiffness's reference pairs have no mirror images yet: remove it \
                     with [domain] symmetry (the hourglass viscosity works)",
                ));
            }
        }
        if self.domain.axisymmetric {
            self.validate_axisymmetric()?;
        }
        if !self.domain.periodic.is_open() && self.simulation.formulation == FormulationName::TotalLagrangian
        {
            return Err(CaseError::at(
                "domain.periodic",
                "the total-Lagrangian formulation keeps its pairs on the reference configuration, \
                 which has no periodic images yet: use \"conventional\" or a moving-frame form, or \
                 remove [domain.periodic]",
            ));
        }
        Ok(())
    }

    /// The checks of `[domain] axisymmetric`: a 2D case (x the radius, y the axis), no other
    /// boundary along x (the axis is the mirror at x = 0), and only what the RZ equations are
    /// written for (the conventional formulation; the compatible or the formulation's energy
    /// equation; the continuity density; von Neumann-Richtmyer's or Monaghan's viscosity).
    /// Where the bodies are (r > 0) is checked when the particles are made.
    fn validate_axisymmetric(&self) -> Result<(), CaseError> {
        use super::{
            DensityName, EnergyName, GradientCorrectionName, InitialDensityName, ViscositySwitchName,
        };
        let key = "domain.axisymmetric";
        let s = &self.simulation;
        let refuse =
            |k: &str, why: &str| Err(CaseError::at(k, format!("{why} with [domain] axisymmetric = true")));
        if s.dimension != 2 {
            return Err(CaseError::at(
                key,
                format!(
                    "an axisymmetric run is 2D (x the radius, y the axis), not {}D: set simulation.dimension = 2",
                    s.dimension
                ),
            ));
        }
        if self.domain.periodic.x.is_some() || self.domain.symmetry.iter().any(|p| p.axis == Axis::X) {
            return Err(CaseError::at(
                key,
                "x is the radius and x = 0 the axis, already a mirror: remove the periodic x faces and \
                 the symmetry planes normal to x (a plane normal to y is a plane z = const)",
            ));
        }
        if s.formulation != FormulationName::Conventional {
            return refuse(
                "simulation.formulation",
                "the RZ equations are written for the conventional formulation only: use \"conventional\"",
            );
        }
        if s.energy == EnergyName::Symmetric {
            return refuse(
                "simulation.energy",
                "the symmetric energy equation has no RZ form: use \"compatible\" or \"formulation\"",
            );
        }
        if s.density == DensityName::Summation || s.initial_density == InitialDensityName::Summation {
            return refuse(
                "simulation.density",
                "the summation density has no RZ form yet: use \"continuity\" and the given initial density",
            );
        }
        let options = [
            ("simulation.gradient_correction", s.gradient_correction != GradientCorrectionName::None),
            ("simulation.hourglass", s.hourglass > 0.0),
            ("simulation.hourglass_stiffness", s.hourglass_stiffness > 0.0),
            ("simulation.conductivity", s.conductivity > 0.0),
            ("simulation.xsph", s.xsph > 0.0),
            ("viscosity.switch", self.viscosity.switch != ViscositySwitchName::None),
            ("artificial_stress", self.artificial_stress.is_some()),
            ("contact", !self.contact.is_empty()),
            ("interfaces", !self.interfaces.is_empty()),
        ];
        if let Some((k, _)) = options.iter().find(|(_, on)| *on) {
            return refuse(k, "this option has no RZ form yet: remove it");
        }
        let solid = self.materials.iter().any(|m| m.strength.is_some());
        if solid && self.viscosity.model == super::ViscosityModel::Monaghan {
            return refuse(
                "viscosity.model",
                "a solid's Monaghan viscosity has no RZ form yet: use \"von-neumann-richtmyer\"",
            );
        }
        if let Some(k) = self.bodies.iter().position(|b| b.shape.is_list()) {
            return refuse(
                &format!("bodies[{k}].shape"),
                "a particle list's masses are not rings: use a lattice shape",
            );
        }
        Ok(())
    }
}
