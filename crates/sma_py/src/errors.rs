//! Mapping of core errors onto the Python exception tree of `amm.errors`.

use pyo3::exceptions::{PyMemoryError, PyRuntimeError, PyValueError};
use pyo3::prelude::*;
use sma_core::SmaError;

/// Newtype so that `?` converts core errors into Python exceptions.
pub struct CoreError(pub SmaError);

impl From<SmaError> for CoreError {
    fn from(e: SmaError) -> Self {
        CoreError(e)
    }
}

/// An exception of `amm.errors` by class name, falling back to `fallback` if it cannot be found.
pub fn amm_error(py: Python<'_>, class: &str, msg: String, fallback: fn(String) -> PyErr) -> PyErr {
    match py.import("amm.errors").and_then(|m| m.getattr(class)) {
        Ok(cls) => match cls.call1((msg.clone(),)) {
            Ok(inst) => PyErr::from_value(inst),
            Err(_) => fallback(msg),
        },
        Err(_) => fallback(msg),
    }
}

impl From<CoreError> for PyErr {
    fn from(e: CoreError) -> PyErr {
        let msg = e.0.to_string();
        Python::attach(|py| match e.0 {
            SmaError::InvalidParameter { .. }
            | SmaError::UnknownParameter(_)
            | SmaError::InvalidArgument { .. } => {
                amm_error(py, "ParameterError", msg, PyValueError::new_err)
            }
            SmaError::TooLarge { .. } => PyMemoryError::new_err(msg),
            SmaError::Cancelled => pyo3::exceptions::PyKeyboardInterrupt::new_err(msg),
            SmaError::SystemFailed { .. } => {
                amm_error(py, "SolverError", msg, PyRuntimeError::new_err)
            }
        })
    }
}

/// A `ParameterError` naming an argument, its value and what is allowed.
pub fn param_error(name: &str, value: impl std::fmt::Display, allowed: &str) -> PyErr {
    CoreError(SmaError::arg(name, value, allowed)).into()
}
