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
//!    (Q: the von Neumann-Richtmyer signal speed; see [`crate::scheme::stable_step`]). Relative
//!    rather than absolute speed keeps the step, and so the whole run, invariant under a uniform
//!    translation.
//!
//! Stages 4 and 5 and the stable step belong to the scene's [`Scheme`] (a fluid's or a solid's);
//! this module is the integrator around them: the kick and drift, the neighbour list, adaptive
//! smoothing lengths, the walls, the clock and the instability checks.
//!
//! This is the scheme of explicit finite element codes (Belytschko, Liu and Moran 2000, box 6.1),
//! which the paper uses for both formulations.
//!
//! # References
//! - Belytschko T, Liu W K, Moran B, *Nonlinear Finite Elements for Continua and Structures*,
//!   Wiley (2000), section 6.2.

use std::marker::PhantomData;

use crate::contact::ContactPairs;
use crate::damage::{Failure, Origin};
use crate::diagnostics::Diagnostics;
use crate::domain::Domain;
use crate::eos::{Eos, EquationOfState};
use crate::error::Instability;
use crate::fields::View;
use crate::formulation::Discretisation;
use crate::kernel::Kernel;
use crate::neighbours::NeighbourSearch;
use crate::parallel;
use crate::particle_order::ParticleOrder;
use crate::particles::Particles;
use crate::scheme::{self, with_shear, Scheme};
use crate::strength::{Strength, Tensor};
use crate::types::{Real, Vector};
use crate::variables::{Internal, Variable};
use crate::wall::Wall;

use crate::settings::{EnergyGuard, Settings};
use crate::state::{Checkpoint, SolidState};

/// A running simulation of `D`-dimensional particles with kernel `K` and formulation `F`: the
/// integrator around the scene's [`Scheme`].
#[derive(Clone, Debug)]
pub struct Simulation<const D: usize, K: Kernel, F: Discretisation> {
    particles: Particles<D>,
    settings: Settings,
    search: NeighbourSearch<D>,
    /// The largest smoothing length each particle may adapt to.
    h_cap: Vec<Real>,
    time: Real,
    steps: u64,
    /// `dt^{n-1/2}`, the last step taken (zero before the first).
    last_dt: Real,
    /// The stable step for the next step, from the last update.
    next_dt: Real,
    /// The stable step at the start; a step below [`DT_COLLAPSE`] of it is an instability.
    initial_dt: Real,
    /// The energy guard, where it applies.
    energy_guard: Option<EnergyGuard>,
    /// The stages that depend on the scene.
    scheme: Box<dyn Scheme<D>>,
    /// Rigid walls.
    walls: Vec<Wall<D>>,
    /// The drift velocity corrections of the active particles (XSPH; empty where it is off).
    drift: Vec<Vector<D>>,
    /// The storage order of the particles and the id each keeps.
    order: ParticleOrder,
    /// Where this simulation is one process's part of a split run ([`crate::domain`]).
    domain: Option<Domain>,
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
    fn around(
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

    /// Re-sorts the particles by cell where the order has decayed and the scheme allows it
    /// ([`crate::particle_order`]); before a neighbour build, which the new order needs.
    fn resort(&mut self) {
        let Some(order) = self.order.resort(&self.particles.position, self.particles.active) else {
            return;
        };
        if self.scheme.permute(&order) {
            self.particles.permute(&order);
            crate::particles::permute(&mut self.h_cap, &order);
            self.order.permuted(&order);
        }
    }

    /// The neighbour list's update after the drift: where it must be rebuilt, the particles are
    /// re-sorted first if their order has decayed.
    fn update_list(&mut self) {
        let support = pair_support::<D, K>(&self.particles, self.order.ids());
        if self.search.is_stale_per_pair(&self.particles.position, self.scheme.evolving(), support) {
            self.resort();
            let support = pair_support::<D, K>(&self.particles, self.order.ids());
            self.search.build_per_pair(&self.particles.position, self.scheme.evolving(), support);
        }
    }

    /// Everything needed to continue this run bit for bit (see [`Simulation::resume`]).
    /// It is in id order ([`crate::particle_order`]), as the restart folders are.
    pub fn checkpoint(&self) -> Checkpoint<D> {
        let by_id: Vec<usize> = self.order.slots_in_id_order(self.particles.len()).collect();
        let mut particles = self.particles.clone();
        particles.permute(&by_id);
        let mut h_cap = self.h_cap.clone();
        crate::particles::permute(&mut h_cap, &by_id);
        let mut solid = self.scheme.solid().cloned();
        if let Some(s) = &mut solid {
            s.permute(&by_id);
        }
        let mut reference = self.scheme.reference().to_vec();
        crate::particles::permute(&mut reference, &by_id);
        Checkpoint {
            particles,
            smoothing_length_cap: h_cap,
            time: self.time,
            steps: self.steps,
            last_dt: self.last_dt,
            next_dt: self.next_dt,
            initial_dt: self.initial_dt,
            solid,
            reference,
        }
    }

    /// Continues a run from a checkpoint (in id order). The neighbour list is rebuilt; its rows
    /// are in id order whenever built, so the run repeats the uninterrupted one exactly, however
    /// either stores its particles.
    #[allow(clippy::too_many_arguments)]
    pub fn resume(
        checkpoint: Checkpoint<D>,
        materials: Vec<Eos>,
        strength: Vec<Strength>,
        failure: Vec<Failure>,
        contact: ContactPairs,
        walls: Vec<Wall<D>>,
        settings: Settings,
    ) -> Self {
        let particles = checkpoint.particles;
        let n = particles.len();
        let reference = match &checkpoint.solid {
            Some(_) if checkpoint.reference.len() == n => checkpoint.reference,
            Some(_) => particles.position.clone(),
            None => vec![],
        };
        let models = Models { materials, strength, failure, contact };
        let scheme = build_scheme::<D, K, F>(&particles, models, checkpoint.solid, reference, &settings);
        let mut sim = Self::around(particles, scheme, walls, settings, checkpoint.smoothing_length_cap);
        (sim.time, sim.steps) = (checkpoint.time, checkpoint.steps);
        (sim.last_dt, sim.next_dt, sim.initial_dt) =
            (checkpoint.last_dt, checkpoint.next_dt, checkpoint.initial_dt);
        sim.scheme.resumed(&sim.particles, sim.search.list());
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
        for i in self.order.slots_in_id_order(p.active) {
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
        (p.active..self.scheme.evolving())
            .filter(|&i| self.counted(i))
            .map(|i| p.mass[i] * p.thermo[i].internal_energy)
            .sum()
    }

    /// Whether the particle in `slot` counts in this process's sums and checks: every particle,
    /// unless the simulation is one process's part of a split run, where only its own do.
    #[inline]
    fn counted(&self, slot: usize) -> bool {
        self.domain.as_ref().is_none_or(|d| d.owned[self.order.id(slot)])
    }

    /// The id the run's outputs name the particle in `slot` by: its id, or in a split run its
    /// global id.
    fn global_id(&self, slot: usize) -> usize {
        let id = self.order.id(slot);
        self.domain.as_ref().map_or(id, |d| d.global_id[id] as usize)
    }

    /// Makes this simulation one process's part of a split run ([`crate::domain`]): from now on
    /// its stable step and its checks are those of the whole run.
    pub fn join(&mut self, domain: Domain) {
        self.energy_guard = domain.energy_guard;
        self.domain = Some(domain);
    }

    /// The state of the particles of ids `ids` (ascending), as a checkpoint of their own.
    pub fn rows(&self, ids: &[usize]) -> Checkpoint<D> {
        let slots: Vec<usize> = ids.iter().map(|&id| self.order.slot(id)).collect();
        let reference = self.scheme.reference();
        Checkpoint {
            particles: self.particles.select(&slots),
            smoothing_length_cap: slots.iter().map(|&s| self.h_cap[s]).collect(),
            time: self.time,
            steps: self.steps,
            last_dt: self.last_dt,
            next_dt: self.next_dt,
            initial_dt: self.initial_dt,
            solid: self.scheme.solid().map(|s| s.select(&slots)),
            reference: if reference.is_empty() {
                vec![]
            } else {
                slots.iter().map(|&s| reference[s]).collect()
            },
        }
    }

    /// Writes `rows` (as [`Simulation::rows`] gives them) over the particles of ids `ids`, in
    /// place: a process's ghosts refreshed from their owners. The scheme's scratch that depends
    /// on positions only is then recomputed, as at a resumption.
    pub fn overwrite(&mut self, ids: &[usize], rows: &Checkpoint<D>) {
        let mut solid = self.scheme.solid_mut();
        for (k, &id) in ids.iter().enumerate() {
            let slot = self.order.slot(id);
            self.particles.copy_row(slot, &rows.particles, k);
            self.h_cap[slot] = rows.smoothing_length_cap[k];
            if let (Some((state, reference)), Some(from)) = (&mut solid, &rows.solid) {
                state.copy_row(slot, from, k);
                if !reference.is_empty() && !rows.reference.is_empty() {
                    reference[slot] = rows.reference[k];
                }
            }
        }
        if !ids.is_empty() {
            self.scheme.resumed(&self.particles, self.search.list());
        }
    }

    /// The integration settings.
    pub fn settings(&self) -> &Settings {
        &self.settings
    }

    /// The energy guard in force, if any.
    pub fn energy_guard(&self) -> Option<EnergyGuard> {
        self.energy_guard
    }

    /// The particles, in storage order: particle `k` here is the one of id
    /// `self.order().id(k)` ([`crate::particle_order`]); the fields, snapshots and restarts
    /// are in id order.
    pub fn particles(&self) -> &Particles<D> {
        &self.particles
    }

    /// The storage order of the particles and their ids.
    pub fn order(&self) -> &ParticleOrder {
        &self.order
    }

    /// The particles, for changing the state before (or between) steps (in storage order).
    pub fn particles_mut(&mut self) -> &mut Particles<D> {
        &mut self.particles
    }

    /// The scene's scheme.
    pub fn scheme(&self) -> &dyn Scheme<D> {
        self.scheme.as_ref()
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

    /// The stable step at the start of the run.
    pub fn initial_dt(&self) -> Real {
        self.initial_dt
    }

    /// The neighbour search (for statistics: builds, pairs).
    pub fn neighbours(&self) -> &NeighbourSearch<D> {
        &self.search
    }

    /// Sets the velocities at the current time (the leapfrog's half-step velocities are
    /// derived from them and the current accelerations); boundary particles included, in id
    /// order.
    pub fn set_synchronised_velocity(&mut self, velocity: &[Vector<D>]) {
        let p = &mut self.particles;
        let half = 0.5 * self.last_dt;
        for (id, v) in velocity.iter().enumerate().take(p.len()) {
            let i = self.order.slot(id);
            p.velocity[i] = if i < p.active { v - p.acceleration[i] * half } else { *v };
        }
    }

    /// Velocities at the current time, `v^n = v^{n-1/2} + dt^{n-1/2} / 2 a^n` (boundary particles
    /// keep their own), in storage order.
    pub fn synchronised_velocity(&self) -> Vec<Vector<D>> {
        self.view().synchronised_velocity()
    }

    /// What the field table ([`crate::fields`]) reads of this run.
    pub fn view(&self) -> View<'_, D> {
        View {
            particles: &self.particles,
            last_dt: self.last_dt,
            solid: self.scheme.solid(),
            reference: self.scheme.reference(),
            smoothing_length_cap: &self.h_cap,
            viscosity_switch: self.settings.viscosity_switch.is_some(),
            slots: self.order.slots(),
        }
    }

    /// Conserved quantities of the active particles at the current time.
    pub fn diagnostics(&self) -> Diagnostics {
        let velocity = self.synchronised_velocity();
        let mut d =
            Diagnostics::of(&self.particles, &velocity, self.order.slots_in_id_order(self.particles.active));
        d.internal_energy += self.held_internal_energy();
        d.closest_pair = self.closest_pair().map_or(Real::INFINITY, |c| c.ratio);
        d
    }

    /// The closest pair of particles over their local spacing ([`crate::pairing`]).
    /// The pair is named by the particles' ids.
    pub fn closest_pair(&self) -> Option<crate::pairing::ClosestPair> {
        let c = crate::pairing::closest_pair(&self.particles, self.search.list(), self.scheme.contact())?;
        Some(crate::pairing::ClosestPair { i: self.order.id(c.i), j: self.order.id(c.j), ..c })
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
        let kick = 0.5 * (self.last_dt + dt);
        self.scheme.before_kick(&self.particles, kick);
        self.kick_and_drift(kick, dt);
        self.update_list();
        self.scheme.rates(&self.particles, self.search.list(), 0.5 * dt, &self.h_cap);
        self.next_dt = self.scheme.update(&mut self.particles, dt, &self.h_cap);
        if let Some(d) = &self.domain {
            let stable = self.scheme.stable_steps();
            let own = (0..stable.len())
                .filter(|&i| self.counted(i))
                .map(|i| stable[i])
                .fold(Real::INFINITY, Real::min);
            self.next_dt = d.collective.min(own);
        }
        self.step_viscosity_switch(dt);
        if self.settings.adaptive_smoothing.is_some() {
            // The forces use the new smoothing lengths: the list must cover their support too.
            let support = pair_support::<D, K>(&self.particles, self.order.ids());
            self.search.update_per_pair(&self.particles.position, self.scheme.evolving(), support);
        }
        self.forces(0.5 * dt);
        self.last_dt = dt;
        self.time += dt;
        self.steps += 1;
        self.check(self.steps)
    }

    /// The kick `v^{n+1/2} = v^{n-1/2} + kick a^n`, then the drift `x^{n+1} = x^n + dt v^{n+1/2}`
    /// (boundary particles drift with their own velocity). Where a term corrects the drift
    /// velocity (XSPH), the drift is `x^{n+1} = x^n + dt (v^{n+1/2} + dv)`, with `dv` from the
    /// scheme's drift loop at `x^n` and `v^{n+1/2}`.
    fn kick_and_drift(&mut self, kick: Real, dt: Real) {
        let active = self.particles.active;
        if self.settings.xsph.is_some() {
            let p = &mut self.particles;
            let acceleration = &p.acceleration;
            parallel::for_each_mut(&mut p.velocity[..active], |i, v| *v += acceleration[i] * kick);
            let mut drift = std::mem::take(&mut self.drift);
            drift.resize(active, Vector::<D>::zeros());
            let corrected = self.scheme.drift(&self.particles, self.search.list(), &mut drift);
            let p = &mut self.particles;
            let velocity = &p.velocity;
            parallel::for_each_mut(&mut p.position[..active], |i, x| {
                *x += if corrected { velocity[i] + drift[i] } else { velocity[i] } * dt;
            });
            self.drift = drift;
        } else {
            let p = &mut self.particles;
            let acceleration = &p.acceleration;
            parallel::for_each_mut2(&mut p.velocity[..active], &mut p.position[..active], |i, v, x| {
                *v += acceleration[i] * kick;
                *x += *v * dt;
            });
        }
        let p = &mut self.particles;
        for i in active..p.len() {
            let v = p.velocity[i];
            p.position[i] += v * dt;
        }
        // Back across a symmetry plane a particle has crossed, reflected (velocity too).
        if let Some(m) = p.symmetry {
            parallel::for_each_mut2(&mut p.position, &mut p.velocity, |_, x, v| m.fold(x, v));
        }
        // Back into the box across a periodic face: the pair loops see nearest images, the
        // neighbour grid and the outputs the wrapped positions.
        if let Some(b) = p.periodic {
            parallel::for_each_mut(&mut p.position, |_, x| b.wrap(x));
        }
    }

    /// With the viscosity switch, `alpha^{n+1}` of the active particles from the divergence of the
    /// step's rates and the new sound speeds (boundary particles keep theirs).
    fn step_viscosity_switch(&mut self, dt: Real) {
        let Some(switch) = self.settings.viscosity_switch else { return };
        let kin = self.scheme.kinematics();
        let p = &mut self.particles;
        let active = p.active;
        let (thermo, h) = (&p.thermo, &p.smoothing_length);
        parallel::for_each_mut(&mut p.viscosity_alpha[..active], |i, alpha| {
            // The divergence the step's continuity rate used: d rho/dt = -rho div v.
            let div_v = -kin[i].density_rate / thermo[i].density;
            *alpha = switch.step(*alpha, div_v, h[i], thermo[i].sound_speed, dt);
        });
    }

    /// The accelerations at `x^{n+1}`: the scheme's, then the walls'.
    fn forces(&mut self, half_dt: Real) {
        let active = self.particles.active;
        let mut acceleration = std::mem::take(&mut self.particles.acceleration);
        self.scheme.forces(&self.particles, self.search.list(), half_dt, &mut acceleration[..active]);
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

    /// The rigid walls.
    pub fn walls(&self) -> &[Wall<D>] {
        &self.walls
    }

    /// The deviatoric stress and plastic strain of a solid scene.
    pub fn solid(&self) -> Option<&SolidState> {
        self.scheme.solid()
    }
    /// Stops the run at the first particle whose state is not physical. In a split run every
    /// process takes part in every check and they all stop with the same error.
    fn check(&self, step: u64) -> Result<(), Instability> {
        let p = &self.particles;
        let collective = self.domain.as_ref().map(|d| d.collective.as_ref());
        let stop =
            |particle: usize, reason: String| Err(Instability { step, time: self.time, particle, reason });
        // The bad particle of smallest id, whatever the storage order.
        let bad = self.order.slots_in_id_order(p.active).filter(|&i| self.counted(i)).find(|&i| {
            let th = &p.thermo[i];
            !(th.density > 0.0)
                || !th.internal_energy.is_finite()
                || !th.pressure.is_finite()
                || !p.acceleration[i].iter().all(|a| a.is_finite())
                || !p.position[i].iter().all(|a| a.is_finite())
        });
        let describe = |i: usize| {
            let th = &p.thermo[i];
            format!(
                "density {:e}, internal energy {:e}, pressure {:e}, position {:?}",
                th.density,
                th.internal_energy,
                th.pressure,
                p.position[i].as_slice()
            )
        };
        match (collective, bad) {
            (None, Some(i)) => return stop(self.global_id(i), describe(i)),
            (None, None) => {}
            (Some(c), _) => {
                let key = bad.map_or(u64::MAX, |i| self.global_id(i) as u64);
                let first = c.min_key(key);
                if first != u64::MAX {
                    let reason = c.share(bad.filter(|_| key == first).map(describe));
                    return stop(first as usize, reason);
                }
            }
        }
        if let Some(guard) = self.energy_guard {
            // Serial, in particle order: the step it stops at does not depend on the threads.
            let half = 0.5 * self.last_dt;
            // In id order, so that neither does the storage order.
            let (mut energy, mut fastest, mut top) = (self.held_internal_energy(), 0, -1.0);
            for i in self.order.slots_in_id_order(p.active).filter(|&i| self.counted(i)) {
                let v2 = (p.velocity[i] + p.acceleration[i] * half).norm_squared();
                energy += p.mass[i] * (0.5 * v2 + p.thermo[i].internal_energy);
                if v2 > top {
                    (fastest, top) = (self.global_id(i), v2);
                }
            }
            if let Some(c) = collective {
                energy = c.sum(energy);
                let largest = c.max(top);
                fastest = c.min_key(if top == largest { fastest as u64 } else { u64::MAX }) as usize;
                top = largest;
            }
            let growth = (energy - guard.initial) / guard.scale;
            if growth > guard.limit {
                return stop(
                    fastest,
                    format!(
                        "the total energy grew by {:.0}% of its initial scale {:.4e} (the limit, \
                         simulation.energy_growth_limit, is {}%): the step is too long for this \
                         scene (lower simulation.courant) or the formulation is unstable here; \
                         this is the fastest particle, at speed {:.4e}",
                        100.0 * growth,
                        guard.scale,
                        100.0 * guard.limit,
                        top.sqrt()
                    ),
                );
            }
        }
        if let Some(limit) = self.settings.pairing_limit {
            let mut closest = self.closest_owned_pair();
            if let Some(c) = collective {
                let ratio = closest.map_or(Real::INFINITY, |c| c.ratio);
                let least = c.min(ratio);
                let key = closest
                    .filter(|_| ratio == least)
                    .map_or(u64::MAX, |c| ((c.i as u64) << 32) | c.j as u64);
                let key = c.min_key(key);
                closest = (key != u64::MAX).then_some(crate::pairing::ClosestPair {
                    ratio: least,
                    i: (key >> 32) as usize,
                    j: (key & 0xffff_ffff) as usize,
                });
            }
            if let Some(c) = closest.filter(|c| c.ratio < limit) {
                return stop(
                    c.i,
                    format!(
                        "particles {} and {} are {:.3} of their local spacing apart (the limit, \
                         simulation.pairing_limit, is {limit}): the lattice has paired (the \
                         tensile instability) or particles passed through each other",
                        c.i, c.j, c.ratio
                    ),
                );
            }
        }
        if let Some(b) = p.periodic {
            // Agreed over the ranks of a split run: the largest radius, and the particle of the
            // largest h (whose support set it) of smallest id among the ranks that have it.
            let own = self.search.radius();
            let radius = collective.map_or(own, |c| c.max(own));
            if 2.0 * radius >= b.shortest_length() {
                let slot = (0..p.active)
                    .filter(|&i| self.counted(i))
                    .max_by(|&a, &b| p.smoothing_length[a].total_cmp(&p.smoothing_length[b]));
                let mut particle = slot.map_or(0, |s| self.global_id(s));
                if let Some(c) = collective {
                    let key = if own == radius && slot.is_some() { particle as u64 } else { u64::MAX };
                    particle = c.min_key(key).min(usize::MAX as u64) as usize;
                }
                return stop(
                    particle,
                    format!(
                        "the neighbour search radius {radius:e} (the largest kernel support plus the \
                         skin) has grown past half the shortest periodic length {:e}: a pair would \
                         meet through two images; this particle has the largest smoothing length",
                        b.shortest_length()
                    ),
                );
            }
        }
        let any_active = self.domain.as_ref().map_or(p.active > 0, |d| d.active > 0);
        if any_active && !(self.next_dt > DT_COLLAPSE * self.initial_dt && self.next_dt.is_finite()) {
            let stable = self.scheme.stable_steps();
            let slot = (self.order.slots_in_id_order(stable.len()))
                .filter(|&i| self.counted(i))
                .min_by(|&a, &b| stable[a].total_cmp(&stable[b]));
            let mut particle = slot.map_or(0, |slot| self.global_id(slot));
            if let Some(c) = collective {
                let own = slot.map_or(Real::INFINITY, |s| stable[s]);
                let least = c.min(own);
                let key = if own == least && slot.is_some() { particle as u64 } else { u64::MAX };
                particle = c.min_key(key).min(usize::MAX as u64) as usize;
            }
            return stop(
                particle,
                format!(
                    "the stable time step collapsed to {:e} (the first step was {:e}); this particle sets it",
                    self.next_dt, self.initial_dt
                ),
            );
        }
        Ok(())
    }

    /// The closest pair whose first particle counts here ([`Simulation::counted`]), named by the
    /// ids the outputs use.
    fn closest_owned_pair(&self) -> Option<crate::pairing::ClosestPair> {
        if self.domain.is_none() {
            return self.closest_pair();
        }
        let counted: Vec<bool> = (0..self.particles.len()).map(|i| self.counted(i)).collect();
        let c = crate::pairing::closest_pair_among(
            &self.particles,
            self.search.list(),
            self.scheme.contact(),
            &counted,
        )?;
        let (i, j) = (self.global_id(c.i), self.global_id(c.j));
        Some(crate::pairing::ClosestPair { i: i.min(j), j: i.max(j), ..c })
    }
}

/// A stable step below this fraction of the first one stops the run as unstable.
pub const DT_COLLAPSE: Real = 1e-6;

/// The material models of a scene, each list by material, and its contact pairs.
struct Models {
    materials: Vec<Eos>,
    strength: Vec<Strength>,
    failure: Vec<Failure>,
    contact: ContactPairs,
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
fn volumes<const D: usize>(particles: &Particles<D>) -> Vec<Real> {
    particles.mass.iter().zip(&particles.thermo).map(|(m, th)| m / th.density).collect()
}

/// Builds the scheme of a scene: a solid's where the scene carries a solid state, a fluid's
/// otherwise.
fn build_scheme<const D: usize, K: Kernel, F: Discretisation>(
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

/// The pair radii of the neighbour list: each pair's kernel support `K h_ij` (plus the skin).
/// Rows in the order of `ids` ([`crate::particle_order`]).
fn pair_support<'a, const D: usize, K: Kernel>(
    particles: &'a Particles<D>,
    ids: &'a [u32],
) -> crate::neighbours::PairSupport<'a> {
    crate::neighbours::PairSupport { h: &particles.smoothing_length, support_factor: K::SUPPORT, ids }
}

/// The smallest spacing `(m / rho)^(1/D)` of the evolving particles: the side of the cells the
/// particles are sorted by (0 where there is none to measure, which turns the sorting off).
fn smallest_spacing<const D: usize>(particles: &Particles<D>) -> Real {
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
