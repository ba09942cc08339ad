//! A simulation's start: its scheme built from the scene's models, the neighbour list, the
//! first accelerations and stable step, and the variables the models declare.

use crate::contact::ContactPairs;
use crate::damage::{Failure, Origin};
use crate::eos::{Eos, EquationOfState};
use crate::error::Instability;
use crate::formulation::Discretisation;
use crate::kernel::Kernel;
use crate::neighbours::NeighbourSearch;
use crate::particle_order::ParticleOrder;
use crate::particles::Particles;
use crate::scheme::{self, with_shear, Scheme};
use crate::settings::Settings;
use crate::state::SolidState;
use crate::strength::{Strength, Tensor};
use crate::types::{Real, Vector};
use crate::variables::{Internal, Variable};
use crate::wall::Wall;
use std::marker::PhantomData;

use super::{pair_support, Simulation};

impl<const D: usize, K: Kernel, F: Discretisation> Simulation<D, K, F> {
    /// Starts a simulation at `t = 0`: evaluates the equation of state, builds the neighbour list,
    /// and computes the initial accelerations and stable step.
    pub fn new(
        particles: Particles<D>,
        materials: Vec<Eos>,
        settings: Settings,
    ) -> Result<Self, Instability> {
        let strength = vec![Strength::None; materials.len()];
        Self::with_strength(particles, materials, strength, ContactPairs::none(), Vec::new(), settings)
    }

    /// Starts a simulation whose materials may have strength (`strength[k]` for material `k`)
    /// and whose bodies may meet through `contact`. A scene is solid when any material has
    /// strength; only then does it carry stress tensors and run the strength code. `walls` are
    /// rigid planes every particle meets.
    pub fn with_strength(
        particles: Particles<D>,
        materials: Vec<Eos>,
        strength: Vec<Strength>,
        contact: ContactPairs,
        walls: Vec<Wall<D>>,
        settings: Settings,
    ) -> Result<Self, Instability> {
        let failure = vec![Failure::default(); materials.len()];
        Self::with_initial_stress(particles, materials, strength, failure, contact, walls, settings, None)
    }

    /// As [`Simulation::with_strength`], with each material's failure (damage and pressure
    /// cutoff) and each particle's initial deviatoric stress `S` (zero when `None`; ignored in a
    /// scene without strength). The scene's particles carry the variables its materials'
    /// models declare ([`crate::variables`]), each starting at its model's initial value (zero
    /// for the particles of a material whose models do not declare it).
    #[allow(clippy::too_many_arguments)]
    pub fn with_initial_stress(
        mut particles: Particles<D>,
        materials: Vec<Eos>,
        strength: Vec<Strength>,
        failure: Vec<Failure>,
        contact: ContactPairs,
        walls: Vec<Wall<D>>,
        settings: Settings,
        deviatoric: Option<Vec<Tensor>>,
    ) -> Result<Self, Instability> {
        let n = particles.len();
        let solid = strength.iter().any(|s| *s != Strength::None);
        for (th, &mat) in particles.thermo.iter_mut().zip(&particles.material) {
            let eos = &materials[mat as usize];
            th.pressure = eos.pressure(th.density, th.internal_energy);
            th.sound_speed = with_shear(
                eos.sound_speed(th.density, th.internal_energy, th.pressure),
                strength[mat as usize].shear_modulus(),
                th.density,
            );
            th.viscous_pressure = 0.0;
        }
        // Boundary particles keep their h; their cap is that h.
        let active = particles.active;
        let h_cap = (particles.smoothing_length.iter().enumerate())
            .map(|(i, &h)| if i < active { settings.smoothing_length_growth * h } else { h })
            .collect();
        let deviatoric = deviatoric.filter(|s| s.len() == n).unwrap_or_else(|| vec![Tensor::zeros(); n]);
        let state = solid.then(|| SolidState {
            deviatoric,
            internal: initial_variables(&particles.material, &volumes(&particles), &strength, &failure),
            reference_density: vec![],
        });
        let reference = if solid { particles.position.clone() } else { vec![] };
        let models = Models { materials, strength, failure, contact };
        let scheme = build_scheme::<D, K, F>(&particles, models, state, reference, &settings);
        let mut sim = Self::around(particles, scheme, walls, settings, h_cap);
        // The rates first: they find the gradient correction the forces use.
        sim.scheme.rates(&sim.particles, sim.search.list(), 0.0, &sim.h_cap);
        sim.forces(0.0);
        sim.next_dt = sim.scheme.start_step(&sim.particles);
        sim.initial_dt = sim.next_dt;
        sim.check(0)?;
        sim.energy_guard = sim.new_energy_guard();
        Ok(sim)
    }

    /// The simulation of `particles` with `scheme` at `t = 0`, its neighbour list built.
    pub(super) fn around(
        mut particles: Particles<D>,
        scheme: Box<dyn Scheme<D>>,
        walls: Vec<Wall<D>>,
        settings: Settings,
        h_cap: Vec<Real>,
    ) -> Self {
        // The switch's alpha starts at its floor (off in smooth flow; the source raises it within
        // a step at a shock). A resumed run keeps the alpha of its restart folder; one written
        // without the switch starts from the floor too.
        match settings.viscosity_switch {
            Some(switch) if particles.viscosity_alpha.len() != particles.len() => {
                particles.viscosity_alpha = vec![switch.alpha_min; particles.len()];
            }
            Some(_) => {}
            None => particles.viscosity_alpha.clear(),
        }
        let support = K::SUPPORT * particles.smoothing_length.iter().cloned().fold(0.0, Real::max);
        // The skin only decides when the list is rebuilt, never what the sums add.
        let search = NeighbourSearch::new(support.max(Real::MIN_POSITIVE), settings.skin_fraction * support)
            .with_periodic(particles.periodic)
            .with_symmetry(particles.symmetry);
        if let Some(b) = particles.periodic {
            particles.position.iter_mut().for_each(|x| b.wrap(x));
        }
        let order = ParticleOrder::new(smallest_spacing(&particles), settings.reorder_threshold);
        let mut sim = Self {
            particles,
            settings,
            search,
            h_cap,
            time: 0.0,
            steps: 0,
            last_dt: 0.0,
            next_dt: Real::INFINITY,
            initial_dt: Real::INFINITY,
            energy_guard: None,
            scheme,
            walls,
            drift: Vec::new(),
            order,
            domain: None,
            _scheme: PhantomData,
        };
        sim.resort();
        let support = pair_support::<D, K>(&sim.particles, sim.order.ids());
        sim.search.build_per_pair(&sim.particles.position, sim.scheme.evolving(), support);
        sim
    }
}

/// The material models of a scene, each list by material, and its contact pairs.
pub(super) struct Models {
    pub(super) materials: Vec<Eos>,
    pub(super) strength: Vec<Strength>,
    pub(super) failure: Vec<Failure>,
    pub(super) contact: ContactPairs,
}

/// The variables the materials' models declare, for particles of materials `material` and
/// volumes `volume` (at set-up; their ids are their indices), each at its model's initial value.
pub fn initial_variables(
    material: &[u16],
    volume: &[Real],
    strength: &[Strength],
    failure: &[Failure],
) -> Internal {
    let declared: Vec<Variable> = (strength.iter().flat_map(|s| s.variables()))
        .chain(failure.iter().flat_map(|f| f.variables()))
        .copied()
        .collect();
    Internal::new(&declared, material.len(), |i, v| {
        let m = material[i] as usize;
        if strength[m].variables().contains(&v) {
            strength[m].initial(v)
        } else if failure[m].variables().contains(&v) {
            failure[m].damage.initial(v, &Origin { id: i, volume: volume[i] })
        } else {
            0.0
        }
    })
}

/// Each particle's volume `m / rho`.
pub(super) fn volumes<const D: usize>(particles: &Particles<D>) -> Vec<Real> {
    particles.mass.iter().zip(&particles.thermo).map(|(m, th)| m / th.density).collect()
}

/// Builds the scheme of a scene: a solid's where the scene carries a solid state, a fluid's
/// otherwise.
pub(super) fn build_scheme<const D: usize, K: Kernel, F: Discretisation>(
    particles: &Particles<D>,
    models: Models,
    state: Option<SolidState>,
    reference: Vec<Vector<D>>,
    settings: &Settings,
) -> Box<dyn Scheme<D>> {
    let Models { materials, strength, failure, contact } = models;
    match state {
        Some(state) if F::TOTAL_LAGRANGIAN => {
            let setup = scheme::solid::SolidSetup { materials, strength, failure, contact, state, reference };
            scheme::total_lagrangian::build::<D, K>(setup, settings, particles)
        }
        Some(state) => {
            let setup = scheme::solid::SolidSetup { materials, strength, failure, contact, state, reference };
            scheme::solid::build::<D, K, F>(setup, settings, particles.len())
        }
        None => scheme::gas::build::<D, K, F>(materials, settings, particles.active),
    }
}

/// The smallest spacing `(m / rho)^(1/D)` of the evolving particles: the side of the cells the
/// particles are sorted by (0 where there is none to measure, which turns the sorting off).
pub(super) fn smallest_spacing<const D: usize>(particles: &Particles<D>) -> Real {
    let spacing = (0..particles.active)
        .map(|i| (particles.mass[i] / particles.thermo[i].density).abs().powf(1.0 / D as Real))
        .filter(|s| s.is_finite() && *s > 0.0)
        .fold(Real::INFINITY, Real::min);
    if spacing.is_finite() {
        spacing
    } else {
        0.0
    }
}
