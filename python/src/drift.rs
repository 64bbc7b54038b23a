//! `drift(path=None, outages, methods, seed, **options)`: the drift benchmark, as
//! `deadreckon drift [FILE] --json` runs it (the same library calls in the same order), and
//! its JSON document as text (`deadreckon.drift` parses it into a dict).

use crate::errors::{Failure, usage};
use crate::kwargs::{Kwargs, text};
use crate::options::{
    choose, fusion_with_latency, pipeline_config, read_options, sim_config, yaw_source,
};
use crate::source::read_all;
use deadreckon::drift::{self, DriftConfig, report};
use deadreckon::filter::Method;
use deadreckon::log::{ReadOptions, Record};
use deadreckon::pipeline::PipelineConfig;
use deadreckon::sample::Sensors;
use deadreckon::sim::{Scenario, SimCalibration, SimConfig, simulate, uncalibrated_warning};
use pyo3::exceptions::PyRuntimeWarning;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};

/// The smoother over the fusion filter's run, as `--methods` and the JSON name it.
pub const SMOOTHED: &str = "smoothed";

/// The methods' names as `--methods` takes them.
const METHOD_NAMES: [&str; 5] = ["fusion", "hold", "cv", "paper", SMOOTHED];

/// Outage lengths: numbers, or a comma-separated string, checked as `--outage`.
fn outages(v: Option<Bound<'_, PyAny>>) -> PyResult<Vec<f64>> {
    let Some(v) = v else {
        return Ok(vec![30.0, 60.0, 120.0]);
    };
    let parts: Vec<String> = if v.is_instance_of::<PyString>() {
        let s: String = v.extract()?;
        s.split(',')
            .map(str::trim)
            .filter(|p| !p.is_empty())
            .map(String::from)
            .collect()
    } else if let Ok(x) = v.extract::<f64>() {
        vec![format!("{x}")]
    } else {
        v.try_iter()?
            .map(|x| {
                let x = x?;
                match x.extract::<f64>() {
                    Ok(f) => Ok(format!("{f}")),
                    Err(_) => Ok(x.str()?.to_string()),
                }
            })
            .collect::<PyResult<_>>()?
    };
    let mut out = Vec::new();
    for part in &parts {
        let v: f64 = part
            .parse()
            .map_err(|_| usage(format!("--outage: not a number of seconds: {part:?}")))?;
        if !(v.is_finite() && v > 0.0 && v <= 3600.0) {
            return Err(usage(format!("--outage: {v} s is out of (0, 3600]")).into());
        }
        if !out.contains(&v) {
            out.push(v);
        }
    }
    if out.is_empty() {
        return Err(usage("--outage: no lengths given").into());
    }
    Ok(out)
}

/// Methods: names, or a comma-separated string; the navigators each once in its order, and
/// whether `smoothed` is named. All of them without.
fn methods(v: Option<Bound<'_, PyAny>>) -> PyResult<(Vec<Method>, bool)> {
    let Some(v) = v else {
        return Ok((Method::ALL.to_vec(), true));
    };
    let names: Vec<String> = if v.is_instance_of::<PyString>() {
        let s: String = v.extract()?;
        s.split(',').map(String::from).collect()
    } else {
        v.try_iter()?.map(|x| text(&x?)).collect::<PyResult<_>>()?
    };
    let mut out: Vec<Method> = Vec::new();
    let mut smoothed = false;
    let mut given = 0;
    for n in names.iter().map(|s| s.trim()).filter(|s| !s.is_empty()) {
        let n = choose("methods", "METHODS", n, &METHOD_NAMES, true)?;
        given += 1;
        if n == SMOOTHED {
            smoothed = true;
            continue;
        }
        let m = Method::from_name(n).ok_or_else(|| usage(format!("unknown method {n}")))?;
        if !out.contains(&m) {
            out.push(m);
        }
    }
    if given == 0 {
        return Err(usage("--methods: none given").into());
    }
    Ok((out, smoothed))
}

/// `sensors`: the sensors the vehicle has (`"gnss,speed,compass,accel,gyro"`), checked as
/// `--sensors`; all without.
fn sensors(v: Option<String>) -> Result<Sensors, Failure> {
    match v {
        None => Ok(Sensors::default()),
        Some(s) => s
            .parse::<Sensors>()
            .map_err(|e| usage(format!("invalid value '{s}' for '--sensors <LIST>': {e}"))),
    }
}

/// The simulated drives' settings (without a path).
struct Sim {
    scenario: Scenario,
    cfg: SimConfig,
    how: SimCalibration,
    drives: u32,
}

/// What to benchmark on (one of each is built per call: the size difference costs nothing).
#[allow(clippy::large_enum_variant)]
enum Input {
    Log {
        path: String,
        read: ReadOptions,
        pipeline: PipelineConfig,
        drives: u32,
    },
    Sim(Sim, PipelineConfig),
}

type Drive = (Vec<Record>, PipelineConfig);

/// The drives, as the CLI's `load`, and the CLI's `warning:` lines about them.
fn load(input: Input, seed: u64) -> Result<(Vec<Drive>, Vec<String>), Failure> {
    match input {
        Input::Log {
            path,
            read,
            pipeline,
            drives,
        } => {
            let (records, _stats) = read_all(&path, &read)?;
            if drives != 1 {
                return Err(usage("--drives applies to simulated drives only"));
            }
            Ok((vec![(records, pipeline)], Vec::new()))
        }
        Input::Sim(sim, base) => {
            let (mut out, mut warnings) = (Vec::new(), Vec::new());
            for k in 0..u64::from(sim.drives) {
                let seed = seed.wrapping_add(k);
                let d = simulate(sim.scenario, &sim.cfg, seed).map_err(|e| usage(e.to_string()))?;
                let (compass, fit_failed) = d
                    .compass_config_or_uncalibrated(sim.how)
                    .map_err(|e| usage(e.to_string()))?;
                if let Some(e) = fit_failed {
                    warnings.push(uncalibrated_warning(seed, &e));
                }
                let pcfg = PipelineConfig {
                    compass,
                    ..base.clone()
                };
                out.push((d.records, pcfg));
            }
            Ok((out, warnings))
        }
    }
}

/// Runs the benchmark and returns its JSON document.
/// The JSON document, and the `warning:` lines the CLI would print.
fn run(
    input: Input,
    methods: &[Method],
    mut cfg: DriftConfig,
) -> Result<(String, Vec<String>), Failure> {
    let (drives, warnings) = load(input, cfg.seed)?;
    let mut results = Vec::with_capacity(drives.len());
    for (records, pipeline) in drives {
        cfg.pipeline = pipeline;
        let r = drift::run(&records, methods, &cfg, &mut |_, _| {})
            .map_err(|e| usage(e.to_string()))?;
        // The records of a drive go as soon as it is scored.
        drop(records);
        results.push(r);
    }
    let result = drift::pool(results, &cfg).ok_or_else(|| usage("no drives to pool"))?;
    let json =
        serde_json::to_string(&report::to_json(&result)).map_err(|e| Failure::Io(e.to_string()))?;
    Ok((json, warnings))
}

/// The benchmark's settings from the arguments, checked as the CLI checks them.
fn parse<'py>(
    py: Python<'py>,
    path: Option<String>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<(Input, Vec<Method>, DriftConfig)> {
    let mut kw = Kwargs::new(py, kwargs, "drift")?;
    let outages_s = outages(kw.any("outages")?)?;
    let every = kw.f64("every")?.unwrap_or(1.0);
    let seed = kw.u64("seed")?.unwrap_or(1);
    let (methods, smoothed) = methods(kw.any("methods")?)?;
    let scenario = kw.str("scenario")?.unwrap_or_else(|| "mixed".into());
    let minutes = kw.f64("minutes")?.unwrap_or(30.0);
    let gnss_hz = kw.f64("gnss_hz")?.unwrap_or(1.0);
    let sim_cal = kw.str("sim_cal")?.unwrap_or_else(|| "fitted".into());
    let drives = kw.u64("drives")?.unwrap_or(1);
    let latency = kw.f64("gnss_latency_s")?;
    let reorder_window_s = kw.f64("reorder_window_s")?.unwrap_or(1.5);
    let sensors = sensors(kw.str("sensors")?)?;
    if !(every.is_finite() && every > 0.0 && every <= 60.0) {
        return Err(usage(format!("--every must be in (0, 60] s, got {every}")).into());
    }
    let latency_s = match (latency, &path) {
        (Some(l), _) => l,
        (None, None) => SimConfig::default().gnss.latency_s,
        (None, Some(_)) => 0.0,
    };
    let fusion = fusion_with_latency(latency_s)?;
    let drives = u32::try_from(drives).unwrap_or(u32::MAX);
    let input = match path {
        Some(path) => {
            let reading = read_options(&mut kw)?;
            let mut pipeline = pipeline_config(&mut kw)?;
            pipeline.reorder_window_s = reorder_window_s;
            pipeline.mount = reading.mount;
            Input::Log {
                path,
                read: reading.unmounted(),
                pipeline,
                drives,
            }
        }
        None => {
            if kw.any("cal")?.is_some() || kw.any("mount")?.is_some() {
                return Err(usage("--cal and --mount apply to a log FILE only").into());
            }
            // The reader options mean nothing for a simulated drive; taken so that they are
            // not refused as unknown (the CLI accepts and ignores them too).
            read_options(&mut kw)?;
            if !(1..=100).contains(&drives) {
                return Err(usage(format!("--drives must be in 1..=100, got {drives}")).into());
            }
            let names: Vec<&str> = Scenario::ALL.iter().map(|s| s.as_str()).collect();
            let name = choose("scenario", "SCENARIO", &scenario, &names, true)?;
            let scenario = name.parse::<Scenario>().map_err(|e| usage(e.to_string()))?;
            let how = match choose("sim-cal", "SIM_CAL", &sim_cal, &["fitted", "exact"], false)? {
                "exact" => SimCalibration::Exact,
                _ => SimCalibration::Fitted,
            };
            let cfg = sim_config(minutes, gnss_hz)?;
            let mut base = PipelineConfig {
                reorder_window_s,
                ..PipelineConfig::default()
            };
            if let Some(g) = yaw_source(&mut kw)? {
                base.yaw_from_gravity = g;
            }
            Input::Sim(
                Sim {
                    scenario,
                    cfg,
                    how,
                    drives,
                },
                base,
            )
        }
    };
    kw.finish()?;
    let cfg = DriftConfig {
        outages_s,
        every_s: every,
        seed,
        fusion,
        sensors,
        smoothed,
        ..DriftConfig::default()
    };
    Ok((input, methods, cfg))
}

/// The JSON text of `deadreckon drift [FILE] --json`; the CLI's `warning:` lines are Python
/// `RuntimeWarning`s.
#[pyfunction]
#[pyo3(signature = (path=None, **kwargs))]
pub fn drift_json<'py>(
    py: Python<'py>,
    path: Option<&Bound<'py, PyAny>>,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<String> {
    let path = path.filter(|p| !p.is_none()).map(text).transpose()?;
    let (input, methods, cfg) = parse(py, path, kwargs)?;
    let (json, warnings) = py.detach(|| run(input, &methods, cfg))?;
    for w in warnings {
        PyErr::warn(
            py,
            &py.get_type::<PyRuntimeWarning>(),
            &std::ffi::CString::new(w)?,
            1,
        )?;
    }
    Ok(json)
}

/// Checks the arguments of `drift` for a log (`with_path`) or a simulated drive, as
/// `drift_json` would, without reading or simulating anything.
#[pyfunction]
#[pyo3(signature = (with_path, **kwargs))]
pub fn drift_check<'py>(
    py: Python<'py>,
    with_path: bool,
    kwargs: Option<&Bound<'py, PyDict>>,
) -> PyResult<()> {
    parse(py, with_path.then(String::new), kwargs).map(|_| ())
}
