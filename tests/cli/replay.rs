//! `deadreckon replay` end to end on a short simulated drive.

use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_deadreckon"))
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("deadreckon-replay-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

/// A short simulated drive in a file of its own (tests run in parallel).
fn simulated_log(name: &str) -> PathBuf {
    let log = tmp(name);
    let st = bin()
        .args(["simulate", "city", "--seed", "3", "--minutes", "2", "--out"])
        .arg(&log)
        .status()
        .expect("run simulate");
    assert!(st.success());
    log
}

#[test]
fn replay_prints_the_exact_header_and_a_row_per_second() {
    let log = simulated_log("header.log");
    let gj = tmp("track.geojson");
    let gpx = tmp("track.gpx");
    let out = bin()
        .arg("replay")
        .arg(&log)
        .arg("--out")
        .arg(&gj)
        .output()
        .expect("run replay");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).expect("utf-8");
    let mut lines = text.lines();
    assert_eq!(
        lines.next(),
        Some(
            "time,lat,lon,heading_deg,speed_mps,sigma_e_m,sigma_n_m,radius95_m,mode,since_fix_s,dist_since_fix_m"
        )
    );
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    // Two minutes at one estimate a second, less the start-up before the first fix.
    assert!(
        rows.len() >= 110 && rows.len() <= 121,
        "{} rows",
        rows.len()
    );
    for r in &rows {
        assert_eq!(r.len(), 11);
        assert!(r[0].ends_with('Z') && r[0].contains('.'), "time {}", r[0]);
        assert!(["init", "gnss", "dr", "degraded"].contains(&r[8]));
        for v in [r[1], r[2], r[3], r[4], r[5], r[6], r[7], r[9], r[10]] {
            let x: f64 = v.parse().expect("number");
            assert!(x.is_finite());
        }
    }
    assert!(rows.iter().filter(|r| r[8] == "gnss").count() > 100);
    let stderr = String::from_utf8_lossy(&out.stderr);
    let last = stderr.lines().last().expect("summary");
    assert!(last.starts_with("summary: lines="), "{last}");
    assert!(last.contains(" gnss_accepted="), "{last}");

    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&gj).expect("geojson")).expect("json");
    assert_eq!(v["type"], "FeatureCollection");
    let feats = v["features"].as_array().expect("features");
    assert!(!feats.is_empty());
    assert_eq!(feats[0]["geometry"]["type"], "LineString");
    assert!(feats[0]["properties"]["mode"].is_string());

    let st = bin()
        .arg("replay")
        .arg(&log)
        .args(["--method", "hold", "--every", "5", "--out"])
        .arg(&gpx)
        .output()
        .expect("run replay");
    assert!(st.status.success());
    let g = std::fs::read_to_string(&gpx).expect("gpx");
    assert!(g.starts_with("<?xml") && g.contains("<trkseg>") && g.contains("<trkpt lat="));
}

#[test]
fn replay_is_deterministic() {
    let log = simulated_log("determinism.log");
    let run = || {
        bin()
            .arg("replay")
            .arg(&log)
            .output()
            .expect("run replay")
            .stdout
    };
    assert_eq!(run(), run());
}

#[test]
fn replay_bad_arguments_exit_2() {
    for args in [
        vec!["replay", "x.log", "--every", "0"],
        vec!["replay", "x.log", "--method", "kalman"],
        vec!["replay", "x.log", "--out", "track.kml"],
        vec!["replay", "x.log", "--mount", "x=q"],
    ] {
        let out = bin().args(&args).output().expect("run");
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert!(!String::from_utf8_lossy(&out.stderr).contains("panicked"));
    }
    let out = bin()
        .args(["replay", "/nonexistent/log"])
        .output()
        .expect("run");
    assert_eq!(out.status.code(), Some(1));
}
