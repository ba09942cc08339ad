//! The `sph` command: run, check, inspect and restart cases.
//!
//! Exit codes: 0 success, 1 an output error, 2 bad input (case, arguments, output directory),
//! 3 the run went unstable, 130 interrupted by Ctrl-C.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::process::ExitCode;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::Arc;
use std::time::{Duration, Instant};

use clap::{Args, Parser, Subcommand};
use sph_cli::run::{self, Monitor, RunError, Summary};
use sph_core::case::Case;
use sph_core::scene::{self, Solver};
use sph_io::snapshot::{read_snapshot, OwnedData};

/// A smoothed particle hydrodynamics solver with the conventional and the moving-referential-
/// frame (Vignjevic et al. 2009) formulations. `sph CASE.toml` runs a case.
#[derive(Parser, Debug)]
#[command(name = "sph", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run a case (the default: `sph CASE.toml` is `sph run CASE.toml`).
    Run {
        /// The case file (TOML); see cases/ and docs/cases.md.
        case: PathBuf,
        /// Write the output here instead of the case's `output.directory` (default `out/<name>`).
        #[arg(long, short)]
        output: Option<PathBuf>,
        /// Replace the run files in an output directory that holds something else.
        #[arg(long)]
        force: bool,
        #[command(flatten)]
        common: Common,
    },
    /// Validate a case and print what it resolves to; writes nothing.
    Check {
        /// The case file (TOML).
        case: PathBuf,
        /// Override a case value (as for `run`).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
    },
    /// Print a snapshot's header and fields.
    Info {
        /// An HDF5 snapshot written by `sph run`.
        snapshot: PathBuf,
    },
    /// Continue a run from the restart file in its output directory.
    Restart {
        /// The output directory of an earlier (interrupted or shorter) run.
        dir: PathBuf,
        #[command(flatten)]
        common: Common,
    },
    /// Run time against error: sweep resolutions, formulations and kernels of a 1D Riemann
    /// problem (cases/sod.toml), writing out/convergence/convergence.{csv,svg} and a section of
    /// out/convergence.md (with --docs: docs/performance/ and docs/performance.md).
    Convergence {
        #[command(flatten)]
        args: sph_studies::convergence::ConvergenceArgs,
        #[command(flatten)]
        common: Common,
    },
    /// Run time against error for solids: the free plate's bending period and the Taylor bar's
    /// length and face radius per formulation and spacing, writing
    /// out/solid-convergence/solid_convergence.{csv,svg}, taylor_foot.svg and a section of
    /// out/solid-convergence.md (with --docs: docs/performance/ and docs/performance.md).
    SolidConvergence {
        #[command(flatten)]
        args: sph_studies::solid_convergence::SolidConvergenceArgs,
        #[command(flatten)]
        common: Common,
    },
    /// Particle-steps per second against particle count and threads: refine a case (the 2D
    /// block impact by default) to each size, measure each size and thread count in a process of
    /// its own, writing out/scaling/scaling.csv and a section of out/scaling.md (with --docs:
    /// docs/performance/ and docs/performance.md).
    Scaling {
        #[command(flatten)]
        args: sph_studies::scaling::ScalingArgs,
    },
}

#[derive(Args, Debug)]
struct Common {
    /// Override a case value, e.g. `--set simulation.formulation=moving-frame-form2`
    /// (repeatable; array elements by index: `bodies.0.density=2`).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Number of worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// Print nothing but errors.
    #[arg(long, short)]
    quiet: bool,
}

fn main() -> ExitCode {
    let mut args: Vec<String> = std::env::args().collect();
    let known = [
        "run",
        "check",
        "info",
        "restart",
        "convergence",
        "solid-convergence",
        "scaling",
        "help",
        "-h",
        "--help",
        "-V",
        "--version",
    ];
    if args.len() > 1 && !known.contains(&args[1].as_str()) {
        args.insert(1, "run".into());
    }
    let command = Cli::parse_from(args).command;
    // A distributed run: MPI for the commands that step a case; every rank but 0 is silent.
    #[cfg(feature = "mpi")]
    let _universe = match command {
        Command::Run { .. } | Command::Restart { .. } => mpi_start(),
        _ => None,
    };
    match command {
        Command::Run { case, output, force, common } => {
            with_threads(&common, || run_command(&case, output.as_deref(), force, &common))
        }
        Command::Check { case, set } => check_command(&case, &set),
        Command::Info { snapshot } => info_command(&snapshot),
        Command::Restart { dir, common } => with_threads(&common, || restart_command(&dir, &common)),
        Command::Convergence { args, common } => {
            with_threads(&common, || sph_studies::convergence::command(&args, &common.set, common.quiet))
        }
        Command::SolidConvergence { args, common } => with_threads(&common, || {
            sph_studies::solid_convergence::command(&args, &common.set, common.quiet)
        }),
        Command::Scaling { args } if !args.ranks.is_empty() => rank_scaling(&args),
        Command::Scaling { args } => sph_studies::scaling::command(&args),
    }
}

/// Starts MPI (the `mpi` feature) and silences every rank but 0 (`SPH_MPI_VERBOSE=1` keeps their
/// output).
#[cfg(feature = "mpi")]
fn mpi_start() -> Option<mpi::environment::Universe> {
    let universe = mpi::initialize()?;
    let (rank, _) = sph_cli::distributed::rank_and_size();
    if rank != 0 && std::env::var_os("SPH_MPI_VERBOSE").is_none() {
        use std::os::fd::AsRawFd;
        if let Ok(null) = std::fs::OpenOptions::new().write(true).open("/dev/null") {
            // SAFETY: dup2 on open descriptors of this process; nothing else writes to them yet.
            unsafe {
                libc::dup2(null.as_raw_fd(), 1);
                libc::dup2(null.as_raw_fd(), 2);
            }
        }
    }
    Some(universe)
}

/// `sph scaling --ranks ...`: through `mpirun` of this binary, which needs the `mpi` feature.
fn rank_scaling(args: &sph_studies::scaling::ScalingArgs) -> ExitCode {
    #[cfg(feature = "mpi")]
    {
        sph_cli::rank_scaling::command(args)
    }
    #[cfg(not(feature = "mpi"))]
    {
        let _ = args;
        eprintln!("error: `--ranks`: this sph is built without MPI; build it with `cargo build --release -p sph-cli --features mpi`");
        ExitCode::from(2)
    }
}

/// How this process's run is spread: over the MPI ranks with the `mpi` feature, else alone.
fn spread() -> Box<dyn run::Spread> {
    #[cfg(feature = "mpi")]
    {
        Box::new(sph_cli::distributed::Ranks::new())
    }
    #[cfg(not(feature = "mpi"))]
    {
        Box::new(run::Alone)
    }
}

fn with_threads(common: &Common, f: impl FnOnce() -> ExitCode) -> ExitCode {
    if let Some(n) = common.threads {
        if let Err(e) = rayon::ThreadPoolBuilder::new().num_threads(n).build_global() {
            eprintln!("error: --threads {n}: {e}");
            return ExitCode::from(2);
        }
    }
    f()
}

fn load(path: &Path, set: &[String]) -> Result<Case, ExitCode> {
    let text = std::fs::read_to_string(path).map_err(|e| {
        eprintln!("error: cannot read the case {}: {e}", path.display());
        ExitCode::from(2)
    })?;
    let mut case = Case::from_toml_str(&text, set).map_err(|e| {
        eprintln!("error: in {}: {e}", path.display());
        ExitCode::from(2)
    })?;
    // A case without a name is named after its file, made a valid name (`my case.toml` runs as
    // `my_case`): the user's own file name never makes an unrunnable case.
    case.name_after_file(path);
    // The bodies' files (meshes, particle lists) are relative to the case file.
    let base = path.parent().unwrap_or(Path::new("."));
    sph_io::inputs::load(&mut case, base).map_err(|e| {
        eprintln!("error: in {}: {e}", path.display());
        ExitCode::from(2)
    })?;
    Ok(case)
}

fn run_command(path: &Path, output: Option<&Path>, force: bool, common: &Common) -> ExitCode {
    let case = match load(path, &common.set) {
        Ok(c) => c,
        Err(code) => return code,
    };
    let name = case.name().to_string();
    let dir = run::output_directory(&case, output);
    let mut monitor = Console::new(common.quiet);
    let result = run::run_spread(&case, &dir, force, &mut monitor, spread().as_ref());
    monitor.finish();
    report(&name, &dir, result, common.quiet, Some(path))
}

fn restart_command(dir: &Path, common: &Common) -> ExitCode {
    let mut monitor = Console::new(common.quiet);
    let result = run::restart_spread(dir, &common.set, &mut monitor, spread().as_ref());
    monitor.finish();
    report(&dir.display().to_string(), dir, result, common.quiet, None)
}

fn report(
    name: &str,
    dir: &Path,
    result: Result<Summary, RunError>,
    quiet: bool,
    case: Option<&Path>,
) -> ExitCode {
    let where_ = case.map(|p| format!("in {}: ", p.display())).unwrap_or_default();
    match result {
        Ok(summary) => {
            if !quiet {
                let files = summary.snapshots.len().max(1) as f64;
                println!(
                    "{name}: {} steps, {} particles, {:.3} s ({:.3} s of it writing {} snapshots and the restart folders, {:.0} ns a particle a snapshot), {:.3e} particle-steps/s, the neighbour list rebuilt {} times (the particles re-sorted {} times), energy drift {:+.3e}, output in {}",
                    summary.steps,
                    summary.particles,
                    summary.wall_seconds,
                    summary.output_seconds,
                    summary.snapshots.len(),
                    1e9 * summary.output_seconds / files / summary.particles.max(1) as f64,
                    summary.particle_steps_per_second(),
                    summary.list_builds,
                    summary.particle_sorts,
                    summary.energy_drift(),
                    dir.display()
                );
            }
            ExitCode::SUCCESS
        }
        Err(e @ (RunError::Case(_) | RunError::Directory(_))) => {
            eprintln!("error: {where_}{e}");
            ExitCode::from(2)
        }
        Err(e @ RunError::Instability { .. }) => {
            eprintln!("error: {e}");
            ExitCode::from(3)
        }
        Err(e @ RunError::Interrupted { .. }) => {
            eprintln!("{e}");
            ExitCode::from(130)
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

fn check_command(path: &Path, set: &[String]) -> ExitCode {
    let case = match load(path, set) {
        Ok(c) => c,
        Err(code) => return code,
    };
    let solver = match scene::build(&case) {
        Ok(s) => s,
        Err(e) => {
            eprintln!("error: in {}: {e}", path.display());
            return ExitCode::from(2);
        }
    };
    print!("{}", describe(&case, &*solver));
    ExitCode::SUCCESS
}

/// What `sph check` prints: the resolved case, then particles and masses per body and the
/// estimated step count.
fn describe(case: &Case, solver: &dyn Solver) -> String {
    let s = solver.state();
    let mut out = format!("# resolved case\n{}\n# particles\n", case.to_toml());
    for (k, body) in case.bodies.iter().enumerate() {
        let members: Vec<usize> = (0..s.body().len()).filter(|&i| s.body()[i] == k as i32).collect();
        let mass: f64 = members.iter().map(|&i| s.mass()[i]).sum();
        let role = if body.boundary { "boundary" } else { "evolving" };
        out += &format!("{:>16}: {:>9} particles ({role}), mass {mass:.6e}\n", body.name, members.len());
    }
    let total: f64 = s.mass().iter().sum();
    let dt = solver.next_dt();
    out += &format!(
        "{:>16}: {:>9} particles, mass {total:.6e}\n# time step\nfirst stable step {dt:.3e}; about {:.0} steps to end_time = {}\n",
        "total",
        s.mass().len(),
        (case.simulation.end_time / dt).ceil(),
        case.simulation.end_time
    );
    out
}

fn info_command(path: &Path) -> ExitCode {
    match read_snapshot(path) {
        Ok((h, fields)) => {
            println!("{}", path.display());
            println!(
                "  time {:e}, step {}, dimension {}, formulation {}, kernel {}",
                h.time, h.step, h.dimension, h.formulation, h.kernel
            );
            for f in fields {
                let (min, max) = match &f.data {
                    OwnedData::Real(v) => {
                        v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)))
                    }
                    OwnedData::Integer(v) => {
                        v.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                            (a.min(x as f64), b.max(x as f64))
                        })
                    }
                };
                println!(
                    "  /particles/{:<18} {:<14} min {min:<13.6e} max {max:.6e}",
                    f.name,
                    format!("{:?}", f.shape)
                );
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

/// Progress on the console: a bar on a terminal, a line every few seconds otherwise, nothing
/// with `--quiet`; Ctrl-C sets a flag that the run loop checks between steps.
struct Console {
    quiet: bool,
    bar: Option<indicatif::ProgressBar>,
    last_line: Instant,
    interrupted: Arc<AtomicBool>,
}

impl Console {
    fn new(quiet: bool) -> Self {
        let interrupted = Arc::new(AtomicBool::new(false));
        let flag = interrupted.clone();
        // A second handler cannot be installed; the first one is all a process needs.
        let _ = ctrlc::set_handler(move || flag.store(true, Ordering::Relaxed));
        let bar = (!quiet && std::io::stderr().is_terminal()).then(|| {
            let bar = indicatif::ProgressBar::new(1_000_000);
            bar.set_style(
                indicatif::ProgressStyle::with_template("{bar:30} {percent:>3}% {msg} [{elapsed} < {eta}]")
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            bar.enable_steady_tick(Duration::from_millis(250));
            bar
        });
        Self { quiet, bar, last_line: Instant::now(), interrupted }
    }

    fn finish(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }
}

impl Monitor for Console {
    fn step(&mut self, solver: &dyn Solver, end: f64) {
        if self.quiet {
            return;
        }
        let fraction = (solver.time() / end).clamp(0.0, 1.0);
        if let Some(bar) = &self.bar {
            bar.set_position((fraction * 1e6) as u64);
            bar.set_message(format!(
                "t = {:.4e}, step {}, dt = {:.2e}",
                solver.time(),
                solver.steps(),
                solver.next_dt()
            ));
        } else if self.last_line.elapsed() > Duration::from_secs(5) {
            self.last_line = Instant::now();
            eprintln!(
                "{:5.1}%  t = {:.6e} / {:.6e}, step {}, dt = {:.3e}",
                100.0 * fraction,
                solver.time(),
                end,
                solver.steps(),
                solver.next_dt()
            );
        }
    }

    fn message(&mut self, line: &str) {
        if self.quiet {
            return;
        }
        match &self.bar {
            Some(bar) => bar.println(line),
            None => eprintln!("{line}"),
        }
    }

    fn interrupted(&self) -> bool {
        self.interrupted.load(Ordering::Relaxed)
    }
}
