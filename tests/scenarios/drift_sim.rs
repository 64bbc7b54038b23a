//! End to end on a short simulated drive: simulator → pipeline → every method → metrics.
//! Checks relations that must hold on any honest drive, not tuned figures.

use deadreckon::compass::CompassConfig;
use deadreckon::drift::{self, DriftConfig, report};
use deadreckon::filter::Method;
use deadreckon::log::Record;
use deadreckon::pipeline::PipelineConfig;
use deadreckon::sim::{Scenario, SimConfig, simulate};

/// A 15-minute city drive and the benchmark's settings for it (its compass calibrated).
fn drive(seed: u64, outages_s: Vec<f64>) -> (Vec<Record>, DriftConfig) {
    let cfg = SimConfig {
        duration_s: 900.0,
        ..SimConfig::default()
    };
    let d = simulate(Scenario::City, &cfg, seed).unwrap();
    let cfg = DriftConfig {
        outages_s,
        pipeline: PipelineConfig {
            compass: CompassConfig {
                iron: d.exact_iron_correction(),
                ..CompassConfig::default()
            },
            ..PipelineConfig::default()
        },
        ..DriftConfig::default()
    };
    (d.records, cfg)
}

#[test]
fn city_drive_ranks_the_methods_and_reports_every_key() {
    let (records, cfg) = drive(3, vec![30.0, 60.0]);
    assert!(records.iter().any(|r| matches!(r, Record::Mag { .. })));
    let r = drift::run(&records, &Method::ALL, &cfg, &mut |_, _| {}).unwrap();
    assert!(r.outage_count() >= 6, "{}", r.outage_count());
    for l in [30.0, 60.0] {
        let s = |m: &str| report::summary_of(&r, m, l).unwrap().clone();
        let (hold, paper, fusion) = (s("hold"), s("paper"), s("fusion"));
        // Holding the last fix is off by about the distance driven: d/S near 100 %.
        let h = hold.d_over_s_median_pct.unwrap();
        assert!((60.0..=105.0).contains(&h), "hold d/S {h}");
        // Any dead reckoning does far better than holding.
        assert!(paper.d_over_s_median_pct.unwrap() < 0.3 * h);
        assert!(fusion.d_over_s_median_pct.unwrap() < 0.3 * h);
        // Hold's radius is a bound on its error.
        assert!(hold.consistency.unwrap() > 0.95);
        assert!(fusion.count > 0 && fusion.count == paper.count);
    }
    let j = report::to_json(&r);
    for m in ["fusion", "paper", "cv", "hold"] {
        let s = &j["methods"][m]["60"];
        for k in [
            "count",
            "err_end_median_m",
            "err_end_max_m",
            "d_over_s_median_pct",
            "d_over_s_p95_pct",
            "cep50_m",
            "cep95_m",
            "err_at_s",
            "heading_err_rms_deg",
            "consistency",
        ] {
            assert!(s.get(k).is_some(), "{m} {k}");
        }
        assert!(s["err_at_s"].get("60").is_some() && s["err_at_s"].get("120").is_none());
    }
}

#[test]
fn the_benchmark_is_deterministic_for_a_seed() {
    let (records, cfg) = drive(5, vec![30.0]);
    let a = drift::run(&records, &Method::ALL, &cfg, &mut |_, _| {}).unwrap();
    let b = drift::run(&records, &Method::ALL, &cfg, &mut |_, _| {}).unwrap();
    assert_eq!(report::to_json(&a), report::to_json(&b));
}
