//! `sph.Simulation`: a newtype around the solver a case describes (`Box<dyn Solver>`), its
//! state as numpy arrays, and the run loop of the CLI with a Python callback at the output times.

use std::path::PathBuf;
use std::sync::{Mutex, MutexGuard};
use std::time::{Duration, Instant};

use numpy::ndarray::{ArrayD, IxDyn};
use numpy::{IntoPyArray, PyReadonlyArrayDyn, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sph_core::case::Case;
use sph_core::case::CaseError;
use sph_core::fields::{Field, FieldData};
use sph_core::scene::{self, Initial, Solver};
use sph_core::Instability;

use crate::case::PyCase;
use crate::detached;
use crate::errors::{case_error, instability_error, SphError};

/// Longest stretch of stepping between two checks for Ctrl-C (the GIL is taken back briefly for
/// each check).
const SIGNAL_CHECK_INTERVAL: Duration = Duration::from_millis(50);

/// A running simulation of a case.
///
/// `Simulation(case)` sets up the particles of `case` (a copy: changing the case afterwards does
/// not change the simulation). `step()` takes one step, `run()` advances through the output
/// times; both release the GIL, so other Python threads run meanwhile, and stop with
/// `KeyboardInterrupt` on Ctrl-C (between steps, leaving a consistent state that can be run
/// further). The state properties return copies as numpy arrays; `velocity` can be assigned,
/// and before the first step `density`, `internal_energy`, `pressure` and `deviatoric_stress`
/// too (the scene is then set up again with them).
#[pyclass(module = "sph_solver", name = "Simulation", frozen)]
pub struct PySimulation {
    /// The solver; locked only while the GIL is released (see [`PySimulation::with_solver`]).
    solver: Mutex<Box<dyn Solver>>,
    /// The case it was built from.
    case: Case,
    /// The initial values set from Python before the first step (the solver is rebuilt with
    /// them at each change).
    initial: Mutex<Initial>,
}

/// Why one stretch of stepping (with the GIL released) ended.
enum Stretch {
    /// The target time was reached.
    Reached,
    /// `simulation.max_steps` was reached first.
    MaxSteps,
    /// Time to check for signals; the target is still ahead.
    Pause,
}

impl PySimulation {
    /// The values of an initial-value setter as a flat array of `width` values a particle,
    /// checked for shape; a `CaseError` keyed `field` otherwise, or after the first step.
    fn initial_values(
        &self,
        py: Python<'_>,
        field: &str,
        value: &Bound<'_, PyAny>,
        width: usize,
    ) -> PyResult<Vec<f64>> {
        let (n, steps) = self.with_solver(py, |s| (s.len(), s.steps()))?;
        if steps > 0 {
            let message = format!("can be set only before the first step (this run has taken {steps})");
            return Err(case_error(py, &CaseError::at(field, message)));
        }
        let (shape, values) = crate::case::floats(py, value)?;
        let expected: Vec<usize> = match width {
            1 => vec![n],
            9 => vec![n, 3, 3],
            w => vec![n, w],
        };
        if shape != expected {
            let message = format!("needs shape {expected:?}, not {shape:?}");
            return Err(case_error(py, &CaseError::at(field, message)));
        }
        Ok(values)
    }

    /// Sets the scene up again with the initial values changed by `change` (kept only if the
    /// scene can be built with them).
    fn rebuild(&self, py: Python<'_>, change: impl FnOnce(&mut Initial)) -> PyResult<()> {
        let mut initial = self.initial.lock().unwrap_or_else(|e| e.into_inner()).clone();
        change(&mut initial);
        let case = &self.case;
        let built = detached(py, || scene::build_with(case, &initial))?.map_err(|e| case_error(py, &e))?;
        detached(py, move || *self.lock() = built)?;
        *self.initial.lock().unwrap_or_else(|e| e.into_inner()) = initial;
        Ok(())
    }

    /// Runs `f` on the solver with the GIL released (through [`detached`]).
    ///
    /// The lock is taken only with the GIL released and `f` never takes the GIL, so a thread that
    /// waits here never blocks one that holds the solver: no deadlock, whichever threads use it.
    fn with_solver<T: Send>(
        &self,
        py: Python<'_>,
        f: impl FnOnce(&mut dyn Solver) -> T + Send,
    ) -> PyResult<T> {
        detached(py, || f(&mut **self.lock()))
    }

    /// The solver, recovering it if a panic (already reported as an `SphError`) poisoned the lock.
    fn lock(&self) -> MutexGuard<'_, Box<dyn Solver>> {
        self.solver.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
    }

    /// A copy of the state.
    /// A copy of one field as a numpy array of shape `N` plus the field's own (`N x D`,
    /// `N x D x D`); `None` where the scene has no such field.
    fn field<'py>(&self, py: Python<'py>, field: Field) -> PyResult<Option<Bound<'py, PyAny>>> {
        let (values, n, d) = self.with_solver(py, |s| (s.field(field), s.len(), s.dimension()))?;
        values.map(|v| array(py, field, v, n, d)).transpose()
    }

    /// A copy of a field every scene has.
    fn field_of_all<'py>(&self, py: Python<'py>, field: Field) -> PyResult<Bound<'py, PyAny>> {
        self.field(py, field)?
            .ok_or_else(|| SphError::new_err(format!("internal error: no field `{}`", field.spec().name)))
    }

    /// Steps towards `target` until it is reached, `max_steps` is reached or it is time to check
    /// for signals: the CLI's inner loop (`step_towards`, then the step-count check).
    fn stretch(&self, py: Python<'_>, target: f64, max_steps: u64) -> PyResult<Result<Stretch, Instability>> {
        self.with_solver(py, |s| {
            let start = Instant::now();
            loop {
                let ahead = s.step_towards(target)?;
                if !ahead {
                    return Ok(Stretch::Reached);
                }
                if s.steps() >= max_steps {
                    return Ok(Stretch::MaxSteps);
                }
                if start.elapsed() >= SIGNAL_CHECK_INTERVAL {
                    return Ok(Stretch::Pause);
                }
            }
        })
    }
}

/// The numpy array of `field`'s values for `n` particles in `d` dimensions: shape `N` plus the
/// field's per-particle shape from the field table.
fn array<'py>(
    py: Python<'py>,
    field: Field,
    values: FieldData,
    n: usize,
    d: usize,
) -> PyResult<Bound<'py, PyAny>> {
    let mut shape = vec![n];
    shape.extend(field.spec().layout.shape(d));
    let wrong = |e: numpy::ndarray::ShapeError| {
        SphError::new_err(format!(
            "internal error: the field `{}` has the wrong length: {e}",
            field.spec().name
        ))
    };
    Ok(match values {
        FieldData::Real(v) => {
            ArrayD::from_shape_vec(IxDyn(&shape), v).map_err(wrong)?.into_pyarray(py).into_any()
        }
        FieldData::Integer(v) => {
            ArrayD::from_shape_vec(IxDyn(&shape), v).map_err(wrong)?.into_pyarray(py).into_any()
        }
    })
}

#[pymethods]
impl PySimulation {
    /// Sets up the particles of `case` (raises `CaseError` if it cannot be run).
    #[new]
    fn new(py: Python<'_>, case: PyRef<'_, PyCase>) -> PyResult<Self> {
        let case = case.0.clone();
        let built = detached(py, || scene::build(&case))?;
        let solver = built.map_err(|e| case_error(py, &e))?;
        Ok(Self { solver: Mutex::new(solver), case, initial: Mutex::new(Initial::default()) })
    }

    /// Takes one step of the stable size (`dt`). Raises `InstabilityError` if the state becomes
    /// unphysical, and `KeyboardInterrupt` if Ctrl-C was pressed during the step.
    fn step(&self, py: Python<'_>) -> PyResult<()> {
        self.with_solver(py, |s| s.step())?.map_err(|e| instability_error(py, &e))?;
        py.check_signals()
    }

    /// Advances the simulation through the output times up to `until`, as the `sph` command does.
    ///
    /// `until` defaults to the case's `simulation.end_time`. The output times are the case's
    /// (`output.times`, `output.interval`, the end time) that lie ahead of `time`, then `until`;
    /// with `every`, they are the multiples of `every` instead (then `until`). Steps are clipped to
    /// land on each output time exactly, as in the CLI, so `Simulation(case).run()` computes
    /// bit for bit what `sph CASE` writes. `simulation.max_steps` stops the run as in the CLI.
    ///
    /// `callback(sim)` is called at each output time reached (and where `max_steps` stops the
    /// run), not at the start; if it returns `False` the run stops there. Exceptions it raises
    /// propagate.
    ///
    /// Returns True if `until` was reached, False if the callback or `max_steps` stopped the run
    /// first. Raises `InstabilityError` (the state stays as it became, for inspection) and
    /// `KeyboardInterrupt` on Ctrl-C (checked every 50 ms; the state is then that of a whole
    /// step, and `run` can be called again to go on). The GIL is released while stepping.
    #[pyo3(signature = (until = None, callback = None, every = None))]
    fn run(
        slf: &Bound<'_, Self>,
        until: Option<f64>,
        callback: Option<&Bound<'_, PyAny>>,
        every: Option<f64>,
    ) -> PyResult<bool> {
        let py = slf.py();
        let this = slf.get();
        let until = until.unwrap_or(this.case.simulation.end_time);
        if !until.is_finite() {
            return Err(SphError::new_err(format!("`until` must be a finite time, not {until}")));
        }
        if let Some(every) = every {
            if !(every > 0.0 && every.is_finite()) {
                return Err(SphError::new_err(format!("`every` must be a positive time, not {every}")));
            }
        }
        let max_steps = this.case.simulation.max_steps.unwrap_or(u64::MAX);
        let (mut now, steps) = this.with_solver(py, |s| (s.time(), s.steps()))?;
        if steps >= max_steps {
            return Ok(false);
        }
        // Output times closer than this to `until` are `until` (as `Case::output_times` merges them).
        let tolerance = 1e-12 * until.abs();
        let case_times = this.case.output_times();
        let mut case_times = case_times.iter().copied();
        while now < until {
            let next = match every {
                None => case_times.find(|&t| t > now && t < until - tolerance),
                Some(every) => {
                    let mut k = (now / every).floor() + 1.0;
                    while k * every <= now {
                        k += 1.0;
                    }
                    Some(k * every).filter(|&t| t < until - tolerance)
                }
            };
            let target = next.unwrap_or(until);
            let stop = loop {
                match this.stretch(py, target, max_steps)? {
                    Ok(Stretch::Pause) => py.check_signals()?,
                    Ok(stop) => break stop,
                    Err(e) => return Err(instability_error(py, &e)),
                }
            };
            py.check_signals()?;
            if let Some(callback) = callback {
                let answer = callback.call1((slf,))?;
                if !answer.is_none() && !answer.is_truthy()? {
                    return Ok(false);
                }
            }
            if matches!(stop, Stretch::MaxSteps) || this.with_solver(py, |s| s.steps())? >= max_steps {
                return Ok(false);
            }
            now = this.with_solver(py, |s| s.time())?;
        }
        Ok(true)
    }

    /// Simulated time.
    #[getter]
    fn time(&self, py: Python<'_>) -> PyResult<f64> {
        self.with_solver(py, |s| s.time())
    }

    /// Steps taken so far.
    #[getter]
    fn step_count(&self, py: Python<'_>) -> PyResult<u64> {
        self.with_solver(py, |s| s.steps())
    }

    /// The stable time step that the next `step()` will take.
    #[getter]
    fn dt(&self, py: Python<'_>) -> PyResult<f64> {
        self.with_solver(py, |s| s.next_dt())
    }

    /// Spatial dimension D (1, 2 or 3).
    #[getter]
    fn dimension(&self, py: Python<'_>) -> PyResult<usize> {
        self.with_solver(py, |s| s.dimension())
    }

    /// Name of the SPH formulation (one of `sph.formulations()`).
    #[getter]
    fn formulation(&self, py: Python<'_>) -> PyResult<&'static str> {
        self.with_solver(py, |s| s.formulation())
    }

    /// Name of the smoothing kernel (one of `sph.kernels()`).
    #[getter]
    fn kernel(&self, py: Python<'_>) -> PyResult<&'static str> {
        self.with_solver(py, |s| s.kernel())
    }

    /// Number of evolving particles; they come first in every array, the boundary particles
    /// (held at their initial state) after them.
    #[getter]
    fn active_count(&self, py: Python<'_>) -> PyResult<usize> {
        self.with_solver(py, |s| s.active())
    }

    /// A copy of the case the simulation was built from.
    #[getter]
    fn case(&self) -> PyCase {
        PyCase(self.case.clone())
    }

    /// Number of particles N, boundary particles included.
    fn __len__(&self, py: Python<'_>) -> PyResult<usize> {
        self.with_solver(py, |s| s.len())
    }

    /// Positions, float64 array N x D (a copy).
    #[getter]
    fn position<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.field_of_all(py, Field::Position)
    }

    /// Velocities at the current time, float64 array N x D (a copy).
    ///
    /// Assign an N x D array-like to set them, e.g. before running:
    /// `v = sim.velocity; v[:, 0] += 1.0; sim.velocity = v`.
    #[getter]
    fn velocity<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.field_of_all(py, Field::Velocity)
    }

    /// Sets the velocities at the current time from an N x D array-like (float64 after
    /// conversion); raises `SphError` for another shape.
    #[setter]
    fn set_velocity(&self, py: Python<'_>, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let np = py.import("numpy")?;
        let array = np.call_method1("asarray", (value, np.getattr("float64")?))?;
        let array: PyReadonlyArrayDyn<'_, f64> = array.extract()?;
        let (n, d) = self.with_solver(py, |s| (s.len(), s.dimension()))?;
        if array.shape() != [n, d] {
            return Err(SphError::new_err(format!(
                "velocity must have shape ({n}, {d}), not {:?}",
                array.shape()
            )));
        }
        let values: Vec<f64> = array.as_array().iter().copied().collect();
        if let Some(bad) = values.iter().position(|v| !v.is_finite()) {
            return Err(SphError::new_err(format!(
                "velocity of particle {} is not finite: {}",
                bad / d.max(1),
                values[bad]
            )));
        }
        let steps = self.with_solver(py, |s| s.steps())?;
        if steps == 0 {
            // Kept for the scene's rebuilds by the other initial-value setters.
            self.initial.lock().unwrap_or_else(|e| e.into_inner()).velocity = Some(values.clone());
        }
        self.with_solver(py, |s| s.set_velocity(&values))?.map_err(SphError::new_err)
    }

    /// Sets the densities before the first step from an array of N (a `CaseError` for another
    /// shape, a non-positive or non-finite value, or after the first step). The scene is set up
    /// again with them (after the case's summation start, if it has one): the pressures follow
    /// from the equation of state at the particles' internal energies, unless `pressure` is set.
    #[setter]
    fn set_density(&self, py: Python<'_>, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let values = self.initial_values(py, "density", value, 1)?;
        self.rebuild(py, |i| i.density = Some(values))
    }

    /// Sets the specific internal energies before the first step from an array of N (>= 0); the
    /// scene is set up again with them (see `density`).
    #[setter]
    fn set_internal_energy(&self, py: Python<'_>, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let values = self.initial_values(py, "internal_energy", value, 1)?;
        self.rebuild(py, |i| {
            i.internal_energy = Some(values);
            i.pressure = None;
        })
    }

    /// Sets the pressures before the first step from an array of N: each particle's internal
    /// energy becomes the one its equation of state gives at its density (a `CaseError` where
    /// that would be negative, or where the pressure does not depend on energy).
    #[setter]
    fn set_pressure(&self, py: Python<'_>, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let values = self.initial_values(py, "pressure", value, 1)?;
        self.rebuild(py, |i| {
            i.pressure = Some(values);
            i.internal_energy = None;
        })
    }

    /// The 3 x 3 deviatoric stress `S` (plane strain in 2D, uniaxial strain in 1D), float64
    /// array N x 3 x 3 (a copy), in scenes with strength; None in gas scenes.
    #[getter]
    fn deviatoric_stress<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.field(py, Field::DeviatoricStress)
    }

    /// Sets the deviatoric stresses before the first step (a pre-stressed part) from an array
    /// N x 3 x 3, symmetric and traceless: the pressure part of the stress comes from the density
    /// and energy through the equation of state. A `CaseError` in a gas scene, for another
    /// shape, or after the first step.
    #[setter]
    fn set_deviatoric_stress(&self, py: Python<'_>, value: &Bound<'_, PyAny>) -> PyResult<()> {
        let values = self.initial_values(py, "deviatoric_stress", value, 9)?;
        self.rebuild(py, |i| i.deviatoric_stress = Some(values))
    }

    /// Densities, float64 array N (a copy).
    #[getter]
    fn density<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.field_of_all(py, Field::Density)
    }

    /// Pressures (thermodynamic, without the artificial viscosity), float64 array N (a copy).
    #[getter]
    fn pressure<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.field_of_all(py, Field::Pressure)
    }

    /// Masses, float64 array N (a copy).
    #[getter]
    fn mass<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.field_of_all(py, Field::Mass)
    }

    /// Specific internal energies, float64 array N (a copy).
    #[getter]
    fn internal_energy<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.field_of_all(py, Field::InternalEnergy)
    }

    /// Smoothing lengths, float64 array N (a copy).
    #[getter]
    fn smoothing_length<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.field_of_all(py, Field::SmoothingLength)
    }

    /// Body index of each particle (the case's `bodies`, in order), int32 array N (a copy).
    #[getter]
    fn body<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.field_of_all(py, Field::Body)
    }

    /// Each particle's stable id, int32 array N (a copy): `id[k] == k`, since every array is in
    /// the order the particles had when the simulation was made, however the solver stores them
    /// (it re-sorts them by cell when their order decays).
    #[getter]
    fn id<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        self.field_of_all(py, Field::Id)
    }

    /// Cauchy stress `-p I + S`, float64 array N x D x D (a copy), in scenes with a material
    /// that has strength; None in gas scenes, which carry no stress.
    #[getter]
    fn stress<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.field(py, Field::Stress)
    }

    /// Equivalent plastic strain, float64 array N (a copy), in scenes with a plastic strength
    /// model; None in gas scenes and purely elastic ones.
    #[getter]
    fn plastic_strain<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.field(py, Field::PlasticStrain)
    }

    /// Temperature, float64 array N (a copy), in scenes with a thermal strength model
    /// (Johnson-Cook's); None otherwise.
    #[getter]
    fn temperature<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.field(py, Field::Temperature)
    }

    /// Damage, 0 (intact) to 1 (failed), float64 array N (a copy), in scenes with a damage
    /// model; None otherwise.
    #[getter]
    fn damage<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.field(py, Field::Damage)
    }

    /// The number of flaws each particle has activated, float64 array N (a copy), in scenes
    /// with tensile fracture (Grady-Kipp); None otherwise.
    #[getter]
    fn active_flaws<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.field(py, Field::ActiveFlaws)
    }

    /// Each particle's Monaghan alpha under the viscosity switch, float64 array N (a copy); None
    /// where the switch is off.
    #[getter]
    fn viscosity_alpha<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.field(py, Field::ViscosityAlpha)
    }

    /// Von Mises equivalent stress, float64 array N (a copy), in scenes with strength; None in
    /// gas scenes.
    #[getter]
    fn von_mises<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyAny>>> {
        self.field(py, Field::VonMises)
    }

    /// The whole state at once: a dict with the arrays of a snapshot (`position`, `velocity`,
    /// `density`, `pressure`, `internal_energy`, `mass`, `smoothing_length`, `body`, and in
    /// scenes with strength `stress`, `von_mises`, `plastic_strain`) and `time`, `step`,
    /// `dimension`, `formulation`, `kernel`; the same keys as `sph.read_snapshot`.
    fn state<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (s, n, time, step, formulation, kernel) =
            self.with_solver(py, |s| (s.state(), s.len(), s.time(), s.steps(), s.formulation(), s.kernel()))?;
        let d = s.dimension;
        let out = PyDict::new(py);
        for (field, values) in s.fields() {
            out.set_item(field.spec().name, array(py, field, values.clone(), n, d)?)?;
        }
        out.set_item("time", time)?;
        out.set_item("step", step)?;
        out.set_item("dimension", d)?;
        out.set_item("formulation", formulation)?;
        out.set_item("kernel", kernel)?;
        Ok(out)
    }

    /// Conserved quantities of the evolving particles (boundary particles left out), as in the
    /// CLI's `history.csv`: a dict with `mass`, `momentum` (float64 array D), `kinetic_energy`,
    /// `internal_energy`, `total_energy`, `closest_pair` (the closest two particles' distance over
    /// their local spacing), and `time` and `step`.
    fn diagnostics<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let (d, dimension, time, step) =
            self.with_solver(py, |s| (s.diagnostics(), s.dimension(), s.time(), s.steps()))?;
        let out = PyDict::new(py);
        out.set_item("mass", d.mass)?;
        let momentum = d.momentum[..dimension.min(3)].to_vec();
        out.set_item("momentum", numpy::ndarray::Array1::from_vec(momentum).into_pyarray(py))?;
        out.set_item("kinetic_energy", d.kinetic_energy)?;
        out.set_item("internal_energy", d.internal_energy)?;
        out.set_item("total_energy", d.total_energy())?;
        out.set_item("closest_pair", d.closest_pair)?;
        out.set_item("time", time)?;
        out.set_item("step", step)?;
        Ok(out)
    }

    /// Writes the current state to an HDF5 snapshot at `path`, in the layout of the `sph`
    /// command's `snapshot_NNNN.h5` files (the same code writes both). `compress` defaults to the
    /// case's `output.compress`. The file appears only once complete. Raises `SphError` if it
    /// cannot be written.
    #[pyo3(signature = (path, compress = None))]
    fn write_snapshot(&self, py: Python<'_>, path: PathBuf, compress: Option<bool>) -> PyResult<()> {
        let compress = compress.unwrap_or(self.case.output.compress);
        self.with_solver(py, |s| {
            let state = s.state();
            let (header, fields) = sph_io::contents::snapshot_contents(s, &state);
            sph_io::snapshot::write_snapshot(&path, &header, &fields, compress)
        })?
        .map_err(|e| SphError::new_err(e.to_string()))
    }

    fn __repr__(&self, py: Python<'_>) -> PyResult<String> {
        let (n, d, f, k, t, steps) = self.with_solver(py, |s| {
            (s.len(), s.dimension(), s.formulation(), s.kernel(), s.time(), s.steps())
        })?;
        Ok(format!(
            "Simulation(particles={n}, dimension={d}, formulation={f:?}, kernel={k:?}, time={t}, \
             step_count={steps})"
        ))
    }
}
