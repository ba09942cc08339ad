//! The `sph` command: `sph CASE.toml` (or `sph run CASE.toml`) runs a case.

use std::path::PathBuf;
use std::process::ExitCode;

use clap::{Parser, Subcommand};
use sph_cli::run::{self, RunError};
use sph_core::case::Case;

/// A smoothed particle hydrodynamics solver with the conventional and the moving-referential-
/// frame (Vignjevic et al. 2009) formulations.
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
        /// The case file (TOML); see cases/ for examples.
        case: PathBuf,
        /// Write the output here instead of the case's `output.directory` (default `out/<name>`).
        #[arg(long, short)]
        output: Option<PathBuf>,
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
    },
}

fn main() -> ExitCode {
    let mut args: Vec<String> = std::env::args().collect();
    let subcommands = ["run", "help", "-h", "--help", "-V", "--version"];
    if args.len() > 1 && !subcommands.contains(&args[1].as_str()) {
        args.insert(1, "run".into());
    }
    let cli = Cli::parse_from(args);
    match cli.command {
        Command::Run { case, output, set, threads, quiet } => run_command(case, output, set, threads, quiet),
    }
}

fn run_command(
    path: PathBuf,
    output: Option<PathBuf>,
    set: Vec<String>,
    threads: Option<usize>,
    quiet: bool,
) -> ExitCode {
    let text = match std::fs::read_to_string(&path) {
        Ok(t) => t,
        Err(e) => {
            eprintln!("error: cannot read the case {}: {e}", path.display());
            return ExitCode::from(2);
        }
    };
    let case = match Case::from_toml_str(&text, &set) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("error: in {}: {e}", path.display());
            return ExitCode::from(2);
        }
    };
    if let Some(n) = threads {
        if let Err(e) = rayon::ThreadPoolBuilder::new().num_threads(n).build_global() {
            eprintln!("error: --threads {n}: {e}");
            return ExitCode::from(2);
        }
    }
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("run").to_string();
    let mut case = case;
    case.simulation.name.get_or_insert(stem.clone());
    let dir = run::output_directory(&case, output.as_deref(), &stem);
    let log = |line: &str| {
        if !quiet {
            eprintln!("{line}");
        }
    };
    match run::run(&case, &dir, log) {
        Ok(summary) => {
            if !quiet {
                println!(
                    "{}: {} steps, {} particles, {:.3} s, {:.3e} particle-steps/s, energy drift {:+.3e}, output in {}",
                    case.simulation.name.as_deref().unwrap_or("run"),
                    summary.steps,
                    summary.particles,
                    summary.wall_seconds,
                    summary.particle_steps_per_second(),
                    summary.energy_drift(),
                    dir.display()
                );
            }
            ExitCode::SUCCESS
        }
        Err(e @ RunError::Case(_)) => {
            eprintln!("error: in {}: {e}", path.display());
            ExitCode::from(2)
        }
        Err(e @ RunError::Instability { .. }) => {
            eprintln!("error: {e}");
            ExitCode::from(3)
        }
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(1)
        }
    }
}
