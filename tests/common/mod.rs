//! Shared helpers of the validation tests: running the repository's Sod case with overrides and
//! measuring it against the exact Riemann solution.
#![allow(dead_code)]

use sph_core::case::Case;
use sph_core::exact::riemann::{RiemannProblem, Solution};
use sph_core::scene::{self, Solver, State};

/// The repository's Sod case, as text.
pub fn sod_text() -> String {
    std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/sod.toml")).expect("cases/sod.toml")
}

/// Builds the Sod case with `overrides`.
pub fn sod_case(overrides: &[String]) -> Case {
    Case::from_toml_str(&sod_text(), overrides).expect("the Sod case is valid")
}

/// What one Sod run gives.
#[derive(Debug)]
pub struct SodRun {
    pub state: State,
    pub steps: u64,
    pub l1: [f64; 3],
    pub momentum: f64,
    pub mass: (f64, f64),
    pub energy: (f64, f64),
    pub exact: Solution,
}

/// Runs Sod with `formulation`, `particles` across [0, 1], right density `rho_right` (0.125 for
/// the paper's case; the right wall follows), and extra overrides.
pub fn run_sod(
    formulation: &str,
    particles: usize,
    rho_right: f64,
    extra: &[&str],
) -> Result<SodRun, String> {
    let mut o = vec![
        format!("simulation.formulation={formulation}"),
        format!("simulation.spacing={}", 1.0 / particles as f64),
        format!("bodies.1.density={rho_right}"),
        format!("bodies.3.density={rho_right}"),
    ];
    o.extend(extra.iter().map(|s| s.to_string()));
    let case = sod_case(&o);
    let mut solver = scene::build(&case).map_err(|e| e.to_string())?;
    let d0 = solver.diagnostics();
    let t = case.simulation.end_time;
    solver.advance_to(t).map_err(|e| e.to_string())?;
    let d1 = solver.diagnostics();
    let mut problem = RiemannProblem::sod();
    problem.right.density = rho_right;
    let exact = problem.solve().expect("exact solution");
    let state = solver.state();
    let l1 = l1_errors(&state, &exact, t, 0.1, 0.9);
    Ok(SodRun {
        steps: solver.steps(),
        l1,
        momentum: d1.momentum[0],
        mass: (d0.mass, d1.mass),
        energy: (d0.total_energy(), d1.total_energy()),
        exact,
        state,
    })
}

/// Mean absolute errors of density, velocity and pressure over the active particles in (a, b).
pub fn l1_errors(s: &State, exact: &Solution, t: f64, a: f64, b: f64) -> [f64; 3] {
    let mut e = [0.0; 3];
    let mut n = 0usize;
    for i in 0..s.active {
        let x = s.position()[i];
        if x > a && x < b {
            let w = exact.sample(x, t);
            e[0] += (s.density()[i] - w.density).abs();
            e[1] += (s.velocity()[i] - w.velocity).abs();
            e[2] += (s.pressure()[i] - w.pressure).abs();
            n += 1;
        }
    }
    e.map(|v| v / n.max(1) as f64)
}

/// Runs any solver to its end time.
pub fn finish(solver: &mut dyn Solver, t: f64) {
    solver.advance_to(t).expect("the run stays stable");
}
