//! Writing an estimated track as CSV, GeoJSON or GPX.

use deadreckon::filter::{Estimate, Mode};
use serde_json::json;
use std::fmt::Write as _;

/// The replay CSV header, exactly.
pub const HEADER: &str = "time,lat,lon,heading_deg,speed_mps,sigma_e_m,sigma_n_m,radius95_m,mode,since_fix_s,dist_since_fix_m";

/// One point of a track.
#[derive(Debug, Clone)]
pub struct Point {
    /// ISO-8601 UTC time, when known.
    pub time: Option<String>,
    /// The estimate.
    pub est: Estimate,
}

/// One CSV row under [`HEADER`].
pub fn csv_row(p: &Point) -> String {
    let e = &p.est;
    format!(
        "{},{:.8},{:.8},{:.2},{:.3},{:.2},{:.2},{:.2},{},{:.1},{:.1}",
        p.time.as_deref().unwrap_or(""),
        e.lat_deg,
        e.lon_deg,
        e.heading_deg,
        e.speed_mps,
        e.sigma_e_m,
        e.sigma_n_m,
        e.radius95_m,
        e.mode.as_str(),
        e.since_fix_s,
        e.dist_since_fix_m
    )
}

/// Consecutive points of one mode.
fn runs(points: &[Point]) -> Vec<(Mode, &[Point])> {
    let mut out = Vec::new();
    let mut start = 0;
    for i in 1..=points.len() {
        if i == points.len() || points[i].est.mode != points[start].est.mode {
            if i > start {
                out.push((points[start].est.mode, &points[start..i]));
            }
            start = i;
        }
    }
    out
}

/// A GeoJSON FeatureCollection: one LineString per run of one mode, the mode a property.
/// A run joins the previous run's last point so that the line has no gaps.
pub fn geojson(points: &[Point]) -> String {
    let mut features = Vec::new();
    let mut prev: Option<&Point> = None;
    for (mode, run) in runs(points) {
        let mut coords: Vec<serde_json::Value> = Vec::new();
        if let Some(p) = prev {
            coords.push(json!([p.est.lon_deg, p.est.lat_deg]));
        }
        coords.extend(run.iter().map(|p| json!([p.est.lon_deg, p.est.lat_deg])));
        if coords.len() == 1 {
            coords.push(coords[0].clone());
        }
        features.push(json!({
            "type": "Feature",
            "properties": {
                "mode": mode.as_str(),
                "start": run[0].time,
                "end": run[run.len() - 1].time,
                "points": run.len(),
            },
            "geometry": {"type": "LineString", "coordinates": coords},
        }));
        prev = run.last();
    }
    json!({"type": "FeatureCollection", "features": features}).to_string()
}

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
}

/// GPX 1.1: one track, each run of one mode a segment (named by its mode in an extension
/// -free way: a `<desc>` is not allowed on segments, so the mode goes in each point's `<type>`).
pub fn gpx(points: &[Point], name: &str) -> String {
    let mut s = String::new();
    s.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    s.push_str("<gpx version=\"1.1\" creator=\"deadreckon\" xmlns=\"http://www.topografix.com/GPX/1/1\">\n");
    let _ = writeln!(s, "  <trk>\n    <name>{}</name>", xml_escape(name));
    for (mode, run) in runs(points) {
        s.push_str("    <trkseg>\n");
        for p in run {
            let _ = write!(
                s,
                "      <trkpt lat=\"{:.8}\" lon=\"{:.8}\">",
                p.est.lat_deg, p.est.lon_deg
            );
            if let Some(t) = &p.time {
                let _ = write!(s, "<time>{t}</time>");
            }
            let _ = writeln!(s, "<type>{}</type></trkpt>", mode.as_str());
        }
        s.push_str("    </trkseg>\n");
    }
    s.push_str("  </trk>\n</gpx>\n");
    s
}
