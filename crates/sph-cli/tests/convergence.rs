//! `sph convergence` as a user meets it: a small Sod sweep writes its CSV, its SVG plot and its
//! section of the performance page (leaving the rest of the page alone), errors fall with
//! resolution, and cases without an exact solution or with bad names are refused with exit code 2
//! before anything is written.

use std::path::Path;
use std::process::{Command, Output};

mod common;
use common::{balanced, repo, sph, stderr};

/// The small sweep of the tests, into `out`.
fn small_sweep(out: &Path) -> Output {
    sph(&[
        "convergence",
        "cases/sod.toml",
        "--resolutions",
        "100,200",
        "--formulations",
        "conventional",
        "--kernels",
        "cubic-spline",
        "--output",
        out.to_str().unwrap(),
    ])
}

/// The CSV as rows of named cells.
fn csv_rows(text: &str) -> Vec<std::collections::HashMap<String, String>> {
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().expect("a header").split(',').map(String::from).collect();
    lines
        .map(|l| {
            // The last column (failure_reason) is quoted and may hold commas: split it off first.
            let (cells, reason) = l.split_once(",\"").unwrap_or((l, ""));
            let mut row: std::collections::HashMap<String, String> =
                header.iter().cloned().zip(cells.split(',').map(String::from)).collect();
            row.insert("failure_reason".into(), reason.trim_end_matches('"').to_string());
            row
        })
        .collect()
}

#[test]
fn sod_sweep_writes_the_csv_the_plot_and_its_page_section_only() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("perf");
    let page = dir.path().join("perf.md");
    let before = "# Performance\n\nWritten by someone else.\n\n";
    let after = "\n\n## Scaling\n\nAlso someone else's: 42 particle-steps.\n";
    std::fs::write(
        &page,
        format!("{before}<!-- convergence:begin -->\nstale table\n<!-- convergence:end -->{after}"),
    )
    .unwrap();

    let o = small_sweep(&out);
    assert!(o.status.success(), "{}", stderr(&o));
    let progress = stderr(&o);
    assert_eq!(progress.lines().filter(|l| l.starts_with('[')).count(), 2, "one line per run: {progress}");

    let rows = csv_rows(&std::fs::read_to_string(out.join("convergence.csv")).expect("convergence.csv"));
    assert_eq!(rows.len(), 2, "{rows:?}");
    for (row, n) in rows.iter().zip(["100", "200"]) {
        assert_eq!(row["formulation"], "conventional");
        assert_eq!(row["kernel"], "cubic-spline");
        assert_eq!(row["resolution"], n);
        assert_eq!(row["particles"], n, "N particles in the unit tube");
        assert_eq!(row["status"], "completed");
        assert!(row["steps"].parse::<u64>().unwrap() > 10);
        assert!(row["wall_seconds"].parse::<f64>().unwrap() > 0.0);
    }
    let rho = |r: &std::collections::HashMap<String, String>| r["l1_density"].parse::<f64>().unwrap();
    let (coarse, fine) = (rho(&rows[0]), rho(&rows[1]));
    assert!(coarse > 0.0 && coarse < 0.05, "L1 rho at N = 100: {coarse}");
    assert!(fine < 0.8 * coarse, "L1 rho must fall with resolution: {coarse} at 100, {fine} at 200");
    for key in ["l1_velocity", "l1_pressure"] {
        assert!(rows[1][key].parse::<f64>().unwrap() < rows[0][key].parse::<f64>().unwrap(), "{key}");
    }
    assert_eq!(rows[0]["order_density"], "", "no order for the coarsest run");
    let order: f64 = rows[1]["order_density"].parse().unwrap();
    assert!((order - (coarse / fine).log2()).abs() < 1e-12, "order {order}");

    let svg = std::fs::read_to_string(out.join("convergence.svg")).expect("convergence.svg");
    assert!(svg.starts_with("<svg"), "{}", &svg[..svg.len().min(80)]);
    assert!(svg.contains("<polyline"), "a polyline per series");
    assert!(svg.contains("conventional, cubic-spline"), "a legend entry");
    balanced(&svg).unwrap_or_else(|e| panic!("malformed SVG: {e}"));

    let text = std::fs::read_to_string(&page).unwrap();
    assert!(text.starts_with(before) && text.ends_with(after), "text outside the markers changed:\n{text}");
    assert!(!text.contains("stale table"));
    let (b, e) =
        (text.find("<!-- convergence:begin -->").unwrap(), text.find("<!-- convergence:end -->").unwrap());
    let section = &text[b..e];
    assert!(section.contains("sph convergence cases/sod.toml --resolutions 100,200"), "the command line");
    assert!(section.contains("| conventional | cubic-spline | 100 |"), "the table");
    assert!(section.contains("| conventional | cubic-spline | 200 |"), "the table");
    assert!(section.contains("](perf/convergence.svg)"), "the picture");
    assert!(section.contains("### Findings"));
}

#[test]
fn a_new_page_gets_the_markers_and_the_other_sections_headings() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("performance");
    let o = small_sweep(&out);
    assert!(o.status.success(), "{}", stderr(&o));
    let text = std::fs::read_to_string(dir.path().join("performance.md")).expect("the page");
    let end = text.find("<!-- convergence:end -->").expect("end marker");
    assert!(text.find("<!-- convergence:begin -->").expect("begin marker") < end);
    for heading in ["## Scaling", "## Speed targets", "## Where the time goes"] {
        assert!(text[end..].contains(heading), "{heading} outside the markers:\n{text}");
    }
}

#[test]
fn a_case_without_an_exact_solution_is_refused_with_exit_2() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("perf");
    let o =
        sph(&["convergence", "cases/block.toml", "--resolutions", "100", "--output", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("not a 1D Riemann problem") && e.contains("simulation.dimension"), "{e}");
    assert!(!out.exists() && !dir.path().join("perf.md").exists(), "nothing is written");
}

#[test]
fn bad_names_and_broken_markers_are_refused_before_anything_runs() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("perf");
    let o = sph(&[
        "convergence",
        "cases/sod.toml",
        "--formulations",
        "moving-frame",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("moving-frame-form2"), "the message lists the names: {}", stderr(&o));
    assert!(!out.exists());

    let page = dir.path().join("perf.md");
    let broken = "# Page\n<!-- convergence:end -->\n<!-- convergence:begin -->\n";
    std::fs::write(&page, broken).unwrap();
    let o = small_sweep(&out);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("convergence:begin"), "{}", stderr(&o));
    assert_eq!(std::fs::read_to_string(&page).unwrap(), broken);
    assert!(!out.exists());
}

/// Without `--output` the sweep writes into `out/convergence/` and `out/convergence.md` of the
/// working directory, never into the repository's docs; `--docs` (docs/performance) and
/// `--output` together are refused.
#[test]
fn the_default_output_is_out_convergence_and_docs_is_explicit() {
    let dir = tempfile::tempdir().expect("tempdir");
    let case = repo().join("cases/sod.toml");
    let o = Command::new(env!("CARGO_BIN_EXE_sph"))
        .args(["convergence", case.to_str().unwrap(), "--resolutions", "100", "--formulations"])
        .args(["conventional", "--kernels", "cubic-spline", "--quiet"])
        .current_dir(dir.path())
        .output()
        .expect("run sph");
    assert!(o.status.success(), "{}", stderr(&o));
    for file in ["out/convergence/convergence.csv", "out/convergence/convergence.svg", "out/convergence.md"] {
        assert!(dir.path().join(file).exists(), "{file}");
    }
    assert!(!dir.path().join("docs").exists());
    let page = std::fs::read_to_string(dir.path().join("out/convergence.md")).unwrap();
    assert!(page.contains("](convergence/convergence.svg)"), "the picture, relative to the page");

    let o = sph(&["convergence", "cases/sod.toml", "--docs", "--output", "elsewhere"]);
    assert_eq!(o.status.code(), Some(2), "{}", stderr(&o));
    assert!(stderr(&o).contains("--docs") && stderr(&o).contains("--output"), "{}", stderr(&o));
}
