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

mod checkpoint;
mod checks;
mod setup;
mod split;

pub use checks::DT_COLLAPSE;
pub use setup::initial_variables;

use std::marker::PhantomData;

use crate::diagnostics::Diagnostics;
use crate::domain::Domain;
use crate::error::Instability;
use crate::fields::View;
use crate::formulation::Discretisation;
use crate::kernel::Kernel;
use crate::neighbours::NeighbourSearch;
use crate::parallel;
use crate::particle_order::ParticleOrder;
use crate::particles::Particles;
use crate::scheme::Scheme;
use crate::types::{Real, Vector};
use crate::wall::Wall;

use crate::settings::{EnergyGuard, Settings};
use crate::state::SolidState;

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
}

/// The pair radii of the neighbour list: each pair's kernel support `K h_ij` (plus the skin).
/// Rows in the order of `ids` ([`crate::particle_order`]).
fn pair_support<'a, const D: usize, K: Kernel>(
    particles: &'a Particles<D>,
    ids: &'a [u32],
) -> crate::neighbours::PairSupport<'a> {
    crate::neighbours::PairSupport { h: &particles.smoothing_length, support_factor: K::SUPPORT, ids }
}
