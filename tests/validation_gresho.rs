//! The Gresho-Chan vortex (`sph_core::exact::gresho`, `cases/gresho_2d.toml`): a steady
//! rotation in a periodic unit box, run with the numerics recommended for smooth flows and with
//! the shock numerics (`cases/sedov_2d.toml`'s) with and without the viscosity switch and with no
//! viscosity, to measure what each costs in a smooth shear flow where the exact answer is the
//! initial state. Measured at t = 1 (the peak, at r = 0.2,
//! has turned 0.8 of a revolution) from the particles' azimuthal velocity about the centre: its
//! mean absolute error against the exact profile over the particles within r = 0.5 (the L1 norm
//! of Springel 2010 and Hopkins 2015, over the peak speed 1), the peak of the binned profile,
//! and the total energy's and the angular momentum's relative change.
//!
//! The shipped case carries the numerics recommended for smooth flows (the Wendland C4 kernel at
//! h = 2.5 dx and the Morris-Monaghan switch); the shock numerics are compared by `--set`
//! overrides. 40 x 40 in CI, 80 x 80 ignored; `a_study` runs any other choice.

use sph_core::case::{Case, Shape};
use sph_core::exact::gresho::Gresho;
use sph_core::particle_table::ParticleTable;
use sph_core::scene::{self, Initial};

/// What one vortex measured at its end time.
#[derive(Debug)]
#[allow(dead_code)] // printed
struct Vortex {
    /// The mean |v_phi - exact| over the particles within r = 0.5.
    l1: f64,
    /// The largest binned v_phi (bins of a spacing) over the exact peak 1.
    peak: f64,
    /// The total energy's relative change.
    energy_drift: f64,
    /// The angular momentum about the centre: its change over its initial value.
    angular_momentum_drift: f64,
    /// Steps taken.
    steps: u64,
}

const CENTRE: [f64; 2] = [0.5, 0.5];

fn case(n: usize, overrides: &[&str]) -> Case {
    let path = format!("{}/cases/gresho_2d.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(path).expect("cases/gresho_2d.toml");
    let mut o: Vec<String> = vec![format!("simulation.spacing={}", 1.0 / n as f64)];
    o.extend(overrides.iter().map(|s| s.to_string()));
    Case::from_toml_str(&text, &o).expect("a valid case")
}

/// The vortex of `cases/gresho_2d.toml` at `n` particles a side, its velocity and pressure set
/// on the box's lattice from the exact profile (the shipped case reads the same from its
/// particle file, which `the_shipped_particle_file_is_the_exact_vortex` checks).
fn vortex(n: usize, overrides: &[&str], end_time: f64) -> Vortex {
    let mut case = case(n, overrides);
    let lattice = {
        let mut c = case.clone();
        c.bodies[0].shape = Shape::Box { min: vec![0.0, 0.0], max: vec![1.0, 1.0] };
        c.bodies[0].pressure = Some(1.0); // any pressure: only the sites are taken
        scene::build(&c).expect("build the lattice").state()
    };
    let exact = Gresho::default();
    let x = lattice.position().to_vec();
    let sites: Vec<[f64; 2]> = x.chunks(2).map(|p| [p[0], p[1]]).collect();
    let table = ParticleTable {
        source: "the vortex".into(),
        dimension: 2,
        position: x,
        velocity: Some(sites.iter().flat_map(|&p| exact.velocity_at(p, CENTRE)).collect()),
        pressure: Some(sites.iter().map(|p| exact.pressure(radius(*p))).collect()),
        ..ParticleTable::default()
    };
    case.bodies[0].shape = Shape::Arrays {};
    case.inputs.tables.insert(0, std::sync::Arc::new(table));
    let mut solver = scene::build_with(&case, &Initial::default()).expect("build the vortex");
    let angular = |s: &dyn scene::Solver| {
        let state = s.state();
        let (x, v, m) = (state.position(), state.velocity(), state.mass());
        (0..state.active)
            .map(|i| {
                let (dx, dy) = (x[2 * i] - CENTRE[0], x[2 * i + 1] - CENTRE[1]);
                m[i] * (dx * v[2 * i + 1] - dy * v[2 * i])
            })
            .sum::<f64>()
    };
    let (e0, l0) = (solver.diagnostics().total_energy(), angular(solver.as_ref()));
    solver.advance_to(end_time).expect("stable");
    let (e1, l1) = (solver.diagnostics().total_energy(), angular(solver.as_ref()));
    let state = solver.state();
    let (x, v) = (state.position(), state.velocity());
    let width = 1.0 / n as f64;
    let bins = (0.5 / width).ceil() as usize;
    let (mut sum, mut count) = (vec![0.0; bins], vec![0usize; bins]);
    let (mut error, mut inside) = (0.0, 0usize);
    for i in 0..state.active {
        let p = [x[2 * i], x[2 * i + 1]];
        let r = radius(p);
        if r >= 0.5 || r == 0.0 {
            continue;
        }
        let (dx, dy) = (p[0] - CENTRE[0], p[1] - CENTRE[1]);
        let phi = (dx * v[2 * i + 1] - dy * v[2 * i]) / r;
        error += (phi - exact.velocity(r)).abs();
        inside += 1;
        let k = (r / width) as usize;
        sum[k] += phi;
        count[k] += 1;
    }
    let binned: Vec<(f64, f64)> = (0..bins)
        .filter(|&k| count[k] > 0)
        .map(|k| ((k as f64 + 0.5) * width, sum[k] / count[k] as f64))
        .collect();
    if std::env::var_os("GRESHO_PROFILE").is_some() {
        for (r, u) in &binned {
            println!("{r:.4} {u:.4} {:.4}", exact.velocity(*r));
        }
    }
    Vortex {
        l1: error / inside as f64,
        peak: binned.iter().map(|b| b.1).fold(f64::MIN, f64::max),
        energy_drift: e1 / e0 - 1.0,
        angular_momentum_drift: l1 / l0 - 1.0,
        steps: solver.steps(),
    }
}

fn radius(p: [f64; 2]) -> f64 {
    (p[0] - CENTRE[0]).hypot(p[1] - CENTRE[1])
}

/// The shipped case's numerics: the smooth-flow recommendation (Wendland C4 at h = 2.5 dx, the
/// viscosity switch).
const SMOOTH: &[&str] = &[];
/// The shock numerics (`cases/sedov_2d.toml`'s: the cubic spline at h = 1.3 dx, a fixed alpha).
const SHOCKS: &[&str] =
    &["simulation.kernel=cubic-spline", "simulation.smoothing_length_factor=1.3", "viscosity.switch=none"];
/// The shock numerics with the switch.
const SHOCKS_SWITCH: &[&str] = &["simulation.kernel=cubic-spline", "simulation.smoothing_length_factor=1.3"];
/// The shock numerics with no viscosity (what the kernel's noise alone costs).
const SHOCKS_INVISCID: &[&str] = &[
    "simulation.kernel=cubic-spline",
    "simulation.smoothing_length_factor=1.3",
    "viscosity.model=none",
    "viscosity.switch=none",
];

/// 40 x 40 particles, t = 1. Measured (L1, binned peak): smooth-flow numerics 0.065, 0.74;
/// shock numerics 0.22, 0.31; with the switch 0.148, 0.52; no viscosity 0.194, 0.61; energy
/// within 1e-4 in all four. Bounds: the smooth-flow L1 within the measured 0.065 plus a quarter
/// and its peak above the measured 0.74 less 5%; the switch below the fixed alpha and the
/// smooth-flow numerics below half the switch's (measured 0.44); energy within 1e-3 (ten times
/// the measured: the compatible energy equation keeps it to the time integration's error); the
/// angular momentum about the centre within 1% with the smooth-flow numerics (measured 7e-4: a
/// periodic box does not conserve it once its edges move, which is what the shock numerics'
/// -44% to -6% measure).
#[test]
fn the_vortex_at_40_by_40() {
    let smooth = vortex(40, SMOOTH, 1.0);
    let shocks = vortex(40, SHOCKS, 1.0);
    let switch = vortex(40, SHOCKS_SWITCH, 1.0);
    let inviscid = vortex(40, SHOCKS_INVISCID, 1.0);
    println!("smooth: {smooth:?}\nshocks: {shocks:?}\nswitch: {switch:?}\nno viscosity: {inviscid:?}");
    for v in [&smooth, &shocks, &switch, &inviscid] {
        assert!(v.energy_drift.abs() < 1e-3, "the compatible energy keeps the total: {v:?}");
    }
    assert!(smooth.l1 < 0.081 && smooth.peak > 0.70, "{smooth:?}");
    assert!(smooth.angular_momentum_drift.abs() < 0.01, "{smooth:?}");
    // A fixed alpha = 1 shears the vortex down: the switch's lower alpha keeps more of the peak.
    assert!(switch.l1 < shocks.l1 && switch.peak > shocks.peak, "switch {switch:?}, fixed {shocks:?}");
    assert!(smooth.l1 < 0.5 * switch.l1, "smooth {smooth:?}, switch {switch:?}");
}

/// 80 x 80 particles (about 25 s). Measured L1 (from 40 x 40): smooth-flow numerics 0.037
/// (0.065: order 0.81), shock numerics 0.181 (0.219: 0.27), with the switch 0.108 (0.148: 0.45),
/// no viscosity 0.142 (0.194: 0.45). Bounds: the smooth-flow L1 within the measured plus a quarter
/// and below the 40 x 40 run's (it converges).
#[test]
#[ignore = "80 x 80: about 25 s"]
fn the_vortex_at_80_by_80() {
    let smooth = vortex(80, SMOOTH, 1.0);
    for (name, o) in [("shocks", SHOCKS), ("switch", SHOCKS_SWITCH), ("none", SHOCKS_INVISCID)] {
        let v = vortex(80, o, 1.0);
        println!("{name}: {v:?}");
    }
    println!("smooth: {smooth:?}");
    assert!(smooth.l1 < 0.046, "{smooth:?}");
    assert!(smooth.energy_drift.abs() < 1e-3, "{smooth:?}");
}

#[test]
fn the_shipped_particle_file_is_the_exact_vortex() {
    let path = format!("{}/cases/gresho_2d.csv", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(path).expect("cases/gresho_2d.csv");
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("x,y,vx,vy,pressure"));
    let exact = Gresho::default();
    let mut rows = 0;
    for line in lines {
        let v: Vec<f64> = line.split(',').map(|s| s.parse().expect("a number")).collect();
        let p = [v[0], v[1]];
        let [vx, vy] = exact.velocity_at(p, CENTRE);
        assert!((v[2] - vx).abs() < 1e-12 && (v[3] - vy).abs() < 1e-12, "{line}");
        assert!((v[4] - exact.pressure(radius(p))).abs() < 1e-12, "{line}");
        rows += 1;
    }
    let shipped = std::fs::read_to_string(format!("{}/cases/gresho_2d.toml", env!("CARGO_MANIFEST_DIR")));
    let shipped = Case::from_toml_str(&shipped.expect("the case"), &[]).expect("valid");
    let n = (1.0 / shipped.simulation.spacing).round() as usize;
    assert_eq!(rows, n * n, "one row per lattice site");
}

/// A study: `GRESHO_N=60 GRESHO_SET="simulation.kernel=wendland-c4;simulation.smoothing_length_factor=2"
/// cargo test --release --test validation_gresho -- --ignored --nocapture a_study` runs the
/// vortex at `GRESHO_N` (40) particles a side with the `--set`-style overrides given.
#[test]
#[ignore = "a study: set GRESHO_N and GRESHO_SET"]
fn a_study() {
    let n = std::env::var("GRESHO_N").map_or(40, |s| s.parse().expect("GRESHO_N: a whole number"));
    let sets = std::env::var("GRESHO_SET").unwrap_or_default();
    let sets: Vec<&str> = sets.split(';').filter(|s| !s.is_empty()).collect();
    let t = std::time::Instant::now();
    let v = vortex(n, &sets, 1.0);
    println!("{n} {sets:?}: {v:?} in {:.2} s", t.elapsed().as_secs_f64());
}
