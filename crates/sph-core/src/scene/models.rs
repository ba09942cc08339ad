//! What the case's sections become: the integration settings, each material's equation of state,
//! strength and failure, the contact pairs and the rigid walls.

use crate::artificial_stress::ArtificialStress;
use crate::case::{
    Case, DensityName, EnergyName, GradientCorrectionName, SmoothingLengthName, ViscosityModel,
    ViscositySwitchName,
};
use crate::conductivity::Conductivity;
use crate::contact::ContactPairs;
use crate::damage::Failure;
use crate::eos::Eos;
use crate::hourglass::{Hourglass, HourglassStiffness};
use crate::settings::{EnergyForm, Settings};
use crate::strength::Strength;
use crate::terms::Xsph;
use crate::types::{Real, Vector};
use crate::viscosity::{Monaghan, MorrisMonaghan, Viscosity, VonNeumannRichtmyer};
use crate::wall::Wall;

/// The integration settings a case asks for.
pub fn settings(case: &Case) -> Settings {
    let v = &case.viscosity;
    Settings {
        courant: case.simulation.courant,
        energy: match case.simulation.energy {
            EnergyName::Formulation => EnergyForm::Formulation,
            EnergyName::Symmetric => EnergyForm::Symmetric,
            EnergyName::Compatible => EnergyForm::Compatible,
        },
        summation_density: case.simulation.density == DensityName::Summation,
        viscosity: match v.model {
            ViscosityModel::None => Viscosity::None,
            ViscosityModel::VonNeumannRichtmyer => Viscosity::VonNeumannRichtmyer(VonNeumannRichtmyer {
                linear: v.linear,
                quadratic: v.quadratic,
            }),
            ViscosityModel::Monaghan => {
                Viscosity::Monaghan(Monaghan { alpha: v.alpha, beta: v.beta, ..Monaghan::default() })
            }
        },
        adaptive_smoothing: match case.simulation.smoothing_length {
            SmoothingLengthName::Constant => None,
            SmoothingLengthName::Adaptive => Some(case.simulation.smoothing_length_factor),
        },
        artificial_stress: case.artificial_stress.as_ref().map(|a| ArtificialStress {
            epsilon: a.epsilon,
            exponent: a.exponent,
            spacing: smallest_spacing(case),
        }),
        energy_growth_limit: (case.simulation.energy_growth_limit > 0.0)
            .then_some(case.simulation.energy_growth_limit),
        gradient_correction: case.simulation.gradient_correction != GradientCorrectionName::None,
        hourglass: (case.simulation.hourglass > 0.0)
            .then(|| Hourglass { alpha: case.simulation.hourglass, ..Hourglass::default() }),
        hourglass_stiffness: (case.simulation.hourglass_stiffness > 0.0)
            .then_some(HourglassStiffness { beta: case.simulation.hourglass_stiffness }),
        conductivity: (case.simulation.conductivity > 0.0)
            .then_some(Conductivity { alpha: case.simulation.conductivity }),
        xsph: (case.simulation.xsph > 0.0).then_some(Xsph { epsilon: case.simulation.xsph }),
        skin_fraction: case.simulation.neighbour_skin.unwrap_or(Settings::default().skin_fraction),
        reorder_threshold: case
            .simulation
            .reorder_threshold
            .unwrap_or(crate::settings::DEFAULT_REORDER_THRESHOLD),
        rereference_strain: case
            .simulation
            .rereference_strain
            .unwrap_or(crate::settings::DEFAULT_REREFERENCE_STRAIN),
        pairing_limit: (case.simulation.pairing_limit > 0.0).then_some(case.simulation.pairing_limit),
        smoothing_length_growth: case
            .simulation
            .smoothing_length_growth
            .unwrap_or(crate::settings::DEFAULT_SMOOTHING_LENGTH_GROWTH),
        viscosity_switch: (v.switch == ViscositySwitchName::MorrisMonaghan).then_some(MorrisMonaghan {
            alpha_min: v.alpha_min,
            alpha_max: v.alpha,
            decay: v.switch_decay,
        }),
    }
}

/// Each material's strength model ([`Strength::None`] for a fluid).
pub fn strengths(case: &Case) -> Vec<Strength> {
    case.materials.iter().map(|m| m.strength.unwrap_or(Strength::None)).collect()
}

/// Each material's damage model and pressure cutoff.
pub fn failures(case: &Case) -> Vec<Failure> {
    (case.materials.iter())
        .map(|m| Failure { damage: m.damage.unwrap_or_default(), pressure_cutoff: m.pressure_cutoff })
        .collect()
}

/// Each material's equation of state.
pub fn materials(case: &Case) -> Vec<Eos> {
    case.materials.iter().map(|m| m.eos).collect()
}

/// The contact distance of a crack's pairs ([`crate::crack`]) as a fraction of the smallest
/// spacing. Below the lattice spacing: a pair of failed particles decouples wherever it stands,
/// and a stretched or clumped lattice holds such pairs closer than one spacing; a penalty from
/// one spacing kicks them apart with energy they never stored (a stretched basalt rod gained
/// 6.6 times its initial energy in 3 us, tests/validation_fragmentation.rs); from half a spacing
/// no pair is kicked there and the energy is kept to 2%.
pub const CRACK_CONTACT: Real = 0.5;

/// The body pairs in contact, at the smallest particle spacing of the bodies involved. A scene
/// whose materials fail (damage, a pressure cutoff) without a contact pair has the contact
/// force at [`CRACK_CONTACT`] times the smallest spacing of any body, for the pairs of failed
/// particles across a crack ([`crate::crack`]).
pub fn contact_pairs(case: &Case) -> ContactPairs {
    let index = |name: &str| case.bodies.iter().position(|b| b.name == name).unwrap_or(0);
    let pairs: Vec<(usize, usize)> =
        case.contact.iter().map(|c| (index(&c.bodies[0]), index(&c.bodies[1]))).collect();
    if pairs.is_empty() {
        if failures(case).iter().any(Failure::is_on) {
            return ContactPairs::new(case.bodies.len(), &[], CRACK_CONTACT * smallest_spacing(case));
        }
        return ContactPairs::none();
    }
    let distance = pairs
        .iter()
        .flat_map(|&(a, b)| [a, b])
        .map(|k| case.bodies[k].spacing.unwrap_or(case.simulation.spacing))
        .fold(Real::INFINITY, Real::min);
    ContactPairs::new(case.bodies.len(), &pairs, distance)
}

/// The smallest particle spacing of any body.
fn smallest_spacing(case: &Case) -> Real {
    case.bodies.iter().map(|b| b.spacing.unwrap_or(case.simulation.spacing)).fold(Real::INFINITY, Real::min)
}

/// The case's rigid walls, with the smallest particle spacing as their contact distance.
pub fn walls<const D: usize>(case: &Case) -> Vec<Wall<D>> {
    case.walls
        .iter()
        .map(|w| {
            Wall::new(
                Vector::<D>::from_column_slice(&w.point),
                Vector::<D>::from_column_slice(&w.normal),
                smallest_spacing(case),
            )
        })
        .collect()
}
