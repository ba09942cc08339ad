//! Particles given as a list instead of a shape to fill: read from a file (`shape = { type =
//! "particles", file = ... }`, read by `sph-io`) or handed over as arrays from Python.
//!
//! A table holds the positions and, where given, per-particle values that replace the body's
//! uniform ones. Each particle of a table body takes
//!
//! - its `velocity`, else the body's `velocity` (and velocity field);
//! - its `density`, else the body's `density`;
//! - its `internal_energy`, else the energy its `pressure` gives at its density through the
//!   material's equation of state, else the body's `internal_energy` or `pressure` at its density;
//! - its `mass`, else its `volume` times its density, else its density times `dx^D` (`dx` the
//!   body's spacing);
//! - its `smoothing_length`, else `simulation.smoothing_length_factor` times `dx`.

use crate::types::Real;

/// The columns a table may have besides the positions, by name (as in a snapshot).
pub const SCALAR_COLUMNS: [&str; 6] =
    ["density", "pressure", "internal_energy", "mass", "volume", "smoothing_length"];

/// Particles as a list: positions and optional per-particle values, each `None` where not given.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct ParticleTable {
    /// Where the table came from, for messages (a file name, or `Python arrays`).
    pub source: String,
    /// Number of components of each position and velocity.
    pub dimension: usize,
    /// Positions, `dimension` values a particle.
    pub position: Vec<Real>,
    /// Velocities, `dimension` values a particle.
    pub velocity: Option<Vec<Real>>,
    /// Densities.
    pub density: Option<Vec<Real>>,
    /// Pressures (used where `internal_energy` is not given).
    pub pressure: Option<Vec<Real>>,
    /// Specific internal energies.
    pub internal_energy: Option<Vec<Real>>,
    /// Masses.
    pub mass: Option<Vec<Real>>,
    /// Volumes (used where `mass` is not given).
    pub volume: Option<Vec<Real>>,
    /// Smoothing lengths.
    pub smoothing_length: Option<Vec<Real>>,
    /// Body ids (a snapshot's `body`), for choosing one body of a file.
    pub body: Option<Vec<i32>>,
}

impl ParticleTable {
    /// Number of particles.
    pub fn len(&self) -> usize {
        self.position.len() / self.dimension.max(1)
    }

    /// Whether the table holds no particle.
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// A scalar column by name (one of [`SCALAR_COLUMNS`]).
    pub fn scalar(&self, name: &str) -> Option<&[Real]> {
        match name {
            "density" => self.density.as_deref(),
            "pressure" => self.pressure.as_deref(),
            "internal_energy" => self.internal_energy.as_deref(),
            "mass" => self.mass.as_deref(),
            "volume" => self.volume.as_deref(),
            "smoothing_length" => self.smoothing_length.as_deref(),
            _ => None,
        }
    }

    /// A mutable scalar column by name (one of [`SCALAR_COLUMNS`]).
    pub fn scalar_mut(&mut self, name: &str) -> Option<&mut Option<Vec<Real>>> {
        match name {
            "density" => Some(&mut self.density),
            "pressure" => Some(&mut self.pressure),
            "internal_energy" => Some(&mut self.internal_energy),
            "mass" => Some(&mut self.mass),
            "volume" => Some(&mut self.volume),
            "smoothing_length" => Some(&mut self.smoothing_length),
            _ => None,
        }
    }

    /// The rows whose `body` column equals `id`; an error when there is no such column.
    pub fn of_body(&self, id: i32) -> Result<ParticleTable, String> {
        let Some(body) = &self.body else {
            return Err(format!("`{}` has no `body` column to choose body {id} by", self.source));
        };
        let keep: Vec<usize> = (0..self.len()).filter(|&i| body[i] == id).collect();
        let d = self.dimension;
        let rows =
            |v: &Vec<Real>, w: usize| keep.iter().flat_map(|&i| v[i * w..(i + 1) * w].to_vec()).collect();
        let pick = |v: &Option<Vec<Real>>| v.as_ref().map(|v| rows(v, 1));
        Ok(ParticleTable {
            source: format!("{} (body {id})", self.source),
            dimension: d,
            position: rows(&self.position, d),
            velocity: self.velocity.as_ref().map(|v| rows(v, d)),
            density: pick(&self.density),
            pressure: pick(&self.pressure),
            internal_energy: pick(&self.internal_energy),
            mass: pick(&self.mass),
            volume: pick(&self.volume),
            smoothing_length: pick(&self.smoothing_length),
            body: Some(vec![id; keep.len()]),
        })
    }

    /// Checks the table against a `d`-dimensional case: the widths and lengths of the columns,
    /// finite values, and positive densities, masses, volumes and smoothing lengths, non-negative
    /// internal energies. The message names the column, the row and the source.
    pub fn check(&self, d: usize) -> Result<(), String> {
        let src = &self.source;
        if self.dimension != d {
            return Err(format!(
                "`{src}`: column `position` has {} components a particle, but the case is {d}-dimensional",
                self.dimension
            ));
        }
        if self.position.is_empty() || !self.position.len().is_multiple_of(d) {
            return Err(format!("`{src}`: column `position` holds no particle"));
        }
        let n = self.len();
        let check_values = |name: &str, values: &[Real], width: usize| -> Result<(), String> {
            if values.len() != n * width {
                return Err(format!(
                    "`{src}`: column `{name}` holds {} values, not {n} x {width} (one row a particle)",
                    values.len()
                ));
            }
            if let Some(k) = values.iter().position(|v| !v.is_finite()) {
                return Err(format!("`{src}`: column `{name}` holds {} at row {}", values[k], k / width));
            }
            Ok(())
        };
        check_values("position", &self.position, d)?;
        if let Some(v) = &self.velocity {
            check_values("velocity", v, d)?;
        }
        for name in SCALAR_COLUMNS {
            let Some(values) = self.scalar(name) else { continue };
            check_values(name, values, 1)?;
            let (bad, need) = match name {
                "internal_energy" => (values.iter().position(|&v| v < 0.0), "non-negative"),
                "pressure" => (None, ""),
                _ => (values.iter().position(|&v| v <= 0.0), "positive"),
            };
            if let Some(k) = bad {
                return Err(format!(
                    "`{src}`: column `{name}` holds {} at row {k}: it must be {need}",
                    values[k]
                ));
            }
        }
        if let Some(b) = &self.body {
            if b.len() != n {
                return Err(format!("`{src}`: column `body` holds {} values, not {n}", b.len()));
            }
        }
        if let Some((a, b)) = self.coincident() {
            let at: Vec<String> = self.position[a * d..(a + 1) * d].iter().map(|x| x.to_string()).collect();
            return Err(format!(
                "`{src}`: rows {a} and {b} are at the same position ({}): two particles cannot \
                 share a place (their kernel gradient is zero, and they would move as one); remove \
                 or move one of them",
                at.join(", ")
            ));
        }
        Ok(())
    }

    /// The first two rows (in row order) at the same position, if any: the rows sorted by
    /// position, neighbours in that order compared.
    fn coincident(&self) -> Option<(usize, usize)> {
        let d = self.dimension.max(1);
        let at = |i: usize| &self.position[i * d..(i + 1) * d];
        let order = |i: &usize, j: &usize| {
            at(*i).iter().zip(at(*j)).map(|(a, b)| a.total_cmp(b)).find(|o| o.is_ne()).unwrap_or(i.cmp(j))
        };
        let mut rows: Vec<usize> = (0..self.len()).collect();
        rows.sort_unstable_by(order);
        rows.windows(2).filter(|w| at(w[0]) == at(w[1])).map(|w| (w[0].min(w[1]), w[0].max(w[1]))).min()
    }
}
