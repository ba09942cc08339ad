//! Artificial conductivity (Price 2008, `simulation.conductivity`): heat flows from hot to cold
//! neighbours, the total energy is conserved pair by pair, nothing flows where the pressure is
//! uniform (its signal speed is `sqrt(|p_i - p_j| / rho_ij)`), boundary particles take no heat,
//! and on Sod's tube it is a term the run really uses.

use sph_core::conductivity::Conductivity;
use sph_core::kernel::CubicSpline;
use sph_core::neighbours::NeighbourSearch;
use sph_core::pair::{self, Continuum, Input, Rates};
use sph_core::{Particles, Real, Vector};

mod common;

const DX: Real = 0.01;

/// A 1D lattice of `n` particles of unit density, with internal energy and pressure from the
/// given profiles; the last `boundary` particles are boundary particles.
fn tube(n: usize, boundary: usize, e: impl Fn(Real) -> Real, p: impl Fn(Real) -> Real) -> Particles<1> {
    let mut particles = Particles::<1>::default();
    for k in 0..n {
        let x = (k as Real + 0.5) * DX;
        particles.push(Vector::<1>::new(x), Vector::<1>::zeros(), DX, 1.0, e(x), 1.3 * DX, 0, 0);
        particles.thermo[k].pressure = p(x);
    }
    particles.active = n - boundary;
    particles
}

/// `de_i/dt` of the conductivity alone for every active particle.
fn heating(p: &Particles<1>, alpha: Real) -> Vec<Real> {
    let mut search = NeighbourSearch::<1>::new(2.0 * 1.3 * DX, 0.0);
    search.build(&p.position, p.active);
    let mut out = vec![0.0; p.active];
    let collect = |_: usize, s: Rates<1>, o: &mut Real| *o = s.energy;
    let term = Conductivity { alpha };
    pair::rates::<1, CubicSpline, _, _, _>(
        &Input::of(p, 0.0),
        search.list(),
        &Continuum,
        &term,
        &mut out[..],
        &collect,
    );
    out
}

#[test]
fn heat_flows_from_hot_to_cold_and_the_total_is_conserved() {
    // A hot, high-pressure middle (a smoothed step in e and p) in a cold tube.
    let bump = |x: Real| 1.0 + 4.0 * (-((x - 0.5) / 0.05).powi(2)).exp();
    let p = tube(100, 0, bump, bump);
    let rate = heating(&p, 1.0);
    let hottest = (0..100)
        .max_by(|&a, &b| p.thermo[a].internal_energy.total_cmp(&p.thermo[b].internal_energy))
        .unwrap();
    assert!(rate[hottest] < 0.0, "the hottest particle cools: {}", rate[hottest]);
    // Where the profile is flat and cold (far from the bump) nothing flows.
    assert!(rate[5].abs() < 1e-12 && rate[95].abs() < 1e-12, "{} {}", rate[5], rate[95]);
    // Cold particles on the bump's flanks warm up.
    assert!(rate[(0.38 / DX) as usize] > 0.0 && rate[(0.62 / DX) as usize] > 0.0);
    // Pairwise antisymmetric (m_i de_i = -m_j de_j): the mass-weighted sum vanishes to round-off.
    let (sum, scale): (Real, Real) = (0..100)
        .map(|i| (p.mass[i] * rate[i], (p.mass[i] * rate[i]).abs()))
        .fold((0.0, 0.0), |a, b| (a.0 + b.0, a.1 + b.1));
    assert!(sum.abs() < 1e-14 * scale, "{sum:e} of {scale:e}");
    // Linear in alpha.
    let twice = heating(&p, 2.0);
    assert!((0..100).all(|i| (twice[i] - 2.0 * rate[i]).abs() <= 1e-14 * rate[i].abs().max(1e-300)));
}

#[test]
fn nothing_flows_where_the_pressure_is_uniform_and_walls_take_no_heat() {
    // A jump in e at uniform p (a contact in equilibrium): the signal speed is zero.
    let contact = tube(100, 0, |x| if x < 0.5 { 1.0 } else { 8.0 }, |_| 1.0);
    assert!(heating(&contact, 1.0).iter().all(|&r| r == 0.0));
    // Hot particles next to colder boundary particles: the boundary takes no heat, so the
    // active particles' total heating is zero by antisymmetry among themselves.
    let walled = tube(100, 10, |x| 2.0 - x, |x| 2.0 - x);
    let rate = heating(&walled, 1.0);
    let sum: Real = (0..90).map(|i| walled.mass[i] * rate[i]).sum();
    let scale: Real = (0..90).map(|i| (walled.mass[i] * rate[i]).abs()).sum();
    assert!(scale > 0.0 && sum.abs() < 1e-14 * scale, "{sum:e} of {scale:e}");
}

/// Sod's tube with conductivity `alpha`: (L1 errors of density, velocity and pressure over
/// 0.1 < x < 0.9, the largest |p - p*| within 0.05 of the contact, the energy drift).
fn sod(alpha: Real) -> ([Real; 3], Real, Real) {
    let run = common::run_sod("conventional", 100, 0.125, &[&format!("simulation.conductivity={alpha}")])
        .expect("stable");
    let (st, w) = (&run.state, &run.exact);
    let (x, p) = (st.position(), st.pressure());
    let contact = 0.5 + w.contact_speed() * 0.2;
    let blip = (0..st.active)
        .filter(|&i| (x[i] - contact).abs() < 0.05)
        .map(|i| (p[i] - w.star().pressure).abs())
        .fold(0.0, Real::max);
    (run.l1, blip, (run.energy.1 - run.energy.0) / run.energy.0)
}

/// Measured (100 particles, t = 0.2): without conductivity the pressure at the contact
/// overshoots p* = 0.303 by 0.479 and L1(p) is 3.35e-2; with alpha = 1 the overshoot is 0.204
/// (0.43 of it) and L1(p) 2.68e-2 (0.80 of it), L1 of density and velocity fall too (0.84 and
/// 0.84 of theirs), and the energy drift goes from +1.10e-3 to +7.2e-4. The bounds are the
/// claims of Price (2008) with a margin over the measured ratios: the blip at least halves, and
/// no L1 error grows.
#[test]
fn on_sod_it_lowers_the_contact_blip() {
    let (l1_off, blip_off, drift_off) = sod(0.0);
    let (l1_on, blip_on, drift_on) = sod(1.0);
    println!("L1 (rho, u, p) {l1_off:.4?} -> {l1_on:.4?}; blip {blip_off:.4} -> {blip_on:.4}; drift {drift_off:+.3e} -> {drift_on:+.3e}");
    assert!(blip_on < 0.5 * blip_off, "the contact's pressure blip: {blip_off} -> {blip_on}");
    assert!((0..3).all(|k| l1_on[k] < l1_off[k]), "{l1_off:?} -> {l1_on:?}");
    // The term exchanges energy between particles and adds none: the drift (time integration,
    // walls) does not grow.
    assert!(drift_on.abs() <= drift_off.abs(), "{drift_off:e} -> {drift_on:e}");
}
