//! The stability study's check of the `sph` binary (issue #7, docs/stability.md section 6): a
//! run that goes unstable exits with code 3, names the step, time and particle, and leaves a last
//! snapshot in which every value is finite (the detector stops the run before a NaN gets into
//! the state). Two of the study's failures: form 2 on Toro's test 3 (a neighbour more than twice
//! as dense behind the shock) and form 1 on Sod at Courant 1.2.

use std::path::{Path, PathBuf};
use std::process::Command;

use sph_io::snapshot::{read_snapshot, OwnedData};

fn repo() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../..")
}

#[test]
fn an_unstable_run_exits_3_with_a_finite_last_snapshot() {
    for (case, sets) in [
        ("cases/toro_3.toml", vec!["simulation.formulation=moving-frame-form2"]),
        ("cases/sod.toml", vec!["simulation.formulation=moving-frame-form1", "simulation.courant=1.2"]),
    ] {
        let dir = tempfile::tempdir().expect("tempdir");
        let mut args = vec![case, "-o", dir.path().to_str().unwrap(), "--quiet"];
        for s in &sets {
            args.extend(["--set", s]);
        }
        let o = Command::new(env!("CARGO_BIN_EXE_sph"))
            .args(&args)
            .current_dir(repo())
            .output()
            .expect("run sph");
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(3), "{case} {sets:?}: {stderr}");
        assert!(
            stderr.contains("went unstable at step")
                && stderr.contains("particle")
                && stderr.contains("density -"),
            "{case}: {stderr}"
        );
        let mut snapshots: Vec<PathBuf> = std::fs::read_dir(dir.path())
            .unwrap()
            .map(|e| e.unwrap().path())
            .filter(|p| p.extension().is_some_and(|e| e == "h5"))
            .collect();
        snapshots.sort();
        let last = snapshots.last().expect("a last snapshot");
        let (header, fields) = read_snapshot(last).expect("read");
        assert!(header.time > 0.0 && header.step > 0, "{case}: {header:?}");
        for field in &fields {
            if let OwnedData::Real(values) = &field.data {
                assert!(
                    values.iter().all(|v| v.is_finite()),
                    "{case}: `{}` holds a NaN or infinity",
                    field.name
                );
            }
        }
        println!(
            "{case} {sets:?}: exit 3 at step {}, t = {:e}; {} fields, all finite",
            header.step,
            header.time,
            fields.len()
        );
    }
}
