//! Noh's implosion in 2D and 3D with the recommended multi-D gas numerics, against the exact
//! solution of `sph_core::exact::noh`: `cases/noh_2d.toml`, a quarter with two symmetry planes
//! (100 x 100 particles as shipped; 50 x 50 in CI), and `cases/noh_3d.toml`, an octant with
//! three (25^3 as shipped, 16^3 in CI); the shipped resolutions are the ignored tests.
//!
//! Measured at t = 0.6 from the density binned by radius (bins of half a spacing): the shock
//! radius (where the binned density last exceeds the mean of the plateau's density and the
//! density just ahead of the shock), the mean density of the plateau away from the centre
//! (0.25 R to 0.75 R, and its outer part, 0.5 R to 0.9 R), the L1 error of the density ahead of
//! the shock (1.5 R to 2.5 R, where the exact density is (1 + t / r)^(d - 1)), the wall heating
//! (the innermost bin's density against the plateau's) and the total energy's change, over the
//! particles that started away from the free faces.

use sph_core::case::Case;
use sph_core::eos::{Eos, IdealGas};
use sph_core::exact::noh::Noh;
use sph_core::scene;

#[path = "common/binning.rs"]
mod binning;
#[path = "common/implosion.rs"]
mod implosion;

/// What one implosion measured at its end time.
#[derive(Debug)]
#[allow(dead_code)] // printed
struct Implosion {
    /// The binned density's shock radius, plateau, wall heating and inflow.
    profile: implosion::Profile,
    /// The total energy's relative change.
    energy_drift: f64,
    /// The closest pair over the local spacing.
    closest_pair: f64,
}

fn implosion(case: &str, overrides: &[&str]) -> Implosion {
    let text = std::fs::read_to_string(format!("{}/{case}", env!("CARGO_MANIFEST_DIR"))).expect("case");
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let case = Case::from_toml_str(&text, &o).expect("valid");
    let Eos::IdealGas(IdealGas { gamma }) = case.materials[0].eos else { panic!("an ideal gas") };
    let (dimension, dx) = (case.simulation.dimension, case.simulation.spacing);
    let mut solver = scene::build(&case).expect("build");
    // The particles that started within three spacings of the free faces (x, y or z = 1) are
    // left out of the bins: a free surface halves the summation density (they arrive at r = 0.4
    // by t = 0.6, inside the window ahead of the shock).
    let start = solver.state();
    let interior: Vec<bool> =
        start.position().chunks(dimension).map(|x| x.iter().all(|&c| c < 1.0 - 3.0 * dx)).collect();
    let e0 = solver.diagnostics().total_energy();
    let t = case.simulation.end_time;
    solver.advance_to(t).expect("stable");
    let e1 = solver.diagnostics().total_energy();
    let closest_pair = solver.closest_pair().map_or(f64::INFINITY, |c| c.ratio);
    let state = solver.state();
    let exact = Noh { dimension, gamma, density: 1.0, speed: 1.0 };
    let (x, rho) = (state.position(), state.density());
    let particles = (0..state.active)
        .filter(|&i| interior[i])
        .map(|i| ((0..dimension).map(|k| x[dimension * i + k].powi(2)).sum::<f64>().sqrt(), rho[i]));
    Implosion {
        profile: implosion::measure(&exact, t, dx, particles),
        energy_drift: (e1 - e0) / e0,
        closest_pair,
    }
}

/// 50 x 50 particles in the quarter (dx = 0.02, the shock 10 spacings out at t = 0.6).
/// Bounds: the radius within 1.5 bins (7.5%: a bin is 5% of R here); the plateau at least the
/// measured 0.905 of 16 less 2.5% and not above 16 by more than 2%; the density ahead of the
/// shock within the measured 0.35% L1 plus a quarter; the energy within 0.5% (the Sedov blasts'
/// bound, same numerics). Measured: radius +2.5%, plateau 0.905, centre 0.32 (wall heating),
/// ahead 0.35% (2.8% with the particles from the free faces binned too), energy +0.20%,
/// closest pair 0.71.
#[test]
fn implosion_2d_at_50_squared() {
    let n = implosion("cases/noh_2d.toml", &["simulation.spacing=0.02"]);
    println!("2D Noh, 50 x 50: {n:?}");
    assert!(n.profile.radius_error.abs() < 0.075, "{n:?}");
    assert!(n.profile.plateau > 0.88 && n.profile.plateau < 1.02, "{n:?}");
    assert!(n.profile.ahead_l1 < 0.0044, "{n:?}");
    assert!(n.energy_drift.abs() < 0.005, "{n:?}");
}

/// The shipped resolution, 100 x 100 (about 30 s). Measured: radius +3.75% (1.5 bins of 2.5%),
/// plateau 0.946 (the deficit from 9.5% to 5.4%, first order), centre 0.32, ahead 0.24% (from
/// 0.35%), energy +0.18%, closest pair 0.35. Bounds: those measured with the same
/// margins as above.
#[test]
#[ignore = "the shipped resolution, 100 x 100: about 30 s"]
fn implosion_2d_at_100_squared() {
    let n = implosion("cases/noh_2d.toml", &[]);
    println!("2D Noh, 100 x 100: {n:?}");
    assert!(n.profile.radius_error.abs() < 0.05, "{n:?}");
    assert!(n.profile.plateau > 0.92 && n.profile.plateau < 1.02, "{n:?}");
    assert!(n.profile.ahead_l1 < 0.003, "{n:?}");
    assert!(n.energy_drift.abs() < 0.005, "{n:?}");
}

/// `cases/noh_3d.toml` at 16^3 (dx = 0.0625: the shock only 3.2 spacings out at t = 0.6, too
/// few for a plateau: the binned density peaks at 31 of 64 and never crosses the shock
/// threshold of 40). What it checks at CI's size: the symmetry planes and the summation
/// density carry the converging inflow (the density ahead of the shock, measured 3.7% L1:
/// bound plus a quarter) and energy is kept (0.5%, measured +0.19%); the plateau bound is the
/// measured 0.294 less 10%, a guard against regressions, not a target.
#[test]
fn implosion_3d_at_16_cubed() {
    let n = implosion("cases/noh_3d.toml", &["simulation.spacing=0.0625"]);
    println!("3D Noh, 16^3: {n:?}");
    assert!(n.profile.ahead_l1 < 0.047, "{n:?}");
    assert!(n.energy_drift.abs() < 0.005, "{n:?}");
    assert!(n.profile.plateau > 0.265, "{n:?}");
}

/// The shipped resolution, 25^3 (the shock 5 spacings out). Measured: the plateau at 0.48 of 64
/// (its outer part 0.56, the peak bin 43), the shock radius +15% (a plateau short of mass spreads
/// outwards), ahead of the shock 1.2% L1, energy +0.13%: the 3D target (64^3) is not
/// run here. Bounds: energy within 0.5%, ahead within the measured 1.2% plus a quarter.
#[test]
#[ignore = "the shipped resolution, 25^3: about 1.5 min"]
fn implosion_3d_at_25_cubed() {
    let n = implosion("cases/noh_3d.toml", &[]);
    println!("3D Noh, 25^3: {n:?}");
    assert!(n.profile.ahead_l1 < 0.015, "{n:?}");
    assert!(n.energy_drift.abs() < 0.005, "{n:?}");
}
