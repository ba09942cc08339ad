//! Running a case: the solver loop, snapshots at the output times, a restart file, `history.csv`,
//! the XDMF index, and the summary. Everything that can be checked is checked before the output
//! directory is touched, so bad input writes nothing.

use std::fs;
use std::path::{Path, PathBuf};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use sph_core::case::{Case, OutputSection, RestartPolicy};
use sph_core::pairing::{ClosestPair, PAIRING_WARNING};
use sph_core::scene::{self, Solver};
use sph_core::{Diagnostics, Instability};
use sph_io::contents::chosen_contents;
use sph_io::history::{History, HISTORY_FILE};
use sph_io::restart::{read_restart, write_restart, RestartError, RESTART_DIR};
use sph_io::snapshot::{read_snapshot, write_snapshot, Field, SnapshotError};
use sph_io::xdmf::{write_xdmf, XdmfEntry};

use crate::format;

/// The resolved case in an output directory.
pub const CASE_FILE: &str = "run.toml";

/// The folder of `sph plot`'s pictures in an output directory (a run file: a re-run replaces it).
pub const PLOTS_DIR: &str = "plots";

/// Whether `name` is a snapshot's file name (`snapshot_NNNN.h5`).
fn is_snapshot(name: &str) -> bool {
    name.starts_with("snapshot_") && name.ends_with(".h5")
}

/// Whether a file name is a snapshot's mirrored copies (`output.mirror`, [`sph_io::mirror`]).
fn is_mirror(name: &str) -> bool {
    name.starts_with("mirror_") && name.ends_with(".h5")
}

/// The mirrored copies' file of snapshot `snapshot_NNNN.h5`: `mirror_NNNN.h5`.
fn mirror_name(snapshot: &str) -> String {
    snapshot.replacen("snapshot_", "mirror_", 1)
}

/// The planes the snapshots' mirrored copies reflect across: the case's symmetry planes where
/// `output.mirror` asks for them, none otherwise.
fn mirror_planes(case: &Case) -> Vec<(usize, f64)> {
    if !case.output.mirror {
        return Vec::new();
    }
    case.domain.symmetry.iter().map(|p| (p.axis.index(), p.at)).collect()
}

/// The snapshots in `dir`, in the order of their numbers.
pub fn snapshots(dir: &Path) -> std::io::Result<Vec<PathBuf>> {
    let mut snapshots: Vec<PathBuf> = fs::read_dir(dir)?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.file_name().and_then(|n| n.to_str()).is_some_and(is_snapshot))
        .collect();
    snapshots.sort();
    Ok(snapshots)
}

/// What the run printed, in its output directory ([`crate::log`]).
pub const LOG_FILE: &str = "run.log";

/// Why a run stopped early.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The case cannot be run (exit code 2).
    #[error("{0}")]
    Case(#[from] sph_core::case::CaseError),
    /// The output directory holds something else (exit code 2).
    #[error("{0}")]
    Directory(String),
    /// The run went unstable (exit code 3); a last snapshot was written.
    #[error("{error} (last snapshot: {})", snapshot.display())]
    Instability {
        /// What went wrong.
        error: Instability,
        /// The snapshot written for inspection.
        snapshot: PathBuf,
    },
    /// The user interrupted the run (exit code 130); a last snapshot and restart file were written.
    #[error("interrupted at t = {}, step {step}: last snapshot {}; continue with `sph restart {}`", format::number(*time), snapshot.display(), dir.display())]
    Interrupted {
        /// Simulated time at the interruption.
        time: f64,
        /// Step at the interruption.
        step: u64,
        /// The snapshot written.
        snapshot: PathBuf,
        /// The output directory.
        dir: PathBuf,
    },
    /// Writing the output failed.
    #[error("{0}")]
    Snapshot(#[from] SnapshotError),
    /// Writing the output failed.
    #[error("cannot write {}: {source}", path.display())]
    Io {
        /// The file or directory.
        path: PathBuf,
        /// The cause.
        source: std::io::Error,
    },
}

/// What a finished run did.
#[derive(Clone, Debug)]
pub struct Summary {
    /// Steps taken in this invocation.
    pub steps: u64,
    /// Particles (boundary particles included).
    pub particles: usize,
    /// Wall-clock seconds of the whole invocation: set-up, stepping and output.
    pub wall_seconds: f64,
    /// Wall-clock seconds of the set-up (reading a restart folder, building the particles and
    /// the first neighbour list, preparing the output directory), its output not counted.
    pub setup_seconds: f64,
    /// Total energy at the start and at the end of this invocation.
    pub energy: (f64, f64),
    /// The snapshots written.
    pub snapshots: Vec<PathBuf>,
    /// Wall-clock seconds spent writing snapshots (with the XDMF index), restart folders and
    /// history rows, within [`Summary::wall_seconds`].
    pub output_seconds: f64,
    /// Restart folders written.
    pub restarts: u64,
    /// Neighbour-list rebuilds during this invocation's steps (the build at its start not
    /// counted).
    pub list_builds: u64,
    /// Re-sorts of the particles by cell during this invocation's steps.
    pub particle_sorts: u64,
    /// Whether nothing outside the evolving particles does work (the boundary particles are at
    /// rest), so that the total energy should be kept: then a drift beyond
    /// [`ENERGY_DRIFT_WARNING`] is worth a warning.
    pub closed: bool,
}

/// The energy drift above which the summary warns, in a run where nothing outside the particles
/// does work: the energy-conserving numerics keep the measured blasts and tubes within 0.5%, and
/// a drift of a few percent means the energy equation or the step is wrong for the scene.
pub const ENERGY_DRIFT_WARNING: f64 = 0.02;

impl Summary {
    /// Particle-steps per second of stepping (set-up and output not counted).
    pub fn particle_steps_per_second(&self) -> f64 {
        self.particles as f64 * self.steps as f64 / self.stepping_seconds().max(1e-12)
    }

    /// Wall-clock seconds of stepping: what is neither set-up nor output.
    pub fn stepping_seconds(&self) -> f64 {
        (self.wall_seconds - self.setup_seconds - self.output_seconds).max(0.0)
    }

    /// Relative total-energy change over the run.
    pub fn energy_drift(&self) -> f64 {
        (self.energy.1 - self.energy.0) / self.energy.0.abs().max(1e-300)
    }

    /// The warning for a run whose total energy drifted by more than [`ENERGY_DRIFT_WARNING`]
    /// though nothing outside its particles did work; `None` otherwise.
    pub fn energy_warning(&self) -> Option<String> {
        let drift = self.energy_drift();
        (self.closed && drift.abs() > ENERGY_DRIFT_WARNING).then(|| {
            format!(
                "warning: the total energy changed by {:+.1}% over the run, though nothing outside the \
                 particles did work: the energy equation does not keep it here (simulation.energy = \
                 \"compatible\" does, with the summation density in multi-D gas; docs/cases.md) or \
                 the step is too long (lower simulation.courant)",
                100.0 * drift
            )
        })
    }
}

/// What the run loop reports to, and asks of, the one who started it.
pub trait Monitor {
    /// After every step.
    fn step(&mut self, _solver: &dyn Solver, _end_time: f64) {}
    /// A line for the user.
    fn message(&mut self, _line: &str) {}
    /// Whether a thermo line is due (asked after every step; a split run's processes agree
    /// on the answer, since the diagnostics it needs take all of them).
    fn thermo_due(&mut self) -> bool {
        false
    }
    /// The thermo line's numbers: the solver and its diagnostics, after a step.
    fn thermo(&mut self, _solver: &dyn Solver, _diagnostics: &Diagnostics, _end_time: f64) {}
    /// At each output time, after its history row: the solver and its diagnostics.
    fn output_time(&mut self, _solver: &dyn Solver, _diagnostics: &Diagnostics, _end_time: f64) {}
    /// The output directory `dir` is ready: made for a new run (`fresh`) or reopened by a
    /// restart. Called in the process that writes only.
    fn output_ready(&mut self, _dir: &Path, _fresh: bool) {}
    /// Whether the user asked to stop (checked between steps).
    fn interrupted(&self) -> bool {
        false
    }
}

/// A monitor that stays silent and stops when `flag` is set (e.g. by a Ctrl-C handler).
pub struct Quiet<'a>(pub &'a AtomicBool);

impl Monitor for Quiet<'_> {
    fn interrupted(&self) -> bool {
        self.0.load(Ordering::Relaxed)
    }
}

/// How a run is spread over processes: one (the default), or MPI ranks (the `mpi` feature's
/// `distributed::Ranks`). Every process runs the same loop; one writes the output.
pub trait Spread {
    /// Whether this process writes the output (exactly one does).
    fn writes(&self) -> bool {
        true
    }
    /// Whether every process has `ok`: all stop together on an error one of them met.
    fn all(&self, ok: bool) -> bool {
        ok
    }
    /// Whether any process has `flag` (an interruption one of them received).
    fn any(&self, flag: bool) -> bool {
        flag
    }
    /// What this spread cannot run, refused before anything is written.
    fn refuse(&self, _case: &Case) -> Result<(), RunError> {
        Ok(())
    }
    /// The solver this process steps, made from the whole scene's.
    fn split(&self, _case: &Case, whole: Box<dyn Solver>) -> Result<Box<dyn Solver>, RunError> {
        Ok(whole)
    }
}

/// A run in one process.
#[derive(Clone, Copy, Debug, Default)]
pub struct Alone;

impl Spread for Alone {}

/// The output directory of a case: `--output` (the user's choice, anywhere), else the case's
/// `output.directory`, else `out/<name>`. The last two come from the case file and are relative
/// paths below the current directory: the case schema admits no other (see
/// [`sph_core::case::names`]).
pub fn output_directory(case: &Case, override_dir: Option<&Path>) -> PathBuf {
    if let Some(dir) = override_dir {
        return dir.to_path_buf();
    }
    if let Some(dir) = &case.output.directory {
        return PathBuf::from(dir.as_str());
    }
    Path::new("out").join(case.name())
}

/// Whether a file is one that a run writes (and so may replace).
fn is_run_output(name: &str) -> bool {
    name == CASE_FILE
        || name == LOG_FILE
        || name == PLOTS_DIR
        || name == RESTART_DIR
        || name == HISTORY_FILE
        || name.ends_with(".xdmf")
        || is_snapshot(name)
        || is_mirror(name)
        || (name.starts_with('.') && name.ends_with(".tmp"))
}

/// Makes `dir` ready for the run of the case named `name`: a new or empty directory is used as
/// it is; one holding this case's earlier output is cleared of it (returning a line saying so);
/// one holding anything else is an error unless `force`, which clears only run outputs.
pub fn prepare_directory(dir: &Path, name: &str, force: bool) -> Result<Option<String>, RunError> {
    let Ok(entries) = fs::read_dir(dir) else { return Ok(None) };
    let names: Vec<String> =
        entries.filter_map(|e| e.ok()).map(|e| e.file_name().to_string_lossy().into_owned()).collect();
    if names.is_empty() {
        return Ok(None);
    }
    let owner = fs::read_to_string(dir.join(CASE_FILE))
        .ok()
        .and_then(|t| t.parse::<toml::Table>().ok())
        .and_then(|t| t.get("simulation")?.get("name")?.as_str().map(str::to_string));
    let ours = owner.as_deref() == Some(name) && names.iter().all(|n| is_run_output(n));
    if !ours && !force {
        let what = match &owner {
            Some(other) => format!("the output of case `{other}`"),
            None => "files that are not this case's output".to_string(),
        };
        return Err(RunError::Directory(format!(
            "the output directory {} holds {what}: choose another with --output, or pass --force to replace its run files",
            dir.display()
        )));
    }
    for n in names.iter().filter(|n| is_run_output(n)) {
        let path = dir.join(n);
        let removed = if path.is_dir() { fs::remove_dir_all(&path) } else { fs::remove_file(&path) };
        removed.map_err(|source| RunError::Io { path, source })?;
    }
    Ok(Some(format!("replacing the earlier output of `{name}` in {}", dir.display())))
}

/// Runs `case` from the start, writing into `dir` (see [`prepare_directory`] for what may already
/// be there).
pub fn run(case: &Case, dir: &Path, force: bool, monitor: &mut dyn Monitor) -> Result<Summary, RunError> {
    run_spread(case, dir, force, monitor, &Alone)
}

/// [`run`] in one of the processes of `spread`.
pub fn run_spread(
    case: &Case,
    dir: &Path,
    force: bool,
    monitor: &mut dyn Monitor,
    spread: &dyn Spread,
) -> Result<Summary, RunError> {
    let start = Instant::now();
    spread.refuse(case)?;
    let solver = scene::build(case)?;
    let prepared = if spread.writes() {
        prepare_output(case, dir, force, monitor, solver.dimension())
    } else {
        Ok(Output::silent(dir))
    };
    let ok = spread.all(prepared.is_ok());
    let mut output = match (prepared, ok) {
        (Ok(output), true) => output,
        (Err(e), _) => return Err(e),
        (Ok(_), false) => {
            return Err(RunError::Directory(format!(
                "rank 0 could not prepare the output directory {}",
                dir.display()
            )))
        }
    };
    if spread.writes() {
        monitor.output_ready(dir, true);
    }
    let solver = spread.split(case, solver)?;
    let initial = solver.diagnostics();
    output.history_row(&*solver, solver.time(), &initial)?;
    output.snapshot(&*solver, solver.time(), &case.output)?;
    drive(case, solver, output, monitor, spread, start)
}

/// The output directory made ready for `case` (see [`prepare_directory`]), with its case file.
fn prepare_output(
    case: &Case,
    dir: &Path,
    force: bool,
    monitor: &mut dyn Monitor,
    dimension: usize,
) -> Result<Output, RunError> {
    let name = case.name().to_string();
    if let Some(line) = prepare_directory(dir, &name, force)? {
        monitor.message(&line);
    }
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| RunError::Io { path, source }
    };
    fs::create_dir_all(dir).map_err(io(dir))?;
    fs::write(dir.join(CASE_FILE), case.to_toml()).map_err(io(&dir.join(CASE_FILE)))?;
    Output::create(dir, &name, dimension, mirror_planes(case))
}

/// Continues the run in `dir` from its restart file, with the case in its `run.toml` (plus
/// `overrides`); history rows and snapshots after the restart time are replaced.
pub fn restart(dir: &Path, overrides: &[String], monitor: &mut dyn Monitor) -> Result<Summary, RunError> {
    restart_spread(dir, overrides, monitor, &Alone)
}

/// [`restart`] in one of the processes of `spread`.
pub fn restart_spread(
    dir: &Path,
    overrides: &[String],
    monitor: &mut dyn Monitor,
    spread: &dyn Spread,
) -> Result<Summary, RunError> {
    let start = Instant::now();
    let case_path = dir.join(CASE_FILE);
    let text = fs::read_to_string(&case_path).map_err(|_| {
        RunError::Directory(format!(
            "{} has no {CASE_FILE}: it is not the output directory of a run",
            dir.display()
        ))
    })?;
    let case = Case::from_toml_str(&text, overrides)?;
    // The output times of the run as it was made: snapshots and history rows at other times (at
    // an interruption or a step cap) give way to the continued run's, so that a run stopped
    // and restarted leaves the layout of one that was not.
    let mut grid = Case::from_toml_str(&text, &[]).unwrap_or_else(|_| case.clone()).output_times();
    grid.push(0.0);
    spread.refuse(&case)?;
    let state = read_restart(&dir.join(RESTART_DIR)).map_err(|e| match e {
        RestartError::Snapshot(e) => RunError::Snapshot(e),
        other => RunError::Directory(other.to_string()),
    })?;
    let solver = scene::resume(&case, &state)?;
    let name = case.name().to_string();
    let reopened = if spread.writes() {
        Output::reopen(dir, &name, solver.dimension(), state.time, &grid, mirror_planes(&case))
    } else {
        Ok(Output::silent(dir))
    };
    let ok = spread.all(reopened.is_ok());
    let output = match (reopened, ok) {
        (Ok(output), true) => output,
        (Err(e), _) => return Err(e),
        (Ok(_), false) => {
            return Err(RunError::Directory(format!("rank 0 could not reopen {}", dir.display())))
        }
    };
    if spread.writes() {
        monitor.output_ready(dir, false);
    }
    let solver = spread.split(&case, solver)?;
    monitor.message(&format!(
        "restarting `{name}` at t = {}, step {}",
        format::number(state.time),
        state.steps
    ));
    drive(&case, solver, output, monitor, spread, start)
}

/// The run loop shared by [`run`] and [`restart`].
fn drive(
    case: &Case,
    mut solver: Box<dyn Solver>,
    mut output: Output,
    monitor: &mut dyn Monitor,
    spread: &dyn Spread,
    start: Instant,
) -> Result<Summary, RunError> {
    // Set-up ends here; the output it wrote (the first snapshot) counts as output.
    let setup_seconds = start.elapsed().as_secs_f64() - output.seconds;
    let first_step = solver.steps();
    let (first_builds, first_sorts) = (solver.list_builds(), solver.particle_sorts());
    let initial = solver.diagnostics();
    let end = case.simulation.end_time;
    let max_steps = case.simulation.max_steps.unwrap_or(u64::MAX);
    let now = solver.time();
    let mut last_restart = now;
    let mut warned_pairing = false;
    for t in case.output_times().into_iter().filter(|&t| t > now) {
        loop {
            if spread.any(monitor.interrupted()) {
                let snapshot = output.last_snapshot(&*solver, &case.output)?;
                output.restart(&*solver)?;
                return Err(RunError::Interrupted {
                    time: solver.time(),
                    step: solver.steps(),
                    snapshot,
                    dir: output.dir.clone(),
                });
            }
            match solver.step_towards(t) {
                Ok(true) if solver.steps() < max_steps => {
                    monitor.step(&*solver, end);
                    if spread.any(monitor.thermo_due()) {
                        monitor.thermo(&*solver, &solver.diagnostics(), end);
                    }
                }
                Ok(_) => break,
                Err(error) => {
                    let snapshot = output.last_snapshot(&*solver, &case.output)?;
                    return Err(RunError::Instability { error, snapshot });
                }
            }
        }
        monitor.step(&*solver, end);
        // Landed on the output time: the time as the case wrote it (0.3, not the 0.30000000000000004
        // of 3 x 0.1), in history.csv and the snapshot alike.
        let time = if solver.time() == t { as_written(t) } else { solver.time() };
        let d = solver.diagnostics();
        output.history_row(&*solver, time, &d)?;
        monitor.output_time(&*solver, &d, end);
        if !warned_pairing && d.closest_pair < PAIRING_WARNING {
            warned_pairing = true;
            if let Some(c) = solver.closest_pair() {
                monitor.message(&pairing_warning(&c, solver.time()));
            }
        }
        output.snapshot(&*solver, time, &case.output)?;
        let last = solver.time() >= end || solver.steps() >= max_steps;
        if restart_due(&case.output, solver.time(), last_restart, last) {
            output.restart(&*solver)?;
            last_restart = solver.time();
        }
        if solver.steps() >= max_steps {
            monitor.message(&format!("stopped at simulation.max_steps = {max_steps}"));
            break;
        }
    }
    let last = solver.diagnostics();
    Ok(Summary {
        steps: solver.steps() - first_step,
        particles: solver.len(),
        wall_seconds: start.elapsed().as_secs_f64(),
        setup_seconds,
        energy: (initial.total_energy(), last.total_energy()),
        snapshots: output.written.clone(),
        output_seconds: output.seconds,
        restarts: output.restarts,
        list_builds: solver.list_builds() - first_builds,
        particle_sorts: solver.particle_sorts() - first_sorts,
        closed: solver.closed(),
    })
}

/// `t` as a case file writes it: the shortest decimal within a few rounding errors of `t`
/// (`0.3` for `3.0 * 0.1`), or `t` itself where none is.
pub fn as_written(t: f64) -> f64 {
    for digits in 1..=15 {
        let written: f64 = format!("{t:.*e}", digits - 1).parse().unwrap_or(t);
        if (written - t).abs() <= 4.0 * f64::EPSILON * t.abs() {
            return written;
        }
    }
    t
}

/// Whether the times `a` and `b` of a run that ends at `scale` are the same output time.
fn same_time(a: f64, b: f64, scale: f64) -> bool {
    (a - b).abs() <= 1e-9 * scale.abs().max(a.abs())
}

/// Whether the restart folder is written at an output time `t` (the last of the run when
/// `last`), the previous one having been written at `previous` (the run's start if none was).
fn restart_due(output: &OutputSection, t: f64, previous: f64, last: bool) -> bool {
    match output.restart {
        RestartPolicy::EveryOutput => last || output.restart_interval.is_none_or(|dt| t >= previous + dt),
        RestartPolicy::End => last,
        RestartPolicy::OnInterrupt => false,
    }
}

/// The warning, once a run, that two particles have come closer than [`PAIRING_WARNING`] of
/// their local spacing.
fn pairing_warning(c: &ClosestPair, time: f64) -> String {
    format!(
        "warning: at t = {}, particles {} and {} are {:.2} of their local spacing apart (the lattice \
         is pairing, the tensile instability, or particles passed through each other: in a gas, \
         Monaghan's pairwise viscosity, viscosity.model = \"monaghan\", or simulation.xsph = 0.5 \
         keep particles from streaming through each other; in a solid in tension, \
         [artificial_stress]); history.csv's closest_pair follows it, and \
         simulation.pairing_limit stops a run there",
        format::number(time),
        c.i,
        c.j,
        c.ratio
    )
}

/// The files of one run's output directory.
struct Output {
    dir: PathBuf,
    xdmf: PathBuf,
    /// `None` in a process that does not write (a split run's ranks but rank 0); it still asks
    /// the solver for everything, since gathering the state takes every process.
    history: Option<History>,
    entries: Vec<XdmfEntry>,
    written: Vec<PathBuf>,
    /// The step of the last snapshot and its path (`None` before the first).
    last: Option<(u64, PathBuf)>,
    /// Seconds spent writing snapshots, restart folders and history rows.
    seconds: f64,
    /// Restart folders written.
    restarts: u64,
    /// The planes of the snapshots' mirrored copies (empty: none written).
    planes: Vec<(usize, f64)>,
}

impl Output {
    fn create(dir: &Path, name: &str, dimension: usize, planes: Vec<(usize, f64)>) -> Result<Self, RunError> {
        let history = History::create(dir, dimension)
            .map_err(|source| RunError::Io { path: dir.join(HISTORY_FILE), source })?;
        Ok(Self {
            xdmf: dir.join(format!("{name}.xdmf")),
            history: Some(history),
            planes,
            ..Self::silent(dir)
        })
    }

    /// The output of a process that does not write.
    fn silent(dir: &Path) -> Self {
        Self {
            dir: dir.to_path_buf(),
            xdmf: PathBuf::new(),
            history: None,
            entries: Vec::new(),
            written: Vec::new(),
            last: None,
            seconds: 0.0,
            restarts: 0,
            planes: Vec::new(),
        }
    }

    /// The output of an earlier run, cut back to what it had written up to time `t` at the times
    /// of `grid` (the run's output times and 0): what an interruption or a step cap wrote
    /// between them goes, so that the snapshots' numbering goes on as in a run never stopped.
    fn reopen(
        dir: &Path,
        name: &str,
        dimension: usize,
        t: f64,
        grid: &[f64],
        planes: Vec<(usize, f64)>,
    ) -> Result<Self, RunError> {
        let io = |path: &Path| {
            let path = path.to_path_buf();
            move |source| RunError::Io { path, source }
        };
        let scale = grid.iter().fold(t.abs(), |a, &b| a.max(b.abs()));
        let keep = |time: f64| {
            (time <= t || same_time(time, t, scale)) && grid.iter().any(|&g| same_time(time, g, scale))
        };
        let history = History::reopen(dir, dimension, keep).map_err(io(&dir.join(HISTORY_FILE)))?;
        let snapshots = snapshots(dir).map_err(io(dir))?;
        let mut entries = Vec::new();
        for p in snapshots {
            let (header, fields) = read_snapshot(&p)?;
            let file_name = p.file_name().and_then(|n| n.to_str()).unwrap_or_default().to_string();
            // Kept only while the numbering has no gap, so that the next one written follows on.
            let mirror = dir.join(mirror_name(&file_name));
            if keep(header.time) && file_name == format!("snapshot_{:04}.h5", entries.len()) {
                let borrowed: Vec<Field<'_>> = fields.iter().map(|f| f.as_field()).collect();
                let mut entry = XdmfEntry::from_snapshot(file_name.clone(), &header, &borrowed);
                if !planes.is_empty() && mirror.exists() {
                    let copies = entry.particles * ((1 << planes.len()) - 1);
                    entry.mirror = Some((mirror_name(&file_name), copies));
                }
                entries.push(entry);
            } else {
                fs::remove_file(&p).map_err(io(&p))?;
                if mirror.exists() {
                    fs::remove_file(&mirror).map_err(io(&mirror))?;
                }
            }
        }
        Ok(Self {
            xdmf: dir.join(format!("{name}.xdmf")),
            history: Some(history),
            entries,
            planes,
            ..Self::silent(dir)
        })
    }

    /// The history row of `solver` at `time` (its time, or the output time as the case wrote it).
    fn history_row(&mut self, solver: &dyn Solver, time: f64, d: &Diagnostics) -> Result<(), RunError> {
        let start = Instant::now();
        let Some(history) = &mut self.history else { return Ok(()) };
        history
            .row(time, solver.steps(), d)
            .map_err(|source| RunError::Io { path: history.path().to_path_buf(), source })?;
        self.seconds += start.elapsed().as_secs_f64();
        Ok(())
    }

    /// The snapshot of `solver`, with `time` in its header.
    fn snapshot(
        &mut self,
        solver: &dyn Solver,
        time: f64,
        section: &OutputSection,
    ) -> Result<PathBuf, RunError> {
        let start = Instant::now();
        let compress = section.compress;
        let state = solver.state();
        let file_name = format!("snapshot_{:04}.h5", self.entries.len());
        let path = self.dir.join(&file_name);
        self.last = Some((solver.steps(), path.clone()));
        if self.history.is_none() {
            return Ok(path);
        }
        let (mut header, fields) = chosen_contents(solver, &state, section.fields.as_deref());
        header.time = time;
        write_snapshot(&path, &header, &fields, compress)?;
        let mut entry = XdmfEntry::from_snapshot(file_name.clone(), &header, &fields);
        if let Some(copies) = sph_io::mirror::mirrored(&fields, header.dimension, &self.planes) {
            let name = mirror_name(&file_name);
            let borrowed: Vec<Field<'_>> = copies.iter().map(|f| f.as_field()).collect();
            write_snapshot(&self.dir.join(&name), &header, &borrowed, compress)?;
            entry.mirror = Some((name, copies.first().map_or(0, |f| f.shape[0])));
        }
        self.entries.push(entry);
        write_xdmf(&self.xdmf, &self.entries)
            .map_err(|source| RunError::Io { path: self.xdmf.clone(), source })?;
        self.written.push(path.clone());
        self.seconds += start.elapsed().as_secs_f64();
        Ok(path)
    }

    /// The history row and snapshot of a run that stops here (interrupted or unstable), unless
    /// the last snapshot is of this very step: one snapshot, one row, whatever stops the run.
    fn last_snapshot(&mut self, solver: &dyn Solver, section: &OutputSection) -> Result<PathBuf, RunError> {
        if let Some((step, path)) = &self.last {
            if *step == solver.steps() {
                return Ok(path.clone());
            }
        }
        let d = solver.diagnostics();
        self.history_row(solver, solver.time(), &d)?;
        self.snapshot(solver, solver.time(), section)
    }

    fn restart(&mut self, solver: &dyn Solver) -> Result<(), RunError> {
        let start = Instant::now();
        if self.history.is_none() {
            solver.restart();
            return Ok(());
        }
        write_restart(&self.dir.join(RESTART_DIR), solver)?;
        self.restarts += 1;
        self.seconds += start.elapsed().as_secs_f64();
        Ok(())
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_restart_folder_is_written_as_output_restart_says() {
        let mut output = OutputSection::default();
        assert!(restart_due(&output, 0.1, 0.0, false), "every output time by default");
        output.restart_interval = Some(0.15);
        assert!(!restart_due(&output, 0.1, 0.0, false), "0.1 after the start is within the interval");
        assert!(restart_due(&output, 0.15, 0.0, false));
        assert!(!restart_due(&output, 0.25, 0.15, false));
        assert!(restart_due(&output, 0.25, 0.15, true), "the end always writes one");
        output.restart_interval = None;
        output.restart = RestartPolicy::End;
        assert!(!restart_due(&output, 0.1, 0.0, false) && restart_due(&output, 0.2, 0.0, true));
        output.restart = RestartPolicy::OnInterrupt;
        assert!(!restart_due(&output, 0.2, 0.0, true), "only the interrupt writes one");
    }

    #[test]
    fn output_times_are_kept_as_the_case_wrote_them() {
        assert_eq!(as_written(3.0 * 0.1), 0.3);
        assert_eq!(as_written(7.0 * 0.1), 0.7);
        assert_eq!(as_written(0.2), 0.2);
        assert_eq!(as_written(0.0), 0.0);
        assert_eq!(as_written(1.0 / 3.0), 1.0 / 3.0, "no short decimal is near a third");
    }
}
