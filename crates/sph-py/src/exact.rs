//! `sph.exact`: the project's exact Riemann solver ([`sph_core::exact::riemann`]) on numpy
//! arrays.

use numpy::ndarray::ArrayD;
use numpy::{IntoPyArray, PyReadonlyArrayDyn};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sph_core::exact::riemann::{Primitive, RiemannProblem, Solution};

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
    let np = py.import("numpy")?;
    let x = np.call_method1("asarray", (x, np.getattr("float64")?))?;
    let x: PyReadonlyArrayDyn<'py, f64> = x.extract()?;
    let x = x.as_array();
    let sampled = x.map(|&x| solution.sample(x, t));
    let out = PyDict::new(py);
    type Field = fn(&Primitive, f64) -> f64;
    let fields: [(&str, Field); 4] = [
        ("density", |w, _| w.density),
        ("velocity", |w, _| w.velocity),
        ("pressure", |w, _| w.pressure),
        ("internal_energy", |w, gamma| w.internal_energy(gamma)),
    ];
    for (name, value) in fields {
        let values: ArrayD<f64> = sampled.map(|w| value(w, gamma));
        if values.ndim() == 0 {
            out.set_item(name, values.iter().next().copied().unwrap_or(f64::NAN))?;
        } else {
            out.set_item(name, values.into_pyarray(py))?;
        }
    }
    Ok(out)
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
