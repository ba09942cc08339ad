//! What a pair visit costs in 1D, 2D and 3D at the same neighbour count: does a 1D scene pay for
//! arithmetic only 3D needs? (docs/performance.md, "Only the work a scene needs".)
//!
//! `cargo run --release --example dimension_cost -- 5` builds a box of ideal gas at rest in each
//! dimension with about 10^5 particles and `h` chosen so that a particle has about 80 neighbours
//! within the cubic spline's support `2h` (1D: `h = 20 dx`; 2D: `h = 2.52 dx`; 3D: `h = 1.3 dx`,
//! the solid cases' choice; a support of a few spacings in 3D holds whole lattice shells, so
//! smaller counts would compare shells, not dimensions),
//! steps the three in turn (3 steps a round after 3, medians of the rounds given, default 5) and
//! prints the step time per pair within the support and per listed pair, per core. The gas is
//! free at its surfaces, so it starts to expand; over these few steps the pair counts hold.

mod common;

use std::time::Instant;

use sph_core::case::Case;
use sph_core::formulation::Conventional;
use sph_core::kernel::CubicSpline;
use sph_core::scene;
use sph_core::simulation::Simulation;

/// The gas box of `dimension` with `n` particles a side and `h = factor dx`.
fn case(dimension: usize, n: usize, factor: f64) -> Case {
    let dx = 1.0 / n as f64;
    let corner = |v: f64| format!("[{}]", vec![format!("{v:?}"); dimension].join(", "));
    let text = format!(
        "[simulation]\nname = \"box{dimension}d\"\ndimension = {dimension}\nformulation = \"conventional\"\n\
         kernel = \"cubic-spline\"\nspacing = {dx:?}\nsmoothing_length_factor = {factor:?}\ncourant = 0.3\n\
         end_time = 1.0\n\n[[materials]]\nname = \"gas\"\neos = {{ type = \"ideal-gas\", gamma = 1.4 }}\n\n\
         [[bodies]]\nname = \"gas\"\nmaterial = \"gas\"\nshape = {{ type = \"box\", min = {}, max = {} }}\n\
         density = 1.0\npressure = 1.0\n",
        corner(0.0),
        corner(1.0)
    );
    Case::from_toml_str(&text, &[]).expect("the box case")
}

fn build<const D: usize>(case: &Case) -> Simulation<D, CubicSpline, Conventional> {
    let (particles, materials) = scene::particles::<D>(case).expect("particles");
    let mut sim =
        scene::simulation_of::<D, CubicSpline, Conventional>(case, particles, materials).expect("a start");
    for _ in 0..3 {
        sim.step().expect("stable");
    }
    sim
}

/// Seconds of a step and of its two pair loops alone (the scheme's rates and forces on the
/// state the step left), each over 3 repeats.
fn time<const D: usize>(sim: &mut Simulation<D, CubicSpline, Conventional>) -> (f64, f64) {
    let t = Instant::now();
    for _ in 0..3 {
        sim.step().expect("stable");
    }
    let step = t.elapsed().as_secs_f64() / 3.0;
    let mut scheme = sim.scheme().boxed_clone();
    let mut acceleration = vec![sph_core::types::Vector::<D>::zeros(); sim.particles().active];
    let t = Instant::now();
    for _ in 0..3 {
        scheme.rates(sim.particles(), sim.neighbours().list(), 0.5 * sim.last_dt(), &[]);
        scheme.forces(sim.particles(), sim.neighbours().list(), 0.0, &mut acceleration);
    }
    (step, t.elapsed().as_secs_f64() / 3.0)
}

fn main() {
    let rounds: usize = std::env::args().nth(1).map_or(5, |a| a.parse().expect("rounds: a number"));
    let threads = rayon::current_num_threads();
    let mut one = build::<1>(&case(1, 100_000, 20.0));
    let mut two = build::<2>(&case(2, 316, 2.52));
    let mut three = build::<3>(&case(3, 46, 1.3));
    let builds0 = [one.neighbours().builds(), two.neighbours().builds(), three.neighbours().builds()];
    let (mut t, mut l) = ([vec![], vec![], vec![]], [vec![], vec![], vec![]]);
    for _ in 0..rounds {
        for (k, (step, loops)) in [time(&mut one), time(&mut two), time(&mut three)].into_iter().enumerate() {
            t[k].push(step);
            l[k].push(loops);
        }
    }
    let builds = [one.neighbours().builds(), two.neighbours().builds(), three.neighbours().builds()];
    let counts = [
        (one.particles().active, common::pair_counts(&one)),
        (two.particles().active, common::pair_counts(&two)),
        (three.particles().active, common::pair_counts(&three)),
    ];
    let steps = (3 * rounds) as f64;
    println!("threads: {threads}; medians of {rounds} rounds of 3 steps");
    let loops: Vec<f64> = l.iter_mut().map(|v| common::median(v)).collect();
    for (d, (step, (n, (within, listed)))) in t.iter_mut().map(|v| common::median(v)).zip(counts).enumerate()
    {
        let core = step * threads as f64;
        let pair_loops = loops[d] * threads as f64;
        println!(
            "{}D: {n} particles, {:.1} neighbours within the support ({:.1} listed), {:.2} list builds a step; \
             step {:.2} ms, {:.1} ns per particle and core, {:.2} ns per pair within the support and core, \
             {:.2} ns per listed pair; the two pair loops alone {:.2} ms, {:.2} ns per pair within the support \
             and core, {:.2} per listed pair",
            d + 1,
            within as f64 / n as f64,
            listed as f64 / n as f64,
            (builds[d] - builds0[d]) as f64 / steps,
            1e3 * step,
            1e9 * core / n as f64,
            1e9 * core / within as f64,
            1e9 * core / listed as f64,
            1e3 * loops[d],
            1e9 * pair_loops / within as f64,
            1e9 * pair_loops / listed as f64,
        );
    }
}
