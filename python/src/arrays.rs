//! Sequences of samples in: numpy arrays (any float dtype), pandas Series, lists.

use numpy::PyReadonlyArray1;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;

/// `x` as float64 values (through `numpy.ascontiguousarray`).
pub fn floats(x: &Bound<'_, PyAny>, name: &str) -> PyResult<Vec<f64>> {
    let np = x.py().import("numpy")?;
    let float64 = np.getattr("float64")?;
    let a = np.call_method1("ascontiguousarray", (x, float64))?;
    let a: PyReadonlyArray1<'_, f64> = a.extract().map_err(|_| {
        PyValueError::new_err(format!(
            "{name}: want a one-dimensional sequence of numbers"
        ))
    })?;
    Ok(a.as_slice()
        .map_err(|e| PyValueError::new_err(format!("{name}: {e}")))?
        .to_vec())
}

/// Several sequences of one length.
pub fn same_length(cols: &[(&str, &[f64])]) -> PyResult<usize> {
    let n = cols.first().map_or(0, |c| c.1.len());
    for (name, c) in cols {
        if c.len() != n {
            return Err(PyValueError::new_err(format!(
                "{name} has {} values, {} has {n}: want one value per time",
                c.len(),
                cols[0].0
            )));
        }
    }
    Ok(n)
}
