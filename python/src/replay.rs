//! `replay(path, method, every, smooth, mount, cal, gnss_latency_s, **options)`: a log
//! through a navigator (or, `smooth=True`, the smoother over the fusion filter's run), an
//! estimate every `every` seconds, as `deadreckon replay` gives it: the same library calls in
//! the same order, so the same numbers, at full precision.

use crate::columns::{Columns, Values, code, ns};
use crate::errors::{Failure, usage};
use crate::kwargs::{Kwargs, text};
use crate::options::{method, pipeline_config, read_options};
use crate::source::Records;
use crate::stats;
use deadreckon::filter::FusionSettings;
use deadreckon::log::Stats;
use deadreckon::pipeline::{DeadReckonerError, DeadReckonerStats, Grid, Pipeline, Sample};
use deadreckon::replay::{PlanError, READ_AHEAD, ReplayPlan};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

/// The modes' names, in `Mode` order.
pub const MODES: [&str; 4] = ["init", "gnss", "dr", "degraded"];

/// A dead reckoner's construction error, as the CLI words it.
pub fn dr_error(e: DeadReckonerError) -> Failure {
    match e {
        DeadReckonerError::ReorderWindow(_) => usage(format!("--reorder-window-s: {e}")),
        DeadReckonerError::Compass(_) => usage(e.to_string()),
    }
}

/// The replay's rows, column by column.
#[derive(Default)]
struct Rows {
    time: Vec<i64>,
    lat: Vec<f64>,
    lon: Vec<f64>,
    heading_deg: Vec<f64>,
    speed_mps: Vec<f64>,
    sigma_e_m: Vec<f64>,
    sigma_n_m: Vec<f64>,
    radius95_m: Vec<f64>,
    mode: Vec<i8>,
    since_fix_s: Vec<f64>,
    dist_since_fix_m: Vec<f64>,
    t_s: Vec<f64>,
}

impl Rows {
    fn push(&mut self, s: &Sample) {
        let e = &s.estimate;
        self.time.push(ns(s.utc));
        self.lat.push(e.lat_deg);
        self.lon.push(e.lon_deg);
        self.heading_deg.push(e.heading_deg);
        self.speed_mps.push(e.speed_mps);
        self.sigma_e_m.push(e.sigma_e_m);
        self.sigma_n_m.push(e.sigma_n_m);
        self.radius95_m.push(e.radius95_m);
        self.mode.push(code(&MODES, e.mode.as_str()));
        self.since_fix_s.push(e.since_fix_s);
        self.dist_since_fix_m.push(e.dist_since_fix_m);
        self.t_s.push(e.t_s);
    }

    /// The columns of `deadreckon replay`'s CSV, in its order, then `t_s` (the log's clock).
    fn columns(self) -> Columns {
        let mut c = Columns::default();
        c.add("time", Values::Time(self.time));
        c.add("lat", Values::Float(self.lat));
        c.add("lon", Values::Float(self.lon));
        c.add("heading_deg", Values::Float(self.heading_deg));
        c.add("speed_mps", Values::Float(self.speed_mps));
        c.add("sigma_e_m", Values::Float(self.sigma_e_m));
        c.add("sigma_n_m", Values::Float(self.sigma_n_m));
        c.add("radius95_m", Values::Float(self.radius95_m));
        c.add("mode", Values::Category(self.mode, &MODES));
        c.add("since_fix_s", Values::Float(self.since_fix_s));
        c.add("dist_since_fix_m", Values::Float(self.dist_since_fix_m));
        c.add("t_s", Values::Float(self.t_s));
        c
    }
}

/// The command line's words for why a plan cannot be made or started.
fn plan_error(e: PlanError, settings: &FusionSettings) -> Failure {
    match e {
        PlanError::SmoothNeedsFusion(m) => usage(format!(
            "--smooth smooths the fusion filter's run: not --method {m}"
        )),
        PlanError::Settings(e) => {
            usage(format!("--gnss-latency-s {}: {e}", settings.gnss_latency_s))
        }
        PlanError::DeadReckoner(e) => dr_error(e),
    }
}

/// The mounting for the summary line: its `mount` form, `unknown` while not found.
fn mount_text(p: &Pipeline) -> String {
    p.mounting()
        .map_or_else(|| "unknown".into(), |m| m.to_string())
}

/// The CLI's `warning:` lines about the mounting: a given one the data contradict, an
/// automatic one that could not be found.
fn mount_warnings(p: &Pipeline, given: Option<&str>) -> Vec<String> {
    let mut out = Vec::new();
    if let Some(found) = p.mount_contradiction() {
        out.push(format!(
            "warning: --mount {} contradicts the data: they show mount={found} (down from gravity, forward from the speed changes, the yaw sign from the GNSS course rate)",
            given.unwrap_or("")
        ));
    }
    if p.mounting().is_none() {
        out.push(format!(
            "warning: the sensor mounting could not be found from the data ({} sensor samples unused): give --mount",
            p.stats().awaiting_mount
        ));
    }
    out
}

/// What a run leaves: the rows, the reader's and the dead reckoner's counters, the skipped
/// files of a directory, and the pipeline.
type Run = (
    Rows,
    Stats,
    DeadReckonerStats,
    Vec<(String, String)>,
    Pipeline,
);

fn run(path: &str, o: &deadreckon::log::ReadOptions, plan: ReplayPlan) -> Result<Run, Failure> {
    let src = Records::open(path, o, false)?;
    let mut rows = Rows::default();
    let settings = *plan.settings();
    let mut estimates = plan
        .start(src, READ_AHEAD)
        .map_err(|e| plan_error(e, &settings))?;
    for s in estimates.by_ref() {
        rows.push(&s.map_err(|e| Failure::Io(e.to_string()))?);
    }
    let (src, drs, pipeline) = estimates.into_parts();
    Ok((rows, src.stats(), drs, src.skipped(), pipeline))
}

/// `(columns, attrs)` for `deadreckon.replay`.
#[pyfunction]
#[pyo3(signature = (path, **kwargs))]
pub fn replay<'py>(
    py: Python<'py>,
    path: &Bound<'py, PyAny>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<Bound<'py, PyTuple>> {
    let path = text(path)?;
    let mut kw = Kwargs::new(py, kwargs, "replay")?;
    let name = kw.str("method")?.unwrap_or_else(|| "fusion".into());
    let every = kw.f64("every")?.unwrap_or(1.0);
    let smooth = kw.bool("smooth")?.unwrap_or(false);
    let latency_s = kw.f64("gnss_latency_s")?.unwrap_or(0.0);
    // The command line's order of checks: the method, --every, the reader, the pipeline,
    // --smooth with the method, the navigator.
    let m = method(&name)?;
    let grid = Grid::new(every).map_err(|e| usage(format!("--every: {e}")))?;
    let reading = read_options(&mut kw)?;
    let mut cfg = pipeline_config(&mut kw)?;
    cfg.mount = reading.mount;
    kw.finish()?;
    let settings = FusionSettings {
        gnss_latency_s: latency_s,
        ..FusionSettings::default()
    };
    let plan =
        ReplayPlan::new(cfg, settings, m, grid, smooth).map_err(|e| plan_error(e, &settings))?;
    let o = reading.unmounted();
    let (rows, st, drs, skipped, pipeline) = py.detach(|| run(&path, &o, plan))?;
    let attrs = PyDict::new(py);
    attrs.set_item("method", m.as_str())?;
    attrs.set_item("smooth", smooth)?;
    attrs.set_item("mount", mount_text(&pipeline))?;
    attrs.set_item(
        "warnings",
        mount_warnings(&pipeline, reading.mount_given.as_deref()),
    )?;
    attrs.set_item("reader", stats::reader(py, &st)?)?;
    attrs.set_item("dead_reckoner", stats::dead_reckoner(py, &drs)?)?;
    attrs.set_item("skipped", skipped)?;
    let cols = rows.columns().into_py(py)?;
    PyTuple::new(py, [cols.into_any(), attrs.into_any()])
}
