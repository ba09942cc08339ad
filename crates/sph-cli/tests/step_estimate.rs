//! Issue 38, item 3: `sph check`'s step estimate within a factor 1.5 of the steps a run takes,
//! on every shipped case. Before, it divided the end time by the first step (the initial sound
//! speed alone) and was off by up to 5.6x (sod 24 against 72, toro_3 150 against 835); it now
//! takes the step behind the strongest wave the initial states make (docs/performance.md, "What
//! a case costs before it runs", has the shipped cases at full size).
//!
//! Each case runs CI-sized (the whole test in under a minute on 2 cores): the large ones at a
//! coarser spacing or to an earlier end time, the estimate being asked of the same settings. A
//! coarser spacing scales the steps as the spacing, an earlier end time as the time (a blast's
//! as its power 2 / (D + 2)): what the estimate models. The bound is the issue's: within 1.5
//! either way, a person can plan a run by it.

mod common;

use common::{repo, sph, stderr};

/// The settings each shipped case is checked and run at (none: as shipped).
fn ci_sized(name: &str) -> &'static [&'static str] {
    match name {
        "stability_plate" => &["simulation.end_time=70"],
        // The blasts keep their spacing (their hot body is two spacings wide) and end earlier.
        "sedov_2d" | "sedov_3d" => &["simulation.end_time=0.01"],
        "taylor_bar" | "taylor_bar_jc" | "taylor_bar_quarter" => {
            &["simulation.spacing=0.08", "simulation.end_time=10"]
        }
        "impact3d" => &["simulation.spacing=0.15", "simulation.end_time=2"],
        "sphere_plate" => &["simulation.spacing=0.1", "simulation.end_time=3"],
        "spall_plate_2d" => &["simulation.spacing=0.01"],
        // The implosions at their CI sizes (tests/validation_noh.rs).
        "noh_2d" => &["simulation.spacing=0.02"],
        "noh_3d" => &["simulation.spacing=0.0625"],
        _ => &[],
    }
}

/// The whole number in `text` before `what` (`about 1,234 steps`).
fn number_before(text: &str, what: &str) -> Option<u64> {
    let at = text.find(what)?;
    let word = text[..at].split_whitespace().last()?;
    word.replace(',', "").parse().ok()
}

#[test]
fn the_step_estimate_is_within_a_factor_one_and_a_half_on_every_shipped_case() {
    let mut cases: Vec<_> = std::fs::read_dir(repo().join("cases"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    cases.sort();
    assert!(cases.len() >= 20, "{cases:?}");
    let mut report = Vec::new();
    for case in &cases {
        let name = case.file_stem().unwrap().to_str().unwrap();
        let path = case.to_str().unwrap();
        let mut sets = Vec::new();
        for s in ci_sized(name) {
            sets.extend(["--set", *s]);
        }
        let check = sph(&[&["check", path][..], &sets].concat());
        assert!(check.status.success(), "{name}: {}", stderr(&check));
        let text = String::from_utf8_lossy(&check.stdout).into_owned();
        let estimate = number_before(&text, " steps to end_time")
            .or_else(|| number_before(&text, " step to end_time"))
            .unwrap_or_else(|| panic!("{name}: {text}"));
        let dir = tempfile::tempdir().unwrap();
        let run = sph(&[
            &[path, "-o", dir.path().to_str().unwrap(), "--set", "output.restart=\"on-interrupt\""][..],
            &sets,
        ]
        .concat());
        assert!(run.status.success(), "{name}: {}", stderr(&run));
        let summary = String::from_utf8_lossy(&run.stdout).into_owned();
        let first = summary.lines().next().unwrap_or_default();
        let steps = number_before(first, " steps,").or_else(|| number_before(first, " step,"));
        let steps = steps.unwrap_or_else(|| panic!("{name}: {summary}"));
        let ratio = estimate as f64 / steps as f64;
        report.push(format!("{name:24} estimate {estimate:>6} run {steps:>6} ratio {ratio:.2}"));
        assert!((1.0 / 1.5..=1.5).contains(&ratio), "{name} {sets:?}: {}", report.join("\n"));
    }
    println!("{}", report.join("\n"));
}
