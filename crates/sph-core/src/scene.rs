//! From a [`Case`] to a running solver: particles on lattices, materials, settings, and the one
//! place where the dimension, kernel and formulation named in the case become type parameters.
//! What follows is a [`Solver`] trait object; behind it everything is monomorphised.

use crate::artificial_stress::ArtificialStress;
use crate::case::{
    BodySection, Case, CaseError, DensityName, EnergyName, FormulationName, GradientCorrectionName,
    InitialDensityName, KernelName, Shape, SimulationSection, SmoothingLengthName, ViscosityModel,
    ViscositySwitchName,
};
use crate::conductivity::Conductivity;
use crate::contact::ContactPairs;
use crate::damage::Failure;
use crate::diagnostics::Diagnostics;
use crate::eos::{energy_for_pressure, Eos, EquationOfState};
use crate::error::Instability;
use crate::fields::{Field, FieldData};
use crate::formulation::{Conventional, Discretisation, MovingFrameForm1, MovingFrameForm2, TotalLagrangian};
use crate::hourglass::{Hourglass, HourglassStiffness};
use crate::kernel::{CubicSpline, Kernel, QuinticSpline, WendlandC2, WendlandC4};
use crate::particles::Particles;
use crate::random::SplitMix64;
pub use crate::restart::Restart;
use crate::settings::{EnergyForm, Settings};
use crate::simulation::Simulation;
use crate::state::Checkpoint;
use crate::strength::Strength;
use crate::strength::Tensor;
use crate::terms::Xsph;
use crate::types::{Real, Vector};
use crate::viscosity::{Monaghan, MorrisMonaghan, Viscosity, VonNeumannRichtmyer};
use crate::wall::Wall;

pub use crate::fields::State;

/// A running simulation behind a trait object, whatever its dimension, kernel and formulation.
pub trait Solver: Send {
    /// Spatial dimension.
    fn dimension(&self) -> usize;
    /// Formulation name.
    fn formulation(&self) -> &'static str;
    /// Kernel name.
    fn kernel(&self) -> &'static str;
    /// Simulated time.
    fn time(&self) -> Real;
    /// Steps taken.
    fn steps(&self) -> u64;
    /// The stable step of the next step.
    fn next_dt(&self) -> Real;
    /// Number of particles, boundary particles included.
    fn len(&self) -> usize;
    /// Whether there are no particles.
    fn is_empty(&self) -> bool {
        self.len() == 0
    }
    /// Number of evolving particles.
    fn active(&self) -> usize;
    /// Directed neighbour pairs in the current list.
    fn pairs(&self) -> usize;
    /// How many times the neighbour list has been built since the solver was made (the first
    /// build included): the skin's trade of rebuilds against listed pairs, as a run sees it.
    fn list_builds(&self) -> u64;
    /// How many times the particles were re-sorted by cell since the solver was made (the sort
    /// at its start included; [`crate::particle_order`]).
    fn particle_sorts(&self) -> u64;
    /// One step of the stable size.
    fn step(&mut self) -> Result<(), Instability>;
    /// One step towards `t_end`, landing on it exactly; whether `t_end` is still ahead.
    fn step_towards(&mut self, t_end: Real) -> Result<bool, Instability>;
    /// Advances to exactly `t_end`.
    fn advance_to(&mut self, t_end: Real) -> Result<(), Instability> {
        while self.step_towards(t_end)? {}
        Ok(())
    }
    /// Conserved quantities of the evolving particles.
    fn diagnostics(&self) -> Diagnostics;
    /// The closest pair of particles over their local spacing ([`crate::pairing`]).
    fn closest_pair(&self) -> Option<crate::pairing::ClosestPair>;
    /// A copy of the state: every snapshot field the scene has.
    fn state(&self) -> State;
    /// A copy of one field; `None` where the scene has no such field.
    fn field(&self, field: Field) -> Option<FieldData>;
    /// Sets the velocities at the current time from a flat `N x D` array.
    fn set_velocity(&mut self, velocity: &[Real]) -> Result<(), String>;
    /// Everything needed to continue this run exactly (see [`resume`]).
    fn restart(&self) -> Restart;

    /// The restart state of the particles of ids `ids` (ascending) only: the rows the
    /// processes of a split run exchange ([`crate::domain`]).
    fn rows(&self, ids: &[usize]) -> Restart;
    /// Writes `rows` (from [`Solver::rows`] of another process) over the particles of ids `ids`.
    fn overwrite(&mut self, ids: &[usize], rows: &Restart) -> Result<(), String>;
    /// Makes this solver one process's part of a split run ([`crate::domain::Domain`]).
    fn join(&mut self, domain: crate::domain::Domain);
    /// Each particle's neighbour count (its row in the list), in id order: its cost in a step.
    fn row_lengths(&self) -> Vec<u32>;
    /// The energy guard in force, if any.
    fn energy_guard(&self) -> Option<crate::settings::EnergyGuard>;
    /// Whether nothing outside the evolving particles does work on them (every boundary
    /// particle at rest; rigid walls are conservative), so that the total energy should be kept.
    /// By default: where the energy guard is in force (a split run's).
    fn closed(&self) -> bool {
        self.energy_guard().is_some()
    }
    /// The largest kernel support `K h` of the particles.
    fn largest_support(&self) -> Real;
    /// How many pair loops a step chains ([`crate::scheme::Scheme::chained_loops`]): a particle's
    /// step depends on the particles within this many supports (the MPI halo's width,
    /// [`crate::domain::halo_width`]).
    fn chained_loops(&self) -> usize;
}

/// The restart state of `view`'s particles (in its order) at the clock of `sim`.
fn restart_of<const D: usize, K: Kernel, F: Discretisation>(
    sim: &Simulation<D, K, F>,
    view: &crate::fields::View<'_, D>,
) -> Restart {
    Restart {
        dimension: D,
        particles: view.particles.len(),
        active: view.particles.active,
        time: Simulation::time(sim),
        steps: Simulation::steps(sim),
        step_sizes: [sim.last_dt(), Simulation::next_dt(sim), sim.initial_dt()],
        fields: Field::restart().filter_map(|f| Some((f, f.read(view)?))).collect(),
    }
}

impl<const D: usize, K: Kernel, F: Discretisation> Solver for Simulation<D, K, F> {
    fn dimension(&self) -> usize {
        D
    }
    fn formulation(&self) -> &'static str {
        F::NAME
    }
    fn kernel(&self) -> &'static str {
        K::NAME
    }
    fn time(&self) -> Real {
        Simulation::time(self)
    }
    fn steps(&self) -> u64 {
        Simulation::steps(self)
    }
    fn next_dt(&self) -> Real {
        Simulation::next_dt(self)
    }
    fn len(&self) -> usize {
        self.particles().len()
    }
    fn active(&self) -> usize {
        self.particles().active
    }
    fn pairs(&self) -> usize {
        self.neighbours().list().pairs()
    }
    fn list_builds(&self) -> u64 {
        self.neighbours().builds()
    }
    fn particle_sorts(&self) -> u64 {
        self.order().sorts()
    }
    fn step(&mut self) -> Result<(), Instability> {
        Simulation::step(self)
    }
    fn step_towards(&mut self, t_end: Real) -> Result<bool, Instability> {
        Simulation::step_towards(self, t_end)
    }
    fn closest_pair(&self) -> Option<crate::pairing::ClosestPair> {
        Simulation::closest_pair(self)
    }
    fn diagnostics(&self) -> Diagnostics {
        Simulation::diagnostics(self)
    }
    fn state(&self) -> State {
        State::of(&self.view())
    }
    fn field(&self, field: Field) -> Option<FieldData> {
        field.read(&self.view())
    }
    fn set_velocity(&mut self, velocity: &[Real]) -> Result<(), String> {
        let n = self.particles().len();
        if velocity.len() != n * D {
            return Err(format!("velocity needs {n} x {D} = {} values, got {}", n * D, velocity.len()));
        }
        let v: Vec<Vector<D>> = velocity.chunks_exact(D).map(Vector::<D>::from_column_slice).collect();
        self.set_synchronised_velocity(&v);
        Ok(())
    }
    fn restart(&self) -> Restart {
        restart_of(self, &self.view())
    }
    fn rows(&self, ids: &[usize]) -> Restart {
        let c = Simulation::rows(self, ids);
        let view = crate::fields::View {
            particles: &c.particles,
            last_dt: self.last_dt(),
            solid: c.solid.as_ref(),
            reference: &c.reference,
            smoothing_length_cap: &c.smoothing_length_cap,
            viscosity_switch: self.settings().viscosity_switch.is_some(),
            slots: &[],
        };
        restart_of(self, &view)
    }
    fn overwrite(&mut self, ids: &[usize], rows: &Restart) -> Result<(), String> {
        if rows.particles != ids.len() {
            return Err(format!("{} rows for {} particles", rows.particles, ids.len()));
        }
        let c = rows.checkpoint::<D>(u16::MAX as usize)?;
        Simulation::overwrite(self, ids, &c);
        Ok(())
    }
    fn join(&mut self, domain: crate::domain::Domain) {
        Simulation::join(self, domain)
    }
    fn row_lengths(&self) -> Vec<u32> {
        let list = self.neighbours().list();
        let lengths: Vec<u32> = (0..self.particles().len())
            .map(|slot| if slot < list.rows() { list.of(slot).len() as u32 } else { 0 })
            .collect();
        crate::particle_order::in_id_order(lengths, self.order().slots())
    }
    fn energy_guard(&self) -> Option<crate::settings::EnergyGuard> {
        Simulation::energy_guard(self)
    }
    fn closed(&self) -> bool {
        let p = self.particles();
        p.velocity[p.active..].iter().all(|v| v.norm_squared() == 0.0)
    }
    fn largest_support(&self) -> Real {
        K::SUPPORT * self.particles().smoothing_length.iter().cloned().fold(0.0, Real::max)
    }
    fn chained_loops(&self) -> usize {
        self.scheme().chained_loops()
    }
}

/// Builds the solver a case describes.
pub fn build(case: &Case) -> Result<Box<dyn Solver>, CaseError> {
    build_with(case, &Initial::default())
}

/// Per-particle initial values that replace what the case gives (Python's setters before the
/// first step), each a flat array in particle order, `None` where the case's own stand. The key
/// of an error is the value's name (`density`, ...).
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Initial {
    /// Velocities, `N x D`.
    pub velocity: Option<Vec<Real>>,
    /// Densities, `N` (after the summation start, if the case asks for one).
    pub density: Option<Vec<Real>>,
    /// Specific internal energies, `N`.
    pub internal_energy: Option<Vec<Real>>,
    /// Pressures, `N`: each particle's internal energy follows from its equation of state at its
    /// density (used where `internal_energy` is `None`).
    pub pressure: Option<Vec<Real>>,
    /// Deviatoric stresses `S`, `N x 3 x 3`, symmetric and traceless (solid scenes only).
    pub deviatoric_stress: Option<Vec<Real>>,
}

impl Initial {
    /// Puts the values into `particles` (every one, boundary particles included) with the
    /// checks of their shapes and signs; the deviatoric stresses, checked, come back.
    fn apply<const D: usize>(
        &self,
        particles: &mut Particles<D>,
        materials: &[Eos],
        solid: bool,
    ) -> Result<Option<Vec<Tensor>>, CaseError> {
        let n = particles.len();
        let sized = |name: &str, values: &[Real], width: usize| {
            if values.len() != n * width {
                let shape = if width == 1 { format!("({n},)") } else { format!("({n}, {width})") };
                let got = values.len();
                return Err(CaseError::at(
                    name,
                    format!("needs shape {shape}: {got} values for {n} particles"),
                ));
            }
            match values.iter().position(|v| !v.is_finite()) {
                Some(k) => Err(CaseError::at(name, format!("of particle {} is {}", k / width, values[k]))),
                None => Ok(()),
            }
        };
        if let Some(v) = &self.velocity {
            sized("velocity", v, D)?;
            for (i, v) in v.chunks_exact(D).enumerate() {
                particles.velocity[i] = Vector::<D>::from_column_slice(v);
            }
        }
        if let Some(rho) = &self.density {
            sized("density", rho, 1)?;
            if let Some(i) = rho.iter().position(|&r| r <= 0.0) {
                let message = format!("of particle {i} is {}: densities are positive", rho[i]);
                return Err(CaseError::at("density", message));
            }
            for (th, &r) in particles.thermo.iter_mut().zip(rho) {
                th.density = r;
            }
        }
        match (&self.internal_energy, &self.pressure) {
            (Some(e), _) => {
                sized("internal_energy", e, 1)?;
                if let Some(i) = e.iter().position(|&e| e < 0.0) {
                    let message = format!("of particle {i} is {}: it must be non-negative", e[i]);
                    return Err(CaseError::at("internal_energy", message));
                }
                for (th, &e) in particles.thermo.iter_mut().zip(e) {
                    th.internal_energy = e;
                }
            }
            (None, Some(p)) => {
                sized("pressure", p, 1)?;
                for (i, &p) in p.iter().enumerate() {
                    let eos = &materials[particles.material[i] as usize];
                    let th = &mut particles.thermo[i];
                    let e = energy_of(eos, th.density, p)
                        .map_err(|m| CaseError::at("pressure", format!("of particle {i}: {m}")))?;
                    if !(e >= 0.0) {
                        let message = format!(
                            "of particle {i} ({p:e}) needs a negative internal energy {e:e} at its density"
                        );
                        return Err(CaseError::at("pressure", message));
                    }
                    th.internal_energy = e;
                }
            }
            (None, None) => {}
        }
        let Some(s) = &self.deviatoric_stress else { return Ok(None) };
        if !solid {
            let message = "the scene has no material with strength to carry a stress";
            return Err(CaseError::at("deviatoric_stress", message));
        }
        sized("deviatoric_stress", s, 9)?;
        let tensors: Vec<Tensor> = s.chunks_exact(9).map(Tensor::from_row_slice).collect();
        for (i, t) in tensors.iter().enumerate() {
            // Relative to the tensor's largest component: a deviator read back from a file
            // keeps its symmetry and zero trace to rounding.
            let scale = t.abs().max().max(Real::MIN_POSITIVE);
            if (t - t.transpose()).abs().max() > 1e-12 * scale {
                return Err(CaseError::at("deviatoric_stress", format!("of particle {i} is not symmetric")));
            }
            if t.trace().abs() > 1e-12 * scale {
                let message = format!(
                    "of particle {i} has trace {:e}: a deviator is traceless (the pressure comes from density and energy)",
                    t.trace()
                );
                return Err(CaseError::at("deviatoric_stress", message));
            }
        }
        Ok(Some(tensors))
    }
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

/// Replaces the active particles' densities by their summation densities, keeping each body's
/// given pressure (or internal energy); in a body with a smoothed interface, each particle's own
/// pressure; in a listed body, each particle's own internal energy or pressure where the list
/// gives one.
pub fn start_from_summation_density<const D: usize, K: Kernel>(
    case: &Case,
    particles: &mut Particles<D>,
    materials: &[Eos],
) {
    let mut rho = vec![0.0; particles.active];
    crate::summation::summation_density_in::<D, K>(
        &particles.position,
        &particles.mass,
        &particles.smoothing_length,
        particles.periodic,
        particles.symmetry,
        &mut rho,
    );
    let smoothed = |name: &str| case.interfaces.iter().any(|c| c.bodies.iter().any(|b| b == name));
    // A listed body keeps its particles' own energies, or their own pressures.
    let table = |k: usize| case.inputs.tables.get(&k);
    for (i, &r) in rho.iter().enumerate() {
        let k = particles.body[i] as usize;
        let body = &case.bodies[k];
        let eos = &materials[particles.material[i] as usize];
        let th = &mut particles.thermo[i];
        if table(k).is_some_and(|t| t.internal_energy.is_some()) {
            th.density = r;
            continue;
        }
        if smoothed(&body.name) || table(k).is_some_and(|t| t.pressure.is_some()) {
            let p = eos.pressure(th.density, th.internal_energy);
            th.density = r;
            if let Some(e) = energy_for_pressure(eos, r, p) {
                th.internal_energy = e.max(0.0);
            }
            continue;
        }
        th.density = r;
        if let (Some(p), None) = (body.pressure, body.internal_energy) {
            if let Some(e) = energy_for_pressure(&materials[particles.material[i] as usize], r, p) {
                th.internal_energy = e.max(0.0);
            }
        }
    }
}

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
        axisymmetric: case.domain.axisymmetric,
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

/// Every particle starts on the material side of every wall.
fn check_walls<const D: usize>(
    case: &Case,
    particles: &Particles<D>,
    walls: &[Wall<D>],
) -> Result<(), CaseError> {
    for (k, wall) in walls.iter().enumerate() {
        if let Some(i) = (0..particles.len()).find(|&i| wall.distance_of(&particles.position[i]) <= 0.0) {
            let body = &case.bodies[particles.body[i] as usize].name;
            return Err(CaseError::at(
                format!("walls[{k}].point"),
                format!(
                    "body `{body}` has particles behind this wall (at {:?}): move the wall or flip its `normal`",
                    particles.position[i].as_slice()
                ),
            ));
        }
    }
    Ok(())
}

/// The periodic axes of `case` (`[domain.periodic]`), if any.
pub fn periodic<const D: usize>(case: &Case) -> Option<crate::boundary::Periodic<D>> {
    let axes = case.domain.periodic.axes();
    crate::boundary::Periodic::new(std::array::from_fn(|a| axes[a].map(|[min, max]| (min, max))))
}

/// Along each periodic axis every particle is inside the box, `[min, max)`, and where bodies
/// reach both faces the lattice continues across them: the particles nearest the two faces are
/// one spacing apart through the face (a period that is not a whole number of spacings leaves a
/// gap or a crush there, a pressure jump the run would start with). The spacing is each
/// particle's `(m / rho)^(1/D)`; a jittered body is allowed its jitter on either side.
fn check_periodic<const D: usize>(case: &Case, particles: &Particles<D>) -> Result<(), CaseError> {
    let Some(b) = particles.periodic else { return Ok(()) };
    let axis = ["x", "y", "z"];
    let name = |i: usize| &case.bodies[particles.body[i] as usize];
    let spacing = |i: usize| (particles.mass[i] / particles.thermo[i].density).abs().powf(1.0 / D as Real);
    let jitter = |i: usize| name(i).jitter.unwrap_or(0.0);
    for (a, name_of_axis) in axis.iter().enumerate().take(D) {
        let Some((lo, hi)) = b.faces(a) else { continue };
        let key = format!("domain.periodic.{name_of_axis}");
        let x = |i: usize| particles.position[i][a];
        if let Some(i) = (0..particles.len()).find(|&i| !(x(i) >= lo && x(i) < hi)) {
            return Err(CaseError::at(
                key,
                format!(
                    "body `{}` has a particle outside the periodic box [{lo}, {hi}) along {} (at {}): \
                     keep every body inside the box",
                    name(i).name,
                    name_of_axis,
                    x(i)
                ),
            ));
        }
        let nearest = |gap: &dyn Fn(usize) -> Real| {
            (0..particles.len()).min_by(|&i, &j| gap(i).total_cmp(&gap(j))).expect("particles")
        };
        let (first, last) = (nearest(&|i| x(i) - lo), nearest(&|i| hi - x(i)));
        let (d_lo, d_hi) = (x(first) - lo, hi - x(last));
        let (s_lo, s_hi) = (spacing(first), spacing(last));
        if d_lo >= s_lo || d_hi >= s_hi {
            continue; // a face with no material at it: vacuum across
        }
        let want = 0.5 * (s_lo + s_hi);
        let tolerance = (1e-6 + jitter(first) + jitter(last)) * want;
        if ((d_lo + d_hi) - want).abs() > tolerance {
            return Err(CaseError::at(
                key,
                format!(
                    "the period {} does not tile the bodies: across the faces the particles of `{}` \
                     and `{}` are {:e} apart, not one spacing ({want:e}); make max - min a whole \
                     number of spacings, with the bodies filling the box",
                    hi - lo,
                    name(last).name,
                    name(first).name,
                    d_lo + d_hi
                ),
            ));
        }
    }
    Ok(())
}

/// The symmetry planes of `case` (`[domain] symmetry`), each on the side of the bodies'
/// particles, and the particles kept: a plane at the bodies' face has them all on one side; a
/// plane through their middle (no particle on it, and the particles below it the mirror images
/// of those above) keeps those above it, the others being their images. A plane with particles
/// on both sides otherwise cuts a body off-centre, an error; of two planes normal to one axis
/// the bodies must lie between.
fn symmetry<const D: usize>(
    case: &Case,
    particles: &mut Particles<D>,
) -> Result<Option<crate::boundary::Mirrors<D>>, CaseError> {
    let (mut lower, mut upper) = ([None; D], [None; D]);
    for (k, plane) in case.domain.symmetry.iter().enumerate() {
        let (a, at) = (plane.axis.index(), plane.at);
        let key = format!("domain.symmetry[{k}].at");
        let x = |p: &Particles<D>, i: usize| p.position[i][a];
        let above: Vec<usize> = (0..particles.len()).filter(|&i| x(particles, i) > at).collect();
        let below = (0..particles.len()).filter(|&i| x(particles, i) < at).count();
        if above.len() + below < particles.len() || (!above.is_empty() && below > 0) {
            if !is_mirror_symmetric(particles, a, at) {
                let i = (0..particles.len()).find(|&i| x(particles, i) <= at).unwrap_or(0);
                let body = &case.bodies[particles.body[i] as usize].name;
                return Err(CaseError::at(
                    key,
                    format!(
                        "the plane cuts body `{body}` off-centre ({} particles above it, {below} below, \
                         {} on it): put it at the bodies' face, or through their middle where the \
                         particles on one side are the mirror images of those on the other",
                        above.len(),
                        particles.len() - above.len() - below
                    ),
                ));
            }
            *particles = particles.select(&above);
        }
        let side = if !particles.is_empty() && x(particles, 0) > at { &mut lower } else { &mut upper };
        if side[a].is_some() {
            return Err(CaseError::at(key, "two planes with the bodies on the same side of both: keep one"));
        }
        side[a] = Some(at);
    }
    // The axis of an axisymmetric run: the mirror x = 0 (the case refuses other planes along x).
    if case.domain.axisymmetric {
        lower[0] = Some(0.0);
    }
    Ok(crate::boundary::Mirrors::new(lower, upper))
}

/// Whether the particles are mirror images of each other across the plane `x_a = at`, none on
/// it: each particle's image is a particle of the same body, to 1e-9 of the smallest spacing.
fn is_mirror_symmetric<const D: usize>(particles: &Particles<D>, a: usize, at: Real) -> bool {
    let spacing = (0..particles.len())
        .map(|i| (particles.mass[i] / particles.thermo[i].density).abs().powf(1.0 / D as Real))
        .fold(Real::INFINITY, Real::min);
    if !(spacing > 0.0 && spacing.is_finite()) {
        return false;
    }
    let cell = |x: &crate::types::Vector<D>, body: i32| -> (Vec<i64>, i32) {
        (x.iter().map(|c| (c / (1e-6 * spacing)).round() as i64).collect(), body)
    };
    let sites: std::collections::HashSet<(Vec<i64>, i32)> =
        (0..particles.len()).map(|i| cell(&particles.position[i], particles.body[i])).collect();
    (0..particles.len()).all(|i| {
        let mut y = particles.position[i];
        y[a] = 2.0 * at - y[a];
        (y[a] - particles.position[i][a]).abs() > 1e-6 * spacing
            && sites.contains(&cell(&y, particles.body[i]))
    })
}

/// Each periodic length exceeds twice the neighbour search radius (the largest kernel support
/// plus the skin), so that a pair meets through one image only.
fn check_periodic_radius<const D: usize, K: Kernel>(
    particles: &Particles<D>,
    settings: &Settings,
) -> Result<(), CaseError> {
    let support = K::SUPPORT * particles.smoothing_length.iter().cloned().fold(0.0, Real::max);
    let radius = support * (1.0 + settings.skin_fraction);
    // Two planes normal to one axis: each pair meets the image across the nearer one only.
    if let Some(m) = particles.symmetry {
        for a in 0..D {
            if let Some((lo, hi)) = m.slab(a) {
                if 2.0 * radius >= hi - lo {
                    return Err(CaseError::at(
                        "domain.symmetry",
                        format!(
                            "two planes normal to axis {a} are {} apart, not more than twice the \
                             neighbour search radius {radius:e}: move them apart or refine the spacing",
                            hi - lo
                        ),
                    ));
                }
            }
        }
    }
    let Some(b) = particles.periodic else { return Ok(()) };
    for (a, key) in ["x", "y", "z"].iter().enumerate().take(D) {
        let Some((lo, hi)) = b.faces(a) else { continue };
        if 2.0 * radius >= hi - lo {
            return Err(CaseError::at(
                format!("domain.periodic.{key}"),
                format!(
                    "the period {} is not longer than twice the neighbour search radius {radius:e} \
                     (the kernel support {support:e} plus the skin, simulation.neighbour_skin): \
                     lengthen the box or use a finer spacing",
                    hi - lo
                ),
            ));
        }
    }
    Ok(())
}

/// The particles of every body (boundary bodies last) and the materials they index.
pub fn particles<const D: usize>(case: &Case) -> Result<(Particles<D>, Vec<Eos>), CaseError> {
    let materials: Vec<Eos> = materials(case);
    let mut particles = Particles::<D>::default();
    let mut boundary = Vec::new();
    for (k, body) in case.bodies.iter().enumerate() {
        let material = case.materials.iter().position(|m| m.name == body.material).unwrap_or(0);
        let n = fill_body::<D>(&mut particles, case, k, body, material, &materials[material])?;
        boundary.extend(std::iter::repeat_n(body.boundary, n));
    }
    particles.partition_boundary(&boundary);
    if particles.active == 0 {
        return Err(CaseError::at("bodies", "every body is a boundary: at least one must evolve"));
    }
    particles.periodic = periodic::<D>(case);
    check_periodic(case, &particles)?;
    particles.symmetry = symmetry::<D>(case, &mut particles)?;
    crate::interface::smooth(case, &mut particles, &materials);
    Ok((particles, materials))
}

fn fill_body<const D: usize>(
    particles: &mut Particles<D>,
    case: &Case,
    k: usize,
    body: &BodySection,
    material: usize,
    eos: &Eos,
) -> Result<usize, CaseError> {
    let dx = body.spacing.unwrap_or(case.simulation.spacing);
    let h = case.simulation.smoothing_length_factor * dx;
    let key = |field: &str| format!("bodies[{k}].{field}");
    // The body's own energy at a density: its `internal_energy`, or what its `pressure` gives.
    let body_energy = |rho: Real| match (body.pressure, body.internal_energy) {
        (_, Some(e)) => Ok(e),
        (Some(p), None) => energy_of(eos, rho, p).map_err(|m| CaseError::at(key("pressure"), m)),
        (None, None) => Ok(0.0),
    };
    let velocity = body.velocity.as_ref().map_or(Vector::<D>::zeros(), |v| Vector::<D>::from_column_slice(v));
    if body.shape.is_list() {
        let Some(table) = case.inputs.tables.get(&k) else {
            return Err(CaseError::at(
                key("shape"),
                match &body.shape {
                    Shape::Arrays {} => "`arrays` bodies are made by Python's `Case.add_body`; in a case file, list the particles in a file and use `type = \"particles\"`".to_owned(),
                    _ => format!("the file `{}` was not read with the case (the `sph` command and Python's `Case` read a case's files; in Rust, call `sph_io::inputs::load`)", body.shape.file().unwrap_or_default()),
                },
            ));
        };
        return fill_from_table(particles, case, k, body, material, eos, table, &body_energy);
    }
    let rho = body.density;
    let e = body_energy(rho)?;
    if !(e >= 0.0 && e.is_finite()) {
        return Err(CaseError::at(key("pressure"), format!("gives a negative internal energy {e:e}")));
    }
    let mesh = case.inputs.meshes.get(&k).map(|m| &**m);
    if matches!(body.shape, Shape::Mesh { .. }) && mesh.is_none() {
        return Err(CaseError::at(
            key("shape.file"),
            format!(
                "the mesh `{}` was not read with the case (the `sph` command and Python's `Case` read a case's files; in Rust, call `sph_io::inputs::load`)",
                body.shape.file().unwrap_or_default()
            ),
        ));
    }
    let (lo, hi) = crate::geometry::bounds(&body.shape, mesh).expect("a lattice shape has bounds");
    let estimate: Real = lo.iter().zip(&hi).map(|(a, b)| (b - a) / dx + 1.0).product();
    if estimate > 2e8 {
        // The key that sets this body's spacing: its own, or the case's.
        let spacing = if body.spacing.is_some() { key("spacing") } else { "simulation.spacing".to_string() };
        return Err(CaseError::at(
            spacing,
            format!("body `{}` would make about {estimate:.1e} particles: use a coarser spacing", body.name),
        ));
    }
    let lattice = crate::geometry::sites::<D>(&body.shape, dx, mesh);
    if lattice.is_empty() {
        return Err(CaseError::at(
            key("shape"),
            format!("holds no particle at spacing {dx}: make it larger or the spacing smaller"),
        ));
    }
    let mass = rho * dx.powi(D as i32);
    if case.domain.axisymmetric {
        if let Some(x) = lattice.iter().find(|x| x[0] <= 0.0) {
            return Err(CaseError::at(
                key("shape"),
                format!(
                    "has a particle at r = x = {:e} in an axisymmetric case: the bodies are the (r, z) \
                     section at r > 0, the axis x = 0 being a mirror (shift the body, or make it \
                     start at x = 0 so that its first particles sit at x = dx / 2)",
                    x[0]
                ),
            ));
        }
    }
    // An axisymmetric particle is a ring: `2 pi r` times its section's mass.
    let ring = |x: &Vector<D>| if case.domain.axisymmetric { std::f64::consts::TAU * x[0] } else { 1.0 };
    let field = VelocityField::<D>::of(body, &lo, &hi);
    let mut jitter =
        body.jitter.filter(|&j| j > 0.0).map(|j| (j * dx, SplitMix64::new(body.seed.unwrap_or(0), k)));
    for &site in &lattice {
        let mut x = site;
        if let Some((amplitude, rng)) = jitter.as_mut() {
            for a in 0..D {
                x[a] += *amplitude * (2.0 * rng.uniform() - 1.0);
            }
        }
        let mass = if case.domain.axisymmetric { ring(&x) * mass } else { mass };
        particles.push(x, velocity + field.at(&x), mass, rho, e, h, k as i32, material as u16);
    }
    Ok(lattice.len())
}

/// The specific internal energy that gives pressure `p` at density `rho`.
fn energy_of(eos: &Eos, rho: Real, p: Real) -> Result<Real, String> {
    if let Some(e) = energy_for_pressure(eos, rho, p) {
        return Ok(e);
    }
    let a = eos.pressure(rho, 0.0);
    if (p - a).abs() <= 1e-12 * p.abs().max(a.abs()).max(1e-300) {
        Ok(0.0)
    } else {
        Err(format!(
            "this material's pressure does not depend on energy (it is {a:e} at density {rho}): remove `pressure`"
        ))
    }
}

/// The particles of a body listed in a table (see [`crate::particle_table`] for what each
/// column replaces).
#[allow(clippy::too_many_arguments)]
fn fill_from_table<const D: usize>(
    particles: &mut Particles<D>,
    case: &Case,
    k: usize,
    body: &BodySection,
    material: usize,
    eos: &Eos,
    table: &crate::particle_table::ParticleTable,
    body_energy: &dyn Fn(Real) -> Result<Real, CaseError>,
) -> Result<usize, CaseError> {
    let key = format!("bodies[{k}].shape");
    table.check(D).map_err(|m| CaseError::at(&key, m))?;
    let dx = body.spacing.unwrap_or(case.simulation.spacing);
    let n = table.len();
    let x: Vec<Vector<D>> = table.position.chunks_exact(D).map(Vector::<D>::from_column_slice).collect();
    let mut lo = vec![Real::INFINITY; D];
    let mut hi = vec![Real::NEG_INFINITY; D];
    for p in &x {
        for a in 0..D {
            (lo[a], hi[a]) = (lo[a].min(p[a]), hi[a].max(p[a]));
        }
    }
    let field = VelocityField::<D>::of(body, &lo, &hi);
    let uniform = body.velocity.as_ref().map_or(Vector::<D>::zeros(), |v| Vector::<D>::from_column_slice(v));
    let src = &table.source;
    for i in 0..n {
        let v = match &table.velocity {
            Some(v) => Vector::<D>::from_column_slice(&v[i * D..(i + 1) * D]),
            None => uniform + field.at(&x[i]),
        };
        let rho = table.density.as_ref().map_or(body.density, |d| d[i]);
        let e = match (&table.internal_energy, &table.pressure) {
            (Some(e), _) => e[i],
            (None, Some(p)) => energy_of(eos, rho, p[i])
                .map_err(|m| CaseError::at(&key, format!("`{src}`: column `pressure`, row {i}: {m}")))?,
            (None, None) => body_energy(rho)?,
        };
        if !(e >= 0.0 && e.is_finite()) {
            return Err(CaseError::at(
                &key,
                format!("`{src}`: row {i} gets a negative internal energy {e:e} from its pressure"),
            ));
        }
        let m = match (&table.mass, &table.volume) {
            (Some(m), _) => m[i],
            (None, Some(vol)) => vol[i] * rho,
            (None, None) => rho * dx.powi(D as i32),
        };
        let h =
            table.smoothing_length.as_ref().map_or(case.simulation.smoothing_length_factor * dx, |h| h[i]);
        particles.push(x[i], v, m, rho, e, h, k as i32, material as u16);
    }
    Ok(n)
}

/// A body's `angular_velocity` and `velocity_gradient` as one linear field about the centre of
/// the box `lo..hi` around it, `v(x) = G (x - c)` with the rotation's skew part in `G`, plus its
/// `radial_velocity`, `speed (x - p) / |x - p|` about its own point `p`.
struct VelocityField<const D: usize> {
    gradient: crate::types::Matrix<D>,
    centre: Vector<D>,
    radial: Option<(Real, Vector<D>)>,
}

impl<const D: usize> VelocityField<D> {
    fn of(body: &BodySection, min: &[Real], max: &[Real]) -> Self {
        let mut gradient = crate::types::Matrix::<D>::zeros();
        if let Some(g) = &body.velocity_gradient {
            for (r, row) in g.iter().enumerate().take(D) {
                for (c, &v) in row.iter().enumerate().take(D) {
                    gradient[(r, c)] = v;
                }
            }
        }
        if let (Some(w), 2) = (body.angular_velocity, D) {
            gradient[(0, 1)] -= w;
            gradient[(1, 0)] += w;
        }
        let centre = Vector::<D>::from_fn(|a, _| 0.5 * (min[a] + max[a]));
        let radial =
            body.radial_velocity.as_ref().map(|r| (r.speed, Vector::<D>::from_fn(|a, _| r.centre[a])));
        Self { gradient, centre, radial }
    }

    fn at(&self, x: &Vector<D>) -> Vector<D> {
        let linear = self.gradient * (x - self.centre);
        match self.radial {
            Some((speed, p)) if x != &p => linear + (x - p).normalize() * speed,
            _ => linear,
        }
    }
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
