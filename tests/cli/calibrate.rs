//! `deadreckon calibrate` and `heading --cal` on a synthetic drive in the crate's own log
//! format, and (opt-in) on the real hand-rotated magnetometer file in DR_DATA.

use std::path::PathBuf;
use std::process::{Command, Output};

fn run(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_deadreckon"))
        .args(args)
        .output()
        .expect("the binary runs")
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("deadreckon-cal-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

/// Munich's field in mid-2026 (WMM2025, 48.137 N 11.575 E): horizontal and down, µT.
const H_UT: f64 = 21.08;
const Z_UT: f64 = 44.02;
/// The compass is mounted turned so that it reads 3° low: the deviation curve finds A = +3°.
const MOUNT_YAW_DEG: f64 = -3.0;

/// Raw body-frame reading of a level vehicle at `heading_deg` (magnetic), through the
/// vehicle's iron: raw = D·m + h, D symmetric with a 25 % scale difference at 20°.
fn raw(heading_deg: f64) -> [f64; 3] {
    let psi = (heading_deg + MOUNT_YAW_DEG).to_radians();
    let m = [H_UT * psi.cos(), -H_UT * psi.sin(), Z_UT];
    let (s, c) = 20f64.to_radians().sin_cos();
    // D = R diag(1.25, 1.0) Rᵀ in x–y
    let (a, b) = (1.25, 1.0);
    let d = [
        [a * c * c + b * s * s, (a - b) * s * c],
        [(a - b) * s * c, a * s * s + b * c * c],
    ];
    [
        d[0][0] * m[0] + d[0][1] * m[1] + 35.0,
        d[1][0] * m[0] + d[1][1] * m[1] - 20.0,
        m[2] + 8.0,
    ]
}

/// A drive: 16 straight legs of 20 s at 12 m/s, each followed by a 5 s turn of 22.5°,
/// magnetometer at 10 Hz, fixes at 1 Hz with GNSS course (true = magnetic + declination).
fn synthetic_log(declination_deg: f64) -> String {
    let mut s = String::from("# synthetic calibration drive\n");
    let mut t = 0.0;
    let mut heading = 0.0f64;
    for _leg in 0..16 {
        for phase in 0..2 {
            let (dur, rate) = if phase == 0 {
                (20.0, 0.0)
            } else {
                (5.0, 22.5 / 5.0)
            };
            let steps = (dur * 10.0) as usize;
            for k in 0..steps {
                let ts: f64 = t + k as f64 * 0.1;
                let h = heading + rate * (k as f64 * 0.1);
                let r = raw(h);
                s.push_str(&format!("{ts:.1},MAG,{},{},{}\n", r[0], r[1], r[2]));
                if k % 10 == 0 {
                    let course = (h + declination_deg).rem_euclid(360.0);
                    let sec = ts as u64;
                    s.push_str(&format!(
                        "{ts:.1},FIX,2026-06-01T10:{:02}:{:02}Z,48.137,11.575,520,3,12,{course}\n",
                        sec / 60,
                        sec % 60
                    ));
                }
            }
            t += dur;
            heading += rate * dur;
        }
    }
    s
}

fn json_of(out: &Output) -> serde_json::Value {
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("JSON")
}

#[test]
fn calibrate_a_synthetic_drive_and_use_it() {
    // the model's declination there and then
    let d = json_of(&run(&[
        "declination",
        "--lat",
        "48.137",
        "--lon",
        "11.575",
        "--date",
        "2026-06-01",
        "--json",
    ]));
    let decl = d["declination_deg"].as_f64().unwrap();
    let log = tmp("drive.log");
    std::fs::write(&log, synthetic_log(decl)).unwrap();
    let cal = tmp("cal.json");
    let svg = tmp("cal.svg");
    let out = run(&[
        "calibrate",
        log.to_str().unwrap(),
        "--lat",
        "48.137",
        "--lon",
        "11.575",
        "--date",
        "2026-06-01",
        "--out",
        cal.to_str().unwrap(),
        "--plot",
        svg.to_str().unwrap(),
        "--json",
    ]);
    let v = json_of(&out);
    for k in [
        "method",
        "hard_iron",
        "soft_iron",
        "residual_before_pct",
        "residual_after_pct",
        "samples",
        "coverage_8",
    ] {
        assert!(v.get(k).is_some(), "missing {k}");
    }
    assert_eq!(v["method"], "ellipse");
    assert_eq!(v["coverage_8"], 8);
    assert_eq!(v["samples"], 16 * 250);
    assert_eq!(v["hard_iron"].as_array().unwrap().len(), 3);
    assert_eq!(v["soft_iron"].as_array().unwrap().len(), 3);
    assert!((v["hard_iron"][0].as_f64().unwrap() - 35.0).abs() < 0.05);
    assert!((v["hard_iron"][1].as_f64().unwrap() + 20.0).abs() < 0.05);
    assert!(v["residual_after_pct"].as_f64().unwrap() < 0.01);
    assert!(v["residual_before_pct"].as_f64().unwrap() > 10.0);
    // the deviation curve finds the 3° mounting yaw
    let dev = &v["deviation"];
    assert!((dev["a_deg"].as_f64().unwrap() - 3.0).abs() < 0.05, "{dev}");
    assert!(dev["rms_after_deg"].as_f64().unwrap() < 0.05);
    assert!(dev["rms_before_deg"].as_f64().unwrap() > 2.9);
    // the file on disk is the same content, and the plot was written
    let file: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&cal).unwrap()).unwrap();
    assert_eq!(file, v);
    assert!(std::fs::read_to_string(&svg).unwrap().starts_with("<svg"));

    // heading --cal: a raw reading at 100° magnetic comes out at 100°, true 100 + D
    let r = raw(100.0);
    let m = format!("{},{},{}", r[0], r[1], r[2]);
    let h = json_of(&run(&[
        "heading",
        "--mag",
        &m,
        "--accel",
        "0,0,-9.81",
        "--cal",
        cal.to_str().unwrap(),
        "--declination",
        &decl.to_string(),
        "--json",
    ]));
    let mh = h["magnetic_heading_deg"].as_f64().unwrap();
    assert!((mh - 100.0).abs() < 0.05, "{mh}");
    assert_eq!(h["flags"], serde_json::json!([]));
    // without the calibration the same reading is far off
    let raw_h = json_of(&run(&["heading", "--mag", &m, "--json"]));
    assert!((raw_h["magnetic_heading_deg"].as_f64().unwrap() - 100.0).abs() > 10.0);

    // min/max carries the paper's figures
    let mm = json_of(&run(&[
        "calibrate",
        log.to_str().unwrap(),
        "--method",
        "minmax",
        "--json",
    ]));
    assert_eq!(mm["method"], "minmax");
    for k in ["xsf", "ysf", "xoff", "yoff"] {
        assert!(mm["paper"][k].as_f64().is_some(), "paper.{k}");
    }
    let text = run(&["calibrate", log.to_str().unwrap()]);
    assert!(text.status.success());
    assert!(String::from_utf8_lossy(&text.stdout).contains("deviation:"));
}

/// A level drive without a place: the z offset is unobserved, and `calibrate` says so and
/// what it costs at 10° of tilt; with a place the model gives it and nothing is said.
#[test]
fn calibrate_warns_when_the_z_offset_is_unobserved() {
    let log = tmp("level.log");
    std::fs::write(&log, synthetic_log(0.0)).unwrap();
    let out = run(&["calibrate", log.to_str().unwrap()]);
    assert!(out.status.success());
    let err = String::from_utf8_lossy(&out.stderr);
    let line = err
        .lines()
        .find(|l| l.starts_with("warning: the z offset is unobserved"))
        .unwrap_or_else(|| panic!("no warning in {err:?}"));
    assert!(
        line.contains("at 10° tilt") && line.contains("--lat/--lon"),
        "{line}"
    );
    // the per-unit cost: the fit's horizontal field is 1 input unit per unit of its radius
    let per_unit: f64 = line
        .split("turns the heading by up to ")
        .nth(1)
        .and_then(|r| r.split('°').next())
        .and_then(|v| v.parse().ok())
        .unwrap_or_else(|| panic!("no cost in {line}"));
    assert!(per_unit > 0.0 && per_unit < 10.0, "{line}");
    let placed = run(&[
        "calibrate",
        log.to_str().unwrap(),
        "--lat",
        "48.137",
        "--lon",
        "11.575",
        "--date",
        "2026-06-01",
    ]);
    assert!(placed.status.success());
    assert!(
        !String::from_utf8_lossy(&placed.stderr).contains("warning:"),
        "{}",
        String::from_utf8_lossy(&placed.stderr)
    );
}

#[test]
fn calibrate_bad_input_is_a_clear_error() {
    let empty = tmp("empty.log");
    std::fs::write(&empty, "# nothing\n").unwrap();
    let out = run(&["calibrate", empty.to_str().unwrap()]);
    assert_eq!(out.status.code(), Some(2));
    assert_eq!(String::from_utf8_lossy(&out.stderr).lines().count(), 1);
    // one heading only
    let one = tmp("one.log");
    let mut s = String::new();
    for i in 0..100 {
        let r = raw(40.0 + (i % 3) as f64 * 0.01);
        s.push_str(&format!("{}.0,MAG,{},{},{}\n", i, r[0], r[1], r[2]));
    }
    std::fs::write(&one, s).unwrap();
    let out = run(&["calibrate", one.to_str().unwrap(), "--method", "ellipse"]);
    assert_eq!(
        out.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&out.stdout)
    );
    assert!(!String::from_utf8_lossy(&out.stderr).contains("panicked"));
    let out = run(&["calibrate", "/nonexistent/file.log"]);
    assert_eq!(out.status.code(), Some(1));
    let out = run(&["calibrate", one.to_str().unwrap(), "--method", "nonsense"]);
    assert_eq!(out.status.code(), Some(2));
    let out = run(&[
        "heading",
        "--mag",
        "1,2,3",
        "--cal",
        empty.to_str().unwrap(),
    ]);
    assert_eq!(out.status.code(), Some(2));
}

/// The hand-rotated magnetometer (347 samples): the spread of |B| after the fit is at least
/// 5× smaller than before.
#[test]
#[ignore = "needs DR_DATA (../shared/data)"]
fn real_magcal_spread_shrinks_at_least_5x() {
    let f = common::real::data().join("real/magcal/ellipsoid_fit_python_mag_out.txt");
    let v = json_of(&run(&["calibrate", f.to_str().unwrap(), "--json"]));
    assert_eq!(v["samples"], 347);
    let before = v["report"]["residual_before_in"].as_f64().unwrap();
    let after = v["report"]["residual_after_in"].as_f64().unwrap();
    println!(
        "magcal: method {}, |B| spread {before:.2} -> {after:.2} counts ({:.1}x), {:.2} % -> {:.2} %",
        v["method"],
        before / after,
        v["residual_before_pct"],
        v["residual_after_pct"]
    );
    assert!(before / after >= 5.0, "{before} -> {after}");
}
