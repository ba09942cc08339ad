//! The restart folder of a run: the complete state at the last output time, as `state.h5` (the
//! snapshot layout of [`crate::snapshot`], with every field the field table marks for restarts,
//! [`sph_core::fields::Field::restart`]) and `clock.toml` (the step, the active count and the step
//! sizes). `sph restart` continues a run from it bit for bit.

use std::fs;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sph_core::fields::{Field as Column, FieldData as Values};
use sph_core::scene::{Restart, Solver};

use crate::contents::{datasets, header};
use crate::snapshot::{read_snapshot, write_snapshot, Header, OwnedData, SnapshotError};

/// The restart folder in an output directory. It is a folder so that the directory's `*.h5`
/// files stay the snapshots, one per output time.
pub const RESTART_DIR: &str = "restart";

/// The clock file in the restart folder.
const CLOCK_FILE: &str = "clock.toml";

/// Why a restart folder could not be read.
#[derive(Debug, thiserror::Error)]
pub enum RestartError {
    /// The run wrote no restart state.
    #[error("{} does not exist: the run wrote no restart state", path.display())]
    Missing {
        /// The state file looked for.
        path: PathBuf,
    },
    /// The state file lacks a field.
    #[error("the restart file {} lacks `{what}`", path.display())]
    Lacks {
        /// The state file.
        path: PathBuf,
        /// The missing field.
        what: String,
    },
    /// The clock file is missing or does not hold the clock.
    #[error("the restart clock {} cannot be read: {reason}", path.display())]
    Clock {
        /// The clock file.
        path: PathBuf,
        /// What is wrong with it.
        reason: String,
    },
    /// The state and the clock are from different steps.
    #[error(
        "{} and {} are from different steps: the run was stopped while writing them",
        state.display(),
        clock.display()
    )]
    Mismatch {
        /// The state file.
        state: PathBuf,
        /// The clock file.
        clock: PathBuf,
    },
    /// The state file could not be read.
    #[error("{0}")]
    Snapshot(#[from] SnapshotError),
}

/// `clock.toml`: the integrator's clock beside the state (TOML writes each `f64` exactly).
#[derive(Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
struct Clock {
    /// The step of the state.
    step: u64,
    /// Evolving particles (the rest are boundary particles).
    active: usize,
    /// The last step size taken.
    last_dt: f64,
    /// The next stable step size.
    next_dt: f64,
    /// The first step size of the run.
    first_dt: f64,
}

/// Writes the restart folder `dir` of `solver`: `state.h5` (the snapshot layout, with the
/// integrator's fields) and `clock.toml`.
pub fn write_restart(dir: &Path, solver: &dyn Solver) -> Result<(), SnapshotError> {
    fs::create_dir_all(dir).map_err(|error| SnapshotError::Io {
        path: dir.to_path_buf(),
        action: "create the restart folder".into(),
        error,
    })?;
    let path = &dir.join("state.h5");
    let s = solver.restart();
    let header = Header { time: s.time, step: s.steps, ..header(solver) };
    let fields = datasets(s.particles, s.dimension, s.fields.iter().map(|(c, v)| (*c, v)));
    write_snapshot(path, &header, &fields, false)?;
    let [last_dt, next_dt, first_dt] = s.step_sizes;
    let clock = Clock { step: s.steps, active: s.active, last_dt, next_dt, first_dt };
    let clock_path = dir.join(CLOCK_FILE);
    let text = toml::to_string(&clock).map_err(|e| SnapshotError::Io {
        path: clock_path.clone(),
        action: "write the restart clock".into(),
        error: std::io::Error::other(e),
    })?;
    fs::write(&clock_path, text).map_err(|error| SnapshotError::Io {
        path: clock_path,
        action: "write the restart clock".into(),
        error,
    })
}

/// Reads a restart folder written by [`write_restart`]: every dataset the field table knows,
/// with the clock. Whether the fields fit a run is checked when the run resumes from them
/// ([`sph_core::scene::resume`]).
pub fn read_restart(dir: &Path) -> Result<Restart, RestartError> {
    let path = &dir.join("state.h5");
    if !path.exists() {
        return Err(RestartError::Missing { path: path.clone() });
    }
    let (header, fields) = read_snapshot(path)?;
    let clock_path = dir.join(CLOCK_FILE);
    let clock_error = |reason: String| RestartError::Clock { path: clock_path.clone(), reason };
    let text = fs::read_to_string(&clock_path).map_err(|e| clock_error(e.to_string()))?;
    let clock: Clock = toml::from_str(&text).map_err(|e| clock_error(e.message().to_string()))?;
    if clock.step != header.step {
        return Err(RestartError::Mismatch { state: path.clone(), clock: clock_path });
    }
    let particles = fields.first().and_then(|f| f.shape.first().copied()).unwrap_or(0);
    let mut columns = Vec::new();
    for f in fields {
        let Some(column) = Column::named(&f.name).filter(|c| c.spec().restart) else { continue };
        let values = match f.data {
            OwnedData::Real(v) => Values::Real(v),
            OwnedData::Integer(v) => Values::Integer(v),
        };
        columns.push((column, values));
    }
    columns.sort_by_key(|(c, _)| *c);
    if let Some(missing) = Column::restart()
        .find(|c| c.spec().scope == sph_core::fields::Scope::All && !columns.iter().any(|(d, _)| d == c))
    {
        return Err(RestartError::Lacks { path: path.clone(), what: missing.spec().name.to_string() });
    }
    Ok(Restart {
        dimension: header.dimension,
        particles,
        active: clock.active,
        time: header.time,
        steps: header.step,
        step_sizes: [clock.last_dt, clock.next_dt, clock.first_dt],
        fields: columns,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_clock_reads_back_bit_for_bit() {
        let clock = Clock { step: 12, active: 100, last_dt: 0.1 + 0.2, next_dt: 1e-300, first_dt: 5e-324 };
        let text = toml::to_string(&clock).unwrap();
        assert_eq!(toml::from_str::<Clock>(&text).unwrap(), clock, "{text}");
        assert!(toml::from_str::<Clock>("step = 1\nactive = 2\nlast_dt = 0.1\n").is_err());
    }
}
