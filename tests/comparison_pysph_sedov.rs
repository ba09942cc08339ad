//! PySPH 1.0b2's own 2D Sedov blast (`pysph.examples.gas_dynamics.sedov`: 10,816 particles on a
//! lattice of spacing 0.01, gamma 5/3, unit energy spread over the 61 central particles, t = 0.1)
//! against `sph` on the same particles, measured the same way against the similarity solution
//! (`sph_core::exact::sedov`): the shock radius (the peak of the density binned by radius in bins
//! of half a spacing), that peak, and the binned density's mean absolute error over the bins
//! within 1.2 shock radii (where the exact density is known and the gas has moved).
//!
//! A study, not a CI test (it needs PySPH's run): `scripts/compare_pysph_sedov.py` runs PySPH,
//! converts its initial and final particles to CSV and runs this with
//! `PYSPH_SEDOV_DIR=out/pysph_sedov cargo test --release --test comparison_pysph_sedov --
//! --ignored --nocapture`; docs/performance.md, "Multi-D gas against PySPH", has the numbers.

use sph_core::case::{Case, Shape};
use sph_core::exact::sedov::{Geometry, Sedov};
use sph_core::particle_table::ParticleTable;
use sph_core::scene::{self, Initial};

const GAMMA: f64 = 5.0 / 3.0;
const DX: f64 = 0.01;
const END: f64 = 0.1;

/// `(x, y, density, internal energy or 0)` rows of a CSV with a header naming them.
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

/// What a blast measured: the shock radius's relative error, the binned peak, the binned
/// density's mean absolute error within 1.2 R.
#[derive(Debug)]
#[allow(dead_code)] // printed
struct Measured {
    radius_error: f64,
    peak: f64,
    l1_density: f64,
}

fn measure(x: &[[f64; 2]], rho: &[f64]) -> Measured {
    let exact = Sedov::new(Geometry::of_dimension(2).expect("2D"), GAMMA, 1.0, 1.0).expect("exact");
    let shock = exact.shock_radius(END);
    let width = 0.5 * DX;
    let bins = (1.2 * shock / width).ceil() as usize;
    let (mut sum, mut count) = (vec![0.0; bins], vec![0usize; bins]);
    for (p, r) in x.iter().zip(rho) {
        let k = (p[0].hypot(p[1]) / width) as usize;
        if k < bins {
            sum[k] += r;
            count[k] += 1;
        }
    }
    let binned: Vec<(f64, f64)> = (0..bins)
        .filter(|&k| count[k] > 0)
        .map(|k| ((k as f64 + 0.5) * width, sum[k] / count[k] as f64))
        .collect();
    let (r_peak, peak) = binned.iter().fold((0.0, 0.0), |b, &(r, d)| if d > b.1 { (r, d) } else { b });
    let l1 = binned.iter().map(|&(r, d)| (d - exact.sample(r, END).density).abs()).sum::<f64>()
        / binned.len() as f64;
    Measured { radius_error: r_peak / shock - 1.0, peak, l1_density: l1 }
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
    (measure(&x, state.density()), seconds, e1 / e0 - 1.0, solver.steps())
}

#[test]
#[ignore = "a study: needs PySPH's run (scripts/compare_pysph_sedov.py)"]
fn sedov_2d_against_pysph_on_its_own_example() {
    let dir = std::path::PathBuf::from(std::env::var("PYSPH_SEDOV_DIR").expect("PYSPH_SEDOV_DIR"));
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
    ] {
        let (m, seconds, drift, steps) = sph_on(given, o);
        println!("{name}: {m:?}, energy {drift:+.2e}, {steps} steps, {seconds:.1} s");
    }
}
