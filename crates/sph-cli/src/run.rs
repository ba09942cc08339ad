//! Running a case: the solver loop, snapshots at the output times, `history.csv`, the XDMF
//! index, and the summary. Everything that can be checked is checked before the output
//! directory is created, so bad input writes nothing.

use std::fs;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

use sph_core::case::Case;
use sph_core::scene::{self, Solver};
use sph_core::{Diagnostics, Instability};

use crate::snapshot::{write_snapshot, Field, FieldData, Header, SnapshotError};
use crate::xdmf::{write_xdmf, XdmfEntry};

/// Why a run stopped early.
#[derive(Debug, thiserror::Error)]
pub enum RunError {
    /// The case cannot be run (exit code 2).
    #[error("{0}")]
    Case(#[from] sph_core::case::CaseError),
    /// The run went unstable (exit code 3); a last snapshot was written.
    #[error("{error} (last snapshot: {})", snapshot.display())]
    Instability {
        /// What went wrong.
        error: Instability,
        /// The snapshot written for inspection.
        snapshot: PathBuf,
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
    /// Steps taken.
    pub steps: u64,
    /// Particles (boundary particles included).
    pub particles: usize,
    /// Wall-clock seconds of the solver loop (output included).
    pub wall_seconds: f64,
    /// Total energy at the start and at the end.
    pub energy: (f64, f64),
    /// The snapshots written.
    pub snapshots: Vec<PathBuf>,
}

impl Summary {
    /// Particle-steps per second.
    pub fn particle_steps_per_second(&self) -> f64 {
        self.particles as f64 * self.steps as f64 / self.wall_seconds.max(1e-12)
    }

    /// Relative total-energy change over the run.
    pub fn energy_drift(&self) -> f64 {
        (self.energy.1 - self.energy.0) / self.energy.0.abs().max(1e-300)
    }
}

/// The output directory of a case: `--output`, else `output.directory`, else `out/<name>`.
pub fn output_directory(case: &Case, override_dir: Option<&Path>, default_name: &str) -> PathBuf {
    if let Some(dir) = override_dir {
        return dir.to_path_buf();
    }
    if let Some(dir) = &case.output.directory {
        return PathBuf::from(dir);
    }
    Path::new("out").join(case.simulation.name.as_deref().unwrap_or(default_name))
}

/// Runs `case`, writing into `dir`; `log` receives progress lines.
pub fn run(case: &Case, dir: &Path, mut log: impl FnMut(&str)) -> Result<Summary, RunError> {
    let mut solver = scene::build(case)?;
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| RunError::Io { path, source }
    };
    fs::create_dir_all(dir).map_err(io(dir))?;
    fs::write(dir.join("run.toml"), case.to_toml()).map_err(io(&dir.join("run.toml")))?;
    let name = case.simulation.name.clone().unwrap_or_else(|| "run".into());
    let mut output = Output::new(dir, &name, solver.dimension())?;

    let start = Instant::now();
    let initial = solver.diagnostics();
    output.history_row(&*solver, &initial)?;
    output.snapshot(&*solver, case.output.compress)?;
    let mut last_log = Instant::now();
    let max_steps = case.simulation.max_steps.unwrap_or(u64::MAX);
    for t in case.output_times() {
        loop {
            match solver.step_towards(t) {
                Ok(true) if solver.steps() < max_steps => {}
                Ok(_) => break,
                Err(error) => {
                    let snapshot = output.snapshot(&*solver, case.output.compress)?;
                    return Err(RunError::Instability { error, snapshot });
                }
            }
            if last_log.elapsed().as_secs_f64() > 2.0 {
                last_log = Instant::now();
                log(&format!(
                    "t = {:.6e} / {:.6e}, step {}, dt = {:.3e}",
                    solver.time(),
                    case.simulation.end_time,
                    solver.steps(),
                    solver.next_dt()
                ));
            }
        }
        let d = solver.diagnostics();
        output.history_row(&*solver, &d)?;
        output.snapshot(&*solver, case.output.compress)?;
        if solver.steps() >= max_steps {
            log(&format!("stopped at simulation.max_steps = {max_steps}"));
            break;
        }
    }
    let last = solver.diagnostics();
    Ok(Summary {
        steps: solver.steps(),
        particles: solver.len(),
        wall_seconds: start.elapsed().as_secs_f64(),
        energy: (initial.total_energy(), last.total_energy()),
        snapshots: output.written.clone(),
    })
}

/// The files of one run's output directory.
struct Output {
    dir: PathBuf,
    xdmf: PathBuf,
    history: fs::File,
    entries: Vec<XdmfEntry>,
    written: Vec<PathBuf>,
    dimension: usize,
}

impl Output {
    fn new(dir: &Path, name: &str, dimension: usize) -> Result<Self, RunError> {
        let path = dir.join("history.csv");
        let mut history =
            fs::File::create(&path).map_err(|source| RunError::Io { path: path.clone(), source })?;
        let axes = ["x", "y", "z"];
        let momentum: Vec<String> = axes[..dimension].iter().map(|a| format!("momentum_{a}")).collect();
        writeln!(
            history,
            "time,step,mass,{},kinetic_energy,internal_energy,total_energy",
            momentum.join(",")
        )
        .map_err(|source| RunError::Io { path, source })?;
        Ok(Self {
            dir: dir.to_path_buf(),
            xdmf: dir.join(format!("{name}.xdmf")),
            history,
            entries: Vec::new(),
            written: Vec::new(),
            dimension,
        })
    }

    fn history_row(&mut self, solver: &dyn Solver, d: &Diagnostics) -> Result<(), RunError> {
        let momentum: Vec<String> =
            d.momentum[..self.dimension].iter().map(|m| format!("{m:.17e}")).collect();
        writeln!(
            self.history,
            "{:.17e},{},{:.17e},{},{:.17e},{:.17e},{:.17e}",
            solver.time(),
            solver.steps(),
            d.mass,
            momentum.join(","),
            d.kinetic_energy,
            d.internal_energy,
            d.total_energy()
        )
        .and_then(|_| self.history.flush())
        .map_err(|source| RunError::Io { path: self.dir.join("history.csv"), source })
    }

    fn snapshot(&mut self, solver: &dyn Solver, compress: bool) -> Result<PathBuf, RunError> {
        let s = solver.state();
        let (n, d) = (solver.len(), s.dimension);
        let header = Header {
            time: solver.time(),
            step: solver.steps(),
            dimension: d,
            formulation: solver.formulation().to_string(),
            kernel: solver.kernel().to_string(),
        };
        let fields = [
            Field { name: "position", shape: vec![n, d], data: FieldData::Real(&s.position) },
            Field { name: "velocity", shape: vec![n, d], data: FieldData::Real(&s.velocity) },
            Field { name: "density", shape: vec![n], data: FieldData::Real(&s.density) },
            Field { name: "pressure", shape: vec![n], data: FieldData::Real(&s.pressure) },
            Field { name: "internal_energy", shape: vec![n], data: FieldData::Real(&s.internal_energy) },
            Field { name: "mass", shape: vec![n], data: FieldData::Real(&s.mass) },
            Field { name: "smoothing_length", shape: vec![n], data: FieldData::Real(&s.smoothing_length) },
            Field { name: "body", shape: vec![n], data: FieldData::Integer(&s.body) },
        ];
        let file_name = format!("snapshot_{:04}.h5", self.entries.len());
        let path = self.dir.join(&file_name);
        write_snapshot(&path, &header, &fields, compress)?;
        self.entries.push(XdmfEntry::from_snapshot(file_name, &header, &fields));
        write_xdmf(&self.xdmf, &self.entries)
            .map_err(|source| RunError::Io { path: self.xdmf.clone(), source })?;
        self.written.push(path.clone());
        Ok(path)
    }
}
