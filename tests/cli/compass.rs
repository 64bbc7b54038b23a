//! The `heading` and `declination` commands, run as a user runs them.

use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_deadreckon"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn json(args: &[&str]) -> serde_json::Value {
    let out = run(args);
    assert!(
        out.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).expect("utf-8");
    assert_eq!(
        text.lines().count(),
        1,
        "one JSON object on one line: {text}"
    );
    serde_json::from_str(&text).expect("valid JSON")
}

fn keys(v: &serde_json::Value) -> Vec<String> {
    let mut k: Vec<String> = v.as_object().expect("an object").keys().cloned().collect();
    k.sort();
    k
}

fn assert_usage_error(args: &[&str]) {
    let out = run(args);
    assert_eq!(out.status.code(), Some(2), "{args:?}");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(err.lines().count(), 1, "{args:?}: one line, got {err:?}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(out.stdout.is_empty());
}

#[test]
fn heading_json_has_exactly_the_issue_keys() {
    // level, facing east; declination +2
    let v = json(&[
        "heading",
        "--mag",
        "0,-20,40",
        "--accel",
        "0,0,-9.81",
        "--declination",
        "2",
        "--json",
    ]);
    assert_eq!(
        keys(&v),
        [
            "declination_deg",
            "flags",
            "magnetic_heading_deg",
            "pitch_deg",
            "point8",
            "roll_deg",
            "true_heading_deg"
        ]
    );
    assert!((v["magnetic_heading_deg"].as_f64().unwrap() - 90.0).abs() < 1e-9);
    assert!((v["true_heading_deg"].as_f64().unwrap() - 92.0).abs() < 1e-9);
    assert_eq!(v["point8"], "E");
    assert_eq!(v["declination_deg"], 2.0);
    assert_eq!(v["flags"], serde_json::json!([]));
}

#[test]
fn heading_with_leading_minus_and_no_declination() {
    // x < 0, y > 0: heading 180 − atan(y/x) = 198.43°
    let v = json(&["heading", "--mag", "-3,1,2", "--json"]);
    let h = v["magnetic_heading_deg"].as_f64().unwrap();
    assert!(
        (h - (180.0 + (1.0f64 / 3.0).atan().to_degrees())).abs() < 1e-9,
        "{h}"
    );
    assert!(v["true_heading_deg"].is_null());
    assert!(v["declination_deg"].is_null());
    assert_eq!(v["point8"], "S");
    // no --accel: level assumed and said so
    assert_eq!(v["flags"], serde_json::json!(["tilt_unreliable"]));
}

#[test]
fn heading_tilted_with_wmm_declination() {
    // nose up 10°, heading 45° magnetic, a 20/40 µT field: body vector from the conventions
    let (p, y) = (10f64.to_radians(), 45f64.to_radians());
    let (n, d) = (20.0, 40.0);
    let a = [n * y.cos(), -n * y.sin(), d];
    let mag = [
        p.cos() * a[0] - p.sin() * a[2],
        a[1],
        p.sin() * a[0] + p.cos() * a[2],
    ];
    let acc = [9.80665 * p.sin(), 0.0, -9.80665 * p.cos()];
    let m = format!("{},{},{}", mag[0], mag[1], mag[2]);
    let f = format!("{},{},{}", acc[0], acc[1], acc[2]);
    let v = json(&[
        "heading",
        "--mag",
        &m,
        "--accel",
        &f,
        "--lat",
        "48.1",
        "--lon",
        "11.6",
        "--date",
        "2026-06-01",
        "--json",
    ]);
    let mh = v["magnetic_heading_deg"].as_f64().unwrap();
    assert!((mh - 45.0).abs() < 1e-9, "{mh}");
    assert!((v["pitch_deg"].as_f64().unwrap() - 10.0).abs() < 1e-9);
    let decl = v["declination_deg"].as_f64().unwrap();
    let th = v["true_heading_deg"].as_f64().unwrap();
    assert!((th - (45.0 + decl)).abs() < 1e-9);
    assert!(decl > 3.0 && decl < 6.0, "{decl}");
    assert_eq!(v["point8"], "NE");
}

#[test]
fn heading_text_output() {
    let out = run(&[
        "heading",
        "--mag",
        "20,0,40",
        "--accel",
        "0,0,-9.81",
        "--declination",
        "-3.5",
    ]);
    assert!(out.status.success());
    let t = String::from_utf8_lossy(&out.stdout);
    assert!(t.contains("magnetic heading: 0.0°"), "{t}");
    assert!(t.contains("true heading:     356.5°"), "{t}");
    assert!(t.contains("8-point:          N"), "{t}");
}

#[test]
fn declination_json_keys_and_values() {
    // NOAA WMM2025 test point: 2025.0, 0 km, lat 0, lon 120
    let v = json(&[
        "declination",
        "--lat",
        "0",
        "--lon",
        "120",
        "--date",
        "2025-01-01",
        "--json",
    ]);
    assert_eq!(
        keys(&v),
        [
            "declination_deg",
            "declination_sigma_deg",
            "down_nt",
            "east_nt",
            "horizontal_nt",
            "inclination_deg",
            "model",
            "north_nt",
            "total_nt"
        ]
    );
    assert!((v["declination_deg"].as_f64().unwrap() + 0.16).abs() < 0.01);
    assert!((v["inclination_deg"].as_f64().unwrap() + 14.93).abs() < 0.01);
    assert!((v["north_nt"].as_f64().unwrap() - 39677.8).abs() < 1.0);
    assert!((v["down_nt"].as_f64().unwrap() + 10580.2).abs() < 1.0);
    assert_eq!(v["model"], "WMM2025");
    // southern hemisphere, western longitude, height given
    let v = json(&[
        "declination",
        "--lat",
        "-80",
        "--lon",
        "-120",
        "--alt-m",
        "100000",
        "--date",
        "2025-01-01",
        "--json",
    ]);
    assert!((v["declination_deg"].as_f64().unwrap() - 68.21).abs() < 0.01);
}

#[test]
fn declination_defaults_to_today() {
    let out = run(&["declination", "--lat", "45", "--lon", "7"]);
    // today is inside the bundled models until 2029-12-31
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(String::from_utf8_lossy(&out.stdout).contains("declination:"));
}

#[test]
fn bad_arguments_exit_2_with_one_line() {
    assert_usage_error(&["heading"]);
    assert_usage_error(&["heading", "--mag"]);
    assert_usage_error(&["heading", "--mag", "1,2"]);
    assert_usage_error(&["heading", "--mag", "a,b,c"]);
    assert_usage_error(&["heading", "--mag", "1,2,nan"]);
    assert_usage_error(&["heading", "--mag", "1,2,3", "--accel", "0,0"]);
    assert_usage_error(&["heading", "--mag", "1,2,3", "--lat", "45"]);
    assert_usage_error(&["heading", "--mag", "1,2,3", "--lat", "91", "--lon", "0"]);
    assert_usage_error(&[
        "heading",
        "--mag",
        "1,2,3",
        "--declination",
        "2",
        "--lat",
        "1",
        "--lon",
        "2",
    ]);
    assert_usage_error(&[
        "heading",
        "--mag",
        "1,2,3",
        "--lat",
        "1",
        "--lon",
        "2",
        "--date",
        "2019-12-31",
    ]);
    assert_usage_error(&["declination", "--lat", "91", "--lon", "0"]);
    assert_usage_error(&["declination", "--lat", "x", "--lon", "0"]);
    assert_usage_error(&["declination", "--lon", "0"]);
    assert_usage_error(&[
        "declination",
        "--lat",
        "10",
        "--lon",
        "0",
        "--date",
        "2031-01-01",
    ]);
    assert_usage_error(&[
        "declination",
        "--lat",
        "10",
        "--lon",
        "0",
        "--date",
        "2026-13-01",
    ]);
    assert_usage_error(&["declination", "--lat", "10", "--lon", "0", "--alt-m", "1e9"]);
}
