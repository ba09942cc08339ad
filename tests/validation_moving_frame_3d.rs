//! A moving-frame formulation in 3D: the Taylor bar (cases/taylor_bar.toml, copper at 227 m/s
//! onto a rigid wall, 80 us) with `moving-frame-form2`, the form of the paper's numerical
//! examples, beside conventional SPH at the same coarse resolution, dx = 0.8 mm (4 particles per
//! radius, 2,132 particles, about 700 steps each; tests/validation_taylor_bar.rs runs the case's
//! 0.4 mm).
//!
//! Measured: the bar's length every 10 us follows conventional's within 0.29% (the moving-frame
//! term is small at an impact speed of 5% of the wave speed, and its effect grows with the
//! plastic flow), and the final length is 21.74 mm (conventional 21.68 mm, finite elements
//! 21.42 to 21.48 mm). The energy is where they differ: conventional gains 0.89% (0.4% at
//! 0.4 mm), form 2 loses 1.22%, as the moving-frame forms do wherever particles collide
//! (tests/stability_shocks.rs). The lattice is mirror-symmetric in x and in y, so the transverse
//! momentum stays zero to round-off in every formulation, the moving-frame term included.
//! The total-Lagrangian form runs the same bar too (the last test).

#[path = "common/taylor_bar.rs"]
mod taylor_bar;

use taylor_bar::{face_reach, length_mm, RADIUS0_MM};

/// What a run of the coarse bar gives.
struct Bar {
    /// The length [mm] every 10 us, from t = 0.
    lengths: Vec<f64>,
    /// The face radius at the end [mm].
    radius: f64,
    /// Relative change of the total energy.
    drift: f64,
    /// The largest transverse momentum over the run, relative to the initial axial momentum.
    transverse: f64,
}

fn run(formulation: &str) -> Bar {
    let o = [format!("simulation.formulation={formulation}"), "simulation.spacing=0.08".to_string()];
    let case = taylor_bar::case(&o);
    let dx = case.simulation.spacing;
    let mut s = sph_core::scene::build(&case).expect("build");
    let d0 = s.diagnostics();
    let reach0 = face_reach(&s.state(), dx);
    let mut lengths = vec![length_mm(&s.state(), dx)];
    let mut transverse: f64 = 0.0;
    for k in 1..=8 {
        s.advance_to(10.0 * k as f64).expect("stable");
        lengths.push(length_mm(&s.state(), dx));
        let p = s.diagnostics().momentum;
        transverse = transverse.max(p[0].abs().max(p[1].abs()) / d0.momentum[2].abs());
    }
    let st = s.state();
    let radius = RADIUS0_MM + 10.0 * (face_reach(&st, dx) - reach0);
    let drift = (s.diagnostics().total_energy() - d0.total_energy()) / d0.total_energy();
    println!(
        "{formulation}: {} particles, {} steps: length {:.3} mm, face radius {radius:.3} mm, energy {drift:+.4e}, \
         transverse momentum {transverse:.1e}",
        st.active,
        s.steps(),
        lengths[8]
    );
    Bar { lengths, radius, drift, transverse }
}

#[test]
fn moving_frame_form2_follows_conventional_sph_in_the_3d_taylor_bar() {
    let conventional = run("conventional");
    let form2 = run("moving-frame-form2");
    let worst =
        conventional.lengths.iter().zip(&form2.lengths).map(|(a, b)| (b / a - 1.0).abs()).fold(0.0, f64::max);
    println!("length histories differ by at most {:.3}%", 100.0 * worst);
    // Measured 0.29%, at the end: the moving-frame formulation's effect on the flow. Held to
    // 0.5%, so that a change of that effect by more than 70% fails.
    assert!(worst < 0.005, "form 2's length history is {worst} from conventional's");
    // Against the finite elements' 21.45 mm: within 3%, the bound of the fine run
    // (tests/validation_taylor_bar.rs); measured +1.35%.
    let length = form2.lengths[8];
    assert!((length / 21.45 - 1.0).abs() < 0.03, "form 2's final length {length:.2} mm");
    // The face radius at this resolution is 6.6% (conventional) and 5.2% (form 2) above the
    // finite elements' 7.12 mm; form 2's is held to conventional's at the same dx within 3%.
    assert!(
        (form2.radius / conventional.radius - 1.0).abs() < 0.03,
        "face radius {} vs {}",
        form2.radius,
        conventional.radius
    );
    // The energy: conventional gains, form 2 loses, each within 10% of the measured change
    // (tests/conservation.rs explains the 10%).
    for (name, bar, measured) in
        [("conventional", &conventional, 8.892e-3), ("moving-frame-form2", &form2, -1.223e-2)]
    {
        assert!(
            (bar.drift / measured - 1.0).abs() < 0.1,
            "{name}: energy {:+.4e} (measured {measured:+.4e})",
            bar.drift
        );
        assert!(bar.transverse < 1e-12, "{name}: transverse momentum {:e}", bar.transverse);
    }
}

/// The total-Lagrangian form on the same coarse bar: the reference pairs, renewed as the foot
/// spreads, carry it to 80 us. Measured (1,263 steps): length 21.97 mm (+2.4% of the finite
/// elements' 21.45; conventional +1.1% here), face radius 7.03 mm (-1.3% of 7.12), energy
/// +0.158% (conventional +0.89%), transverse momentum 5e-18. Bounds: the fine run's 3% and 5%
/// (tests/validation_taylor_bar.rs), the energy within 10% of its measured change.
#[test]
fn total_lagrangian_runs_the_3d_taylor_bar() {
    let tl = run("total-lagrangian");
    let length = tl.lengths[8];
    assert!((length / 21.45 - 1.0).abs() < 0.03, "final length {length:.2} mm");
    assert!((tl.radius / 7.12 - 1.0).abs() < 0.05, "face radius {:.2} mm", tl.radius);
    assert!((tl.drift / 1.579e-3 - 1.0).abs() < 0.1, "energy {:+.4e}", tl.drift);
    assert!(tl.transverse < 1e-12, "transverse momentum {:e}", tl.transverse);
}
