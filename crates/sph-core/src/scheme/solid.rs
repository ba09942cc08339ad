//! The scheme of a scene with strength: stress `sigma = -(p + q) I + S`.
//!
//! - rates (at the half step): the velocity gradient `L_i = -(1/rho_i) sum_j w_ij v_ij (x) gW` in
//!   the formulation's own form over the pairs coupled as one continuum (its trace gives the
//!   continuity rate), with the kernel-gradient correction `L_i B_i^-1` where it is on; the
//!   largest relative speed; Monaghan's heating; then, where the hourglass viscosity is on, its
//!   heating on those `L`;
//! - update: the strength model's stress update and return map from `L`, the deviatoric power
//!   `(S^n + S^{n+1})/2 : D`, then density, viscous pressure, energy (pressure work time-centred
//!   as for a fluid), pressure, wave speed and the stable step;
//! - forces: `sum_j m_j (a_ij T_i + b_ij T_j) gW` with `T_i = sigma_i C_i`, the contact force
//!   between bodies in contact, the options' forces (artificial stress, Monaghan's viscosity,
//!   the hourglass viscosity), the moving-frame term; then the hourglass stiffness, whose part of
//!   `a^n` the next kick turns into internal energy.
//!
//! Boundary particles of a solid (a clamp) evolve density and stress like the body; only their
//! motion is prescribed, so a clamp carries the bending moment.

use std::marker::PhantomData;

use super::{stable_step, with_shear, Kinematics, Scheme};
use crate::contact::{ContactForce, ContactPairs};
use crate::crack::Cracks;
use crate::damage::{Failure, Site};
use crate::eos::{solve_energy, Eos, EquationOfState};
use crate::formulation::Conventional;
use crate::formulation::Discretisation;
use crate::gradient_correction::{regular_inverse, spectral_norm, BonetLok};
use crate::kernel::Kernel;
use crate::neighbours::NeighbourList;
use crate::pair::{self, Coupling, Input, PairTerm, Rates};
use crate::parallel;
use crate::particles::{permute, Particles, Thermo};
use crate::reference;
use crate::settings::Settings;
use crate::state::SolidState;
use crate::strength::{Point, Strength, Tensor};
use crate::terms::axisymmetric::{self, RingGradient, RingStressForce};
use crate::terms::{MaxSpeed, MovingFrame, StressForce, VelocityGradient};
use crate::types::{Matrix, Real, Vector};
use crate::variables::{Local, Variable};

/// What a solid scheme is built from, besides the settings.
#[derive(Clone, Debug)]
pub struct SolidSetup<const D: usize> {
    /// Each material's equation of state.
    pub materials: Vec<Eos>,
    /// Each material's strength.
    pub strength: Vec<Strength>,
    /// Each material's damage model and pressure cutoff.
    pub failure: Vec<Failure>,
    /// Which bodies meet through contact.
    pub contact: ContactPairs,
    /// The stress and the models' variables to start from.
    pub state: SolidState,
    /// The reference positions of the hourglass stiffness.
    pub reference: Vec<Vector<D>>,
}

/// The solid scheme with the rates loop's terms `R`, the force loop's terms `A` and the pairs'
/// coupling `J`.
#[derive(Clone)]
pub struct Solid<const D: usize, K, F, R, A, J> {
    core: Core<D>,
    rates: R,
    forces: A,
    _scheme: PhantomData<(K, F, J)>,
}

/// Which pairs a solid scheme's loops couple as one continuum, chosen with the term lists: the
/// bare scheme's [`Bodies`], the scheme with options' [`Cracked`] (which a scene with damage or
/// a pressure cutoff takes), so that a scene without options or failure asks nothing per pair.
pub trait Joints<const D: usize>: Clone + Send + Sync + 'static {
    /// The coupling the loops are given.
    type Coupling<'a>: Coupling;
    /// The coupling of the scheme's current state.
    fn of(setup: &SolidSetup<D>) -> Self::Coupling<'_>;
}

/// The case's bodies in contact are apart, every other pair is coupled.
#[derive(Clone, Copy, Debug, Default)]
pub struct Bodies;

impl<const D: usize> Joints<D> for Bodies {
    type Coupling<'a> = &'a ContactPairs;
    #[inline(always)]
    fn of(setup: &SolidSetup<D>) -> &ContactPairs {
        &setup.contact
    }
}

/// As [`Bodies`], and a pair of failed particles is apart too ([`crate::crack`]).
#[derive(Clone, Copy, Debug, Default)]
pub struct Cracked;

impl<const D: usize> Joints<D> for Cracked {
    type Coupling<'a> = Cracks<'a>;
    #[inline(always)]
    fn of(setup: &SolidSetup<D>) -> Cracks<'_> {
        let internal = &setup.state.internal;
        let failing = setup.failure.iter().any(Failure::is_on);
        let slot = internal.slot(Variable::Damage).filter(|_| failing);
        Cracks::new(&setup.contact, internal.values(), internal.width(), slot)
    }
}

/// What the solid scheme keeps whatever its terms: the stages that are not pair loops are
/// methods of this, compiled once per dimension.
/// (The total-Lagrangian scheme shares it: only its pair loops differ.)
#[derive(Clone, Debug)]
pub(super) struct Core<const D: usize> {
    pub(super) setup: SolidSetup<D>,
    pub(super) settings: Settings,
    pub(super) kinematics: Vec<Kinematics>,
    pub(super) stable_dt: Vec<Real>,
    pub(super) scratch: Scratch<D>,
}

/// The per-particle arrays of the solid pair loops, all particles long.
#[derive(Clone, Debug)]
pub(super) struct Scratch<const D: usize> {
    /// Velocity gradients `L_i`.
    pub(super) gradient: Vec<Matrix<D>>,
    /// Gradient corrections `C_i` (the identity where the correction is off).
    pub(super) correction: Vec<Matrix<D>>,
    /// `sigma_i C_i`, the stress the momentum equation's pair loop reads.
    pub(super) pair_stress: Vec<Matrix<D>>,
    /// Deviatoric power `(S^n + S^{n+1})/2 : D`.
    pub(super) deviatoric_work: Vec<Real>,
    /// The heating loop's `de_i/dt` (zero where no term heats there).
    pub(super) heating: Vec<Real>,
    /// Monaghan's artificial stress tensors `R_i` (empty where that term is off).
    pub(super) artificial: Vec<Matrix<D>>,
    /// The deformation gradients `F_i` from the reference positions (hourglass stiffness).
    pub(super) deformation: Vec<Matrix<D>>,
    /// The hourglass stiffness's part of `a^n`.
    pub(super) hourglass_acceleration: Vec<Vector<D>>,
    /// Its work over the last kick, `-a_hg . (v^{n-1/2} + v^{n+1/2}) / 2 dt`, per unit mass: the
    /// internal energy it adds in this step.
    pub(super) kick_heating: Vec<Real>,
    /// An axisymmetric run's hoop strain rate `v_r / r` at the half step (written by the rates
    /// stage, read by the update of the same step; empty elsewhere).
    pub(super) hoop_rate: Vec<Real>,
    /// An axisymmetric run's `sigma_tt / (2 pi r rho)`, which the hoop force reads (written by
    /// the forces stage; empty elsewhere).
    pub(super) hoop: Vec<Real>,
}

impl<const D: usize> Core<D> {
    /// Reorders every per-particle array as [`Particles::permute`] does: the state, the
    /// reference positions and the scratch (some of which, the hourglass stiffness's
    /// acceleration and kick heating, carries over from one step to the next).
    pub(super) fn permute(&mut self, order: &[usize]) {
        self.setup.state.permute(order);
        permute(&mut self.setup.reference, order);
        permute(&mut self.kinematics, order);
        permute(&mut self.stable_dt, order);
        let s = &mut self.scratch;
        permute(&mut s.gradient, order);
        permute(&mut s.correction, order);
        permute(&mut s.pair_stress, order);
        permute(&mut s.deviatoric_work, order);
        permute(&mut s.heating, order);
        permute(&mut s.artificial, order);
        permute(&mut s.deformation, order);
        permute(&mut s.hourglass_acceleration, order);
        permute(&mut s.kick_heating, order);
    }
}

impl<const D: usize> Scratch<D> {
    pub(super) fn new(n: usize, artificial: bool) -> Self {
        Self {
            gradient: vec![Matrix::<D>::zeros(); n],
            correction: vec![Matrix::<D>::identity(); n],
            pair_stress: vec![Matrix::<D>::zeros(); n],
            deviatoric_work: vec![0.0; n],
            heating: vec![0.0; n],
            artificial: if artificial { vec![Matrix::<D>::zeros(); n] } else { Vec::new() },
            deformation: vec![Matrix::<D>::identity(); n],
            hourglass_acceleration: vec![Vector::<D>::zeros(); n],
            kick_heating: vec![0.0; n],
            hoop_rate: Vec::new(),
            hoop: Vec::new(),
        }
    }
}

/// Builds the solid scheme of `settings` for `n` particles. Each loop's term list is the
/// formulation's part (the largest relative speed and the velocity gradient; the contact and
/// stress forces), then the options, each `Some` where the settings turn it on, then (forces)
/// the moving-frame term. The lists' order is the order in which a loop adds the terms; where no
/// option is on, the lists are the bare ones (without the options' branches).
pub fn build<const D: usize, K: Kernel, F: Discretisation>(
    setup: SolidSetup<D>,
    settings: &Settings,
    n: usize,
) -> Box<dyn Scheme<D>> {
    let (monaghan, switched) = super::monaghan_terms(settings);
    let core = Core {
        scratch: Scratch::new(n, settings.artificial_stress.is_some()),
        setup,
        settings: *settings,
        kinematics: vec![Kinematics::default(); n],
        stable_dt: vec![Real::INFINITY; n],
    };
    let contact = ContactForce { distance: core.setup.contact.distance };
    if settings.axisymmetric {
        // The RZ equations (conventional formulation only; the case refuses the options).
        let mut core = core;
        (core.scratch.hoop_rate, core.scratch.hoop) = (vec![0.0; n], vec![0.0; n]);
        let (rates, forces) = ((MaxSpeed, RingGradient, monaghan), (contact, RingStressForce, monaghan));
        return Box::new(Solid::<D, K, Conventional, _, _, Cracked> {
            core,
            rates,
            forces,
            _scheme: PhantomData,
        });
    }
    let bonet_lok = settings.gradient_correction.then(BonetLok::<F>::default);
    let (rates, forces) =
        ((MaxSpeed, VelocityGradient::<F>::default()), (contact, StressForce::<F>::default()));
    let rate_options = (bonet_lok, monaghan, switched);
    let force_options = (settings.artificial_stress, monaghan, switched, settings.hourglass);
    let moving_frame = MovingFrame::<F>::default();
    let failing = core.setup.failure.iter().any(Failure::is_on);
    if PairTerm::<D>::is_on(&rate_options) || PairTerm::<D>::is_on(&force_options) || failing {
        let (rates, forces) = ((rates, rate_options), ((forces, force_options), moving_frame));
        Box::new(Solid::<D, K, F, _, _, Cracked> { core, rates, forces, _scheme: PhantomData })
    } else {
        let forces = (forces, moving_frame);
        Box::new(Solid::<D, K, F, _, _, Bodies> { core, rates, forces, _scheme: PhantomData })
    }
}

impl<const D: usize> Core<D> {
    /// The rates and the forces, the drift loop ahead of them where it runs (XSPH) and the heating
    /// loop between them where it runs (the hourglass viscosity reads the neighbours' `L`); the
    /// hourglass stiffness's `F` and springs are within the force stage's depth (positions only,
    /// then the neighbours' `F`), as the stress is.
    pub(super) fn chained_loops(&self) -> usize {
        2 + usize::from(self.settings.xsph.is_some()) + usize::from(self.settings.hourglass.is_some())
    }

    /// How much the hourglass stiffness shortens the stable step, `sqrt(1 + beta)` (1 without).
    fn stiffness_factor(&self) -> Real {
        self.settings.hourglass_stiffness.map_or(1.0, |s| (1.0 + s.beta).sqrt())
    }

    /// The hourglass stiffness's accelerations (into the scratch), where it is on: the
    /// deformation gradients of all evolving particles, then the springs of the active ones.
    fn hourglass_stiffness<K: Kernel>(&mut self, p: &Particles<D>, list: &NeighbourList) {
        let Some(model) = self.settings.hourglass_stiffness else { return };
        let (reference, contact) = (&self.setup.reference, &self.setup.contact);
        let scratch = &mut self.scratch;
        reference::deformation_gradient::<D, K>(p, reference, list, contact, &mut scratch.deformation[..]);
        let f = &scratch.deformation;
        let out = &mut scratch.hourglass_acceleration[..p.active];
        reference::hourglass_stiffness::<D, K>(p, reference, f, list, contact, &model, out);
    }

    /// Adds the hourglass stiffness's accelerations to `out`.
    pub(super) fn add_hourglass_stiffness(&self, out: &mut [Vector<D>]) {
        let a_hg = &self.scratch.hourglass_acceleration;
        parallel::for_each_mut(out, |i, a| *a += a_hg[i]);
    }

    pub(super) fn before_kick(&mut self, particles: &Particles<D>, kick: Real) {
        if self.settings.hourglass_stiffness.is_none() {
            return;
        }
        // The hourglass stiffness's work over this kick goes into the internal energy.
        let (v, a, a_hg) =
            (&particles.velocity, &particles.acceleration, &self.scratch.hourglass_acceleration);
        parallel::for_each_mut(&mut self.scratch.kick_heating[..particles.active], |i, heat| {
            *heat = -a_hg[i].dot(&(v[i] + a[i] * (0.5 * kick))) * kick;
        });
    }

    /// Particle `i`'s velocity gradient, correction and kinematics from its rates sums.
    fn collect(
        thermo: &[Thermo],
        corrected: bool,
        i: usize,
        s: &Rates<D>,
        (o, l_out, c_out): (&mut Kinematics, &mut Matrix<D>, &mut Matrix<D>),
    ) {
        let rho_i = thermo[i].density;
        let mut l = s.gradient / rho_i;
        if corrected {
            let b = s.correction / rho_i;
            *c_out = Matrix::<D>::identity();
            if let Some(inverse) = regular_inverse(&b) {
                l *= inverse;
                *c_out = inverse.transpose();
            }
        }
        let gain = if corrected { spectral_norm(c_out) } else { 1.0 };
        *l_out = l;
        *o = Kinematics {
            density_rate: -rho_i * l.trace(),
            max_relative_speed: s.max_speed2.sqrt(),
            pair_energy_rate: s.energy,
            pressure_work: 0.0,
            hoop_work: 0.0,
            gradient_gain: gain,
        };
    }

    pub(super) fn update(
        &mut self,
        particles: &mut Particles<D>,
        dt: Real,
        signal_factor: Real,
        h_cap: &[Real],
    ) -> Real {
        super::adapt_smoothing_lengths(&self.settings, particles, &self.kinematics, dt, h_cap);
        let evolving = self.kinematics.len();
        let vnr = self.settings.viscosity.von_neumann_richtmyer();
        let viscosity = self.settings.viscosity;
        let courant = self.settings.courant;
        let stiffness = self.stiffness_factor();
        let (materials, strength) = (&self.setup.materials, &self.setup.strength);
        let kin = &self.kinematics;
        let scratch = &mut self.scratch;
        let (gradient, heating, kick_heating) = (&scratch.gradient, &scratch.heating, &scratch.kick_heating);
        // An axisymmetric run's hoop strain rate, the 3 x 3 tensors' third axis (empty: none).
        let hoop_rate = &scratch.hoop_rate;
        // Its energy strain rate, dual to the RZ momentum equation: the (r, z) block in
        // `correction`, the hoop part `G v_r / r` (`Kinematics::hoop_work` holds `G`).
        let energy_rate = |i: usize| {
            let mut e = crate::strength::embed(&scratch.correction[i]);
            e[(2, 2)] = kin[i].hoop_work * hoop_rate[i];
            e
        };
        let p = particles;
        let (h, material, x) = (&p.smoothing_length, &p.material, &p.position);
        let failure = &self.setup.failure;
        let SolidState { deviatoric, internal, .. } = &mut self.setup.state;
        let (damage, width) = (internal.slot(Variable::Damage), internal.width());
        let (variables, values) = internal.parts_mut();
        let thermo = &p.thermo;
        // 1. Stress and the models' variables, and the deviatoric power (S^n + S^{n+1})/2 : D
        // of the stress that acts ((1 - D) S where there is damage).
        let work = &mut scratch.deviatoric_work;
        parallel::for_each_mut2_with_rows(
            &mut deviatoric[..evolving],
            work,
            &mut values[..evolving * width],
            width,
            |i, s, w, row| {
                let mut l = crate::strength::embed(&gradient[i]);
                if let Some(&rate) = hoop_rate.get(i) {
                    l[(2, 2)] = rate;
                }
                let (s_old, mat) = (*s, material[i] as usize);
                let damage_old = damage.map_or(0.0, |k| row[k]);
                let internal = Local::new(variables, row);
                let mut point = Point { density: thermo[i].density, pressure: thermo[i].pressure, internal };
                let flow;
                (*s, flow) = strength[mat].update(&s_old, &mut point, &l, dt);
                let site = Site {
                    smoothing_length: h[i],
                    wave_speed: thermo[i].sound_speed,
                    shear_modulus: strength[mat].shear_modulus(),
                };
                failure[mat].damage.update(s, &mut point, &flow, &site, dt);
                let d = if hoop_rate.is_empty() {
                    (l + l.transpose()) * 0.5
                } else {
                    let e = energy_rate(i);
                    (e + e.transpose()) * 0.5
                };
                *w = match damage {
                    None => ((s_old + *s) * 0.5).component_mul(&d).sum(),
                    Some(k) => {
                        ((s_old * (1.0 - damage_old) + *s * (1.0 - row[k])) * 0.5).component_mul(&d).sum()
                    }
                };
            },
        );
        // 2. Density, energy (pressure work time-centred), pressure, wave speed, stable step.
        let work = &scratch.deviatoric_work;
        let rows = &mut values[..evolving * width];
        parallel::for_each_mut2_with_rows(
            &mut p.thermo[..evolving],
            &mut self.stable_dt,
            rows,
            width,
            |i, th, stable, row| {
                let k = &kin[i];
                let mat = material[i] as usize;
                let eos = &materials[mat];
                let rho_old = th.density;
                let rho = rho_old + dt * k.density_rate;
                let rho_mid = 0.5 * (rho_old + rho);
                let div_v = gradient[i].trace() + hoop_rate.get(i).copied().unwrap_or(0.0);
                let q = vnr.map_or(0.0, |m| m.pressure(rho_mid, th.sound_speed, div_v, h[i]));
                let div_e = if hoop_rate.is_empty() { div_v } else { energy_rate(i).trace() };
                let kappa = 0.5 * dt * div_e / rho_mid;
                let update = |a: Real, b: Real| {
                    (th.internal_energy - kappa * (th.pressure + a + 2.0 * q)
                        + dt * (work[i] / rho_mid + k.pair_energy_rate + heating[i])
                        + kick_heating[i])
                        / (1.0 + kappa * b)
                };
                let mut e = solve_energy(eos, rho, th.internal_energy, update);
                let mut pressure = eos.pressure(rho, e);
                // Damage and the pressure cutoff change the pressure that acts; the energy then
                // takes the work of that pressure, held over the step's second half.
                if let (true, Some(k)) = (failure[mat].is_on(), damage) {
                    let acting;
                    (acting, row[k]) = failure[mat].acting_pressure(pressure, row[k]);
                    if acting != pressure {
                        (e, pressure) = (update(acting, 0.0), acting);
                    }
                }
                let c = with_shear(eos.sound_speed(rho, e, pressure), strength[mat].shear_modulus(), rho);
                *th = Thermo {
                    density: rho,
                    internal_energy: e,
                    pressure,
                    sound_speed: c,
                    viscous_pressure: q,
                };
                let speed = k.max_relative_speed + signal_factor * c;
                let length = if hoop_rate.is_empty() { h[i] } else { super::ring_step_length(h[i], x[i][0]) };
                *stable = stable_step(courant, length, c, speed, div_v, &viscosity)
                    / (k.gradient_gain.max(1.0).sqrt() * stiffness);
            },
        );
        self.stable_dt.iter().cloned().fold(Real::INFINITY, Real::min)
    }

    /// `sigma_i C_i` for the force loop, and the artificial stress tensors where they are on.
    fn pair_stresses(&mut self, particles: &Particles<D>) {
        let scratch = &mut self.scratch;
        let (th, state) = (&particles.thermo, &self.setup.state);
        if let Some(model) = self.settings.artificial_stress {
            parallel::for_each_mut(&mut scratch.artificial, |i, r| {
                let sigma = state.acting_deviatoric(i) - Tensor::identity() * th[i].total_pressure();
                *r = model.tensor::<D>(&sigma, th[i].density);
            });
        }
        let (c, corrected) = (&scratch.correction, self.settings.gradient_correction);
        if self.settings.axisymmetric {
            // `sigma / (2 pi r rho^2)` and the hoop force's `sigma_tt / (2 pi r rho)`.
            let x = &particles.position;
            parallel::for_each_mut2(&mut scratch.pair_stress, &mut scratch.hoop, |i, t, hoop| {
                let s = state.acting_deviatoric(i);
                let p = th[i].total_pressure();
                let ring = std::f64::consts::TAU * x[i][0] * th[i].density;
                *t = (Matrix::<D>::from_fn(|r, k| s[(r, k)]) - Matrix::<D>::identity() * p)
                    / (ring * th[i].density);
                *hoop = (s[(2, 2)] - p) / ring;
            });
            return;
        }
        parallel::for_each_mut(&mut scratch.pair_stress, |i, t| {
            let s = state.acting_deviatoric(i);
            let sigma =
                Matrix::<D>::from_fn(|r, k| s[(r, k)]) - Matrix::<D>::identity() * th[i].total_pressure();
            *t = if corrected { sigma * c[i] } else { sigma };
        });
    }

    pub(super) fn start_step(&mut self, particles: &Particles<D>, signal_factor: Real) -> Real {
        let (courant, viscosity) = (self.settings.courant, self.settings.viscosity);
        let stiffness = self.stiffness_factor();
        let axisymmetric = self.settings.axisymmetric;
        let (kin, p) = (&self.kinematics, particles);
        parallel::for_each_mut(&mut self.stable_dt, |i, stable| {
            let th = &p.thermo[i];
            let div_v = -kin[i].density_rate / th.density;
            let speed = kin[i].max_relative_speed + signal_factor * th.sound_speed;
            let h = p.smoothing_length[i];
            let length = if axisymmetric { super::ring_step_length(h, p.position[i][0]) } else { h };
            *stable = stable_step(courant, length, th.sound_speed, speed, div_v, &viscosity)
                / (kin[i].gradient_gain.max(1.0).sqrt() * stiffness);
        });
        self.stable_dt.iter().cloned().fold(Real::INFINITY, Real::min)
    }
}

impl<const D: usize, K: Kernel, F: Discretisation, R: PairTerm<D>, A: PairTerm<D>, J: Joints<D>> Scheme<D>
    for Solid<D, K, F, R, A, J>
{
    fn boxed_clone(&self) -> Box<dyn Scheme<D>> {
        Box::new(self.clone())
    }

    fn permute(&mut self, order: &[usize]) -> bool {
        self.core.permute(order);
        true
    }

    fn evolving(&self) -> usize {
        self.core.kinematics.len()
    }

    fn before_kick(&mut self, particles: &Particles<D>, kick: Real) {
        self.core.before_kick(particles, kick);
    }

    fn chained_loops(&self) -> usize {
        self.core.chained_loops()
    }

    fn drift(&mut self, particles: &Particles<D>, list: &NeighbourList, out: &mut [Vector<D>]) -> bool {
        let Some(xsph) = &self.core.settings.xsph else { return false };
        pair::drift::<D, K, _, _>(&Input::of(particles, 0.0), list, &J::of(&self.core.setup), xsph, out);
        true
    }

    fn rates(&mut self, particles: &Particles<D>, list: &NeighbourList, half_dt: Real, _h_cap: &[Real]) {
        let input = Input::of(particles, half_dt);
        let core = &mut self.core;
        let corrected = core.settings.gradient_correction;
        let coupling = J::of(&core.setup);
        let scratch = &mut core.scratch;
        let rows = (&mut core.kinematics[..], &mut scratch.gradient[..], &mut scratch.correction[..]);
        let thermo = &particles.thermo;
        if core.settings.axisymmetric {
            // The energy strain rate of the RZ momentum equation into `correction`, its hoop
            // factor into the kinematics (`sph_core::terms::axisymmetric::RingGradient`).
            let (x, v) = (&particles.position, &particles.velocity);
            let collect =
                |i: usize, s: Rates<D>, (o, l, c): (&mut Kinematics, &mut Matrix<D>, &mut Matrix<D>)| {
                    Core::<D>::collect(thermo, false, i, &s, (&mut *o, &mut *l, &mut *c));
                    let ring = std::f64::consts::TAU * axisymmetric::radius(&x[i], &v[i], half_dt);
                    *c = s.correction / (ring * thermo[i].density);
                    o.hoop_work = s.hoop_work / std::f64::consts::TAU;
                };
            pair::rates::<D, K, _, _, _>(&input, list, &coupling, &self.rates, rows, &collect);
        } else {
            let collect = |i: usize, s: Rates<D>, row| Core::<D>::collect(thermo, corrected, i, &s, row);
            pair::rates::<D, K, _, _, _>(&input, list, &coupling, &self.rates, rows, &collect);
        }
        if core.settings.axisymmetric {
            // The hoop strain rate `v_r / r` at the half step, and its part of the continuity rate.
            let (x, v) = (&particles.position, &particles.velocity);
            parallel::for_each_mut2(&mut scratch.hoop_rate, &mut core.kinematics, |i, rate, k| {
                *rate = v[i][0] / axisymmetric::radius(&x[i], &v[i], half_dt);
                k.density_rate -= thermo[i].density * *rate;
            });
        }
        // The heating loop, for the one term that heats there (compiled once, not per list).
        if let Some(hourglass) = &core.settings.hourglass {
            let input = Input { gradient: &scratch.gradient, ..input };
            pair::heating::<D, K, _, _>(&input, list, &coupling, hourglass, &mut scratch.heating);
        }
    }

    fn kinematics(&self) -> &[Kinematics] {
        &self.core.kinematics
    }

    fn update(&mut self, particles: &mut Particles<D>, dt: Real, h_cap: &[Real]) -> Real {
        let factor = self.rates.signal_factor() + self.forces.signal_factor();
        self.core.update(particles, dt, factor, h_cap)
    }

    fn forces(
        &mut self,
        particles: &Particles<D>,
        list: &NeighbourList,
        half_dt: Real,
        out: &mut [Vector<D>],
    ) {
        self.core.pair_stresses(particles);
        let core = &mut self.core;
        let input = Input {
            stress: &core.scratch.pair_stress,
            gradient: &core.scratch.gradient,
            artificial: &core.scratch.artificial,
            hoop: &core.scratch.hoop,
            ..Input::of(particles, half_dt)
        };
        pair::forces::<D, K, _, _>(&input, list, &J::of(&core.setup), &self.forces, out);
        if core.settings.hourglass_stiffness.is_some() {
            core.hourglass_stiffness::<K>(particles, list);
            core.add_hourglass_stiffness(out);
        }
    }

    fn start_step(&mut self, particles: &Particles<D>) -> Real {
        let factor = self.rates.signal_factor() + self.forces.signal_factor();
        self.core.start_step(particles, factor)
    }

    fn stable_steps(&self) -> &[Real] {
        &self.core.stable_dt
    }

    fn resumed(&mut self, particles: &Particles<D>, list: &NeighbourList) {
        // The hourglass stiffness's part of `a^n` depends on positions only: recompute it.
        self.core.hourglass_stiffness::<K>(particles, list);
    }

    fn solid(&self) -> Option<&SolidState> {
        Some(&self.core.setup.state)
    }

    fn solid_mut(&mut self) -> Option<(&mut SolidState, &mut [Vector<D>])> {
        let setup = &mut self.core.setup;
        Some((&mut setup.state, &mut setup.reference))
    }

    fn reference(&self) -> &[Vector<D>] {
        &self.core.setup.reference
    }

    fn contact(&self) -> Option<&ContactPairs> {
        Some(&self.core.setup.contact)
    }
}
