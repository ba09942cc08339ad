//! The Johnson-Cook Taylor bar (cases/taylor_bar_jc.toml): 42CrMo4 steel at 287 m/s onto a rigid
//! wall, to 80 us, against DynELA's and Abaqus's 3D results (final length 26.52 / 26.55 mm,
//! impact-face diameter 11.18 / 11.22 mm, peak plastic strain 1.84) and their axisymmetric peak
//! temperature (582 / 591 C).
//!
//! Measured with `cargo run --release --example taylor_bar_jc` (docs/validation.md):
//!
//! | dx (mm) | length (mm) | face diameter (mm) | peak eps_p | peak T (C) |
//! |---|---|---|---|---|
//! | 0.8 | 27.61 (+4.1%) | 11.57 (+3.5%) | 2.27 | 705 |
//! | 0.53 | 27.22 (+2.6%) | 12.72 (+13.7%) | 2.50 | 747 |
//! | 0.4 | 27.41 (+3.4%) | 12.10 (+8.2%) | 2.25 | 688 |
//!
//! so the targets (length within 1.5%, diameter within 3%, peak strain and temperature
//! within 10%) are missed at every resolution tried: the bar ends 3-4% long and its foot too wide,
//! hot and strained (see docs/validation.md for what was ruled out). This test runs the CI-sized
//! bar (dx = 0.8 mm, 2,132 particles), pins what it measures (2% on length and diameter, 10% on
//! the peaks: reorderings of the arithmetic move them by far less, a change of the physics by
//! more), and checks what the model's physics must do whatever the resolution: plastic work heats
//! the bar and the heat softens it (with `taylor_quinney = 0` the foot is narrower and the
//! temperature stays at room temperature), and no energy appears (the temperature moves none).

use sph_core::case::Case;
use sph_studies::taylor::{self, TaylorRun};

fn run(overrides: &[&str]) -> TaylorRun {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/taylor_bar_jc.toml"))
        .expect("cases/taylor_bar_jc.toml");
    let mut o = vec!["simulation.spacing=0.08".to_string()];
    o.extend(overrides.iter().map(|s| s.to_string()));
    let case = Case::from_toml_str(&text, &o).expect("valid");
    let run = taylor::run(&case, 10.0).expect("stable");
    println!(
        "{overrides:?}: {} particles, {} steps, {:.1} s: length {:.2} mm, face diameter {:.2} mm, peak plastic \
         strain {:.3}, peak T {:.0} C, energy {:+.3}%",
        run.particles,
        run.steps,
        run.wall_seconds,
        run.length(),
        2.0 * run.radius(),
        run.max_plastic_strain,
        peak_temperature(&run) - 273.15,
        100.0 * (run.energy.1 / run.energy.0 - 1.0)
    );
    run
}

fn peak_temperature(run: &TaylorRun) -> f64 {
    run.last
        .temperature()
        .expect("a Johnson-Cook bar has a temperature")
        .iter()
        .cloned()
        .fold(f64::MIN, f64::max)
}

#[test]
fn the_johnson_cook_bar_heats_softens_and_keeps_its_energy() {
    let hot = run(&[]);
    let (length, diameter) = (hot.length(), 2.0 * hot.radius());
    assert!((length / 27.61 - 1.0).abs() < 0.02, "length {length:.2} mm (measured 27.61)");
    assert!((diameter / 11.57 - 1.0).abs() < 0.02, "face diameter {diameter:.2} mm (measured 11.57)");
    assert!(
        (hot.max_plastic_strain / 2.265 - 1.0).abs() < 0.1,
        "peak plastic strain {}",
        hot.max_plastic_strain
    );
    let peak_t = peak_temperature(&hot) - 273.15;
    assert!((peak_t / 705.0 - 1.0).abs() < 0.1, "peak temperature {peak_t:.0} C (measured 705)");
    // Within 5% of the references' length even at this resolution.
    assert!((length / 26.52 - 1.0).abs() < 0.05);
    // The energy change as measured (+0.78%), which the copper bar's +0.4% to +3% brackets:
    // 10%, as tests/validation_taylor_bar.rs.
    let drift = hot.energy.1 / hot.energy.0 - 1.0;
    assert!((drift / 7.79e-3 - 1.0).abs() < 0.1, "energy drift {drift:+.4e}");
    let temperature = hot.last.temperature().unwrap();
    assert!(temperature.iter().all(|&t| t >= 293.15), "plastic work only heats");
    // Without heating: no temperature rise, a narrower foot (measured 10.45 mm) and a longer bar.
    let cold = run(&["materials.0.strength.taylor_quinney=0"]);
    assert!(cold.last.temperature().unwrap().iter().all(|&t| t == 293.15));
    assert!(2.0 * cold.radius() < diameter - 0.5, "thermal softening widens the foot");
    assert!(cold.length() > length, "and shortens the bar");
}
