//! Conservation on Sod: mass exactly, momentum against the exact impulse of the walls
//! `t (p_L - p_R) = 0.18`, and the total-energy drift of each formulation and energy equation.

mod common;

use common::run_sod;

#[test]
fn mass_is_conserved_exactly() {
    for f in ["conventional", "moving-frame-form1", "moving-frame-form2"] {
        let rho_right = if f == "moving-frame-form2" { 0.6 } else { 0.125 };
        let run = run_sod(f, 200, rho_right, &[]).expect("run");
        assert_eq!(run.mass.0, run.mass.1, "{f}");
        assert!((run.mass.0 - (0.5 + 0.5 * rho_right)).abs() < 1e-12, "{f}: mass {}", run.mass.0);
    }
}

/// The fluid's momentum is the walls' impulse; conventional SPH gets it to round-off (its
/// pair forces are antisymmetric and the walls are held), the moving-frame term leaks some.
#[test]
fn momentum_matches_the_wall_impulse() {
    let exact = 0.2 * (1.0 - 0.1);
    let conventional = run_sod("conventional", 400, 0.125, &[]).expect("run");
    println!("conventional momentum {:.6}", conventional.momentum);
    assert!((conventional.momentum / exact - 1.0).abs() < 1e-6, "{}", conventional.momentum);
    for (f, rho_right) in [("moving-frame-form1", 0.125), ("moving-frame-form2", 0.6)] {
        let run = run_sod(f, 400, rho_right, &[]).expect("run");
        let error = run.momentum / exact - 1.0;
        println!("{f} (rho_R {rho_right}): momentum {:.6}, relative error {error:+.4}", run.momentum);
        assert!(error.abs() < 0.02, "{f}: momentum {} is more than 2% from {exact}", run.momentum);
        // The drift is real (the moving-frame term is not pairwise antisymmetric where densities
        // differ): if it vanished, the extra term would have been lost.
        assert!(error.abs() > 1e-4, "{f}: momentum {} suspiciously exact", run.momentum);
    }
}

/// Total energy drift per formulation, with both energy equations. The walls do no work before
/// t = 0.2, so every change is the scheme's. Bounds are the measured drifts with headroom.
#[test]
fn total_energy_drift_per_formulation_and_energy_equation() {
    let mut rows = Vec::new();
    for (f, rho_right) in
        [("conventional", 0.125), ("moving-frame-form1", 0.125), ("moving-frame-form2", 0.6)]
    {
        for energy in ["formulation", "symmetric"] {
            let set = format!("simulation.energy={energy}");
            let run = run_sod(f, 400, rho_right, &[&set]).expect("run");
            let drift = (run.energy.1 - run.energy.0) / run.energy.0;
            println!("{f:20} energy={energy:11} drift {drift:+.3e}  L1 rho {:.5}", run.l1[0]);
            rows.push((f, energy, drift));
            assert!(drift.abs() < 5e-3, "{f} with the {energy} energy equation drifts by {drift:e}");
        }
    }
    // The symmetric form pairs exactly with the conventional momentum equation.
    let drift =
        |f: &str, e: &str| rows.iter().find(|r| r.0 == f && r.1 == e).map(|r| r.2.abs()).unwrap_or(f64::NAN);
    println!(
        "conventional: |drift| formulation {:.2e} vs symmetric {:.2e}",
        drift("conventional", "formulation"),
        drift("conventional", "symmetric")
    );
}

/// A moving wall does work, which the energy guard must not take for an instability: Sod with
/// its left wall driven in as a piston at speed 2 gains more than the guard's 25% of the initial
/// energy, and runs to the end, because the guard is off where boundary particles move.
#[test]
fn a_pistons_work_is_not_an_instability() {
    use sph_core::case::Case;
    use sph_core::scene;
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/sod.toml")).expect("case");
    let o = ["bodies.2.velocity=[2.0]".to_string(), "simulation.end_time=0.1".to_string()];
    let case = Case::from_toml_str(&text, &o).expect("valid");
    assert_eq!(case.bodies[2].name, "left-wall");
    let mut s = scene::build(&case).expect("build");
    let e0 = s.diagnostics().total_energy();
    s.advance_to(0.1).expect("the piston's work stops the run");
    let gain = s.diagnostics().total_energy() / e0 - 1.0;
    println!("energy gained from the piston: {:+.1}%", 100.0 * gain);
    assert!(gain > 0.25, "the piston did too little work ({gain}) to test the guard");
}
