//! The health checks on the real logs (opt-in: needs `../shared/data`, folder from
//! `DR_DATA`): on recordings of working sensors they must stay quiet. Every real log with
//! sensor streams goes through the pipeline; the health counters must be a negligible share
//! of the samples (at most 0.5 % of the records each), so that a check that fires on healthy
//! data shows up here. The counts are printed (`--nocapture`).
//!
//! One true positive is expected: in cloudpose's SensorLog CSV the `motionMagneticField*`
//! columns (the reader's SensorLog preset) are 0, 0, 0 in every row (calibration accuracy
//! −1: CoreMotion never delivered a calibrated field), so the magnetometer stream is stuck
//! from its 100th sample on. Before the health checks these samples were dropped as
//! `no_heading` (zero field), now as `stuck`; the raw `locationHeadingX/Y/Z(µT)` columns of
//! that file do move.
//!
//! And one more: the GENIVI Munich NMEA log (2009 receiver) holds its position while the
//! speed over ground already reads 3–9 m/s (static navigation: the position is pinned below
//! a speed threshold, then jumps 5–8 m), 30 times in 1 865 epochs; those held positions are
//! dropped as `stale_fix`, which is right: they are metres behind. Allowed here: up to 3 %
//! of that log's epochs.

use std::path::PathBuf;

use deadreckon::log::ReadOptions;
use deadreckon::pipeline::{Pipeline, PipelineConfig};

use common::real::{data, merged_records};

#[test]
#[ignore = "needs ../shared/data (DR_DATA)"]
fn health_checks_stay_quiet_on_real_logs() {
    let d = data().join("real");
    let px = d.join("pixel6a_sensorlogger/20230806_144805");
    let logs: Vec<(&str, Vec<PathBuf>)> = vec![
        (
            "pixel6a",
            ["gps.csv", "magnetometer.csv", "imu.csv"]
                .iter()
                .map(|f| px.join(f))
                .collect(),
        ),
        (
            "cloudpose phone",
            vec![d.join("cloudpose/dataset1_phone.csv")],
        ),
        (
            "gnsslogger all sensors",
            vec![d.join("android_gnsslogger/android__measurements__all_sensors.txt")],
        ),
        (
            "gnsslogger pixel6",
            vec![d.join("android_gnsslogger/android__measurements__pixel6.txt")],
        ),
        ("genivi nmea", vec![d.join("genivi/munich-gps.nmea")]),
        (
            "pixel6 nmea",
            vec![d.join("android_gnsslogger/android__nmea__pixel6.nmea")],
        ),
    ];
    for (name, files) in logs {
        let recs = merged_records(&files, &ReadOptions::default());
        let mut p = Pipeline::new(PipelineConfig::default()).unwrap();
        for r in &recs {
            let _ = p.push(r);
        }
        let s = *p.stats();
        println!(
            "{name}: records {} stuck {} saturated {} stale_fix {} speed_disagrees_gnss {} invalid {}",
            s.records, s.stuck, s.saturated, s.stale_fix, s.speed_disagrees_gnss, s.invalid_sensor
        );
        assert_eq!(s.records, recs.len() as u64);
        let limit = (s.records / 200).max(5);
        let stuck = if name == "cloudpose phone" {
            assert_eq!(p.health().mag.status, deadreckon::pipeline::Status::Stuck);
            assert_eq!(p.health().mag.episodes, 1);
            0
        } else {
            s.stuck
        };
        let stale = if name == "genivi nmea" {
            assert!(s.stale_fix * 100 <= 3 * s.records, "{s:?}");
            0
        } else {
            s.stale_fix
        };
        for (what, n) in [
            ("stuck", stuck),
            ("saturated", s.saturated),
            ("stale_fix", stale),
            ("speed_disagrees_gnss", s.speed_disagrees_gnss),
        ] {
            assert!(n <= limit, "{name}: {what} = {n} of {} records", s.records);
        }
    }
}
