//! Schemes: the stages of a step that depend on what a scene is made of.
//!
//! [`crate::simulation::Simulation`] is the integrator: it kicks and drifts, keeps the neighbour
//! list, the clock, the instability checks and the walls. Everything else a step does belongs to
//! the scene's [`Scheme`], which owns its scratch arrays and its extra state:
//!
//! - [`gas::Gas`]: a fluid, `sigma = -(p + q) I`: the continuity rate, the energy equation in the
//!   closed form of the affine equations of state, the pressure force;
//! - [`solid::Solid`]: materials with strength: the velocity gradient in the formulation's form,
//!   the strength model's stress update, the stress force, contact between bodies, and the
//!   options of solids (kernel-gradient correction, hourglass control, artificial stress).
//!
//! Each scheme is generic over the dimension, the kernel, the formulation and its lists of pair
//! terms ([`crate::pair::PairTerm`]); its builder fixes the lists, in which each option is an
//! `Option` of its term, so that a scheme is compiled once per dimension, kernel and formulation,
//! whatever the options (each is a branch per pair on a value fixed for the run). The simulation
//! holds it as a `Box<dyn Scheme<D>>` and calls one stage at a time, so nothing is asked per
//! stage about what kind of scene it is.
//!
//! - [`total_lagrangian::TotalLagrangian`]: solids with the kernel on the reference
//!   configuration; it shares the solid scheme's stress and energy update and has its own pair
//!   loops on the reference pairs.

use crate::neighbours::NeighbourList;
use crate::parallel;
use crate::particles::Particles;
use crate::settings::Settings;
use crate::types::{Real, Vector};
use crate::viscosity::{Monaghan, SwitchedMonaghan};

pub mod gas;
pub mod solid;
pub mod total_lagrangian;

pub use crate::state::SolidState;

/// What the first pair loop of a step found for one particle, besides the scheme's own arrays.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Kinematics {
    /// The continuity rate `d rho_i / dt` (so `div v_i = -rate / rho_i`).
    pub density_rate: Real,
    /// The largest `|v_ij|` over the neighbours within the kernel support.
    pub max_relative_speed: Real,
    /// The energy rate of the pair terms (the symmetric energy equation, viscous heating).
    pub pair_energy_rate: Real,
    /// The compatible energy equation's work per unit pressure (`de_i/dt = P_i` times this; zero
    /// unless the run integrates that equation).
    pub pressure_work: Real,
    /// An axisymmetric gas's hoop work per unit pressure over density (`de_i/dt = (P_i /
    /// rho_i)` times this, beside the pressure work; zero elsewhere).
    pub hoop_work: Real,
    /// How much the gradient correction amplifies the kernel gradient (the spectral norm of
    /// `C_i`; 1 without it). The stable step shrinks by its square root.
    pub gradient_gain: Real,
}

/// The stages of a step that depend on the scene (see the module documentation). The order in
/// which [`crate::simulation::Simulation::step_by`] calls them is: [`Scheme::before_kick`], the
/// kick, [`Scheme::drift`] (where a term corrects the drift), the drift, the neighbour update,
/// [`Scheme::rates`], [`Scheme::update`], [`Scheme::forces`].
pub trait Scheme<const D: usize>: Send + Sync {
    /// A copy of the scheme, boxed (a simulation can be cloned).
    fn boxed_clone(&self) -> Box<dyn Scheme<D>>;

    /// The number of particles whose density and stress evolve (`0..evolving`): all of them in a
    /// solid scene (a clamp of boundary particles carries stress; only its motion is prescribed),
    /// the active ones in a fluid.
    fn evolving(&self) -> usize;

    /// Called before the kick that takes `v^{n-1/2}` to `v^{n+1/2}` by `kick`, for work the
    /// scheme accounts for itself (the hourglass stiffness's) and, in the total-Lagrangian
    /// scheme, the renewal of the reference configuration.
    fn before_kick(&mut self, _particles: &Particles<D>, _kick: Real) {}

    /// The drift velocity corrections of the active particles (`out`), at the current positions
    /// with the kicked velocities, where a term of the scene corrects the drift (XSPH); returns
    /// false, leaving `out` as it is, where none does.
    fn drift(&mut self, _particles: &Particles<D>, _list: &NeighbourList, _out: &mut [Vector<D>]) -> bool {
        false
    }

    /// The first pair loop, at the half step `half_dt` before the current positions (and the
    /// heating loop where a term needs one). `h_cap` caps the smoothing lengths, for a scheme
    /// that knows `h^{n+1}` before this loop (a fluid with the summation density and adaptive
    /// smoothing, whose loop then takes `h^{n+1/2}`; empty: no cap).
    fn rates(&mut self, particles: &Particles<D>, list: &NeighbourList, half_dt: Real, h_cap: &[Real]);

    /// What the last [`Scheme::rates`] found for particle `i < evolving`.
    fn kinematics(&self) -> &[Kinematics];

    /// The state at `t^{n+1}` from the rates (density, energy, pressure, sound speed, and the
    /// stress of a solid), and each evolving particle's stable step; returns the smallest. With
    /// adaptive smoothing (the settings' `adaptive_smoothing`), each evolving particle's
    /// `h^{n+1}` first, from `rho^{n+1}` ([`adapted_smoothing_length`], capped at `h_cap`), which
    /// the viscosity and the stable step then use.
    fn update(&mut self, particles: &mut Particles<D>, dt: Real, h_cap: &[Real]) -> Real;

    /// The accelerations of the active particles (`out`) at the current positions; `half_dt`
    /// places the half step at which the rates were taken.
    fn forces(
        &mut self,
        particles: &Particles<D>,
        list: &NeighbourList,
        half_dt: Real,
        out: &mut [Vector<D>],
    );

    /// The stable step of every evolving particle from the current state and the last rates
    /// (before the first step); returns the smallest.
    fn start_step(&mut self, particles: &Particles<D>) -> Real;

    /// The stable step of each evolving particle, as last computed.
    fn stable_steps(&self) -> &[Real];

    /// Reorders every per-particle array the scheme keeps as the simulation reorders its
    /// particles ([`crate::particles::Particles::permute`] with the same `order`, which maps the
    /// evolving particles among themselves), and returns true; or returns false, changing
    /// nothing, where the scheme's particles must stay where they are.
    fn permute(&mut self, order: &[usize]) -> bool;

    /// Called once when a run is resumed from a checkpoint, after the neighbour list is built,
    /// for scratch that depends on positions only.
    fn resumed(&mut self, _particles: &Particles<D>, _list: &NeighbourList) {}

    /// The state only a solid scene carries (`None` in a fluid).
    fn solid(&self) -> Option<&SolidState>;

    /// The reference (initial) positions a solid scheme keeps (empty in a fluid).
    fn reference(&self) -> &[Vector<D>];

    /// The solid state and the reference positions, for writing particles' rows in place (a
    /// process's ghosts, [`crate::domain`]); `None` in a fluid.
    fn solid_mut(&mut self) -> Option<(&mut SolidState, &mut [Vector<D>])> {
        None
    }

    /// How many pair loops a step of this scheme chains, each reading from the neighbours what
    /// the one before wrote: the rates and the forces, plus the drift loop and the heating loop
    /// where the scheme runs them. Each scheme says it where it decides which loops run, so a
    /// new loop cannot be forgotten here; a particle's step depends on the particles within this
    /// many supports (the MPI halo's width, [`crate::domain::halo_width`]).
    fn chained_loops(&self) -> usize;

    /// Which bodies meet through contact (`None` in a fluid: every pair is one continuum).
    fn contact(&self) -> Option<&crate::contact::ContactPairs> {
        None
    }
}

/// A scheme shows its name only: its type, with every term, would fill a screen.
impl<const D: usize> std::fmt::Debug for dyn Scheme<D> {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(if self.solid().is_some() { "Solid" } else { "Gas" })
    }
}

impl<const D: usize> Clone for Box<dyn Scheme<D>> {
    fn clone(&self) -> Self {
        self.boxed_clone()
    }
}

/// Monaghan's viscosity as the scheme's pair term: with a fixed `alpha`, or, under the viscosity
/// switch, with each pair's `alpha_ij` (at most one of the two is `Some`).
pub fn monaghan_terms(settings: &Settings) -> (Option<Monaghan>, Option<SwitchedMonaghan>) {
    match (settings.viscosity.monaghan(), settings.viscosity_switch) {
        (Some(m), Some(_)) => (None, Some(SwitchedMonaghan { viscosity: m })),
        (m, _) => (m, None),
    }
}

/// The longitudinal wave speed `sqrt(c^2 + 4G / (3 rho))` from the bulk sound speed `c`.
#[inline]
pub fn with_shear(c: Real, shear_modulus: Real, rho: Real) -> Real {
    if shear_modulus > 0.0 {
        (c * c + 4.0 * shear_modulus / (3.0 * rho)).sqrt()
    } else {
        c
    }
}

/// The smoothing length that keeps a particle's neighbour count as the density changes,
/// `h = eta (m / rho)^(1/D)`, capped at `cap` (against a particle alone in a void, whose `rho`
/// falls towards zero).
#[inline(always)]
pub fn adapted_smoothing_length<const D: usize>(eta: Real, mass: Real, rho: Real, cap: Real) -> Real {
    (eta * (mass / rho).abs().powf(1.0 / D as Real)).min(cap)
}

/// With adaptive smoothing, `h^{n+1}` of the evolving particles `0..kin.len()` from
/// `rho^{n+1} = rho^n + dt d rho/dt` (the schemes whose update is several loops call it first;
/// the fluid's folds it into its one loop).
pub(crate) fn adapt_smoothing_lengths<const D: usize>(
    settings: &Settings,
    particles: &mut Particles<D>,
    kin: &[Kinematics],
    dt: Real,
    h_cap: &[Real],
) {
    let Some(eta) = settings.adaptive_smoothing else { return };
    let p = particles;
    let (thermo, mass) = (&p.thermo, &p.mass);
    parallel::for_each_mut(&mut p.smoothing_length[..kin.len()], |i, h| {
        let rho = thermo[i].density + dt * kin[i].density_rate;
        *h = adapted_smoothing_length::<D>(eta, mass[i], rho, h_cap[i]);
    });
}

/// The length of an axisymmetric particle's stable step, `min(h, 2 r)`: a ring at radius `r`
/// has a hoop mode of frequency `c / r` (the hoop stress of its radial displacement, `(K + 4G/3)
/// u_r / r`), which the leapfrog keeps stable where `dt c / r < 2`; beside the axis (`r = dx /
/// 2`) that is shorter than the kernel's `C h / c` once `h > dx / C` (the Taylor bar's `h = 2 dx`
/// at Courant number 0.8 blew up at its 17th step without it).
#[inline]
pub fn ring_step_length(h: Real, r: Real) -> Real {
    h.min(2.0 * r)
}

/// The stable step of one particle, `C h / (signal speed)`: with von Neumann-Richtmyer's
/// viscosity `Q + sqrt(Q^2 + c^2) + max_j |v_ij|` (`Q` its signal speed); with Monaghan's
/// `c + max_j |v_ij| + 1.2 (alpha c + beta max_j |v_ij|)` (its own step limit, Monaghan 1992);
/// without viscosity `c + max_j |v_ij|`. `relative_speed` holds the pair terms' own signal
/// speeds too. Relative rather than absolute speed keeps the step, and so the whole run,
/// invariant under a uniform translation.
#[inline]
pub fn stable_step(
    courant: Real,
    h: Real,
    c: Real,
    relative_speed: Real,
    div_v: Real,
    viscosity: &crate::viscosity::Viscosity,
) -> Real {
    use crate::viscosity::Viscosity;
    let speed = match viscosity {
        Viscosity::VonNeumannRichtmyer(m) => {
            let q = m.signal_speed(c, div_v, h);
            q + (q * q + c * c).sqrt() + relative_speed
        }
        Viscosity::Monaghan(m) => c + relative_speed + 1.2 * (m.alpha * c + m.beta * relative_speed),
        Viscosity::None => c + relative_speed,
    };
    if speed > 0.0 {
        courant * h / speed
    } else {
        Real::INFINITY
    }
}
