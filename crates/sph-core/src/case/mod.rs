//! The case file: a TOML description of a run, parsed with serde (unknown keys are errors) and
//! then checked for physical sense. The CLI and the Python module read cases through this one
//! module, so `--set` and `case.set` accept the same keys and give the same messages.
//!
//! ```toml
//! [simulation]
//! dimension = 1
//! formulation = "moving-frame-form2"   # or "conventional", "moving-frame-form1"
//! kernel = "cubic-spline"
//! spacing = 0.01                       # particle spacing dx of every body
//! end_time = 0.2
//!
//! [[materials]]
//! name = "air"
//! eos = { type = "ideal-gas", gamma = 1.4 }
//!
//! [[bodies]]
//! name = "left"
//! material = "air"
//! shape = { type = "box", min = [0.0], max = [0.5] }
//! density = 1.0
//! pressure = 1.0
//! ```

use serde::{Deserialize, Serialize};

pub use crate::damage::Damage;
pub use crate::eos::Eos;
pub use crate::geometry::Shape;
pub use crate::strength::Strength;
use crate::types::Real;

mod domain;
pub mod names;
mod parse;
mod validate;

pub use parse::locate;
use parse::{apply_override, deserialize_text, deserialize_value, toml_error};

pub use domain::{Axis, DomainSection, PeriodicSection, SymmetryPlane};
pub use names::{CaseName, RelativePath};

/// A whole case.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct Case {
    /// Dimension, formulation, kernel, resolution and time integration.
    pub simulation: SimulationSection,
    /// Artificial viscosity.
    #[serde(default)]
    pub viscosity: ViscositySection,
    /// Materials, referred to by name from the bodies.
    pub materials: Vec<MaterialSection>,
    /// Bodies of particles (a case without any is valid, so that Python can add bodies from
    /// arrays; building its scene is an error).
    #[serde(default)]
    pub bodies: Vec<BodySection>,
    /// Pairs of bodies that meet through contact instead of as one continuum.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub contact: Vec<ContactSection>,
    /// Rigid frictionless planes.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub walls: Vec<WallSection>,
    /// Pairs of evolving bodies whose initial jump in state is smoothed over a width.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub interfaces: Vec<InterfaceSection>,
    /// The boundaries of the space: periodic axes.
    #[serde(default, skip_serializing_if = "DomainSection::is_open")]
    pub domain: DomainSection,
    /// Monaghan's artificial stress against the tensile instability (solids); off when absent.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub artificial_stress: Option<ArtificialStressSection>,
    /// What to write and where.
    #[serde(default)]
    pub output: OutputSection,
    /// The contents of the bodies' files and arrays (read by `sph_io::inputs::load`, or set by
    /// Python's `Case.add_body`).
    #[serde(skip)]
    pub inputs: Inputs,
}

/// `[simulation]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct SimulationSection {
    /// Name of the case (default: the file's stem, made valid by [`CaseName::from_stem`]); names
    /// the default output directory `out/<name>` and the XDMF index, so it is one plain file name.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub name: Option<CaseName>,
    /// Spatial dimension: 1, 2 or 3.
    pub dimension: usize,
    /// The SPH formulation.
    #[serde(default)]
    pub formulation: FormulationName,
    /// The smoothing kernel.
    #[serde(default)]
    pub kernel: KernelName,
    /// Particle spacing `dx` of every body that does not set its own.
    pub spacing: Real,
    /// Smoothing length factor `eta`: `h = eta dx`.
    #[serde(default = "default_eta")]
    pub smoothing_length_factor: Real,
    /// Where the initial densities come from.
    #[serde(default)]
    pub initial_density: InitialDensityName,
    /// How the smoothing length evolves.
    #[serde(default)]
    pub smoothing_length: SmoothingLengthName,
    /// Courant number of the stable step, in (0, 2] (above about 1 expect instability).
    #[serde(default = "default_courant")]
    pub courant: Real,
    /// End time.
    pub end_time: Real,
    /// Stop after this many steps even before `end_time`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_steps: Option<u64>,
    /// The discrete energy equation.
    #[serde(default)]
    pub energy: EnergyName,
    /// How a fluid's density evolves.
    #[serde(default)]
    pub density: DensityName,
    /// The instability detector's energy guard: the run stops (exit 3) when the total energy
    /// has grown by more than this fraction of its initial scale (kinetic plus absolute
    /// internal energy). `0` turns the guard off. It is off by itself where boundary particles
    /// move (they do work) or the scene starts with no energy.
    #[serde(default = "default_energy_growth_limit")]
    pub energy_growth_limit: Real,
    /// The kernel-gradient correction (solid scenes).
    #[serde(default)]
    pub gradient_correction: GradientCorrectionName,
    /// The hourglass viscosity's coefficient `alpha` (solid scenes; `0` turns it off).
    #[serde(default)]
    pub hourglass: Real,
    /// The hourglass stiffness's coefficient `beta` (solid scenes; `0` turns it off).
    #[serde(default)]
    pub hourglass_stiffness: Real,
    /// The neighbour list's skin, a fraction of the largest initial kernel support: pairs up to
    /// their own support plus the skin are listed, so that the list is rebuilt only when a
    /// particle has moved half the skin (less half the growth of its support; default 0.2). It
    /// changes the run time only, never the results: the pair loops skip the pairs beyond their
    /// support.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub neighbour_skin: Option<Real>,
    /// At a neighbour rebuild, re-sort the evolving particles by cell when more than this
    /// fraction of them are out of order (default 0.1; `1` never re-sorts). It changes the run
    /// time only, never the results, and outputs stay in each particle's original order.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub reorder_threshold: Option<Real>,
    /// The artificial conductivity's coefficient `alpha_u` (fluid scenes; `0` turns it off).
    #[serde(default)]
    pub conductivity: Real,
    /// The XSPH coefficient `eps` of the drift velocity correction (`0` turns it off).
    #[serde(default)]
    pub xsph: Real,
    /// Total-Lagrangian formulation: the Green strain (Frobenius norm of `(F^T F - I) / 2`) at
    /// which the current configuration becomes the reference (default
    /// [`crate::settings::DEFAULT_REREFERENCE_STRAIN`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub rereference_strain: Option<Real>,
    /// The cap on an adaptive smoothing length over its initial value (default
    /// [`crate::settings::DEFAULT_SMOOTHING_LENGTH_GROWTH`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub smoothing_length_growth: Option<Real>,
    /// Stop the run (exit 3) once two particles are closer than this fraction of their local
    /// spacing (`0`, the default, turns it off; see `sph_core::pairing`).
    #[serde(default)]
    pub pairing_limit: Real,
}

fn default_energy_growth_limit() -> Real {
    crate::settings::DEFAULT_ENERGY_GROWTH_LIMIT
}

fn default_eta() -> Real {
    1.3
}

fn default_courant() -> Real {
    0.6
}

/// Formulation names in case files.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum FormulationName {
    /// Conventional SPH (eqs. 3.6, 3.11).
    #[default]
    Conventional,
    /// Moving-frame form 1 (eqs. 4.20, 4.32).
    #[serde(rename = "moving-frame-form1")]
    MovingFrameForm1,
    /// Moving-frame form 2 (eqs. 4.27, 4.32).
    #[serde(rename = "moving-frame-form2")]
    MovingFrameForm2,
    /// Total-Lagrangian SPH, solids only (Vignjevic, Reveles and Campbell 2006).
    TotalLagrangian,
}

/// Kernel names in case files.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum KernelName {
    /// Cubic B-spline, support 2h.
    #[default]
    CubicSpline,
    /// Quintic B-spline, support 3h.
    QuinticSpline,
    /// Wendland C2, support 2h.
    #[serde(rename = "wendland-c2")]
    WendlandC2,
    /// Wendland C4, support 2h.
    #[serde(rename = "wendland-c4")]
    WendlandC4,
}

/// Initial-density names in case files.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum InitialDensityName {
    /// Each body's `density`, as given.
    #[default]
    Given,
    /// The summation density `sum_j m_j W_ij` of the initial lattice (masses from the given
    /// densities); the internal energy is then set so that the given pressures hold.
    Summation,
}

/// Smoothing-length evolution names in case files.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum SmoothingLengthName {
    /// `h` stays at `eta dx` (the paper's assumption).
    #[default]
    Constant,
    /// `h = eta (m / rho)^(1/D)`, following the density.
    Adaptive,
}

/// Kernel-gradient correction names in case files.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum GradientCorrectionName {
    /// The plain kernel gradient.
    #[default]
    None,
    /// Bonet and Lok's (1999) corrected gradient `B_i^-T gW`, in the velocity gradient and the
    /// momentum equation alike: exact for linear velocity fields, free surfaces included.
    BonetLok,
}

/// Energy equation names in case files.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum EnergyName {
    /// `(1/rho) (sigma - q I) : D` with the formulation's own `D`.
    #[default]
    Formulation,
    /// The symmetric conventional pair form.
    Symmetric,
    /// The energy equation dual to the formulation's momentum equation (fluids only).
    Compatible,
}

/// Density evolution names in case files.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum DensityName {
    /// The formulation's continuity equation, integrated in time.
    #[default]
    Continuity,
    /// The summation density `sum_j m_j W_ij` at each step's new positions (fluids only).
    Summation,
}

/// `[viscosity]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ViscositySection {
    /// The model.
    #[serde(default)]
    pub model: ViscosityModel,
    /// Linear coefficient `C_L` of von Neumann-Richtmyer.
    #[serde(default = "default_linear")]
    pub linear: Real,
    /// Quadratic coefficient `C_Q` of von Neumann-Richtmyer.
    #[serde(default = "default_quadratic")]
    pub quadratic: Real,
    /// Monaghan's `alpha`.
    #[serde(default = "default_alpha")]
    pub alpha: Real,
    /// Monaghan's `beta`.
    #[serde(default = "default_beta")]
    pub beta: Real,
    /// The viscosity switch (Monaghan's viscosity only).
    #[serde(default)]
    pub switch: ViscositySwitchName,
    /// The switch's floor `alpha_min` (its ceiling is `alpha`).
    #[serde(default = "default_alpha_min")]
    pub alpha_min: Real,
    /// The switch's decay constant `l` of `tau = h / (l c)`.
    #[serde(default = "default_switch_decay")]
    pub switch_decay: Real,
}

/// Viscosity switch names in case files.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum ViscositySwitchName {
    /// A fixed `alpha`.
    #[default]
    None,
    /// Morris and Monaghan (1997): each particle's own `alpha`.
    MorrisMonaghan,
}

fn default_alpha_min() -> Real {
    0.1
}

fn default_switch_decay() -> Real {
    0.2
}

impl Default for ViscositySection {
    fn default() -> Self {
        Self {
            model: ViscosityModel::default(),
            linear: default_linear(),
            quadratic: default_quadratic(),
            alpha: default_alpha(),
            beta: default_beta(),
            switch: ViscositySwitchName::default(),
            alpha_min: default_alpha_min(),
            switch_decay: default_switch_decay(),
        }
    }
}

fn default_linear() -> Real {
    0.06
}
fn default_quadratic() -> Real {
    1.5
}
fn default_alpha() -> Real {
    1.0
}
fn default_beta() -> Real {
    2.0
}

/// Viscosity model names in case files.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum ViscosityModel {
    /// Per-particle von Neumann-Richtmyer pressure (the paper's).
    #[default]
    VonNeumannRichtmyer,
    /// Monaghan's pairwise `Pi_ij`.
    Monaghan,
    /// No artificial viscosity.
    None,
}

/// `[[materials]]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct MaterialSection {
    /// Name, referred to by `bodies.material`.
    pub name: String,
    /// Equation of state.
    pub eos: Eos,
    /// Strength (none: a fluid).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub strength: Option<Strength>,
    /// Damage (none: the material never fails; solids only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub damage: Option<Damage>,
    /// The least pressure the material carries, `<= 0` (its spall strength; solids only).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pressure_cutoff: Option<Real>,
}

/// `[[contact]]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ContactSection {
    /// The two bodies' names.
    pub bodies: [String; 2],
}

/// The widest smoothed interface, in particle spacings (the larger of its two bodies').
pub const MAX_INTERFACE_WIDTH: Real = 3.0;

/// `[[interfaces]]`: the jump in the initial state between two evolving bodies, smoothed over
/// `width` (see [`crate::interface`]).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct InterfaceSection {
    /// The two bodies' names.
    pub bodies: [String; 2],
    /// The width `w` of the tanh profile (a length; a few particle spacings).
    pub width: Real,
}

/// `[[walls]]`: a rigid frictionless plane.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct WallSection {
    /// A point on the plane.
    pub point: Vec<Real>,
    /// The normal, pointing into the material (need not be of unit length).
    pub normal: Vec<Real>,
}

/// `[artificial_stress]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ArtificialStressSection {
    /// The fraction of the tensile stress that turns into repulsion.
    #[serde(default = "default_epsilon")]
    pub epsilon: Real,
    /// The exponent `n` of `(W(r) / W(dx))^n`.
    #[serde(default = "default_exponent")]
    pub exponent: i32,
}

fn default_epsilon() -> Real {
    0.3
}
fn default_exponent() -> i32 {
    4
}

/// A body's `radial_velocity`: the speed along `x - centre` (away from the centre where
/// positive).
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct RadialVelocity {
    /// The speed, positive outwards.
    pub speed: Real,
    /// The centre, `dimension` components.
    pub centre: Vec<Real>,
}

/// `[[bodies]]`.
#[derive(Clone, Debug, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct BodySection {
    /// Name, for messages.
    pub name: String,
    /// Material name.
    pub material: String,
    /// Region filled with particles on a lattice.
    pub shape: Shape,
    /// Particle spacing (default `simulation.spacing`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub spacing: Option<Real>,
    /// Initial density.
    pub density: Real,
    /// Initial pressure (sets the internal energy through the equation of state).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub pressure: Option<Real>,
    /// Initial specific internal energy (instead of `pressure`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub internal_energy: Option<Real>,
    /// Initial velocity (default zero).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity: Option<Vec<Real>>,
    /// Boundary particles: held at their initial state, moving only with their initial velocity.
    #[serde(default)]
    pub boundary: bool,
    /// Rigid rotation about the centre of the body's shape, added to `velocity` (2D: the rate
    /// `omega` of `v = omega (-(y - c_y), x - c_x)`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub angular_velocity: Option<Real>,
    /// A uniform velocity gradient `G` about the centre of the body's shape, added to
    /// `velocity`: `v += G (x - c)`, rows of `dimension` components (e.g. `[[r, 0], [0, 0]]`
    /// stretches along x at the rate `r`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub velocity_gradient: Option<Vec<Vec<Real>>>,
    /// A radial velocity field about a point, added to `velocity`: `v += speed (x - c) / |x - c|`
    /// (negative `speed`: inflow, as in Noh's implosion), zero at the point itself.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub radial_velocity: Option<RadialVelocity>,
    /// Random displacement of each particle from its lattice site, along each axis uniform in
    /// `[-jitter dx, jitter dx]` (a fraction of the spacing), from the generator seeded by `seed`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub jitter: Option<Real>,
    /// Seed of the jitter (the same seed gives the same particles).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub seed: Option<u64>,
}

/// What a case's files (and Python's arrays) hold, read before its scene is built: not part of
/// the TOML text, and carried along by overrides. Keyed by body index.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Inputs {
    /// The surfaces of the `mesh` bodies.
    pub meshes: std::collections::BTreeMap<usize, std::sync::Arc<crate::geometry::TriangleMesh>>,
    /// The particles of the `particles` and `arrays` bodies.
    pub tables: std::collections::BTreeMap<usize, std::sync::Arc<crate::particle_table::ParticleTable>>,
}

/// `[output]`.
#[derive(Clone, Debug, Default, Deserialize, Serialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    /// Output directory (default `out/<case name>`): a relative path without `..`, under the
    /// current directory; elsewhere only through the command line's `--output`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub directory: Option<RelativePath>,
    /// Output times (the end time is always written).
    #[serde(default)]
    pub times: Vec<Real>,
    /// Write every `interval` in time, in addition to `times`.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub interval: Option<Real>,
    /// Gzip-compress the snapshot datasets.
    #[serde(default)]
    pub compress: bool,
    /// The snapshot fields to write besides the ones every snapshot has (position, density,
    /// pressure, internal energy, mass, smoothing length, body); default: every field the scene
    /// has.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub fields: Option<Vec<String>>,
    /// When the restart folder is written: at every output time, at the end only, or only when
    /// the run is interrupted (Ctrl-C, SIGTERM), which always writes one.
    #[serde(default, skip_serializing_if = "RestartPolicy::is_default")]
    pub restart: RestartPolicy,
    /// With `restart = "every-output"`, write it only at output times at least this long after
    /// the last one (and at the end).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub restart_interval: Option<Real>,
    /// With symmetry planes, also write each snapshot's mirrored copies (`mirror_NNNN.h5`,
    /// `sph_io::mirror`), which the XDMF index shows beside the particles: the whole body in
    /// ParaView.
    #[serde(default, skip_serializing_if = "std::ops::Not::not")]
    pub mirror: bool,
}

/// `output.restart`.
#[derive(Clone, Copy, Debug, Default, Deserialize, Serialize, PartialEq, Eq)]
#[serde(rename_all = "kebab-case")]
pub enum RestartPolicy {
    /// At every output time (thinned by `restart_interval`).
    #[default]
    EveryOutput,
    /// At the end time only.
    End,
    /// Only when the run is interrupted.
    OnInterrupt,
}

impl RestartPolicy {
    fn is_default(&self) -> bool {
        *self == RestartPolicy::EveryOutput
    }
}

/// A case that cannot be run, with the key to fix and where it is: a line of the case file or a
/// `--set` argument.
#[derive(Clone, Debug, PartialEq, thiserror::Error)]
#[error(
    "{}{}{}{message}",
    set.as_ref().map(|s| format!("in the argument `--set {s}`: ")).unwrap_or_default(),
    key.as_ref().map(|k| format!("`{k}`: ")).unwrap_or_default(),
    line.map(|l| format!("(line {l}) ")).unwrap_or_default()
)]
pub struct CaseError {
    /// The dotted key at fault, where known.
    pub key: Option<String>,
    /// The line in the case file of the key (or of its table), where the text has it.
    pub line: Option<usize>,
    /// What is wrong and what to change.
    pub message: String,
    /// The `--set` argument (`key=value`) at fault, where the key came from one (boxed: a
    /// `CaseError` travels in many `Result`s, and stays small).
    pub set: Option<Box<String>>,
}

impl CaseError {
    /// An error about `key`.
    pub fn at(key: impl Into<String>, message: impl Into<String>) -> Self {
        Self { key: Some(key.into()), line: None, message: message.into(), set: None }
    }
}

impl Case {
    /// Parses a case from TOML text and applies `--set`-style overrides `key=value` (dotted keys,
    /// array elements by index, e.g. `bodies.0.density=2`), then validates it.
    /// An error names its key and where it is: the line of the key (or of its table) in `text`,
    /// or the override that set it.
    pub fn from_toml_str(text: &str, overrides: &[String]) -> Result<Self, CaseError> {
        let case: Case = deserialize_text(text)?;
        let located = |e: CaseError| locate(e, text, overrides);
        let case = if overrides.is_empty() {
            case
        } else {
            let mut table: toml::Table = toml::from_str(text).map_err(|e| toml_error(&e, text))?;
            for o in overrides {
                apply_override(&mut table, o)
                    .map_err(|e| CaseError { set: Some(Box::new(o.clone())), ..e })?;
            }
            deserialize_value(toml::Value::Table(table)).map_err(located)?
        };
        case.validate().map_err(located)?;
        Ok(case)
    }

    /// Applies one `key=value` override to a parsed case (re-validating it).
    pub fn set(&mut self, assignment: &str) -> Result<(), CaseError> {
        let toml::Value::Table(mut table) = toml::Value::try_from(&*self).map_err(|e| CaseError {
            key: None,
            line: None,
            message: e.to_string(),
            set: None,
        })?
        else {
            unreachable!("a case serialises to a table")
        };
        let from_set =
            |e: CaseError| CaseError { set: Some(Box::new(assignment.to_string())), line: None, ..e };
        apply_override(&mut table, assignment).map_err(from_set)?;
        let mut case = deserialize_value(toml::Value::Table(table)).map_err(from_set)?;
        // What the files held stays, for the bodies whose shape the assignment left alone.
        let same = |k: &usize| case.bodies.get(*k).map(|b| &b.shape) == self.bodies.get(*k).map(|b| &b.shape);
        case.inputs = self.inputs.clone();
        case.inputs.meshes.retain(|k, _| same(k));
        case.inputs.tables.retain(|k, _| same(k));
        case.validate().map_err(|e| locate(e, "", &[assignment.to_string()]))?;
        *self = case;
        Ok(())
    }

    /// The case's name: `simulation.name`, or [`CaseName::DEFAULT`] when it has none (the CLI and
    /// `Case.from_toml` name a case after its file's stem when it has none).
    pub fn name(&self) -> &str {
        self.simulation.name.as_deref().unwrap_or(CaseName::DEFAULT)
    }

    /// Names the case after the stem of the file `path` (made valid by [`CaseName::from_stem`])
    /// unless it names itself.
    pub fn name_after_file(&mut self, path: &std::path::Path) {
        if self.simulation.name.is_none() {
            self.simulation.name = Some(CaseName::from_stem(path));
        }
    }

    /// The case serialised back to TOML (for `run.toml` and `sph check`).
    pub fn to_toml(&self) -> String {
        toml::to_string_pretty(self).unwrap_or_default()
    }

    /// Output times in increasing order, ending with the end time.
    pub fn output_times(&self) -> Vec<Real> {
        let end = self.simulation.end_time;
        let mut times: Vec<Real> =
            self.output.times.iter().copied().filter(|&t| t > 0.0 && t < end).collect();
        if let Some(dt) = self.output.interval {
            let n = (end / dt - 1e-9).floor() as u64;
            times.extend((1..=n).map(|k| k as Real * dt).filter(|&t| t < end * (1.0 - 1e-12)));
        }
        times.push(end);
        times.sort_by(|a, b| a.total_cmp(b));
        times.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * end);
        times
    }
}

/// The most output times a case may ask for (each writes a snapshot): a guard against an
/// `output.interval` so small that listing its times would exhaust the memory.
pub const MAX_OUTPUT_TIMES: usize = 100_000;
