//! `sph solid-convergence` as a user meets it: a small sweep (the free plate at two spacings, the
//! coarsest Taylor bar) writes its CSV, its two pictures and its section of the page; the
//! plate's period error falls with the spacing; bad options are refused with exit code 2 before
//! anything is written.

mod common;
use common::{balanced, sph, stderr};

/// The CSV as rows of named cells (no cell of a completed run holds a comma).
fn csv_rows(text: &str) -> Vec<std::collections::HashMap<String, String>> {
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().expect("a header").split(',').map(String::from).collect();
    lines.map(|l| header.iter().cloned().zip(l.split(',').map(String::from)).collect()).collect()
}

#[test]
fn a_small_sweep_converges_on_the_plate_and_writes_its_outputs() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("solids");
    let o = sph(&[
        "solid-convergence",
        "--plate-spacings",
        "0.04,0.02",
        "--taylor-spacings",
        "0.08",
        "--formulations",
        "total-lagrangian",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let rows = csv_rows(&std::fs::read_to_string(out.join("solid_convergence.csv")).expect("the CSV"));
    assert_eq!(rows.len(), 3, "{rows:?}");
    assert!(rows.iter().all(|r| r["status"] == "completed"), "{rows:?}");
    let cell = |k: usize, c: &str| rows[k][c].parse::<f64>().unwrap_or_else(|_| panic!("{c}: {:?}", rows[k]));
    // The free plate, coarse to fine: measured 16.4% and 3.5% (docs/stability.md, section 7, has
    // 3.5% at dx 0.02). Refining by 2 must at least halve the error.
    let (coarse, fine) = (cell(0, "period_error"), cell(1, "period_error"));
    assert!(fine < 0.5 * coarse && fine < 0.05, "period errors {coarse} -> {fine}");
    // The coarsest bar (8 particles across): measured 21.97 mm and 7.03 mm, as
    // tests/validation_moving_frame_3d.rs pins; within 3% and 2.5% of the finite-element values.
    assert!(cell(2, "length_error") < 0.03 && cell(2, "face_radius_error") < 0.025, "{:?}", rows[2]);
    // A gap is at least the cubic lattice's cell-centre distance, sqrt(3)/2 dx.
    assert!(cell(2, "largest_gap") > 0.8, "{:?}", rows[2]);
    for svg in ["solid_convergence.svg", "taylor_foot.svg"] {
        let text = std::fs::read_to_string(out.join(svg)).expect(svg);
        balanced(&text).unwrap_or_else(|e| panic!("{svg} is malformed: {e}"));
    }
    let page = std::fs::read_to_string(dir.path().join("solids.md")).expect("the page");
    assert!(page.contains("<!-- solid-convergence:begin -->") && page.contains("](solids/taylor_foot.svg)"));
    assert!(page.contains("| free plate | total-Lagrangian | 0.02 |"), "{page}");
}

#[test]
fn bad_options_are_refused_before_anything_runs() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("solids");
    for (args, names) in [
        (vec!["--plate-spacings", "0"], "--plate-spacings"),
        (vec!["--taylor-spacings", "fine"], "--taylor-spacings"),
        (vec!["--formulations", "sph"], "--formulations"),
        (vec!["--plate", "cases/none.toml"], "cases/none.toml"),
        (vec!["--set", "simulation.courant=-1"], "simulation.courant"),
    ] {
        let mut all = vec!["solid-convergence", "--output", out.to_str().unwrap()];
        all.extend(args.iter().copied());
        let o = sph(&all);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", stderr(&o));
        assert!(stderr(&o).contains(names), "{args:?}: {}", stderr(&o));
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
}
