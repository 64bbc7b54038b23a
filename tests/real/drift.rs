//! The drift benchmark on a real log with injected outages (opt-in: needs `../shared/data`,
//! folder from `DR_DATA`). Scored against the withheld fixes, as the log has no truth.

use deadreckon::drift::report;
use deadreckon::filter::METHODS;
use deadreckon::log::{ReadOptions, Record, read_all};
use deadreckon::pipeline::PipelineConfig;

use common::real::{data, drift_30_60};

#[test]
#[ignore]
fn pixel6a_drive_with_injected_outages() {
    let dir = data().join("real/pixel6a_sensorlogger/20230806_144805");
    let mut records: Vec<Record> = Vec::new();
    for f in ["gps.csv", "magnetometer.csv", "imu.csv"] {
        let file = std::fs::File::open(dir.join(f)).unwrap();
        let (r, _) = read_all(std::io::BufReader::new(file), &ReadOptions::default()).unwrap();
        records.extend(r);
    }
    records.sort_by(|a, b| a.t_s().total_cmp(&b.t_s()));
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
    let file = std::fs::File::open(data().join("real/cloudpose/dataset1_phone.csv")).unwrap();
    let (records, _) = read_all(std::io::BufReader::new(file), &ReadOptions::default()).unwrap();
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
