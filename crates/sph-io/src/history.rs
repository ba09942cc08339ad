//! `history.csv`: one row per output time of a run with its conserved quantities, `time, step,
//! mass, momentum_x[, momentum_y[, momentum_z]], kinetic_energy, internal_energy, total_energy`.
//! Rows are flushed as they are written, so an interrupted run keeps its history; a restart cuts
//! the file back to the restart time and appends.

use std::fs;
use std::io::{self, Write};
use std::path::{Path, PathBuf};

use sph_core::Diagnostics;

/// The history file in an output directory.
pub const HISTORY_FILE: &str = "history.csv";

/// An open `history.csv`, appending rows.
pub struct History {
    file: fs::File,
    path: PathBuf,
    dimension: usize,
}

impl History {
    /// The header line of a run in `dimension` dimensions.
    fn header(dimension: usize) -> String {
        let axes = ["x", "y", "z"];
        let momentum: Vec<String> = axes[..dimension].iter().map(|a| format!("momentum_{a}")).collect();
        format!("time,step,mass,{},kinetic_energy,internal_energy,total_energy\n", momentum.join(","))
    }

    /// A new history in `dir` (replacing any), holding the header.
    pub fn create(dir: &Path, dimension: usize) -> io::Result<Self> {
        let path = dir.join(HISTORY_FILE);
        let mut file = fs::File::create(&path)?;
        file.write_all(Self::header(dimension).as_bytes())?;
        Ok(Self { file, path, dimension })
    }

    /// The history of an earlier run in `dir`, cut back to its rows up to time `t`.
    pub fn reopen(dir: &Path, dimension: usize, t: f64) -> io::Result<Self> {
        let path = dir.join(HISTORY_FILE);
        let old = fs::read_to_string(&path)?;
        let mut kept = Self::header(dimension);
        for line in old.lines().skip(1) {
            let time: f64 = line.split(',').next().and_then(|v| v.parse().ok()).unwrap_or(f64::INFINITY);
            if time <= t {
                kept.push_str(line);
                kept.push('\n');
            }
        }
        fs::write(&path, kept)?;
        let file = fs::OpenOptions::new().append(true).open(&path)?;
        Ok(Self { file, path, dimension })
    }

    /// The file's path.
    pub fn path(&self) -> &Path {
        &self.path
    }

    /// Appends the row of `time` and `step` with the diagnostics `d`, and flushes it.
    pub fn row(&mut self, time: f64, step: u64, d: &Diagnostics) -> io::Result<()> {
        let momentum: Vec<String> =
            d.momentum[..self.dimension].iter().map(|m| format!("{m:.17e}")).collect();
        writeln!(
            self.file,
            "{:.17e},{},{:.17e},{},{:.17e},{:.17e},{:.17e}",
            time,
            step,
            d.mass,
            momentum.join(","),
            d.kinetic_energy,
            d.internal_energy,
            d.total_energy()
        )?;
        self.file.flush()
    }
}
