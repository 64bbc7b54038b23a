//! Keyword arguments taken one by one by name, each converted and checked, and any left over
//! refused (`TypeError`, as Python refuses an unexpected keyword).

use pyo3::exceptions::PyTypeError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

/// The keyword arguments of one call. `None` counts as not given.
pub struct Kwargs<'py> {
    dict: Bound<'py, PyDict>,
    what: &'static str,
}

impl<'py> Kwargs<'py> {
    /// A copy of `kwargs` (the caller's dict is left alone); `what` names the function in
    /// messages.
    pub fn new(
        py: Python<'py>,
        kwargs: Option<&Bound<'py, PyDict>>,
        what: &'static str,
    ) -> PyResult<Self> {
        let dict = match kwargs {
            Some(d) => d.copy()?,
            None => PyDict::new(py),
        };
        Ok(Self { dict, what })
    }

    /// Takes `key` out: `None` when absent or `None`.
    pub fn any(&mut self, key: &str) -> PyResult<Option<Bound<'py, PyAny>>> {
        let v = self.dict.get_item(key)?;
        if v.is_some() {
            self.dict.del_item(key)?;
        }
        Ok(v.filter(|v| !v.is_none()))
    }

    fn type_error(&self, key: &str, want: &str, v: &Bound<'py, PyAny>) -> PyErr {
        let got = v
            .get_type()
            .name()
            .map(|n| n.to_string())
            .unwrap_or_else(|_| "?".into());
        PyTypeError::new_err(format!("{}(): {key} must be {want}, not {got}", self.what))
    }

    /// A number.
    pub fn f64(&mut self, key: &str) -> PyResult<Option<f64>> {
        match self.any(key)? {
            None => Ok(None),
            Some(v) => v
                .extract::<f64>()
                .map(Some)
                .map_err(|_| self.type_error(key, "a number", &v)),
        }
    }

    /// A non-negative integer.
    pub fn u64(&mut self, key: &str) -> PyResult<Option<u64>> {
        match self.any(key)? {
            None => Ok(None),
            Some(v) => v
                .extract::<u64>()
                .map(Some)
                .map_err(|_| self.type_error(key, "a non-negative integer", &v)),
        }
    }

    /// A flag.
    pub fn bool(&mut self, key: &str) -> PyResult<Option<bool>> {
        match self.any(key)? {
            None => Ok(None),
            Some(v) => v
                .extract::<bool>()
                .map(Some)
                .map_err(|_| self.type_error(key, "True or False", &v)),
        }
    }

    /// A string (or a path: anything `os.fspath` takes).
    pub fn str(&mut self, key: &str) -> PyResult<Option<String>> {
        match self.any(key)? {
            None => Ok(None),
            Some(v) => text(&v)
                .map(Some)
                .map_err(|_| self.type_error(key, "a string", &v)),
        }
    }

    /// A date: `"YYYY-MM-DD"` or anything with an `isoformat()` that starts so
    /// (`datetime.date`, `datetime.datetime`, `pandas.Timestamp`).
    pub fn date_text(&mut self, key: &str) -> PyResult<Option<String>> {
        match self.any(key)? {
            None => Ok(None),
            Some(v) if v.is_instance_of::<PyString>() => Ok(Some(v.extract::<String>()?)),
            Some(v) => match v.call_method0("isoformat") {
                Ok(s) => {
                    let s: String = s.extract()?;
                    Ok(Some(s.chars().take(10).collect()))
                }
                Err(_) => Err(self.type_error(key, "a date or a string YYYY-MM-DD", &v)),
            },
        }
    }

    /// Refuses whatever was not taken.
    pub fn finish(self) -> PyResult<()> {
        let keys: Vec<String> = self
            .dict
            .keys()
            .iter()
            .map(|k| k.str().map(|s| s.to_string()).unwrap_or_default())
            .collect();
        if keys.is_empty() {
            return Ok(());
        }
        Err(PyTypeError::new_err(format!(
            "{}() got unexpected keyword argument(s): {}",
            self.what,
            keys.join(", ")
        )))
    }
}

/// A string or a path-like object as text.
pub fn text(v: &Bound<'_, PyAny>) -> PyResult<String> {
    if let Ok(s) = v.extract::<String>() {
        return Ok(s);
    }
    let os = v.py().import("os")?;
    os.call_method1("fspath", (v,))?.extract::<String>()
}
