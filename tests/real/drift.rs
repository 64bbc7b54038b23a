//! The drift benchmark on a real log with injected outages (opt-in: needs `../shared/data`,
//! folder from `DR_DATA`). Scored against the withheld fixes, as the log has no truth.

use deadreckon::drift::report;
use deadreckon::filter::METHODS;
use deadreckon::filter::Method;
use deadreckon::log::{ReadOptions, Record};
use deadreckon::pipeline::PipelineConfig;

use common::real::{data, drift_30_60, drift_30_60_with, merged_records, read_records};

/// The Pixel 6a drive's GNSS, magnetometer and IMU files, merged in time order.
fn pixel6a_records() -> Vec<Record> {
    let dir = data().join("real/pixel6a_sensorlogger/20230806_144805");
    let files = ["gps.csv", "magnetometer.csv", "imu.csv"].map(|f| dir.join(f));
    merged_records(&files, &ReadOptions::default())
}

/// The cloudpose phone log's records.
fn cloudpose_records() -> Vec<Record> {
    read_records(
        &data().join("real/cloudpose/dataset1_phone.csv"),
        &ReadOptions::default(),
    )
}

/// GENIVI's Munich drive: NMEA alone.
fn genivi_records() -> Vec<Record> {
    read_records(
        &data().join("real/genivi/munich-gps.nmea"),
        &ReadOptions::default(),
    )
}

#[test]
#[ignore]
fn pixel6a_drive_with_injected_outages() {
    let records = pixel6a_records();
    let r = drift_30_60(&records, &PipelineConfig::default());
    // 8 516 s of driving holds dozens of windows per length.
    assert!(r.windows.iter().all(|w| w.windows.len() >= 20));
    for l in [30.0, 60.0] {
        let hold = report::summary_of(&r, "hold", l).unwrap();
        let cv = report::summary_of(&r, "cv", l).unwrap();
        // Holding the last fix: the end error is the straight-line distance driven, which
        // cannot exceed the path (d/S ≤ 100 % up to fix noise).
        let h = hold.d_over_s_median_pct.unwrap();
        assert!((80.0..=101.0).contains(&h), "hold {h}");
        // Constant velocity beats holding on a car drive.
        assert!(cv.d_over_s_median_pct.unwrap() < h);
    }
}

#[test]
#[ignore]
fn cloudpose_phone_with_injected_outages() {
    let records = cloudpose_records();
    // Its fixes come about a second behind the row times: the reorder window fuses them at
    // their own time.
    let r = drift_30_60(&records, &PipelineConfig::default());
    // 342 s of driving: one window of each length after the 180 s lead-in.
    assert!(r.windows.iter().all(|w| w.windows.len() == 1));
    for l in [30.0, 60.0] {
        for m in METHODS {
            assert_eq!(report::summary_of(&r, m, l).unwrap().count, 1, "{m} {l}");
        }
        let h = report::summary_of(&r, "hold", l)
            .unwrap()
            .d_over_s_median_pct
            .unwrap();
        assert!((80.0..=101.0).contains(&h), "hold {h}");
    }
}

/// The smoothed replay against the forward filter on the real logs with withheld fixes: the
/// mean error over each outage is at most half the forward one (issue 14's number for real
/// logs). Measured: Pixel 6a 0.28 (30 s, 71 outages) and 0.28 (60 s, 56), the smoothed
/// radius95 covering 92 % and 89 % of the outage epochs; cloudpose 0.12 and 0.19 (one
/// outage each); GENIVI's GNSS-only drive 0.47 (12) and 0.32 (9), covering 81 % and 92 %.
#[test]
#[ignore]
fn smoothing_halves_the_outage_error_on_the_real_logs() {
    let pipeline = PipelineConfig::default();
    for (name, records, min_cov) in [
        ("pixel6a", pixel6a_records(), Some(0.85)),
        ("cloudpose", cloudpose_records(), None),
        ("genivi", genivi_records(), Some(0.75)),
    ] {
        let r = drift_30_60_with(&records, &pipeline, &[Method::Fusion], true);
        for l in [30.0, 60.0] {
            let fwd = report::summary_of(&r, "fusion", l).unwrap();
            let smo = report::summary_of(&r, "smoothed", l).unwrap();
            assert!(smo.count >= 1 && smo.count == fwd.count, "{name} {l}");
            let ratio = smo.err_mean_m.unwrap() / fwd.err_mean_m.unwrap();
            assert!(ratio <= 0.5, "{name} {l} s: smoothed/forward {ratio:.2}");
            // With dozens of outages the smoothed radius95 means what it says (one outage,
            // as in cloudpose, says little either way).
            if let Some(min) = min_cov {
                let cov = smo.consistency.unwrap();
                assert!(
                    (min..=1.0).contains(&cov),
                    "{name} {l} s: coverage {cov:.3}"
                );
            }
        }
    }
}
