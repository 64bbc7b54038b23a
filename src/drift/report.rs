//! The benchmark's figures: a table for people (stdout) and JSON for machines, with these
//! keys:
//!
//! ```text
//! {"outages": N, "methods": {"<method>": {"<outage seconds>": {"count", "err_end_median_m",
//!   "err_end_max_m", "err_mean_m", "d_over_s_median_pct", "d_over_s_p95_pct", "cep50_m", "cep95_m",
//!   "err_at_s": {"10": m, "30": m, ...}, "heading_err_rms_deg", "consistency", "radius_ratio_median"}}}}
//! ```
//!
//! A figure that cannot be computed (no outage of that length, no heading) is `null`.

use std::io::{self, Write};

use serde_json::{Map, Value, json};

use super::metrics::Summary;
use super::run::{DriftResult, OutageWindows, ReferenceKind};

/// `60.0` → `"60"`, `7.5` → `"7.5"`.
pub fn seconds_key(s: f64) -> String {
    format!("{s}")
}

fn num(x: Option<f64>, decimals: i32) -> Value {
    match x {
        Some(v) if v.is_finite() => {
            let k = 10f64.powi(decimals);
            json!((v * k).round() / k)
        }
        _ => Value::Null,
    }
}

fn summary_json(s: &Summary) -> Value {
    let mut at = Map::new();
    for a in &s.err_at_s {
        at.insert(seconds_key(a.t_s), num(a.median_m, 3));
    }
    json!({
        "count": s.count,
        "err_end_median_m": num(s.err_end_median_m, 3),
        "err_end_max_m": num(s.err_end_max_m, 3),
        "err_mean_m": num(s.err_mean_m, 3),
        "d_over_s_median_pct": num(s.d_over_s_median_pct, 4),
        "d_over_s_p95_pct": num(s.d_over_s_p95_pct, 4),
        "cep50_m": num(s.cep50_m, 3),
        "cep95_m": num(s.cep95_m, 3),
        "err_at_s": Value::Object(at),
        "heading_err_rms_deg": num(s.heading_err_rms_deg, 3),
        "consistency": num(s.consistency, 4),
        "radius_ratio_median": num(s.radius_ratio_median, 3),
    })
}

/// The JSON document.
pub fn to_json(r: &DriftResult) -> Value {
    let mut methods = Map::new();
    for m in &r.methods {
        let mut per = Map::new();
        for l in &m.lengths {
            per.insert(seconds_key(l.length_s), summary_json(&l.summary));
        }
        methods.insert(m.name.clone(), Value::Object(per));
    }
    let mut out = json!({ "outages": r.outage_count(), "methods": Value::Object(methods) });
    if !r.natural.is_empty() {
        // The log's own gaps (tunnels) scored against its truth, nothing withheld: one entry
        // per method, keyed by the longest gap.
        let mut natural = Map::new();
        let mut count = 0;
        for m in &r.natural {
            let mut per = Map::new();
            for l in &m.lengths {
                count = count.max(l.outages.len());
                per.insert(seconds_key(l.length_s), summary_json(&l.summary));
            }
            natural.insert(m.name.clone(), Value::Object(per));
        }
        out["natural_outages"] = json!(count);
        out["natural"] = Value::Object(natural);
    }
    out
}

fn cell(x: Option<f64>, decimals: usize) -> String {
    match x {
        Some(v) => format!("{v:.decimals$}"),
        None => "-".into(),
    }
}

/// The summary of `method` at `length_s`, if it ran.
pub fn summary_of<'a>(r: &'a DriftResult, method: &str, length_s: f64) -> Option<&'a Summary> {
    r.methods
        .iter()
        .find(|m| m.name == method)?
        .lengths
        .iter()
        .find(|l| l.length_s == length_s)
        .map(|l| &l.summary)
}

fn write_rows<W: Write>(w: &mut W, rows: &[(&str, &Summary)]) -> io::Result<()> {
    let ds_of = |name: &str| {
        rows.iter()
            .find(|(n, _)| *n == name)
            .and_then(|(_, s)| s.d_over_s_median_pct)
    };
    for (name, s) in rows {
        let at = |t: f64| {
            s.err_at_s
                .iter()
                .find(|a| a.t_s == t)
                .and_then(|a| a.median_m)
        };
        let ratio = |base: Option<f64>| match (s.d_over_s_median_pct, base) {
            (Some(a), Some(b)) if b > 0.0 => Some(a / b),
            _ => None,
        };
        writeln!(
            w,
            "{:<8} {:>3} {:>9} {:>9} {:>8} {:>8} {:>8} {:>8} {:>8} {:>7} {:>7} {:>7} {:>7} {:>8} {:>7} {:>7} {:>8} {:>7}",
            name,
            s.count,
            cell(s.err_end_median_m, 1),
            cell(s.err_end_max_m, 1),
            cell(s.err_mean_m, 1),
            cell(s.d_over_s_median_pct, 2),
            cell(s.d_over_s_p95_pct, 2),
            cell(s.cep50_m, 1),
            cell(s.cep95_m, 1),
            cell(at(10.0), 1),
            cell(at(30.0), 1),
            cell(at(60.0), 1),
            cell(at(120.0), 1),
            cell(s.heading_err_rms_deg, 2),
            cell(s.consistency, 3),
            cell(s.radius_ratio_median, 2),
            cell(ratio(ds_of("paper")), 3),
            cell(ratio(ds_of("hold")), 3),
        )?;
    }
    Ok(())
}

/// Prints the table: one block per outage length, one row per method, with each method's
/// median d/S as a ratio of `paper`'s and `hold`'s on the same outages; then, when the log
/// has truth and gaps of its own (tunnels), the same figures on those.
///
/// # Errors
/// When writing fails.
pub fn write_table<W: Write>(w: &mut W, r: &DriftResult) -> io::Result<()> {
    let reference = match r.reference {
        ReferenceKind::Truth => "truth",
        ReferenceKind::WithheldFixes => "withheld fixes",
    };
    writeln!(
        w,
        "drift benchmark: {} outages, errors against {reference}",
        r.outage_count()
    )?;
    let header = format!(
        "{:<8} {:>3} {:>9} {:>9} {:>8} {:>8} {:>8} {:>8} {:>8} {:>7} {:>7} {:>7} {:>7} {:>8} {:>7} {:>7} {:>8} {:>7}",
        "method",
        "n",
        "end_med_m",
        "end_max_m",
        "mean_m",
        "dS_med%",
        "dS_p95%",
        "cep50_m",
        "cep95_m",
        "@10s_m",
        "@30s_m",
        "@60s_m",
        "@120s_m",
        "hdg_rms°",
        "r95_cov",
        "r95/err",
        "vs_paper",
        "vs_hold"
    );
    for OutageWindows {
        length_s,
        windows: wins,
    } in &r.windows
    {
        writeln!(w)?;
        writeln!(w, "outage {length_s} s ({} windows)", wins.len())?;
        writeln!(w, "{header}")?;
        let rows: Vec<(&str, &Summary)> = r
            .methods
            .iter()
            .filter_map(|m| Some((m.name.as_str(), summary_of(r, &m.name, *length_s)?)))
            .collect();
        write_rows(w, &rows)?;
    }
    if let Some(first) = r.natural.first().and_then(|m| m.lengths.first()) {
        writeln!(w)?;
        writeln!(
            w,
            "the log's own GNSS gaps ({} of {:.0}–{:.0} s), nothing withheld",
            first.outages.len(),
            first
                .outages
                .iter()
                .map(|o| o.window.length_s())
                .fold(f64::INFINITY, f64::min),
            first.length_s
        )?;
        writeln!(w, "{header}")?;
        let rows: Vec<(&str, &Summary)> = r
            .natural
            .iter()
            .filter_map(|m| Some((m.name.as_str(), &m.lengths.first()?.summary)))
            .collect();
        write_rows(w, &rows)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::drift::metrics::summarize;
    use crate::drift::run::{LengthResult, MethodResult};
    use crate::drift::{Epoch, OutageScore, Window};

    fn result() -> DriftResult {
        let o = OutageScore {
            window: Window {
                start_s: 0.0,
                end_s: 30.0,
            },
            dist_m: 300.0,
            epochs: vec![Epoch {
                t_into_s: 30.0,
                err_m: 3.0,
                radius95_m: 5.0,
                heading_err_deg: None,
                lat_deg: 0.0,
                lon_deg: 0.0,
            }],
        };
        let summary = summarize(30.0, std::slice::from_ref(&o), 0.5);
        DriftResult {
            reference: ReferenceKind::Truth,
            windows: vec![OutageWindows {
                length_s: 30.0,
                windows: vec![o.window],
            }],
            methods: vec![MethodResult {
                name: "paper".into(),
                lengths: vec![LengthResult {
                    length_s: 30.0,
                    outages: vec![o],
                    summary,
                }],
            }],
            natural: vec![],
            track: vec![],
        }
    }

    #[test]
    fn json_has_exactly_the_issue_keys() {
        let v = to_json(&result());
        let top: Vec<&String> = v.as_object().unwrap().keys().collect();
        assert_eq!(top, ["methods", "outages"]);
        assert_eq!(v["outages"], 1);
        let s = v["methods"]["paper"]["30"].as_object().unwrap();
        let mut keys: Vec<&str> = s.keys().map(|k| k.as_str()).collect();
        keys.sort();
        assert_eq!(
            keys,
            [
                "cep50_m",
                "cep95_m",
                "consistency",
                "count",
                "d_over_s_median_pct",
                "d_over_s_p95_pct",
                "err_at_s",
                "err_end_max_m",
                "err_end_median_m",
                "err_mean_m",
                "heading_err_rms_deg",
                "radius_ratio_median"
            ]
        );
        assert_eq!(s["d_over_s_median_pct"], 1.0);
        assert_eq!(s["err_at_s"]["30"], 3.0);
        assert!(s["err_at_s"].get("60").is_none());
        assert!(s["heading_err_rms_deg"].is_null());
    }

    #[test]
    fn table_lists_every_method() {
        let mut out = Vec::new();
        write_table(&mut out, &result()).unwrap();
        let text = String::from_utf8(out).unwrap();
        assert!(text.contains("outage 30 s (1 windows)"));
        assert!(
            text.lines()
                .any(|l| l.starts_with("paper") && l.contains("1.00"))
        );
    }
}
