//! The restart folder of a run: the complete state at the last output time, as `state.h5` (the
//! snapshot layout of [`crate::snapshot`], with the integrator's fields) and `clock.toml` (the
//! step, the active count and the step sizes). `sph restart` continues a run from it bit for bit.

use std::collections::BTreeMap;
use std::fs;
use std::path::{Path, PathBuf};

use serde::{Deserialize, Serialize};
use sph_core::scene::{RestartState, Solver};

use crate::snapshot::{read_snapshot, write_snapshot, Field, FieldData, Header, OwnedData, SnapshotError};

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
    let s = solver.restart_state();
    let (n, d) = (s.mass.len(), s.dimension);
    let header = Header {
        time: s.time,
        step: s.steps,
        dimension: d,
        formulation: solver.formulation().to_string(),
        kernel: solver.kernel().to_string(),
    };
    let real = |name, shape, data| Field { name, shape, data: FieldData::Real(data) };
    // The caps exist for the active particles; boundary rows repeat their fixed h.
    let mut cap = s.smoothing_length.clone();
    cap[..s.active].copy_from_slice(&s.smoothing_length_cap);
    let fields = [
        real("position", vec![n, d], &s.position),
        real("velocity_half_step", vec![n, d], &s.velocity_half_step),
        real("acceleration", vec![n, d], &s.acceleration),
        real("density", vec![n], &s.density),
        real("internal_energy", vec![n], &s.internal_energy),
        real("pressure", vec![n], &s.pressure),
        real("sound_speed", vec![n], &s.sound_speed),
        real("viscous_pressure", vec![n], &s.viscous_pressure),
        real("smoothing_length", vec![n], &s.smoothing_length),
        real("smoothing_length_cap", vec![n], &cap),
        real("mass", vec![n], &s.mass),
        Field { name: "body", shape: vec![n], data: FieldData::Integer(&s.body) },
        Field { name: "material", shape: vec![n], data: FieldData::Integer(&s.material) },
    ];
    let mut fields = fields.to_vec();
    if !s.deviatoric.is_empty() {
        fields.push(real("deviatoric", vec![n, 3, 3], &s.deviatoric));
        fields.push(real("plastic_strain", vec![n], &s.plastic_strain));
    }
    if !s.reference_position.is_empty() {
        fields.push(real("reference_position", vec![n, s.dimension], &s.reference_position));
    }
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

/// Reads a restart folder written by [`write_restart`].
pub fn read_restart(dir: &Path) -> Result<RestartState, RestartError> {
    let path = &dir.join("state.h5");
    if !path.exists() {
        return Err(RestartError::Missing { path: path.clone() });
    }
    let (header, fields) = read_snapshot(path)?;
    let mut real: BTreeMap<String, Vec<f64>> = BTreeMap::new();
    let mut int: BTreeMap<String, Vec<i32>> = BTreeMap::new();
    for f in fields {
        match f.data {
            OwnedData::Real(v) => {
                real.insert(f.name, v);
            }
            OwnedData::Integer(v) => {
                int.insert(f.name, v);
            }
        }
    }
    let bad = |what: &str| RestartError::Lacks { path: path.clone(), what: what.to_string() };
    let clock_path = dir.join(CLOCK_FILE);
    let clock_error = |reason: String| RestartError::Clock { path: clock_path.clone(), reason };
    let text = fs::read_to_string(&clock_path).map_err(|e| clock_error(e.to_string()))?;
    let clock: Clock = toml::from_str(&text).map_err(|e| clock_error(e.message().to_string()))?;
    if clock.step != header.step {
        return Err(RestartError::Mismatch { state: path.clone(), clock: clock_path });
    }
    let active = clock.active;
    let step_sizes = [clock.last_dt, clock.next_dt, clock.first_dt];
    let mut take = |k: &str| real.remove(k).ok_or_else(|| bad(k));
    let state = RestartState {
        dimension: header.dimension,
        active,
        time: header.time,
        steps: header.step,
        step_sizes,
        position: take("position")?,
        velocity_half_step: take("velocity_half_step")?,
        acceleration: take("acceleration")?,
        density: take("density")?,
        internal_energy: take("internal_energy")?,
        pressure: take("pressure")?,
        sound_speed: take("sound_speed")?,
        viscous_pressure: take("viscous_pressure")?,
        smoothing_length: take("smoothing_length")?,
        smoothing_length_cap: {
            let mut cap = take("smoothing_length_cap")?;
            cap.truncate(active);
            cap
        },
        mass: take("mass")?,
        body: int.remove("body").ok_or_else(|| bad("body"))?,
        material: int.remove("material").ok_or_else(|| bad("material"))?,
        deviatoric: real.remove("deviatoric").unwrap_or_default(),
        plastic_strain: real.remove("plastic_strain").unwrap_or_default(),
        reference_position: real.remove("reference_position").unwrap_or_default(),
    };
    Ok(state)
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
