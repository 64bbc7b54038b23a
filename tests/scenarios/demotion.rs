//! A compass that is not fixed to the car (a handheld receiver's heading sentences, the
//! device turning in the driver's hand): the stream is demoted, fusion does as well as
//! constant velocity without it, and the bad headings never make the filter reject fixes
//! that it takes with GNSS alone.

use deadreckon::DeadReckoner;
use deadreckon::compass::CompassConfig;
use deadreckon::drift::{self, DriftConfig, report};
use deadreckon::filter::{Counters, Fusion, FusionSettings, Method, Navigator};
use deadreckon::log::Record;
use deadreckon::pipeline::{MountMode, Mounting, PipelineConfig};
use deadreckon::sample::Sensors;
use deadreckon::sim::{Scenario, SimConfig, simulate};
use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, StandardNormal};

/// A 20-minute drive of `scenario` whose compass is replaced by 5 Hz true-heading sentences
/// off the truth by an angle that wanders (Gauss-Markov, 100° sigma, 20 s time constant);
/// with `loose = false` the sentences are exact (for the comparison).
fn handheld(scenario: Scenario, seed: u64, loose: bool) -> Vec<Record> {
    let cfg = SimConfig {
        duration_s: 1200.0,
        ..SimConfig::default()
    };
    let d = simulate(scenario, &cfg, seed).expect("simulates");
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let normal = |rng: &mut ChaCha8Rng| -> f64 { StandardNormal.sample(rng) };
    let (sigma_deg, tau_s, dt_s): (f64, f64, f64) = (100.0, 20.0, 0.2);
    let a = (-dt_s / tau_s).exp();
    let mut offset_deg = sigma_deg * normal(&mut rng);
    let mut next_t_s = 0.0;
    let mut out = Vec::new();
    for r in d.records {
        match r {
            Record::Mag { .. } => {}
            Record::Truth(t) => {
                if let Some(h) = t.heading_deg.filter(|_| t.t_s >= next_t_s) {
                    next_t_s = t.t_s + dt_s;
                    offset_deg =
                        a * offset_deg + sigma_deg * (1.0 - a * a).sqrt() * normal(&mut rng);
                    let err = if loose { offset_deg } else { 0.0 };
                    out.push(Record::Heading {
                        t_s: t.t_s,
                        heading_deg: (h + err).rem_euclid(360.0),
                        is_true: true,
                    });
                }
                out.push(r);
            }
            other => out.push(other),
        }
    }
    out
}

/// The counters of one fusion filter after the records of `sensors`.
fn counters(records: &[Record], pipeline: &PipelineConfig, sensors: Sensors) -> Counters {
    let fusion = Fusion::new(FusionSettings::default()).unwrap();
    let mut dr = DeadReckoner::new(pipeline.clone(), fusion).unwrap();
    for rec in records.iter().filter(|r| sensors.keeps(r)) {
        dr.push(rec);
    }
    dr.navigator().counters()
}

fn sensors(list: &str) -> Sensors {
    list.parse().expect("a sensor list")
}

#[test]
fn a_compass_turning_in_the_hand_is_demoted_and_costs_nothing() {
    for (scenario, seed) in [(Scenario::Mixed, 31), (Scenario::City, 32)] {
        let records = handheld(scenario, seed, true);
        let cfg = DriftConfig {
            outages_s: vec![30.0, 60.0],
            sensors: sensors("gnss,compass"),
            seed,
            ..DriftConfig::default()
        };
        let r = drift::run(
            &records,
            &[Method::Fusion, Method::Cv],
            &cfg,
            &mut |_, _| {},
        )
        .expect("runs");
        for l in [30.0, 60.0] {
            let end = |m: &str| {
                report::summary_of(&r, m, l)
                    .unwrap()
                    .err_end_median_m
                    .unwrap()
            };
            let (fusion, cv) = (end("fusion"), end("cv"));
            assert!(
                fusion <= 1.05 * cv,
                "{scenario:?} {l} s: fusion {fusion} m, cv {cv} m"
            );
        }
        // The same drive through one filter: the compass is demoted, and the fixes rejected
        // are those GNSS alone rejects (the simulator's multipath), give or take a few.
        let run = |records: &[Record]| counters(records, &cfg.pipeline, cfg.sensors);
        let c = run(&records);
        assert!(c.heading.demotions >= 1 && c.heading.demoted > 0, "{c:?}");
        assert!(
            c.heading.demoted * 2 > c.heading.rejected + c.heading.accepted,
            "{c:?}"
        );
        let gnss_only: Vec<Record> = records
            .iter()
            .filter(|r| !matches!(r, Record::Heading { .. }))
            .cloned()
            .collect();
        let g = run(&gnss_only);
        let fixes = c.gnss.accepted + c.gnss.rejected;
        assert!(
            c.gnss.rejected <= g.gnss.rejected + fixes / 1000,
            "rejected {} with the loose compass, {} with GNSS alone, of {fixes}",
            c.gnss.rejected,
            g.gnss.rejected
        );
    }
}

#[test]
fn a_compass_fixed_to_the_car_is_never_demoted() {
    for (scenario, seed) in [(Scenario::Mixed, 31), (Scenario::Hills, 33)] {
        let records = handheld(scenario, seed, false);
        let c = counters(&records, &PipelineConfig::default(), Sensors::ALL);
        assert_eq!(c.heading.demotions, 0, "{scenario:?}: {c:?}");
        assert!(c.heading.accepted > 1000, "{c:?}");
    }
}

/// A 20-minute mixed drive with `fault` applied to every record, and the drift settings
/// for it (its compass calibrated exactly, 30 s outages).
fn faulty(seed: u64, fault: impl Fn(&mut Record)) -> (Vec<Record>, DriftConfig) {
    let cfg = SimConfig {
        duration_s: 1200.0,
        ..SimConfig::default()
    };
    let d = simulate(Scenario::Mixed, &cfg, seed).expect("simulates");
    let drift = DriftConfig {
        outages_s: vec![30.0],
        seed,
        pipeline: PipelineConfig {
            compass: CompassConfig {
                iron: d.exact_iron_correction(),
                ..CompassConfig::default()
            },
            // The mounting as given, as a wrong `--mount` would fix it: automatic mounting
            // would find a reversed gyro itself.
            mount: MountMode::Fixed(Mounting::IDENTITY),
            ..PipelineConfig::default()
        },
        ..DriftConfig::default()
    };
    let mut records = d.records;
    records.iter_mut().for_each(fault);
    (records, drift)
}

/// Fusion's median end error, m, and the counters of one filter over the drive, with the
/// sensors `list`.
fn fusion_on(records: &[Record], cfg: &DriftConfig, list: &str) -> (f64, Counters) {
    let cfg = DriftConfig {
        sensors: sensors(list),
        ..cfg.clone()
    };
    let r = drift::run(records, &[Method::Fusion], &cfg, &mut |_, _| {}).expect("runs");
    let end = report::summary_of(&r, "fusion", 30.0)
        .unwrap()
        .err_end_median_m
        .unwrap();
    (end, counters(records, &cfg.pipeline, cfg.sensors))
}

#[test]
fn a_reversed_gyro_is_demoted_and_fusion_does_as_without_it() {
    // Without the accelerometer: before the demotion (about 30 s of driving) the reversed
    // rate's centripetal term spoils the compass's tilt correction; with it, this drive's
    // 30 s median is 32.5 m against 9.1 m without the gyro.
    let (records, cfg) = faulty(34, |r| {
        if let Record::Gyr { rad_s, .. } = r {
            rad_s[2] = -rad_s[2];
        }
    });
    let (reversed, c) = fusion_on(&records, &cfg, "gnss,speed,compass,gyro");
    let (without, _) = fusion_on(&records, &cfg, "gnss,speed,compass");
    assert!(c.yaw_rate.demotions >= 1, "{c:?}");
    assert!(c.yaw_rate.demoted * 10 > c.yaw_rate.accepted * 9, "{c:?}");
    assert!(
        reversed <= 1.5 * without,
        "reversed gyro {reversed} m, without one {without} m"
    );
}

#[test]
fn an_odometer_with_a_wandering_scale_is_demoted() {
    // The scale jumps between 0.3 and 1.7 every 10 s: no single scale explains it.
    let (records, cfg) = faulty(35, |r| {
        if let Record::Spd { t_s, mps } = r {
            let block = (*t_s / 10.0) as u64;
            *mps *= 0.3 + 1.4 * ((block.wrapping_mul(2_654_435_761) % 1000) as f64 / 1000.0);
        }
    });
    let (bad, c) = fusion_on(&records, &cfg, "gnss,speed,compass,accel,gyro");
    let (without, _) = fusion_on(&records, &cfg, "gnss,compass,accel,gyro");
    assert!(c.speed.demotions >= 1, "{c:?}");
    assert!(c.speed.demoted * 10 > c.speed.accepted * 9, "{c:?}");
    assert!(
        bad <= 1.5 * without,
        "wandering odometer {bad} m, without one {without} m"
    );
}
