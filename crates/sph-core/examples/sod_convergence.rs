//! Sod's tube at 100 to 800 particles per formulation: L1 errors against the exact solution over
//! 0.1 < x < 0.9, steps, wall time, momentum and energy drift.
//!
//! `cargo run --release -p sph-core --example sod_convergence -- [KEY=VALUE overrides]`; the
//! environment variable `RHO_R` changes the right density (default 0.125, the paper's), `N` the
//! resolutions (comma-separated particle counts, default 100,200,400,800) and `FORMULATIONS` the
//! formulations (comma-separated, default all three).
use sph_core::case::Case;
use sph_core::exact::riemann::RiemannProblem;
use sph_core::scene;

fn main() {
    let text = std::fs::read_to_string("cases/sod.toml").unwrap();
    let overrides: Vec<String> = std::env::args().skip(1).collect();
    let rho_r: f64 = std::env::var("RHO_R").ok().and_then(|v| v.parse().ok()).unwrap_or(0.125);
    let mut problem = RiemannProblem::sod();
    problem.right.density = rho_r;
    let exact = problem.solve().unwrap();
    let s = exact.star();
    println!(
        "star p {:.5} u {:.5} rhoL {:.5} rhoR {:.5}",
        s.pressure, s.velocity, s.density_left, s.density_right
    );
    let resolutions: Vec<f64> = std::env::var("N")
        .unwrap_or_else(|_| "100,200,400,800".into())
        .split(',')
        .map(|n| n.trim().parse::<f64>().expect("N: comma-separated particle counts"))
        .collect();
    let formulations = std::env::var("FORMULATIONS")
        .unwrap_or_else(|_| "conventional,moving-frame-form1,moving-frame-form2".into());
    for f in formulations.split(',') {
        for dx in resolutions.iter().map(|n| 1.0 / n) {
            let mut o = overrides.clone();
            o.push(format!("simulation.formulation={f}"));
            o.push(format!("simulation.spacing={dx}"));
            o.push(format!("bodies.1.density={rho_r}"));
            o.push(format!("bodies.3.density={rho_r}"));
            let case = Case::from_toml_str(&text, &o).unwrap();
            let t0 = std::time::Instant::now();
            let mut s = scene::build(&case).unwrap();
            let d0 = s.diagnostics();
            let r = s.advance_to(0.2);
            let wall = t0.elapsed().as_secs_f64();
            let st = s.state();
            let d1 = s.diagnostics();
            let (mut er, mut eu, mut ep, mut n) = (0.0, 0.0, 0.0, 0);
            for i in 0..st.active {
                let x = st.position()[i];
                if x > 0.1 && x < 0.9 {
                    let e = exact.sample(x, 0.2);
                    er += (st.density()[i] - e.density).abs();
                    eu += (st.velocity()[i] - e.velocity).abs();
                    ep += (st.pressure()[i] - e.pressure).abs();
                    n += 1;
                }
            }
            let n = n as f64;
            println!(
                "{f:20} N={:5} steps={:5} L1 rho={:.5} u={:.5} p={:.5} mom={:.5} dE={:+.2e} wall={:.3}s {:?}",
                (1.0 / dx).round(),
                s.steps(),
                er / n,
                eu / n,
                ep / n,
                d1.momentum[0],
                (d1.total_energy() - d0.total_energy()) / d0.total_energy(),
                wall,
                r.err()
            );
        }
    }
}
