//! `sph_solver._sph`, the native part of the Python package `sph_solver`: the solver of `sph-core` driven from
//! Python, with numpy arrays in and out.
//!
//! This crate only converts and wraps. [`case::PyCase`] and [`simulation::PySimulation`] are
//! newtypes around [`sph_core::case::Case`] and a [`sph_core::scene::Solver`]; snapshots are
//! written and read by `sph-io`, as the CLI's are, so Python and the CLI share one layout. Every
//! call into the solver, the case parser or HDF5 goes through [`detached`], the one helper that releases the GIL and turns
//! a panic into an exception; the errors are the classes of [`errors`], all under
//! `sph_solver.SphError`. The Python-facing documentation (docstrings) is the doc comments here; the
//! type stubs are `python/sph_solver/_sph.pyi`.
#![deny(missing_docs)]

use std::panic::{catch_unwind, AssertUnwindSafe};
use std::path::PathBuf;

use numpy::ndarray::{ArrayD, IxDyn};
use numpy::IntoPyArray;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use sph_io::snapshot::{self, OwnedData};

pub mod case;
pub mod errors;
pub mod exact;
pub mod simulation;

use errors::SphError;

/// Runs `f` with the GIL released (other Python threads run meanwhile) and returns its value; a
/// panic inside `f` becomes an `SphError` instead of reaching Python.
///
/// This is the one place the module releases the GIL: every call into the solver or into HDF5
/// goes through it.
pub fn detached<T, F>(py: Python<'_>, f: F) -> PyResult<T>
where
    F: FnOnce() -> T + Send,
    T: Send,
{
    py.detach(move || catch_unwind(AssertUnwindSafe(f))).map_err(|payload| {
        let what = payload
            .downcast_ref::<&str>()
            .map(|s| s.to_string())
            .or_else(|| payload.downcast_ref::<String>().cloned())
            .unwrap_or_else(|| "unknown panic".to_string());
        SphError::new_err(format!("internal error in the sph solver (please report it): {what}"))
    })
}

/// The names of the SPH formulations, as `simulation.formulation` accepts them; with
/// `fluids=True` only those that run fluids (all but total-Lagrangian, which is for solids).
#[pyfunction]
#[pyo3(signature = (fluids = false))]
fn formulations(fluids: bool) -> Vec<&'static str> {
    if fluids {
        sph_core::formulation::FLUID_NAMES.to_vec()
    } else {
        sph_core::formulation::NAMES.to_vec()
    }
}

/// The names of the smoothing kernels, as `simulation.kernel` accepts them.
#[pyfunction]
fn kernels() -> Vec<&'static str> {
    use sph_core::kernel::{CubicSpline, Kernel, QuinticSpline, WendlandC2, WendlandC4};
    vec![CubicSpline::NAME, QuinticSpline::NAME, WendlandC2::NAME, WendlandC4::NAME]
}

/// Reads a snapshot file (as written by the `sph` command or `Simulation.write_snapshot`).
///
/// Returns a dict with one numpy array per dataset of `/particles` (`position` and `velocity`
/// N x D, scalars N, `body` int32), plus the root attributes `time` (float), `step` (int),
/// `dimension` (int), `formulation` and `kernel` (str). Raises `SphError` when the file cannot
/// be read or is not a snapshot.
#[pyfunction]
fn read_snapshot<'py>(py: Python<'py>, path: PathBuf) -> PyResult<Bound<'py, PyDict>> {
    let (header, fields) =
        detached(py, || snapshot::read_snapshot(&path))?.map_err(|e| SphError::new_err(e.to_string()))?;
    let out = PyDict::new(py);
    for field in fields {
        let shape = IxDyn(&field.shape);
        let bad_shape = |e: numpy::ndarray::ShapeError| {
            SphError::new_err(format!("dataset `{}` does not match its shape: {e}", field.name))
        };
        let array = match field.data {
            OwnedData::Real(values) => {
                ArrayD::from_shape_vec(shape, values).map_err(bad_shape)?.into_pyarray(py).into_any()
            }
            OwnedData::Integer(values) => {
                ArrayD::from_shape_vec(shape, values).map_err(bad_shape)?.into_pyarray(py).into_any()
            }
        };
        out.set_item(&field.name, array)?;
    }
    out.set_item("time", header.time)?;
    out.set_item("step", header.step)?;
    out.set_item("dimension", header.dimension)?;
    out.set_item("formulation", header.formulation)?;
    out.set_item("kernel", header.kernel)?;
    Ok(out)
}

/// The native module `sph_solver._sph`; the package `sph_solver` re-exports it (see
/// `python/sph_solver/`).
#[pymodule]
fn _sph(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("SphError", py.get_type::<errors::SphError>())?;
    m.add("CaseError", py.get_type::<errors::CaseError>())?;
    m.add("InstabilityError", py.get_type::<errors::InstabilityError>())?;
    m.add_class::<case::PyCase>()?;
    m.add_class::<simulation::PySimulation>()?;
    m.add_function(wrap_pyfunction!(formulations, m)?)?;
    m.add_function(wrap_pyfunction!(kernels, m)?)?;
    m.add_function(wrap_pyfunction!(read_snapshot, m)?)?;
    m.add_function(wrap_pyfunction!(exact::sod, m)?)?;
    m.add_function(wrap_pyfunction!(exact::star, m)?)?;
    m.add_function(wrap_pyfunction!(exact::sedov, m)?)?;
    m.add_function(wrap_pyfunction!(exact::noh, m)?)?;
    m.add_function(wrap_pyfunction!(exact::gresho, m)?)?;
    Ok(())
}
