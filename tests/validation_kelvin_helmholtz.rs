//! The Kelvin-Helmholtz instability in the set-up of McNally, Lyra and Passy (ApJS 201 (2012)
//! 18): a periodic unit box, a dense band (rho 2, moving at -0.5 along x) between two light
//! ones (rho 1, at +0.5), both interfaces smoothed over L = 0.025, pressure 2.5, gamma 5/3,
//! seeded by v_y = 0.01 sin(4 pi x). Measured: the amplitude of the seeded mode, McNally's
//! M(t) = 2 sqrt((S / D)^2 + (C / D)^2) with S, C, D the volume-weighted sums of v_y sin(4 pi x),
//! v_y cos(4 pi x) and 1, each weighted by exp(-4 pi |y - 0.25|) about the nearer interface
//! (M(0) = 0.01), at t = 0 and t = 1, with the smooth-flow numerics of `cases/gresho_2d.toml`
//! (Wendland C4 at h = 2.5 dx, the viscosity switch) with and without the conductivity.
//!
//! The particles sit on one square lattice with masses `rho(y) dx^2` (unequal masses: the
//! summation density gives the smoothed profile). What a test can say without McNally's
//! reference curve: the mode grows (the linear phase), and no faster than the sharp interface's
//! incompressible rate `k dU sqrt(rho1 rho2) / (rho1 + rho2)` = 5.92 (the smoothing and the
//! compressibility only slow it); the ignored test's resolutions show how the growth converges.

use sph_core::case::{Case, Shape};
use sph_core::particle_table::ParticleTable;
use sph_core::scene::{self, Initial, Solver};

use std::f64::consts::PI;

const CASE: &str = r#"
[simulation]
dimension = 2
spacing = 0.02
end_time = 1.0
formulation = "conventional"
kernel = "wendland-c4"
smoothing_length_factor = 2.5
smoothing_length = "adaptive"
density = "summation"
initial_density = "summation"
energy = "compatible"
courant = 0.6
smoothing_length_growth = 10.0

[viscosity]
model = "monaghan"
alpha = 1.0
beta = 2.0
switch = "morris-monaghan"

[[materials]]
name = "gas"
eos = { type = "ideal-gas", gamma = 1.6666666666666667 }

[[bodies]]
name = "gas"
material = "gas"
shape = { type = "box", min = [0.0, 0.0], max = [1.0, 1.0] }
density = 1.0
pressure = 2.5

[domain.periodic]
x = [0.0, 1.0]
y = [0.0, 1.0]
"#;

/// McNally's smoothed profile: `a` in the light bands, `b` in the dense one, at height `y`.
fn profile(a: f64, b: f64, y: f64) -> f64 {
    let (l, m) = (0.025, 0.5 * (a - b));
    if y < 0.25 {
        a - m * ((y - 0.25) / l).exp()
    } else if y < 0.5 {
        b + m * ((0.25 - y) / l).exp()
    } else if y < 0.75 {
        b + m * ((y - 0.75) / l).exp()
    } else {
        a - m * ((0.75 - y) / l).exp()
    }
}

/// McNally's mode amplitude of a state.
fn amplitude(solver: &dyn Solver) -> f64 {
    let state = solver.state();
    let (x, v, m, rho) = (state.position(), state.velocity(), state.mass(), state.density());
    let (mut s, mut c, mut d) = (0.0, 0.0, 0.0);
    for i in 0..state.active {
        let (px, py, vy) = (x[2 * i], x[2 * i + 1], v[2 * i + 1]);
        let w = (-4.0 * PI * if py < 0.5 { (py - 0.25).abs() } else { (1.0 - py - 0.25).abs() }).exp();
        let volume = m[i] / rho[i];
        s += vy * (4.0 * PI * px).sin() * w * volume;
        c += vy * (4.0 * PI * px).cos() * w * volume;
        d += w * volume;
    }
    2.0 * ((s / d).powi(2) + (c / d).powi(2)).sqrt()
}

/// The mode's amplitude at 8 times to t = 1 (the first at t = 0), and the steps, at `n`
/// particles a side.
fn instability(n: usize, overrides: &[&str]) -> (Vec<(f64, f64)>, u64) {
    let mut o = vec![format!("simulation.spacing={}", 1.0 / n as f64)];
    o.extend(overrides.iter().map(|s| s.to_string()));
    let mut case = Case::from_toml_str(CASE, &o).expect("a valid case");
    let lattice = scene::build(&case).expect("the lattice").state();
    let x = lattice.position().to_vec();
    let dx2 = (1.0 / n as f64).powi(2);
    let sites: Vec<[f64; 2]> = x.chunks(2).map(|p| [p[0], p[1]]).collect();
    let table = ParticleTable {
        source: "the shear layers".into(),
        dimension: 2,
        position: x,
        velocity: Some(
            sites.iter().flat_map(|p| [profile(0.5, -0.5, p[1]), 0.01 * (4.0 * PI * p[0]).sin()]).collect(),
        ),
        mass: Some(sites.iter().map(|p| profile(1.0, 2.0, p[1]) * dx2).collect()),
        density: Some(sites.iter().map(|p| profile(1.0, 2.0, p[1])).collect()),
        pressure: Some(vec![2.5; sites.len()]),
        ..ParticleTable::default()
    };
    case.bodies[0].shape = Shape::Arrays {};
    case.inputs.tables.insert(0, std::sync::Arc::new(table));
    let mut solver = scene::build_with(&case, &Initial::default()).expect("build");
    let mut history = vec![(0.0, amplitude(solver.as_ref()))];
    for k in 1..=8 {
        let t = k as f64 / 8.0;
        solver.advance_to(t).expect("stable");
        history.push((t, amplitude(solver.as_ref())));
    }
    (history, solver.steps())
}

/// The growth rate of the amplitude from t = 0.5 to t = 1 (after the start's transient, in
/// which the amplitude first falls to about 0.7 of the seed's while the flow adjusts).
fn late_rate(history: &[(f64, f64)]) -> f64 {
    let at = |t: f64| history.iter().find(|h| (h.0 - t).abs() < 1e-9).expect("sampled").1;
    (at(1.0) / at(0.5)).ln() / 0.5
}

/// The sharp interface's incompressible growth rate of the seeded mode.
fn sharp_rate() -> f64 {
    4.0 * PI * 1.0 * (2.0f64).sqrt() / 3.0
}

/// 50 x 50 (1.3 s). Measured: M(0) = 0.0100, falls to 0.0068 at t = 0.5, then grows at 1.49 to
/// 0.0143 at t = 1. Bounds: the seed's 0.01 (to 5%); the late rate above the measured less 20%
/// (a guard: the rate converges upwards with resolution, 2.2 at 100 x 100 and 2.6 at 200 x 200)
/// and below the sharp interface's incompressible 5.92, which no smoothed, compressible layer
/// exceeds.
#[test]
fn the_seeded_mode_grows_no_faster_than_the_sharp_interface_allows() {
    let (history, steps) = instability(50, &[]);
    let rate = late_rate(&history);
    println!("50 x 50: {history:?}, late rate {rate:.2} (sharp: {:.2}), {steps} steps", sharp_rate());
    assert!((history[0].1 - 0.01).abs() < 5e-4, "the seed's amplitude is McNally's 0.01: {history:?}");
    assert!(rate > 1.2 && rate < sharp_rate(), "{history:?}");
}

/// The study: 50, 100 and 200 particles a side, with and without the conductivity, each
/// amplitude history written to `out/kelvin_helmholtz.csv` (`scripts/plot_kelvin_helmholtz.py`
/// draws docs/images/kelvin_helmholtz.png from it).
#[test]
#[ignore = "a study: 50, 100 and 200 particles a side, with and without the conductivity (2.5 minutes)"]
fn the_growth_at_three_resolutions() {
    let mut csv = String::from("n,conductivity,t,amplitude\n");
    for n in [50, 100, 200] {
        for conductivity in [0.0, 1.0] {
            let clock = std::time::Instant::now();
            let (history, steps) = instability(n, &[&format!("simulation.conductivity={conductivity}")]);
            let seconds = clock.elapsed().as_secs_f64();
            let rate = late_rate(&history);
            println!(
                "{n} x {n}, conductivity {conductivity}: late rate {rate:.2}, {steps} steps, {seconds:.1} s"
            );
            for (t, m) in &history {
                csv.push_str(&format!("{n},{conductivity},{t},{m}\n"));
            }
        }
    }
    let out = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("out");
    std::fs::create_dir_all(&out).expect("out/");
    std::fs::write(out.join("kelvin_helmholtz.csv"), csv).expect("out/kelvin_helmholtz.csv");
}
