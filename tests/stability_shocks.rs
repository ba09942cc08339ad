//! Stability at high relative velocity (issue #7): strong-shock Riemann problems against the
//! exact solution, the block impact at up to 20 times the paper's speed, colliding streams up to
//! Mach 12, and the Courant number at which each formulation stops being stable.
//!
//! Each test asserts what each formulation should do where it holds, and pins the measured
//! failure where it does not (so that a fix shows up as a failing test that asks for
//! docs/stability.md to be updated). The numbers quoted are at the sizes run here; the report
//! (`make stability`) runs larger ones.

use sph_studies::stability::*;

/// The moving-frame forms' momentum error is the momentum their extra term creates (the
/// stress part is antisymmetric): measured through the term itself, within 5%.
fn assert_term_accounts_for_the_momentum(r: &RiemannRow, what: &str) {
    assert!(
        (r.momentum_error - r.term_momentum).abs() <= 0.05 * r.momentum_error.abs(),
        "{what}, {}: momentum error {:e}, made by the term {:e}",
        r.formulation,
        r.momentum_error,
        r.term_momentum
    );
}

#[test]
fn typed_runs_equal_the_scene_builder_bit_for_bit() {
    for f in FORMULATIONS {
        let case = case("sod", &[format!("simulation.formulation={f}")]);
        let plan = Plan::every(0.1, 2);
        let a = run(&case, plain(&case).expect("builds"), &plan);
        let b = run(&case, typed(&case, &Typed::default()).expect("builds"), &plan);
        assert_eq!(a.steps, b.steps, "{f}");
        assert_eq!(a.last, b.last, "{f}: a typed run differs from scene::build");
    }
}

#[test]
fn sod_form2_stops_at_step_51_where_a_light_particle_is_drained_twice_as_fast() {
    // The known fact, confirmed with the CLI's output times (the step sequence depends on them):
    // form 2 stops at step 51. The particle that goes negative is on the light side of the
    // contact, where its weights (2 rho_j - rho_i) / rho_j are positive (about 1.8) and its
    // continuity rate is twice the form 1 rate, the time derivative of its summation density:
    // it rarefies at twice the rate its neighbours allow. The negative weights are on the
    // dense side's pairs (-3.3 at the start, -135 one step before).
    let f = form2_on_sod();
    println!("{f:#?}");
    assert_eq!(f.failure.step, 51);
    assert!(!f.dense_side && (f.position - 0.64).abs() < 0.02, "{f:?}");
    assert!(f.densities.windows(2).all(|w| w[1] < w[0]) && f.densities[4] < 0.0, "{f:?}");
    assert!(f.weight_before > 1.5 && (f.rate_ratio - 2.0).abs() < 0.05, "{f:?}");
    assert!(f.weight_start < -3.0 && f.weight_before_all < -100.0, "{f:?}");
}

#[test]
fn sod_momentum_leak_of_the_moving_frame_forms() {
    // The known fact: form 1 leaks 1.5% of the momentum t (p_L - p_R) at 400 particles (form 2
    // stops before the end, at step 51 of this resolution too). Conventional: round-off.
    let conventional = riemann(&SOD, "conventional", 400, &[], false, false);
    let form1 = riemann(&SOD, "moving-frame-form1", 400, &[], true, false);
    let form2 = riemann(&SOD, "moving-frame-form2", 400, &[], true, false);
    println!(
        "momentum error: conventional {:e}, form 1 {:.4} (term {:.4}), form 2 {} (at its stop: {:.4})",
        conventional.momentum_error,
        form1.momentum_error,
        form1.term_momentum,
        form2.outcome.status(),
        form2.momentum_error
    );
    assert!(conventional.outcome.ok() && conventional.momentum_error.abs() < 1e-12);
    assert!(form1.outcome.ok() && (form1.momentum_error + 0.0148).abs() < 0.001, "{}", form1.momentum_error);
    assert_term_accounts_for_the_momentum(&form1, "Sod");
    assert_eq!(form2.outcome.failure.as_ref().map(|e| e.step), Some(51));
}

#[test]
fn strong_shock_riemann_problems_against_the_exact_solution() {
    // Toro 3 (pressure ratio 1e5), Toro 5 (colliding strong shocks), Noh (cold streams at
    // u = +-1) at half the report's resolution. Form 2 fails wherever the shock makes a
    // neighbour more than twice as dense (Toro 3 and 5); on Noh it is the most accurate.
    //
    // The energy error against the exact energy (the walls' work included), measured, each held
    // within a margin of its value: 10% where a change of the time step by 1e-10 of itself moves
    // it by less than 1% (all the moving-frame runs move by 1e-6 or less, conventional's Toro 3
    // by 0.1% and Noh by 2.3%), 50% for conventional's Toro 5, which that perturbation moves by
    // 10%. The moving-frame forms lose energy (up to 5.2%, form 1 on Noh) where conventional
    // gains it.
    type Row = (Option<f64>, f64, f64);
    let cases: [(Riemann, [Row; 3]); 3] = [
        // Per formulation: the relative L1 density error it stays below (None: it goes
        // unstable), the measured energy error, and the margin.
        (TORO_3, [(Some(0.33), 1.63e-5, 0.1), (Some(0.45), -7.773e-3, 0.1), (None, 0.0, 0.0)]),
        (TORO_5, [(Some(0.16), 1.006e-3, 0.5), (Some(0.22), -2.350e-2, 0.1), (None, 0.0, 0.0)]),
        (NOH_1D, [(Some(0.20), 2.479e-2, 0.1), (Some(0.24), -5.246e-2, 0.1), (Some(0.075), -4.394e-2, 0.1)]),
    ];
    for (problem, rows) in cases {
        for (f, (bound, energy, margin)) in FORMULATIONS.iter().zip(rows) {
            let r = riemann(&problem, f, problem.density / 2, &[], *f != "conventional", false);
            println!(
                "{}, {f}: {}, L1 density {:.4} ({:.3} relative), momentum {:+.2e} (term {:+.2e}), energy {:+.2e}",
                problem.title,
                r.outcome.status(),
                r.l1[0],
                r.l1_relative,
                r.momentum_error,
                r.term_momentum,
                r.energy_error
            );
            match bound {
                Some(b) => {
                    assert!(r.outcome.ok(), "{}, {f}: {}", problem.title, r.outcome.status());
                    assert!(r.l1_relative < b, "{}, {f}: L1 {} above {b}", problem.title, r.l1_relative);
                    assert!(
                        (r.energy_error / energy - 1.0).abs() < margin,
                        "{}, {f}: energy {:+.4e}, measured {energy:+.4e} (+-{margin})",
                        problem.title,
                        r.energy_error
                    );
                    if *f == "conventional" {
                        // Conservative to round-off, but for Toro 3, whose rarefaction head
                        // touches the left wall's support at the end time.
                        let tolerance = if problem.case == "toro_3" { 1e-4 } else { 1e-12 };
                        assert!(
                            r.momentum_error.abs() < tolerance,
                            "{}: momentum {}",
                            problem.title,
                            r.momentum_error
                        );
                    } else if problem.case != "noh_1d" {
                        // (Noh is symmetric: zero momentum whatever the formulation.)
                        assert!(
                            r.momentum_error.abs() > 0.01,
                            "{}, {f}: momentum {}",
                            problem.title,
                            r.momentum_error
                        );
                        assert_term_accounts_for_the_momentum(&r, problem.title);
                    }
                }
                None => {
                    let e = r.outcome.failure.as_ref().unwrap_or_else(|| {
                        panic!("{}, {f} now runs: update docs/stability.md", problem.title)
                    });
                    assert!(e.reason.contains("density -"), "{}, {f}: {}", problem.title, e.reason);
                    assert!(all_finite(&r.outcome.last), "{}, {f}: a NaN got into the state", problem.title);
                }
            }
        }
    }
}

#[test]
fn error_grows_with_the_relative_velocity_of_colliding_streams() {
    // Streams at +-V (p = rho = 1, c = 1.29) until the shocks are 0.2 from the middle. The L1
    // error grows with V up to the strong-shock limit (Mach 3 and beyond); the moving-frame
    // term takes a growing share of the acceleration (to 60%), and the forms lose energy where
    // conventional gains it.
    for f in FORMULATIONS {
        let rows: Vec<RiemannRow> =
            [0.25, 1.0, 4.0].iter().map(|&v| collision(f, v, 100, f != "conventional")).collect();
        let l1: Vec<f64> = rows.iter().map(|r| r.l1_relative).collect();
        let energy: Vec<f64> = rows.iter().map(|r| r.energy_error).collect();
        let share: Vec<f64> = rows.iter().map(|r| r.outcome.term_share).collect();
        println!("{f}: V = 0.25, 1, 4: L1 {l1:.4?}, energy / KE0 [{}], term share {share:.2?}", sci(&energy));
        assert!(rows.iter().all(|r| r.outcome.ok()), "{f}");
        assert!(l1[0] < 0.02 && l1[1] > 1.5 * l1[0] && l1[2] > 1.5 * l1[1], "{f}: {l1:?}");
        if f == "conventional" {
            assert!(energy.iter().all(|&e| e > 0.0 && e < 0.03), "{f}: {energy:?}");
        } else {
            assert!(energy.iter().all(|&e| e < 0.0 && e > -0.06), "{f}: {energy:?}");
            assert!(share[0] > 0.2 && share[2] > share[0] && share[2] < 0.7, "{f}: {share:?}");
        }
    }
}

#[test]
fn block_impact_from_the_papers_speed_to_twenty_times_it() {
    // Every formulation runs every speed to the end but form 2 at 0.2 cm/us, which the energy
    // guard stops (its energy error would reach 60% of KE0 by 2.5 us). Above 0.05 cm/us per
    // block the run is no longer sound: particles of one block pass through each other (closest
    // pair below 0.05 dx) and, at 0.2 cm/us, the mirror symmetry about y = 0 is lost to round-off
    // growth and the energy error is 10% (conventional) to 20% (form 1).
    for f in FORMULATIONS {
        let mut shares = vec![];
        for speed in [0.01, 0.05, 0.1, 0.2] {
            let r = impact(f, speed, 0.02, 2.5, f != "conventional");
            let min_pair = r.outcome.samples.iter().map(|s| s.min_pair).fold(f64::INFINITY, f64::min);
            println!(
                "{f}, {speed} cm/us: {}, energy {:+.2e} of KE0, |P_y| {:.1e}, rebound {:.3}, \
                 asymmetry {:.1e}, closest pair {:.3} dx, term share {:.2}, term momentum in the \
                 upper block {:+.2e}",
                r.outcome.status(),
                r.energy_change,
                r.momentum_y,
                r.rebound,
                r.asymmetry,
                min_pair,
                r.outcome.term_share,
                r.term_upper
            );
            if f == "moving-frame-form2" && speed == 0.2 {
                let e = r.outcome.failure.as_ref().expect("the energy guard stops form 2 at 0.2 cm/us");
                assert!(e.reason.contains("total energy grew"), "{}", e.reason);
            } else {
                assert!(r.outcome.ok(), "{f}, {speed}: {}", r.outcome.status());
            }
            shares.push(r.outcome.term_share);
            if speed <= 0.05 {
                assert!(r.asymmetry < 1e-8, "{f}, {speed}: asymmetry {}", r.asymmetry);
                assert!(r.momentum_y < 1e-12, "{f}, {speed}: P_y {}", r.momentum_y);
                assert!(min_pair > 0.3, "{f}, {speed}: closest pair {min_pair}");
                assert!(r.energy_change.abs() < 0.05, "{f}, {speed}: energy {}", r.energy_change);
            } else {
                assert!(min_pair < 0.05, "{f}, {speed}: particles no longer interpenetrate ({min_pair})");
            }
            if speed == 0.2 && r.outcome.ok() {
                assert!(
                    r.asymmetry > 1e-3,
                    "{f}: the impact stays symmetric at 0.2 cm/us: update docs/stability.md"
                );
                assert!(r.energy_change > 0.05, "{f}: energy {}", r.energy_change);
            }
        }
        if f != "conventional" {
            // The term's share of the acceleration grows with the speed: 4% to 50%.
            assert!(
                shares.windows(2).all(|w| w[1] > w[0]) && shares[0] < 0.1 && shares[3] > 0.4,
                "{f}: {shares:?}"
            );
        }
    }
}

#[test]
fn courant_limits_and_a_clean_stop() {
    // Sod (100 particles; form 2 with the right density 0.6, where it runs): conventional and
    // form 2 run at every Courant number up to 2 (h = 2 dx there, so C = 2 is a step of 4 dx / c)
    // with an accuracy that degrades above 1.2; form 1 stops at C = 1.2 with a negative density,
    // a clean stop: the error names the step and particle and the state holds no NaN.
    for (f, rho_right) in
        [("conventional", 0.125), ("moving-frame-form1", 0.125), ("moving-frame-form2", 0.6)]
    {
        let base = courant_sod(f, 0.6, 100, rho_right).l1;
        for c in [0.3, 0.9, 1.1, 1.2, 1.6, 2.0] {
            let r = courant_sod(f, c, 100, rho_right);
            println!(
                "Sod, {f}, C = {c}: {}, L1 {:.4} (C = 0.6: {base:.4}), energy {:+.1e}",
                r.outcome.status(),
                r.l1,
                r.energy_error
            );
            assert!(r.finite, "{f}, C = {c}: a NaN got into the state");
            if f == "moving-frame-form1" && c >= 1.2 {
                // A negative density, or (at C = 2) the energy guard a few steps before it.
                let e = r.outcome.failure.as_ref().expect("form 1 stops above C = 1.1");
                assert!(
                    (e.reason.contains("density -") || e.reason.contains("total energy grew")) && e.step > 0,
                    "{}",
                    e.reason
                );
            } else {
                assert!(r.outcome.ok(), "{f}, C = {c}: {}", r.outcome.status());
                if c <= 1.1 {
                    assert!(r.l1 < 1.15 * base, "{f}, C = {c}: L1 {} against {base}", r.l1);
                }
            }
        }
    }
    // The block: energy conserved within 5% of KE0 up to C = 1.1 (2%; at 1.2 it is 4% or 15%
    // depending on where the output times clip the steps); above, the contact blows the blocks
    // apart in the first microsecond (without the energy guard: C = 1.4 +40% to +75%, C = 2
    // +3000% to +6500%, every particle still physical). The energy guard stops those runs
    // cleanly, at 25% growth, before anything turns NaN.
    for f in FORMULATIONS {
        for c in [0.6, 1.1, 1.4, 2.0] {
            let r = courant_block(f, c, 2.5);
            println!("block, {f}, C = {c}: {}, energy {:+.2e} of KE0", r.outcome.status(), r.energy_error);
            assert!(r.finite, "{f}, C = {c}: a NaN got into the state");
            if c <= 1.1 {
                assert!(r.outcome.ok(), "{f}, C = {c}: {}", r.outcome.status());
                assert!(r.energy_error.abs() < 0.05, "{f}, C = {c}: energy {}", r.energy_error);
            } else {
                let e = r.outcome.failure.as_ref().expect("the energy guard stops the blow-up");
                assert!(
                    e.reason.contains("total energy grew") && e.reason.contains("simulation.courant"),
                    "{f}, C = {c}: {}",
                    e.reason
                );
                // Within the first few steps: growth 36% at step 6 (C = 1.4), 270% at step 2 (C = 2).
                assert!(r.energy_error > 0.25 && e.step <= 10, "{f}, C = {c}: step {}", e.step);
            }
        }
    }
}
