//! The pieces of a step, each timed on its own, so that a step's time can be read against them:
//!
//! - `kernel/<name>`: value and gradient of each of the four kernels (2D, 4,096 separations
//!   spread over the support);
//! - `neighbours/<scene>`: building the neighbour list from scratch;
//! - `breakdown/<scene>`: one whole step beside its two pair loops (kinematics, forces) called
//!   alone on the same state, the list build, and the *pair-loop floor*: one pass over the
//!   neighbour list that does only the loads of a neighbour's position, smoothing length, mass
//!   and density and one kernel gradient. `step / floor` says how far a step is from the least
//!   that any pair loop over this list must do (a step makes two passes);
//! - `gas-vs-solid/block-2d-32k`: the same 32,000 particles stepped as a solid (strength,
//!   plasticity, contact) and as a gas (the material's strength removed): a gas scene runs none
//!   of the solid code, so it must be the cheaper of the two.
//!
//! Run with `cargo bench --bench components`. Scene statistics (pairs, list builds per step) are
//! printed to stderr when each group is set up, and so are the `interleaved/...` lines: the
//! breakdown's pieces, and gas against solid, timed in turn round by round on the same evolving
//! state (medians, shares of the step, `step / floor`), which on shared cores are the figures to
//! read (criterion times one benchmark after another while the load changes).

mod common;

use common::configure;
use criterion::{black_box, criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use sph_core::case::Case;
use sph_core::formulation::{Conventional, Discretisation};
use sph_core::kernel::{CubicSpline, Kernel, QuinticSpline, WendlandC2, WendlandC4};
use sph_core::neighbours::{NeighbourList, NeighbourSearch};
use sph_core::{parallel, scene, Particles, Real, Simulation, Vector};
use std::time::{Duration, Instant};

/// The simulation a case describes, as a concrete type (as `scene::build` makes it, minus the
/// summation start, which no scene here uses).
fn simulation<const D: usize, K: Kernel, F: Discretisation>(case: &Case) -> Simulation<D, K, F> {
    assert_eq!(case.simulation.dimension, D);
    let (particles, materials) = scene::particles::<D>(case).expect("particles");
    scene::simulation_of::<D, K, F>(case, particles, materials).expect("a physical initial state")
}

/// `settle` steps, so that the flow has formed.
fn settled<const D: usize, K: Kernel, F: Discretisation>(case: &Case, settle: u64) -> Simulation<D, K, F> {
    let mut sim = simulation(case);
    for _ in 0..settle {
        sim.step().expect("stable");
    }
    sim
}

/// The pair-loop floor: per particle, the loads of each neighbour's position, smoothing length,
/// mass and density, the support test and one kernel gradient, summed (so nothing is optimised
/// away) as `sum_j m_j / rho_j gW`; the same `parallel::for_each_mut` as the solver's loops.
fn floor<const D: usize, K: Kernel>(p: &Particles<D>, list: &NeighbourList, out: &mut [Vector<D>]) {
    let (x, h, m, th) = (&p.position, &p.smoothing_length, &p.mass, &p.thermo);
    parallel::for_each_mut(out, |i, o| {
        let (xi, hi) = (x[i], h[i]);
        let mut sum = Vector::<D>::zeros();
        for &j in list.of(i) {
            let j = j as usize;
            let x_ij = xi - x[j];
            let h_ij = 0.5 * (hi + h[j]);
            let r2 = x_ij.norm_squared();
            if r2 >= (K::SUPPORT * h_ij) * (K::SUPPORT * h_ij) {
                continue;
            }
            sum += K::gradient::<D>(&x_ij, r2.sqrt(), h_ij) * (m[j] / th[j].density);
        }
        *o = sum;
    });
}

/// Times `step` over and over on `sim`, restarting it outside the timed region after `window`
/// steps.
fn time_steps<S>(
    iters: u64,
    sim: &mut S,
    restart: &dyn Fn() -> S,
    steps: &dyn Fn(&S) -> u64,
    step: &dyn Fn(&mut S),
    window: u64,
) -> Duration {
    let mut total = Duration::ZERO;
    for _ in 0..iters {
        if steps(sim) >= window {
            *sim = restart();
        }
        let t = Instant::now();
        step(sim);
        total += t.elapsed();
    }
    total
}

/// Medians (seconds) of one step and of each piece, timed in turn round by round on the evolving
/// state, so that the machine's changing load falls on all of them alike.
struct Pieces {
    step: f64,
    kinematics: f64,
    forces: f64,
    floor: f64,
    build: f64,
    builds_per_step: f64,
}

fn interleaved_pieces<const D: usize, K: Kernel, F: Discretisation>(
    sim: &mut Simulation<D, K, F>,
    rounds: usize,
    kinematics: &mut dyn FnMut(&Simulation<D, K, F>),
    forces: &mut dyn FnMut(&Simulation<D, K, F>),
) -> Pieces {
    let active = sim.particles().active;
    let mut floor_out = vec![Vector::<D>::zeros(); active];
    let mut search = sim.neighbours().clone();
    let (b0, s0) = (sim.neighbours().builds(), sim.steps());
    let mut t: [Vec<f64>; 5] = Default::default();
    let mut time = |k: usize, f: &mut dyn FnMut()| {
        let start = Instant::now();
        f();
        t[k].push(start.elapsed().as_secs_f64());
    };
    for _ in 0..rounds {
        time(0, &mut || sim.step().expect("stable"));
        time(1, &mut || kinematics(sim));
        time(2, &mut || forces(sim));
        time(3, &mut || floor::<D, K>(sim.particles(), sim.neighbours().list(), &mut floor_out));
        time(4, &mut || search.build(&sim.particles().position, active));
    }
    let [step, kinematics, forces, floor, build] = t.map(|mut v| common::median(&mut v));
    let builds_per_step = (sim.neighbours().builds() - b0) as f64 / (sim.steps() - s0) as f64;
    Pieces { step, kinematics, forces, floor, build, builds_per_step }
}

/// Prints the pieces as shares of the step.
fn report(name: &str, rounds: usize, p: &Pieces) {
    let share = |t: f64| format!("{:.3} ms ({:.0}%)", 1e3 * t, 100.0 * t / p.step);
    let build = p.build * p.builds_per_step;
    eprintln!(
        "interleaved/breakdown/{name} (median of {rounds} rounds): step {:.3} ms; kinematics loop {}; \
         force loop {}; list build {:.3} ms x {:.2} builds/step = {}; the rest (strength, thermodynamics, \
         integration, checks, scheduling) {}; floor {:.3} ms; step / floor = {:.2}",
        1e3 * p.step,
        share(p.kinematics),
        share(p.forces),
        1e3 * p.build,
        p.builds_per_step,
        share(build),
        share(p.step - p.kinematics - p.forces - build),
        1e3 * p.floor,
        p.step / p.floor
    );
}

fn kernels(c: &mut Criterion) {
    fn bench<K: Kernel>(c: &mut Criterion) {
        const N: usize = 4096;
        let h = 1.0;
        // Separations spread evenly over the support, in directions turning round the circle.
        let x: Vec<Vector<2>> = (0..N)
            .map(|k| {
                let r = K::SUPPORT * h * (k as Real + 0.5) / N as Real;
                let a = 2.399_963 * k as Real;
                Vector::<2>::new(r * a.cos(), r * a.sin())
            })
            .collect();
        let r: Vec<Real> = x.iter().map(|v| v.norm()).collect();
        let mut group = c.benchmark_group(format!("kernel/{}", K::NAME));
        configure(&mut group, 1);
        group.throughput(Throughput::Elements(N as u64));
        group.bench_function("value", |b| {
            b.iter(|| r.iter().map(|&r| K::value::<2>(black_box(r), h)).sum::<Real>())
        });
        group.bench_function("gradient", |b| {
            b.iter(|| {
                x.iter()
                    .zip(&r)
                    .fold(Vector::<2>::zeros(), |s, (x, &r)| s + K::gradient::<2>(black_box(x), r, h))
            })
        });
        group.finish();
    }
    bench::<CubicSpline>(c);
    bench::<QuinticSpline>(c);
    bench::<WendlandC2>(c);
    bench::<WendlandC4>(c);
}

fn neighbours(c: &mut Criterion) {
    fn bench<const D: usize>(c: &mut Criterion, name: &str, case: &Case) {
        let (p, _) = scene::particles::<D>(case).expect("particles");
        let settings = scene::settings(case);
        let h = p.smoothing_length.iter().cloned().fold(0.0, Real::max);
        assert_eq!(case.simulation.kernel, sph_core::case::KernelName::CubicSpline);
        let support = CubicSpline::SUPPORT * h;
        let mut search = NeighbourSearch::<D>::new(support, settings.skin_fraction * support);
        search.build(&p.position, p.active);
        eprintln!(
            "neighbours/{name}: {} particles ({} evolving), {:.1} listed neighbours per evolving particle",
            p.len(),
            p.active,
            search.list().pairs() as Real / p.active as Real
        );
        let mut group = c.benchmark_group("neighbours");
        configure(&mut group, 2);
        group.throughput(Throughput::Elements(p.len() as u64));
        group.bench_function(BenchmarkId::new("build", name), |b| {
            b.iter(|| search.build(&p.position, p.active))
        });
        group.finish();
    }
    bench::<1>(c, "sod-1d-10k", &common::sod("conventional", 10_000));
    bench::<2>(c, "block-2d-32k", &common::block("conventional", 0.005));
    bench::<2>(c, "block-2d-128k", &common::block("conventional", 0.0025));
}

/// Step, pair loops, list build and floor of a solid scene (conventional, cubic spline).
fn breakdown_solid(c: &mut Criterion, name: &str, case: &Case, settle: u64, seconds: u64, rounds: usize) {
    type Sim = Simulation<2, CubicSpline, Conventional>;
    let sim: Sim = settled(case, settle);
    let active = sim.particles().active;
    let (b0, s0) = (sim.neighbours().builds(), sim.steps());
    let mut probe = sim.clone();
    for _ in 0..20 {
        probe.step().expect("stable");
    }
    eprintln!(
        "breakdown/{name}: {active} particles, {:.1} listed neighbours each, {} list builds in {} steps",
        sim.neighbours().list().pairs() as Real / active as Real,
        probe.neighbours().builds() - b0,
        probe.steps() - s0
    );
    drop(probe);
    {
        // Each pair loop through a copy of the scene's own scheme (its rates and its forces,
        // the stress built per particle included, as a step runs them).
        let mut stepped = sim.clone();
        let (mut rates_scheme, mut forces_scheme) = (sim.scheme().boxed_clone(), sim.scheme().boxed_clone());
        let mut acceleration = vec![Vector::<2>::zeros(); active];
        let pieces = interleaved_pieces(
            &mut stepped,
            rounds,
            &mut |s: &Sim| rates_scheme.rates(s.particles(), s.neighbours().list(), 0.5 * s.last_dt(), &[]),
            &mut |s: &Sim| {
                let half_dt = 0.5 * s.last_dt();
                forces_scheme.forces(s.particles(), s.neighbours().list(), half_dt, &mut acceleration)
            },
        );
        report(name, rounds, &pieces);
    }
    let mut group = c.benchmark_group(format!("breakdown/{name}"));
    configure(&mut group, seconds);
    group.throughput(Throughput::Elements(active as u64));
    {
        let mut stepped = sim.clone();
        let restart = || -> Sim { settled(case, settle) };
        group.bench_function("step", |b| {
            b.iter_custom(|iters| {
                time_steps(
                    iters,
                    &mut stepped,
                    &restart,
                    &|s: &Sim| s.steps(),
                    &|s: &mut Sim| s.step().expect("stable"),
                    settle + 200,
                )
            })
        });
    }
    let half_dt = 0.5 * sim.last_dt();
    let mut scheme = sim.scheme().boxed_clone();
    let mut acceleration = vec![Vector::<2>::zeros(); active];
    group.bench_function("kinematics", |b| {
        b.iter(|| scheme.rates(sim.particles(), sim.neighbours().list(), half_dt, &[]))
    });
    group.bench_function("forces", |b| {
        b.iter(|| scheme.forces(sim.particles(), sim.neighbours().list(), half_dt, &mut acceleration))
    });
    group.bench_function("floor", |b| {
        b.iter(|| floor::<2, CubicSpline>(sim.particles(), sim.neighbours().list(), &mut acceleration))
    });
    let mut search = sim.neighbours().clone();
    group.bench_function("neighbour-build", |b| b.iter(|| search.build(&sim.particles().position, active)));
    group.finish();
}

/// Step, pair loops, list build and floor of a gas scene (conventional, cubic spline).
fn breakdown_gas<const D: usize>(
    c: &mut Criterion,
    name: &str,
    case: &Case,
    settle: u64,
    seconds: u64,
    rounds: usize,
) {
    type Sim<const D: usize> = Simulation<D, CubicSpline, Conventional>;
    let sim: Sim<D> = settled(case, settle);
    let active = sim.particles().active;
    eprintln!(
        "breakdown/{name}: {active} evolving particles, {:.1} listed neighbours each",
        sim.neighbours().list().pairs() as Real / active as Real
    );
    {
        let mut stepped = sim.clone();
        let (mut rates_scheme, mut forces_scheme) = (sim.scheme().boxed_clone(), sim.scheme().boxed_clone());
        let mut acceleration = vec![Vector::<D>::zeros(); active];
        let pieces = interleaved_pieces(
            &mut stepped,
            rounds,
            &mut |s: &Sim<D>| {
                rates_scheme.rates(s.particles(), s.neighbours().list(), 0.5 * s.last_dt(), &[])
            },
            &mut |s: &Sim<D>| {
                forces_scheme.forces(s.particles(), s.neighbours().list(), 0.0, &mut acceleration)
            },
        );
        report(name, rounds, &pieces);
    }
    let mut group = c.benchmark_group(format!("breakdown/{name}"));
    configure(&mut group, seconds);
    group.throughput(Throughput::Elements(active as u64));
    {
        let mut stepped = sim.clone();
        let restart = || -> Sim<D> { settled(case, settle) };
        group.bench_function("step", |b| {
            b.iter_custom(|iters| {
                time_steps(
                    iters,
                    &mut stepped,
                    &restart,
                    &|s: &Sim<D>| s.steps(),
                    &|s: &mut Sim<D>| s.step().expect("stable"),
                    settle + 200,
                )
            })
        });
    }
    let half_dt = 0.5 * sim.last_dt();
    let mut scheme = sim.scheme().boxed_clone();
    let mut acceleration = vec![Vector::<D>::zeros(); active];
    group.bench_function("kinematics", |b| {
        b.iter(|| scheme.rates(sim.particles(), sim.neighbours().list(), half_dt, &[]))
    });
    group.bench_function("forces", |b| {
        b.iter(|| scheme.forces(sim.particles(), sim.neighbours().list(), 0.0, &mut acceleration))
    });
    group.bench_function("floor", |b| {
        b.iter(|| floor::<D, CubicSpline>(sim.particles(), sim.neighbours().list(), &mut acceleration))
    });
    let mut search = sim.neighbours().clone();
    group.bench_function("neighbour-build", |b| b.iter(|| search.build(&sim.particles().position, active)));
    group.finish();
}

fn breakdowns(c: &mut Criterion) {
    // The summation start of cases/sod.toml is not reproduced by `simulation` above; the cost of
    // a step does not depend on it.
    let mut sod = common::sod("conventional", 10_000);
    sod.simulation.initial_density = sph_core::case::InitialDensityName::Given;
    breakdown_gas::<1>(c, "sod-1d-10k", &sod, 20, 2, 60);
    breakdown_solid(c, "block-2d-32k", &common::block("conventional", 0.005), 10, 2, 30);
    breakdown_solid(c, "block-2d-128k", &common::block("conventional", 0.0025), 5, 3, 16);
}

fn gas_vs_solid(c: &mut Criterion) {
    let solid = common::block("conventional", 0.005);
    let mut gas = solid.clone();
    for m in &mut gas.materials {
        m.strength = None;
    }
    {
        type Sim = Simulation<2, CubicSpline, Conventional>;
        let mut sims: [Sim; 2] = [settled(&solid, 10), settled(&gas, 10)];
        let builds0 = sims.each_ref().map(|s| s.neighbours().builds());
        let rounds = 30;
        let mut t: [Vec<f64>; 2] = Default::default();
        for _ in 0..rounds {
            for (sim, t) in sims.iter_mut().zip(&mut t) {
                let start = Instant::now();
                sim.step().expect("stable");
                t.push(start.elapsed().as_secs_f64());
            }
        }
        let [ts, tg] = t.map(|mut v| common::median(&mut v));
        let builds = |k: usize| (sims[k].neighbours().builds() - builds0[k]) as f64 / rounds as f64;
        eprintln!(
            "interleaved/gas-vs-solid/block-2d-32k (median of {rounds} rounds): solid {:.3} ms ({:.2} list builds/step), \
             gas {:.3} ms ({:.2} list builds/step); gas / solid = {:.3}",
            1e3 * ts,
            builds(0),
            1e3 * tg,
            builds(1),
            tg / ts
        );
    }
    let mut group = c.benchmark_group("gas-vs-solid/block-2d-32k");
    configure(&mut group, 2);
    for (label, case) in [("solid", &solid), ("gas", &gas)] {
        type Sim = Simulation<2, CubicSpline, Conventional>;
        let mut sim: Sim = settled(case, 10);
        assert_eq!(sim.solid().is_some(), label == "solid");
        group.throughput(Throughput::Elements(sim.particles().active as u64));
        let restart = || -> Sim { settled(case, 10) };
        group.bench_function(label, |b| {
            b.iter_custom(|iters| {
                time_steps(
                    iters,
                    &mut sim,
                    &restart,
                    &|s: &Sim| s.steps(),
                    &|s: &mut Sim| s.step().expect("stable"),
                    210,
                )
            })
        });
    }
    group.finish();
}

criterion_group!(benches, kernels, neighbours, breakdowns, gas_vs_solid);
criterion_main!(benches);
