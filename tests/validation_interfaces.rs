//! Smoothed initial interfaces (`[[interfaces]]`): the tanh profile across the paper's Sod
//! diaphragm, and moving-frame form 2 running the paper's tube once its jump is smoothed (with a
//! sharp jump it stops at step 51: `validation_sod::moving_frame_form2_fails_on_the_papers_case`).

use sph_core::case::Case;
use sph_core::scene;
use sph_core::Real;

mod common;

fn smoothed_text() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/sod_smoothed.toml")).expect("case")
}

#[test]
fn the_jump_follows_a_tanh_across_the_diaphragm() {
    let case = Case::from_toml_str(&smoothed_text(), &[]).expect("valid");
    let (p, _) = scene::particles::<1>(&case).expect("particles");
    let (dx, w) = (case.simulation.spacing, case.interfaces[0].width);
    let mut order: Vec<usize> = (0..p.active).collect();
    order.sort_by(|&a, &b| p.position[a][0].total_cmp(&p.position[b][0]));
    let rho: Vec<Real> = order.iter().map(|&i| p.thermo[i].density).collect();
    // Monotone across the tube, and each particle's mass is its density on its lattice.
    assert!(rho.windows(2).all(|r| r[1] <= r[0]), "{rho:?}");
    assert!(order.iter().all(|&i| (p.mass[i] - p.thermo[i].density * dx).abs() <= 1e-15 * p.mass[i]));
    // The two layers next to the diaphragm sit at -dx/2 and +dx/2: f = (1 -+ tanh(dx / 2w)) / 2.
    let f = 0.5 * (1.0 - (0.5 * dx / w).tanh());
    let (left, right) = (rho[49], rho[50]);
    assert!((left - (1.0 + f * (0.125 - 1.0))).abs() < 1e-14, "{left}");
    assert!((right - (1.0 + (1.0 - f) * (0.125 - 1.0))).abs() < 1e-14, "{right}");
    // Equal spacings on both sides: the profile is antisymmetric about the diaphragm.
    for k in 0..50 {
        assert!(((1.0 - rho[49 - k]) - (rho[50 + k] - 0.125)).abs() < 1e-14, "layer {k}");
    }
    // Beyond 8 w the bodies keep their own state exactly.
    for (&i, &r) in order.iter().zip(&rho) {
        let x = p.position[i][0];
        if x < 0.5 - 8.0 * w - dx {
            assert_eq!(r, 1.0);
        }
        if x > 0.5 + 8.0 * w + dx {
            assert_eq!(r, 0.125);
        }
    }
}

/// L1 density of `formulation` on the smoothed tube at 100 particles, t = 0.2.
fn smoothed_l1(formulation: &str) -> Result<Real, String> {
    let case = Case::from_toml_str(&smoothed_text(), &[format!("simulation.formulation={formulation}")])
        .expect("valid");
    let mut solver = scene::build(&case).map_err(|e| e.to_string())?;
    solver.advance_to(case.simulation.end_time).map_err(|e| e.to_string())?;
    let exact = sph_core::exact::riemann::RiemannProblem::sod().solve().expect("exact");
    Ok(common::l1_errors(&solver.state(), &exact, case.simulation.end_time, 0.1, 0.9)[0])
}

/// Measured: form 2 runs to t = 0.2 with L1 density 1.92e-2, conventional on the same smoothed
/// start 1.65e-2 (and 2.07e-2 from the sharp jump): the paper's "very much like conventional
/// SPH". The bound, 1.25 times conventional, is the measured 1.16 with a margin; a width of one
/// spacing is not enough (it stops at t = 0.19, also checked).
#[test]
fn moving_frame_form2_runs_the_papers_tube_from_a_smoothed_jump() {
    let conventional = smoothed_l1("conventional").expect("conventional runs");
    let form2 = smoothed_l1("moving-frame-form2").expect("form 2 runs to t = 0.2");
    println!("smoothed Sod, L1 rho: conventional {conventional:.3e}, form 2 {form2:.3e}");
    assert!(form2 < 1.25 * conventional, "{form2:e} against {conventional:e}");
    let narrow = Case::from_toml_str(
        &smoothed_text(),
        &["simulation.formulation=moving-frame-form2".to_string(), "interfaces.0.width=0.01".to_string()],
    )
    .expect("valid");
    let mut solver = scene::build(&narrow).expect("builds");
    assert!(solver.advance_to(0.2).is_err(), "with w = dx form 2 stops before t = 0.2");
}

#[test]
fn an_interface_names_two_evolving_bodies() {
    let text =
        smoothed_text().replace("bodies = [\"left\", \"right\"]", "bodies = [\"left\", \"left-wall\"]");
    let error = Case::from_toml_str(&text, &[]).expect_err("a boundary body");
    assert!(error.to_string().contains("interfaces[0].bodies"), "{error}");
}
