//! Time per step of the three formulations side by side, on the Sod tube refined to 10,000
//! particles (1D) and a 2D shock tube of 6,400 particles. Run with `cargo bench`;
//! criterion's report is the artefact. Also the neighbour-list build.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use sph_core::case::Case;
use sph_core::neighbours::NeighbourSearch;
use sph_core::scene;
use sph_core::Vector;
use std::time::{Duration, Instant};

const FORMULATIONS: [&str; 3] = ["conventional", "moving-frame-form1", "moving-frame-form2"];

fn sod(formulation: &str, particles: usize) -> Case {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/sod.toml")).expect("case");
    let sets = [
        format!("simulation.formulation={formulation}"),
        format!("simulation.spacing={}", 1.0 / particles as f64),
        // Form 2 cannot run the 8:1 contact (see tests/validation_sod.rs): bench all three on 0.6.
        "bodies.1.density=0.6".to_string(),
        "bodies.3.density=0.6".to_string(),
    ];
    Case::from_toml_str(&text, &sets).expect("valid")
}

/// The repository's weak 2D tube refined to 400 x 16 particles (free surfaces; stronger 2D
/// tubes make form 2 go unstable, and a benchmark measures cost, not physics).
fn tube_2d(formulation: &str) -> Case {
    let text = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/cases/shock_tube_2d.toml"))
        .expect("case");
    let sets = [format!("simulation.formulation={formulation}"), "simulation.spacing=0.0025".to_string()];
    Case::from_toml_str(&text, &sets).expect("valid")
}

fn steps(c: &mut Criterion) {
    for (label, make) in [
        ("sod-1d-10k", (|f: &str| sod(f, 10_000)) as fn(&str) -> Case),
        ("tube-2d-6k", tube_2d as fn(&str) -> Case),
    ] {
        let mut group = c.benchmark_group(format!("step/{label}"));
        group.sample_size(20);
        for f in FORMULATIONS {
            let case = make(f);
            // Steps 20 to 220 of the run, over and over: the solver restarts outside the timed
            // region, so every sample sees the same flow (shock, contact, rarefaction formed).
            let start = || {
                let mut solver = scene::build(&case).expect("build");
                for _ in 0..20 {
                    solver.step().expect("stable");
                }
                solver
            };
            let mut solver = start();
            group.throughput(Throughput::Elements(solver.len() as u64));
            group.bench_function(BenchmarkId::from_parameter(f), |b| {
                b.iter_custom(|iters| {
                    let mut total = Duration::ZERO;
                    for _ in 0..iters {
                        if solver.steps() >= 220 {
                            solver = start();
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

fn neighbours(c: &mut Criterion) {
    let n = 180usize;
    let x: Vec<Vector<2>> =
        (0..n * n).map(|k| Vector::<2>::new((k % n) as f64 * 0.01, (k / n) as f64 * 0.01)).collect();
    let mut group = c.benchmark_group("neighbours");
    group.throughput(Throughput::Elements(x.len() as u64));
    group.bench_function("build-2d-32k", |b| {
        let mut search = NeighbourSearch::<2>::new(0.026, 0.0026);
        b.iter(|| search.build(&x, x.len()))
    });
    group.finish();
}

criterion_group!(benches, steps, neighbours);
criterion_main!(benches);
