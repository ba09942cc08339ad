//! Experiment (issue 19): does a space-filling-curve particle order make a step faster?
//!
//! `cargo run --release --example particle_order -- [ROUNDS]` builds each scene five times: in
//! the lattice order the geometry makes, sorted along a Morton curve over cells of two kernel
//! supports (`CELL=f`: cells of f h instead), shuffled at random, and shuffled or Morton-sorted
//! and then left to the solver, which re-sorts by cell rows when the order has decayed
//! (`sph_core::particle_order`, the default `simulation.reorder_threshold`). The first three are
//! built with re-sorting off. The ids are the order as built, so the shuffled scene's ids are
//! random in space and the Morton scene's are not. It steps the five in turn, a few steps each
//! per round, and prints the median step time of each order and its ratio to the lattice
//! order's, and the time the solver's sort took.

mod common;

use std::time::Instant;

use sph_core::case::Case;
use sph_core::formulation::Conventional;
use sph_core::kernel::CubicSpline;
use sph_core::scene;
use sph_core::Simulation;

fn case(file: &str, sets: &[&str]) -> Case {
    let path = format!("{}/cases/{file}", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(&path).unwrap();
    Case::from_toml_str(&text, &sets.iter().map(|s| s.to_string()).collect::<Vec<_>>()).unwrap()
}

/// The bits of `v` spread to every `D`-th place.
fn spread(v: u64, d: usize) -> u64 {
    let mut out = 0u64;
    let bits = 64 / d;
    for b in 0..bits {
        out |= ((v >> b) & 1) << (b * d);
    }
    out
}

/// Sorts the evolving and the boundary particles apart by `key` of their cell (integer
/// coordinates over cells of side `cell`, centred on the lattice sites from the lower corner),
/// stably.
fn sort_by_cell<const D: usize, K: Ord>(
    p: &mut sph_core::particles::Particles<D>,
    cell: f64,
    key: impl Fn([u64; D]) -> K,
) {
    let mut lo = [f64::INFINITY; D];
    for x in &p.position {
        for a in 0..D {
            lo[a] = lo[a].min(x[a]);
        }
    }
    let key_of = |i: usize| key(std::array::from_fn(|a| ((p.position[i][a] - lo[a]) / cell + 0.5) as u64));
    let mut order: Vec<usize> = (0..p.active).collect();
    order.sort_by_key(|&i| key_of(i));
    let mut rest: Vec<usize> = (p.active..p.len()).collect();
    rest.sort_by_key(|&i| key_of(i));
    order.extend(rest);
    p.permute(&order);
}

/// How the particles are ordered.
#[derive(Clone, Copy, PartialEq)]
enum Order {
    Lattice,
    Morton,
    Shuffled,
    /// Shuffled, then re-sorted by the solver.
    Resorted,
    /// Along the Morton curve, then re-sorted by the solver: ids that are near each other in
    /// space, as a scene built from shapes has, in another order than the solver's.
    MortonResorted,
}

fn build<const D: usize>(case: &Case, how: Order) -> Simulation<D, CubicSpline, Conventional> {
    let (mut p, materials) = scene::particles::<D>(case).unwrap();
    if how == Order::Shuffled || how == Order::Resorted {
        // Fisher-Yates within the evolving and within the boundary particles.
        let mut rng = sph_core::random::SplitMix64::new(7, 0);
        let mut order: Vec<usize> = (0..p.len()).collect();
        for (lo, hi) in [(0, p.active), (p.active, p.len())] {
            for k in (lo + 1..hi).rev() {
                let j = lo + rng.below(k - lo + 1);
                order.swap(k, j);
            }
        }
        p.permute(&order);
    }
    let h_max = p.smoothing_length.iter().cloned().fold(0.0, f64::max);
    if how == Order::Morton || how == Order::MortonResorted {
        let factor: f64 = std::env::var("CELL").ok().and_then(|v| v.parse().ok()).unwrap_or(2.0);
        sort_by_cell(&mut p, factor * h_max, |c: [u64; D]| {
            (0..D).map(|a| spread(c[a], D) << a).fold(0, |k, b| k | b)
        });
    }
    let mut case = case.clone();
    if how != Order::Resorted && how != Order::MortonResorted {
        case.simulation.reorder_threshold = Some(1.0);
    }
    scene::simulation_of::<D, CubicSpline, Conventional>(&case, p, materials).unwrap()
}

fn compare<const D: usize>(name: &str, case: &Case, rounds: usize, steps: usize) {
    let mut sims = [
        build::<D>(case, Order::Lattice),
        build::<D>(case, Order::Morton),
        build::<D>(case, Order::Shuffled),
        {
            let t = Instant::now();
            let sim = build::<D>(case, Order::Resorted);
            eprintln!(
                "{name}: built (shuffled, then sorted by the solver) in {:.3} s",
                t.elapsed().as_secs_f64()
            );
            sim
        },
        build::<D>(case, Order::MortonResorted),
    ];
    assert_eq!(sims[3].order().sorts(), 1, "the solver did not re-sort the shuffled particles");
    // A Morton order may pass for sorted: in 2D fewer than the threshold's share of its
    // particles are out of row order.
    let morton_sorts = sims[4].order().sorts();
    {
        // What a sort costs: the keys, the disorder count, the stable sort and the permutation of
        // the particle arrays (a solid's scheme permutes as many arrays again).
        let mut p = sims[2].particles().clone();
        let cell = case.simulation.spacing;
        let t = Instant::now();
        let mut order = sph_core::particle_order::ParticleOrder::new(cell, 0.1);
        let o = order.resort(&p.position, p.active).expect("shuffled");
        p.permute(&o);
        eprintln!("{name}: a sort of {} particles took {:.1} ms", p.len(), 1e3 * t.elapsed().as_secs_f64());
    }
    assert_eq!(sims[2].order().sorts(), 0);
    let mut times = [vec![], vec![], vec![], vec![], vec![]];
    for _ in 0..rounds {
        for (k, sim) in sims.iter_mut().enumerate() {
            let t = Instant::now();
            for _ in 0..steps {
                sim.step().unwrap();
            }
            times[k].push(t.elapsed().as_secs_f64() / steps as f64);
        }
    }
    let m: Vec<f64> = times.iter_mut().map(|t| common::median(t)).collect();
    println!(
        "{name}: lattice order {:.2} ms/step, Morton {:.2} ({:.3}), shuffled {:.2} ({:.3}), shuffled and re-sorted by the solver {:.2} ({:.3}), Morton and left to the solver ({} sorts) {:.2} ({:.3})",
        1e3 * m[0],
        1e3 * m[1],
        m[1] / m[0],
        1e3 * m[2],
        m[2] / m[0],
        1e3 * m[3],
        m[3] / m[0],
        morton_sorts,
        1e3 * m[4],
        m[4] / m[0]
    );
}

fn main() {
    let rounds: usize = std::env::args().nth(1).and_then(|a| a.parse().ok()).unwrap_or(7);
    let taylor =
        case("taylor_bar.toml", &["simulation.spacing=0.0275", "simulation.gradient_correction=none"]);
    compare::<3>("taylor-bar-3d-51k", &taylor, rounds, 3);
    let block = case("block.toml", &["simulation.spacing=0.0025"]);
    compare::<2>("block-2d-128k", &block, rounds, 10);
}
