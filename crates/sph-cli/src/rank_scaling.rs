//! `sph scaling --ranks 1,2`: the run time of a case on MPI ranks, with what the split costs
//! (ghosts per owned particle, reals sent per step), each count of ranks and threads in its own
//! `mpirun` of this binary. Ranks times threads above the machine's cores are measured too but
//! marked: such figures test the code, not its speed.

use std::path::Path;
use std::process::Command;

use sph_studies::scaling::{Plan, ScalingArgs};

/// One `mpirun` measured.
#[derive(Clone, Debug)]
pub struct RankRun {
    /// Particles in the scene.
    pub particles: usize,
    /// Ranks and threads a rank.
    pub ranks: usize,
    /// See `ranks`.
    pub threads: usize,
    /// Particle-steps per second of the steps after the warm-up (rank 0's clock).
    pub throughput: f64,
    /// Ghosts per owned particle, over all ranks.
    pub halo: f64,
    /// Bytes the refresh sends a step, summed over ranks.
    pub bytes_per_step: f64,
    /// Splits made during the run (the first included), on rank 0.
    pub splits: u64,
}

/// Runs the sweep and prints its table; the table also goes to `<output>/ranks.md`.
pub fn command(args: &ScalingArgs) -> std::process::ExitCode {
    match sweep(args) {
        Ok(table) => {
            println!("{table}");
            std::process::ExitCode::SUCCESS
        }
        Err(e) => {
            eprintln!("error: {e}");
            std::process::ExitCode::from(2)
        }
    }
}

fn sweep(args: &ScalingArgs) -> Result<String, String> {
    let plan = Plan::new(args).map_err(|e| e.to_string())?;
    let exe = std::env::current_exe().map_err(|e| format!("cannot find this binary: {e}"))?;
    let dir = args.output.join("ranks");
    std::fs::create_dir_all(&dir).map_err(|e| format!("cannot create {}: {e}", dir.display()))?;
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let mut runs = Vec::new();
    for &target in &plan.targets {
        let size = plan.size(target).map_err(|e| e.to_string())?;
        let case = plan.case(size.scale).map_err(|e| e.to_string())?;
        let path = dir.join(format!("case_{}.toml", size.particles));
        std::fs::write(&path, case.to_toml()).map_err(|e| format!("cannot write {}: {e}", path.display()))?;
        for &ranks in &args.ranks {
            for &threads in &plan.threads {
                let run = measure(
                    &exe,
                    &path,
                    &dir,
                    size.particles,
                    ranks,
                    threads,
                    sph_core::distributed::WARMUP_STEPS + args.steps,
                )?;
                if !args.quiet {
                    eprintln!(
                        "{} particles, {ranks} ranks x {threads} threads: {:.3e} particle-steps/s, {:.3} ghosts a particle",
                        run.particles, run.throughput, run.halo
                    );
                }
                runs.push(run);
            }
        }
    }
    let table = table(&runs, cores);
    let page = args.output.join("ranks.md");
    std::fs::write(&page, &table).map_err(|e| format!("cannot write {}: {e}", page.display()))?;
    Ok(table)
}

fn measure(
    exe: &Path,
    case: &Path,
    dir: &Path,
    particles: usize,
    ranks: usize,
    threads: usize,
    steps: u64,
) -> Result<RankRun, String> {
    let stats = dir.join(format!("stats_{particles}_{ranks}x{threads}.txt"));
    let _ = std::fs::remove_file(&stats);
    let out = dir.join("run");
    let o = Command::new("mpirun")
        .args(["--allow-run-as-root", "--oversubscribe", "--bind-to", "none", "-np", &ranks.to_string()])
        .arg(exe)
        .arg(case)
        .args(["-o", out.to_str().unwrap_or("out/scaling/ranks/run"), "--force", "-q"])
        .args(["--threads", &threads.to_string(), "--set", &format!("simulation.max_steps={steps}")])
        .env("SPH_MPI_STATS", &stats)
        .output()
        .map_err(|e| format!("cannot run mpirun (is MPI installed?): {e}"))?;
    if !o.status.success() {
        return Err(format!("mpirun -np {ranks} failed: {}", String::from_utf8_lossy(&o.stderr)));
    }
    let text = std::fs::read_to_string(&stats).map_err(|e| {
        format!("{} has no statistics ({e}): is this `sph` built with --features mpi?", stats.display())
    })?;
    let number = |line: &str, after: &str| -> f64 {
        line.find(after)
            .map(|at| &line[at + after.len()..])
            .and_then(|rest| rest.trim_start().split(|c: char| !(c.is_ascii_digit() || c == '.')).next())
            .and_then(|n| n.parse().ok())
            .unwrap_or(0.0)
    };
    let lines: Vec<&str> = text.lines().collect();
    let root = lines.iter().find(|l| l.starts_with("rank 0:")).ok_or("no line from rank 0")?;
    let (owned, ghosts): (f64, f64) =
        lines.iter().fold((0.0, 0.0), |(o, g), l| (o + number(l, "owned"), g + number(l, "ghosts")));
    let reals: f64 = lines.iter().map(|l| number(l, "a owned particle),")).sum();
    let (steps_taken, seconds) = (number(root, "timed steps"), number(root, " in"));
    Ok(RankRun {
        particles,
        ranks,
        threads,
        throughput: particles as f64 * steps_taken / seconds.max(1e-12),
        halo: ghosts / owned.max(1.0),
        bytes_per_step: 8.0 * reals,
        splits: number(root, "splits") as u64,
    })
}

/// The markdown table of the runs, with each run's speed against one rank on as many threads.
fn table(runs: &[RankRun], cores: usize) -> String {
    let mut t = String::from(
        "| particles | ranks x threads | particle-steps/s | against 1 rank x the same cores | ghosts a particle | bytes sent a step | splits |\n|---:|---:|---:|---:|---:|---:|---:|\n",
    );
    for r in runs {
        let base = runs
            .iter()
            .find(|b| b.particles == r.particles && b.ranks == 1 && b.threads == r.ranks * r.threads);
        let against = base.map_or("".to_string(), |b| format!("{:.2}", r.throughput / b.throughput));
        let over = if r.ranks * r.threads > cores { " (oversubscribed)" } else { "" };
        t += &format!(
            "| {} | {} x {}{over} | {:.3e} | {against} | {:.3} | {:.3e} | {} |\n",
            r.particles, r.ranks, r.threads, r.throughput, r.halo, r.bytes_per_step, r.splits
        );
    }
    t
}
