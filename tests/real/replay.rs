//! The real logs of `../shared/data` end to end (opt-in: `cargo test --release --test
//! real replay:: -- --ignored`, folder from `DR_DATA`, default `../shared/data`): each replays
//! through the pipeline and the fusion filter without a panic, with finite estimates on a
//! 1 s grid over (nearly) the whole drive, and with the drift benchmark's error at GNSS fixes
//! withheld for 30 s and 60 s inside budgets measured on these logs (figures and commands in
//! `docs/notes/reallogs.md`; each budget is the measured value with a margin).
//!
//! The GENIVI and cloudpose logs go through the converters of `deadreckon-tools` (the
//! library behind its `genivi_to_log` and `cloudpose_to_log`), so that the test runs exactly
//! what the tools run.

use std::path::PathBuf;

use deadreckon::DeadReckoner;
use deadreckon::drift::{DriftResult, report};
use deadreckon::filter::{Estimate, Fusion, FusionSettings, Navigator};
use deadreckon::log::{Mount, ReadOptions, Reader, Record, read_all};
use deadreckon::pipeline::{Grid, PipelineConfig};
use deadreckon::replay::Replay;

use common::real::{data, drift_30_60, merged_records};
use deadreckon_tools::{cloudpose, genivi};

fn real(p: &str) -> PathBuf {
    data().join("real").join(p)
}

/// Replays records through a fresh pipeline and fusion filter; the estimates on a 1 s grid
/// and the filter at the end.
fn replay(records: &[Record], cfg: &PipelineConfig) -> (Vec<Estimate>, Fusion) {
    let fusion = Fusion::new(FusionSettings::default()).unwrap();
    let dr = DeadReckoner::with_schedule(cfg.clone(), fusion, Grid::new(1.0).unwrap()).unwrap();
    let mut r = Replay::new(records.iter().cloned().map(Ok::<_, ()>), dr);
    let out = r.by_ref().map(|s| s.unwrap().estimate).collect();
    (out, r.dead_reckoner().navigator().clone())
}

fn check_estimates(est: &[Estimate], span_s: f64, what: &str) {
    // An estimate every second from the first accepted fixes to the end.
    assert!(
        est.len() as f64 >= 0.95 * span_s - 5.0,
        "{what}: {} estimates over {span_s:.0} s",
        est.len()
    );
    for e in est {
        for (name, v) in [
            ("lat", e.lat_deg),
            ("lon", e.lon_deg),
            ("heading", e.heading_deg),
            ("speed", e.speed_mps),
            ("sigma_e", e.sigma_e_m),
            ("sigma_n", e.sigma_n_m),
            ("radius95", e.radius95_m),
            ("since_fix", e.since_fix_s),
            ("dist_since_fix", e.dist_since_fix_m),
        ] {
            assert!(v.is_finite(), "{what}: {name} = {v} at t = {}", e.t_s);
        }
        assert!(
            (0.0..360.0).contains(&e.heading_deg),
            "{what}: heading {}",
            e.heading_deg
        );
        assert!(e.radius95_m > 0.0);
    }
}

/// (median d/S %, p95 d/S %) of a method at an outage length.
fn d_over_s(r: &DriftResult, method: &str, length_s: f64) -> (f64, f64) {
    let s = report::summary_of(r, method, length_s).unwrap();
    (s.d_over_s_median_pct.unwrap(), s.d_over_s_p95_pct.unwrap())
}

fn span(records: &[Record]) -> f64 {
    records.last().unwrap().t_s() - records.first().unwrap().t_s()
}

#[test]
#[ignore]
fn genivi_munich_converts_and_replays() {
    let f = std::fs::File::open(real("genivi/logfile-munich1.gvsl")).unwrap();
    let o = genivi::Options {
        date: chrono::NaiveDate::from_ymd_opt(2009, 4, 1).unwrap(),
        sigma_m: 11.0,
        reverse_code: None,
        with_course: false,
    };
    let (records, counts) = genivi::convert(std::io::BufReader::new(f), &o);
    // 19 115 speed and 19 111 gyro samples, 369 positions (10 GVGPSC lines have no heading).
    assert_eq!(counts.get("GVVEHSP").map(|c| c.0), Some(19_115));
    assert_eq!(counts.get("GVGYRO").map(|c| c.0), Some(19_111));
    let fixes = records
        .iter()
        .filter(|r| matches!(r, Record::Fix(_)))
        .count();
    assert_eq!(fixes, 369);
    assert!(records.windows(2).all(|w| w[0].t_s() <= w[1].t_s()));
    // What the converter writes, the crate's reader reads back unchanged.
    let mut text = Vec::new();
    for r in &records {
        deadreckon::log::write_record(&mut text, r).unwrap();
    }
    let (back, st) = read_all(&text[..], &ReadOptions::default()).unwrap();
    assert_eq!(st.rejected_total(), 0);
    assert_eq!(back.len(), records.len());

    let cfg = PipelineConfig::default();
    let (est, fusion) = replay(&records, &cfg);
    check_estimates(&est, span(&records), "genivi");
    let l = fusion.learned().unwrap();
    // CAN speed reads 2.6–3.2 % above GPS speed (measured 1.026–1.032).
    assert!(
        (1.01..1.06).contains(&l.speed_scale),
        "speed scale {}",
        l.speed_scale
    );

    let r = drift_30_60(&records, &cfg);
    // No compass, course dropped, 11 m fixes: the heading starts from the track of the fixes
    // (filter::fusion::track). Measured fusion 5.41 % (30 s, 2 windows) and 8.02 % (60 s, 1),
    // hold 98 %; before the track heading 214 % and 205 % (driven the wrong way).
    for (l, budget) in [(30.0, 12.0), (60.0, 15.0)] {
        let (hold, _) = d_over_s(&r, "hold", l);
        assert!((85.0..=105.0).contains(&hold), "hold {l} s: {hold}");
        let (fus, fus95) = d_over_s(&r, "fusion", l);
        assert!(fus.is_finite() && fus95.is_finite());
        assert!(fus < budget, "fusion {l} s: {fus} %");
        assert!(fus < 0.2 * hold, "fusion {fus} % vs hold {hold} %");
    }
}

#[test]
#[ignore]
fn cloudpose_merged_can_speed_and_phone_compass() {
    let (records, st) = cloudpose::merge(
        real("cloudpose/dataset1_phone.csv").to_str().unwrap(),
        real("cloudpose/dataset1_car.csv").to_str().unwrap(),
        false,
    )
    .unwrap();
    assert_eq!(st.phone_fixes, 343);
    assert!(st.spd > 4000);
    assert_eq!(st.offset_s, -5.0 * 3600.0);
    // The two GPS tracks agree at equal times: the clocks are one.
    let med = st.gps_dists_m[st.gps_dists_m.len() / 2];
    assert!(med < 8.0, "phone vs car GPS median {med} m");

    let cfg = PipelineConfig {
        yaw_from_gravity: true,
        ..PipelineConfig::default()
    };
    let (est, fusion) = replay(&records, &cfg);
    check_estimates(&est, span(&records), "cloudpose");
    let l = fusion.learned().unwrap();
    // The landscape mount: the phone's heading reads ~90° more than the course.
    assert!(l.heading_bias_known);
    assert!(
        (-95.0..-84.0).contains(&l.heading_bias_deg),
        "bias {}",
        l.heading_bias_deg
    );
    // CAN speed against GNSS speed (measured 0.993).
    assert!(
        (0.97..1.01).contains(&l.speed_scale),
        "speed scale {}",
        l.speed_scale
    );

    let r = drift_30_60(&records, &cfg);
    // 342 s hold one window of each length. Measured fusion 7.34 % (30 s), 6.67 % (60 s).
    for (l, budget) in [(30.0, 12.0), (60.0, 10.0)] {
        let (fus, _) = d_over_s(&r, "fusion", l);
        assert!(fus < budget, "fusion {l} s: {fus} %");
        let (cv, _) = d_over_s(&r, "cv", l);
        assert!(fus < 0.5 * cv, "fusion {fus} % vs cv {cv} %");
    }
}

#[test]
#[ignore]
fn cloudpose_phone_csv_streams_through_replay() {
    // The SensorLog CSV as it is, through the streaming reader (records in file order):
    // every fix is placed on the row's clock, so the filter initialises and keeps up.
    let f = std::fs::File::open(real("cloudpose/dataset1_phone.csv")).unwrap();
    let reader = Reader::new(std::io::BufReader::new(f), &ReadOptions::default());
    let records: Vec<Record> = reader.map(|r| r.unwrap()).collect();
    assert!(records.windows(2).all(|w| w[0].t_s() <= w[1].t_s()));
    for yaw_from_gravity in [false, true] {
        let cfg = PipelineConfig {
            yaw_from_gravity,
            ..PipelineConfig::default()
        };
        let (est, fusion) = replay(&records, &cfg);
        check_estimates(&est, span(&records), "cloudpose phone csv");
        assert!(fusion.counters().gnss.accepted > 250);
    }
}

#[test]
#[ignore]
fn pixel6a_with_the_mount_found_from_the_data() {
    let dir = real("pixel6a_sensorlogger/20230806_144805");
    let o = ReadOptions {
        mount: "x=-z,y=-x,z=y".parse::<Mount>().unwrap(),
        ..ReadOptions::default()
    };
    let files = ["gps.csv", "magnetometer.csv", "imu.csv"].map(|f| dir.join(f));
    let records = merged_records(&files, &o);
    let cfg = PipelineConfig::default();
    let (est, fusion) = replay(&records, &cfg);
    check_estimates(&est, span(&records), "pixel6a");
    let l = fusion.learned().unwrap();
    assert!(
        l.gyro_scale_error.abs() < 0.1,
        "gyro scale {}",
        l.gyro_scale_error
    );

    let r = drift_30_60(&records, &cfg);
    // Measured (71 and 56 windows): fusion median 6.64 % / p95 127.6 % at 30 s,
    // 8.94 % / 75.0 % at 60 s; cv 15.9 % and 20.4 %. The p95 comes from a few windows after
    // large position resets of the filter.
    for (l, med_budget, p95_budget) in [(30.0, 9.0, 160.0), (60.0, 12.0, 100.0)] {
        let (fus, fus95) = d_over_s(&r, "fusion", l);
        assert!(fus < med_budget, "fusion {l} s median {fus} %");
        assert!(fus95 < p95_budget, "fusion {l} s p95 {fus95} %");
        let (cv, _) = d_over_s(&r, "cv", l);
        assert!(fus < 0.7 * cv, "fusion {fus} % vs cv {cv} %");
    }
}
