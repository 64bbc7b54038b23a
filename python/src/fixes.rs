//! `read_fixes(path, **reader_options)`: the GNSS epochs of a log, as `deadreckon fixes`
//! lists them, in columns.

use crate::columns::{Columns, Values, code, ns, num};
use crate::errors::Failure;
use crate::kwargs::Kwargs;
use crate::options::read_options;
use crate::source::Records;
use crate::stats;
use deadreckon::gnss::GnssFix;
use deadreckon::log::{Record, Stats};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

/// The fix kinds' names, in `FixKind` order.
const FIX_KINDS: [&str; 8] = [
    "none",
    "gps",
    "dgps",
    "rtk",
    "rtk-float",
    "dr",
    "manual",
    "sim",
];

/// The fixes, the reader's counters and the files of a directory that were skipped.
type Read = (Vec<GnssFix>, Stats, Vec<(String, String)>);

fn read(path: &str, o: &deadreckon::log::ReadOptions) -> Result<Read, Failure> {
    let mut src = Records::open(path, o, true)?;
    let mut fixes = Vec::new();
    for r in src.by_ref() {
        match r {
            Ok(Record::Fix(f)) => fixes.push(f),
            Ok(_) => {}
            Err(e) => {
                // As `deadreckon fixes`: a read error mid-stream without the path.
                return Err(Failure::Io(e.to_string()));
            }
        }
    }
    let stats = src.stats();
    let skipped = src.skipped();
    Ok((fixes, stats, skipped))
}

fn columns(fixes: &[GnssFix]) -> Columns {
    let mut c = Columns::default();
    let col = |f: fn(&GnssFix) -> f64| fixes.iter().map(f).collect::<Vec<f64>>();
    c.add(
        "time",
        Values::Time(fixes.iter().map(|f| ns(f.utc)).collect()),
    );
    c.add("lat", Values::Float(col(|f| f.lat_deg)));
    c.add("lon", Values::Float(col(|f| f.lon_deg)));
    c.add("alt_m", Values::Float(col(|f| num(f.alt_m))));
    c.add(
        "fix",
        Values::Category(
            fixes
                .iter()
                .map(|f| code(&FIX_KINDS, f.kind.as_str()))
                .collect(),
            &FIX_KINDS,
        ),
    );
    c.add(
        "sats",
        Values::Int(
            fixes
                .iter()
                .map(|f| i64::from(f.sats.unwrap_or(0)))
                .collect(),
            fixes.iter().map(|f| f.sats.is_none()).collect(),
        ),
    );
    c.add("hdop", Values::Float(col(|f| num(f.hdop))));
    c.add("speed_mps", Values::Float(col(|f| num(f.speed_mps))));
    c.add("course_deg", Values::Float(col(|f| num(f.course_deg))));
    c.add("sigma_m", Values::Float(col(|f| num(f.sigma_m))));
    c.add("t_s", Values::Float(col(|f| f.t_s)));
    c
}

/// `(columns, attrs)` for `deadreckon.read_fixes`.
#[pyfunction]
#[pyo3(signature = (path, **kwargs))]
pub fn read_fixes<'py>(
    py: Python<'py>,
    path: &Bound<'py, PyAny>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyTuple>> {
    let path = crate::kwargs::text(path)?;
    let mut kw = Kwargs::new(py, kwargs, "read_fixes")?;
    let o = read_options(&mut kw)?.options;
    kw.finish()?;
    let (fixes, st, skipped) = py.detach(|| read(&path, &o))?;
    let attrs = PyDict::new(py);
    attrs.set_item("reader", stats::reader(py, &st)?)?;
    attrs.set_item("skipped", skipped)?;
    let cols = py.detach(|| columns(&fixes)).into_py(py)?;
    PyTuple::new(py, [cols.into_any(), attrs.into_any()])
}
