//! Time per step of the formulations side by side, one group per scene (the three for fluids on
//! the gas scenes, with total-Lagrangian SPH beside them on the solids):
//!
//! - `sod-1d-10k`: Sod's tube refined to 10,000 evolving particles (1,000 wall particles);
//! - `tube-2d-6k`: the weak 2D shock tube, 400 x 16 particles;
//! - `block-2d-32k`, `block-2d-128k`: the paper's block impact (strength, plasticity, viscosity,
//!   contact) at 200 x 80 x 2 and 400 x 160 x 2 particles;
//! - `taylor-bar-3d-51k`: the 3D Taylor bar (strength, plasticity, a rigid wall; h = 2 dx, about
//!   300 to 400 listed neighbours a particle) at 50,976 particles.
//!
//! Run with `cargo bench --bench formulations`; criterion's report (target/criterion) is the
//! artefact, throughput in particles per second of step time (particle-steps/s). Before each
//! group the three formulations are also stepped in turn, one step each per round, and their
//! median step times and ratios to conventional printed to stderr (`interleaved/step/...`): on
//! shared cores those ratios are the ones to compare (see `common::interleaved_steps`).

mod common;

use common::{configure, FORMULATIONS, SOLID_FORMULATIONS};
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use sph_core::case::Case;
use sph_core::scene::{self, Solver};
use std::time::{Duration, Instant};

/// One scene: its name, its case per formulation, steps taken before timing (so that the flow
/// has formed), the window of steps timed before the solver restarts, seconds of measurement,
/// and rounds of the interleaved comparison.
struct Scene {
    name: &'static str,
    make: fn(&str) -> Case,
    formulations: &'static [&'static str],
    settle: u64,
    window: u64,
    seconds: u64,
    rounds: usize,
}

const SCENES: [Scene; 5] = [
    Scene {
        name: "sod-1d-10k",
        make: |f| common::sod(f, 10_000),
        formulations: &FORMULATIONS,
        settle: 20,
        window: 200,
        seconds: 2,
        rounds: 60,
    },
    Scene {
        name: "tube-2d-6k",
        make: common::tube_2d,
        formulations: &FORMULATIONS,
        settle: 20,
        window: 200,
        seconds: 2,
        rounds: 60,
    },
    Scene {
        name: "block-2d-32k",
        make: |f| common::block(f, 0.005),
        formulations: &SOLID_FORMULATIONS,
        settle: 10,
        window: 200,
        seconds: 3,
        rounds: 30,
    },
    Scene {
        name: "block-2d-128k",
        make: |f| common::block(f, 0.0025),
        formulations: &SOLID_FORMULATIONS,
        settle: 5,
        window: 200,
        seconds: 4,
        rounds: 16,
    },
    Scene {
        name: "taylor-bar-3d-51k",
        make: common::taylor_bar,
        formulations: &SOLID_FORMULATIONS,
        settle: 2,
        window: 200,
        seconds: 5,
        rounds: 6,
    },
];

/// A solver of `case` after `settle` steps.
fn settled(case: &Case, settle: u64) -> Box<dyn Solver> {
    let mut solver = scene::build(case).expect("build");
    for _ in 0..settle {
        solver.step().expect("stable");
    }
    solver
}

/// The formulations stepped in turn (see `common::interleaved_steps`), printed to stderr as
/// medians and ratios to the conventional step.
fn compare(scene: &Scene) {
    let mut solvers: Vec<Box<dyn Solver>> =
        scene.formulations.iter().map(|f| settled(&(scene.make)(f), scene.settle)).collect();
    let n = solvers[0].active();
    let medians = common::interleaved_steps(&mut solvers, scene.rounds);
    let cells: Vec<String> = scene
        .formulations
        .iter()
        .zip(&medians)
        .map(|(f, t)| {
            format!("{f} {:.3} ms ({:.3}x, {:.3e} particle-steps/s)", 1e3 * t, t / medians[0], n as f64 / t)
        })
        .collect();
    eprintln!("interleaved/step/{} (median of {} rounds): {}", scene.name, scene.rounds, cells.join("; "));
}

fn steps(c: &mut Criterion) {
    for scene in &SCENES {
        compare(scene);
        let mut group = c.benchmark_group(format!("step/{}", scene.name));
        configure(&mut group, scene.seconds);
        for &f in scene.formulations {
            let case = (scene.make)(f);
            // Steps `settle` to `settle + window` of the run, over and over: the solver restarts
            // outside the timed region, so every sample sees the same stage of the flow.
            let mut solver = settled(&case, scene.settle);
            group.throughput(Throughput::Elements(solver.active() as u64));
            group.bench_function(BenchmarkId::from_parameter(f), |b| {
                b.iter_custom(|iters| {
                    let mut total = Duration::ZERO;
                    for _ in 0..iters {
                        if solver.steps() >= scene.settle + scene.window {
                            solver = settled(&case, scene.settle);
                        }
                        let t = Instant::now();
                        solver.step().expect("stable");
                        total += t.elapsed();
                    }
                    total
                })
            });
        }
        group.finish();
    }
}

criterion_group!(benches, steps);
criterion_main!(benches);
