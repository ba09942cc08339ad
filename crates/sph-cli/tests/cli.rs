//! The `sph` binary as a user meets it: running the repository's cases, switching the
//! formulation with `--set`, and the exit code 2 with a message naming the key for bad input,
//! with nothing written.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use sph_cli::snapshot::{read_snapshot, OwnedData};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

fn sph(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_sph")).args(args).current_dir(repo()).output().expect("run sph")
}

fn stderr(o: &Output) -> String {
    String::from_utf8_lossy(&o.stderr).into_owned()
}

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

/// Each malformed input: the override, and what the message must name.
const BAD: [(&str, &str); 8] = [
    ("simulation.formulation=moving-frame", "moving-frame-form2"),
    ("simulation.kernel=gaussian", "wendland-c2"),
    ("simulation.courant=1.5", "simulation.courant"),
    ("simulation.colour=3", "colour"),
    ("bodies.0.density=-1", "bodies[0].density"),
    ("bodies.1.shape.min=[0.4]", "overlaps"),
    ("simulation.end_time=\"soon\"", "simulation.end_time"),
    ("materials.0.eos.gamma=0.9", "materials[0].eos.gamma"),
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
