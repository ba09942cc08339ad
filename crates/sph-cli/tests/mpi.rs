//! Distributed runs (the `mpi` feature): `mpirun -np N sph CASE` writes what the run in one
//! process writes, bit for bit, on 1, 2 and 3 ranks, through re-splits, migration and a restart
//! on another number of ranks; and it stops on every rank together, with the exit codes of a run
//! in one process. Needs OpenMPI's `mpirun` on the PATH:
//! `cargo test --release -p sph-cli --features mpi --test mpi`. On 2 cores the 3-rank runs are
//! oversubscribed: they test correctness, not speed.
#![cfg(feature = "mpi")]

mod common;

use std::path::Path;
use std::process::{Command, Output};
use std::sync::atomic::AtomicBool;

use common::{repo, stderr};
use sph_cli::run::{self, Quiet};
use sph_core::case::Case;
use sph_io::snapshot::read_snapshot;

/// `mpirun -np n sph args...` from the repository root, one thread a rank; `stats` receives
/// each rank's line of what its split cost.
fn mpirun(n: usize, args: &[&str], stats: Option<&Path>) -> Output {
    let mut command = Command::new("mpirun");
    command
        .args(["--allow-run-as-root", "--oversubscribe", "-np", &n.to_string(), env!("CARGO_BIN_EXE_sph")])
        .args(args)
        .args(["--threads", "1", "-q"])
        .current_dir(repo());
    if let Some(path) = stats {
        let _ = std::fs::remove_file(path);
        command.env("SPH_MPI_STATS", path);
    }
    command.output().expect("run mpirun (is OpenMPI installed?)")
}

/// The case at `path` (relative to the repository) with `set`, as `sph` loads it.
fn case(path: &str, set: &[&str]) -> Case {
    let path = repo().join(path);
    let text = std::fs::read_to_string(&path).expect("read the case");
    let set: Vec<String> = set.iter().map(|s| s.to_string()).collect();
    let mut case = Case::from_toml_str(&text, &set).expect("a valid case");
    case.name_after_file(&path);
    sph_io::inputs::load(&mut case, path.parent().expect("a folder")).expect("its inputs");
    case
}

/// Runs the case in this process, without MPI: the reference.
fn alone(path: &str, set: &[&str], dir: &Path) {
    let flag = AtomicBool::new(false);
    run::run(&case(path, set), dir, true, &mut Quiet(&flag)).expect("the run in one process");
}

/// The arguments of a run of `path` into `dir` with `set`.
fn args<'a>(path: &'a str, dir: &'a Path, set: &'a [&'a str]) -> Vec<&'a str> {
    let mut a = vec![path, "-o", dir.to_str().expect("a UTF-8 path"), "--force"];
    for s in set {
        a.extend(["--set", s]);
    }
    a
}

/// The snapshots of `a` and `b`, named alike, hold the same values bit for bit, and so do their
/// histories.
fn same_output(a: &Path, b: &Path) {
    let names = |d: &Path| {
        let mut n: Vec<String> = std::fs::read_dir(d)
            .expect("an output directory")
            .filter_map(|e| e.ok()?.file_name().into_string().ok())
            .filter(|n| n.starts_with("snapshot_") && n.ends_with(".h5"))
            .collect();
        n.sort();
        n
    };
    let (na, nb) = (names(a), names(b));
    assert!(!na.is_empty());
    assert_eq!(na, nb, "the same snapshots");
    for n in &na {
        same_snapshot(&a.join(n), &b.join(n));
    }
    let history = |d: &Path| std::fs::read_to_string(d.join("history.csv")).expect("history.csv");
    assert_eq!(history(a), history(b), "history.csv of {} and {}", a.display(), b.display());
}

fn same_snapshot(a: &Path, b: &Path) {
    let (ha, fa) = read_snapshot(a).expect("read a");
    let (hb, fb) = read_snapshot(b).expect("read b");
    assert_eq!((ha.time, ha.step), (hb.time, hb.step), "{}", a.display());
    assert_eq!(fa.len(), fb.len());
    for (x, y) in fa.iter().zip(&fb) {
        assert!(x == y, "{}: `{}` differs from {}", a.display(), x.name, b.display());
    }
}

/// The counts each rank wrote to its line of the stats file: (splits, balance splits, migrated,
/// owned, ghosts).
fn stats(path: &Path) -> Vec<[usize; 5]> {
    let text = std::fs::read_to_string(path).expect("the stats file");
    text.lines()
        .map(|l| {
            let number = |after: &str| -> usize {
                let rest = &l[l.find(after).expect(after) + after.len()..];
                rest.trim_start().split(|c: char| !c.is_ascii_digit()).next().unwrap().parse().unwrap()
            };
            [number("splits"), number("("), number("migrated"), number("owned"), number("ghosts")]
        })
        .collect()
}

/// The paper's shock tube and the recommended numerics (XSPH, the summation density, the
/// viscosity switch, adaptive h) on 1, 2 and 3 ranks: identical to one process. The gas moves
/// through the ranks' regions, so the splits are made again and particles migrate.
#[test]
fn shock_tubes_on_1_2_and_3_ranks_equal_one_process() {
    let dir = tempfile::tempdir().expect("tempdir");
    for path in ["cases/sod.toml", "cases/sod_recommended.toml"] {
        let reference = dir.path().join("alone");
        alone(path, &[], &reference);
        for n in [1, 2, 3] {
            let out = dir.path().join(format!("n{n}"));
            let file = dir.path().join(format!("stats{n}"));
            let o = mpirun(n, &args(path, &out, &[]), Some(&file));
            assert!(o.status.success(), "{path} on {n} ranks: {}", stderr(&o));
            same_output(&reference, &out);
            let s = stats(&file);
            assert_eq!(s.len(), n, "one line a rank");
            let owned: usize = s.iter().map(|r| r[3]).sum();
            assert_eq!(owned, 110, "every particle owned once ({path})");
            if n > 1 {
                assert!(s.iter().all(|r| r[0] > 1 && r[4] > 0), "re-split, with ghosts: {s:?}");
                assert!(s.iter().map(|r| r[2]).sum::<usize>() > 0, "particles migrated: {s:?}");
            }
        }
    }
}

/// Toro's third tube (a strong shock) on 3 ranks: the shock piles particles into one rank's
/// region until its work passes the balance threshold, the split is made again for balance, and
/// nothing in the result changes.
#[test]
fn a_rebalance_changes_nothing() {
    let dir = tempfile::tempdir().expect("tempdir");
    let reference = dir.path().join("alone");
    alone("cases/toro_3.toml", &[], &reference);
    let out = dir.path().join("n3");
    let file = dir.path().join("stats");
    let o = mpirun(3, &args("cases/toro_3.toml", &out, &[]), Some(&file));
    assert!(o.status.success(), "{}", stderr(&o));
    same_output(&reference, &out);
    let s = stats(&file);
    assert!(s.iter().all(|r| r[1] > 0), "split again for balance: {s:?}");
}

/// The block impact (2D, elastic-plastic, contact between bodies): the projectile's particles
/// cross into the regions of the target's ranks, and the result is that of one process.
#[test]
fn the_block_impact_on_2_and_3_ranks_equals_one_process() {
    let dir = tempfile::tempdir().expect("tempdir");
    let set = ["simulation.end_time=1.0"];
    let reference = dir.path().join("alone");
    alone("cases/block.toml", &set, &reference);
    for n in [2, 3] {
        let out = dir.path().join(format!("n{n}"));
        let file = dir.path().join(format!("stats{n}"));
        let o = mpirun(n, &args("cases/block.toml", &out, &set), Some(&file));
        assert!(o.status.success(), "block on {n} ranks: {}", stderr(&o));
        same_output(&reference, &out);
        let s = stats(&file);
        assert_eq!(s.iter().map(|r| r[3]).sum::<usize>(), 2000);
    }
}

/// A periodic box (`cases/periodic_flow.toml`, jittered so that it evolves, the flow carrying
/// every particle across the faces): each rank's region touches the faces, the ghosts come
/// through them, particles migrate as they wrap; the run on 2 and 3 ranks is the one process's.
#[test]
fn a_periodic_box_on_2_and_3_ranks_equals_one_process() {
    let dir = tempfile::tempdir().expect("tempdir");
    let set = ["bodies.0.jitter=0.1", "bodies.0.seed=5", "simulation.end_time=2.5"];
    let reference = dir.path().join("alone");
    alone("cases/periodic_flow.toml", &set, &reference);
    for n in [2, 3] {
        let out = dir.path().join(format!("n{n}"));
        let file = dir.path().join(format!("stats{n}"));
        let o = mpirun(n, &args("cases/periodic_flow.toml", &out, &set), Some(&file));
        assert!(o.status.success(), "periodic box on {n} ranks: {}", stderr(&o));
        same_output(&reference, &out);
        let s = stats(&file);
        assert!(
            s.iter().all(|r| r[0] > 1 && r[2] > 0),
            "split again, particles migrating, as the flow moves them: {s:?}"
        );
    }
}

/// A small 3D Taylor bar (hypoelastic-plastic, the gradient correction, a wall): identical on
/// 2 and 3 ranks.
#[test]
fn a_3d_taylor_bar_on_2_and_3_ranks_equals_one_process() {
    let dir = tempfile::tempdir().expect("tempdir");
    let set = ["simulation.spacing=0.08", "simulation.end_time=10"];
    let reference = dir.path().join("alone");
    alone("cases/taylor_bar.toml", &set, &reference);
    for n in [2, 3] {
        let out = dir.path().join(format!("n{n}"));
        let o = mpirun(n, &args("cases/taylor_bar.toml", &out, &set), None);
        assert!(o.status.success(), "the bar on {n} ranks: {}", stderr(&o));
        same_output(&reference, &out);
    }
}

/// Johnson-Cook damage for 42CrMo4 steel (failure within the bar's first microseconds at the
/// wall), so that a run carries plastic strain, temperature and damage in its rows.
const JOHNSON_COOK_DAMAGE: &str =
    "materials.0.damage={type=\"johnson-cook\", d1=0.05, d2=3.44, d3=-2.12, d5=0.61}";

/// Every pair term at once, in a fluid (XSPH, Monaghan's viscosity under the switch, the
/// conductivity, the summation density, adaptive h) and in a solid (XSPH, the gradient
/// correction, the hourglass viscosity and stiffness, the artificial stress, Monaghan's viscosity
/// under the switch, contact): on 2 ranks, identical to one process. The halo's width comes from
/// the loops each scheme chains (`Scheme::chained_loops`); a term that needs a deeper halo than
/// its scheme reports fails here. (It found that the viscosity switch's `alpha` was missing from
/// the empty selection a rank sizes its ghosts' rows by, so that switched runs on several ranks
/// aborted with MPI_ERR_TRUNCATE.) The Johnson-Cook bar with damage and a pressure cutoff: the
/// models' own variables (plastic strain, temperature, damage) in the rows the ranks exchange.
#[test]
fn every_pair_term_on_2_ranks_equals_one_process() {
    let dir = tempfile::tempdir().expect("tempdir");
    let scenes: [(&str, &[&str]); 3] = [
        (
            "cases/taylor_bar_jc.toml",
            &[
                "simulation.spacing=0.08",
                "simulation.end_time=10",
                JOHNSON_COOK_DAMAGE,
                "materials.0.pressure_cutoff=-0.02",
            ],
        ),
        (
            "cases/sod_recommended.toml",
            &["simulation.conductivity=1", "viscosity.switch=morris-monaghan", "simulation.end_time=0.1"],
        ),
        (
            "cases/block.toml",
            &[
                "simulation.end_time=0.5",
                "simulation.xsph=0.5",
                "simulation.gradient_correction=bonet-lok",
                "simulation.hourglass=0.5",
                "simulation.hourglass_stiffness=1",
                "artificial_stress.epsilon=0.3",
                "viscosity.model=monaghan",
                "viscosity.switch=morris-monaghan",
            ],
        ),
    ];
    for (path, set) in scenes {
        let reference = dir.path().join("alone");
        alone(path, set, &reference);
        let out = dir.path().join("n2");
        let o = mpirun(2, &args(path, &out, set), None);
        assert!(o.status.success(), "{path} {set:?} on 2 ranks: {}", stderr(&o));
        same_output(&reference, &out);
    }
}

/// A run stopped part-way on 3 ranks and continued on 2 ends where the uninterrupted run in one
/// process does, bit for bit: the restart folder is the whole run's, whatever wrote it.
#[test]
fn a_run_started_on_3_ranks_continues_on_2() {
    let dir = tempfile::tempdir().expect("tempdir");
    let reference = dir.path().join("alone");
    alone("cases/sod_recommended.toml", &[], &reference);
    let out = dir.path().join("split");
    let o = mpirun(3, &args("cases/sod_recommended.toml", &out, &["simulation.max_steps=60"]), None);
    assert!(o.status.success(), "{}", stderr(&o));
    assert!(!out.join("snapshot_0003.h5").exists(), "stopped before the end");
    let o = mpirun(2, &["restart", out.to_str().unwrap(), "--set", "simulation.max_steps=1000000"], None);
    assert!(o.status.success(), "{}", stderr(&o));
    // The snapshot at the stop gave way to the continued run's: the layout of the reference.
    assert!(!out.join("snapshot_0003.h5").exists());
    same_snapshot(&reference.join("snapshot_0002.h5"), &out.join("snapshot_0002.h5"));
}

/// Sod's tube with a step past the stability limit goes unstable at the diaphragm, in the
/// middle third of the tube, which rank 1 of 3 owns: every rank stops with exit code 3, and the
/// error, the one-process run's word for word, is printed once.
#[test]
fn an_instability_on_another_rank_stops_every_rank() {
    let dir = tempfile::tempdir().expect("tempdir");
    let set = ["simulation.courant=2", "simulation.energy_growth_limit=0"];
    let serial = dir.path().join("alone");
    let flag = AtomicBool::new(false);
    let error = match run::run(&case("cases/sod.toml", &set), &serial, true, &mut Quiet(&flag)) {
        Err(run::RunError::Instability { error, .. }) => error,
        other => panic!("the step is too long to be stable: {:?}", other.map(|s| s.steps)),
    };
    let out = dir.path().join("out");
    let file = dir.path().join("stats");
    let o = mpirun(3, &args("cases/sod.toml", &out, &set), Some(&file));
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(3), "{err}");
    assert_eq!(err.matches("error:").count(), 1, "printed once: {err}");
    assert!(err.contains(&error.to_string()), "the same error as in one process: {err} against {error}");
    // Ids follow x: the left body is 0..50, the right one 50..100.
    assert!((34..67).contains(&error.particle), "in the middle third: {error}");
}

/// A bad case is reported once, with exit code 2 from every rank, and nothing is written.
#[test]
fn a_bad_case_is_reported_once() {
    let dir = tempfile::tempdir().expect("tempdir");
    let out = dir.path().join("out");
    let o = mpirun(3, &args("cases/sod.toml", &out, &["simulation.courant=-1"]), None);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    // The message names the key twice (the `--set` argument, then the key), and is printed once.
    assert_eq!(err.matches("must be in (0, 2]").count(), 1, "once: {err}");
    assert!(err.contains("`simulation.courant`"), "{err}");
    assert!(!out.exists(), "nothing written");
    // What the split cannot run yet is bad input too, refused before anything is written.
    let o =
        mpirun(2, &args("cases/taylor_bar.toml", &out, &["simulation.formulation=total-lagrangian"]), None);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.matches("does not run on more than one MPI rank").count(), 1, "once: {err}");
    assert!(!out.exists(), "nothing written");
    // Symmetry planes: not split yet.
    let o = mpirun(2, &args("cases/taylor_bar_quarter.toml", &out, &["simulation.spacing=0.08"]), None);
    let err = stderr(&o);
    assert_eq!(o.status.code(), Some(2), "{err}");
    assert_eq!(err.matches("symmetry planes do not run on more than one MPI rank").count(), 1, "once: {err}");
    assert!(!out.exists(), "nothing written");
}
