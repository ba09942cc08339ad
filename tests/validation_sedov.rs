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

/// What one blast measured at its end time.
#[derive(Debug)]
struct Blast {
    /// The measured shock radius over the similarity solution's, less 1.
    radius_error: f64,
    /// The peak of the binned density.
    peak: f64,
    /// The similarity solution's peak, `rho0 (gamma + 1) / (gamma - 1)`.
    exact_peak: f64,
    /// The total energy's relative change over the run.
    energy_drift: f64,
    /// The closest pair over the local spacing.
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
    let exact = Sedov::new(Geometry::of_dimension(dimension).expect("1 to 3"), gamma, 1.0, 1.0).expect("exact");
    let width = 0.5 * dx;
    let bins = (0.5 / width).ceil() as usize;
    let (mut sum, mut count) = (vec![0.0; bins], vec![0usize; bins]);
    let (x, rho) = (state.position(), state.density());
    for i in 0..state.active {
        let r = (0..dimension).map(|k| x[dimension * i + k].powi(2)).sum::<f64>().sqrt();
        let k = (r / width) as usize;
        if k < bins {
            sum[k] += rho[i];
            count[k] += 1;
        }
    }
    let binned: Vec<f64> = sum.iter().zip(&count).map(|(s, &n)| if n > 0 { s / n as f64 } else { 0.0 }).collect();
    let (k, peak) = binned.iter().enumerate().fold((0, 0.0), |best, (k, &b)| if b > best.1 { (k, b) } else { best });
    let radius = (k as f64 + 0.5) * width;
    Blast {
        radius_error: radius / exact.shock_radius(t) - 1.0,
        peak,
        exact_peak: exact.peak_density(),
        energy_drift: (e1 - e0) / e0,
        closest_pair,
    }
}
