//! The production schemes' pair loops on a hand-made particle set: what a test that pins a term
//! compares, so that the terms are checked in the lists the solver really builds.
#![allow(dead_code)]

use sph_core::contact::ContactPairs;
use sph_core::eos::{Eos, IdealGas};
use sph_core::formulation::Discretisation;
use sph_core::kernel::CubicSpline;
use sph_core::neighbours::NeighbourList;
use sph_core::scheme::{gas, solid, Kinematics, SolidState};
use sph_core::strength::{Strength, Tensor};
use sph_core::{Particles, Real, Settings, Vector};

/// Settings with no option on and no viscosity: the scheme's loops hold the formulation's own
/// terms only.
pub fn bare() -> Settings {
    Settings { viscosity: sph_core::viscosity::Viscosity::None, ..Settings::default() }
}

/// The fluid scheme of `settings` on `p` (cubic spline): its first loop's kinematics and its
/// accelerations at `half_dt = 0`.
pub fn gas<const D: usize, F: Discretisation>(
    p: &Particles<D>,
    list: &NeighbourList,
    settings: &Settings,
) -> (Vec<Kinematics>, Vec<Vector<D>>) {
    let materials = vec![Eos::IdealGas(IdealGas { gamma: 1.4 })];
    let mut scheme = gas::build::<D, CubicSpline, F>(materials, settings, p.active);
    scheme.rates(p, list, 0.0, &[]);
    let mut a = vec![Vector::<D>::zeros(); p.active];
    scheme.forces(p, list, 0.0, &mut a);
    (scheme.kinematics().to_vec(), a)
}

/// The solid scheme of `settings` on `p` (cubic spline, one body, no contact, no strength and a
/// zero deviatoric stress, so that the stress is `-p I` from the particles' pressures): its first
/// loop's kinematics and its accelerations at `half_dt = 0`.
pub fn solid<const D: usize, F: Discretisation>(
    p: &Particles<D>,
    list: &NeighbourList,
    settings: &Settings,
) -> (Vec<Kinematics>, Vec<Vector<D>>) {
    let n = p.len();
    let setup = solid::SolidSetup {
        materials: vec![Eos::IdealGas(IdealGas { gamma: 1.4 })],
        strength: vec![Strength::None],
        failure: vec![Default::default()],
        contact: ContactPairs::none(),
        state: SolidState { deviatoric: vec![Tensor::zeros(); n], ..Default::default() },
        reference: p.position.clone(),
    };
    let mut scheme = solid::build::<D, CubicSpline, F>(setup, settings, n);
    scheme.rates(p, list, 0.0, &[]);
    let mut a = vec![Vector::<D>::zeros(); p.active];
    scheme.forces(p, list, 0.0, &mut a);
    (scheme.kinematics().to_vec(), a)
}

/// `a - b`, element by element.
pub fn minus<const D: usize>(a: &[Vector<D>], b: &[Vector<D>]) -> Vec<Vector<D>> {
    a.iter().zip(b).map(|(a, b)| a - b).collect()
}

/// The pair energy rates of a first loop's kinematics.
pub fn heating(k: &[Kinematics]) -> Vec<Real> {
    k.iter().map(|k| k.pair_energy_rate).collect()
}
