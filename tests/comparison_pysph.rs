//! PySPH 1.0b2's own 2D gas examples against `sph` on the same set-ups, each code measured the
//! same way against the exact solution:
//!
//! - the Sedov blast (`pysph.examples.gas_dynamics.sedov`: 10,816 particles on a lattice of
//!   spacing 0.01, gamma 5/3, unit energy spread over the 61 central particles, t = 0.1), `sph`
//!   on PySPH's own particles, against `sph_core::exact::sedov`: the shock radius (the peak of the
//!   density binned by radius in bins of half a spacing), that peak, and the binned density's
//!   mean absolute error over the bins within 1.2 shock radii;
//! - Noh's implosion (`pysph.examples.gas_dynamics.noh`: the square [-1, 1]^2 at 100 x 100
//!   particles, gamma 5/3, unit inflow, t = 0.6), `sph` as `cases/noh_2d.toml` at the same
//!   spacing (0.02: the quarter with two symmetry planes, 2,500 particles), against
//!   `sph_core::exact::noh` as `tests/validation_noh.rs` measures it (over the particles that
//!   started more than three spacings from the free faces).
//!
//! A study, not a CI test (it needs PySPH's runs): `scripts/compare_pysph.py` runs PySPH and
//! writes its particles as CSV; then `PYSPH_DIR=out/pysph cargo test --release --test
//! comparison_pysph -- --ignored --nocapture`. docs/performance.md, "Multi-D gas against
//! PySPH", has the numbers.

use sph_core::case::{Case, Shape};
use sph_core::exact::noh::Noh;
use sph_core::exact::sedov::{Geometry, Sedov};
use sph_core::particle_table::ParticleTable;
use sph_core::scene::{self, Initial};

const GAMMA: f64 = 5.0 / 3.0;
const DX: f64 = 0.01;
const END: f64 = 0.1;

#[path = "common/binning.rs"]
mod binning;
#[path = "common/implosion.rs"]
mod implosion;

#[path = "common/blast.rs"]
mod blast;
use blast::Measured;

/// The named columns of a CSV with a header, row by row.
fn read(path: &std::path::Path, columns: &[&str]) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("{}: {e}", path.display()));
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("a header").split(',').collect();
    let at: Vec<usize> =
        columns.iter().map(|c| header.iter().position(|h| h == c).expect("the column")).collect();
    lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|s| s.parse().expect("a number")).collect();
            at.iter().map(|&k| v[k]).collect()
        })
        .collect()
}

/// The blast measured on 2D particles `x` of densities `rho` at the end time.
fn measure(x: &[[f64; 2]], rho: &[f64]) -> Measured {
    let exact = Sedov::new(Geometry::of_dimension(2).expect("2D"), GAMMA, 1.0, 1.0).expect("exact");
    blast::measure(&exact, END, DX, x.iter().zip(rho).map(|(p, &r)| (p[0].hypot(p[1]), r)))
}

/// `sph` with `cases/sedov_2d.toml`'s numerics (and `overrides`) on PySPH's initial particles
/// (or, with no `ic`, on the case's own: 100 x 100 particles, the energy in the central 4):
/// what it measured, the wall time, the energy's change and the steps.
fn sph_on(ic: Option<&[Vec<f64>]>, overrides: &[&str]) -> (Measured, f64, f64, u64) {
    let path = format!("{}/cases/sedov_2d.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(path).expect("cases/sedov_2d.toml");
    let o: Vec<String> = overrides.iter().map(|s| s.to_string()).collect();
    let mut case = Case::from_toml_str(&text, &o).expect("valid");
    if let Some(ic) = ic {
        case.bodies.truncate(1);
        case.bodies[0].shape = Shape::Arrays {};
        case.simulation.initial_density = sph_core::case::InitialDensityName::Given;
        let table = ParticleTable {
            source: "PySPH's initial particles".into(),
            dimension: 2,
            position: ic.iter().flat_map(|r| [r[0], r[1]]).collect(),
            density: Some(ic.iter().map(|r| r[2]).collect()),
            internal_energy: Some(ic.iter().map(|r| r[3]).collect()),
            mass: Some(ic.iter().map(|r| r[4]).collect()),
            ..ParticleTable::default()
        };
        case.inputs.tables.insert(0, std::sync::Arc::new(table));
    }
    let clock = std::time::Instant::now();
    let mut solver = scene::build_with(&case, &Initial::default()).expect("build");
    let e0 = solver.diagnostics().total_energy();
    solver.advance_to(END).expect("stable");
    let seconds = clock.elapsed().as_secs_f64();
    let e1 = solver.diagnostics().total_energy();
    let state = solver.state();
    let x: Vec<[f64; 2]> = state.position().chunks(2).map(|p| [p[0], p[1]]).collect();
    let closest = solver.closest_pair().map_or(f64::INFINITY, |c| c.ratio);
    println!("  (closest pair {closest:.2} of the local spacing)");
    (measure(&x, state.density()), seconds, e1 / e0 - 1.0, solver.steps())
}

/// `$PYSPH_DIR/problem`.
fn folder(problem: &str) -> std::path::PathBuf {
    std::path::PathBuf::from(
        std::env::var("PYSPH_DIR").expect("PYSPH_DIR: scripts/compare_pysph.py's output"),
    )
    .join(problem)
}

#[test]
#[ignore = "a study: needs PySPH's run (scripts/compare_pysph.py)"]
fn sedov_2d_against_pysph_on_its_own_example() {
    let dir = folder("sedov");
    let ic = read(&dir.join("initial.csv"), &["x", "y", "density", "internal_energy", "mass"]);
    let last = read(&dir.join("pysph_final.csv"), &["x", "y", "density"]);
    let x: Vec<[f64; 2]> = last.iter().map(|r| [r[0], r[1]]).collect();
    let rho: Vec<f64> = last.iter().map(|r| r[2]).collect();
    println!("PySPH 1.0b2 (its mpm scheme): {:?}", measure(&x, &rho));
    for (name, given, o) in [
        ("sph, the recommended multi-D gas numerics", Some(&ic[..]), &[][..]),
        (
            "sph, the same with the Morris-Monaghan switch",
            Some(&ic[..]),
            &["viscosity.switch=morris-monaghan"][..],
        ),
        ("sph, cases/sedov_2d.toml as shipped (its own particles)", None, &[][..]),
        (
            "sph, the smooth-flow kernel (Wendland C4 at 2.5 dx, alpha fixed), PySPH's particles",
            Some(&ic[..]),
            &["simulation.kernel=wendland-c4", "simulation.smoothing_length_factor=2.5"][..],
        ),
        (
            "sph, the smooth-flow numerics (Wendland C4 at 2.5 dx, the switch), PySPH's particles",
            Some(&ic[..]),
            &[
                "simulation.kernel=wendland-c4",
                "simulation.smoothing_length_factor=2.5",
                "viscosity.switch=morris-monaghan",
            ][..],
        ),
    ] {
        let (m, seconds, drift, steps) = sph_on(given, o);
        println!("{name}: {m:?}, energy {drift:+.2e}, {steps} steps, {seconds:.1} s");
    }
}

#[test]
#[ignore = "a study: needs PySPH's run (scripts/compare_pysph.py)"]
fn noh_2d_against_pysph_on_its_own_example() {
    let (t, dx) = (0.6, 0.02);
    let exact = Noh { dimension: 2, gamma: GAMMA, density: 1.0, speed: 1.0 };
    let rows = read(&folder("noh").join("pysph_final.csv"), &["x0", "y0", "x", "y", "density"]);
    let inside = |x: f64| x.abs() < 1.0 - 3.0 * dx;
    let pysph = rows.iter().filter(|r| inside(r[0]) && inside(r[1])).map(|r| (r[2].hypot(r[3]), r[4]));
    println!("PySPH 1.0b2 (its crksph scheme): {:?}", implosion::measure(&exact, t, dx, pysph));
    let path = format!("{}/cases/noh_2d.toml", env!("CARGO_MANIFEST_DIR"));
    let text = std::fs::read_to_string(path).expect("cases/noh_2d.toml");
    let case = Case::from_toml_str(&text, &[format!("simulation.spacing={dx}")]).expect("valid");
    let clock = std::time::Instant::now();
    let mut solver = scene::build(&case).expect("build");
    let start = solver.state();
    let interior: Vec<bool> =
        start.position().chunks(2).map(|x| x[0] < 1.0 - 3.0 * dx && x[1] < 1.0 - 3.0 * dx).collect();
    let e0 = solver.diagnostics().total_energy();
    solver.advance_to(t).expect("stable");
    let seconds = clock.elapsed().as_secs_f64();
    let e1 = solver.diagnostics().total_energy();
    let state = solver.state();
    let (x, rho) = (state.position(), state.density());
    let sph = (0..state.active).filter(|&i| interior[i]).map(|i| (x[2 * i].hypot(x[2 * i + 1]), rho[i]));
    let m = implosion::measure(&exact, t, dx, sph);
    println!(
        "sph, cases/noh_2d.toml at dx = {dx}: {m:?}, energy {:+.2e}, {} steps, {seconds:.1} s",
        e1 / e0 - 1.0,
        solver.steps()
    );
}
