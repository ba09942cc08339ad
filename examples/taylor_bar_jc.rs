//! The Johnson-Cook Taylor bar (cases/taylor_bar_jc.toml) at several resolutions, against the
//! references of DynELA and Abaqus: final length, impact-face diameter, peak plastic strain and
//! peak temperature at 80 us, with the energy change and the run time. The study behind the
//! table in docs/validation.md:
//!
//! `cargo run --release --example taylor_bar_jc -- 0.08 0.053333 0.04`
//!
//! (the arguments are particle spacings in cm; the default is the three above). Each line is
//! printed as its run ends.

use std::time::Instant;

use sph_core::case::Case;
use sph_studies::taylor;

/// DynELA's and Abaqus's final length (mm), face diameter (mm), peak plastic strain, and the
/// axisymmetric runs' peak temperature (C).
const REFERENCES: [(&str, f64, f64, f64, f64); 2] =
    [("DynELA", 26.52, 11.18, 1.84, 582.0), ("Abaqus", 26.55, 11.22, 1.84, 591.0)];

fn main() {
    let spacings: Vec<f64> = std::env::args().skip(1).map(|a| a.parse().expect("a spacing in cm")).collect();
    let spacings = if spacings.is_empty() { vec![0.08, 0.053333, 0.04] } else { spacings };
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/taylor_bar_jc.toml"))
        .expect("cases/taylor_bar_jc.toml");
    for (name, l, d, e, t) in REFERENCES {
        println!("{name:>8}: length {l:.2} mm, face diameter {d:.2} mm, peak plastic strain {e:.2}, peak T {t:.0} C");
    }
    println!("| dx (mm) | particles | steps | run (s) | length (mm) | face diameter (mm) | peak eps_p | peak T (C) | energy change |");
    println!("|---|---|---|---|---|---|---|---|---|");
    for dx in spacings {
        let case = Case::from_toml_str(&text, &[format!("simulation.spacing={dx}")]).expect("a valid case");
        let clock = Instant::now();
        let run = taylor::run(&case, 10.0).expect("a stable run");
        let peak_t = run.last.temperature().map_or(f64::NAN, |t| t.iter().cloned().fold(f64::MIN, f64::max));
        println!(
            "| {:.3} | {} | {} | {:.0} | {:.2} | {:.2} | {:.2} | {:.0} | {:+.2}% |",
            10.0 * dx,
            run.particles,
            run.steps,
            clock.elapsed().as_secs_f64(),
            run.length(),
            2.0 * run.radius(),
            run.max_plastic_strain,
            peak_t - 273.15,
            100.0 * (run.energy.1 / run.energy.0 - 1.0),
        );
    }
}
