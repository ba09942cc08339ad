//! `sph.exact`: the project's exact solutions on numpy arrays: the Riemann solver
//! ([`sph_core::exact::riemann`]), the Sedov-Taylor blast ([`sph_core::exact::sedov`]), Noh's
//! implosion ([`sph_core::exact::noh`]) and the Gresho-Chan vortex ([`sph_core::exact::gresho`]).

use numpy::ndarray::ArrayD;
use numpy::{IntoPyArray, PyReadonlyArrayDyn};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sph_core::exact::gresho::Gresho;
use sph_core::exact::noh::Noh;
use sph_core::exact::riemann::{Primitive, RiemannProblem, Solution};
use sph_core::exact::sedov::{Geometry, Sedov};

use crate::errors::SphError;

/// A (density, velocity, pressure) triple as a primitive state.
fn primitive((density, velocity, pressure): (f64, f64, f64)) -> Primitive {
    Primitive::new(density, velocity, pressure)
}

/// Solves the Riemann problem, raising `SphError` with the solver's message when it has none.
fn solve(left: (f64, f64, f64), right: (f64, f64, f64), gamma: f64, x0: f64) -> PyResult<Solution> {
    RiemannProblem::new(primitive(left), primitive(right), gamma, x0)
        .solve()
        .map_err(|e| SphError::new_err(e.to_string()))
}

/// The exact solution of a shock-tube (Riemann) problem of an ideal gas at positions `x` and
/// time `t`; by default Sod's tube, `(rho, u, p) = (1, 0, 1) | (0.125, 0, 0.1)`, `gamma = 1.4`,
/// diaphragm at `x0 = 0.5`, as in `cases/sod.toml`.
///
/// `x` is a float or an array-like; the result is a dict with `density`, `velocity`, `pressure`
/// and `internal_energy`, float64 arrays of the shape of `x` (floats for a float `x`). At
/// `t <= 0` it is the initial data. Raises `SphError` for non-positive densities or pressures,
/// `gamma <= 1`, or data that would open a vacuum.
#[pyfunction]
#[pyo3(
    signature = (x, t, left = (1.0, 0.0, 1.0), right = (0.125, 0.0, 0.1), gamma = 1.4, x0 = 0.5),
    text_signature = "(x, t, left=(1.0, 0.0, 1.0), right=(0.125, 0.0, 0.1), gamma=1.4, x0=0.5)"
)]
pub fn sod<'py>(
    py: Python<'py>,
    x: &Bound<'py, PyAny>,
    t: f64,
    left: (f64, f64, f64),
    right: (f64, f64, f64),
    gamma: f64,
    x0: f64,
) -> PyResult<Bound<'py, PyDict>> {
    if !t.is_finite() {
        return Err(SphError::new_err(format!("`t` must be a finite time, not {t}")));
    }
    let solution = solve(left, right, gamma, x0)?;
    sampled(py, x, &FLOW, |x| {
        let w = solution.sample(x, t);
        [w.density, w.velocity, w.pressure, w.internal_energy(gamma)]
    })
}

/// The names of a gas flow's fields, as `sod`, `sedov` and `noh` return them.
const FLOW: [&str; 4] = ["density", "velocity", "pressure", "internal_energy"];

/// A dict of `names[k]` to the `k`-th value of `sample` at every point of the array-like `x`:
/// float64 arrays of the shape of `x` (floats for a float `x`).
fn sampled<'py, const N: usize>(
    py: Python<'py>,
    x: &Bound<'py, PyAny>,
    names: &[&str; N],
    sample: impl Fn(f64) -> [f64; N],
) -> PyResult<Bound<'py, PyDict>> {
    let np = py.import("numpy")?;
    let x = np.call_method1("asarray", (x, np.getattr("float64")?))?;
    let x: PyReadonlyArrayDyn<'py, f64> = x.extract()?;
    let values = x.as_array().map(|&x| sample(x));
    let out = PyDict::new(py);
    for (k, name) in names.iter().enumerate() {
        let column: ArrayD<f64> = values.map(|v| v[k]);
        if column.ndim() == 0 {
            out.set_item(name, column.iter().next().copied().unwrap_or(f64::NAN))?;
        } else {
            out.set_item(name, column.into_pyarray(py))?;
        }
    }
    Ok(out)
}

/// A finite time `t > 0` (the similarity solutions have none at `t = 0`).
fn positive_time(t: f64) -> PyResult<f64> {
    if t > 0.0 && t.is_finite() {
        Ok(t)
    } else {
        Err(SphError::new_err(format!("`t` must be a finite time > 0, not {t}")))
    }
}

/// The geometry of a blast or an implosion in `dimension` dimensions.
fn geometry(dimension: usize) -> PyResult<Geometry> {
    Geometry::of_dimension(dimension)
        .ok_or_else(|| SphError::new_err(format!("`dimension` must be 1, 2 or 3, not {dimension}")))
}

/// The Sedov-Taylor point blast of `energy` in gas of `density` at rest and zero pressure, at
/// radii `r` and time `t` (Kamm and Timmes' similarity solution): a plane (`dimension = 1`), a
/// line (2, as `cases/sedov_2d.toml`) or a point (3). The result is a dict with `density`,
/// `velocity` (radial), `pressure` and `internal_energy` at `r` (arrays of the shape of `r`, or
/// floats for a float `r`) and `shock_radius` (a float). Raises `SphError` for `t <= 0`,
/// `gamma <= 1`, a non-positive energy or density, or the singular `gamma = 2` (and 7 in 3D).
#[pyfunction]
#[pyo3(
    signature = (r, t, gamma = 5.0 / 3.0, dimension = 2, energy = 1.0, density = 1.0),
    text_signature = "(r, t, gamma=5/3, dimension=2, energy=1.0, density=1.0)"
)]
pub fn sedov<'py>(
    py: Python<'py>,
    r: &Bound<'py, PyAny>,
    t: f64,
    gamma: f64,
    dimension: usize,
    energy: f64,
    density: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let t = positive_time(t)?;
    let blast = Sedov::new(geometry(dimension)?, gamma, energy, density)
        .map_err(|e| SphError::new_err(e.to_string()))?;
    let out = sampled(py, r, &FLOW, |r| {
        let w = blast.sample(r.abs(), t);
        [w.density, w.velocity, w.pressure, w.internal_energy(gamma)]
    })?;
    out.set_item("shock_radius", blast.shock_radius(t))?;
    Ok(out)
}

/// Noh's implosion: gas of `density` flowing at `speed` towards a plane (`dimension = 1`), an
/// axis (2, as `cases/noh_2d.toml`) or a point (3), at radii `r` and time `t`. The result is a
/// dict as `sedov`'s (`velocity` radial, negative inwards, and `shock_radius`). Raises `SphError`
/// for `t <= 0`, `gamma <= 1` or a non-positive density or speed.
#[pyfunction]
#[pyo3(
    signature = (r, t, gamma = 5.0 / 3.0, dimension = 2, density = 1.0, speed = 1.0),
    text_signature = "(r, t, gamma=5/3, dimension=2, density=1.0, speed=1.0)"
)]
pub fn noh<'py>(
    py: Python<'py>,
    r: &Bound<'py, PyAny>,
    t: f64,
    gamma: f64,
    dimension: usize,
    density: f64,
    speed: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let t = positive_time(t)?;
    geometry(dimension)?;
    if !(gamma > 1.0 && gamma.is_finite() && density > 0.0 && speed > 0.0) {
        return Err(SphError::new_err(format!(
            "Noh's problem needs gamma > 1 and a positive density and speed, not gamma = {gamma}, \
             density = {density}, speed = {speed}"
        )));
    }
    let implosion = Noh { dimension, gamma, density, speed };
    let out = sampled(py, r, &FLOW, |r| {
        let w = implosion.at(r.abs(), t);
        [w.density, w.velocity, w.pressure, w.internal_energy]
    })?;
    out.set_item("shock_radius", implosion.shock_radius(t))?;
    Ok(out)
}

/// The Gresho-Chan vortex at radii `r` from its centre (`cases/gresho_2d.toml`'s): a dict with
/// the azimuthal `velocity` (5 r to 1 at r = 0.2, then 2 - 5 r to 0 at r = 0.4) and the
/// `pressure` that holds it (`central_pressure` at the centre), for gas of `density`. Steady:
/// the same at every time.
#[pyfunction]
#[pyo3(
    signature = (r, density = 1.0, central_pressure = 5.0),
    text_signature = "(r, density=1.0, central_pressure=5.0)"
)]
pub fn gresho<'py>(
    py: Python<'py>,
    r: &Bound<'py, PyAny>,
    density: f64,
    central_pressure: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let vortex = Gresho { density, central_pressure };
    sampled(py, r, &["velocity", "pressure"], |r| [vortex.velocity(r.abs()), vortex.pressure(r.abs())])
}

/// The star region of a shock-tube problem (by default Sod's): a dict with the pressure and
/// velocity between the two waves (`pressure`, `velocity`) and the densities left and right of
/// the contact (`density_left`, `density_right`). Raises `SphError` as `sod` does.
#[pyfunction]
#[pyo3(
    signature = (left = (1.0, 0.0, 1.0), right = (0.125, 0.0, 0.1), gamma = 1.4),
    text_signature = "(left=(1.0, 0.0, 1.0), right=(0.125, 0.0, 0.1), gamma=1.4)"
)]
pub fn star<'py>(
    py: Python<'py>,
    left: (f64, f64, f64),
    right: (f64, f64, f64),
    gamma: f64,
) -> PyResult<Bound<'py, PyDict>> {
    let s = solve(left, right, gamma, 0.0)?.star();
    let out = PyDict::new(py);
    out.set_item("pressure", s.pressure)?;
    out.set_item("velocity", s.velocity)?;
    out.set_item("density_left", s.density_left)?;
    out.set_item("density_right", s.density_right)?;
    Ok(out)
}
