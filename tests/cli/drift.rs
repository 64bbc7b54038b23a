//! `deadreckon simulate` and `deadreckon drift` end to end.

use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_deadreckon"))
}

fn tmp(name: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("deadreckon-drift-{}", std::process::id()));
    std::fs::create_dir_all(&dir).expect("temp dir");
    dir.join(name)
}

#[test]
fn simulate_writes_the_own_log_format_deterministically() {
    let run = || {
        bin()
            .args(["simulate", "hills", "--seed", "4", "--minutes", "1"])
            .output()
            .expect("run simulate")
    };
    let (a, b) = (run(), run());
    assert!(a.status.success());
    assert_eq!(a.stdout, b.stdout);
    let text = String::from_utf8(a.stdout).unwrap();
    for kind in [",FIX,", ",MAG,", ",ACC,", ",GYR,", ",SPD,", ",TRUTH,"] {
        assert!(text.lines().any(|l| l.contains(kind)), "{kind}");
    }
    // 60 s of TRUTH at 10 Hz, both ends included.
    assert_eq!(text.lines().filter(|l| l.contains(",TRUTH,")).count(), 601);
    let bad = bin().args(["simulate", "moon"]).output().unwrap();
    assert_eq!(bad.status.code(), Some(2));
    // One line naming every scenario.
    let msg = String::from_utf8_lossy(&bad.stderr);
    assert_eq!(msg.lines().count(), 1, "{msg}");
    for name in ["city", "highway", "hills", "tunnel", "canyon", "mixed"] {
        assert!(msg.contains(name), "{name}: {msg}");
    }
}

#[test]
fn drift_prints_the_table_and_writes_json_and_plots() {
    let json = tmp("drift.json");
    let svg = tmp("drift.svg");
    let out = bin()
        .args([
            "drift",
            "--scenario",
            "city",
            "--minutes",
            "10",
            "--outage",
            "30,60",
        ])
        .arg("--json")
        .arg(&json)
        .arg("--plot")
        .arg(&svg)
        .output()
        .expect("run drift");
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    assert!(text.contains("outage 30 s") && text.contains("outage 60 s"));
    for m in ["fusion", "paper", "cv", "hold"] {
        assert!(text.lines().any(|l| l.starts_with(m)), "{m}");
    }
    let v: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&json).unwrap()).unwrap();
    assert!(v["outages"].as_u64().unwrap() > 0);
    assert!(v["methods"]["fusion"]["60"]["d_over_s_median_pct"].is_number());
    let track = tmp("drift-track.svg");
    for p in [&svg, &track] {
        let s = std::fs::read_to_string(p).unwrap();
        assert!(
            s.starts_with("<svg") && s.contains("polyline"),
            "{}",
            p.display()
        );
    }
}

#[test]
fn a_drive_whose_calibration_cannot_be_fitted_runs_uncalibrated_with_a_warning() {
    // Highway seed 2: the ellipse fitted to the drive's own samples is not an ellipse.
    let out = bin()
        .args([
            "drift",
            "--scenario",
            "highway",
            "--seed",
            "2",
            "--minutes",
            "6",
            "--outage",
            "30",
            "--methods",
            "fusion",
        ])
        .output()
        .expect("run drift");
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(
        err.lines()
            .any(|l| l.starts_with("warning: seed 2:") && l.ends_with("runs uncalibrated")),
        "{err}"
    );
    // The drive is still benchmarked: an outage scored, with a finite end error.
    let text = String::from_utf8(out.stdout).unwrap();
    let row: Vec<&str> = text
        .lines()
        .find(|l| l.starts_with("fusion"))
        .unwrap_or_else(|| panic!("{text}"))
        .split_whitespace()
        .collect();
    assert!(row[1].parse::<u32>().unwrap() >= 1, "{text}");
    assert!(row[2].parse::<f64>().unwrap().is_finite(), "{text}");
}

#[test]
fn drift_replays_a_log_file() {
    let log = tmp("tunnel.log");
    assert!(
        bin()
            .args([
                "simulate",
                "tunnel",
                "--seed",
                "2",
                "--minutes",
                "8",
                "--out"
            ])
            .arg(&log)
            .status()
            .unwrap()
            .success()
    );
    let out = bin()
        .arg("drift")
        .arg(&log)
        .args(["--outage", "30", "--methods", "paper,hold"])
        .output()
        .unwrap();
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    // The log carries TRUTH records: scored against them.
    assert!(text.contains("errors against truth"), "{text}");
    assert!(!text.lines().any(|l| l.starts_with("fusion")));
}

#[test]
fn drift_rejects_bad_arguments_clearly() {
    for args in [
        vec!["drift", "--outage", "abc"],
        vec!["drift", "--every", "0"],
        vec!["drift", "--methods", "kalman"],
        vec!["drift", "--minutes", "-3"],
    ] {
        let out = bin().args(&args).output().unwrap();
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        assert_eq!(
            String::from_utf8_lossy(&out.stderr).lines().count(),
            1,
            "{args:?}"
        );
    }
    let out = bin().args(["drift", "/no/such/log"]).output().unwrap();
    assert_eq!(out.status.code(), Some(1));
}

#[test]
fn several_logs_are_pooled_and_the_json_carries_their_own_gaps() {
    // Two simulated tunnel drives: each has a tunnel (a gap in the fixes) and truth.
    let logs: Vec<PathBuf> = [5, 6]
        .iter()
        .map(|seed| {
            let p = tmp(&format!("tunnel-{seed}.log"));
            let ok = bin()
                .args(["simulate", "tunnel", "--minutes", "6", "--seed"])
                .arg(seed.to_string())
                .arg("--out")
                .arg(&p)
                .status()
                .unwrap();
            assert!(ok.success());
            p
        })
        .collect();
    let json = tmp("pooled.json");
    let run = |files: &[PathBuf], json: &PathBuf| {
        let out = bin()
            .arg("drift")
            .args(files)
            .args(["--outage", "30", "--methods", "fusion,cv", "--json"])
            .arg(json)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stderr)
        );
        let table = String::from_utf8(out.stdout).unwrap();
        let j: serde_json::Value =
            serde_json::from_str(&std::fs::read_to_string(json).unwrap()).unwrap();
        (table, j)
    };
    let (table, pooled) = run(&logs, &json);
    assert!(table.starts_with("# 2 logs pooled:"), "{table}");
    let one = tmp("one.json");
    let (_, a) = run(&logs[..1], &one);
    let (_, b) = run(&logs[1..], &one);
    let n = |j: &serde_json::Value| j["outages"].as_u64().unwrap();
    assert_eq!(n(&pooled), n(&a) + n(&b));
    // Each drive's tunnel, scored against its truth, pooled too.
    let nat = |j: &serde_json::Value| j["natural_outages"].as_u64().unwrap();
    assert!(nat(&a) >= 1 && nat(&b) >= 1);
    assert_eq!(nat(&pooled), nat(&a) + nat(&b));
    let fusion = pooled["natural"]["fusion"].as_object().unwrap();
    let (_, s) = fusion.iter().next().unwrap();
    assert_eq!(s["count"].as_u64(), Some(nat(&pooled)));
}
