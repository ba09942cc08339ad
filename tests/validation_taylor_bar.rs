//! The Taylor bar (cases/taylor_bar.toml): a copper bar hits a rigid frictionless wall at
//! 227 m/s; at 80 us the finite-element references give an impact-face radius of 7.12 mm (Simo
//! 1992; 7.11 Zienkiewicz 1998, 7.22 Foulk 2021) and a length of 21.42 to 21.48 mm.
//!
//! Measured (the case as committed: dx = 0.4 mm, h = 2 dx, 16,848 particles, conventional):
//! - with the kernel-gradient correction (`simulation.gradient_correction = "bonet-lok"`, the
//!   case's setting): length 21.37 mm (-0.4%), face radius 6.96 mm (-2.2%), max plastic strain
//!   4.10, energy +0.415%, mean axial speed -5e-5 cm/us at the end: within the 3% and 5%;
//! - without it: length 20.59 mm (-4.0%), face radius 6.79 mm (-4.6%), energy +3.17%. The bar's
//!   free surface is where the plain kernel sum is wrong, and the length was short by 3-4% with
//!   every resolution, kernel, smoothing length and viscosity tried; pinned here so that the
//!   difference the correction makes stays visible.
//!
//! The energy changes and the largest plastic strain are pinned to their measured values: the
//! run is deterministic, and on the coarse bar of tests/validation_moving_frame_3d.rs a change of
//! the time step by 1e-10 of itself leaves all of them the same to six digits, so the margins
//! (10% on the energy change, as in tests/conservation.rs; 5% on the plastic strain, below the 7%
//! by which the coarse bar's 3.82 differs) are for changes that reorder the arithmetic, and a
//! change of the physics that moves them by more fails.

#[path = "common/taylor_bar.rs"]
mod taylor_bar;

/// Runs the case with `overrides`, prints what it measured, and returns the run.
fn measured(overrides: &[&str]) -> taylor_bar::TaylorRun {
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let run = taylor_bar::run(&o, 10.0).expect("stable");
    println!(
        "{overrides:?}: {} particles, {} steps, {:.1} s: length {:.2} mm, face radius {:.2} mm, max plastic \
         strain {:.3}, energy {:.4e} -> {:.4e} ({:+.3}%), mean v_z {:.2e}",
        run.particles,
        run.steps,
        run.wall_seconds,
        run.length(),
        run.radius(),
        run.max_plastic_strain,
        run.energy.0,
        run.energy.1,
        100.0 * (run.energy.1 / run.energy.0 - 1.0),
        run.final_axial_velocity
    );
    for (t, l, r) in &run.history {
        println!("  t = {t:4.0} us: length {l:.2} mm, face radius {r:.2} mm");
    }
    run
}

#[test]
fn taylor_bar_conventional_against_finite_elements() {
    let run = measured(&["simulation.formulation=conventional"]);
    let (length, radius) = (run.length(), run.radius());
    assert!((length / 21.45 - 1.0).abs() < 0.03, "length {length:.2} mm is not within 3% of 21.45 mm");
    assert!((radius / 7.12 - 1.0).abs() < 0.05, "face radius {radius:.2} mm is not within 5% of 7.12 mm");
    // The bar has stopped: its mean axial speed is below 1% of the impact speed.
    assert!(
        run.final_axial_velocity.abs() < 0.01 * 0.0227,
        "still moving at {:.2e}",
        run.final_axial_velocity
    );
    // The plastic strain concentrates at the face (finite elements give about 3 there): 4.10
    // measured, within 5%.
    let eps = run.max_plastic_strain;
    assert!((eps / 4.10 - 1.0).abs() < 0.05, "max plastic strain {eps}");
    // The wall is conservative and the energy equation time-centred: +0.415% measured, within 10%.
    let drift = (run.energy.1 - run.energy.0) / run.energy.0;
    assert!((drift / 4.15e-3 - 1.0).abs() < 0.1, "energy drift {drift:+.4e}");
}

#[test]
fn taylor_bar_without_the_gradient_correction_is_short() {
    let run = measured(&["simulation.formulation=conventional", "simulation.gradient_correction=none"]);
    let (length, radius) = (run.length(), run.radius());
    assert!((radius / 7.12 - 1.0).abs() < 0.05, "face radius {radius:.2} mm is not within 5% of 7.12 mm");
    // The measured failure, pinned: 20.59 mm, 4% short.
    assert!(length > 20.3 && length < 20.9, "length {length:.2} mm: update the notes if this moved");
    assert!(
        run.final_axial_velocity.abs() < 0.05 * 0.0227,
        "still moving at {:.2e}",
        run.final_axial_velocity
    );
    // +3.17% measured (eight times the corrected run's), within 10%.
    let drift = (run.energy.1 - run.energy.0) / run.energy.0;
    assert!((drift / 3.17e-2 - 1.0).abs() < 0.1, "energy drift {drift:+.4e}");
}
