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

use clap::{Args, CommandFactory, Parser, Subcommand};
use sph_cli::format;
use sph_cli::log::RunLog;
use sph_cli::memory;
use sph_cli::run::{self, Monitor, RunError, Summary};
use sph_core::case::{Case, CaseError};
use sph_core::estimate::{self, BodyCount, Memory};
use sph_core::scene::Solver;
use sph_core::Diagnostics;
use sph_io::snapshot::{read_snapshot, OwnedData};

/// What `sph --help` adds after the options: examples, exit codes and where the docs are.
const AFTER_LONG_HELP: &str = "\
Examples:
  sph cases/sod.toml                          run Sod's shock tube into out/sod/
  sph cases/sod.toml --set simulation.spacing=0.0025 -o out/sod_400
                                              the same at 400 particles, elsewhere
  sph check cases/block.toml                  what a case resolves to, writing nothing
  sph check cases/sphere_plate.toml --set simulation.spacing=0.01
                                              its particles, memory and steps, building none
  sph cases/sod.toml --memory-limit 500M      refuse the run if it would need more
  sph info out/sod/snapshot_0002.h5           a snapshot's header and fields
  sph restart out/sod                         continue an interrupted or shorter run
  sph plot out/sod                            PNG pictures of a run (history, profiles)

Exit codes:
  0    success
  1    an output error (a file could not be written)
  2    bad input: the case, the arguments or the output directory (nothing is written)
  3    the run went unstable (a last snapshot and its history row are written)
  130  interrupted by Ctrl-C (a last snapshot and the restart folder are written)

Docs: README.md (the tour), docs/cases.md (every key of a case file), docs/theory.md.";

/// What `sph -h` adds after the options.
const AFTER_HELP: &str =
    "Run `sph --help` for examples, the exit codes and the docs (README.md, docs/cases.md).";

/// A smoothed particle hydrodynamics (SPH) solver for shock and impact physics.
///
/// It has the conventional and the moving-referential-frame (Vignjevic et al. 2009)
/// formulations and, for solids, a total-Lagrangian one. `sph CASE.toml` runs a case (the same as `sph run CASE.toml`).
#[derive(Parser, Debug)]
#[command(
    name = "sph",
    version,
    override_usage = "sph CASE.toml [OPTIONS]\n       sph <COMMAND> [ARGS]",
    after_help = AFTER_HELP,
    after_long_help = AFTER_LONG_HELP
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Run a case (the default: `sph CASE.toml` is `sph run CASE.toml`).
    #[command(
        after_long_help = "Example:\n  sph run cases/sod.toml --set simulation.formulation=moving-frame-form1 -o out/sod_form1"
    )]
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
        thermo: Thermo,
        #[command(flatten)]
        common: Common,
    },
    /// Validate a case and print what it resolves to and will cost; writes nothing.
    ///
    /// Prints the resolved case, each body's particles and mass (counted from the shapes, none
    /// built), the memory the run will take and the steps it will take. The set-up checks that
    /// need the particles themselves (walls, periodic tiling, symmetry planes) are made when the
    /// run starts.
    #[command(after_long_help = "Example:\n  sph check cases/sod.toml --set simulation.spacing=0.0025")]
    Check {
        /// The case file (TOML).
        case: PathBuf,
        /// Override a case value (as for `run`).
        #[arg(long = "set", value_name = "KEY=VALUE")]
        set: Vec<String>,
        #[command(flatten)]
        memory: MemoryLimit,
    },
    /// Print a snapshot's header and fields.
    #[command(after_long_help = "Example:\n  sph info out/sod/snapshot_0002.h5")]
    Info {
        /// An HDF5 snapshot written by `sph run`.
        snapshot: PathBuf,
    },
    /// Continue a run from the restart folder in its output directory.
    #[command(after_long_help = "Example:\n  sph restart out/sod --set simulation.end_time=0.3")]
    Restart {
        /// The output directory of an earlier (interrupted or shorter) run.
        dir: PathBuf,
        #[command(flatten)]
        thermo: Thermo,
        #[command(flatten)]
        common: Common,
    },
    /// Draw PNG pictures of a run into OUT/plots/ (history; profiles or particles).
    ///
    /// Draws PNG pictures of the run in OUT into OUT/plots/, without ParaView or Python:
    /// history.png (history.csv's energies, momentum and closest pair against time), and of the
    /// last snapshot profiles.png in 1D (density, velocity and pressure against x, with the exact
    /// Riemann solution where the case is a shock tube) or particles.png in 2D (the particles
    /// coloured by --field).
    #[command(after_long_help = "Examples:\n  sph plot out/sod\n  sph plot out/block --field von_mises")]
    Plot {
        /// The output directory of a run.
        #[arg(value_name = "OUT")]
        dir: PathBuf,
        /// The scalar field that colours a 2D run's particles.
        #[arg(long, default_value = "density")]
        field: String,
    },
    /// Run time against error on a 1D Riemann problem.
    ///
    /// Sweeps the resolutions, formulations and kernels of the 1D
    /// Riemann problem CASE (for example cases/sod.toml), writing
    /// out/convergence/convergence.{csv,svg} and a section of out/convergence.md (with --docs:
    /// docs/performance/ and docs/performance.md).
    #[command(after_long_help = "Example:\n  sph convergence cases/sod.toml --resolutions 100,200,400")]
    Convergence {
        #[command(flatten)]
        args: sph_studies::convergence::ConvergenceArgs,
        #[command(flatten)]
        common: Common,
    },
    /// Run time against error for solids (the free plate, the Taylor bar).
    ///
    /// Measures the free plate's bending period and the Taylor bar's length and face radius per
    /// formulation and spacing, writing out/solid-convergence/solid_convergence.{csv,svg},
    /// taylor_foot.svg and a section of out/solid-convergence.md (with --docs:
    /// docs/performance/ and docs/performance.md).
    SolidConvergence {
        #[command(flatten)]
        args: sph_studies::solid_convergence::SolidConvergenceArgs,
        #[command(flatten)]
        common: Common,
    },
    /// Particle-steps per second against particle count and threads.
    ///
    /// Refines a case (the 2D block impact by default) to each size and measures each size and
    /// thread count in a process of its own, writing out/scaling/scaling.csv and a section of
    /// out/scaling.md (with --docs: docs/performance/ and docs/performance.md).
    Scaling {
        #[command(flatten)]
        args: sph_studies::scaling::ScalingArgs,
    },
}

/// How often a run prints its thermo line (run and restart only).
#[derive(Args, Debug)]
struct Thermo {
    /// Seconds between thermo lines (time, step, dt, energies, momentum, closest pair, ETA),
    /// printed off a terminal and kept in run.log.
    #[arg(long = "thermo", value_name = "SECONDS", default_value = "5", value_parser = interval)]
    seconds: f64,
}

/// The memory a run may take.
#[derive(Args, Debug)]
struct MemoryLimit {
    /// The most memory the run may take, such as 4G or 500M (default: what the machine has
    /// available); a case estimated to need more is refused with exit code 2 before anything
    /// is allocated.
    #[arg(long = "memory-limit", value_name = "SIZE", value_parser = memory::parse_size)]
    bytes: Option<f64>,
}

#[derive(Args, Debug)]
struct Common {
    /// Override a case value, e.g. `--set simulation.formulation=moving-frame-form2`
    /// (repeatable; array elements by index: `bodies.0.density=2`).
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
    /// Number of worker threads, at least 1 (default: all cores).
    #[arg(long, value_parser = threads)]
    threads: Option<usize>,
    /// Print nothing but errors.
    #[arg(long, short)]
    quiet: bool,
    #[command(flatten)]
    memory: MemoryLimit,
}

fn main() -> ExitCode {
    let typed: Vec<String> = std::env::args().collect();
    let args = with_run_inserted(typed.clone());
    let command = match Cli::try_parse_from(&args) {
        Ok(cli) => cli.command,
        Err(e) => return parse_error(e),
    };
    // A distributed run: MPI for the commands that step a case; every rank but 0 is silent.
    #[cfg(feature = "mpi")]
    let _universe = match command {
        Command::Run { .. } | Command::Restart { .. } => mpi_start(),
        _ => None,
    };
    let header = |what: String| RunLog::header(&typed, what);
    match command {
        Command::Run { case, output, force, thermo, common } => {
            let log = header(format!("case: {}", case.display()));
            let console = |log| Console::new(common.quiet, log, thermo.seconds);
            with_threads(&common, log, |log| {
                run_command(&case, output.as_deref(), force, &common, log, console)
            })
        }
        Command::Check { case, set, memory } => check_command(&case, &set, memory.bytes),
        Command::Info { snapshot } => info_command(&snapshot),
        Command::Plot { dir, field } => plot_command(&dir, &field),
        Command::Restart { dir, thermo, common } => {
            let log = header(format!("restart of {}", dir.display()));
            let console = |log| Console::new(common.quiet, log, thermo.seconds);
            with_threads(&common, log, |log| restart_command(&dir, &common, log, console))
        }
        Command::Convergence { args, common } => with_threads(&common, RunLog::none(), |_| {
            sph_studies::convergence::command(&args, &common.set, common.quiet)
        }),
        Command::SolidConvergence { args, common } => with_threads(&common, RunLog::none(), |_| {
            sph_studies::solid_convergence::command(&args, &common.set, common.quiet)
        }),
        Command::Scaling { args } if !args.ranks.is_empty() => rank_scaling(&args),
        Command::Scaling { args } => sph_studies::scaling::command(&args),
    }
}

/// The arguments with `run` inserted where the first is a case file rather than a command
/// (`sph CASE.toml ...` is `sph run CASE.toml ...`). A first argument that is no command, no
/// option and looks like no file (`sph rn base.toml`) is left for clap, which suggests the
/// command meant.
fn with_run_inserted(mut args: Vec<String>) -> Vec<String> {
    let Some(first) = args.get(1) else { return args };
    let cli = Cli::command();
    let command =
        cli.get_subcommands().any(|c| c.get_name() == first || c.get_all_aliases().any(|a| a == first))
            || first == "help";
    let flag = ["-h", "--help", "-V", "--version"].contains(&first.as_str());
    let file = first.starts_with('-') || first.contains(['.', '/']) || Path::new(first).exists();
    if !command && !flag && file {
        args.insert(1, "run".into());
    }
    args
}

/// Prints clap's error (help and version included) and returns its exit code (2 for errors).
/// An unknown command gets the nearest command's name, `did you mean 'run'?`, and the main form.
fn parse_error(e: clap::Error) -> ExitCode {
    use clap::error::{ContextKind, ContextValue, ErrorKind};
    if e.kind() == ErrorKind::InvalidSubcommand {
        let given = match e.get(ContextKind::InvalidSubcommand) {
            Some(ContextValue::String(s)) => s.clone(),
            _ => String::new(),
        };
        // clap's suggestion (Jaro similarity), else the command within two edits (`rn`: `run`).
        let suggestion = match e.get(ContextKind::SuggestedSubcommand) {
            Some(ContextValue::String(s)) => Some(s.clone()),
            Some(ContextValue::Strings(s)) => s.first().cloned(),
            _ => None,
        }
        .or_else(|| nearest_command(&given));
        let hint = match suggestion {
            Some(s) => format!("did you mean '{s}'?"),
            None => "run `sph --help` for the commands".to_string(),
        };
        eprintln!(
            "error: '{given}' is not a command of sph: {hint}\n(to run a case, give its file: `sph CASE.toml`)"
        );
        return ExitCode::from(2);
    }
    let code = e.exit_code();
    let _ = e.print();
    ExitCode::from(code.clamp(0, 255) as u8)
}

/// The command nearest to `given` in edits (insertions, deletions, substitutions), if it is
/// within two of them and closer than half its length.
fn nearest_command(given: &str) -> Option<String> {
    let cli = Cli::command();
    cli.get_subcommands()
        .map(|c| c.get_name().to_string())
        .map(|name| (edits(given, &name), name))
        .filter(|(d, name)| *d <= 2 && 2 * d < name.len().max(given.len()))
        .min()
        .map(|(_, name)| name)
}

/// The Levenshtein distance between `a` and `b`.
fn edits(a: &str, b: &str) -> usize {
    let b: Vec<char> = b.chars().collect();
    let mut row: Vec<usize> = (0..=b.len()).collect();
    for (i, ca) in a.chars().enumerate() {
        let mut previous = row[0];
        row[0] = i + 1;
        for (j, &cb) in b.iter().enumerate() {
            let substitution = previous + usize::from(ca != cb);
            previous = row[j + 1];
            row[j + 1] = substitution.min(row[j] + 1).min(row[j + 1] + 1);
        }
    }
    row[b.len()]
}

/// `--threads`: a whole number of at least 1.
fn threads(text: &str) -> Result<usize, String> {
    let cores = cores();
    match text.parse::<usize>() {
        Ok(0) => {
            Err(format!("must be at least 1 (this machine has {})", format::count(cores as u64, "core")))
        }
        Ok(n) => Ok(n),
        Err(_) => Err(format!("must be a whole number of threads, from 1 to this machine's {cores} cores")),
    }
}

/// `--thermo`: a number of seconds, 0 or more.
fn interval(text: &str) -> Result<f64, String> {
    match text.parse::<f64>() {
        Ok(s) if s >= 0.0 && s.is_finite() => Ok(s),
        _ => Err("must be a number of seconds, 0 or more (0: a line every step)".to_string()),
    }
}

/// The cores this process may use.
fn cores() -> usize {
    std::thread::available_parallelism().map(|n| n.get()).unwrap_or(1)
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

/// Runs `f` on the global thread pool of `--threads` threads (warning, into `log` too, where
/// that is more than the machine's cores).
fn with_threads(common: &Common, mut log: RunLog, f: impl FnOnce(RunLog) -> ExitCode) -> ExitCode {
    if let Some(n) = common.threads {
        let cores = cores();
        if n > cores {
            let line = format!(
                "warning: --threads {n} is more than this machine's {}: the threads take turns on them, \
                 which is slower, not faster",
                format::count(cores as u64, "core")
            );
            if !common.quiet {
                eprintln!("{line}");
            }
            log.line(&line);
        }
        if let Err(e) = rayon::ThreadPoolBuilder::new().num_threads(n).build_global() {
            eprintln!("error: --threads {n}: {e}");
            return ExitCode::from(2);
        }
    }
    log.line(&format!(
        "threads: {} ({} on this machine)",
        rayon::current_num_threads(),
        format::count(cores() as u64, "core")
    ));
    f(log)
}

/// The 8 bytes every HDF5 file starts with.
const HDF5_MAGIC: &[u8] = b"\x89HDF\r\n\x1a\n";

/// A case read from its file: the case and its text (for the lines of later errors).
struct Loaded {
    case: Case,
    text: String,
}

impl Loaded {
    /// `e`, a check's error after the case was read, printed with its line in the file or its
    /// `--set` argument; exit code 2.
    fn fail(&self, path: &Path, set: &[String], e: CaseError) -> ExitCode {
        let e = sph_core::case::locate(e, &self.text, set);
        match e.set {
            Some(_) => eprintln!("error: {e}"),
            None => eprintln!("error: in {}: {e}", path.display()),
        }
        ExitCode::from(2)
    }
}

/// The case in the TOML file `path`, with the `--set` overrides `set` and its bodies' files; an
/// exit code 2 after printing why it cannot be read (an HDF5 file is pointed to `sph info`).
fn load(path: &Path, set: &[String]) -> Result<Loaded, ExitCode> {
    let fail = |message: String| {
        eprintln!("error: {message}");
        ExitCode::from(2)
    };
    let bytes =
        std::fs::read(path).map_err(|e| fail(format!("cannot read the case {}: {e}", path.display())))?;
    if bytes.starts_with(HDF5_MAGIC) {
        return Err(fail(format!(
            "{} is an HDF5 file (a snapshot?), not a case: sph runs a case file (TOML, such as \
             cases/sod.toml); to look inside the snapshot, run `sph info {}`",
            path.display(),
            path.display()
        )));
    }
    let Ok(text) = String::from_utf8(bytes) else {
        return Err(fail(format!(
            "{} is not a text file: sph runs a case file, TOML text such as cases/sod.toml (its keys \
             are in docs/cases.md)",
            path.display()
        )));
    };
    let mut case = Case::from_toml_str(&text, set).map_err(|e| {
        if e.set.is_some() {
            fail(e.to_string())
        } else if text.parse::<toml::Table>().is_err() {
            fail(format!(
                "in {}: {e}\n(sph expects a case file in TOML, such as cases/sod.toml; its keys are in docs/cases.md)",
                path.display()
            ))
        } else {
            fail(format!("in {}: {e}", path.display()))
        }
    })?;
    // A case without a name is named after its file, made a valid name (`my case.toml` runs as
    // `my_case`): the user's own file name never makes an unrunnable case.
    case.name_after_file(path);
    // The bodies' files (meshes, particle lists) are relative to the case file.
    let base = path.parent().unwrap_or(Path::new("."));
    let loaded = sph_io::inputs::load(&mut case, base);
    let loaded_case = Loaded { case, text };
    loaded.map_err(|e| loaded_case.fail(path, set, e))?;
    Ok(loaded_case)
}

/// What a case will cost, from its shapes (no particle built), and the check that it fits in
/// the memory this process may use (`limit`, from `--memory-limit`): an exit code 2 after
/// printing the key to change where it does not.
fn cost(path: &Path, set: &[String], loaded: &Loaded, limit: Option<f64>) -> Result<Cost, ExitCode> {
    let case = &loaded.case;
    let counts = estimate::particles(case).map_err(|e| loaded.fail(path, set, e))?;
    let memory = estimate::memory(case, &counts);
    let limit = memory::limit(limit);
    if let Some(limit) = &limit {
        if memory.total > limit.bytes {
            return Err(loaded.fail(path, set, too_large(case, &counts, &memory, limit)));
        }
    }
    Ok(Cost { counts, memory, limit })
}

/// A case's cost before it runs ([`cost`]).
struct Cost {
    counts: Vec<BodyCount>,
    memory: Memory,
    limit: Option<memory::Limit>,
}

impl Cost {
    /// `about 265 MiB (135,828 particles at 1.95 KiB each) of the 22.8 GiB available`.
    fn line(&self) -> String {
        let m = &self.memory;
        let of = match &self.limit {
            Some(l) => format!(" of the {} this run may take ({})", format::bytes(l.bytes as u64), l.source),
            None => String::new(),
        };
        format!(
            "about {} ({} at about {} each, {} neighbours within the support){of}",
            format::bytes(m.total as u64),
            format::count(m.particles, "particle"),
            format::bytes(m.per_particle as u64),
            format::significant(m.neighbours, 3),
        )
    }
}

/// The error of a case too large for `limit`: the key to change (the spacing of its largest
/// body: its own, or the case's), and the spacing that would fit.
fn too_large(case: &Case, counts: &[BodyCount], memory: &Memory, limit: &memory::Limit) -> CaseError {
    let d = case.simulation.dimension as f64;
    let largest = (0..counts.len()).max_by_key(|&k| counts[k].particles).unwrap_or(0);
    let body = case.bodies.get(largest);
    let (key, spacing) = match body.and_then(|b| b.spacing) {
        Some(dx) => (format!("bodies[{largest}].spacing"), dx),
        None => ("simulation.spacing".to_string(), case.simulation.spacing),
    };
    let room = 0.9 * limit.bytes - estimate::BASELINE_BYTES;
    let fit = if room > 0.0 {
        let fits = spacing * ((memory.total - estimate::BASELINE_BYTES) / room).powf(1.0 / d);
        format!(
            ": make it coarser (memory goes as the spacing to the power -{d}; about {} would fit)",
            format::significant(fits, 2)
        )
    } else {
        format!(
            ": the process itself takes about {} before any particle",
            format::bytes(estimate::BASELINE_BYTES as u64)
        )
    };
    let which = body.map_or(String::new(), |b| format!("; the largest body is `{}`", b.name));
    CaseError::at(
        key,
        format!(
            "the run would need about {} ({} at about {} each{which}), more than the {} it may take \
             ({}){fit}; or give --memory-limit where the estimate is too cautious",
            format::bytes(memory.total as u64),
            format::count(memory.particles, "particle"),
            format::bytes(memory.per_particle as u64),
            format::bytes(limit.bytes as u64),
            limit.source
        ),
    )
}

/// `sph run`: the console (`console(log)`) is made once the case has loaded, so that a bad case
/// shows no progress bar.
fn run_command(
    path: &Path,
    output: Option<&Path>,
    force: bool,
    common: &Common,
    log: RunLog,
    console: impl FnOnce(RunLog) -> Console,
) -> ExitCode {
    let loaded = match load(path, &common.set) {
        Ok(c) => c,
        Err(code) => return code,
    };
    let cost = match cost(path, &common.set, &loaded, common.memory.bytes) {
        Ok(c) => c,
        Err(code) => return code,
    };
    let case = loaded.case;
    let name = case.name().to_string();
    let dir = run::output_directory(&case, output);
    let mut monitor = console(log);
    monitor.message(&format!("memory: {}", cost.line()));
    let result = run::run_spread(&case, &dir, force, &mut monitor, spread().as_ref());
    monitor.finish();
    report(&name, &dir, result, &mut monitor, Some((path, cost.memory.total)))
}

/// `sph restart`: the console is made once the run's directory has been read (see run_command).
fn restart_command(
    dir: &Path,
    common: &Common,
    log: RunLog,
    console: impl FnOnce(RunLog) -> Console,
) -> ExitCode {
    if !dir.join(run::CASE_FILE).is_file() {
        eprintln!(
            "error: {} has no {}: it is not the output directory of a run",
            dir.display(),
            run::CASE_FILE
        );
        return ExitCode::from(2);
    }
    let mut monitor = console(log);
    let result = run::restart_spread(dir, &common.set, &mut monitor, spread().as_ref());
    monitor.finish();
    report(&dir.display().to_string(), dir, result, &mut monitor, None)
}

/// Prints how the run ended (into run.log too) and returns its exit code.
fn report(
    name: &str,
    dir: &Path,
    result: Result<Summary, RunError>,
    monitor: &mut Console,
    case: Option<(&Path, f64)>,
) -> ExitCode {
    let where_ = case.map(|(p, _)| format!("in {}: ", p.display())).unwrap_or_default();
    match result {
        Ok(summary) => {
            for line in summary_lines(name, dir, &summary, case.map(|(_, bytes)| bytes)) {
                if !monitor.quiet {
                    println!("{line}");
                }
                monitor.log.line(&line);
            }
            if let Some(line) = summary.energy_warning() {
                eprintln!("{line}");
                monitor.log.line(&line);
            }
            ExitCode::SUCCESS
        }
        Err(e @ (RunError::Case(_) | RunError::Directory(_))) => {
            eprintln!("error: {where_}{e}");
            ExitCode::from(2)
        }
        Err(e @ RunError::Instability { .. }) => {
            let line = format!("error: {e}");
            eprintln!("{line}");
            monitor.log.line(&line);
            ExitCode::from(3)
        }
        Err(e @ RunError::Interrupted { .. }) => {
            let line = e.to_string();
            eprintln!("{line}");
            monitor.log.line(&line);
            ExitCode::from(130)
        }
        Err(e) => {
            let line = format!("error: {e}");
            eprintln!("{line}");
            monitor.log.line(&line);
            ExitCode::from(1)
        }
    }
}

/// The end-of-run summary: one line, then the time by phase, then the peak memory (against the
/// estimate made before the run, `estimate` bytes, where there was one).
fn summary_lines(name: &str, dir: &Path, s: &Summary, estimate: Option<f64>) -> Vec<String> {
    use format::{count, seconds, signed};
    let total = s.wall_seconds.max(1e-12);
    let share = |t: f64| format!("{:>3.0}%", 100.0 * t / total);
    let snapshots = s.snapshots.len() as u64;
    let per = 1e9 * s.output_seconds / snapshots.max(1) as f64 / s.particles.max(1) as f64;
    vec![
        format!(
            "{name}: {}, {}, {} ({} particle-steps/s of stepping), energy drift {}, output in {}",
            count(s.steps, "step"),
            count(s.particles as u64, "particle"),
            seconds(s.wall_seconds),
            format::significant(s.particle_steps_per_second(), 3),
            signed(s.energy_drift()),
            dir.display()
        ),
        format!("  set-up    {:>10} {}", seconds(s.setup_seconds), share(s.setup_seconds)),
        format!(
            "  stepping  {:>10} {}  the neighbour list {}, the particles {}",
            seconds(s.stepping_seconds()),
            share(s.stepping_seconds()),
            how_often("rebuilt", s.list_builds),
            how_often("re-sorted", s.particle_sorts)
        ),
        format!(
            "  output    {:>10} {}  {}, {} and history.csv ({} ns a particle a snapshot)",
            seconds(s.output_seconds),
            share(s.output_seconds),
            count(snapshots, "snapshot"),
            count(s.restarts, "restart folder"),
            format::integer(per.round() as u64)
        ),
        format!(
            "  memory    {:>10} at its peak (VmHWM){}",
            memory::peak().map_or("?".to_string(), |b| format::bytes(b as u64)),
            estimate
                .map_or(String::new(), |e| format!(", estimated {} before the run", format::bytes(e as u64)))
        ),
    ]
}

/// `rebuilt 3 times`, `rebuilt once`, `never rebuilt`.
fn how_often(what: &str, n: u64) -> String {
    match n {
        0 => format!("never {what}"),
        n => format!("{what} {}", format::times(n)),
    }
}

fn check_command(path: &Path, set: &[String], limit: Option<f64>) -> ExitCode {
    let loaded = match load(path, set) {
        Ok(c) => c,
        Err(code) => return code,
    };
    match cost(path, set, &loaded, limit) {
        Ok(cost) => {
            print!("{}", describe(&loaded.case, &cost));
            ExitCode::SUCCESS
        }
        Err(code) => code,
    }
}

/// What `sph check` prints: the resolved case, then particles and masses per body (counted
/// from the shapes), the memory and the estimated steps.
fn describe(case: &Case, cost: &Cost) -> String {
    use format::number;
    let mut out = format!("# resolved case\n{}\n# particles\n", case.to_toml());
    let about = |c: &BodyCount| if c.exact { "" } else { "about " };
    for (body, c) in case.bodies.iter().zip(&cost.counts) {
        let role = if body.boundary { "boundary" } else { "evolving" };
        out += &format!(
            "{:>16}: {}{:>9} ({role}), mass {}\n",
            body.name,
            about(c),
            format::count(c.particles, "particle"),
            number(c.mass)
        );
    }
    let exact = cost.counts.iter().all(|c| c.exact);
    let total: f64 = cost.counts.iter().map(|c| c.mass).sum();
    let steps = estimate::steps(case, &cost.counts);
    let range = steps.range.as_ref().map_or(String::new(), |(lo, hi, body)| {
        format!(
            " ({} to {}: body `{body}` has a free surface, its gas expanding into vacuum)",
            format::integer(*lo),
            format::integer(*hi)
        )
    });
    out += &format!(
        "{:>16}: {}{:>9}, mass {}\n# memory\n{}\n# time step\nfirst stable step {}; {} behind {}: about {} to end_time = {}{range}\n",
        "total",
        if exact { "" } else { "about " },
        format::count(cost.memory.particles, "particle"),
        number(total),
        cost.line(),
        number(steps.initial_dt),
        number(steps.dt),
        steps.limit,
        format::count(steps.steps, "step"),
        number(case.simulation.end_time)
    );
    out
}

fn info_command(path: &Path) -> ExitCode {
    use format::number;
    match read_snapshot(path) {
        Ok((h, fields)) => {
            println!("{}", path.display());
            println!(
                "  time {}, step {}, dimension {}, formulation {}, kernel {}",
                number(h.time),
                h.step,
                h.dimension,
                h.formulation,
                h.kernel
            );
            for f in fields {
                let (min, max) = match &f.data {
                    OwnedData::Real(v) => {
                        let (a, b) = v
                            .iter()
                            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| (a.min(x), b.max(x)));
                        (number(a), number(b))
                    }
                    OwnedData::Integer(v) => {
                        let (a, b) = (v.iter().min(), v.iter().max());
                        let show = |x: Option<&i32>| x.map_or("-".to_string(), |x| x.to_string());
                        (show(a), show(b))
                    }
                };
                let shape = format!("{:?}", f.shape);
                println!("  /particles/{:<18} {shape:<14} min {min:<13} max {max}", f.name);
            }
            ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
    }
}

fn plot_command(dir: &Path, field: &str) -> ExitCode {
    match sph_cli::plot::plot(dir, field) {
        Ok(files) => {
            for f in files {
                println!("{}", f.display());
            }
            ExitCode::SUCCESS
        }
        Err(e @ sph_cli::plot::PlotError::Input(_)) => {
            eprintln!("error: {e}");
            ExitCode::from(2)
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}

/// Progress on the console: a bar on a terminal, a thermo line every few seconds otherwise (and
/// always in run.log), nothing on the console with `--quiet`; Ctrl-C sets a flag that the run
/// loop checks between steps.
struct Console {
    quiet: bool,
    bar: Option<indicatif::ProgressBar>,
    log: RunLog,
    /// When the last thermo line was written, and when stepping began (with its simulated time).
    last_line: Instant,
    started: Option<(Instant, f64)>,
    /// Seconds between thermo lines.
    every: Duration,
    interrupted: Arc<AtomicBool>,
}

impl Console {
    fn new(quiet: bool, log: RunLog, every: f64) -> Self {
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
        let every = Duration::from_secs_f64(every);
        Self { quiet, bar, log, last_line: Instant::now(), started: None, every, interrupted }
    }

    fn finish(&mut self) {
        if let Some(bar) = self.bar.take() {
            bar.finish_and_clear();
        }
    }

    /// The estimated wall-clock time to `end`, from the pace since stepping began.
    fn eta(&self, time: f64, end: f64) -> String {
        let Some((start, t0)) = self.started else { return "?".to_string() };
        let done = time - t0;
        if done <= 0.0 {
            return "?".to_string();
        }
        format::seconds(start.elapsed().as_secs_f64() * (end - time).max(0.0) / done)
    }
}

/// The thermo line (as LAMMPS's log has, one every interval): time, step, dt, energies,
/// momentum, the closest pair over the local spacing, and the estimated time left.
fn thermo_line(solver: &dyn Solver, d: &Diagnostics, end: f64, eta: &str) -> String {
    use format::number;
    let momentum: Vec<String> = d.momentum[..solver.dimension()].iter().map(|&p| number(p)).collect();
    format!(
        "{:5.1}%  t = {} / {}  step {}  dt = {}  kinetic {}  internal {}  total {}  momentum ({})  closest pair {}  ETA {eta}",
        100.0 * (solver.time() / end).clamp(0.0, 1.0),
        number(solver.time()),
        number(end),
        solver.steps(),
        number(solver.next_dt()),
        number(d.kinetic_energy),
        number(d.internal_energy),
        number(d.total_energy()),
        momentum.join(", "),
        number(d.closest_pair),
        eta = eta
    )
}

impl Monitor for Console {
    fn step(&mut self, solver: &dyn Solver, end: f64) {
        if self.started.is_none() {
            self.started = Some((Instant::now(), solver.time()));
        }
        if let Some(bar) = &self.bar {
            let fraction = (solver.time() / end).clamp(0.0, 1.0);
            bar.set_position((fraction * 1e6) as u64);
            bar.set_message(format!(
                "t = {} / {}, step {}, dt = {}",
                format::number(solver.time()),
                format::number(end),
                solver.steps(),
                format::number(solver.next_dt())
            ));
        }
    }

    fn thermo_due(&mut self) -> bool {
        self.last_line.elapsed() >= self.every
    }

    fn thermo(&mut self, solver: &dyn Solver, d: &Diagnostics, end: f64) {
        self.last_line = Instant::now();
        let line = thermo_line(solver, d, end, &self.eta(solver.time(), end));
        if !self.quiet && self.bar.is_none() {
            eprintln!("{line}");
        }
        self.log.line(&line);
    }

    fn output_time(&mut self, solver: &dyn Solver, d: &Diagnostics, end: f64) {
        let line = thermo_line(solver, d, end, &self.eta(solver.time(), end));
        self.log.line(&line);
    }

    fn message(&mut self, line: &str) {
        self.log.line(line);
        if self.quiet {
            return;
        }
        match &self.bar {
            Some(bar) => bar.println(line),
            None => eprintln!("{line}"),
        }
    }

    fn output_ready(&mut self, dir: &Path, fresh: bool) {
        if let Err(e) = self.log.open(dir, fresh) {
            let line = format!("warning: cannot write {}: {e}", dir.join(run::LOG_FILE).display());
            self.message(&line);
        }
    }

    fn interrupted(&self) -> bool {
        self.interrupted.load(Ordering::Relaxed)
    }
}
