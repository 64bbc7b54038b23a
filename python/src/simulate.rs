//! `simulate(scenario, minutes, seed, gnss_hz=1.0, out=None)`: a simulated drive with ground
//! truth, written as `deadreckon simulate --out` writes it (byte for byte), or its records.

use crate::errors::{Failure, usage};
use crate::kwargs::Kwargs;
use crate::options::{choose, sim_config};
use crate::records::to_dict;
use deadreckon::log::write_record;
use deadreckon::sim::{Scenario, SimConfig, SimDrive, simulate as sim};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use std::fs::File;
use std::io::{BufWriter, Write};

fn drive(scenario: Scenario, cfg: &SimConfig, seed: u64) -> Result<SimDrive, Failure> {
    sim(scenario, cfg, seed).map_err(|e| usage(e.to_string()))
}

fn write(path: &str, header: &str, d: &SimDrive) -> Result<(), Failure> {
    let io = |e: std::io::Error| Failure::Io(format!("{path}: {e}"));
    let f = File::create(path).map_err(io)?;
    let mut w = BufWriter::new(f);
    w.write_all(header.as_bytes()).map_err(io)?;
    for r in &d.records {
        write_record(&mut w, r).map_err(io)?;
    }
    w.flush().map_err(io)
}

/// The log's path when `out` is given, else the records as dicts.
#[pyfunction]
#[pyo3(signature = (**kwargs))]
pub fn simulate<'py>(
    py: Python<'py>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyAny>> {
    let mut kw = Kwargs::new(py, kwargs, "simulate")?;
    let scenario = kw.str("scenario")?.unwrap_or_else(|| "mixed".into());
    let minutes = kw.f64("minutes")?.unwrap_or(30.0);
    let seed = kw.u64("seed")?.unwrap_or(1);
    let gnss_hz = kw.f64("gnss_hz")?.unwrap_or(1.0);
    let out = kw.str("out")?;
    kw.finish()?;
    let names: Vec<&str> = Scenario::ALL.iter().map(|s| s.as_str()).collect();
    // `simulate`'s scenario is positional on the command line: clap names it so.
    let scenario = choose("scenario", "SCENARIO", &scenario, &names, true)
        .map_err(|_| {
            usage(format!(
                "invalid value '{}' for '[SCENARIO]' [possible values: {}]",
                scenario.trim(),
                names.join(", ")
            ))
        })?
        .parse::<Scenario>()
        .map_err(|e| usage(e.to_string()))?;
    let cfg = sim_config(minutes, gnss_hz)?;
    let d = py.detach(|| drive(scenario, &cfg, seed))?;
    match out {
        Some(path) => {
            let header = format!(
                "# deadreckon simulate {scenario} --seed {seed} --minutes {minutes} --gnss-hz {gnss_hz}\n# origin {} {} date {}\n",
                cfg.origin.lat_deg,
                cfg.origin.lon_deg,
                cfg.start_utc.to_rfc3339()
            );
            py.detach(|| write(&path, &header, &d))?;
            Ok(pyo3::types::PyString::new(py, &path).into_any())
        }
        None => {
            let list = PyList::empty(py);
            for r in &d.records {
                list.append(to_dict(py, r)?)?;
            }
            Ok(list.into_any())
        }
    }
}
