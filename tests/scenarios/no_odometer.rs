//! No odometer (a phone, an aftermarket box): the accelerometer carries the speed through an
//! outage, its stops make zero-velocity updates, and the heading stays forward. Held-out
//! drives (seeds 36–37), none of which the accelerometer's settings were tuned on.

use deadreckon::DeadReckoner;
use deadreckon::compass::CompassConfig;
use deadreckon::drift::{self, DriftConfig, DriftResult, report};
use deadreckon::filter::{Fusion, FusionSettings, Method, Navigator};
use deadreckon::log::Record;
use deadreckon::pipeline::PipelineConfig;
use deadreckon::sample::Sensors;
use deadreckon::sim::{Scenario, SimConfig, simulate};

/// A 20-minute drive and the drift settings for it without the odometer (its compass
/// calibrated exactly, 60 s outages); `accel_speed` off leaves the speed to wander as with
/// GNSS alone.
fn no_odometer(scenario: Scenario, seed: u64, accel_speed: bool) -> (Vec<Record>, DriftConfig) {
    let cfg = SimConfig {
        duration_s: 1200.0,
        ..SimConfig::default()
    };
    let d = simulate(scenario, &cfg, seed).expect("simulates");
    let drift = DriftConfig {
        outages_s: vec![60.0],
        seed,
        sensors: "gnss,gyro,compass,accel"
            .parse::<Sensors>()
            .expect("a list"),
        pipeline: PipelineConfig {
            compass: CompassConfig {
                iron: d.exact_iron_correction(),
                ..CompassConfig::default()
            },
            accel_speed,
            ..PipelineConfig::default()
        },
        ..DriftConfig::default()
    };
    (d.records, drift)
}

fn run(records: &[Record], cfg: &DriftConfig) -> DriftResult {
    drift::run(records, &[Method::Fusion, Method::Cv], cfg, &mut |_, _| {}).expect("runs")
}

#[test]
fn the_accelerometer_carries_the_speed_through_stops_and_starts() {
    let (records, cfg) = no_odometer(Scenario::City, 36, true);
    let with = run(&records, &cfg);
    let without = run(
        &records,
        &DriftConfig {
            pipeline: PipelineConfig {
                accel_speed: false,
                ..cfg.pipeline.clone()
            },
            ..cfg.clone()
        },
    );
    let s = |r: &DriftResult, m: &str| report::summary_of(r, m, 60.0).unwrap().clone();
    let (fusion, wander, cv) = (s(&with, "fusion"), s(&without, "fusion"), s(&with, "cv"));
    let end = |x: &deadreckon::drift::Summary| x.err_end_median_m.unwrap();
    assert!(fusion.count >= 6, "{} outages", fusion.count);
    // Measured: 28.0 m against 274.8 m with the speed left to wander, and 454.2 m for cv.
    assert!(
        end(&fusion) <= 0.5 * end(&wander) && end(&fusion) <= 0.25 * end(&cv),
        "fusion {} m, without the accelerometer {} m, cv {} m",
        end(&fusion),
        end(&wander),
        end(&cv)
    );
    // The radius still means what it says.
    let covered = fusion.consistency.unwrap();
    assert!(covered >= 0.9, "radius95 covers {covered}");
    // Without a speed sensor the vehicle drives forward: the heading is not turned round.
    let hdg = fusion.heading_err_rms_deg.unwrap();
    assert!(hdg < 5.0, "heading RMS {hdg}°");
}

#[test]
fn stops_make_zero_velocity_updates_and_an_odometer_makes_none() {
    let (records, cfg) = no_odometer(Scenario::City, 37, true);
    let counters = |sensors: Sensors| {
        let fusion = Fusion::new(FusionSettings::default()).unwrap();
        let mut dr = DeadReckoner::new(cfg.pipeline.clone(), fusion).unwrap();
        for r in records.iter().filter(|r| sensors.keeps(r)) {
            let _ = dr.push(r);
        }
        dr.navigator().counters()
    };
    let c = counters(cfg.sensors);
    assert!(c.accel.accepted > 100 && c.accel.rejected == 0, "{c:?}");
    assert!(c.speed.accepted == 0, "{c:?}");
    // With the odometer the accelerometer is not handed on at all.
    let all = counters(Sensors::ALL);
    assert_eq!(all.accel.accepted + all.accel.rejected, 0, "{all:?}");
}
