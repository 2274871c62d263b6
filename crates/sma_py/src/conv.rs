//! Conversions from Python objects to owned float64 data with clear errors.

use crate::errors::param_error;
use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// Any array-like as contiguous float64 values and its shape. Integers, float32 and
/// non-native byte order are converted; objects numpy cannot turn into floats raise `TypeError`.
pub fn f64_array(py: Python<'_>, obj: &Bound<'_, PyAny>, name: &str) -> PyResult<(Vec<f64>, Vec<usize>)> {
    if let Ok(v) = obj.extract::<f64>() {
        if obj.is_instance_of::<pyo3::types::PyBool>() {
            return Err(PyTypeError::new_err(format!("`{name}` must be a number or an array of numbers, not a bool")));
        }
        return Ok((vec![v], vec![]));
    }
    let np = py.import("numpy")?;
    let kwargs = PyDict::new(py);
    kwargs.set_item("dtype", np.getattr("float64")?)?;
    let arr = np.call_method("ascontiguousarray", (obj,), Some(&kwargs)).map_err(|e| {
        PyTypeError::new_err(format!("`{name}` must be a number or an array of numbers convertible to float64 ({})", e.value(py)))
    })?;
    let arr = arr.cast::<PyArrayDyn<f64>>().map_err(|_| PyTypeError::new_err(format!("`{name}` must be an array of float64")))?;
    let ro = arr.readonly();
    let shape = ro.shape().to_vec();
    let data = ro.as_slice().map_err(|_| PyTypeError::new_err(format!("`{name}` is not contiguous after conversion")))?.to_vec();
    Ok((data, shape))
}

/// A drive array broadcast like numpy to `(n_systems, channels)`: returns (values, rows, cols).
pub fn broadcast2(py: Python<'_>, obj: &Bound<'_, PyAny>, name: &str, n_sys: usize, n_ch: usize) -> PyResult<(Vec<f64>, usize, usize)> {
    let (data, shape) = f64_array(py, obj, name)?;
    let (rows, cols) = match shape.as_slice() {
        [] => (1, 1),
        [c] => (1, *c),
        [r, c] => (*r, *c),
        _ => return Err(param_error(name, format!("an array of shape {shape:?}"), &format!("a scalar or an array broadcastable to (n_systems, channels) = ({n_sys}, {n_ch})"))),
    };
    if !(rows == 1 || rows == n_sys) || !(cols == 1 || cols == n_ch) {
        return Err(param_error(name, format!("an array of shape {shape:?}"), &format!("broadcastable to (n_systems, channels) = ({n_sys}, {n_ch})")));
    }
    if data.is_empty() {
        return Err(param_error(name, "an empty array", "at least one value"));
    }
    Ok((data, rows, cols))
}
