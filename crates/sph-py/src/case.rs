//! `sph.Case`: a newtype around [`Case`], read from TOML (a file or a string) or from a Python
//! dict, and changed with the same `key=value` overrides as the CLI's `--set`.

use std::path::{Path, PathBuf};

use numpy::PyUntypedArrayMethods;
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use sph_core::case::{BodySection, Case, CaseError, Shape};
use sph_core::particle_table::ParticleTable;

use crate::detached;
use crate::errors::{case_error, case_error_with_message};

/// A simulation case: what the TOML case files of the `sph` command describe.
///
/// Build one with `Case.from_toml(path)`, `Case.from_str(text)` or `Case.from_dict(d)`; change it
/// with `case.set(key, value)`. Every case is validated when it is made and after each change,
/// with the same checks and messages as the `sph` command (a `CaseError` otherwise).
#[pyclass(module = "sph_solver", name = "Case")]
#[derive(Clone)]
pub struct PyCase(pub Case);

#[pymethods]
impl PyCase {
    /// Reads a case file. `overrides` are `key=value` strings applied as the CLI's `--set`.
    ///
    /// As in the CLI, a case without `simulation.name` is named after the file's stem (made a
    /// valid name: `my case.toml` gives `my_case`), and the error messages start with `in PATH: `,
    /// exactly as `sph PATH` prints them after `error: `. A `simulation.name` that is not one plain
    /// file name (letters, digits, `-`, `_`, `.`, not starting with `.`) is a `CaseError` whose
    /// `key` is `"simulation.name"`; an `output.directory` that is absolute or contains `..` is
    /// one whose `key` is `"output.directory"`. The same holds for `from_str`, `from_dict` and
    /// `set`.
    #[staticmethod]
    #[pyo3(signature = (path, overrides = Vec::new()), text_signature = "(path, overrides=())")]
    fn from_toml(py: Python<'_>, path: PathBuf, overrides: Vec<String>) -> PyResult<Self> {
        let text = std::fs::read_to_string(&path).map_err(|e| {
            let error = CaseError { key: None, line: None, message: String::new(), set: None };
            case_error_with_message(py, &error, format!("cannot read the case {}: {e}", path.display()))
        })?;
        let mut case = detached(py, || Case::from_toml_str(&text, &overrides))?
            .map_err(|e| case_error_with_message(py, &e, format!("in {}: {e}", path.display())))?;
        case.name_after_file(&path);
        // The bodies' files (meshes, particle lists) are relative to the case file.
        let base = path.parent().map(PathBuf::from).unwrap_or_default();
        detached(py, || sph_io::inputs::load(&mut case, &base))?
            .map_err(|e| case_error_with_message(py, &e, format!("in {}: {e}", path.display())))?;
        Ok(Self(case))
    }

    /// Parses a case from TOML text. `overrides` are `key=value` strings applied as `--set`.
    #[staticmethod]
    #[pyo3(signature = (text, overrides = Vec::new()), text_signature = "(text, overrides=())")]
    fn from_str(py: Python<'_>, text: &str, overrides: Vec<String>) -> PyResult<Self> {
        let mut case =
            detached(py, || Case::from_toml_str(text, &overrides))?.map_err(|e| case_error(py, &e))?;
        // The bodies' files are relative to the current directory.
        detached(py, || sph_io::inputs::load(&mut case, Path::new(".")))?.map_err(|e| case_error(py, &e))?;
        Ok(Self(case))
    }

    /// Builds a case from a dict with the layout of a case file (nested dicts for tables, lists
    /// of dicts for `materials` and `bodies`), e.g. `Case.from_dict(case.to_dict())`.
    ///
    /// Values may be str, bool, int, float, lists, tuples, dicts, numpy scalars and arrays.
    #[staticmethod]
    fn from_dict(py: Python<'_>, d: &Bound<'_, PyDict>) -> PyResult<Self> {
        let table = to_toml(d.as_any(), "").map_err(|e| case_error(py, &e))?;
        let text = toml::to_string(&table).map_err(|e| {
            case_error(
                py,
                &CaseError { key: None, line: None, message: format!("cannot form a case: {e}"), set: None },
            )
        })?;
        // The lines of the generated text mean nothing to the caller: report the key alone.
        let mut case = detached(py, || Case::from_toml_str(&text, &[]))?
            .map_err(|e| case_error(py, &CaseError { line: None, ..e }))?;
        detached(py, || sph_io::inputs::load(&mut case, Path::new(".")))?.map_err(|e| case_error(py, &e))?;
        Ok(Self(case))
    }

    /// Sets one value, with the same keys, parsing and validation as the CLI's `--set`.
    ///
    /// `case.set("simulation.formulation", "moving-frame-form2")` is
    /// `--set simulation.formulation=moving-frame-form2`: a str value is read as the text after
    /// `=` (TOML if it parses, else a bare string), so `case.set("simulation.courant", "0.3")`
    /// sets a number. Other values (int, float, bool, lists) are set as they are. Array elements
    /// go by index (`bodies.0.density`). `case.set("key=value")` works too. On error the case is
    /// unchanged and a `CaseError` says what to fix.
    #[pyo3(signature = (key, value = None))]
    fn set(&mut self, py: Python<'_>, key: &str, value: Option<&Bound<'_, PyAny>>) -> PyResult<()> {
        let assignment = match value {
            None => key.to_string(),
            Some(value) => {
                if key.contains('=') {
                    let error = CaseError::at(key, "give either `key=value` or a key and a value, not both");
                    return Err(case_error(py, &error));
                }
                let text = match value.cast::<PyString>() {
                    Ok(s) => s.to_cow()?.into_owned(),
                    Err(_) => to_toml(value, key).map_err(|e| case_error(py, &e))?.to_string(),
                };
                format!("{key}={text}")
            }
        };
        // On a copy, so that an error leaves the case as it was; a file the change names is read
        // relative to the current directory.
        let mut case = self.0.clone();
        detached(py, || {
            case.set(&assignment).and_then(|()| sph_io::inputs::load(&mut case, Path::new(".")))
        })?
        // Python has no `--set` argument to name: the error names the key, as `Case.set`'s
        // caller wrote it.
        .map_err(|e| case_error(py, &CaseError { set: None, ..e }))?;
        self.0 = case;
        Ok(())
    }

    /// Adds a body of particles given as arrays (numpy or anything `numpy.asarray` takes), with
    /// the same checks as a case file's bodies (a `CaseError` naming the key otherwise).
    ///
    /// `position` is N x D (or N in 1D). `density`, `pressure` and `internal_energy` are each a
    /// number (the whole body's) or an array of N; `velocity` is D numbers or N x D; `mass`,
    /// `volume` and `smoothing_length` are arrays of N. Where not given: the energy follows from
    /// `pressure` through the material's equation of state (else 0), the mass is `volume` times
    /// the density (else the density times `spacing**D`), `smoothing_length` is
    /// `simulation.smoothing_length_factor` times `spacing` (default `simulation.spacing`).
    /// `boundary=True` holds the particles at their initial state, as in a case file.
    ///
    /// The body's shape is `{ type = "arrays" }`: `to_toml()` writes no particle data, so write
    /// the arrays to a CSV file to make the case a file.
    #[pyo3(signature = (name, material, position, *, velocity = None, density = None, pressure = None,
        internal_energy = None, mass = None, volume = None, smoothing_length = None, spacing = None,
        boundary = false))]
    #[allow(clippy::too_many_arguments)]
    fn add_body(
        &mut self,
        py: Python<'_>,
        name: String,
        material: String,
        position: &Bound<'_, PyAny>,
        velocity: Option<&Bound<'_, PyAny>>,
        density: Option<&Bound<'_, PyAny>>,
        pressure: Option<&Bound<'_, PyAny>>,
        internal_energy: Option<&Bound<'_, PyAny>>,
        mass: Option<&Bound<'_, PyAny>>,
        volume: Option<&Bound<'_, PyAny>>,
        smoothing_length: Option<&Bound<'_, PyAny>>,
        spacing: Option<f64>,
        boundary: bool,
    ) -> PyResult<()> {
        let d = self.0.simulation.dimension;
        let k = self.0.bodies.len();
        let key = |field: &str| format!("bodies[{k}].{field}");
        let fail = |field: &str, message: String| case_error(py, &CaseError::at(key(field), message));
        let (shape, x) = floats(py, position)?;
        let n = match shape.as_slice() {
            [n] if d == 1 => *n,
            [n, w] if *w == d => *n,
            other => return Err(fail("position", format!("needs shape (N, {d}), not {other:?}"))),
        };
        let mut table = ParticleTable {
            source: format!("the arrays of body `{name}`"),
            dimension: d,
            position: x,
            ..ParticleTable::default()
        };
        // A number for the whole body, or an array of N for its particles.
        let scalar_or_array =
            |field: &str, value: Option<&Bound<'_, PyAny>>| -> PyResult<(Option<f64>, Option<Vec<f64>>)> {
                let Some(value) = value else { return Ok((None, None)) };
                let (shape, v) = floats(py, value)?;
                match shape.as_slice() {
                    [] => Ok((Some(v[0]), None)),
                    [m] if *m == n => Ok((None, Some(v))),
                    other => Err(fail(field, format!("needs a number or shape ({n},), not {other:?}"))),
                }
            };
        let array = |field: &str, value: Option<&Bound<'_, PyAny>>| -> PyResult<Option<Vec<f64>>> {
            match scalar_or_array(field, value)? {
                (Some(_), _) => {
                    Err(fail(field, format!("needs an array of shape ({n},), one value a particle")))
                }
                (None, v) => Ok(v),
            }
        };
        let (rho, rhos) = scalar_or_array("density", density)?;
        let (p, ps) = scalar_or_array("pressure", pressure)?;
        let (e, es) = scalar_or_array("internal_energy", internal_energy)?;
        table.density = rhos;
        table.pressure = ps;
        table.internal_energy = es;
        table.mass = array("mass", mass)?;
        table.volume = array("volume", volume)?;
        table.smoothing_length = array("smoothing_length", smoothing_length)?;
        let mut uniform = None;
        if let Some(v) = velocity {
            let (shape, v) = floats(py, v)?;
            match shape.as_slice() {
                [w] if *w == d => uniform = Some(v),
                [m, w] if *m == n && *w == d => table.velocity = Some(v),
                [m] if d == 1 && *m == n => table.velocity = Some(v),
                other => {
                    return Err(fail(
                        "velocity",
                        format!("needs {d} numbers or shape ({n}, {d}), not {other:?}"),
                    ))
                }
            }
        }
        let Some(nominal) = rho.or_else(|| table.density.as_ref().map(|r| r[0])) else {
            return Err(fail("density", "is needed: a number for the body or an array of N".into()));
        };
        table.check(d).map_err(|m| fail("shape", m))?;
        let body = BodySection {
            name,
            material,
            shape: Shape::Arrays {},
            spacing,
            density: nominal,
            pressure: p,
            internal_energy: e,
            velocity: uniform,
            boundary,
            angular_velocity: None,
            velocity_gradient: None,
            radial_velocity: None,
            jitter: None,
            seed: None,
        };
        let mut case = self.0.clone();
        case.bodies.push(body);
        case.inputs.tables.insert(k, std::sync::Arc::new(table));
        case.validate().map_err(|e| case_error(py, &e))?;
        self.0 = case;
        Ok(())
    }

    /// The case as TOML text (what the CLI writes as `run.toml`).
    fn to_toml(&self) -> String {
        self.0.to_toml()
    }

    /// The case as a dict with the layout of a case file (defaults filled in).
    fn to_dict<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyAny>> {
        let value = toml::Value::try_from(&self.0)
            .map_err(|e| crate::errors::SphError::new_err(format!("cannot convert the case: {e}")))?;
        to_python(py, &value)
    }

    /// A copy of this case (changing one does not change the other).
    fn copy(&self) -> Self {
        self.clone()
    }

    /// The output times, increasing, ending with `simulation.end_time`: where `Simulation.run`
    /// calls its callback and where the CLI writes snapshots (besides the initial one).
    #[getter]
    fn output_times(&self) -> Vec<f64> {
        self.0.output_times()
    }

    fn __repr__(&self) -> String {
        let s = &self.0.simulation;
        format!(
            "Case(name={:?}, dimension={}, formulation={:?}, kernel={:?}, end_time={})",
            s.name.as_deref().unwrap_or(""),
            s.dimension,
            serde_name(&s.formulation),
            serde_name(&s.kernel),
            s.end_time
        )
    }

    fn __eq__(&self, other: &Bound<'_, PyAny>) -> bool {
        other.cast::<PyCase>().is_ok_and(|o| o.borrow().0 == self.0)
    }

    fn __copy__(&self) -> Self {
        self.clone()
    }

    fn __deepcopy__(&self, _memo: &Bound<'_, PyAny>) -> Self {
        self.clone()
    }
}

/// The case-file name of an enum value (what it serialises to), for `__repr__`.
fn serde_name<T: serde::Serialize>(value: &T) -> String {
    match toml::Value::try_from(value) {
        Ok(toml::Value::String(s)) => s,
        _ => String::from("?"),
    }
}

/// Joins a dotted key path the way serde_path_to_error reports keys (`bodies[0].density`).
fn child(path: &str, key: &str) -> String {
    if path.is_empty() {
        key.to_string()
    } else {
        format!("{path}.{key}")
    }
}

/// Converts a Python value to a TOML value; `path` names it in errors.
fn to_toml(value: &Bound<'_, PyAny>, path: &str) -> Result<toml::Value, CaseError> {
    let key = if path.is_empty() { "." } else { path };
    let fail = |what: String| CaseError::at(key, what);
    if value.is_none() {
        return Err(fail("is None, which TOML cannot hold: leave the key out instead".to_string()));
    }
    if value.is_instance_of::<PyBool>() {
        return value.extract::<bool>().map(toml::Value::Boolean).map_err(|e| fail(e.to_string()));
    }
    if value.is_instance_of::<PyInt>() {
        return value
            .extract::<i64>()
            .map(toml::Value::Integer)
            .map_err(|_| fail("is an integer too large for TOML (64 bits)".to_string()));
    }
    if value.is_instance_of::<PyFloat>() {
        return value.extract::<f64>().map(toml::Value::Float).map_err(|e| fail(e.to_string()));
    }
    if let Ok(s) = value.cast::<PyString>() {
        return s.to_cow().map(|s| toml::Value::String(s.into_owned())).map_err(|e| fail(e.to_string()));
    }
    if let Ok(d) = value.cast::<PyDict>() {
        let mut table = toml::Table::new();
        for (k, v) in d.iter() {
            let Ok(k) = k.extract::<String>() else {
                return Err(fail(format!("has the key {k}, which is not a str")));
            };
            let item = to_toml(&v, &child(path, &k))?;
            table.insert(k, item);
        }
        return Ok(toml::Value::Table(table));
    }
    if value.is_instance_of::<PyList>() || value.is_instance_of::<PyTuple>() {
        let mut array = Vec::new();
        for (i, item) in value.try_iter().map_err(|e| fail(e.to_string()))?.enumerate() {
            let item = item.map_err(|e| fail(e.to_string()))?;
            array.push(to_toml(&item, &format!("{key}[{i}]"))?);
        }
        return Ok(toml::Value::Array(array));
    }
    // numpy scalars and arrays (and anything else with `tolist`) become Python values first.
    if let Ok(plain) = value.call_method0("tolist") {
        if !plain.is(value) {
            return to_toml(&plain, path);
        }
    }
    let type_name = value.get_type().name().map(|n| n.to_string()).unwrap_or_else(|_| "?".to_string());
    Err(fail(format!("has a value of type {type_name}, which a case cannot hold")))
}

/// Converts a TOML value to the Python value of the same shape.
fn to_python<'py>(py: Python<'py>, value: &toml::Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match value {
        toml::Value::String(s) => s.into_pyobject(py)?.into_any(),
        toml::Value::Integer(i) => i.into_pyobject(py)?.into_any(),
        toml::Value::Float(f) => f.into_pyobject(py)?.into_any(),
        toml::Value::Boolean(b) => b.into_pyobject(py)?.to_owned().into_any(),
        toml::Value::Datetime(d) => d.to_string().into_pyobject(py)?.into_any(),
        toml::Value::Array(a) => {
            let list = PyList::empty(py);
            for item in a {
                list.append(to_python(py, item)?)?;
            }
            list.into_any()
        }
        toml::Value::Table(t) => {
            let dict = PyDict::new(py);
            for (k, v) in t {
                dict.set_item(k, to_python(py, v)?)?;
            }
            dict.into_any()
        }
    })
}

/// The float64 values of an array-like (through `numpy.asarray`) and its shape.
pub fn floats(py: Python<'_>, value: &Bound<'_, PyAny>) -> PyResult<(Vec<usize>, Vec<f64>)> {
    let np = py.import("numpy")?;
    let array = np.call_method1("asarray", (value, np.getattr("float64")?))?;
    let array: numpy::PyReadonlyArrayDyn<'_, f64> = array.extract()?;
    let shape = array.shape().to_vec();
    Ok((shape, array.as_array().iter().copied().collect()))
}
