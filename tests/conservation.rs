//! Conservation on Sod: where the mass is (form 1's density is the summation density of the
//! masses), momentum against the exact impulse of the walls `t (p_L - p_R) = 0.18`, the
//! total-energy drift of each formulation and energy equation, and Monaghan's viscosity.
//!
//! The moving-frame forms do not conserve momentum or energy exactly, so these tests pin their
//! measured errors, signed, with a margin of 10% unless said otherwise. The runs are
//! deterministic; the margin is for changes that only reorder the arithmetic (the refactor of
//! the pair loops): perturbing every time step by 1.7e-10 of itself moves each of these values by
//! at most 1e-4 of itself, so 10% is a thousand times that, and still rejects a term that is
//! halved (-50%) or reversed.
//! The pair terms' own energy balance, before time stepping, is in tests/conservation_pair_terms.rs.

mod common;

use common::run_sod;
use sph_core::kernel::CubicSpline;
use sph_core::summation::summation_density;
use sph_core::Vector;

/// `measured (1 +- 10%)`, the band of the module documentation, holds `value` (signs included).
fn within_ten_percent(value: f64, measured: f64) -> bool {
    (value / measured - 1.0).abs() < 0.1
}

/// Mass in SPH is carried by particles of constant mass, so its total cannot change; what can go
/// wrong is where the density says it is. Form 1's continuity equation is the time derivative of
/// the summation density `sum_j m_j W_ij` (for constant h; docs/theory.md, section 2), so the density
/// it integrates must stay that sum, up to the time integration's error: measured 3.3e-3 at the
/// case's Courant number 0.6 (the same at 100, 200 and 400 particles: the error is made where
/// the shock moves particles by a fixed fraction of h per step), 1.4e-3 at 0.3 and 2.9e-4 at
/// 0.15 (second order). Conventional SPH's continuity is not that sum's derivative: its density
/// is 40% from it at the contact.
#[test]
fn form1_density_stays_the_summation_density_of_the_masses() {
    let distance = |f: &str, courant: &str| {
        let c = format!("simulation.courant={courant}");
        let run = run_sod(f, 200, 0.125, &["simulation.smoothing_length=\"constant\"", &c]).expect("run");
        let s = &run.state;
        let x: Vec<Vector<1>> = s.position().iter().map(|&x| Vector::<1>::new(x)).collect();
        let mut rho = vec![0.0; s.active];
        summation_density::<1, CubicSpline>(&x, s.mass(), s.smoothing_length(), &mut rho);
        let worst = (0..s.active).map(|i| (s.density()[i] / rho[i] - 1.0).abs()).fold(0.0, f64::max);
        println!("{f}, Courant {courant}: density / summation density - 1 up to {worst:.3e}");
        worst
    };
    let (at_06, at_03) = (distance("moving-frame-form1", "0.6"), distance("moving-frame-form1", "0.3"));
    assert!(within_ten_percent(at_06, 3.289e-3), "form 1, Courant 0.6: {at_06:e}");
    assert!(at_03 < 0.5 * at_06, "halving the step does not shrink the difference: {at_03:e} vs {at_06:e}");
    let conventional = distance("conventional", "0.6");
    assert!(conventional > 0.3, "conventional's density is now the summation density ({conventional:e})");
}

/// The fluid's momentum is the walls' impulse; conventional SPH gets it to round-off (its pair
/// forces are antisymmetric and the walls are held; measured 3e-15), the moving-frame term
/// leaks some: measured -1.487% (form 1) and -1.619% (form 2, right density 0.6) at 400
/// particles. (At 200 particles: -2.14% and -1.54%.)
#[test]
fn momentum_matches_the_wall_impulse() {
    let exact = 0.2 * (1.0 - 0.1);
    let conventional = run_sod("conventional", 400, 0.125, &[]).expect("run");
    println!("conventional momentum {:.6}", conventional.momentum);
    assert!((conventional.momentum / exact - 1.0).abs() < 1e-12, "{}", conventional.momentum);
    for (f, rho_right, measured) in
        [("moving-frame-form1", 0.125, -1.4867e-2), ("moving-frame-form2", 0.6, -1.6186e-2)]
    {
        let run = run_sod(f, 400, rho_right, &[]).expect("run");
        let error = run.momentum / exact - 1.0;
        println!("{f} (rho_R {rho_right}): momentum {:.6}, relative error {error:+.5}", run.momentum);
        assert!(
            within_ten_percent(error, measured),
            "{f}: the momentum error {error:+.5} is not the measured {measured:+.5} (+-10%)"
        );
    }
}

/// Total energy drift per formulation, with both energy equations (400 particles; the walls do
/// no work before t = 0.2, so every change is the scheme's), and which equation conserves
/// better: the symmetric form with conventional and form 1 momentum (6 and 4 times smaller
/// drifts), the formulation's own with form 2 (1.4 times smaller). The same order holds at
/// 200 particles.
#[test]
fn total_energy_drift_per_formulation_and_energy_equation() {
    #[rustfmt::skip]
    const MEASURED: [(&str, f64, &str, f64); 6] = [
        ("conventional", 0.125, "formulation", 8.086e-4),
        ("conventional", 0.125, "symmetric", -1.319e-4),
        ("moving-frame-form1", 0.125, "formulation", 7.025e-4),
        ("moving-frame-form1", 0.125, "symmetric", 1.809e-4),
        ("moving-frame-form2", 0.6, "formulation", -1.3038e-3),
        ("moving-frame-form2", 0.6, "symmetric", -1.8474e-3),
    ];
    let mut drifts = Vec::new();
    for (f, rho_right, energy, measured) in MEASURED {
        let set = format!("simulation.energy={energy}");
        let run = run_sod(f, 400, rho_right, &[&set]).expect("run");
        let drift = (run.energy.1 - run.energy.0) / run.energy.0;
        println!(
            "{f:20} energy={energy:11} drift {drift:+.4e} (measured {measured:+.4e})  L1 rho {:.5}",
            run.l1[0]
        );
        assert!(
            within_ten_percent(drift, measured),
            "{f} with the {energy} energy equation drifts by {drift:e}"
        );
        drifts.push(drift.abs());
    }
    for (k, better) in [(0, "symmetric"), (2, "symmetric"), (4, "formulation")] {
        let (formulation, symmetric) = (drifts[k], drifts[k + 1]);
        let f = MEASURED[k].0;
        println!("{f}: |drift| formulation {formulation:.2e} vs symmetric {symmetric:.2e}");
        let symmetric_is_better = symmetric < formulation;
        assert_eq!(
            symmetric_is_better,
            better == "symmetric",
            "{f}: the {better} energy equation no longer conserves better"
        );
    }
}

/// Monaghan's pairwise viscosity (alpha 1, beta 2) on Sod: its heating `1/2 sum_j m_j Pi_ij
/// v_ij . gW` is the work of its force, so the total energy drifts no more than with the von
/// Neumann-Richtmyer viscosity (measured at 400 particles: conventional +5.85e-4 with the
/// formulation's energy equation and +2.39e-4 with the symmetric one, form 1 +1.080e-3, form 2
/// (right density 0.6) -1.127e-3), and it captures the shock as well: the L1 density error
/// stays below the bound tests/validation_sod.rs puts on the vNR runs (measured 0.0075, 0.0057,
/// 0.0177 against 0.0097, 0.0113, 0.0245).
#[test]
fn monaghans_viscosity_conserves_energy_on_sod() {
    #[rustfmt::skip]
    const MEASURED: [(&str, f64, &str, f64, f64); 4] = [
        ("conventional", 0.125, "formulation", 5.845e-4, 0.0097),
        ("conventional", 0.125, "symmetric", 2.391e-4, 0.0097),
        ("moving-frame-form1", 0.125, "formulation", 1.0799e-3, 0.0113),
        ("moving-frame-form2", 0.6, "formulation", -1.1270e-3, 0.0245),
    ];
    for (f, rho_right, energy, measured, l1_bound) in MEASURED {
        let set = format!("simulation.energy={energy}");
        let run = run_sod(f, 400, rho_right, &["viscosity.model=monaghan", &set]).expect("run");
        let drift = (run.energy.1 - run.energy.0) / run.energy.0;
        println!(
            "{f}, Monaghan, energy={energy}: drift {drift:+.4e} (measured {measured:+.4e}), L1 rho {:.5}",
            run.l1[0]
        );
        assert!(
            within_ten_percent(drift, measured),
            "{f}, Monaghan, {energy}: the energy drifts by {drift:e}"
        );
        assert!(run.l1[0] < l1_bound, "{f}, Monaghan: L1 density error {}", run.l1[0]);
    }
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
