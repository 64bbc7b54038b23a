//! End to end on a short simulated drive: simulator → pipeline → every method → metrics.
//! Checks relations that must hold on any honest drive, not tuned figures.

use deadreckon::compass::CompassConfig;
use deadreckon::drift::{self, DriftConfig, Method, report};
use deadreckon::filter::baseline::{ConstantVelocity, Hold, PaperDr};
use deadreckon::filter::{Fusion, FusionSettings, Input, Navigator};
use deadreckon::log::Truth;
use deadreckon::pipeline::{Item, Pipeline, PipelineConfig};
use deadreckon::sim::{Scenario, SimConfig, simulate};

fn inputs(seed: u64) -> (Vec<Input>, Vec<Truth>) {
    let cfg = SimConfig {
        duration_s: 900.0,
        ..SimConfig::default()
    };
    let d = simulate(Scenario::City, &cfg, seed).unwrap();
    let mut pipe = Pipeline::new(PipelineConfig {
        compass: CompassConfig {
            iron: d.exact_iron_correction(),
            ..CompassConfig::default()
        },
        ..PipelineConfig::default()
    })
    .unwrap();
    let (mut inputs, mut truths) = (Vec::new(), Vec::new());
    for r in &d.records {
        match pipe.push(r) {
            Some(Item::Input(i)) => inputs.push(i),
            Some(Item::Truth(t)) => truths.push(t),
            None => {}
        }
    }
    (inputs, truths)
}

fn methods() -> Vec<Method> {
    let fusion = Fusion::new(FusionSettings::default()).unwrap();
    vec![
        Method::new("fusion", move || {
            Box::new(fusion.clone()) as Box<dyn Navigator>
        }),
        Method::new("paper", || Box::new(PaperDr::new())),
        Method::new("cv", || Box::new(ConstantVelocity::new())),
        Method::new("hold", || Box::new(Hold::new())),
    ]
}

#[test]
fn city_drive_ranks_the_methods_and_reports_every_key() {
    let (inputs, truths) = inputs(3);
    assert!(inputs.iter().any(|i| matches!(i, Input::Heading(_))));
    let cfg = DriftConfig {
        outages_s: vec![30.0, 60.0],
        ..DriftConfig::default()
    };
    let r = drift::run(&inputs, &truths, &methods(), &cfg, &mut |_, _| {}).unwrap();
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
    let (inputs, truths) = inputs(5);
    let cfg = DriftConfig {
        outages_s: vec![30.0],
        ..DriftConfig::default()
    };
    let a = drift::run(&inputs, &truths, &methods(), &cfg, &mut |_, _| {}).unwrap();
    let b = drift::run(&inputs, &truths, &methods(), &cfg, &mut |_, _| {}).unwrap();
    assert_eq!(report::to_json(&a), report::to_json(&b));
}
