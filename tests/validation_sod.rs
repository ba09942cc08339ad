//! Sod's shock tube against the exact Riemann solution (Toro 2009, ch. 4), per formulation.
//!
//! The bounds are the errors this code measured (the L1 error: mean absolute error over
//! 0.1 < x < 0.9 at t = 0.2) with about 25% headroom, so a change that makes a formulation
//! measurably worse fails here. The measured values are in the comments and the issue notes.
//!
//! The paper's case (8:1 density jump on an even lattice) runs with `conventional` and
//! `moving-frame-form1`. `moving-frame-form2` cannot run it: its continuity weight
//! `(2 rho_j - rho_i) / rho_j` is negative wherever a particle is more than twice as dense as a
//! neighbour, so at the contact the dense side's density rises as the gas separates, and the
//! run goes unstable (pinned below as a clean, reported stop). Form 2 is validated on the same
//! tube with the right density 0.6 instead of 0.125, where it converges.

mod common;

use common::run_sod;

struct Bound {
    formulation: &'static str,
    rho_right: f64,
    particles: usize,
    /// Upper bounds of the L1 errors of density, velocity, pressure.
    l1: [f64; 3],
}

const PAPER: f64 = 0.125;
const MILD: f64 = 0.6;

#[rustfmt::skip]
const BOUNDS: [Bound; 10] = [
    // measured: 0.0207 0.0609 0.0336 | 0.00776 0.0254 0.0112
    Bound { formulation: "conventional", rho_right: PAPER, particles: 100, l1: [0.026, 0.076, 0.042] },
    Bound { formulation: "conventional", rho_right: PAPER, particles: 400, l1: [0.0097, 0.032, 0.014] },
    // measured: 0.0171 0.0723 0.0298 | 0.00904 0.0309 0.0134
    Bound { formulation: "moving-frame-form1", rho_right: PAPER, particles: 100, l1: [0.022, 0.090, 0.037] },
    Bound { formulation: "moving-frame-form1", rho_right: PAPER, particles: 400, l1: [0.0113, 0.039, 0.017] },
    // measured: 0.0545 0.0375 0.0344 | 0.0331 0.0158 0.0162
    Bound { formulation: "conventional", rho_right: MILD, particles: 100, l1: [0.068, 0.047, 0.043] },
    Bound { formulation: "conventional", rho_right: MILD, particles: 400, l1: [0.041, 0.020, 0.020] },
    // measured: 0.0548 0.0235 0.0303 | 0.0290 0.0108 0.0117
    Bound { formulation: "moving-frame-form1", rho_right: MILD, particles: 100, l1: [0.069, 0.029, 0.038] },
    Bound { formulation: "moving-frame-form1", rho_right: MILD, particles: 400, l1: [0.036, 0.0135, 0.0146] },
    // measured: 0.0512 0.0273 0.0284 | 0.0196 0.0106 0.0109
    Bound { formulation: "moving-frame-form2", rho_right: MILD, particles: 100, l1: [0.064, 0.034, 0.036] },
    Bound { formulation: "moving-frame-form2", rho_right: MILD, particles: 400, l1: [0.0245, 0.0133, 0.0136] },
];

fn bound(formulation: &str, rho_right: f64, particles: usize) -> &'static Bound {
    BOUNDS
        .iter()
        .find(|b| b.formulation == formulation && b.rho_right == rho_right && b.particles == particles)
        .expect("a bound for this run")
}

fn check(formulation: &str, rho_right: f64) {
    let coarse = run_sod(formulation, 100, rho_right, &[]).expect("100 particles run");
    let fine = run_sod(formulation, 400, rho_right, &[]).expect("400 particles run");
    for (run, n) in [(&coarse, 100), (&fine, 400)] {
        let b = bound(formulation, rho_right, n);
        println!(
            "{formulation} rho_R={rho_right} N={n}: L1 rho {:.5} u {:.5} p {:.5}, {} steps, momentum {:.5}, energy drift {:+.2e}",
            run.l1[0], run.l1[1], run.l1[2], run.steps, run.momentum, (run.energy.1 - run.energy.0) / run.energy.0
        );
        for (k, name) in ["density", "velocity", "pressure"].iter().enumerate() {
            assert!(
                run.l1[k] < b.l1[k],
                "{formulation} N={n}: L1 {name} error {} exceeds {}",
                run.l1[k],
                b.l1[k]
            );
        }
    }
    for (k, name) in ["density", "velocity", "pressure"].iter().enumerate() {
        assert!(
            fine.l1[k] < 0.7 * coarse.l1[k],
            "{formulation}: the {name} error at 400 particles ({}) is not clearly below that at 100 ({})",
            fine.l1[k],
            coarse.l1[k]
        );
    }
}

#[test]
fn conventional_converges_to_the_exact_solution() {
    check("conventional", PAPER);
    check("conventional", MILD);
}

#[test]
fn moving_frame_form1_converges_to_the_exact_solution() {
    check("moving-frame-form1", PAPER);
    check("moving-frame-form1", MILD);
}

#[test]
fn moving_frame_form2_converges_where_neighbour_densities_differ_less() {
    check("moving-frame-form2", MILD);
}

#[test]
fn moving_frame_form2_fails_on_the_papers_case() {
    // At 100 and 400 particles it either stops with a clean instability report naming the
    // particle, or ends far from the solution: refining does not help, the defect is in the
    // equations. (Measured: it stops at step 51 at every resolution, at the contact.)
    let form1 = bound("moving-frame-form1", PAPER, 100);
    for n in [100, 400] {
        match run_sod("moving-frame-form2", n, PAPER, &[]) {
            Err(e) => {
                println!("form 2, paper's case, {n} particles: {e}");
                assert!(e.contains("went unstable at step") && e.contains("particle"), "{e}");
            }
            Ok(run) => {
                assert!(run.l1[1] > 2.0 * form1.l1[1], "form 2 now runs the paper's case: {:?}", run.l1)
            }
        }
    }
}

/// Between the contact and the shock the exact solution is the plateau (p*, u*).
#[test]
fn plateau_between_contact_and_shock_within_3_percent() {
    for (formulation, rho_right) in
        [("conventional", PAPER), ("moving-frame-form1", PAPER), ("moving-frame-form2", MILD)]
    {
        let run = run_sod(formulation, 400, rho_right, &[]).expect("run");
        let star = run.exact.star();
        let t = 0.2;
        let contact = 0.5 + run.exact.contact_speed() * t;
        let shock = match run.exact.right_wave() {
            sph_core::exact::riemann::Wave::Shock { speed } => 0.5 + speed * t,
            other => panic!("Sod has a right shock, not {other:?}"),
        };
        // Stay a few smoothing lengths clear of both discontinuities.
        let (a, b) = (contact + 0.03, shock - 0.03);
        let s = &run.state;
        let inside: Vec<usize> =
            (0..s.active).filter(|&i| s.position()[i] > a && s.position()[i] < b).collect();
        assert!(inside.len() > 10, "{formulation}: only {} particles on the plateau", inside.len());
        let mean = |v: &[f64]| inside.iter().map(|&i| v[i]).sum::<f64>() / inside.len() as f64;
        let (p, u) = (mean(s.pressure()), mean(s.velocity()));
        println!(
            "{formulation}: plateau p {p:.5} (p* {:.5}), u {u:.5} (u* {:.5})",
            star.pressure, star.velocity
        );
        assert!(
            (p / star.pressure - 1.0).abs() < 0.03,
            "{formulation}: plateau pressure {p} vs p* {}",
            star.pressure
        );
        assert!(
            (u / star.velocity - 1.0).abs() < 0.03,
            "{formulation}: plateau velocity {u} vs u* {}",
            star.velocity
        );
    }
}
