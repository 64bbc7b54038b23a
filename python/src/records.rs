//! Records as Python dicts and back: `{"kind": "fix" | "mag" | "acc" | "gyr" | "spd" |
//! "heading" | "truth", "t_s": ..., ...}` with the library's field names (units in them).
//! `simulate()` returns them, `Fusion.push_record` takes them.

use crate::kwargs::text;
use chrono::{DateTime, Utc};
use deadreckon::gnss::{FixKind, GnssFix};
use deadreckon::sample::{Record, Truth};
use pyo3::exceptions::{PyKeyError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::types::PyDict;

/// The kinds, as `kind` names them.
pub const KINDS: [&str; 7] = ["fix", "mag", "acc", "gyr", "spd", "heading", "truth"];

/// A record as a dict.
pub fn to_dict<'py>(py: Python<'py>, r: &Record) -> PyResult<Bound<'py, PyDict>> {
    let d = PyDict::new(py);
    match r {
        Record::Fix(f) => {
            d.set_item("kind", "fix")?;
            d.set_item("t_s", f.t_s)?;
            d.set_item("utc", f.utc)?;
            d.set_item("lat_deg", f.lat_deg)?;
            d.set_item("lon_deg", f.lon_deg)?;
            d.set_item("alt_m", f.alt_m)?;
            d.set_item("fix", f.kind.as_str())?;
            d.set_item("sats", f.sats)?;
            d.set_item("hdop", f.hdop)?;
            d.set_item("speed_mps", f.speed_mps)?;
            d.set_item("course_deg", f.course_deg)?;
            d.set_item("sigma_m", f.sigma_m)?;
            d.set_item("mag_var_deg", f.mag_var_deg)?;
        }
        Record::Mag { t_s, ut } => {
            d.set_item("kind", "mag")?;
            d.set_item("t_s", t_s)?;
            d.set_item("ut", (ut[0], ut[1], ut[2]))?;
        }
        Record::Acc { t_s, mps2 } => {
            d.set_item("kind", "acc")?;
            d.set_item("t_s", t_s)?;
            d.set_item("mps2", (mps2[0], mps2[1], mps2[2]))?;
        }
        Record::Gyr { t_s, rad_s } => {
            d.set_item("kind", "gyr")?;
            d.set_item("t_s", t_s)?;
            d.set_item("rad_s", (rad_s[0], rad_s[1], rad_s[2]))?;
        }
        Record::Spd { t_s, mps } => {
            d.set_item("kind", "spd")?;
            d.set_item("t_s", t_s)?;
            d.set_item("mps", mps)?;
        }
        Record::Heading {
            t_s,
            heading_deg,
            is_true,
        } => {
            d.set_item("kind", "heading")?;
            d.set_item("t_s", t_s)?;
            d.set_item("heading_deg", heading_deg)?;
            d.set_item("is_true", is_true)?;
        }
        Record::Truth(t) => {
            d.set_item("kind", "truth")?;
            d.set_item("t_s", t.t_s)?;
            d.set_item("lat_deg", t.lat_deg)?;
            d.set_item("lon_deg", t.lon_deg)?;
            d.set_item("heading_deg", t.heading_deg)?;
            d.set_item("speed_mps", t.speed_mps)?;
        }
    }
    Ok(d)
}

fn required(d: &Bound<'_, PyDict>, key: &str) -> PyResult<f64> {
    let v = d
        .get_item(key)?
        .ok_or_else(|| PyKeyError::new_err(format!("record: missing {key:?}")))?;
    v.extract::<f64>()
        .map_err(|_| PyTypeError::new_err(format!("record: {key} must be a number")))
}

fn optional(d: &Bound<'_, PyDict>, key: &str) -> PyResult<Option<f64>> {
    match d.get_item(key)? {
        None => Ok(None),
        Some(v) if v.is_none() => Ok(None),
        Some(v) => v
            .extract::<f64>()
            .map(Some)
            .map_err(|_| PyTypeError::new_err(format!("record: {key} must be a number or None"))),
    }
}

fn vec3(d: &Bound<'_, PyDict>, key: &str) -> PyResult<[f64; 3]> {
    let v = d
        .get_item(key)?
        .ok_or_else(|| PyKeyError::new_err(format!("record: missing {key:?}")))?;
    let xs: Vec<f64> = v
        .extract()
        .map_err(|_| PyTypeError::new_err(format!("record: {key} must be three numbers")))?;
    <[f64; 3]>::try_from(xs)
        .map_err(|_| PyValueError::new_err(format!("record: {key} must be three numbers")))
}

/// UTC from a timezone-aware `datetime` (or `pandas.Timestamp`), `None` for `None`.
pub fn utc(v: Option<&Bound<'_, PyAny>>) -> PyResult<Option<DateTime<Utc>>> {
    match v {
        None => Ok(None),
        Some(v) if v.is_none() => Ok(None),
        Some(v) => v.extract::<DateTime<Utc>>().map(Some).map_err(|_| {
            PyTypeError::new_err("utc must be a timezone-aware datetime (UTC) or None")
        }),
    }
}

/// A fix's kind by name (`gps` when not given).
fn fix_kind(d: &Bound<'_, PyDict>) -> PyResult<FixKind> {
    match d.get_item("fix")? {
        None => Ok(FixKind::Gps),
        Some(v) if v.is_none() => Ok(FixKind::Gps),
        Some(v) => {
            let s = text(&v)?;
            FixKind::parse(&s).ok_or_else(|| {
                PyValueError::new_err(format!(
                    "record: fix {s:?}: want none, gps, dgps, rtk, rtk-float, dr, manual or sim"
                ))
            })
        }
    }
}

/// A dict as a record.
pub fn from_dict(d: &Bound<'_, PyDict>) -> PyResult<Record> {
    let kind = d
        .get_item("kind")?
        .ok_or_else(|| PyKeyError::new_err("record: missing \"kind\""))?;
    let kind = text(&kind)?;
    let t_s = required(d, "t_s")?;
    Ok(match kind.as_str() {
        "fix" => {
            let mut f = GnssFix::new(t_s, required(d, "lat_deg")?, required(d, "lon_deg")?);
            f.utc = utc(d.get_item("utc")?.as_ref())?;
            f.alt_m = optional(d, "alt_m")?;
            f.kind = fix_kind(d)?;
            f.sats = optional(d, "sats")?.map(|n| n.clamp(0.0, 255.0) as u8);
            f.hdop = optional(d, "hdop")?;
            f.speed_mps = optional(d, "speed_mps")?;
            f.course_deg = optional(d, "course_deg")?;
            f.sigma_m = optional(d, "sigma_m")?;
            f.mag_var_deg = optional(d, "mag_var_deg")?;
            Record::Fix(f)
        }
        "mag" => Record::Mag {
            t_s,
            ut: vec3(d, "ut")?,
        },
        "acc" => Record::Acc {
            t_s,
            mps2: vec3(d, "mps2")?,
        },
        "gyr" => Record::Gyr {
            t_s,
            rad_s: vec3(d, "rad_s")?,
        },
        "spd" => Record::Spd {
            t_s,
            mps: required(d, "mps")?,
        },
        "heading" => Record::Heading {
            t_s,
            heading_deg: required(d, "heading_deg")?,
            is_true: match d.get_item("is_true")? {
                Some(v) => v.is_truthy()?,
                None => false,
            },
        },
        "truth" => Record::Truth(Truth {
            t_s,
            lat_deg: required(d, "lat_deg")?,
            lon_deg: required(d, "lon_deg")?,
            heading_deg: optional(d, "heading_deg")?,
            speed_mps: optional(d, "speed_mps")?,
        }),
        other => {
            return Err(PyValueError::new_err(format!(
                "record: kind {other:?}: want one of {}",
                KINDS.join(", ")
            )));
        }
    })
}
