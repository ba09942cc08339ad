//! `[domain]`: the boundaries of the space the bodies are in (periodic axes), and their checks.
//!
//! ```toml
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
}

impl DomainSection {
    /// Whether the space is open along every axis (nothing to write).
    pub fn is_open(&self) -> bool {
        self.periodic.is_open()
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
                    format!("names an axis a {d}D case does not have: remove it or raise simulation.dimension"),
                ));
            }
            if !(min.is_finite() && max.is_finite() && min < max) {
                return Err(CaseError::at(key, format!("must be [min, max] with min < max, finite, not [{min}, {max}]")));
            }
        }
        if !self.domain.periodic.is_open() && self.simulation.formulation == FormulationName::TotalLagrangian {
            return Err(CaseError::at(
                "domain.periodic",
                "the total-Lagrangian formulation keeps its pairs on the reference configuration, \
                 which has no periodic images yet: use \"conventional\" or a moving-frame form, or \
                 remove [domain.periodic]",
            ));
        }
        Ok(())
    }
}
