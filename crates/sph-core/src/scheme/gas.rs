//! The scheme of a fluid: stress `sigma = -(p + q) I`, no strength.
//!
//! - rates (at the half step): the continuity rate in the formulation's form, the largest
//!   relative speed, the pairwise energy rates (the symmetric energy equation, Monaghan's
//!   heating, artificial conductivity where they are on);
//! - the summation density at the new positions, `rho^{n+1} = sum_j m_j W_ij(x^{n+1}, h^n)`,
//!   where the case asks for it (`simulation.density = "summation"`), whose change then gives
//!   the energy equation its `div v = -(rho^{n+1} - rho^n) / (dt rho^{n+1/2})`;
//! - update: `rho^{n+1} = rho^n + dt d rho/dt` (or the summation density), the von
//!   Neumann-Richtmyer pressure `q^{n+1/2}`,
//!   and the energy with the time-centred work `de = -((p^n + p^{n+1}) / 2 + q) / rho^{n+1/2}
//!   div v dt` plus the pair rates, solved in closed form because every equation of state is
//!   affine in `e`; then `p^{n+1}`, `c^{n+1}` and the stable step;
//! - forces: the pressure force in the formulation's form, the pair terms' forces, the
//!   moving-frame term where the formulation has it.

use std::marker::PhantomData;

use super::{stable_step, Kinematics, Scheme, SolidState};
use crate::eos::{solve_energy, Eos, EquationOfState};
use crate::formulation::Conventional;
use crate::formulation::Discretisation;
use crate::kernel::Kernel;
use crate::neighbours::NeighbourList;
use crate::pair::{self, Continuum, Input, PairTerm, Rates};
use crate::parallel;
use crate::particles::{permute, Particles, Thermo};
use crate::settings::{EnergyForm, Settings};
use crate::terms::axisymmetric::{self, RingDivergence, RingPressureForce};
use crate::terms::{CompatibleWork, Divergence, MaxSpeed, MovingFrame, PressureForce, SymmetricEnergy};
use crate::types::{Real, Vector};

/// The fluid scheme with the rates loop's terms `R` and the force loop's terms `A`.
#[derive(Clone)]
pub struct Gas<const D: usize, K, F, R, A> {
    core: Core<D>,
    rates: R,
    forces: A,
    _scheme: PhantomData<(K, F)>,
}

/// What the fluid scheme keeps whatever its terms: the stages that are not pair loops are
/// methods of this, compiled once per dimension.
#[derive(Clone, Debug)]
struct Core<const D: usize> {
    materials: Vec<Eos>,
    settings: Settings,
    active: usize,
    kinematics: Vec<Kinematics>,
    stable_dt: Vec<Real>,
    /// The summation densities at the step's new positions (empty unless the case asks for
    /// them); written by the rates stage and read by the update of the same step.
    summed: Vec<Real>,
    /// The predicted velocities `v^{n+1/2} + a^n dt/2` of every particle that the viscosity's
    /// force reads (empty without a pairwise viscosity); written by the forces stage.
    predicted: Vec<Vector<D>>,
    /// `h^{n+1/2}` of every particle for the rates loop, where the summation density gives
    /// `h^{n+1}` before it (empty otherwise); written by the rates stage.
    midpoint_h: Vec<Real>,
    /// The ring state ([`crate::terms::axisymmetric::ring_view`]) the pair loops of an
    /// axisymmetric run read (empty otherwise); written before each loop.
    ring: Vec<Thermo>,
}

/// Builds the fluid scheme of `settings` for `active` evolving particles. Each loop's term list
/// is the formulation's part (continuity and the largest relative speed; the pressure force),
/// then the options, each `Some` where the settings turn it on, then (forces) the moving-frame
/// term. The lists' order is the order in which a loop adds the terms; where no option is on,
/// the lists are the bare ones (without the options' branches).
pub fn build<const D: usize, K: Kernel, F: Discretisation>(
    materials: Vec<Eos>,
    settings: &Settings,
    active: usize,
) -> Box<dyn Scheme<D>> {
    let core = Core {
        materials,
        settings: *settings,
        active,
        kinematics: vec![Kinematics::default(); active],
        stable_dt: vec![Real::INFINITY; active],
        summed: if settings.summation_density { vec![0.0; active] } else { Vec::new() },
        predicted: Vec::new(),
        midpoint_h: Vec::new(),
        ring: Vec::new(),
    };
    if settings.axisymmetric {
        // The RZ equations (conventional formulation only; the case refuses the rest), with
        // Monaghan's viscosity as a planar term of the ring density.
        let (monaghan, _) = super::monaghan_terms(settings);
        let (rates, forces) = ((RingDivergence, MaxSpeed, monaghan), (RingPressureForce, monaghan));
        return Box::new(Gas::<D, K, Conventional, _, _> { core, rates, forces, _scheme: PhantomData });
    }
    let (monaghan, switched) = super::monaghan_terms(settings);
    let symmetric = (settings.energy == EnergyForm::Symmetric).then_some(SymmetricEnergy);
    let compatible = (settings.energy == EnergyForm::Compatible).then(CompatibleWork::<F>::default);
    let (rates, forces) = ((Divergence::<F>::default(), MaxSpeed), PressureForce::<F>::default());
    let (rate_options, force_options) =
        ((symmetric, compatible, monaghan, switched, settings.conductivity), (monaghan, switched));
    let moving_frame = MovingFrame::<F>::default();
    if PairTerm::<D>::is_on(&rate_options) || PairTerm::<D>::is_on(&force_options) {
        let (rates, forces) = ((rates, rate_options), ((forces, force_options), moving_frame));
        Box::new(Gas::<D, K, F, _, _> { core, rates, forces, _scheme: PhantomData })
    } else {
        Box::new(Gas::<D, K, F, _, _> { core, rates, forces: (forces, moving_frame), _scheme: PhantomData })
    }
}

impl<const D: usize> Core<D> {
    /// Writes particle `i`'s kinematics from its rates sums.
    fn collect(_i: usize, s: Rates<D>, o: &mut Kinematics) {
        *o = Kinematics {
            density_rate: s.density_rate,
            max_relative_speed: s.max_speed2.sqrt(),
            pair_energy_rate: s.energy,
            pressure_work: s.pressure_work,
            hoop_work: s.hoop_work,
            gradient_gain: 1.0,
        };
    }

    /// The one loop after the kinematics: `h^{n+1}` (with adaptive smoothing), density, energy,
    /// pressure, sound speed and the stable step, particle by particle.
    fn update(
        &mut self,
        particles: &mut Particles<D>,
        dt: Real,
        signal_factor: Real,
        h_cap: &[Real],
    ) -> Real {
        let active = self.active;
        let adaptive = self.settings.adaptive_smoothing;
        let vnr = self.settings.viscosity.von_neumann_richtmyer();
        let viscosity = self.settings.viscosity;
        let energy = self.settings.energy;
        let courant = self.settings.courant;
        let materials = &self.materials;
        let kin = &self.kinematics;
        let summed = &self.summed;
        let p = particles;
        let (mass, material) = (&p.mass, &p.material);
        // An axisymmetric particle's smoothing length follows its section's area `m / eta`.
        let axisymmetric = self.settings.axisymmetric;
        let rings: &[Vector<D>] = if axisymmetric { &p.position } else { &[] };
        let rows = (&mut p.thermo[..active], &mut self.stable_dt[..], &mut p.smoothing_length[..active]);
        parallel::for_each_row(rows, |i, (th, stable, h)| {
            let eos = &materials[material[i] as usize];
            let k = &kin[i];
            let rho_old = th.density;
            let rho = if summed.is_empty() { rho_old + dt * k.density_rate } else { summed[i] };
            if let Some(eta) = adaptive {
                let rho_h = if rings.is_empty() { rho } else { std::f64::consts::TAU * rings[i][0] * rho };
                *h = super::adapted_smoothing_length::<D>(eta, mass[i], rho_h, h_cap[i]);
            }
            let h = *h;
            let rho_mid = 0.5 * (rho_old + rho);
            // With the summation density, the velocity divergence of the energy equation is the
            // one the density change itself gives: the compression work is then the `p dV` of
            // the density the particle has (with the continuity rate instead, the work and the
            // density disagree at a shock, which then makes too much entropy; measured in
            // docs/performance.md, "The summation density").
            let div_v =
                if summed.is_empty() { -k.density_rate / rho_old } else { -(rho - rho_old) / (dt * rho_mid) };
            let q = vnr.map_or(0.0, |m| m.pressure(rho_mid, th.sound_speed, div_v, h));
            let e0 = th.internal_energy;
            let e = match energy {
                // The symmetric pair sum already holds the (lagged) pressure work.
                EnergyForm::Symmetric => e0 + dt * k.pair_energy_rate,
                // `de = dt s ((p^n + q) / rho_n^2 + (p^{n+1} + q) / rho^2) / 2`.
                EnergyForm::Compatible => {
                    let (mut w0, mut w1) = (
                        0.5 * dt * k.pressure_work / (rho_old * rho_old),
                        0.5 * dt * k.pressure_work / (rho * rho),
                    );
                    if axisymmetric {
                        // The hoop force's work, `P / rho` time-centred as the force weighs it.
                        w0 += 0.5 * dt * k.hoop_work / rho_old;
                        w1 += 0.5 * dt * k.hoop_work / rho;
                    }
                    solve_energy(eos, rho, e0, |a, b| {
                        (e0 + w0 * (th.pressure + q) + w1 * (a + q) + dt * k.pair_energy_rate)
                            / (1.0 - w1 * b)
                    })
                }
                // `de = -(p_mid + q) div v dt / rho_mid`.
                EnergyForm::Formulation => {
                    let kappa = 0.5 * dt * div_v / rho_mid;
                    solve_energy(eos, rho, e0, |a, b| {
                        (e0 - kappa * (th.pressure + a + 2.0 * q) + dt * k.pair_energy_rate)
                            / (1.0 + kappa * b)
                    })
                }
            };
            let pressure = eos.pressure(rho, e);
            let c = eos.sound_speed(rho, e, pressure);
            *th = Thermo { density: rho, internal_energy: e, pressure, sound_speed: c, viscous_pressure: q };
            let speed = k.max_relative_speed + signal_factor * c;
            let length = if rings.is_empty() { h } else { super::ring_step_length(h, rings[i][0]) };
            *stable = stable_step(courant, length, c, speed, div_v, &viscosity);
        });
        self.stable_dt.iter().cloned().fold(Real::INFINITY, Real::min)
    }

    fn start_step(&mut self, particles: &Particles<D>, signal_factor: Real) -> Real {
        let (courant, viscosity) = (self.settings.courant, self.settings.viscosity);
        let (kin, p) = (&self.kinematics, particles);
        let axisymmetric = self.settings.axisymmetric;
        parallel::for_each_mut(&mut self.stable_dt, |i, stable| {
            let th = &p.thermo[i];
            let div_v = -kin[i].density_rate / th.density;
            let speed = kin[i].max_relative_speed + signal_factor * th.sound_speed;
            let h = p.smoothing_length[i];
            let length = if axisymmetric { super::ring_step_length(h, p.position[i][0]) } else { h };
            *stable = stable_step(courant, length, th.sound_speed, speed, div_v, &viscosity);
        });
        self.stable_dt.iter().cloned().fold(Real::INFINITY, Real::min)
    }
}

impl<const D: usize, K: Kernel, F: Discretisation, R: PairTerm<D>, A: PairTerm<D>> Scheme<D>
    for Gas<D, K, F, R, A>
{
    fn boxed_clone(&self) -> Box<dyn Scheme<D>> {
        Box::new(self.clone())
    }

    fn permute(&mut self, order: &[usize]) -> bool {
        permute(&mut self.core.kinematics, order);
        permute(&mut self.core.stable_dt, order);
        // `summed` is written afresh before each use.
        true
    }

    fn evolving(&self) -> usize {
        self.core.active
    }

    fn chained_loops(&self) -> usize {
        // The rates (and the summation density, at the same depth) and the forces, and the drift
        // loop ahead of them where it runs. The pairwise energy terms (conductivity, symmetric
        // energy, Monaghan's heating) are in the rates loop and add no depth.
        // With the summation density and adaptive smoothing, the rates loop reads the neighbours'
        // `h^{n+1}` from their summation density: one loop deeper.
        let settings = &self.core.settings;
        // An axisymmetric run's rates read the neighbours' last continuity rates (their half-step
        // ring densities): one loop deeper.
        2 + usize::from(settings.xsph.is_some())
            + usize::from(settings.summation_density && settings.adaptive_smoothing.is_some())
            + usize::from(settings.axisymmetric)
    }

    fn drift(&mut self, particles: &Particles<D>, list: &NeighbourList, out: &mut [Vector<D>]) -> bool {
        let Some(xsph) = &self.core.settings.xsph else { return false };
        pair::drift::<D, K, _, _>(&Input::of(particles, 0.0), list, &Continuum, xsph, out);
        true
    }

    fn rates(&mut self, particles: &Particles<D>, list: &NeighbourList, half_dt: Real, h_cap: &[Real]) {
        let input = Input::of(particles, half_dt);
        let core = &mut self.core;
        if !core.summed.is_empty() {
            crate::summation::summation_density_of::<D, K>(&input, list, &mut core.summed);
        }
        let mut midpoint = std::mem::take(&mut core.midpoint_h);
        let input = match core.settings.adaptive_smoothing {
            Some(eta) if !core.summed.is_empty() => {
                // The summation density gives `h^{n+1}` now: the half step's pairs take
                // `h^{n+1/2}`, as the force loops at the two ends of the step take `h^n` and
                // `h^{n+1}`. (With `h^n` the compatible energy of the 2D Sedov blast drifted at
                // first order in the step, +1.1% at Courant number 0.3.)
                let (m, h, summed) = (&particles.mass, &particles.smoothing_length, &core.summed);
                midpoint.clear();
                midpoint.extend(h.iter().enumerate().map(|(i, &hi)| match summed.get(i) {
                    Some(&rho) => {
                        let cap = h_cap.get(i).copied().unwrap_or(Real::INFINITY);
                        0.5 * (hi + super::adapted_smoothing_length::<D>(eta, m[i], rho, cap))
                    }
                    None => hi,
                }));
                Input { h: &midpoint, ..input }
            }
            _ => input,
        };
        let mut ring = std::mem::take(&mut core.ring);
        let input = if core.settings.axisymmetric {
            // The ring densities at the half step, `rho^n` advanced by the last step's rates
            // (with `rho^n` the hoop work's neighbour densities lag the force's by half a step,
            // and the energy of the hot RZ compression drifted at first order: -7.3e-4 at Courant
            // number 0.3, against -6.7e-5). The last step's rates carry over from one step to
            // the next without being a restart field: a resumed RZ run starts from the rates at
            // its start (`Scheme::rates` at `half_dt = 0`) and so is not the continuous run bit
            // for bit; a split run counts one loop more ([`Scheme::chained_loops`]).
            let kin = &core.kinematics;
            let predicted = |i: usize| kin.get(i).map_or(0.0, |k| half_dt * k.density_rate);
            let (x, v) = (&particles.position, &particles.velocity);
            axisymmetric::ring_view(x, v, &particles.thermo, half_dt, predicted, &mut ring);
            Input { thermo: &ring, ..input }
        } else {
            input
        };
        let out = &mut core.kinematics[..];
        pair::rates::<D, K, _, _, _>(&input, list, &Continuum, &self.rates, out, &Core::<D>::collect);
        if core.settings.axisymmetric {
            // The continuity rate at the half step's density, as the pair sums weigh the
            // neighbours.
            let (x, v, ring) = (&particles.position, &particles.velocity, &ring);
            parallel::for_each_mut(&mut core.kinematics[..], |i, k| {
                let r = axisymmetric::radius(&x[i], &v[i], half_dt);
                (k.density_rate, k.pressure_work, k.hoop_work) = axisymmetric::finish_gas_rates(
                    ring[i].density / (std::f64::consts::TAU * r),
                    r,
                    v[i][0],
                    (k.density_rate, k.pressure_work, k.hoop_work),
                );
            });
        }
        core.ring = ring;
        core.midpoint_h = midpoint;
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
        let mut predicted = std::mem::take(&mut self.core.predicted);
        if self.core.settings.viscosity.monaghan().is_some() {
            // `out` holds `a^n` until the loop overwrites it.
            predicted.clear();
            predicted.extend(particles.velocity.iter().enumerate().map(|(i, v)| match out.get(i) {
                Some(a) => v + a * half_dt,
                None => *v,
            }));
        }
        let input = Input { predicted: &predicted, ..Input::of(particles, half_dt) };
        let mut ring = std::mem::take(&mut self.core.ring);
        let input = if self.core.settings.axisymmetric {
            let (x, v) = (&particles.position, &particles.velocity);
            axisymmetric::ring_view(x, v, &particles.thermo, 0.0, |_| 0.0, &mut ring);
            Input { thermo: &ring, ..input }
        } else {
            input
        };
        pair::forces::<D, K, _, _>(&input, list, &Continuum, &self.forces, out);
        self.core.ring = ring;
        self.core.predicted = predicted;
    }

    fn start_step(&mut self, particles: &Particles<D>) -> Real {
        let factor = self.rates.signal_factor() + self.forces.signal_factor();
        self.core.start_step(particles, factor)
    }

    fn stable_steps(&self) -> &[Real] {
        &self.core.stable_dt
    }

    fn solid(&self) -> Option<&SolidState> {
        None
    }

    fn reference(&self) -> &[Vector<D>] {
        &[]
    }
}
