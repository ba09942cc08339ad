//! `sph scaling`: particle-steps per second against particle count and thread count.
//!
//! A case (the 2D block impact of `cases/block.toml` by default) is refined until its particle
//! count is as near as the lattice allows to each target `N`: every spacing of the case
//! (`simulation.spacing` and any body's own) is scaled by one factor, found by a few secant steps
//! on the particle count. Each (size, threads) pair is then measured in a child process, the same
//! `sph` binary re-invoked with a hidden `--probe` option, so that each measurement has a process
//! of its own: its peak resident set (`VmHWM` of `/proc/self/status`) is that size's alone, and no
//! measurement inherits another's heap or warm caches. The child runs the solver in a rayon pool
//! of the given thread count: it builds the scene (not timed), takes the warm-up steps (not
//! timed), then times `--steps` steps; it repeats this from a fresh scene until `--min-seconds`
//! have been timed, so that small sizes are not timed over a few milliseconds, and reports the
//! median repeat. Every size is thus timed over the same steps of its run, which in particle
//! units is the same stage of the flow (the step and the skin both scale with the spacing). It
//! prints one line, which the parent parses.
//!
//! The results go to `scaling.csv` in the output directory and to a generated section of the
//! markdown page beside it (`out/scaling.md` for the default `out/scaling`; `docs/performance.md`
//! with `--docs`), between [`BEGIN_MARKER`] and [`END_MARKER`]; the rest of the page is left as
//! it is. Bad input (a case that does not validate, an empty list, broken markers) exits with
//! code 2 before anything is measured or written.

use std::fmt::Write as _;
use std::io::Write as _;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};
use std::time::Instant;

use serde::Serialize;
use sph_core::case::{Case, CaseError};
use sph_core::scene;
use sph_core::Real;
use sph_io::table::{write_rows, Fixed, Scientific};

use crate::provenance::Provenance;

/// Opens the generated section of the markdown page.
pub const BEGIN_MARKER: &str = "<!-- scaling:begin -->";
/// Closes the generated section of the markdown page.
pub const END_MARKER: &str = "<!-- scaling:end -->";
/// What a child's result line starts with.
const PROBE_TAG: &str = "sph-scaling-probe";
/// The most repeats a child makes to fill `--min-seconds` (a bound for tiny scenes).
const MAX_REPEATS: u64 = 25;

/// What each CSV column holds, for the generated page.
pub const CSV_COLUMNS_DOC: &str = "`case`, `dimension`; `target_particles` (as asked) and `particles` \
(as the lattice gives, boundary particles included), `evolving_particles`; `spacing_scale` (the factor \
applied to every spacing of the case) and `spacing` (`simulation.spacing` after it); `neighbours_per_particle` (listed pairs, skin included, per \
evolving particle, after the warm-up); `threads`; `build_seconds` (scene set-up, not in the timing); \
`warmup_steps`, then `steps` timed, `repeats` times from a fresh scene, the median repeat taking \
`seconds`; `seconds_per_step`; `particle_steps_per_second` \
(evolving particles x steps / seconds) and its inverse `ns_per_particle_step`; `speedup` (throughput \
over the 1-thread throughput at the same size; empty without a 1-thread row); `peak_rss_kib` (the \
child's `VmHWM` after the first repeat) and `baseline_rss_kib` (its `VmHWM` before the case was read); \
`peak_bytes_per_particle` ((peak - baseline) / particles); `status` (`completed`, or `unstable at \
step K` when the scene blew up, timed up to there)";

/// The options of `sph scaling`.
#[derive(clap::Args, Debug, Clone)]
pub struct ScalingArgs {
    /// The case to refine; every spacing in it is scaled by one factor.
    #[arg(default_value = "cases/block.toml")]
    pub case: PathBuf,
    /// Target particle counts, comma-separated (each is met as nearly as the lattice allows).
    #[arg(long, value_delimiter = ',', default_value = "1000,3000,10000,30000,100000,300000,1000000")]
    pub particles: Vec<usize>,
    /// Thread counts, comma-separated; each size is measured on each.
    #[arg(long, value_delimiter = ',', default_value = "1,2")]
    pub threads: Vec<usize>,
    /// MPI rank counts, comma-separated: run each size on each count of ranks (each rank with
    /// each `--threads` count) through `mpirun` of this `sph`, which must be built with
    /// `--features mpi`; prints the table and writes `<output>/ranks.md`.
    #[arg(long, value_delimiter = ',')]
    pub ranks: Vec<usize>,
    /// Steps timed (after the warm-up).
    #[arg(long, default_value_t = 20)]
    pub steps: u64,
    /// Steps taken before timing.
    #[arg(long, default_value_t = 2)]
    pub warmup: u64,
    /// Repeat the measurement from a fresh scene until this much time has been timed (small
    /// scenes; at most 25 repeats); the median repeat is reported.
    #[arg(long, default_value_t = 1.0)]
    pub min_seconds: Real,
    /// Override a case value, as for `sph run` (repeatable).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    pub set: Vec<String>,
    /// Directory for scaling.csv; the markdown page is its sibling `<DIR>.md`
    /// (out/scaling.md for the default).
    #[arg(long, short, default_value = "out/scaling")]
    pub output: PathBuf,
    /// Rewrite the repository's docs: the same as `--output docs/performance`, so the section of
    /// docs/performance.md and docs/performance/scaling.csv (`make scaling-docs`).
    #[arg(long, conflicts_with = "output")]
    pub docs: bool,
    /// Print nothing but errors.
    #[arg(long, short)]
    pub quiet: bool,
    /// Internal: measure the case at this spacing scale, on the one `--threads` count, in this
    /// process, and print one result line (what the parent process runs in each child).
    #[arg(long, hide = true)]
    pub probe: Option<Real>,
}

/// Why a sweep could not be run or its results not written.
#[derive(Debug, thiserror::Error)]
pub enum ScalingError {
    /// The case file could not be read.
    #[error("cannot read the case {path}: {source}")]
    Read {
        /// The case file.
        path: PathBuf,
        /// What went wrong.
        source: std::io::Error,
    },
    /// The case (with the overrides and the spacing scale) does not validate.
    #[error("in {path}: {source}")]
    Case {
        /// The case file.
        path: PathBuf,
        /// The case error, naming the key.
        source: CaseError,
    },
    /// A command-line option is out of range.
    #[error("{option}: {message}")]
    Option {
        /// The option.
        option: &'static str,
        /// What to change.
        message: String,
    },
    /// The markdown page exists but its markers are broken.
    #[error("{path}: {message}")]
    Markers {
        /// The page.
        path: PathBuf,
        /// What is wrong with the markers.
        message: String,
    },
    /// A measurement's child process failed.
    #[error("measuring {particles} particles on {threads} threads: {message}")]
    Probe {
        /// Particles of the size.
        particles: usize,
        /// Threads.
        threads: usize,
        /// What went wrong (the child's error output).
        message: String,
    },
    /// An output file could not be written.
    #[error("cannot write {path}: {source}")]
    Write {
        /// The file.
        path: PathBuf,
        /// What went wrong.
        source: std::io::Error,
    },
}

impl ScalingError {
    /// The process exit code: 2 for bad input, 1 for a failed measurement or output.
    pub fn exit_code(&self) -> u8 {
        match self {
            Self::Write { .. } | Self::Probe { .. } => 1,
            _ => 2,
        }
    }
}

/// One size of the sweep: the spacing scale that gives it and what it gives.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Size {
    /// The particle count asked for.
    pub target: usize,
    /// The factor applied to every spacing of the case.
    pub scale: Real,
    /// Particles, boundary ones included.
    pub particles: usize,
    /// Evolving particles.
    pub evolving: usize,
    /// `simulation.spacing` after scaling.
    pub spacing: Real,
}

/// What one child measured.
#[derive(Clone, Debug, PartialEq)]
pub struct Probe {
    /// Particles, boundary ones included.
    pub particles: usize,
    /// Evolving particles.
    pub evolving: usize,
    /// Listed neighbour pairs after the warm-up.
    pub pairs: usize,
    /// Seconds to build the scene.
    pub build_seconds: Real,
    /// Warm-up steps taken.
    pub warmup_steps: u64,
    /// Steps timed per repeat.
    pub steps: u64,
    /// Repeats from a fresh scene.
    pub repeats: u64,
    /// Seconds of the timed steps in the median repeat.
    pub seconds: Real,
    /// `VmHWM` before the case was read, KiB.
    pub baseline_kib: u64,
    /// `VmHWM` after the first repeat's last step, KiB.
    pub peak_kib: u64,
    /// `None` when the steps completed; the failing step otherwise.
    pub unstable_at: Option<u64>,
}

impl Probe {
    /// The result line a child prints.
    pub fn line(&self) -> String {
        format!(
            "{PROBE_TAG} particles={} evolving={} pairs={} build_seconds={:e} warmup_steps={} steps={} \
             repeats={} seconds={:e} baseline_kib={} peak_kib={} unstable_at={}",
            self.particles,
            self.evolving,
            self.pairs,
            self.build_seconds,
            self.warmup_steps,
            self.steps,
            self.repeats,
            self.seconds,
            self.baseline_kib,
            self.peak_kib,
            self.unstable_at.map_or_else(|| "-".to_string(), |s| s.to_string())
        )
    }

    /// Reads the result line out of a child's output.
    pub fn parse(output: &str) -> Option<Self> {
        let line = output.lines().find(|l| l.starts_with(PROBE_TAG))?;
        let field = |key: &str| {
            line.split_whitespace().find_map(|kv| kv.strip_prefix(key).and_then(|v| v.strip_prefix('=')))
        };
        let int = |key: &str| field(key)?.parse::<u64>().ok();
        Some(Self {
            particles: int("particles")? as usize,
            evolving: int("evolving")? as usize,
            pairs: int("pairs")? as usize,
            build_seconds: field("build_seconds")?.parse().ok()?,
            warmup_steps: int("warmup_steps")?,
            steps: int("steps")?,
            repeats: int("repeats")?,
            seconds: field("seconds")?.parse().ok()?,
            baseline_kib: int("baseline_kib")?,
            peak_kib: int("peak_kib")?,
            unstable_at: match field("unstable_at")? {
                "-" => None,
                s => Some(s.parse().ok()?),
            },
        })
    }
}

/// One row of the results: a size measured on a thread count.
#[derive(Clone, Debug, PartialEq)]
pub struct Measurement {
    /// The size.
    pub size: Size,
    /// Threads.
    pub threads: usize,
    /// What the child measured.
    pub probe: Probe,
    /// Throughput over the 1-thread throughput of the same size, when there is one.
    pub speedup: Option<Real>,
}

impl Measurement {
    /// Particle-steps per second (evolving particles).
    pub fn throughput(&self) -> Real {
        self.probe.evolving as Real * self.probe.steps as Real / self.probe.seconds.max(1e-12)
    }

    /// Nanoseconds per particle-step.
    pub fn ns_per_particle_step(&self) -> Real {
        1e9 / self.throughput().max(1e-12)
    }

    /// Seconds per step.
    pub fn seconds_per_step(&self) -> Real {
        self.probe.seconds / self.probe.steps.max(1) as Real
    }

    /// Listed neighbours per evolving particle.
    pub fn neighbours(&self) -> Real {
        self.probe.pairs as Real / self.probe.evolving.max(1) as Real
    }

    /// Growth of the peak resident set over the baseline, per particle, bytes.
    pub fn bytes_per_particle(&self) -> Real {
        self.probe.peak_kib.saturating_sub(self.probe.baseline_kib) as Real * 1024.0
            / self.probe.particles.max(1) as Real
    }

    /// `completed` or `unstable at step K`.
    pub fn status(&self) -> String {
        match self.probe.unstable_at {
            None => "completed".into(),
            Some(s) => format!("unstable at step {s}"),
        }
    }
}

/// A validated sweep.
#[derive(Clone, Debug)]
pub struct Plan {
    /// The case file.
    pub path: PathBuf,
    /// Its text.
    pub text: String,
    /// The options.
    pub args: ScalingArgs,
    /// Targets, ascending, without repeats.
    pub targets: Vec<usize>,
    /// Thread counts, ascending, without repeats.
    pub threads: Vec<usize>,
    /// The markdown page, `<output>.md`.
    pub page: PathBuf,
}

impl Plan {
    /// Reads the case, checks the options, the case and the page's markers, so that bad input
    /// is reported before anything runs.
    pub fn new(args: &ScalingArgs) -> Result<Self, ScalingError> {
        let mut args = args.clone();
        if args.docs {
            args.output = PathBuf::from(crate::page::DOCS_OUTPUT);
        }
        let path = args.case.clone();
        let text = std::fs::read_to_string(&path)
            .map_err(|source| ScalingError::Read { path: path.clone(), source })?;
        let sorted = |v: &[usize]| {
            let mut v = v.to_vec();
            v.sort_unstable();
            v.dedup();
            v
        };
        let (targets, threads) = (sorted(&args.particles), sorted(&args.threads));
        if targets.first().is_none_or(|&n| n < 1) {
            return Err(ScalingError::Option {
                option: "--particles",
                message: "give particle counts of at least 1, e.g. 1000,10000,100000".into(),
            });
        }
        if threads.first().is_none_or(|&t| t < 1) {
            return Err(ScalingError::Option {
                option: "--threads",
                message: "give counts of at least 1, e.g. 1,2".into(),
            });
        }
        if args.steps < 1 {
            return Err(ScalingError::Option { option: "--steps", message: "time at least one step".into() });
        }
        if !(args.min_seconds >= 0.0 && args.min_seconds.is_finite()) {
            return Err(ScalingError::Option {
                option: "--min-seconds",
                message: "must be a finite number >= 0".into(),
            });
        }
        let page = page_path(&args.output)?;
        let plan = Self { path, text, args, targets, threads, page };
        plan.case(1.0)?;
        if let Ok(existing) = std::fs::read_to_string(&plan.page) {
            splice(Some(&existing), "")
                .map_err(|message| ScalingError::Markers { path: plan.page.clone(), message })?;
        }
        Ok(plan)
    }

    /// The case with the user's overrides and every spacing scaled by `scale`, validated.
    pub fn case(&self, scale: Real) -> Result<Case, ScalingError> {
        let err = |source| ScalingError::Case { path: self.path.clone(), source };
        let mut case = Case::from_toml_str(&self.text, &self.args.set).map_err(err)?;
        case.simulation.spacing *= scale;
        for body in &mut case.bodies {
            body.spacing = body.spacing.map(|s| s * scale);
        }
        case.validate().map_err(err)?;
        Ok(case)
    }

    /// The spacing scale whose particle count is nearest `target`: secant steps on
    /// `log N = c - D log scale` from the case's own spacing, keeping the nearest count seen.
    pub fn size(&self, target: usize) -> Result<Size, ScalingError> {
        let count = |scale: Real| -> Result<Size, ScalingError> {
            let case = self.case(scale)?;
            let (particles, evolving) = particle_count(&case)
                .map_err(|source| ScalingError::Case { path: self.path.clone(), source })?;
            Ok(Size { target, scale, particles, evolving, spacing: case.simulation.spacing })
        };
        let base = count(1.0)?;
        let dimension = self.case(1.0)?.simulation.dimension as Real;
        let miss = |s: &Size| (s.particles as Real - target as Real).abs();
        let mut best = base;
        let mut scale = (base.particles.max(1) as Real / target as Real).powf(1.0 / dimension);
        for _ in 0..8 {
            let size = count(scale)?;
            if miss(&size) < miss(&best) {
                best = size;
            }
            if size.particles == target || size.particles == 0 {
                break;
            }
            scale *= (size.particles as Real / target as Real).powf(1.0 / dimension);
        }
        Ok(best)
    }
}

/// Particles (boundary ones included) and evolving particles of a case, without building it.
fn particle_count(case: &Case) -> Result<(usize, usize), CaseError> {
    fn of<const D: usize>(case: &Case) -> Result<(usize, usize), CaseError> {
        scene::particles::<D>(case).map(|(p, _)| (p.len(), p.active))
    }
    match case.simulation.dimension {
        1 => of::<1>(case),
        2 => of::<2>(case),
        3 => of::<3>(case),
        d => Err(CaseError::at("simulation.dimension", format!("must be 1, 2 or 3, not {d}"))),
    }
}

/// `<dir>.md` beside the output directory `dir` (see [`crate::page::page_path`]).
pub fn page_path(output: &Path) -> Result<PathBuf, ScalingError> {
    crate::page::page_path(output).map_err(|message| ScalingError::Option { option: "--output", message })
}

/// A field of `/proc/self/status` in KiB (`VmHWM`, `VmRSS`); 0 where there is none.
pub fn status_kib(field: &str) -> u64 {
    std::fs::read_to_string("/proc/self/status")
        .ok()
        .and_then(|s| {
            let line = s.lines().find(|l| l.starts_with(field) && l[field.len()..].starts_with(':'))?;
            line[field.len() + 1..].split_whitespace().next()?.parse().ok()
        })
        .unwrap_or(0)
}

/// The child's work: the case at `scale` on `threads` threads, measured in this process.
pub fn probe(plan: &Plan, scale: Real, threads: usize) -> Result<Probe, ScalingError> {
    let baseline_kib = status_kib("VmHWM");
    let case = plan.case(scale)?;
    let pool = rayon::ThreadPoolBuilder::new().num_threads(threads).build().map_err(|e| {
        ScalingError::Option { option: "--threads", message: format!("cannot start {threads} threads: {e}") }
    })?;
    let args = &plan.args;
    let mut probe = pool.install(|| -> Result<Probe, ScalingError> {
        let mut probe = Probe {
            particles: 0,
            evolving: 0,
            pairs: 0,
            build_seconds: 0.0,
            warmup_steps: 0,
            steps: 0,
            repeats: 0,
            seconds: 0.0,
            baseline_kib,
            peak_kib: 0,
            unstable_at: None,
        };
        let mut repeats: Vec<Real> = Vec::new();
        while repeats.is_empty()
            || (repeats.iter().sum::<Real>() < args.min_seconds && (repeats.len() as u64) < MAX_REPEATS)
        {
            let start = Instant::now();
            let mut solver = scene::build(&case)
                .map_err(|source| ScalingError::Case { path: plan.path.clone(), source })?;
            if repeats.is_empty() {
                probe.build_seconds = start.elapsed().as_secs_f64();
                (probe.particles, probe.evolving) = (solver.len(), solver.active());
            }
            probe.warmup_steps = 0;
            for _ in 0..args.warmup {
                if let Err(e) = solver.step() {
                    probe.unstable_at = Some(e.step);
                    return Ok(probe);
                }
                probe.warmup_steps += 1;
            }
            probe.pairs = solver.pairs();
            probe.steps = 0;
            let start = Instant::now();
            while probe.steps < args.steps {
                if let Err(e) = solver.step() {
                    probe.unstable_at = Some(e.step);
                    break;
                }
                probe.steps += 1;
            }
            repeats.push(start.elapsed().as_secs_f64());
            if repeats.len() == 1 {
                // This size's own peak: later repeats may fragment the heap and raise it.
                probe.peak_kib = status_kib("VmHWM");
            }
            drop(solver);
            if probe.unstable_at.is_some() {
                break;
            }
        }
        probe.repeats = repeats.len() as u64;
        repeats.sort_by(Real::total_cmp);
        probe.seconds = repeats[repeats.len() / 2];
        Ok(probe)
    })?;
    if probe.peak_kib == 0 {
        probe.peak_kib = status_kib("VmHWM");
    }
    Ok(probe)
}

/// Measures one size on one thread count in a child process (this binary with `--probe`).
fn measure_in_child(plan: &Plan, size: &Size, threads: usize) -> Result<Probe, ScalingError> {
    let failed = |message: String| ScalingError::Probe { particles: size.particles, threads, message };
    let exe = std::env::current_exe().map_err(|e| failed(format!("cannot find the sph binary: {e}")))?;
    let a = &plan.args;
    let mut command = Command::new(exe);
    command
        .arg("scaling")
        .arg(&plan.path)
        .arg(format!("--probe={}", size.scale))
        .arg(format!("--threads={threads}"))
        .arg(format!("--steps={}", a.steps))
        .arg(format!("--warmup={}", a.warmup))
        .arg(format!("--min-seconds={}", a.min_seconds));
    for s in &a.set {
        command.arg(format!("--set={s}"));
    }
    let output = command.output().map_err(|e| failed(format!("cannot start the child process: {e}")))?;
    let stdout = String::from_utf8_lossy(&output.stdout);
    match (output.status.success(), Probe::parse(&stdout)) {
        (true, Some(p)) => Ok(p),
        _ => Err(failed(format!(
            "the child process exited with {}: {}",
            output.status,
            String::from_utf8_lossy(&output.stderr).trim()
        ))),
    }
}

/// Fills each measurement's speed-up over the 1-thread measurement of its size.
pub fn fill_speedups(rows: &mut [Measurement]) {
    let serial: Vec<(usize, Real)> =
        rows.iter().filter(|m| m.threads == 1).map(|m| (m.size.target, m.throughput())).collect();
    for m in rows.iter_mut() {
        m.speedup = serial.iter().find(|(n, _)| *n == m.size.target).map(|(_, t)| m.throughput() / t);
    }
}

/// The whole sweep: each size (smallest first) on each thread count, the CSV rewritten after each
/// measurement (so an interrupted sweep keeps what it did).
pub fn sweep(plan: &Plan, progress: &mut dyn FnMut(&str)) -> Result<Vec<Measurement>, ScalingError> {
    std::fs::create_dir_all(&plan.args.output)
        .map_err(|source| ScalingError::Write { path: plan.args.output.clone(), source })?;
    let csv_path = plan.args.output.join("scaling.csv");
    let mut rows: Vec<Measurement> = Vec::new();
    for &target in &plan.targets {
        let size = plan.size(target)?;
        for &threads in &plan.threads {
            progress(&format!("N = {:>8} (target {target}), {threads} thread(s): ", size.particles));
            let probe = measure_in_child(plan, &size, threads)?;
            rows.push(Measurement { size, threads, probe, speedup: None });
            fill_speedups(&mut rows);
            let m = rows.last().expect("just pushed");
            progress(&format!(
                "{} steps in {:.3} s (median of {}), {:.3e} particle-steps/s, {:.1} ns/particle-step{}, {:.0} B/particle{}\n",
                m.probe.steps,
                m.probe.seconds,
                m.probe.repeats,
                m.throughput(),
                m.ns_per_particle_step(),
                m.speedup.filter(|_| threads != 1).map(|s| format!(", speed-up {s:.2}")).unwrap_or_default(),
                m.bytes_per_particle(),
                if m.probe.unstable_at.is_some() { format!(", {}", m.status()) } else { String::new() }
            ));
            write_csv(&csv_path, plan, &rows)?;
        }
    }
    Ok(rows)
}

fn write_file(path: &Path, text: &str) -> Result<(), ScalingError> {
    std::fs::write(path, text).map_err(|source| ScalingError::Write { path: path.to_path_buf(), source })
}

/// One row of `scaling.csv` (its columns, in order, are documented in [`CSV_COLUMNS_DOC`]).
#[derive(Serialize)]
struct CsvRow {
    case: String,
    dimension: usize,
    target_particles: usize,
    particles: usize,
    evolving_particles: usize,
    spacing_scale: Real,
    spacing: Real,
    neighbours_per_particle: Fixed<3>,
    threads: usize,
    build_seconds: Fixed<6>,
    warmup_steps: u64,
    steps: u64,
    repeats: u64,
    seconds: Fixed<6>,
    seconds_per_step: Scientific<6>,
    particle_steps_per_second: Scientific<6>,
    ns_per_particle_step: Fixed<3>,
    speedup: Option<Fixed<3>>,
    peak_rss_kib: u64,
    baseline_rss_kib: u64,
    peak_bytes_per_particle: Fixed<1>,
    status: String,
}

/// Writes `scaling.csv` to `path`: a header, then one row per measurement.
pub fn write_csv(path: &Path, plan: &Plan, rows: &[Measurement]) -> Result<(), ScalingError> {
    let dimension = plan.case(1.0).map_or(0, |c| c.simulation.dimension);
    let rows = rows.iter().map(|m| CsvRow {
        case: plan.path.display().to_string(),
        dimension,
        target_particles: m.size.target,
        particles: m.probe.particles,
        evolving_particles: m.probe.evolving,
        spacing_scale: m.size.scale,
        spacing: m.size.spacing,
        neighbours_per_particle: Fixed(m.neighbours()),
        threads: m.threads,
        build_seconds: Fixed(m.probe.build_seconds),
        warmup_steps: m.probe.warmup_steps,
        steps: m.probe.steps,
        repeats: m.probe.repeats,
        seconds: Fixed(m.probe.seconds),
        seconds_per_step: Scientific(m.seconds_per_step()),
        particle_steps_per_second: Scientific(m.throughput()),
        ns_per_particle_step: Fixed(m.ns_per_particle_step()),
        speedup: m.speedup.map(Fixed),
        peak_rss_kib: m.probe.peak_kib,
        baseline_rss_kib: m.probe.baseline_kib,
        peak_bytes_per_particle: Fixed(m.bytes_per_particle()),
        status: m.status(),
    });
    write_rows(path, rows).map_err(|source| ScalingError::Write { path: path.to_path_buf(), source })
}

/// Replaces this command's section of the page `existing` (see [`crate::page::splice`]); a new
/// page holds just the section.
pub fn splice(existing: Option<&str>, section: &str) -> Result<String, String> {
    crate::page::splice(existing, (BEGIN_MARKER, END_MARKER), section, |marked| {
        format!("# Performance\n\n## Scaling\n\n{marked}\n")
    })
}

/// The generated section: provenance, method, the table and the findings.
pub fn section(plan: &Plan, rows: &[Measurement], provenance: &Provenance) -> String {
    let a = &plan.args;
    let dir = a.output.file_name().and_then(|n| n.to_str()).unwrap_or("performance");
    let overrides = if a.set.is_empty() { "none".to_string() } else { format!("`{}`", a.set.join("`, `")) };
    let mut out =
        String::from("_Generated by `sph scaling`; rerun it rather than editing between the markers._\n\n");
    let _ = writeln!(out, "- Command: `{}`", provenance.command);
    let _ = writeln!(
        out,
        "- Date {} (UTC); machine: {} logical cores (`nproc`){}; one measurement at a time, each in a \
         process of its own, with whatever else the machine was running.",
        provenance.date,
        provenance.cores,
        provenance.cpu.as_ref().map(|c| format!(", {c}")).unwrap_or_default()
    );
    let _ = writeln!(
        out,
        "- Case `{}` (overrides {overrides}), every spacing scaled by one factor so that the particle count \
         is as near each target as the lattice allows. Per size and thread count, a child `sph` process \
         builds the scene (not timed), takes {} warm-up steps (not timed) and times the next {} steps, \
         repeating this from a fresh scene until {} s have been timed (at most {MAX_REPEATS} times); the \
         median repeat counts. Throughput = evolving particles x steps / wall time of those steps; every size \
         is timed over the same steps of its run, the same stage of the flow in particle units. Memory: the \
         child's peak resident set (`VmHWM` in /proc/self/status) after the first repeat, less its peak \
         before the case was read, per particle.",
        plan.path.display(),
        a.warmup,
        a.steps,
        a.min_seconds
    );
    let _ = writeln!(out, "- Data: [`scaling.csv`]({dir}/scaling.csv), one row per size and thread count; columns: {CSV_COLUMNS_DOC}.\n");
    out += "| particles | neighbours | threads | steps x repeats | ms / step | particle-steps/s | ns / particle-step | speed-up | peak RSS MiB | bytes / particle |\n";
    out += "|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for m in rows {
        let unstable =
            if m.probe.unstable_at.is_some() { format!(" ({})", m.status()) } else { String::new() };
        let _ = writeln!(
            out,
            "| {} | {:.1} | {} | {} x {}{unstable} | {:.3} | {:.3e} | {:.0} | {} | {:.1} | {:.0} |",
            m.probe.particles,
            m.neighbours(),
            m.threads,
            m.probe.steps,
            m.probe.repeats,
            1e3 * m.seconds_per_step(),
            m.throughput(),
            m.ns_per_particle_step(),
            m.speedup.filter(|_| m.threads != 1).map(|s| format!("{s:.2}")).unwrap_or_else(|| "-".into()),
            m.probe.peak_kib as Real / 1024.0,
            m.bytes_per_particle()
        );
    }
    out += "\n";
    out += &findings(rows).join(" ");
    out += "\n";
    out
}

/// Sentences computed from the measurements: the best throughput on each thread count, the
/// speed-up range, the cost per particle-step from the smallest to the largest size, and the
/// memory per particle at the largest.
pub fn findings(rows: &[Measurement]) -> Vec<String> {
    let mut out = Vec::new();
    let mut threads: Vec<usize> = rows.iter().map(|m| m.threads).collect();
    threads.sort_unstable();
    threads.dedup();
    for &t in &threads {
        let on_t: Vec<&Measurement> =
            rows.iter().filter(|m| m.threads == t && m.probe.unstable_at.is_none()).collect();
        let (Some(best), Some(small), Some(large)) =
            (on_t.iter().max_by(|a, b| a.throughput().total_cmp(&b.throughput())), on_t.first(), on_t.last())
        else {
            continue;
        };
        out.push(format!(
            "On {t} thread{}: at most {:.3e} particle-steps/s (N = {}); {:.0} ns per particle-step at N = {} and \
             {:.0} at N = {}.",
            if t == 1 { "" } else { "s" },
            best.throughput(),
            best.probe.particles,
            small.ns_per_particle_step(),
            small.probe.particles,
            large.ns_per_particle_step(),
            large.probe.particles
        ));
    }
    let speedups: Vec<(Real, &Measurement)> =
        rows.iter().filter(|m| m.threads != 1).filter_map(|m| m.speedup.map(|s| (s, m))).collect();
    if let (Some(lo), Some(hi)) = (
        speedups.iter().min_by(|a, b| a.0.total_cmp(&b.0)),
        speedups.iter().max_by(|a, b| a.0.total_cmp(&b.0)),
    ) {
        out.push(format!(
            "Speed-up over 1 thread: {:.2} (N = {}, {} threads) to {:.2} (N = {}, {} threads).",
            lo.0, lo.1.probe.particles, lo.1.threads, hi.0, hi.1.probe.particles, hi.1.threads
        ));
    }
    if let Some(largest) = rows.iter().max_by_key(|m| m.probe.particles) {
        out.push(format!(
            "Peak memory at N = {}: {:.0} MiB, {:.0} bytes per particle over the process's own {:.0} MiB.",
            largest.probe.particles,
            largest.probe.peak_kib as Real / 1024.0,
            largest.bytes_per_particle(),
            largest.probe.baseline_kib as Real / 1024.0
        ));
    }
    out
}

/// Writes the CSV and the page's section.
pub fn write_outputs(plan: &Plan, rows: &[Measurement], provenance: &Provenance) -> Result<(), ScalingError> {
    write_csv(&plan.args.output.join("scaling.csv"), plan, rows)?;
    let existing = std::fs::read_to_string(&plan.page).ok();
    let page = splice(existing.as_deref(), &section(plan, rows, provenance))
        .map_err(|message| ScalingError::Markers { path: plan.page.clone(), message })?;
    write_file(&plan.page, &page)
}

/// `sph scaling`: validates, sweeps (progress on stderr unless `quiet`), writes the outputs, and
/// returns the exit code (0; 2 for bad input; 1 for a failed measurement or output). With
/// `--probe`, measures one configuration and prints its result line instead.
pub fn command(args: &ScalingArgs) -> ExitCode {
    let provenance = Provenance::now();
    let result = Plan::new(args).and_then(|plan| {
        if let Some(scale) = args.probe {
            let [threads] = plan.threads[..] else {
                return Err(ScalingError::Option {
                    option: "--threads",
                    message: "--probe takes one thread count".into(),
                });
            };
            println!("{}", probe(&plan, scale, threads)?.line());
            return Ok(None);
        }
        if !args.quiet {
            eprintln!(
                "{}: N = {}; threads {}",
                plan.path.display(),
                plan.targets.iter().map(|n| n.to_string()).collect::<Vec<_>>().join(", "),
                plan.threads.iter().map(|n| n.to_string()).collect::<Vec<_>>().join(", ")
            );
        }
        let rows = sweep(&plan, &mut |piece: &str| {
            if !args.quiet {
                let mut err = std::io::stderr();
                let _ = err.write_all(piece.as_bytes()).and_then(|()| err.flush());
            }
        })?;
        write_outputs(&plan, &rows, &provenance)?;
        Ok(Some(plan))
    });
    match result {
        Ok(Some(plan)) => {
            if !args.quiet {
                eprintln!("wrote {}/scaling.csv and {}", plan.args.output.display(), plan.page.display());
            }
            ExitCode::SUCCESS
        }
        Ok(None) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(e.exit_code())
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_probe_line_reads_back() {
        let p = Probe {
            particles: 1234,
            evolving: 1200,
            pairs: 30_000,
            build_seconds: 0.012_5,
            warmup_steps: 2,
            steps: 20,
            repeats: 3,
            seconds: 1.0 / 3.0,
            baseline_kib: 4000,
            peak_kib: 9000,
            unstable_at: None,
        };
        assert_eq!(Probe::parse(&format!("noise\n{}\n", p.line())), Some(p.clone()));
        let q = Probe { unstable_at: Some(7), ..p };
        assert_eq!(Probe::parse(&q.line()), Some(q));
        assert_eq!(Probe::parse("nothing here"), None);
    }

    #[test]
    fn the_peak_resident_set_is_read() {
        if Path::new("/proc/self/status").exists() {
            assert!(status_kib("VmHWM") > 0);
            assert!(status_kib("VmRSS") > 0);
        }
        assert_eq!(status_kib("NoSuchField"), 0);
    }
}
