//! What the benches share: the cases they refine and criterion settings small enough that the
//! whole `cargo bench` finishes in a few minutes on two cores.

#![allow(dead_code)] // Each bench uses a different part of this module.

use criterion::{BenchmarkGroup, SamplingMode};
use sph_core::case::Case;
use std::time::Duration;

/// The three formulations, in the order the benches show them.
pub const FORMULATIONS: [&str; 3] = ["conventional", "moving-frame-form1", "moving-frame-form2"];

/// The formulations of the solid scenes: the three, and total-Lagrangian SPH.
pub const SOLID_FORMULATIONS: [&str; 4] =
    ["conventional", "moving-frame-form1", "moving-frame-form2", "total-lagrangian"];

/// A case file of the repository with `--set`-style overrides.
pub fn case(file: &str, sets: &[String]) -> Case {
    let path = format!("{}/cases/{file}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
    Case::from_toml_str(&text, sets).unwrap_or_else(|e| panic!("{path}: {e}"))
}

/// Sod's tube with `particles` evolving particles (plus 10% wall particles). The right density
/// is 0.6 instead of 0.125: form 2 cannot run the 8:1 contact (tests/validation_sod.rs), and a
/// benchmark measures cost, not physics.
pub fn sod(formulation: &str, particles: usize) -> Case {
    case(
        "sod.toml",
        &[
            format!("simulation.formulation={formulation}"),
            format!("simulation.spacing={}", 1.0 / particles as f64),
            "bodies.1.density=0.6".to_string(),
            "bodies.3.density=0.6".to_string(),
        ],
    )
}

/// The repository's weak 2D tube refined to 400 x 16 particles (free surfaces).
pub fn tube_2d(formulation: &str) -> Case {
    case(
        "shock_tube_2d.toml",
        &[format!("simulation.formulation={formulation}"), "simulation.spacing=0.0025".into()],
    )
}

/// The paper's 2D block impact (cases/block.toml: strength, plasticity, viscosity, contact) at
/// spacing `dx`: `0.8 / dx^2` particles, so 0.005 gives 32,000 and 0.0025 gives 128,000.
pub fn block(formulation: &str, dx: f64) -> Case {
    case("block.toml", &[format!("simulation.formulation={formulation}"), format!("simulation.spacing={dx}")])
}

/// The 3D Taylor bar (cases/taylor_bar.toml: strength, plasticity, a rigid wall; h = 2 dx) at
/// dx = 0.275 mm: 50,976 particles.
pub fn taylor_bar(formulation: &str) -> Case {
    case(
        "taylor_bar.toml",
        &[
            format!("simulation.formulation={formulation}"),
            "simulation.spacing=0.0275".into(),
            // The plain kernel gradient, as in docs/performance.md (the case corrects it).
            "simulation.gradient_correction=none".into(),
        ],
    )
}

/// Small samples: ten of them, one second of warm-up, `seconds` of measurement; flat sampling
/// (every sample the same number of iterations), so that a slow benchmark takes about
/// `seconds` instead of criterion's linear ramp of 55 iterations.
pub fn configure<M: criterion::measurement::Measurement>(group: &mut BenchmarkGroup<'_, M>, seconds: u64) {
    group.sample_size(10);
    group.warm_up_time(Duration::from_secs(1));
    group.measurement_time(Duration::from_secs(seconds));
    group.sampling_mode(SamplingMode::Flat);
}

/// The median of some durations, in seconds.
pub fn median(times: &mut [f64]) -> f64 {
    times.sort_by(f64::total_cmp);
    let n = times.len();
    if n == 0 {
        return f64::NAN;
    }
    if n % 2 == 1 {
        times[n / 2]
    } else {
        0.5 * (times[n / 2 - 1] + times[n / 2])
    }
}

/// Steps each solver in turn, one step each per round for `rounds` rounds, so that the machine's
/// changing load (two cores shared with other work) falls on all of them alike; returns each one's
/// median step time in seconds. Criterion times one benchmark after another, so its figures for
/// different formulations can differ by more than the formulations do; these are the ones to
/// compare.
pub fn interleaved_steps(solvers: &mut [Box<dyn sph_core::scene::Solver>], rounds: usize) -> Vec<f64> {
    let mut times = vec![Vec::with_capacity(rounds); solvers.len()];
    for _ in 0..rounds {
        for (solver, t) in solvers.iter_mut().zip(&mut times) {
            let start = std::time::Instant::now();
            solver.step().expect("stable");
            t.push(start.elapsed().as_secs_f64());
        }
    }
    times.iter_mut().map(|t| median(t)).collect()
}
