//! `sph scaling` as a user meets it: a tiny sweep of the block impact (two sizes, one and two
//! threads, three steps) writes its CSV and its section of the performance page, leaving the rest
//! of the page alone; the particle counts meet their targets; a 1D case with wall particles works
//! too; bad input exits with code 2 before anything is written. No timing is asserted (STYLE.md
//! rule 9): only that the figures are there and consistent with each other.

use std::collections::HashMap;

mod common;
use common::{sph, stderr};

/// The CSV as rows of named cells (no cell holds a comma).
fn csv_rows(text: &str) -> Vec<HashMap<String, String>> {
    let mut lines = text.lines();
    let header: Vec<String> = lines.next().expect("a header").split(',').map(String::from).collect();
    lines.map(|l| header.iter().cloned().zip(l.split(',').map(String::from)).collect()).collect()
}

fn number(row: &HashMap<String, String>, key: &str) -> f64 {
    row[key].parse().unwrap_or_else(|e| panic!("{key} = `{}`: {e}", row[key]))
}

#[test]
fn block_sweep_writes_the_csv_and_its_page_section_only() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("perf");
    let page = dir.path().join("perf.md");
    let before = "# Performance\n\n<!-- convergence:begin -->\nsomeone else's\n<!-- convergence:end -->\n\n## Scaling\n\n";
    let after = "\n\n## Speed targets\n\nHand-written.\n";
    std::fs::write(
        &page,
        format!("{before}<!-- scaling:begin -->\nstale table\n<!-- scaling:end -->{after}"),
    )
    .unwrap();

    let o = sph(&[
        "scaling",
        "cases/block.toml",
        "--particles",
        "1000,4000",
        "--threads",
        "1,2",
        "--steps",
        "3",
        "--min-seconds",
        "0",
        "--output",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stderr(&o).lines().filter(|l| l.starts_with("N = ")).count(), 4, "{}", stderr(&o));

    let rows = csv_rows(&std::fs::read_to_string(out.join("scaling.csv")).expect("scaling.csv"));
    assert_eq!(rows.len(), 4, "{rows:?}");
    for (row, (target, threads)) in rows.iter().zip([(1000, 1), (1000, 2), (4000, 1), (4000, 2)]) {
        assert_eq!(number(row, "target_particles"), target as f64);
        assert_eq!(number(row, "threads"), threads as f64);
        let n = number(row, "particles");
        assert!((n / target as f64 - 1.0).abs() < 0.05, "{n} particles for a target of {target}");
        assert_eq!(number(row, "evolving_particles"), n, "the block has no boundary particles");
        // Two blocks of 1.0 x 0.4 at spacing dx: 0.8 / dx^2 particles.
        let dx = number(row, "spacing");
        assert!((0.8 / (dx * dx) / n - 1.0).abs() < 0.05, "spacing {dx} for {n} particles");
        assert!((dx / number(row, "spacing_scale") - 0.02).abs() < 1e-12, "the case's 0.02, scaled");
        let neighbours = number(row, "neighbours_per_particle");
        assert!(neighbours > 15.0 && neighbours < 35.0, "support 2.6 dx and a skin: {neighbours}");
        assert_eq!(number(row, "warmup_steps"), 2.0);
        assert_eq!(number(row, "steps"), 3.0);
        assert_eq!(number(row, "repeats"), 1.0, "--min-seconds 0: one repeat");
        let (seconds, throughput) = (number(row, "seconds"), number(row, "particle_steps_per_second"));
        assert!(seconds > 0.0 && throughput > 0.0);
        assert!((throughput * seconds / (3.0 * n) - 1.0).abs() < 1e-3, "particles x steps / seconds");
        assert!((number(row, "ns_per_particle_step") * throughput / 1e9 - 1.0).abs() < 1e-3);
        assert!((number(row, "seconds_per_step") * 3.0 / seconds - 1.0).abs() < 1e-3);
        let (peak, baseline) = (number(row, "peak_rss_kib"), number(row, "baseline_rss_kib"));
        assert!(baseline > 0.0 && peak >= baseline, "VmHWM {baseline} -> {peak}");
        assert!((number(row, "peak_bytes_per_particle") - (peak - baseline) * 1024.0 / n).abs() < 0.1);
        assert_eq!(row["status"], "completed");
    }
    assert_eq!(rows[0]["speedup"], "1.000", "1 thread against itself");
    let speedup = number(&rows[1], "speedup");
    let ratio = number(&rows[1], "particle_steps_per_second") / number(&rows[0], "particle_steps_per_second");
    assert!((speedup - ratio).abs() < 1e-3, "speed-up {speedup} = throughput ratio {ratio}");

    let text = std::fs::read_to_string(&page).unwrap();
    assert!(text.starts_with(before) && text.ends_with(after), "text outside the markers changed:\n{text}");
    assert!(!text.contains("stale table"));
    let (b, e) = (text.find("<!-- scaling:begin -->").unwrap(), text.find("<!-- scaling:end -->").unwrap());
    let section = &text[b..e];
    assert!(
        section.contains("sph scaling cases/block.toml --particles 1000,4000 --threads 1,2 --steps 3"),
        "the command line:\n{section}"
    );
    assert!(section.contains("](perf/scaling.csv)"), "a link to the data");
    let table: Vec<&str> =
        section.lines().filter(|l| l.starts_with("| ") && !l.starts_with("| particles")).collect();
    assert_eq!(table.len(), 4, "a table row per measurement:\n{section}");
    assert!(section.contains("Speed-up over 1 thread"), "findings");
}

#[test]
fn a_1d_case_with_wall_particles_and_a_new_page() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("performance");
    let o = sph(&[
        "scaling",
        "cases/sod.toml",
        "--particles",
        "2000",
        "--threads",
        "1",
        "--steps",
        "2",
        "--min-seconds",
        "0",
        "--output",
        out.to_str().unwrap(),
        "--quiet",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).is_empty(), "--quiet: {}", stderr(&o));
    let rows = csv_rows(&std::fs::read_to_string(out.join("scaling.csv")).unwrap());
    assert_eq!(rows.len(), 1);
    let (n, evolving) = (number(&rows[0], "particles"), number(&rows[0], "evolving_particles"));
    assert!((n / 2000.0 - 1.0).abs() < 0.01, "{n}");
    assert!((evolving / n - 10.0 / 11.0).abs() < 0.01, "walls are a tenth of the tube: {evolving} of {n}");
    assert_eq!(rows[0]["speedup"], "1.000");
    let text = std::fs::read_to_string(dir.path().join("performance.md")).unwrap();
    assert!(text.contains("## Scaling\n\n<!-- scaling:begin -->"), "{text}");
    assert!(text.trim_end().ends_with("<!-- scaling:end -->"), "{text}");
}

#[test]
fn bad_input_is_refused_before_anything_is_written() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("perf");
    let o = out.to_str().unwrap();
    let broken_page = dir.path().join("broken.md");
    std::fs::write(&broken_page, "<!-- scaling:end --> <!-- scaling:begin -->").unwrap();
    let broken = dir.path().join("broken");
    for (args, says) in [
        (vec!["scaling", "cases/block.toml", "--particles", "0", "--output", o], "--particles"),
        (vec!["scaling", "cases/block.toml", "--threads", "0", "--output", o], "--threads"),
        (vec!["scaling", "cases/block.toml", "--steps", "0", "--output", o], "--steps"),
        (vec!["scaling", "cases/no_such_case.toml", "--output", o], "cannot read the case"),
        (
            vec!["scaling", "cases/block.toml", "--set", "simulation.spacing=-1", "--output", o],
            "simulation.spacing",
        ),
        (vec!["scaling", "cases/block.toml", "--output", broken.to_str().unwrap()], "markers"),
    ] {
        let r = sph(&args);
        assert_eq!(r.status.code(), Some(2), "{args:?}: {}", stderr(&r));
        assert!(stderr(&r).contains(says), "{args:?} should say `{says}`: {}", stderr(&r));
    }
    assert!(!out.exists() && !broken.exists(), "nothing written");
    assert_eq!(std::fs::read_to_string(&broken_page).unwrap(), "<!-- scaling:end --> <!-- scaling:begin -->");
}

#[test]
fn the_hidden_probe_measures_one_configuration() {
    let o = sph(&[
        "scaling",
        "cases/block.toml",
        "--probe",
        "1",
        "--threads",
        "1",
        "--steps",
        "2",
        "--min-seconds",
        "0",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    let line = String::from_utf8_lossy(&o.stdout);
    assert!(line.starts_with("sph-scaling-probe particles=2000 evolving=2000 "), "{line}");
    assert!(
        line.contains(" steps=2 ") && line.contains(" repeats=1 ") && line.contains(" unstable_at=-"),
        "{line}"
    );
}
