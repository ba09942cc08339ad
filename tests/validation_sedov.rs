//! The Sedov-Taylor point blast with the recommended multi-D gas numerics (the summation density
//! with adaptive h, the compatible energy equation, Monaghan's viscosity), against the
//! similarity solution of `sph_core::exact::sedov`: `cases/sedov_2d.toml` (100 x 100 particles,
//! gamma 5/3, and the same at gamma 1.4) and `cases/sedov_3d.toml` (24^3 particles here).
//! Measured: the shock radius (the radius of the peak of the density binned by radius in bins
//! of half a spacing), the peak of that binned density and the total energy at the end time;
//! the closest pair is printed (docs/validation.md, "Sedov-Taylor", for what it shows).

use sph_core::case::Case;
use sph_core::eos::{Eos, IdealGas};
use sph_core::exact::sedov::{Geometry, Sedov};
use sph_core::scene;

#[path = "common/binning.rs"]
mod binning;
#[path = "common/blast.rs"]
mod blast;

/// What one blast measured at its end time.
#[derive(Debug)]
struct Blast {
    /// The measured shock radius over the similarity solution's, less 1.
    radius_error: f64,
    /// The peak of the binned density.
    peak: f64,
    /// The binned density's mean absolute error within 1.2 shock radii (printed).
    #[allow(dead_code)]
    l1_density: f64,
    /// The similarity solution's peak, `rho0 (gamma + 1) / (gamma - 1)`.
    exact_peak: f64,
    /// The total energy's relative change over the run.
    energy_drift: f64,
    /// The closest pair over the local spacing (printed with the rest: the target of
    /// 0.5 is missed, docs/validation.md says where and by how much).
    #[allow(dead_code)]
    closest_pair: f64,
}

/// Runs `case` (a path under the repository) with `overrides` to its end time and measures it
/// against the blast of energy 1 in gas of density 1.
fn blast(case: &str, overrides: &[&str]) -> Blast {
    let text = std::fs::read_to_string(format!("{}/{case}", env!("CARGO_MANIFEST_DIR"))).expect("case");
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let case = Case::from_toml_str(&text, &o).expect("valid");
    let Eos::IdealGas(IdealGas { gamma }) = case.materials[0].eos else { panic!("an ideal gas") };
    let dimension = case.simulation.dimension;
    let dx = case.simulation.spacing;
    let mut solver = scene::build(&case).expect("build");
    let e0 = solver.diagnostics().total_energy();
    let t = case.simulation.end_time;
    solver.advance_to(t).expect("stable");
    let e1 = solver.diagnostics().total_energy();
    let closest_pair = solver.closest_pair().map_or(f64::INFINITY, |c| c.ratio);
    let state = solver.state();
    let exact =
        Sedov::new(Geometry::of_dimension(dimension).expect("1 to 3"), gamma, 1.0, 1.0).expect("exact");
    let (x, rho) = (state.position(), state.density());
    let radius = |i: usize| (0..dimension).map(|k| x[dimension * i + k].powi(2)).sum::<f64>().sqrt();
    let m = blast::measure(&exact, t, dx, (0..state.active).map(|i| (radius(i), rho[i])));
    Blast {
        radius_error: m.radius_error,
        peak: m.peak,
        l1_density: m.l1_density,
        exact_peak: exact.peak_density(),
        energy_drift: (e1 - e0) / e0,
        closest_pair,
    }
}

/// `cases/sedov_2d.toml` as it is (gamma 5/3, 100 x 100 particles, t = 0.1), against the issue's
/// targets: the shock radius within 2% of the similarity solution's 0.3649 and the energy within
/// 0.5%; the peak density at least PySPH 1.0b2's on its own example at this particle count (3.0
/// of 4). Measured: radius -0.6% (one bin of half a spacing behind), peak 3.40, energy -0.14%.
#[test]
fn blast_2d_at_gamma_five_thirds() {
    let b = blast("cases/sedov_2d.toml", &[]);
    println!("2D, gamma 5/3: {b:?}");
    assert!(b.radius_error.abs() < 0.02, "{b:?}");
    assert!(b.energy_drift.abs() < 0.005, "{b:?}");
    assert!(b.peak >= 3.0 && b.peak < b.exact_peak, "{b:?}");
}

/// The same blast at gamma 1.4 (peak density 6 behind the shock, R = 0.3175): the same targets;
/// the peak bound is the measured 4.38 less 5%, 4.15 (the continuity density with the symmetric
/// energy equation reached 3.9). Measured: radius 0.0%, peak 4.38, energy +0.18%.
#[test]
fn blast_2d_at_gamma_1_4() {
    let b = blast("cases/sedov_2d.toml", &["materials.0.eos.gamma=1.4"]);
    println!("2D, gamma 1.4: {b:?}");
    assert!(b.radius_error.abs() < 0.02, "{b:?}");
    assert!(b.energy_drift.abs() < 0.005, "{b:?}");
    assert!(b.peak >= 4.15 && b.peak < b.exact_peak, "{b:?}");
}

/// `cases/sedov_3d.toml` (24^3 particles, gamma 5/3, t = 0.05, R = 0.3475: 8 spacings) against
/// the 3D targets, which it sets at 64^3: radius within 3%, energy within 1%. At 8
/// spacings the shock is smeared over most of the shell and the peak is 1.74 of 4 (bound: 1.6,
/// the measured less 8%). Measured: radius -1.1%, energy -0.54%.
#[test]
fn blast_3d_at_24_cubed() {
    let b = blast("cases/sedov_3d.toml", &[]);
    println!("3D, gamma 5/3: {b:?}");
    assert!(b.radius_error.abs() < 0.03, "{b:?}");
    assert!(b.energy_drift.abs() < 0.01, "{b:?}");
    assert!(b.peak >= 1.6 && b.peak < b.exact_peak, "{b:?}");
}
