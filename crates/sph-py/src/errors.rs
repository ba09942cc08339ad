//! The exception classes: `sph_solver.SphError` and its subclasses, created once here. Their messages
//! are the `Display` of the core errors, which is what the `sph` command prints after `error: `.

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;

create_exception!(
    sph_solver,
    SphError,
    PyException,
    "Base class of every error raised by the sph_solver module."
);
create_exception!(
    sph_solver,
    CaseError,
    SphError,
    "A case that cannot be run: an unknown key, a wrong type or an unphysical value.\n\n\
     The message is the one the `sph` command prints (it names the key and, where TOML gives\n\
     one, the line). Attributes: `key` (the dotted key at fault, or None) and `line` (or None)."
);
create_exception!(
    sph_solver,
    InstabilityError,
    SphError,
    "The run became unphysical (NaN, a negative density, ...).\n\n\
     The message is the one the `sph` command prints. Attributes: `step`, `time`, `particle` (the\n\
     first bad particle) and `reason`. The simulation keeps the state it reached, for inspection."
);

/// The `CaseError` exception of a core [`sph_core::case::CaseError`], with its `key` and `line`.
pub fn case_error(py: Python<'_>, error: &sph_core::case::CaseError) -> PyErr {
    case_error_with_message(py, error, error.to_string())
}

/// Like [`case_error`] with another message (e.g. prefixed with the file, as the CLI does).
pub fn case_error_with_message(py: Python<'_>, error: &sph_core::case::CaseError, message: String) -> PyErr {
    let err = CaseError::new_err(message);
    let value = err.value(py);
    // Setting attributes on a fresh exception instance cannot fail short of memory exhaustion;
    // the message is what matters, so a failure here is not reported over it.
    let _ = value.setattr("key", error.key.clone());
    let _ = value.setattr("line", error.line);
    err
}

/// The `InstabilityError` exception of a core [`sph_core::Instability`].
pub fn instability_error(py: Python<'_>, error: &sph_core::Instability) -> PyErr {
    let err = InstabilityError::new_err(error.to_string());
    let value = err.value(py);
    let _ = value.setattr("step", error.step);
    let _ = value.setattr("time", error.time);
    let _ = value.setattr("particle", error.particle);
    let _ = value.setattr("reason", error.reason.clone());
    err
}
