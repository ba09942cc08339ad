//! The central-difference time integrator and the pipeline of one step.
//!
//! State between steps: positions `x^n`, velocities `v^{n-1/2}`, accelerations `a^n`, density,
//! energy and pressure at `t^n`. One step of size `dt = dt^{n+1/2}`:
//!
//! 1. **kick**: `v^{n+1/2} = v^{n-1/2} + (dt^{n-1/2} + dt^{n+1/2}) / 2 a^n`;
//! 2. **drift**: `x^{n+1} = x^n + dt v^{n+1/2}` (boundary particles drift with their own velocity);
//! 3. **neighbours**: rebuild the list if a particle has moved more than half the skin;
//! 4. **kinematics** (pair loop 1, at the half step): the formulation's divergence, hence
//!    `rho^{n+1} = rho^n + dt d rho/dt`, the viscous pressure `q^{n+1/2}`, and the energy with the
//!    time-centred work `de = -((p^n + p^{n+1}) / 2 + q) / rho^{n+1/2} div v dt`, solved in closed
//!    form because every equation of state is affine in `e`; then `p^{n+1}`, `c^{n+1}`;
//! 5. **forces** (pair loop 2, at `x^{n+1}`): `a^{n+1}`;
//! 6. **stable step** for the next step, `dt_i = C h_i / (Q_i + sqrt(Q_i^2 + c_i^2) + max_j |v_ij|)`
//!    (Q: the von Neumann-Richtmyer signal speed; with Monaghan's viscosity the denominator is
//!    `c_i + max_j |v_ij| + 1.2 (alpha c_i + beta max_j |v_ij|)`). Relative rather than absolute speed keeps the step, and so
//!    the whole run, invariant under a uniform translation.
//!
//! This is the scheme of explicit finite element codes (Belytschko, Liu and Moran 2000, box 6.1),
//! which the paper uses for both formulations.
//!
//! # References
//! - Belytschko T, Liu W K, Moran B, *Nonlinear Finite Elements for Continua and Structures*,
//!   Wiley (2000), section 6.2.

use std::marker::PhantomData;

use crate::artificial_stress::ArtificialStress;
use crate::contact::ContactPairs;
use crate::diagnostics::Diagnostics;
use crate::eos::{Eos, EquationOfState};
use crate::error::Instability;
use crate::formulation::Discretisation;
use crate::hourglass::{Hourglass, HourglassStiffness};
use crate::kernel::Kernel;
use crate::neighbours::NeighbourSearch;
use crate::parallel;
use crate::particles::Particles;
use crate::rates::{self, Kinematics};
use crate::strength::{Strength, Tensor};
use crate::types::Matrix;
use crate::types::{Real, Vector};
use crate::viscosity::{Monaghan, Viscosity, VonNeumannRichtmyer};
use crate::wall::Wall;

/// Which discrete energy equation a run integrates.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum EnergyForm {
    /// `de_i/dt = (1/rho_i) (sigma_i - q_i I) : D_i` with the formulation's own `D_i`,
    /// integrated with the time-centred pressure.
    #[default]
    Formulation,
    /// The symmetric conventional form
    /// `de_i/dt = -1/2 sum_j m_j (sigma_i/rho_i^2 + sigma_j/rho_j^2) : (v_ij (x) gW)`.
    Symmetric,
}

/// Integration settings of a run.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Settings {
    /// Courant number `C` of the stable step.
    pub courant: Real,
    /// The energy equation.
    pub energy: EnergyForm,
    /// Artificial viscosity.
    pub viscosity: Viscosity,
    /// Verlet skin of the neighbour list as a fraction of the largest initial kernel radius. It
    /// decides only how often the list is rebuilt, never what the sums add (pairs in the skin
    /// contribute nothing). The default 0.2 rebuilds half as often as 0.1 where a step moves the
    /// fastest particle by a few percent of the support (Sod, the Taylor bar), and costs about as
    /// much as it saves in the 2D block impact (docs/performance.md).
    pub skin_fraction: Real,
    /// `Some(eta)`: adapt each active particle's smoothing length to its density,
    /// `h = eta (m / rho)^(1/D)`, capped at [`MAX_SMOOTHING_GROWTH`] times its initial value;
    /// `None`: keep the initial `h` (the paper's assumption).
    pub adaptive_smoothing: Option<Real>,
    /// Monaghan's artificial stress against the tensile instability (solid scenes); `None`: off.
    pub artificial_stress: Option<ArtificialStress>,
    /// `Some(f)`: stop the run as unstable once the total energy has grown by more than `f`
    /// times its initial scale (see [`EnergyGuard`]); `None`: off.
    pub energy_growth_limit: Option<Real>,
    /// Correct the kernel gradient after Bonet and Lok (1999), in the velocity gradient and the
    /// momentum equation alike (solid scenes; see [`rates::solid_kinematics`]).
    pub gradient_correction: bool,
    /// The hourglass viscosity of [`crate::hourglass`] (solid scenes); `None`: off.
    pub hourglass: Option<Hourglass>,
    /// The hourglass stiffness of [`crate::hourglass`] (solid scenes); `None`: off.
    pub hourglass_stiffness: Option<HourglassStiffness>,
}

/// The default of [`Settings::energy_growth_limit`]. Conservative runs stay within a few percent
/// (the block impact at Courant 1.1: 2%, at 1.2: 4 to 15%); a step past the stability limit
/// gains 40% of the initial energy within a microsecond and thousands of percent soon after
/// (docs/stability.md).
pub const DEFAULT_ENERGY_GROWTH_LIMIT: Real = 0.25;

/// The energy half of the instability detector. A run whose total energy `E` (kinetic plus
/// internal, of the active particles) rises above `E_0 + f S`, with `S` the initial kinetic plus
/// absolute internal energy, is unstable, even while every particle still looks physical: this is
/// how a step too long for the scene shows before anything turns NaN. It applies only where
/// nothing outside the active particles does work: the boundary particles are at rest (rigid
/// walls and contact are conservative). Growth is checked; losses are dissipation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct EnergyGuard {
    /// The total energy at the start of the run (or of its resumption).
    pub initial: Real,
    /// The scale `S` the growth is measured in.
    pub scale: Real,
    /// The fraction `f`.
    pub limit: Real,
}

impl Default for Settings {
    fn default() -> Self {
        Self {
            courant: 0.6,
            energy: EnergyForm::Formulation,
            viscosity: Viscosity::VonNeumannRichtmyer(VonNeumannRichtmyer::default()),
            skin_fraction: 0.2,
            adaptive_smoothing: None,
            artificial_stress: None,
            energy_growth_limit: Some(DEFAULT_ENERGY_GROWTH_LIMIT),
            gradient_correction: false,
            hourglass: None,
            hourglass_stiffness: None,
        }
    }
}

/// A running simulation of `D`-dimensional particles with kernel `K` and formulation `F`.
#[derive(Clone, Debug)]
pub struct Simulation<const D: usize, K: Kernel, F: Discretisation> {
    particles: Particles<D>,
    materials: Vec<Eos>,
    settings: Settings,
    search: NeighbourSearch<D>,
    kinematics: Vec<Kinematics>,
    stable_dt: Vec<Real>,
    /// The largest smoothing length each particle may adapt to.
    h_cap: Vec<Real>,
    /// The largest kernel radius `k h` now; changes only with adaptive smoothing.
    support: Real,
    time: Real,
    steps: u64,
    /// `dt^{n-1/2}`, the last step taken (zero before the first).
    last_dt: Real,
    /// The stable step for the next step, from the last kinematics.
    next_dt: Real,
    /// The stable step at the start; a step below [`DT_COLLAPSE`] of it is an instability.
    initial_dt: Real,
    /// The energy guard, where it applies.
    energy_guard: Option<EnergyGuard>,
    /// Each material's strength (all `None` in a fluid scene).
    strength: Vec<Strength>,
    /// Deviatoric stress and plastic strain, in solid scenes only.
    solid: Option<SolidState>,
    /// The particles whose density and stress evolve: all of them in a solid scene (a clamp of
    /// boundary particles is part of the body and carries stress, only its motion is
    /// prescribed), the active ones otherwise.
    evolving: usize,
    /// Per-particle scratch of the solid pair loops (empty in a fluid scene).
    scratch: SolidScratch<D>,
    /// The reference (initial) positions of a solid scene's particles, for the hourglass
    /// stiffness (empty in a fluid scene).
    reference: Vec<Vector<D>>,
    /// Which bodies meet through contact.
    contact: ContactPairs,
    /// Rigid walls.
    walls: Vec<Wall<D>>,
    /// Artificial stress tensors `R_i` of all particles (when enabled; empty otherwise).
    artificial: Vec<Matrix<D>>,
    _scheme: PhantomData<(K, F)>,
}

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
        mut particles: Particles<D>,
        materials: Vec<Eos>,
        strength: Vec<Strength>,
        contact: ContactPairs,
        walls: Vec<Wall<D>>,
        settings: Settings,
    ) -> Result<Self, Instability> {
        let active = particles.active;
        let n = particles.len();
        let solid = strength.iter().any(|s| *s != Strength::None);
        for t in particles.thermo.iter_mut().zip(&particles.material) {
            let (th, &mat) = t;
            let eos = &materials[mat as usize];
            th.pressure = eos.pressure(th.density, th.internal_energy);
            th.sound_speed = with_shear(
                eos.sound_speed(th.density, th.internal_energy, th.pressure),
                strength[mat as usize].shear_modulus(),
                th.density,
            );
            th.viscous_pressure = 0.0;
        }
        let h_max = particles.smoothing_length.iter().cloned().fold(0.0, Real::max);
        let support = K::SUPPORT * h_max;
        let evolving = if solid { n } else { active };
        let mut search =
            NeighbourSearch::new(support.max(Real::MIN_POSITIVE), settings.skin_fraction * support);
        search.build(&particles.position, evolving);
        let particles_h_cap: Vec<Real> =
            particles.smoothing_length[..active].iter().map(|h| MAX_SMOOTHING_GROWTH * h).collect();
        let reference = if solid { particles.position.clone() } else { vec![] };
        let mut sim = Self {
            particles,
            materials,
            settings,
            search,
            kinematics: vec![Kinematics::default(); evolving],
            stable_dt: vec![Real::INFINITY; evolving],
            h_cap: particles_h_cap,
            support,
            strength,
            solid: solid
                .then(|| SolidState { deviatoric: vec![Tensor::zeros(); n], plastic_strain: vec![0.0; n] }),
            evolving,
            scratch: SolidScratch::new(solid, n),
            reference,
            artificial: artificial_scratch(solid, &settings, n),
            walls,
            contact,
            time: 0.0,
            steps: 0,
            last_dt: 0.0,
            next_dt: Real::INFINITY,
            initial_dt: Real::INFINITY,
            energy_guard: None,
            _scheme: PhantomData,
        };
        // The kinematics first: they find the gradient correction the forces use.
        sim.kinematics_pass(0.0);
        sim.forces(0.0);
        let (courant, viscosity, hourglass) =
            (sim.settings.courant, sim.settings.viscosity, sim.settings.hourglass);
        let stiffness = sim.settings.hourglass_stiffness.map_or(1.0, |s| (1.0 + s.beta).sqrt());
        let p = &sim.particles;
        let kin = &sim.kinematics;
        sim.next_dt = parallel::min_of(evolving, |i| {
            let th = &p.thermo[i];
            let div_v = -kin[i].density_rate / th.density;
            stable_step(
                courant,
                p.smoothing_length[i],
                th.sound_speed,
                kin[i].max_relative_speed + hourglass.map_or(0.0, |hg| hg.signal_speed(th.sound_speed)),
                div_v,
                &viscosity,
            ) / (kin[i].gradient_gain.max(1.0).sqrt() * stiffness)
        });
        sim.initial_dt = sim.next_dt;
        sim.check(0)?;
        sim.energy_guard = sim.new_energy_guard();
        Ok(sim)
    }

    /// Everything needed to continue this run bit for bit (see [`Simulation::resume`]).
    pub fn checkpoint(&self) -> Checkpoint<D> {
        Checkpoint {
            particles: self.particles.clone(),
            smoothing_length_cap: self.h_cap.clone(),
            time: self.time,
            steps: self.steps,
            last_dt: self.last_dt,
            next_dt: self.next_dt,
            initial_dt: self.initial_dt,
            solid: self.solid.clone(),
            reference: self.reference.clone(),
        }
    }

    /// Continues a run from a checkpoint. The neighbour list is rebuilt; its rows are in index
    /// order whenever built, so the run repeats the uninterrupted one exactly.
    pub fn resume(
        checkpoint: Checkpoint<D>,
        materials: Vec<Eos>,
        strength: Vec<Strength>,
        contact: ContactPairs,
        walls: Vec<Wall<D>>,
        settings: Settings,
    ) -> Self {
        let particles = checkpoint.particles;
        let n = particles.len();
        let solid = checkpoint.solid.is_some();
        let evolving = if solid { n } else { particles.active };
        let support = K::SUPPORT * particles.smoothing_length.iter().cloned().fold(0.0, Real::max);
        // The skin only decides when the list is rebuilt, never what the sums add.
        let mut search =
            NeighbourSearch::new(support.max(Real::MIN_POSITIVE), settings.skin_fraction * support);
        search.build(&particles.position, evolving);
        let positions = particles.position.clone();
        let mut sim = Self {
            particles,
            materials,
            settings,
            search,
            kinematics: vec![Kinematics::default(); evolving],
            stable_dt: vec![Real::INFINITY; evolving],
            h_cap: checkpoint.smoothing_length_cap,
            support,
            time: checkpoint.time,
            steps: checkpoint.steps,
            last_dt: checkpoint.last_dt,
            next_dt: checkpoint.next_dt,
            initial_dt: checkpoint.initial_dt,
            strength,
            evolving,
            scratch: SolidScratch::new(solid, n),
            reference: if solid && checkpoint.reference.len() == n {
                checkpoint.reference
            } else if solid {
                positions
            } else {
                vec![]
            },
            artificial: artificial_scratch(solid, &settings, n),
            walls,
            solid: checkpoint.solid,
            contact,
            energy_guard: None,
            _scheme: PhantomData,
        };
        // The hourglass stiffness's part of `a^n` depends on positions only: recompute it.
        sim.hourglass_stiffness_pass();
        sim.energy_guard = sim.new_energy_guard();
        sim
    }

    /// The energy guard of this state, if [`Settings::energy_growth_limit`] asks for one and the
    /// scene allows it (boundary particles at rest, some energy to measure growth against).
    fn new_energy_guard(&self) -> Option<EnergyGuard> {
        let limit = self.settings.energy_growth_limit?;
        let p = &self.particles;
        if p.velocity[p.active..].iter().any(|v| v.norm_squared() > 0.0) {
            return None;
        }
        let half = 0.5 * self.last_dt;
        let held = self.held_internal_energy();
        let (mut initial, mut scale) = (held, held.abs());
        for i in 0..p.active {
            let kinetic = 0.5 * p.mass[i] * (p.velocity[i] + p.acceleration[i] * half).norm_squared();
            let internal = p.mass[i] * p.thermo[i].internal_energy;
            initial += kinetic + internal;
            scale += kinetic + internal.abs();
        }
        (scale > 0.0 && scale.is_finite()).then_some(EnergyGuard { initial, scale, limit })
    }

    /// The internal energy `sum m e` of the evolving boundary particles (a solid's clamp stores
    /// strain energy), serially in particle order.
    fn held_internal_energy(&self) -> Real {
        let p = &self.particles;
        (p.active..self.evolving).map(|i| p.mass[i] * p.thermo[i].internal_energy).sum()
    }

    /// The energy guard in force, if any.
    pub fn energy_guard(&self) -> Option<EnergyGuard> {
        self.energy_guard
    }

    /// The particles.
    pub fn particles(&self) -> &Particles<D> {
        &self.particles
    }

    /// The particles, for changing the state before (or between) steps.
    pub fn particles_mut(&mut self) -> &mut Particles<D> {
        &mut self.particles
    }

    /// The simulated time.
    pub fn time(&self) -> Real {
        self.time
    }

    /// Steps taken.
    pub fn steps(&self) -> u64 {
        self.steps
    }

    /// The stable step that the next step will take (before clipping to an output time).
    pub fn next_dt(&self) -> Real {
        self.next_dt
    }

    /// The last step taken.
    pub fn last_dt(&self) -> Real {
        self.last_dt
    }

    /// The neighbour search (for statistics: builds, pairs).
    pub fn neighbours(&self) -> &NeighbourSearch<D> {
        &self.search
    }

    /// Sets the velocities at the current time (the leapfrog's half-step velocities are
    /// derived from them and the current accelerations); boundary particles included.
    pub fn set_synchronised_velocity(&mut self, velocity: &[Vector<D>]) {
        let p = &mut self.particles;
        let half = 0.5 * self.last_dt;
        for (i, v) in velocity.iter().enumerate().take(p.len()) {
            p.velocity[i] = if i < p.active { v - p.acceleration[i] * half } else { *v };
        }
    }

    /// Velocities at the current time, `v^n = v^{n-1/2} + dt^{n-1/2} / 2 a^n` (boundary particles
    /// keep their own).
    pub fn synchronised_velocity(&self) -> Vec<Vector<D>> {
        let p = &self.particles;
        let half = 0.5 * self.last_dt;
        (0..p.len())
            .map(|i| if i < p.active { p.velocity[i] + p.acceleration[i] * half } else { p.velocity[i] })
            .collect()
    }

    /// Conserved quantities of the active particles at the current time.
    pub fn diagnostics(&self) -> Diagnostics {
        let mut d = Diagnostics::of(&self.particles, &self.synchronised_velocity());
        d.internal_energy += self.held_internal_energy();
        d
    }

    /// Advances to exactly `t_end`.
    pub fn advance_to(&mut self, t_end: Real) -> Result<(), Instability> {
        while self.step_towards(t_end)? {}
        Ok(())
    }

    /// One step towards `t_end`, clipped so that the run lands on `t_end` exactly (the last two
    /// steps share what remains when one would leave a sliver). Returns whether the time is still
    /// short of `t_end`.
    pub fn step_towards(&mut self, t_end: Real) -> Result<bool, Instability> {
        if self.time >= t_end {
            return Ok(false);
        }
        let remaining = t_end - self.time;
        let dt = if remaining <= self.next_dt {
            remaining
        } else if remaining < 2.0 * self.next_dt {
            0.5 * remaining
        } else {
            self.next_dt
        };
        self.step_by(dt)?;
        if dt == remaining {
            self.time = t_end;
        }
        Ok(self.time < t_end)
    }

    /// One step of the stable size.
    pub fn step(&mut self) -> Result<(), Instability> {
        self.step_by(self.next_dt)
    }

    /// One step of size `dt` (see the module documentation for the stages).
    pub fn step_by(&mut self, dt: Real) -> Result<(), Instability> {
        let active = self.particles.active;
        // 1. kick and 2. drift.
        let kick = 0.5 * (self.last_dt + dt);
        if self.settings.hourglass_stiffness.is_some() {
            // The hourglass stiffness's work over this kick goes into the internal energy.
            let (v, a, a_hg) = (
                &self.particles.velocity,
                &self.particles.acceleration,
                &self.scratch.hourglass_acceleration,
            );
            parallel::for_each_mut(&mut self.scratch.kick_heating[..active], |i, heat| {
                *heat = -a_hg[i].dot(&(v[i] + a[i] * (0.5 * kick))) * kick;
            });
        }
        {
            let p = &mut self.particles;
            let acceleration = &p.acceleration;
            parallel::for_each_mut2(&mut p.velocity[..active], &mut p.position[..active], |i, v, x| {
                *v += acceleration[i] * kick;
                *x += *v * dt;
            });
            for i in active..p.len() {
                let v = p.velocity[i];
                p.position[i] += v * dt;
            }
        }
        // 3. neighbours.
        self.search.update(&self.particles.position, self.evolving, self.support);
        // 4. kinematics and the thermodynamic update.
        self.kinematics_pass(0.5 * dt);
        self.adapt_smoothing_lengths(dt);
        if self.solid.is_some() {
            self.update_solid(dt);
        } else {
            self.update_thermo(dt);
        }
        if self.settings.adaptive_smoothing.is_some() {
            // The forces use the new smoothing lengths: the list must cover their support too.
            self.support = K::SUPPORT * self.particles.smoothing_length.iter().cloned().fold(0.0, Real::max);
            self.search.update(&self.particles.position, self.evolving, self.support);
        }
        // 5. forces.
        self.forces(0.5 * dt);
        self.last_dt = dt;
        self.time += dt;
        self.steps += 1;
        self.check(self.steps)
    }

    fn von_neumann_richtmyer(&self) -> Option<VonNeumannRichtmyer> {
        match self.settings.viscosity {
            Viscosity::VonNeumannRichtmyer(q) => Some(q),
            _ => None,
        }
    }

    fn monaghan(&self) -> Option<Monaghan> {
        match self.settings.viscosity {
            Viscosity::Monaghan(m) => Some(m),
            _ => None,
        }
    }

    fn kinematics_pass(&mut self, half_dt: Real) {
        if self.solid.is_some() {
            let monaghan = self.monaghan();
            rates::solid_kinematics::<D, K, F>(
                &self.particles,
                self.search.list(),
                half_dt,
                &self.contact,
                monaghan.as_ref(),
                self.settings.gradient_correction,
                &mut self.kinematics,
                &mut self.scratch.gradient,
                &mut self.scratch.correction,
            );
            if let Some(hourglass) = &self.settings.hourglass {
                rates::hourglass_heating::<D, K>(
                    &self.particles,
                    self.search.list(),
                    half_dt,
                    &self.contact,
                    hourglass,
                    &self.scratch.gradient,
                    &mut self.scratch.hourglass_heating,
                );
            }
            return;
        }
        let symmetric = self.settings.energy == EnergyForm::Symmetric;
        let monaghan = self.monaghan();
        rates::kinematics_dispatch::<D, K, F>(
            &self.particles,
            self.search.list(),
            half_dt,
            symmetric,
            monaghan.as_ref(),
            &mut self.kinematics,
        );
    }

    /// The accelerations at `x^{n+1}`; `half_dt` places the half step at which the kinematics
    /// were computed (the hourglass viscosity's rate is taken there).
    fn forces(&mut self, half_dt: Real) {
        let active = self.particles.active;
        let monaghan = self.monaghan();
        let mut acceleration = std::mem::take(&mut self.particles.acceleration);
        match &self.solid {
            Some(solid) => {
                let artificial = match self.settings.artificial_stress {
                    Some(model) => {
                        let (th, s) = (&self.particles.thermo, &solid.deviatoric);
                        parallel::for_each_mut(&mut self.artificial, |i, r| {
                            let sigma = s[i] - Tensor::identity() * th[i].total_pressure();
                            *r = model.tensor::<D>(&sigma, th[i].density);
                        });
                        Some(model)
                    }
                    None => None,
                };
                let (th, s, c) = (&self.particles.thermo, &solid.deviatoric, &self.scratch.correction);
                let corrected = self.settings.gradient_correction;
                parallel::for_each_mut(&mut self.scratch.pair_stress, |i, t| {
                    let sigma = Matrix::<D>::from_fn(|r, k| s[i][(r, k)])
                        - Matrix::<D>::identity() * th[i].total_pressure();
                    *t = if corrected { sigma * c[i] } else { sigma };
                });
                rates::solid_accelerations::<D, K, F>(
                    &self.particles,
                    &self.scratch.pair_stress,
                    self.search.list(),
                    &self.contact,
                    artificial.as_ref().map(|m| (m, self.artificial.as_slice())),
                    monaghan.as_ref(),
                    self.settings
                        .hourglass
                        .as_ref()
                        .map(|hg| (hg, self.scratch.gradient.as_slice(), half_dt)),
                    &mut acceleration[..active],
                )
            }
            None => rates::accelerations_dispatch::<D, K, F>(
                &self.particles,
                self.search.list(),
                monaghan.as_ref(),
                &mut acceleration[..active],
            ),
        }
        if self.settings.hourglass_stiffness.is_some() {
            self.hourglass_stiffness_pass();
            let a_hg = &self.scratch.hourglass_acceleration;
            parallel::for_each_mut(&mut acceleration[..active], |i, a| *a += a_hg[i]);
        }
        if !self.walls.is_empty() {
            let (x, th, walls) = (&self.particles.position, &self.particles.thermo, &self.walls);
            parallel::for_each_mut(&mut acceleration[..active], |i, a| {
                for wall in walls {
                    *a += wall.acceleration(&x[i], th[i].sound_speed);
                }
            });
        }
        self.particles.acceleration = acceleration;
    }

    /// The hourglass stiffness's accelerations (into the scratch), where it is on: the
    /// deformation gradients of all evolving particles, then the springs of the active ones.
    fn hourglass_stiffness_pass(&mut self) {
        let Some(model) = self.settings.hourglass_stiffness else { return };
        let (p, list, contact) = (&self.particles, self.search.list(), &self.contact);
        let (f, reference) = (&mut self.scratch.deformation[..self.evolving], &self.reference);
        rates::deformation_gradient::<D, K>(p, reference, list, contact, f);
        let f = &self.scratch.deformation;
        let out = &mut self.scratch.hourglass_acceleration[..p.active];
        rates::hourglass_stiffness::<D, K>(p, reference, f, list, contact, &model, out);
    }

    /// The rigid walls.
    pub fn walls(&self) -> &[Wall<D>] {
        &self.walls
    }

    /// With adaptive smoothing, `h^{n+1} = eta (m / rho^{n+1})^(1/D)`, capped.
    fn adapt_smoothing_lengths(&mut self, dt: Real) {
        let Some(eta) = self.settings.adaptive_smoothing else { return };
        let active = self.particles.active;
        let kin = &self.kinematics;
        let p = &mut self.particles;
        let (thermo, mass, cap) = (&p.thermo, &p.mass, &self.h_cap);
        parallel::for_each_mut(&mut p.smoothing_length[..active], |i, h| {
            let rho = thermo[i].density + dt * kin[i].density_rate;
            *h = (eta * (mass[i] / rho).abs().powf(1.0 / D as Real)).min(cap[i]);
        });
    }

    /// Density, viscous pressure, energy, pressure and sound speed at `t^{n+1}`, and each
    /// particle's stable step.
    fn update_thermo(&mut self, dt: Real) {
        let active = self.particles.active;
        let vnr = self.von_neumann_richtmyer();
        let viscosity = self.settings.viscosity;
        let symmetric = self.settings.energy == EnergyForm::Symmetric;
        let courant = self.settings.courant;
        let materials = &self.materials;
        let kin = &self.kinematics;
        let p = &mut self.particles;
        let (h, material) = (&p.smoothing_length, &p.material);
        parallel::for_each_mut2(&mut p.thermo[..active], &mut self.stable_dt, |i, th, stable| {
            let eos = &materials[material[i] as usize];
            let k = &kin[i];
            let rho_old = th.density;
            let rho = rho_old + dt * k.density_rate;
            let rho_mid = 0.5 * (rho_old + rho);
            let div_v = -k.density_rate / rho_old;
            let q = vnr.map_or(0.0, |m| m.pressure(rho_mid, th.sound_speed, div_v, h[i]));
            let e = if symmetric {
                // The symmetric pair sum already holds the (lagged) pressure work.
                th.internal_energy + dt * k.pair_energy_rate
            } else {
                let (a, b) = eos.affine(rho);
                let kappa = 0.5 * dt * div_v / rho_mid;
                (th.internal_energy - kappa * (th.pressure + a + 2.0 * q) + dt * k.pair_energy_rate)
                    / (1.0 + kappa * b)
            };
            let pressure = eos.pressure(rho, e);
            let c = eos.sound_speed(rho, e, pressure);
            *th = crate::particles::Thermo {
                density: rho,
                internal_energy: e,
                pressure,
                sound_speed: c,
                viscous_pressure: q,
            };
            *stable = stable_step(courant, h[i], c, k.max_relative_speed, div_v, &viscosity);
        });
        self.next_dt = self.stable_dt.iter().cloned().fold(Real::INFINITY, Real::min);
    }

    /// The solid counterpart of [`Self::update_thermo`]: density, viscous pressure, deviatoric
    /// stress (Jaumann rate and the material's return map, from the formulation's own `L`),
    /// energy with the time-centred work `(sigma - q I) : D`, pressure, wave speed, stable step.
    fn update_solid(&mut self, dt: Real) {
        let evolving = self.evolving;
        let vnr = self.von_neumann_richtmyer();
        let viscosity = self.settings.viscosity;
        let courant = self.settings.courant;
        let (materials, strength) = (&self.materials, &self.strength);
        let (kin, gradient) = (&self.kinematics, &self.scratch.gradient);
        let (hourglass, heating) = (self.settings.hourglass, &self.scratch.hourglass_heating);
        let kick_heating = &self.scratch.kick_heating;
        let stiffness = self.settings.hourglass_stiffness.map_or(1.0, |s| (1.0 + s.beta).sqrt());
        let Some(solid) = self.solid.as_mut() else { return };
        let p = &mut self.particles;
        let (h, material) = (&p.smoothing_length, &p.material);
        let SolidState { deviatoric, plastic_strain } = solid;
        // 1. Stress and plastic strain, and the deviatoric power (S^n + S^{n+1})/2 : D.
        let work = &mut self.scratch.deviatoric_work;
        parallel::for_each_mut3(
            &mut deviatoric[..evolving],
            &mut plastic_strain[..evolving],
            work,
            |i, s, eps, w| {
                let l = crate::strength::embed(&gradient[i]);
                let s_old = *s;
                (*s, *eps) = strength[material[i] as usize].update(&s_old, *eps, &l, dt);
                let d = (l + l.transpose()) * 0.5;
                *w = ((s_old + *s) * 0.5).component_mul(&d).sum();
            },
        );
        // 2. Density, energy (pressure work time-centred), pressure, wave speed, stable step.
        let work = &self.scratch.deviatoric_work;
        parallel::for_each_mut2(&mut p.thermo[..evolving], &mut self.stable_dt, |i, th, stable| {
            let k = &kin[i];
            let mat = material[i] as usize;
            let eos = &materials[mat];
            let rho_old = th.density;
            let rho = rho_old + dt * k.density_rate;
            let rho_mid = 0.5 * (rho_old + rho);
            let div_v = gradient[i].trace();
            let q = vnr.map_or(0.0, |m| m.pressure(rho_mid, th.sound_speed, div_v, h[i]));
            let (a, b) = eos.affine(rho);
            let kappa = 0.5 * dt * div_v / rho_mid;
            let e = (th.internal_energy - kappa * (th.pressure + a + 2.0 * q)
                + dt * (work[i] / rho_mid + k.pair_energy_rate + heating[i])
                + kick_heating[i])
                / (1.0 + kappa * b);
            let pressure = eos.pressure(rho, e);
            let c = with_shear(eos.sound_speed(rho, e, pressure), strength[mat].shear_modulus(), rho);
            *th = crate::particles::Thermo {
                density: rho,
                internal_energy: e,
                pressure,
                sound_speed: c,
                viscous_pressure: q,
            };
            let hourglass_speed = hourglass.map_or(0.0, |hg| hg.signal_speed(c));
            *stable =
                stable_step(courant, h[i], c, k.max_relative_speed + hourglass_speed, div_v, &viscosity)
                    / (k.gradient_gain.max(1.0).sqrt() * stiffness);
        });
        self.next_dt = self.stable_dt.iter().cloned().fold(Real::INFINITY, Real::min);
    }

    /// The deviatoric stress and plastic strain of a solid scene.
    pub fn solid(&self) -> Option<&SolidState> {
        self.solid.as_ref()
    }

    /// Stops the run at the first particle whose state is not physical.
    fn check(&self, step: u64) -> Result<(), Instability> {
        let p = &self.particles;
        let bad = (0..p.active).find(|&i| {
            let th = &p.thermo[i];
            !(th.density > 0.0)
                || !th.internal_energy.is_finite()
                || !th.pressure.is_finite()
                || !p.acceleration[i].iter().all(|a| a.is_finite())
                || !p.position[i].iter().all(|a| a.is_finite())
        });
        if let Some(i) = bad {
            let th = &p.thermo[i];
            return Err(Instability {
                step,
                time: self.time,
                particle: i,
                reason: format!(
                    "density {:e}, internal energy {:e}, pressure {:e}, position {:?}",
                    th.density,
                    th.internal_energy,
                    th.pressure,
                    p.position[i].as_slice()
                ),
            });
        }
        if let Some(guard) = self.energy_guard {
            // Serial, in particle order: the step it stops at does not depend on the threads.
            let half = 0.5 * self.last_dt;
            let (mut energy, mut fastest, mut top) = (self.held_internal_energy(), 0, -1.0);
            for i in 0..p.active {
                let v2 = (p.velocity[i] + p.acceleration[i] * half).norm_squared();
                energy += p.mass[i] * (0.5 * v2 + p.thermo[i].internal_energy);
                if v2 > top {
                    (fastest, top) = (i, v2);
                }
            }
            let growth = (energy - guard.initial) / guard.scale;
            if growth > guard.limit {
                return Err(Instability {
                    step,
                    time: self.time,
                    particle: fastest,
                    reason: format!(
                        "the total energy grew by {:.0}% of its initial scale {:.4e} (the limit, \
                         simulation.energy_growth_limit, is {}%): the step is too long for this \
                         scene (lower simulation.courant) or the formulation is unstable here; \
                         this is the fastest particle, at speed {:.4e}",
                        100.0 * growth,
                        guard.scale,
                        100.0 * guard.limit,
                        top.sqrt()
                    ),
                });
            }
        }
        if p.active > 0 && !(self.next_dt > DT_COLLAPSE * self.initial_dt && self.next_dt.is_finite()) {
            let particle = (0..self.stable_dt.len())
                .min_by(|&a, &b| self.stable_dt[a].total_cmp(&self.stable_dt[b]))
                .unwrap_or(0);
            return Err(Instability {
                step,
                time: self.time,
                particle,
                reason: format!(
                    "the stable time step collapsed to {:e} (the first step was {:e}); this particle sets it",
                    self.next_dt, self.initial_dt
                ),
            });
        }
        Ok(())
    }
}

/// The per-particle arrays of the solid pair loops, all particles long in a solid scene and empty
/// in a fluid one.
#[derive(Clone, Debug)]
struct SolidScratch<const D: usize> {
    /// Velocity gradients `L_i`.
    gradient: Vec<Matrix<D>>,
    /// Gradient corrections `C_i` (the identity where the correction is off).
    correction: Vec<Matrix<D>>,
    /// `sigma_i C_i`, the stress the momentum equation's pair loop reads.
    pair_stress: Vec<Matrix<D>>,
    /// Deviatoric power `(S^n + S^{n+1})/2 : D`.
    deviatoric_work: Vec<Real>,
    /// The hourglass viscosity's heating `de_i/dt` (zero where it is off).
    hourglass_heating: Vec<Real>,
    /// The deformation gradients `F_i` from the reference positions (hourglass stiffness).
    deformation: Vec<Matrix<D>>,
    /// The hourglass stiffness's part of `a^n`.
    hourglass_acceleration: Vec<Vector<D>>,
    /// Its work over the last kick, `-a_hg . (v^{n-1/2} + v^{n+1/2}) / 2 dt`, per unit mass: the
    /// internal energy it adds in this step.
    kick_heating: Vec<Real>,
}

impl<const D: usize> SolidScratch<D> {
    fn new(solid: bool, n: usize) -> Self {
        let n = if solid { n } else { 0 };
        Self {
            gradient: vec![Matrix::<D>::zeros(); n],
            correction: vec![Matrix::<D>::identity(); n],
            pair_stress: vec![Matrix::<D>::zeros(); n],
            deviatoric_work: vec![0.0; n],
            hourglass_heating: vec![0.0; n],
            deformation: vec![Matrix::<D>::identity(); n],
            hourglass_acceleration: vec![Vector::<D>::zeros(); n],
            kick_heating: vec![0.0; n],
        }
    }
}

/// A stable step below this fraction of the first one stops the run as unstable.
pub const DT_COLLAPSE: Real = 1e-6;

/// The state a run continues from: the particles (with the leapfrog's half-step velocities and
/// current accelerations), the smoothing-length caps, and the integrator's clock.
#[derive(Clone, Debug)]
pub struct Checkpoint<const D: usize> {
    /// The particles.
    pub particles: Particles<D>,
    /// The largest smoothing length each active particle may adapt to.
    pub smoothing_length_cap: Vec<Real>,
    /// Simulated time.
    pub time: Real,
    /// Steps taken.
    pub steps: u64,
    /// The last step taken.
    pub last_dt: Real,
    /// The stable step for the next step.
    pub next_dt: Real,
    /// The stable step at the start of the run.
    pub initial_dt: Real,
    /// Deviatoric stress and plastic strain (solid scenes).
    pub solid: Option<SolidState>,
    /// The reference (initial) positions of a solid scene (empty otherwise, or where a restart
    /// file has none: the positions at the restart are then the reference).
    pub reference: Vec<Vector<D>>,
}

/// The state only a solid scene carries: per particle, the 3 x 3 deviatoric stress (plane or
/// uniaxial strain) and the equivalent plastic strain.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct SolidState {
    /// Deviatoric stress `S`.
    pub deviatoric: Vec<Tensor>,
    /// Equivalent plastic strain.
    pub plastic_strain: Vec<Real>,
}

/// The longitudinal wave speed `sqrt(c^2 + 4G / (3 rho))` from the bulk sound speed `c`.
#[inline]
fn with_shear(c: Real, shear_modulus: Real, rho: Real) -> Real {
    if shear_modulus > 0.0 {
        (c * c + 4.0 * shear_modulus / (3.0 * rho)).sqrt()
    } else {
        c
    }
}

/// Room for the artificial stress tensors when a solid scene enables them.
fn artificial_scratch<const D: usize>(solid: bool, settings: &Settings, n: usize) -> Vec<Matrix<D>> {
    if solid && settings.artificial_stress.is_some() {
        vec![Matrix::<D>::zeros(); n]
    } else {
        Vec::new()
    }
}

/// The cap on an adaptive smoothing length, relative to its initial value. Without it a particle
/// that escapes into vacuum grows an unbounded `h`, and since the neighbour grid is sized by the
/// largest `h`, every particle would then search the whole domain (an O(N^2) step).
pub const MAX_SMOOTHING_GROWTH: Real = 3.0;

/// The stable step of one particle (see the module documentation).
#[inline]
fn stable_step(
    courant: Real,
    h: Real,
    c: Real,
    relative_speed: Real,
    div_v: Real,
    viscosity: &Viscosity,
) -> Real {
    let speed = match viscosity {
        Viscosity::VonNeumannRichtmyer(m) => {
            let q = m.signal_speed(c, div_v, h);
            q + (q * q + c * c).sqrt() + relative_speed
        }
        // Monaghan (1992): the viscous term's own signal speed `1.2 (alpha c + beta mu)`, with
        // the largest relative speed for `mu`.
        Viscosity::Monaghan(m) => c + relative_speed + 1.2 * (m.alpha * c + m.beta * relative_speed),
        Viscosity::None => c + relative_speed,
    };
    if speed > 0.0 {
        courant * h / speed
    } else {
        Real::INFINITY
    }
}
