//! `deadreckon._native`: the Rust side of the `deadreckon` Python package. Thin on purpose:
//! each file binds one concern through the crate's main types (`log::Reader`,
//! `replay::Replay`, `pipeline::DeadReckoner`, `drift::run`, `sim::simulate`), checks its
//! arguments as the command line checks the same options, and hands columns to the Python
//! side, which makes the DataFrames.

mod arrays;
mod columns;
mod drift;
mod errors;
mod fixes;
mod fusion;
mod kwargs;
mod options;
mod records;
mod replay;
mod settings;
mod simulate;
mod source;
mod stats;

use pyo3::prelude::*;

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    m.add("UsageError", py.get_type::<errors::UsageError>())?;
    m.add("InputError", py.get_type::<errors::InputError>())?;
    m.add_function(wrap_pyfunction!(fixes::read_fixes, m)?)?;
    m.add_function(wrap_pyfunction!(replay::replay, m)?)?;
    m.add_function(wrap_pyfunction!(drift::drift_json, m)?)?;
    m.add_function(wrap_pyfunction!(drift::drift_check, m)?)?;
    m.add_function(wrap_pyfunction!(simulate::simulate, m)?)?;
    m.add_class::<fusion::PyFusion>()?;
    m.add("READER_OPTIONS", options::READER_OPTIONS.to_vec())?;
    m.add(
        "METHODS",
        deadreckon::filter::Method::ALL.map(|m| m.as_str()).to_vec(),
    )?;
    let mut drift_methods: Vec<&str> = deadreckon::filter::Method::ALL.map(|m| m.as_str()).to_vec();
    drift_methods.push(drift::SMOOTHED);
    m.add("DRIFT_METHODS", drift_methods)?;
    m.add(
        "SCENARIOS",
        deadreckon::sim::Scenario::ALL.map(|s| s.as_str()).to_vec(),
    )?;
    m.add("CRATE_VERSION", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}
