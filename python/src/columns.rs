//! Columns for a `pandas.DataFrame`, built without the GIL and handed over as numpy arrays:
//! `(name, kind, values, extra)` tuples that `deadreckon._frames` turns into columns
//! (`float`: float64 with NaN for missing; `time`: int64 ns since the Unix epoch, UTC, with
//! `i64::MIN` (NaT) for missing; `int`: int64 values with a missing mask in `extra`;
//! `category`: int8 codes, −1 for missing, into the names in `extra`).

use chrono::{DateTime, Utc};
use numpy::PyArray1;
use pyo3::prelude::*;
use pyo3::types::PyList;

/// One column's values.
pub enum Values {
    /// Numbers.
    Float(Vec<f64>),
    /// Times, ns since the Unix epoch; `i64::MIN` missing.
    Time(Vec<i64>),
    /// Integers with a missing mask.
    Int(Vec<i64>, Vec<bool>),
    /// Codes into a fixed list of names; −1 missing.
    Category(Vec<i8>, &'static [&'static str]),
}

/// A table under construction.
#[derive(Default)]
pub struct Columns {
    cols: Vec<(&'static str, Values)>,
}

impl Columns {
    /// Adds a column.
    pub fn add(&mut self, name: &'static str, v: Values) {
        self.cols.push((name, v));
    }

    /// The columns as a list of `(name, kind, values, extra)`.
    pub fn into_py<'py>(self, py: Python<'py>) -> PyResult<Bound<'py, PyList>> {
        let out = PyList::empty(py);
        for (name, v) in self.cols {
            let none = py.None().into_bound(py);
            let item = match v {
                Values::Float(x) => (name, "float", PyArray1::from_vec(py, x).into_any(), none),
                Values::Time(x) => (name, "time", PyArray1::from_vec(py, x).into_any(), none),
                Values::Int(x, mask) => (
                    name,
                    "int",
                    PyArray1::from_vec(py, x).into_any(),
                    PyArray1::from_vec(py, mask).into_any(),
                ),
                Values::Category(codes, names) => (
                    name,
                    "category",
                    PyArray1::from_vec(py, codes).into_any(),
                    PyList::new(py, names)?.into_any(),
                ),
            };
            out.append(item)?;
        }
        Ok(out)
    }
}

/// A time as ns since the Unix epoch (NaT when unknown or out of range).
pub fn ns(t: Option<DateTime<Utc>>) -> i64 {
    t.and_then(|u| u.timestamp_nanos_opt()).unwrap_or(i64::MIN)
}

/// An optional number (NaN when unknown).
pub fn num(x: Option<f64>) -> f64 {
    x.unwrap_or(f64::NAN)
}

/// The code of `name` in `names`, −1 when absent.
pub fn code(names: &[&str], name: &str) -> i8 {
    names
        .iter()
        .position(|n| *n == name)
        .and_then(|i| i8::try_from(i).ok())
        .unwrap_or(-1)
}
