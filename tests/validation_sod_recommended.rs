//! The recommended shock-tube numerics (Monaghan's viscosity with alpha 1, beta 2, the XSPH
//! drift correction with eps 0.5 and the summation density): `cases/sod_equal_mass.toml`,
//! PySPH's own Sod set-up, against PySPH 1.0b2's error on it at equal particle count, and
//! `cases/sod_recommended.toml`, the paper's tube, against the paper's numerics
//! (`cases/sod.toml`) and for its order of convergence.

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
/// machine, issue "Shock tubes: beat PySPH's error ..."). The bounds are that targets,
/// 2.3e-3 and 1.0e-3 (1.5 times better than PySPH at 2,880). Measured: 1.68e-3 and 4.25e-4;
/// with the continuity equation in place of the summation density 3.19e-3 and 1.00e-3, which
/// miss both.
#[test]
fn equal_mass_tube_beats_pysph_at_720_and_2880_particles() {
    let coarse = l1_density("cases/sod_equal_mass.toml", 1.0, &[]);
    let fine = l1_density("cases/sod_equal_mass.toml", 0.25, &[]);
    println!("equal-mass Sod, L1 rho: 720 {coarse:.3e}, 2880 {fine:.3e} (PySPH ADKE 3.5e-3, 1.5e-3)");
    assert!(coarse < 2.3e-3, "720 particles: {coarse:e}");
    assert!(fine < 1.0e-3, "2880 particles: {fine:e}");
}

/// The paper's tube keeps converging: the shock-tube issue asks for an observed order of at
/// least 0.5 in the L1 density from 1,600 particles on (the sweep to 12,800 is `sph convergence
/// cases/sod_recommended.toml`, docs/performance.md). Measured: 1.14e-3 at 1,600 and 6.14e-4 at
/// 3,200, order 0.90 (0.90 again up to 12,800); with the continuity equation 2.15e-3 and 1.55e-3,
/// order 0.47. At 1,600 particles it is also below the continuity equation's error at 3,200:
/// the summation density buys more than a doubling of the particles (with the continuity rate
/// as the energy equation's `div v`, in place of the density change, it gives 1.97e-3).
#[test]
fn the_papers_tube_converges_from_1600_to_3200_particles() {
    let coarse = l1_density("cases/sod_recommended.toml", 1.0 / 16.0, &[]);
    let fine = l1_density("cases/sod_recommended.toml", 1.0 / 32.0, &[]);
    let order = (coarse / fine).log2();
    println!("unit tube, L1 rho: 1600 {coarse:.3e}, 3200 {fine:.3e}, order {order:.2}");
    assert!(order >= 0.5, "order {order:.3} ({coarse:e} to {fine:e})");
    assert!(coarse < 1.55e-3, "1600 particles: {coarse:e}");
}

/// The paper's tube at 100 and 400 particles: the recommended numerics against the paper's
/// (von Neumann-Richtmyer, C_L = 0.06). Measured: L1 density 1.74e-2 against 2.07e-2 at 100
/// particles, 4.69e-3 against 7.56e-3 at 400; the bound is the paper's numerics' own error at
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
