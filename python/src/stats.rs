//! Counters as dicts, for `DataFrame.attrs`: the reader's accounting (every line accepted or
//! rejected under a reason) and the dead reckoner's.

use deadreckon::filter::{Counters, SourceCounters};
use deadreckon::log::Stats;
use deadreckon::pipeline::{DeadReckonerStats, Dropped};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The reader's counters: `lines`, `accepted`, `rejected`, `rejected_by_reason`, `epochs`,
/// `week_rollover_corrected`, `time_resets`, the first rejected lines as `examples`
/// `(line, reason, excerpt)`, and the CLI's `summary` line.
pub fn reader<'py>(py: Python<'py>, s: &Stats) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("lines", s.lines)?;
    d.set_item("accepted", s.accepted)?;
    d.set_item("rejected", s.rejected_total())?;
    let by = PyDict::new(py);
    for (r, n) in s.rejected_by_reason() {
        by.set_item(r.as_str(), n)?;
    }
    d.set_item("rejected_by_reason", by)?;
    d.set_item("epochs", s.epochs)?;
    d.set_item("week_rollover_corrected", s.week_rollover_corrected)?;
    d.set_item("time_resets", s.time_resets)?;
    let ex: Vec<(u64, &str, &str)> = s
        .examples
        .iter()
        .map(|e| (e.line, e.reason.as_str(), e.excerpt.as_str()))
        .collect();
    d.set_item("examples", ex)?;
    d.set_item("summary", s.summary_line())?;
    Ok(d)
}

fn source<'py>(py: Python<'py>, c: &SourceCounters) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("accepted", c.accepted)?;
    d.set_item("rejected", c.rejected)?;
    d.set_item("demoted", c.demoted)?;
    d.set_item("demotions", c.demotions)?;
    d.set_item("demoted_now", c.demoted_now)?;
    Ok(d)
}

/// The navigator's accepted and rejected inputs per source, and its resets.
pub fn navigator<'py>(py: Python<'py>, c: &Counters) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("gnss", source(py, &c.gnss)?)?;
    d.set_item("heading", source(py, &c.heading)?)?;
    d.set_item("speed", source(py, &c.speed)?)?;
    d.set_item("yaw_rate", source(py, &c.yaw_rate)?)?;
    d.set_item("accel", source(py, &c.accel)?)?;
    d.set_item("resets", c.resets)?;
    Ok(d)
}

/// The dead reckoner's counters: `order` (reorder window), `pipeline` (the record-to-input
/// conversion and the sensor health checks) and `navigator`.
pub fn dead_reckoner<'py>(py: Python<'py>, s: &DeadReckonerStats) -> PyResult<Bound<'py, PyDict>> {
    let o = &s.order;
    let order = PyDict::new(py);
    order.set_item("records", o.records)?;
    order.set_item("truths", o.truths)?;
    order.set_item("invalid_time", o.invalid_time)?;
    order.set_item("late", o.late)?;
    order.set_item("reordered", o.reordered)?;
    order.set_item("refused", o.refused)?;
    order.set_item("samples_forced", o.samples_forced)?;
    let p = &s.pipeline;
    let pipe = PyDict::new(py);
    for (k, v) in [
        ("records", p.records),
        ("inputs", p.inputs),
        ("truths", p.truths),
        ("disturbed", p.disturbed),
        ("wmm_evaluations", p.wmm_evaluations),
        ("online_used", p.online_used),
    ] {
        pipe.set_item(k, v)?;
    }
    for why in Dropped::ALL {
        pipe.set_item(why.as_str(), p.count(why))?;
    }
    let d = PyDict::new(py);
    d.set_item("order", order)?;
    d.set_item("pipeline", pipe)?;
    d.set_item("navigator", navigator(py, &s.navigator)?)?;
    Ok(d)
}
