//! Every real input we have goes through `deadreckon replay` end to end (issue 7): each of
//! gpsd's 154 regression captures (NMEA and binary protocols) and every real log in
//! `../shared/data`, with each method. The run must end by itself, with exit status 0 (read
//! to the end) or 1 (a file the reader refuses as a whole, such as a CSV whose header it
//! cannot map), never a panic, and print its summary line.
//!
//! Opt-in (`cargo test -- --ignored`): needs `GPSD_LOGS` (see `tests/real/gpsd.rs`) and `DR_DATA`.

use std::path::{Path, PathBuf};
use std::process::Command;

use common::real::gpsd_daemon_dir;

/// Replays `input` with `method`; panics with the evidence unless it ended cleanly.
fn replay_ok(input: &Path, method: &str) {
    let out = Command::new(env!("CARGO_BIN_EXE_deadreckon"))
        .arg("replay")
        .arg(input)
        .args(["--method", method, "--every", "5"])
        .output()
        .expect("run deadreckon");
    let stderr = String::from_utf8_lossy(&out.stderr);
    let code = out.status.code();
    assert!(
        matches!(code, Some(0) | Some(1)) && !stderr.contains("panicked"),
        "{} --method {method}: exit {code:?}\n{stderr}",
        input.display()
    );
    if code == Some(0) {
        let last = stderr.lines().last().unwrap_or("");
        assert!(
            last.starts_with("summary: lines="),
            "{}: last stderr line {last:?}",
            input.display()
        );
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(stdout.starts_with("time,lat,lon,"), "{}", input.display());
        for line in stdout.lines().skip(1) {
            assert!(
                !line.contains("NaN") && !line.contains("inf"),
                "{}: {line}",
                input.display()
            );
        }
    }
}

#[test]
#[ignore = "needs GPSD_LOGS: cargo test -- --ignored"]
fn every_gpsd_capture_replays_without_a_panic() {
    let dir = gpsd_daemon_dir().expect("set GPSD_LOGS to gpsd's logs (tests/real/gpsd.rs)");
    let mut logs: Vec<PathBuf> = std::fs::read_dir(&dir)
        .expect("GPSD_LOGS readable")
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e == "log"))
        .collect();
    logs.sort();
    assert!(
        logs.len() >= 150,
        "{} logs in {}",
        logs.len(),
        dir.display()
    );
    for log in &logs {
        replay_ok(log, "fusion");
    }
}

#[test]
#[ignore = "needs DR_DATA: cargo test -- --ignored"]
fn every_real_log_replays_without_a_panic() {
    let real = common::real::data().join("real");
    let mut inputs: Vec<PathBuf> = Vec::new();
    for group in std::fs::read_dir(&real).expect("DR_DATA/real readable") {
        let group = group.expect("entry").path();
        for e in std::fs::read_dir(&group).expect("readable") {
            let p = e.expect("entry").path();
            if p.is_dir() || p.extension().is_some_and(|x| x != "md") {
                inputs.push(p);
            }
        }
    }
    inputs.sort();
    assert!(inputs.len() >= 15, "{} inputs", inputs.len());
    for input in &inputs {
        for method in ["fusion", "paper", "cv", "hold"] {
            replay_ok(input, method);
        }
    }
}
