//! `deadreckon.Fusion`: the fusion filter behind the crate's `DeadReckoner`, fed sample by
//! sample (or array by array) from Python. Every input becomes a record and goes through the
//! same pipeline as a replayed log (reorder window, health checks, compass chain), so a
//! notebook's results are the command line's.

use crate::arrays::{floats, same_length};
use crate::errors::usage;
use crate::kwargs::Kwargs;
use crate::options::pipeline_config;
use crate::records::from_dict;
use crate::replay::{MODES, dr_error};
use crate::settings::{fusion_settings, learned};
use crate::stats;
use deadreckon::filter::{Estimate, Fusion, Outcome};
use deadreckon::gnss::GnssFix;
use deadreckon::pipeline::{DeadReckoner, Never};
use deadreckon::sample::Record;
use pyo3::exceptions::PyRuntimeWarning;
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The fusion filter behind a dead reckoner.
#[pyclass(name = "Fusion", module = "deadreckon")]
pub struct PyFusion {
    dr: DeadReckoner<Fusion, Never>,
}

/// An estimate as a dict with the replay's keys (and `t_s`).
pub fn estimate_dict<'py>(
    py: Python<'py>,
    e: &Estimate,
    time: Option<chrono::DateTime<chrono::Utc>>,
) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    d.set_item("time", time)?;
    d.set_item("lat", e.lat_deg)?;
    d.set_item("lon", e.lon_deg)?;
    d.set_item("heading_deg", e.heading_deg)?;
    d.set_item("speed_mps", e.speed_mps)?;
    d.set_item("sigma_e_m", e.sigma_e_m)?;
    d.set_item("sigma_n_m", e.sigma_n_m)?;
    d.set_item("radius95_m", e.radius95_m)?;
    d.set_item("mode", MODES.get(mode_index(e)).copied().unwrap_or("init"))?;
    d.set_item("since_fix_s", e.since_fix_s)?;
    d.set_item("dist_since_fix_m", e.dist_since_fix_m)?;
    d.set_item("t_s", e.t_s)?;
    Ok(d)
}

fn mode_index(e: &Estimate) -> usize {
    MODES
        .iter()
        .position(|m| *m == e.mode.as_str())
        .unwrap_or(0)
}

impl PyFusion {
    fn push(&mut self, r: &Record) -> bool {
        matches!(self.dr.push(r), Outcome::Accepted)
    }

    /// Pushes a batch without the GIL; warns when some came too late to be used.
    fn push_batch(&mut self, py: Python<'_>, records: Vec<Record>) -> PyResult<usize> {
        let late_before = self.dr.stats().order.late;
        let dr = &mut self.dr;
        let accepted = py.detach(|| {
            records
                .iter()
                .filter(|r| matches!(dr.push(r), Outcome::Accepted))
                .count()
        });
        let late = self.dr.stats().order.late - late_before;
        if late > 0 {
            let msg = format!(
                "{late} sample(s) arrived more than the reorder window ({} s) behind the newest \
                 one and were not used: push the streams interleaved in time (push_records with \
                 the records sorted by t_s), or raise reorder_window_s",
                self.dr.reorder_window_s()
            );
            PyErr::warn(
                py,
                &py.get_type::<PyRuntimeWarning>(),
                &std::ffi::CString::new(msg)?,
                1,
            )?;
        }
        Ok(accepted)
    }
}

#[pymethods]
impl PyFusion {
    /// `Fusion(**settings)`: the fusion filter's settings by the library's names
    /// (`FusionSettings`: `gnss_latency_s`, `speed_sigma_mps`, ...), and the pipeline's
    /// `cal` (a calibration file), `yaw_source` (`"z"` or `"gravity"`) and
    /// `reorder_window_s`.
    #[new]
    #[pyo3(signature = (**settings))]
    fn new(py: Python<'_>, settings: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let mut kw = Kwargs::new(py, settings, "Fusion")?;
        let cfg = pipeline_config(&mut kw)?;
        let s = fusion_settings(&mut kw)?;
        kw.finish()?;
        let nav = Fusion::new(s).map_err(|e| usage(e.to_string()))?;
        let dr = DeadReckoner::new(cfg, nav).map_err(dr_error)?;
        Ok(Self { dr })
    }

    /// A GNSS fix at `t` (s, the common clock): latitude and longitude in degrees; True
    /// when fused.
    #[pyo3(signature = (t, lat, lon, *, alt_m=None, sigma_m=None, speed_mps=None, course_deg=None, hdop=None, utc=None))]
    #[allow(clippy::too_many_arguments)]
    fn push_fix(
        &mut self,
        t: f64,
        lat: f64,
        lon: f64,
        alt_m: Option<f64>,
        sigma_m: Option<f64>,
        speed_mps: Option<f64>,
        course_deg: Option<f64>,
        hdop: Option<f64>,
        utc: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<bool> {
        let mut f = GnssFix::new(t, lat, lon);
        f.alt_m = alt_m;
        f.sigma_m = sigma_m;
        f.speed_mps = speed_mps;
        f.course_deg = course_deg;
        f.hdop = hdop;
        f.utc = crate::records::utc(utc)?;
        Ok(self.push(&Record::Fix(f)))
    }

    /// Vehicle speed at `t`, m/s (negative in reverse).
    fn push_speed(&mut self, t: f64, mps: f64) -> bool {
        self.push(&Record::Spd { t_s: t, mps })
    }

    /// Yaw rate at `t` about the vehicle's down axis, rad/s (positive turning right): a gyro
    /// z sample of the vehicle frame.
    fn push_yaw_rate(&mut self, t: f64, rad_s: f64) -> bool {
        self.push(&Record::Gyr {
            t_s: t,
            rad_s: [0.0, 0.0, rad_s],
        })
    }

    /// A heading at `t`, degrees, magnetic unless `true_north`.
    #[pyo3(signature = (t, deg, true_north=false))]
    fn push_heading(&mut self, t: f64, deg: f64, true_north: bool) -> bool {
        self.push(&Record::Heading {
            t_s: t,
            heading_deg: deg,
            is_true: true_north,
        })
    }

    /// One record as a dict (`simulate()`'s records: `{"kind": "spd", "t_s": 1.0, "mps":
    /// 9.8}`, ...).
    fn push_record(&mut self, record: &Bound<'_, PyDict>) -> PyResult<bool> {
        let r = from_dict(record)?;
        Ok(self.push(&r))
    }

    /// Records (dicts) in arrival order; the number fused.
    fn push_records(&mut self, py: Python<'_>, records: &Bound<'_, PyAny>) -> PyResult<usize> {
        let mut v = Vec::new();
        for r in records.try_iter()? {
            let r = r?;
            v.push(from_dict(r.cast::<PyDict>()?)?);
        }
        self.push_batch(py, v)
    }

    /// Speeds at times `t` (arrays or sequences of one length); the number fused.
    fn push_speeds(
        &mut self,
        py: Python<'_>,
        t: &Bound<'_, PyAny>,
        mps: &Bound<'_, PyAny>,
    ) -> PyResult<usize> {
        let (t, v) = (floats(t, "t")?, floats(mps, "mps")?);
        same_length(&[("t", &t), ("mps", &v)])?;
        let recs = t
            .iter()
            .zip(&v)
            .map(|(&t_s, &mps)| Record::Spd { t_s, mps })
            .collect();
        self.push_batch(py, recs)
    }

    /// Yaw rates at times `t`, rad/s; the number fused.
    fn push_yaw_rates(
        &mut self,
        py: Python<'_>,
        t: &Bound<'_, PyAny>,
        rad_s: &Bound<'_, PyAny>,
    ) -> PyResult<usize> {
        let (t, w) = (floats(t, "t")?, floats(rad_s, "rad_s")?);
        same_length(&[("t", &t), ("rad_s", &w)])?;
        let recs = t
            .iter()
            .zip(&w)
            .map(|(&t_s, &z)| Record::Gyr {
                t_s,
                rad_s: [0.0, 0.0, z],
            })
            .collect();
        self.push_batch(py, recs)
    }

    /// Headings at times `t`, degrees; the number fused.
    #[pyo3(signature = (t, deg, true_north=false))]
    fn push_headings(
        &mut self,
        py: Python<'_>,
        t: &Bound<'_, PyAny>,
        deg: &Bound<'_, PyAny>,
        true_north: bool,
    ) -> PyResult<usize> {
        let (t, h) = (floats(t, "t")?, floats(deg, "deg")?);
        same_length(&[("t", &t), ("deg", &h)])?;
        let recs = t
            .iter()
            .zip(&h)
            .map(|(&t_s, &heading_deg)| Record::Heading {
                t_s,
                heading_deg,
                is_true: true_north,
            })
            .collect();
        self.push_batch(py, recs)
    }

    /// Fixes at times `t`: latitudes, longitudes and, optionally, arrays of `sigma_m`,
    /// `speed_mps`, `course_deg` and `alt_m` (NaN: unknown); the number fused.
    #[pyo3(signature = (t, lat, lon, *, alt_m=None, sigma_m=None, speed_mps=None, course_deg=None))]
    #[allow(clippy::too_many_arguments)]
    fn push_fixes(
        &mut self,
        py: Python<'_>,
        t: &Bound<'_, PyAny>,
        lat: &Bound<'_, PyAny>,
        lon: &Bound<'_, PyAny>,
        alt_m: Option<&Bound<'_, PyAny>>,
        sigma_m: Option<&Bound<'_, PyAny>>,
        speed_mps: Option<&Bound<'_, PyAny>>,
        course_deg: Option<&Bound<'_, PyAny>>,
    ) -> PyResult<usize> {
        let t = floats(t, "t")?;
        let lat = floats(lat, "lat")?;
        let lon = floats(lon, "lon")?;
        let opt = |x: Option<&Bound<'_, PyAny>>, name: &str| -> PyResult<Vec<f64>> {
            match x {
                Some(x) if !x.is_none() => floats(x, name),
                _ => Ok(vec![f64::NAN; t.len()]),
            }
        };
        let alt = opt(alt_m, "alt_m")?;
        let sig = opt(sigma_m, "sigma_m")?;
        let spd = opt(speed_mps, "speed_mps")?;
        let cog = opt(course_deg, "course_deg")?;
        let n = same_length(&[
            ("t", &t),
            ("lat", &lat),
            ("lon", &lon),
            ("alt_m", &alt),
            ("sigma_m", &sig),
            ("speed_mps", &spd),
            ("course_deg", &cog),
        ])?;
        let known = |x: f64| (!x.is_nan()).then_some(x);
        let recs = (0..n)
            .map(|i| {
                let mut f = GnssFix::new(t[i], lat[i], lon[i]);
                f.alt_m = known(alt[i]);
                f.sigma_m = known(sig[i]);
                f.speed_mps = known(spd[i]);
                f.course_deg = known(cog[i]);
                Record::Fix(f)
            })
            .collect();
        self.push_batch(py, recs)
    }

    /// The estimate at `t` from everything pushed so far, as a dict with the replay's keys;
    /// None before the filter has started (or past its dead-reckoning horizon).
    fn estimate<'py>(&self, py: Python<'py>, t: f64) -> PyResult<Option<Bound<'py, PyDict>>> {
        self.dr
            .estimate(t)
            .map(|e| estimate_dict(py, &e, self.dr.utc_at(t)))
            .transpose()
    }

    /// What the filter has learned (speed scale, heading bias, compass deviation, gyro bias
    /// and scale, each with its sigma); None before it has started.
    fn learned<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyDict>>> {
        self.dr.learned().map(|l| learned(py, &l)).transpose()
    }

    /// The counters: reorder window, pipeline (health checks), navigator.
    fn stats<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        stats::dead_reckoner(py, &self.dr.stats())
    }

    /// The time of the last record fused, s (−inf before any).
    #[getter]
    fn last_t_s(&self) -> f64 {
        self.dr.last_t_s()
    }

    fn __repr__(&self) -> String {
        let s = self.dr.stats();
        format!(
            "Fusion(records={}, last_t_s={}, late={})",
            s.order.records,
            self.dr.last_t_s(),
            s.order.late
        )
    }
}
