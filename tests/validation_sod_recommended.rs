//! The recommended shock-tube numerics (Monaghan's viscosity with alpha 1, beta 2, and the XSPH
//! drift correction with eps 0.5): `cases/sod_equal_mass.toml`, PySPH's own Sod set-up, against
//! PySPH 1.0b2's error on it at equal particle count, and `cases/sod_recommended.toml`, the
//! paper's tube, against the paper's numerics (`cases/sod.toml`).

use sph_core::case::Case;
use sph_core::scene;
use sph_studies::convergence::riemann_setup;

mod common;

/// The L1 density error of `case` (a path under the repository) at `scale` times its spacings,
/// over the sweep's window, with `overrides`.
fn l1_density(case: &str, scale: f64, overrides: &[&str]) -> f64 {
    let text = std::fs::read_to_string(format!("{}/{case}", env!("CARGO_MANIFEST_DIR"))).expect("case");
    let base = Case::from_toml_str(&text, &[]).expect("valid");
    let mut o: Vec<String> = vec![format!("simulation.spacing={:e}", base.simulation.spacing * scale)];
    for (k, body) in base.bodies.iter().enumerate() {
        if let Some(dx) = body.spacing {
            o.push(format!("bodies.{k}.spacing={:e}", dx * scale));
        }
    }
    o.extend(overrides.iter().map(|s| s.to_string()));
    let case = Case::from_toml_str(&text, &o).expect("valid");
    let setup = riemann_setup(&case).expect("a Riemann problem");
    let mut solver = scene::build(&case).expect("build");
    solver.advance_to(setup.end_time).expect("stable");
    let exact = setup.problem.solve().expect("exact");
    let (a, b) = setup.window();
    common::l1_errors(&solver.state(), &exact, setup.end_time, a, b)[0]
}

/// PySPH 1.0b2's own example (`sod_shocktube.py`, its default ADKE scheme) on the same set-up
/// gives L1 density 3.5e-3 at 720 particles and 1.5e-3 at 2,880 (measured on this project's
/// machine, issue "Shock tubes: beat PySPH's error ..."). Measured here: 3.20e-3 and 1.00e-3;
/// without XSPH 4.37e-3 and 1.40e-3. The bounds are PySPH's errors: the recommended numerics
/// are at least as accurate as the peer's at equal particle count.
#[test]
fn equal_mass_tube_beats_pysph_at_720_and_2880_particles() {
    let coarse = l1_density("cases/sod_equal_mass.toml", 1.0, &[]);
    let fine = l1_density("cases/sod_equal_mass.toml", 0.25, &[]);
    println!("equal-mass Sod, L1 rho: 720 {coarse:.3e}, 2880 {fine:.3e} (PySPH ADKE 3.5e-3, 1.5e-3)");
    assert!(coarse < 3.5e-3, "720 particles: {coarse:e}");
    assert!(fine < 1.5e-3, "2880 particles: {fine:e}");
}

/// The same tube with the summation density (`simulation.density = "summation"`, as PySPH's
/// ADKE scheme has it) in place of the continuity equation. Measured: L1 density 1.98e-3 at 720
/// particles and 5.40e-4 at 2,880 (3.19e-3 and 1.00e-3 with the continuity equation). The
/// bounds are the targets of the shock-tube issue, 1.5 times better than PySPH at 2,880: 2.3e-3
/// and 1.0e-3; the continuity equation misses the first.
#[test]
fn equal_mass_tube_with_the_summation_density_meets_the_targets() {
    let summation = ["simulation.density=summation"];
    let coarse = l1_density("cases/sod_equal_mass.toml", 1.0, &summation);
    let fine = l1_density("cases/sod_equal_mass.toml", 0.25, &summation);
    println!("equal-mass Sod with the summation density, L1 rho: 720 {coarse:.3e}, 2880 {fine:.3e}");
    assert!(coarse < 2.3e-3, "720 particles: {coarse:e}");
    assert!(fine < 1.0e-3, "2880 particles: {fine:e}");
}

/// The paper's tube at 100 and 400 particles: the recommended numerics against the paper's
/// (von Neumann-Richtmyer, C_L = 0.06). Measured: L1 density 1.54e-2 against 2.07e-2 at 100
/// particles, 5.74e-3 against 7.56e-3 at 400; the bound is the paper's numerics' own error at
/// each resolution.
#[test]
fn recommended_numerics_beat_the_papers_on_its_tube() {
    for scale in [1.0, 0.25] {
        let recommended = l1_density("cases/sod_recommended.toml", scale, &[]);
        let paper = l1_density("cases/sod.toml", scale, &[]);
        println!(
            "unit tube at {} particles: L1 rho {recommended:.3e} against the paper's numerics {paper:.3e}",
            (100.0 / scale) as usize
        );
        assert!(recommended < paper, "{recommended:e} against {paper:e}");
    }
}
