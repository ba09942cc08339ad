//! Issue 38, item 1: the memory a case will take is estimated before anything is allocated
//! (`sph check` builds no particle), shown by `sph check` and `sph run`, and a case that needs
//! more than the process may take is refused with exit code 2 naming the key to change, where
//! before it aborted in the allocator (exit 134).

mod common;

use std::process::Command;

use common::{sph, stderr};

/// Bytes from `format::bytes`' `265 MiB`, `1.5 KiB`, `512 B`.
fn bytes(text: &str) -> f64 {
    let mut words = text.split_whitespace();
    let number: f64 = words.next().and_then(|w| w.parse().ok()).unwrap_or_else(|| panic!("{text}"));
    let scale = match words.next() {
        Some("B") => 1.0,
        Some("KiB") => 1024.0,
        Some("MiB") => 1024.0 * 1024.0,
        Some("GiB") => 1024.0 * 1024.0 * 1024.0,
        other => panic!("no unit in {text:?}: {other:?}"),
    };
    number * scale
}

/// The estimate against the peak resident set of small runs in 1D, 2D and 3D, gas and solid:
/// within a factor 1.5 either way. The estimate exists to tell a case that fits from one that
/// cannot by far (a case 5x too fine needs 25x to 125x the memory), and the peak depends on
/// where the neighbour list's vector happened to double; 1.5 holds on these and on the table in
/// docs/performance.md.
#[test]
fn the_estimate_is_near_the_peak_memory_of_a_run() {
    let runs: [(&str, &[&str]); 4] = [
        ("cases/sod.toml", &["simulation.spacing=2e-5"]),
        ("cases/block.toml", &["simulation.spacing=0.004"]),
        ("cases/sedov_3d.toml", &["simulation.spacing=0.025", "bodies.0.internal_energy=1"]),
        ("cases/taylor_bar_quarter.toml", &[]),
    ];
    for (case, sets) in runs {
        let dir = tempfile::tempdir().unwrap();
        let mut args = vec![case, "-o", dir.path().to_str().unwrap(), "--set", "simulation.max_steps=3"];
        for s in sets {
            args.extend(["--set", s]);
        }
        let o = sph(&args);
        assert!(o.status.success(), "{case}: {}", stderr(&o));
        let out = String::from_utf8_lossy(&o.stdout);
        let line =
            out.lines().find(|l| l.trim_start().starts_with("memory")).unwrap_or_else(|| panic!("{out}"));
        // `  memory    52.1 MiB at its peak (VmHWM), estimated 48.0 MiB before the run`
        let peak = bytes(line.trim_start()["memory".len()..].split(" at its peak").next().unwrap().trim());
        let estimate = bytes(line.split("estimated ").nth(1).unwrap().split(" before").next().unwrap());
        let ratio = estimate / peak;
        assert!((1.0 / 1.5..=1.5).contains(&ratio), "{case} {sets:?}: estimate over peak {ratio:.2}: {line}");
        // `sph run` said it before stepping, and `sph check` says the same.
        assert!(stderr(&o).contains("memory: about"), "{}", stderr(&o));
        let mut check = vec!["check", case];
        for s in sets {
            check.extend(["--set", s]);
        }
        let text = String::from_utf8_lossy(&sph(&check).stdout).into_owned();
        let said = text.lines().skip_while(|l| *l != "# memory").nth(1).unwrap_or_else(|| panic!("{text}"));
        let said = bytes(said.trim_start_matches("about ").split(" (").next().unwrap());
        assert!((said - estimate).abs() <= 0.01 * estimate, "check {said} against run {estimate}");
    }
}

/// `--memory-limit`: a case estimated above it exits 2 before anything is allocated or written,
/// naming the spacing that sets its largest body (the case's, or the body's own) and the
/// spacing that would fit.
#[test]
fn a_case_above_the_memory_limit_is_refused_naming_the_key() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let o_ = out.to_str().unwrap();
    let fine = ["--memory-limit", "100M", "--set", "simulation.spacing=1e-6"];
    for args in [
        [&["check", "cases/sod.toml"][..], &fine].concat(),
        [&["run", "cases/sod.toml", "-o", o_][..], &fine].concat(),
    ] {
        let o = sph(&args);
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {e}");
        assert!(e.contains("`--set simulation.spacing=1e-6`") && e.contains("`simulation.spacing`"), "{e}");
        assert!(e.contains("would fit") && e.contains("--memory-limit"), "{e}");
        assert!(!out.exists(), "{args:?} wrote {}", out.display());
    }
    // The key in the file: its line. Below what the process itself takes, no spacing fits.
    let o = sph(&["check", "cases/sod.toml", "--memory-limit", "1M"]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("`simulation.spacing`: (line 13)") && e.contains("the process itself takes"), "{e}");
    let o = sph(&["check", "cases/sod.toml", "--memory-limit", "100M", "--set", "bodies.0.spacing=1e-7"]);
    let e = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{e}");
    assert!(e.contains("`bodies[0].spacing`") && e.contains("the largest body is `left`"), "{e}");
    assert!(e.contains("`--set bodies.0.spacing=1e-7`"), "{e}");
    // Above the limit's own size passes.
    assert!(sph(&["check", "cases/sod.toml", "--memory-limit", "1G"]).status.success());
    let o = sph(&["check", "cases/sod.toml", "--memory-limit", "lots"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("such as 4G or 500M"), "{}", stderr(&o));
}

/// The issue's two aborts: under `ulimit -v 6000000` (about 5.7 GiB of address space) the 3D
/// sphere on a plate at a spacing of 0.005 and the 1D Sod tube at 1e-8 ended in `memory
/// allocation of 1610612736 bytes failed` (exit 134). They now exit 2 with the key, before any
/// allocation, for `check` and `run` alike.
#[test]
fn the_issues_aborts_are_clear_refusals() {
    let sph = env!("CARGO_BIN_EXE_sph");
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    for (command, case, spacing) in [
        ("check", "cases/sphere_plate.toml", "0.005"),
        ("check", "cases/sod.toml", "1e-8"),
        ("run", "cases/sod.toml", "1e-8"),
    ] {
        let script = format!(
            "ulimit -v 6000000 && exec {sph} {command} {case} --set simulation.spacing={spacing} -o {}",
            out.display()
        );
        let script =
            if command == "check" { script.split(" -o ").next().unwrap().to_string() } else { script };
        let o = Command::new("sh").arg("-c").arg(&script).current_dir(common::repo()).output().unwrap();
        let e = stderr(&o);
        assert_eq!(o.status.code(), Some(2), "{script}: {e}");
        assert!(
            e.contains(&format!("`--set simulation.spacing={spacing}`")) && e.contains("ulimit -v"),
            "{e}"
        );
        assert!(!out.exists());
    }
}
