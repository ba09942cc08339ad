//! What each material model costs per particle-step (docs/performance.md, "What a material
//! model costs"): the block impact of `cases/block.toml` (2D, contact, 2,000 particles; `--
//! SPACING` for another size) with each strength, damage and failure model in turn, on one
//! thread, stepped in interleaved rounds.
//!
//! `cargo run --release --example model_cost -- [SPACING] [ROUNDS]` prints, for each model, the
//! median time per particle-step over the rounds (10 steps a round, after 10 steps of warm-up)
//! and its ratio to the shipped bilinear model. With `MODEL_COST_ONLY=K` it steps model `K` (0
//! to 6) only, `MODEL_COST_STEPS` steps (default 20) after the warm-up, for an instruction
//! count: `MODEL_COST_ONLY=2 valgrind --tool=callgrind target/release/examples/model_cost`; the
//! difference of two counts over the difference of their steps is a step's.

use std::time::Instant;

use sph_core::case::Case;
use sph_core::scene::{self, Solver};

/// Each model as the `--set` overrides of the block's material.
const MODELS: [(&str, &[&str]); 7] = [
    ("bilinear (as shipped)", &[]),
    (
        "elastic-plastic (J2, no hardening)",
        &["materials.0.strength={type=\"elastic-plastic\", shear_modulus=0.8077, yield_stress=0.01, hardening_modulus=0.0}"],
    ),
    ("bilinear + pressure cutoff", &["materials.0.pressure_cutoff=-0.02"]),
    (
        "Johnson-Cook strength (rate, temperature)",
        &[JOHNSON_COOK],
    ),
    (
        "Johnson-Cook strength + Johnson-Cook damage",
        &[JOHNSON_COOK, "materials.0.damage={type=\"johnson-cook\", d1=0.05, d2=3.44, d3=-2.12, d5=0.61}"],
    ),
    (
        "bilinear + Grady-Kipp fracture",
        &["materials.0.damage={type=\"grady-kipp\", weibull_k=1e10, weibull_m=9.0, flaws_per_particle=10}"],
    ),
    (
        "bilinear + Grady-Kipp, 100 flaws a particle",
        &["materials.0.damage={type=\"grady-kipp\", weibull_k=1e10, weibull_m=9.0, flaws_per_particle=100}"],
    ),
];

/// Johnson-Cook for the block's steel (Mbar, cm, us): its elastic constants and yield of 0.01
/// Mbar, the hardening and rate constants of 4340 steel.
const JOHNSON_COOK: &str =
    "materials.0.strength={type=\"johnson-cook\", youngs_modulus=2.1, poisson_ratio=0.3, \
     a=0.01, b=0.0051, n=0.26, c=0.014, m=1.03, reference_strain_rate=1e-6, room_temperature=293.15, \
     melt_temperature=1793.0, specific_heat=4.77e-6, taylor_quinney=0.9}";

fn build(spacing: f64, set: &[&str]) -> Box<dyn Solver> {
    let text =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/block.toml")).expect("block");
    let mut overrides: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    overrides.push(format!("simulation.spacing={spacing}"));
    let case = Case::from_toml_str(&text, &overrides).expect("a valid case");
    scene::build(&case).expect("build")
}

/// Seconds per particle-step of `steps` steps.
fn time(s: &mut dyn Solver, steps: usize) -> f64 {
    let start = Instant::now();
    for _ in 0..steps {
        s.step().expect("stable");
    }
    start.elapsed().as_secs_f64() / (steps * s.len()) as f64
}

fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v[v.len() / 2]
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    let spacing: f64 = args.get(1).map_or(0.02, |a| a.parse().expect("a spacing"));
    let rounds: usize = args.get(2).map_or(9, |a| a.parse().expect("a number of rounds"));
    let pool = rayon::ThreadPoolBuilder::new().num_threads(1).build().expect("a pool");
    pool.install(|| {
        if let Some(k) = std::env::var("MODEL_COST_ONLY").ok().and_then(|k| k.parse::<usize>().ok()) {
            let steps =
                std::env::var("MODEL_COST_STEPS").map_or(20, |s| s.parse().expect("a number of steps"));
            let mut s = build(spacing, MODELS[k].1);
            time(s.as_mut(), 10);
            let t = time(s.as_mut(), steps.max(1));
            println!("{}: {:.0} ns a particle-step over {steps} steps", MODELS[k].0, 1e9 * t);
            return;
        }
        let mut solvers: Vec<Box<dyn Solver>> = MODELS.iter().map(|(_, set)| build(spacing, set)).collect();
        for s in &mut solvers {
            time(s.as_mut(), 10);
        }
        let mut samples = vec![Vec::new(); MODELS.len()];
        for _ in 0..rounds {
            for (s, out) in solvers.iter_mut().zip(&mut samples) {
                out.push(time(s.as_mut(), 10));
            }
        }
        let medians: Vec<f64> = samples.into_iter().map(median).collect();
        println!("block impact, {} particles, one thread, {rounds} rounds of 10 steps:", solvers[0].len());
        println!("| model | ns a particle-step | against bilinear |\n|---|---:|---:|");
        for ((name, _), m) in MODELS.iter().zip(&medians) {
            println!("| {name} | {:.0} | {:.2} |", 1e9 * m, m / medians[0]);
        }
    });
}
