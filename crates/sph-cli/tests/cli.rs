//! The `sph` binary as a user meets it: running the repository's cases, switching the
//! formulation with `--set`, and the exit code 2 with a message naming the key for bad input,
//! with nothing written.

use std::path::{Path, PathBuf};
use std::process::Command;

use sph_io::snapshot::{read_snapshot, OwnedData};

mod common;
use common::{repo, sph, stderr};

#[test]
fn sod_case_writes_snapshots_history_and_index() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("sod");
    let o = sph(&["cases/sod.toml", "--output", out.to_str().unwrap(), "--quiet"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let mut snapshots: Vec<PathBuf> = std::fs::read_dir(&out)
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "h5"))
        .collect();
    snapshots.sort();
    assert_eq!(snapshots.len(), 3, "t = 0, 0.1 and 0.2: {snapshots:?}");
    let (header, fields) = read_snapshot(snapshots.last().unwrap()).expect("read");
    assert_eq!(header.time, 0.2);
    assert_eq!(header.dimension, 1);
    assert_eq!(header.formulation, "conventional");
    assert_eq!(header.kernel, "cubic-spline");
    let names: Vec<&str> = fields.iter().map(|f| f.name.as_str()).collect();
    for want in
        ["position", "velocity", "density", "pressure", "mass", "smoothing_length", "body", "internal_energy"]
    {
        assert!(names.contains(&want), "missing {want}: {names:?}");
    }
    let density = fields.iter().find(|f| f.name == "density").unwrap();
    assert_eq!(density.shape, vec![110]);
    let OwnedData::Real(rho) = &density.data else { panic!("density is real") };
    assert!(rho.iter().all(|&r| r > 0.1 && r < 1.1));

    let history = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let mut lines = history.lines();
    let columns: Vec<&str> = lines.next().unwrap().split(',').collect();
    for want in ["time", "step", "kinetic_energy", "internal_energy", "total_energy", "momentum_x"] {
        assert!(columns.contains(&want), "history.csv lacks {want}: {columns:?}");
    }
    assert_eq!(lines.count(), 3);
    assert!(out.join("sod.xdmf").exists());
    assert!(out.join("run.toml").exists());
}

#[test]
fn set_switches_the_formulation() {
    for f in ["conventional", "moving-frame-form1"] {
        let dir = tempfile::tempdir().expect("tempdir");
        let set = format!("simulation.formulation={f}");
        let o = sph(&["run", "cases/sod.toml", "-o", dir.path().to_str().unwrap(), "--set", &set, "-q"]);
        assert!(o.status.success(), "{f}: {}", stderr(&o));
        let (header, _) = read_snapshot(&dir.path().join("snapshot_0002.h5")).expect("read");
        assert_eq!(header.formulation, f);
    }
}

/// Form 2 cannot run the paper's 8:1 contact (tests/validation_sod.rs): the run stops with
/// exit code 3, names the step, time and particle, and leaves a last snapshot to inspect.
#[test]
fn an_unstable_run_exits_3_after_a_last_snapshot() {
    let dir = tempfile::tempdir().expect("tempdir");
    let o = sph(&[
        "cases/sod.toml",
        "-o",
        dir.path().to_str().unwrap(),
        "--set",
        "simulation.formulation=moving-frame-form2",
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("went unstable at step") && e.contains("time") && e.contains("particle"), "{e}");
    let (header, _) = read_snapshot(&dir.path().join("snapshot_0001.h5")).expect("the last snapshot");
    assert_eq!(header.formulation, "moving-frame-form2");
    assert!(header.time > 0.0 && header.time < 0.2);
}

/// A step past the stability limit: the block impact at Courant 2 gains energy (270% of its
/// kinetic energy in two steps) while every particle still looks physical. The energy guard
/// stops it with exit 3, naming the key to change, before anything turns NaN; with the guard
/// off the same run goes on to its end.
#[test]
fn an_energy_blow_up_exits_3_naming_the_courant_number() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("on");
    // Outputs every 0.5 us: at the case's 0.1 us the output times clip the step back to stable.
    let o = sph(&[
        "cases/block.toml",
        "-o",
        out.to_str().unwrap(),
        "--set",
        "simulation.courant=2.0",
        "--set",
        "output.interval=0.5",
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    let e = stderr(&o);
    assert!(
        e.contains("total energy grew") && e.contains("simulation.courant") && e.contains("particle"),
        "{e}"
    );
    let (header, fields) = read_snapshot(&out.join("snapshot_0001.h5")).expect("the last snapshot");
    assert!(header.time > 0.0 && header.time < 1.0, "{}", header.time);
    for f in &fields {
        if let sph_io::snapshot::OwnedData::Real(values) = &f.data {
            assert!(values.iter().all(|x| x.is_finite()), "{} holds a NaN", f.name);
        }
    }
    let off = dir.path().join("off");
    let o = sph(&[
        "cases/block.toml",
        "-o",
        off.to_str().unwrap(),
        "--set",
        "simulation.courant=2.0",
        "--set",
        "output.interval=0.5",
        "--set",
        "simulation.energy_growth_limit=0",
        "--set",
        "simulation.end_time=0.5",
    ]);
    assert_eq!(o.status.code(), Some(0), "{}", stderr(&o));
}

/// Each malformed input: the override, and what the message must name.
const BAD: [(&str, &str); 20] = [
    ("simulation.formulation=moving-frame", "moving-frame-form2"),
    ("simulation.kernel=gaussian", "wendland-c2"),
    ("simulation.courant=2.5", "simulation.courant"),
    ("simulation.colour=3", "colour"),
    ("bodies.0.density=-1", "bodies[0].density"),
    ("bodies.1.shape.min=[0.4]", "overlaps"),
    ("simulation.end_time=\"soon\"", "simulation.end_time"),
    ("materials.0.eos.gamma=0.9", "materials[0].eos.gamma"),
    ("bodies.2.material=steel", "bodies[2].material"),
    ("output.interval=-0.1", "output.interval"),
    ("simulation.dimension=4", "simulation.dimension"),
    ("simulation.energy_growth_limit=-1", "simulation.energy_growth_limit"),
    ("simulation.gradient_correction=bonet-lok", "simulation.gradient_correction"),
    ("simulation.gradient_correction=shepard", "bonet-lok"),
    ("simulation.hourglass=0.5", "simulation.hourglass"),
    ("simulation.hourglass=-0.5", "simulation.hourglass"),
    ("simulation.hourglass_stiffness=1", "simulation.hourglass_stiffness"),
    ("simulation.smoothing_length_growth=0.5", "simulation.smoothing_length_growth"),
    ("bodies.0.radial_velocity={speed=-1.0,centre=[0.0,0.0]}", "bodies[0].radial_velocity.centre"),
    ("bodies.0.radial_velocity={speed=nan,centre=[1.0]}", "bodies[0].radial_velocity.speed"),
];

#[test]
fn bad_input_exits_2_naming_the_key_and_writes_nothing() {
    for (set, named) in BAD {
        let dir = tempfile::tempdir().expect("tempdir");
        let out = dir.path().join("never");
        let o = sph(&["cases/sod.toml", "--output", out.to_str().unwrap(), "--set", set]);
        assert_eq!(o.status.code(), Some(2), "{set}: {}", stderr(&o));
        assert!(stderr(&o).contains(named), "{set}: the message does not name `{named}`: {}", stderr(&o));
        assert!(!out.exists(), "{set}: an output directory was created");
    }
}

#[test]
fn an_unknown_key_in_the_file_is_reported_with_its_line() {
    let dir = tempfile::tempdir().expect("tempdir");
    let text = std::fs::read_to_string(repo().join("cases/sod.toml"))
        .unwrap()
        .replace("courant = 0.6", "courrant = 0.6");
    let case = dir.path().join("typo.toml");
    std::fs::write(&case, &text).unwrap();
    let line = text.lines().position(|l| l.starts_with("courrant")).unwrap() + 1;
    let out = dir.path().join("never");
    let o = sph(&[case.to_str().unwrap(), "--output", out.to_str().unwrap()]);
    assert_eq!(o.status.code(), Some(2));
    let e = stderr(&o);
    assert!(e.contains("courrant") && e.contains(&format!("line {line}")), "{e}");
    assert!(!out.exists());
}

/// Every file and directory under `dir`, relative to it, sorted.
fn tree(dir: &Path) -> Vec<PathBuf> {
    let mut found = Vec::new();
    let mut pending = vec![dir.to_path_buf()];
    while let Some(d) = pending.pop() {
        for entry in std::fs::read_dir(&d).expect("read_dir") {
            let path = entry.expect("an entry").path();
            if path.is_dir() {
                pending.push(path.clone());
            }
            found.push(path.strip_prefix(dir).expect("below dir").to_path_buf());
        }
    }
    found.sort();
    found
}

/// Issue 21: a case file received from someone else cannot choose where its output goes. Run
/// from a directory two levels below a scratch root, `name = "../../sec-escape"` would have
/// written into the root's `sec-escape`, and an absolute name anywhere on the machine (here an
/// absolute path inside the scratch root, in place of the issue's `/tmp/sec-abs`). Both, and an
/// `output.directory` that climbs out, exit 2 naming the key and its line, and nothing is written
/// anywhere under the root.
#[test]
fn a_case_cannot_write_outside_the_output_tree() {
    let root = tempfile::tempdir().expect("tempdir");
    let cwd = root.path().join("a/b");
    std::fs::create_dir_all(&cwd).unwrap();
    let sod = std::fs::read_to_string(repo().join("cases/sod.toml")).unwrap();
    let absolute = root.path().join("sec-abs");
    let absolute = absolute.to_str().unwrap();
    let cases = [
        (sod.replace("name = \"sod\"", "name = \"../../sec-escape\""), "simulation.name", "name = "),
        (sod.replace("name = \"sod\"", &format!("name = {absolute:?}")), "simulation.name", "name = "),
        (
            sod.replace("[output]\n", "[output]\ndirectory = \"../../sec-dir\"\n"),
            "output.directory",
            "directory = ",
        ),
    ];
    for (k, (text, key, needle)) in cases.iter().enumerate() {
        assert_ne!(text, &sod, "case {k} was edited");
        let case = cwd.join(format!("received_{k}.toml"));
        std::fs::write(&case, text).unwrap();
        let line = text.lines().position(|l| l.starts_with(needle)).unwrap() + 1;
        let before = tree(root.path());
        for args in [vec![case.to_str().unwrap()], vec!["run", case.to_str().unwrap(), "-q"]] {
            let o = Command::new(env!("CARGO_BIN_EXE_sph")).args(&args).current_dir(&cwd).output().unwrap();
            let e = stderr(&o);
            assert_eq!(o.status.code(), Some(2), "case {k}, {args:?}: {e}");
            assert!(e.contains(&format!("`{key}`")) && e.contains(&format!("line {line}")), "case {k}: {e}");
            assert_eq!(tree(root.path()), before, "case {k}, {args:?} wrote something: {e}");
        }
        let o = Command::new(env!("CARGO_BIN_EXE_sph"))
            .args(["check", case.to_str().unwrap()])
            .current_dir(&cwd)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "check, case {k}: {}", stderr(&o));
        assert!(stderr(&o).contains(key), "check, case {k}: {}", stderr(&o));
    }
    // Where each would have gone: out/../../sec-escape and ../../sec-dir from a/b.
    for escaped in
        [root.path().join("a/sec-escape"), root.path().join("sec-abs"), root.path().join("sec-dir")]
    {
        assert!(!escaped.exists(), "{} was written", escaped.display());
    }
    assert!(!cwd.join("out").exists());
}

fn snapshot_bytes_equal(a: &Path, b: &Path) {
    let (ha, fa) = read_snapshot(a).expect("read a");
    let (hb, fb) = read_snapshot(b).expect("read b");
    assert_eq!((ha.time, ha.step), (hb.time, hb.step));
    assert_eq!(fa, fb, "{} and {} differ", a.display(), b.display());
}

/// Stop a run part-way (`max_steps`), restart it, and get the uninterrupted run's final state
/// bit for bit.
#[test]
fn restart_reproduces_the_uninterrupted_run() {
    let dir = tempfile::tempdir().expect("tempdir");
    let (whole, split) = (dir.path().join("whole"), dir.path().join("split"));
    for f in ["conventional", "moving-frame-form1"] {
        let set = format!("simulation.formulation={f}");
        let o = sph(&["cases/sod.toml", "-o", whole.to_str().unwrap(), "-q", "--force", "--set", &set]);
        assert!(o.status.success(), "{}", stderr(&o));
        let o = sph(&[
            "cases/sod.toml",
            "-o",
            split.to_str().unwrap(),
            "-q",
            "--force",
            "--set",
            &set,
            "--set",
            "simulation.max_steps=50",
        ]);
        assert!(o.status.success(), "{}", stderr(&o));
        assert!(!split.join("snapshot_0003.h5").exists());
        let o = sph(&["restart", split.to_str().unwrap(), "-q", "--set", "simulation.max_steps=1000000"]);
        assert!(o.status.success(), "{}", stderr(&o));
        // The snapshot at the stop gives way to the continued run's: the same layout as the whole.
        assert!(!split.join("snapshot_0003.h5").exists());
        snapshot_bytes_equal(&whole.join("snapshot_0002.h5"), &split.join("snapshot_0002.h5"));
    }
}

/// A restart folder edited by hand (or by someone else) is checked before the run goes on: a
/// clock with a negative, zero or non-finite step, or more active particles than particles,
/// is an exit-2 error naming the key, and nothing is run.
#[test]
fn an_edited_restart_clock_is_an_error_naming_the_key() {
    let dir = tempfile::tempdir().expect("tempdir");
    let run = dir.path().join("run");
    let o = sph(&["cases/sod.toml", "-o", run.to_str().unwrap(), "-q", "--set", "simulation.max_steps=20"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let clock = run.join("restart").join("clock.toml");
    let original = std::fs::read_to_string(&clock).expect("clock.toml");
    let edit =
        |key: &str, value: &str| -> String {
            original
                .lines()
                .map(|l| {
                    if l.starts_with(&format!("{key} =")) {
                        format!("{key} = {value}")
                    } else {
                        l.to_string()
                    }
                })
                .collect::<Vec<_>>()
                .join("\n")
        };
    for (key, value, named) in [
        ("next_dt", "-5.0", "next_dt"),
        ("first_dt", "0.0", "first_dt"),
        ("last_dt", "nan", "last_dt"),
        ("active", "1000", "active particles"),
    ] {
        let edited = edit(key, value);
        assert_ne!(edited, original, "{key} is not a key of clock.toml");
        std::fs::write(&clock, edited).unwrap();
        let history = std::fs::read_to_string(run.join("history.csv")).unwrap();
        let o = sph(&["restart", run.to_str().unwrap(), "-q"]);
        assert_eq!(o.status.code(), Some(2), "{key} = {value}: {}", stderr(&o));
        assert!(stderr(&o).contains(named), "{key} = {value}: {}", stderr(&o));
        assert_eq!(
            std::fs::read_to_string(run.join("history.csv")).unwrap(),
            history,
            "{key}: the run went on"
        );
    }
    // The untouched clock restarts.
    std::fs::write(&clock, &original).unwrap();
    let o = sph(&["restart", run.to_str().unwrap(), "-q", "--set", "simulation.max_steps=25"]);
    assert!(o.status.success(), "{}", stderr(&o));
}

/// Ctrl-C stops between steps with exit code 130 after a snapshot and a restart file, and the
/// restarted run ends in the uninterrupted one's state, bit for bit, with its layout (the
/// snapshot at the interruption gives way to the continued run's). The run (Sod at 5,000
/// particles, capped at 1,500 steps: about 3 s of computing) is interrupted as soon as its first
/// snapshot exists, so it is still going: the test asserts that it had not finished.
#[test]
fn ctrl_c_writes_a_restart_file_and_exits_130() {
    const STEPS: u64 = 1500;
    let dir = tempfile::tempdir().expect("tempdir");
    let (whole, out) = (dir.path().join("whole"), dir.path().join("interrupted"));
    let cap = format!("simulation.max_steps={STEPS}");
    let settings = ["--set", "simulation.spacing=0.0002", "--set", &cap];
    let mut args = vec!["cases/sod.toml", "-q", "-o"];
    let o = sph(&[&args[..], &[whole.to_str().unwrap()], &settings[..]].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    args.push(out.to_str().unwrap());
    args.extend(settings);
    let child = Command::new(env!("CARGO_BIN_EXE_sph"))
        .args(&args)
        .current_dir(repo())
        .stderr(std::process::Stdio::piped())
        .spawn()
        .expect("spawn");
    // The first snapshot is written after the Ctrl-C handler is installed and before the first
    // step: interrupt the run then.
    let started = std::time::Instant::now();
    while !out.join("snapshot_0000.h5").exists() && started.elapsed().as_secs() < 60 {
        std::thread::sleep(std::time::Duration::from_millis(5));
    }
    let kill = Command::new("kill").args(["-INT", &child.id().to_string()]).status().expect("kill");
    assert!(kill.success());
    let o = child.wait_with_output().expect("wait");
    assert_eq!(o.status.code(), Some(130), "the run was not interrupted: {}", stderr(&o));
    let e = stderr(&o);
    assert!(e.contains("sph restart"), "{e}");
    assert!(out.join("restart/state.h5").exists());
    // The message names the last snapshot: the one at the interruption, or the first one where
    // the signal came before the first step.
    let named = e.split("last snapshot ").nth(1).and_then(|r| r.split(';').next()).expect("a snapshot named");
    let (stop, _) = read_snapshot(Path::new(named)).expect("the snapshot at the interruption");
    assert!(stop.step < STEPS, "the run had finished ({} steps) before the interruption", stop.step);
    let o = sph(&["restart", out.to_str().unwrap(), "-q"]);
    assert!(o.status.success(), "{}", stderr(&o));
    // Both end at the step cap, in the same snapshot.
    let (end, _) = read_snapshot(&whole.join("snapshot_0001.h5")).expect("read");
    assert_eq!(end.step, STEPS);
    assert!(!out.join("snapshot_0002.h5").exists());
    snapshot_bytes_equal(&whole.join("snapshot_0001.h5"), &out.join("snapshot_0001.h5"));
    let last_row = |d: &Path| {
        std::fs::read_to_string(d.join("history.csv")).unwrap().lines().last().unwrap().to_string()
    };
    assert_eq!(last_row(&whole), last_row(&out), "history.csv ends differently");
}

#[test]
fn rerunning_replaces_its_own_output_but_not_another_cases() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("o");
    let o = sph(&["cases/sod.toml", "-o", out.to_str().unwrap()]);
    assert!(o.status.success());
    let o = sph(&["cases/sod.toml", "-o", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(stderr(&o).contains("replacing the earlier output of `sod`"), "{}", stderr(&o));
    let o = sph(&["cases/shock_tube_2d.toml", "-o", out.to_str().unwrap(), "-q"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        stderr(&o).contains("holds the output of case `sod`") && stderr(&o).contains("--force"),
        "{}",
        stderr(&o)
    );
    assert!(out.join("sod.xdmf").exists(), "the other case's output was touched");
    let o = sph(&["cases/shock_tube_2d.toml", "-o", out.to_str().unwrap(), "-q", "--force"]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!out.join("sod.xdmf").exists() && out.join("shock_tube_2d.xdmf").exists());
}

/// Every case of the repository checks and takes its first five steps (the long validations
/// run them to the end in their own tests), with the conserved quantities of `history.csv`
/// finite, the mass exactly unchanged, and the total energy within 1% of its initial scale
/// (kinetic plus absolute internal energy). Over these five steps the largest change is +0.53%,
/// in the block impact as the contact takes hold (docs/stability.md counts an impact as sound
/// while its energy stays within 5%); the other cases stay below 0.2%. 1% is twice that and 25
/// times below the energy guard's instability threshold.
#[test]
fn every_case_in_the_repository_checks_and_takes_its_first_steps() {
    let cases: Vec<PathBuf> = std::fs::read_dir(repo().join("cases"))
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "toml"))
        .collect();
    assert!(cases.len() >= 12, "{cases:?}");
    for case in cases {
        let name = case.display();
        let o = sph(&["check", case.to_str().unwrap()]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let text = String::from_utf8_lossy(&o.stdout);
        assert!(text.contains("particles") && text.contains("steps to end_time"), "{text}");
        let dir = tempfile::tempdir().expect("tempdir");
        let o = sph(&[
            case.to_str().unwrap(),
            "-o",
            dir.path().to_str().unwrap(),
            "-q",
            "--set",
            "simulation.max_steps=5",
        ]);
        assert!(o.status.success(), "{name}: {}", stderr(&o));
        let history = std::fs::read_to_string(dir.path().join("history.csv")).unwrap();
        let mut lines = history.lines();
        let columns: Vec<&str> = lines.next().unwrap().split(',').collect();
        let rows: Vec<Vec<f64>> =
            lines.map(|l| l.split(',').map(|v| v.parse::<f64>().expect("a number")).collect()).collect();
        let column =
            |c: &str| columns.iter().position(|k| *k == c).unwrap_or_else(|| panic!("{name}: no {c}"));
        let (first, last) = (&rows[0], rows.last().unwrap());
        assert_eq!(last[column("step")], 5.0, "{name}: the run did not take its five steps");
        assert!(rows.iter().all(|r| r.iter().all(|v| v.is_finite())), "{name}: {history}");
        assert!(rows.iter().all(|r| r[column("mass")] == first[column("mass")]), "{name}: the mass changed");
        let (ke, ie, total) = (column("kinetic_energy"), column("internal_energy"), column("total_energy"));
        let scale = first[ke] + first[ie].abs();
        let change = (last[total] - first[total]).abs();
        println!("{name}: the total energy changed by {change:.2e} over 5 steps, its scale is {scale:.3e}");
        assert!(change <= 0.01 * scale, "{name}: the energy changed by {change:e} of {scale:e}");
    }
}

/// `--set simulation.formulation=total-lagrangian` runs every case whose bodies are all solids,
/// and is refused, naming the key, by every case with a fluid body, and by the solid case with
/// Monaghan's artificial stress (which a total-Lagrangian kernel does not need), naming that.
#[test]
fn total_lagrangian_runs_every_solid_case() {
    let (mut solids, mut with_artificial_stress, mut with_symmetry) = (vec![], vec![], vec![]);
    for entry in std::fs::read_dir(repo().join("cases")).unwrap() {
        let case = entry.unwrap().path();
        if case.extension().is_none_or(|e| e != "toml") {
            continue;
        }
        let dir = tempfile::tempdir().expect("tempdir");
        let o = sph(&[
            case.to_str().unwrap(),
            "-o",
            dir.path().to_str().unwrap(),
            "-q",
            "--set",
            "simulation.formulation=total-lagrangian",
            "--set",
            "simulation.max_steps=5",
        ]);
        let name = case.file_stem().unwrap().to_string_lossy().to_string();
        if o.status.success() {
            solids.push(name);
        } else if stderr(&o).contains("remove [artificial_stress]") {
            assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
            with_artificial_stress.push(name);
        } else if stderr(&o).contains("`domain.symmetry`") && stderr(&o).contains("no mirror images yet") {
            assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
            with_symmetry.push(name);
        } else {
            assert_eq!(o.status.code(), Some(2), "{name}: {}", stderr(&o));
            assert!(
                stderr(&o).contains("simulation.formulation") && stderr(&o).contains("is a fluid"),
                "{name}: {}",
                stderr(&o)
            );
        }
    }
    solids.sort();
    let expected = [
        "block",
        "sphere_plate",
        "stability_bar",
        "stability_bar_1d",
        "stability_plate",
        "stability_square",
        "taylor_bar",
        "taylor_bar_jc",
    ];
    assert_eq!(solids, expected);
    with_artificial_stress.sort();
    assert_eq!(with_artificial_stress, ["impact3d", "spall_plate", "spall_plate_2d"]);
    // Symmetry planes have no total-Lagrangian images yet: refused with exit 2.
    assert_eq!(with_symmetry, ["taylor_bar_quarter"]);
}

/// Pairing is reported: the bar stretched at 0.02 /us pairs (tests/stability_tension.rs), and the
/// run says so once, `history.csv` ends with its closest pair, and `simulation.pairing_limit`
/// stops it there with exit code 3, naming the pair.
#[test]
fn a_paired_lattice_is_reported_and_can_stop_the_run() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("bar");
    let rate = "bodies.0.velocity_gradient=[[0.02,0.0],[0.0,0.0]]";
    let o = sph(&[
        "cases/stability_bar.toml",
        "-o",
        out.to_str().unwrap(),
        "--set",
        rate,
        "--set",
        "output.interval=2.0",
    ]);
    assert!(o.status.success(), "{}", stderr(&o));
    assert_eq!(stderr(&o).matches("warning: at t =").count(), 1, "{}", stderr(&o));
    assert!(stderr(&o).contains("of their local spacing apart"), "{}", stderr(&o));
    let history = std::fs::read_to_string(out.join("history.csv")).unwrap();
    let header: Vec<&str> = history.lines().next().unwrap().split(',').collect();
    let column = header.iter().position(|c| *c == "closest_pair").expect("a closest_pair column");
    let pair = |row: &str| row.split(',').nth(column).unwrap().parse::<f64>().unwrap();
    let rows: Vec<&str> = history.lines().skip(1).collect();
    // The even lattice starts at 1 (to round-off); paired, it ends at 0.025 (measured).
    assert!((pair(rows[0]) - 1.0).abs() < 1e-9 && pair(rows[rows.len() - 1]) < 0.1, "{history}");
    let o = sph(&[
        "cases/stability_bar.toml",
        "-o",
        dir.path().join("stopped").to_str().unwrap(),
        "-q",
        "--set",
        rate,
        "--set",
        "simulation.pairing_limit=0.5",
    ]);
    assert_eq!(o.status.code(), Some(3), "{}", stderr(&o));
    assert!(
        stderr(&o).contains("simulation.pairing_limit") && stderr(&o).contains("particles"),
        "{}",
        stderr(&o)
    );
    // In total-Lagrangian form the same bar keeps its lattice: no warning.
    let o = sph(&[
        "cases/stability_bar.toml",
        "-o",
        dir.path().join("tl").to_str().unwrap(),
        "--set",
        rate,
        "--set",
        "simulation.formulation=total-lagrangian",
    ]);
    assert!(o.status.success() && !stderr(&o).contains("warning"), "{}", stderr(&o));
}

#[test]
fn check_writes_nothing_and_info_prints_the_fields() {
    let dir = tempfile::tempdir().expect("tempdir");
    // Run in the scratch directory, with an output directory (relative: a case's
    // `output.directory` is resolved under the current directory) that `check` must not create.
    let sod = repo().join("cases/sod.toml");
    let o = Command::new(env!("CARGO_BIN_EXE_sph"))
        .args(["check", sod.to_str().unwrap(), "--set", "output.directory=x"])
        .current_dir(dir.path())
        .output()
        .expect("run sph");
    assert!(o.status.success(), "{}", stderr(&o));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("left") && text.contains("50 particles (evolving)") && text.contains("(boundary)"),
        "{text}"
    );
    assert!(tree(dir.path()).is_empty(), "check wrote {:?}", tree(dir.path()));
    let out = dir.path().join("run");
    assert!(sph(&["cases/sod.toml", "-o", out.to_str().unwrap(), "-q"]).status.success());
    let o = sph(&["info", out.join("snapshot_0002.h5").to_str().unwrap()]);
    assert!(o.status.success());
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("time 0.2,") && text.contains("/particles/density") && text.contains("[110]"),
        "{text}"
    );
    let o = sph(&["info", "cases/sod.toml"]);
    assert_eq!(o.status.code(), Some(2));
}

/// A Johnson-Cook steel in the block's units (cm, g, us, Mbar; 4340-like constants).
const JOHNSON_COOK_STEEL: &str = "materials.0.strength={type=\"johnson-cook\", youngs_modulus=2.1, \
    poisson_ratio=0.3, a=0.00792, b=0.0051, n=0.26, c=0.014, m=1.03, reference_strain_rate=1e-6, \
    room_temperature=293.15, melt_temperature=1793.0, specific_heat=4.77e-6}";

/// The same for a solid scene (stress and plastic strain in the restart folder), also with the
/// hourglass stiffness (its reference positions in the restart folder), and in total-Lagrangian
/// form with a re-referencing threshold the impact passes within the first steps (the
/// reference positions and densities of the last re-referencing in the restart folder), and
/// with Johnson-Cook strength and damage (temperature and damage in the restart folder).
#[test]
fn restart_reproduces_the_uninterrupted_block_impact() {
    let tl = "simulation.formulation=total-lagrangian";
    for options in [
        &["simulation.hourglass=0"][..],
        &["simulation.hourglass_stiffness=1.0"],
        &[tl, "simulation.hourglass_stiffness=1.0", "simulation.rereference_strain=1e-4"],
        &[JOHNSON_COOK_STEEL, "materials.0.damage={type=\"johnson-cook\", d1=0.05, d2=3.44, d3=-2.12}"],
    ] {
        restart_reproduces_the_block_impact_with(options);
    }
}

fn restart_reproduces_the_block_impact_with(options: &[&str]) {
    let dir = tempfile::tempdir().expect("tempdir");
    let (whole, split) = (dir.path().join("whole"), dir.path().join("split"));
    let mut args = vec!["--set", "simulation.end_time=0.5"];
    for option in options {
        args.extend(["--set", option]);
    }
    let o = sph(&[&["cases/block.toml", "-o", whole.to_str().unwrap(), "-q"][..], &args].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    // Seven steps stop every variant short of the first output time, 0.1 us.
    let cap = ["--set", "simulation.max_steps=7"];
    let o = sph(&[&["cases/block.toml", "-o", split.to_str().unwrap(), "-q"][..], &args, &cap].concat());
    assert!(o.status.success(), "{}", stderr(&o));
    let o = sph(&["restart", split.to_str().unwrap(), "-q", "--set", "simulation.max_steps=1000000"]);
    assert!(o.status.success(), "{}", stderr(&o));
    let count = |d: &Path| {
        std::fs::read_dir(d)
            .unwrap()
            .filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().starts_with("snapshot_"))
            .count()
    };
    let (a, b) = (count(&whole), count(&split));
    assert_eq!(b, a, "the snapshot at the stop gives way to the continued run's");
    snapshot_bytes_equal(
        &whole.join(format!("snapshot_{:04}.h5", a - 1)),
        &split.join(format!("snapshot_{:04}.h5", b - 1)),
    );
    let (_, fields) = read_snapshot(&whole.join(format!("snapshot_{:04}.h5", a - 1))).unwrap();
    let stress = fields.iter().find(|f| f.name == "stress").expect("a stress field");
    assert_eq!(stress.shape, vec![2000, 2, 2]);
}

#[test]
fn output_fields_choose_the_optional_datasets_and_restart_when_to_write_the_folder() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("block");
    let common = ["--set", "simulation.end_time=0.2", "--set", "output.fields=[\"velocity\"]", "-q"];
    let run = |restart: &str| {
        let mut args = vec!["cases/block.toml", "-o", out.to_str().unwrap(), "--force"];
        args.extend(common);
        let set = format!("output.restart={restart}");
        args.extend(["--set", set.as_str()]);
        let o = sph(&args);
        assert!(o.status.success(), "{}", stderr(&o));
    };
    run("on-interrupt");
    let (_, fields) = read_snapshot(&out.join("snapshot_0002.h5")).expect("read");
    let names: Vec<&str> = fields.iter().map(|f| f.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "body",
            "density",
            "id",
            "internal_energy",
            "mass",
            "position",
            "pressure",
            "smoothing_length",
            "velocity"
        ],
        "the required fields, the id and the velocity; no stress, von_mises or plastic_strain"
    );
    assert!(!out.join("restart").exists(), "a completed run writes no restart folder");
    run("end");
    let state = sph_io::restart::read_restart(&out.join("restart")).expect("restart");
    assert_eq!(state.time, 0.2);
    // A field that is not a snapshot field is an error naming the key.
    let o = sph(&[
        "cases/block.toml",
        "-o",
        out.to_str().unwrap(),
        "--force",
        "--set",
        "output.fields=[\"stres\"]",
    ]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("output.fields[0]") && stderr(&o).contains("von_mises"), "{}", stderr(&o));
}

/// `output.mirror`: a half block impact (its symmetry plane at x = 0.5) writes beside each
/// snapshot the particles' mirror images, which the XDMF index shows with them; each image is
/// the reflection of its particle (x to 1 - x, the velocity's and the stress's x-parts negated),
/// and the snapshots are those of the run without the option. Without symmetry planes the key
/// is refused, naming it.
#[test]
fn mirrored_copies_show_the_whole_body() {
    let dir = tempfile::tempdir().expect("tempdir");
    let run = |out: &Path, mirror: bool| {
        let mut args = vec![
            "cases/block.toml".to_string(),
            "-o".into(),
            out.to_str().unwrap().into(),
            "-q".into(),
            "--set".into(),
            "domain.symmetry=[{axis=\"x\", at=0.5}]".into(),
            "--set".into(),
            "simulation.max_steps=20".into(),
        ];
        if mirror {
            args.extend(["--set".into(), "output.mirror=true".into()]);
        }
        let o = sph(&args.iter().map(String::as_str).collect::<Vec<_>>());
        assert!(o.status.success(), "{}", stderr(&o));
    };
    let (with, without) = (dir.path().join("with"), dir.path().join("without"));
    run(&with, true);
    run(&without, false);
    let last = |d: &Path, name: &str| read_snapshot(&d.join(name)).expect("read").1;
    let reals = |fields: &[sph_io::snapshot::OwnedField], name: &str| -> Vec<f64> {
        match &fields.iter().find(|f| f.name == name).expect(name).data {
            OwnedData::Real(v) => v.clone(),
            OwnedData::Integer(_) => panic!("{name}: reals"),
        }
    };
    let snapshot = last(&with, "snapshot_0001.h5");
    assert_eq!(snapshot, last(&without, "snapshot_0001.h5"), "the snapshot changed with the option");
    let images = last(&with, "mirror_0001.h5");
    let (x, xm) = (reals(&snapshot, "position"), reals(&images, "position"));
    let (v, vm) = (reals(&snapshot, "velocity"), reals(&images, "velocity"));
    let (s, sm) = (reals(&snapshot, "stress"), reals(&images, "stress"));
    assert_eq!(x.len(), xm.len());
    assert!(x.chunks(2).all(|p| p[0] > 0.5), "the half keeps the particles above the plane");
    for i in 0..x.len() / 2 {
        assert_eq!([xm[2 * i], xm[2 * i + 1]], [1.0 - x[2 * i], x[2 * i + 1]], "position {i}");
        assert_eq!([vm[2 * i], vm[2 * i + 1]], [-v[2 * i], v[2 * i + 1]], "velocity {i}");
        let (t, tm) = (&s[4 * i..4 * i + 4], &sm[4 * i..4 * i + 4]);
        assert_eq!(tm, [t[0], -t[1], -t[2], t[3]], "stress {i}");
    }
    let index = std::fs::read_to_string(with.join("block.xdmf")).expect("index");
    let snapshots = std::fs::read_dir(&with)
        .unwrap()
        .filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().starts_with("snapshot_"));
    let mirrors = std::fs::read_dir(&with)
        .unwrap()
        .filter(|e| e.as_ref().unwrap().file_name().to_string_lossy().starts_with("mirror_"));
    let (snapshots, mirrors) = (snapshots.count(), mirrors.count());
    assert!(snapshots >= 2 && mirrors == snapshots, "{snapshots} snapshots, {mirrors} mirrored");
    assert_eq!(index.matches("CollectionType=\"Spatial\"").count(), snapshots, "{index}");
    assert!(index.contains("mirror_0001.h5:/particles/position"), "{index}");
    // A case without planes is refused, naming the key.
    let o = sph(&["check", "cases/block.toml", "--set", "output.mirror=true"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(stderr(&o).contains("`output.mirror`"), "{}", stderr(&o));
}
