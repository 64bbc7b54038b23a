//! Drift statistics of the fusion filter on many synthetic city drives with 60 s outages
//! (the accuracy target). Slow in debug builds: run with
//! `cargo test --release --test scenarios filter_drift:: -- --ignored --nocapture`.

use common::drive::*;
use deadreckon::filter::{Fusion, FusionSettings};

fn stats(label: &str, mk: impl Fn(u64) -> Sensors, seeds: u64) -> (f64, f64, f64) {
    let mut ds = Vec::new();
    let (mut ep, mut cov) = (0usize, 0usize);
    let mut gnss_err = 0.0f64;
    for seed in 0..seeds {
        let truth = integrate(&city_phases(seed, 40), 30.0);
        let end = truth.last().unwrap().t_s;
        let outages = outage_windows(240.0, 60.0, 150.0, end);
        let mut s = mk(seed);
        s.outages = outages.clone();
        let drive = sense(&truth, &s, seed);
        let mut f = Fusion::new(FusionSettings::default()).unwrap();
        let sc = run(&mut f, &drive, &outages);
        ds.extend(sc.d_over_s_pct());
        ep += sc.epochs;
        gnss_err = gnss_err.max(sc.max_gnss_err_m);
        cov += sc.covered;
    }
    let n = ds.len();
    let med = median(&mut ds);
    let p = p95(&mut ds);
    let c = cov as f64 / ep.max(1) as f64;
    println!(
        "{label:28} outages {n:4}  d/S median {med:.3}%  p95 {p:.3}%  coverage {:.1}%  max GNSS-mode error {gnss_err:.1} m",
        100.0 * c
    );
    (med, p, c)
}

fn realistic(seed: u64) -> Sensors {
    let r = |k: u64| {
        ((seed.wrapping_mul(2654435761).wrapping_add(k * 97)) % 1000) as f64 / 1000.0 - 0.5
    };
    Sensors {
        speed_scale: 1.0 + 0.06 * r(1),
        gyro_bias_rad_s: 0.02 * r(2),
        gyro_bias_walk_rad_s_per_sqrt_s: 0.0015f64.to_radians(),
        gyro_scale_error: 0.02 * r(3),
        compass_bias_deg: 20.0 * r(4),
        compass_deviation_deg: [6.0 * r(5), 6.0 * r(6), 3.0 * r(7), 3.0 * r(8)],
        compass_accel_deg_per_mps2: 10.0,
        gnss_latency_s: 0.15,
        speed_cutoff_mps: 0.4,
        speed_quantum_mps: 0.1 / 3.6,
        ..Sensors::default()
    }
}

#[test]
#[ignore]
fn drift_statistics() {
    // DRIFT_SEEDS drives of 40 city blocks each (about 25 min, 9 outages of 60 s per drive).
    let seeds = std::env::var("DRIFT_SEEDS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(2);
    let targets = [
        stats("all sensors, realistic", realistic, seeds),
        stats(
            "sideways phone",
            |s| Sensors {
                compass_bias_deg: 90.0,
                ..realistic(s)
            },
            seeds,
        ),
        stats(
            "speed 3% off + gyro bias",
            |s| Sensors {
                speed_scale: 1.03,
                gyro_bias_rad_s: 0.01,
                ..realistic(s)
            },
            seeds,
        ),
    ];
    for (m, p, c) in targets {
        assert!(
            m < 1.0 && p < 2.5 && c >= 0.9,
            "median {m}% p95 {p}% coverage {c}"
        );
    }
    if std::env::var("DRIFT_ALL").is_ok() {
        // Subsets of the sensors: reported, not held to the all-sensor targets.
        stats(
            "no gyro",
            |s| Sensors {
                gyro: false,
                ..realistic(s)
            },
            seeds,
        );
        stats(
            "no compass",
            |s| Sensors {
                compass: false,
                ..realistic(s)
            },
            seeds,
        );
        stats(
            "gnss + speed",
            |s| Sensors {
                compass: false,
                gyro: false,
                ..realistic(s)
            },
            seeds,
        );
        stats(
            "gnss + compass",
            |s| Sensors {
                speed: false,
                gyro: false,
                ..realistic(s)
            },
            seeds,
        );
        stats(
            "gnss only",
            |s| Sensors {
                speed: false,
                gyro: false,
                compass: false,
                ..realistic(s)
            },
            seeds,
        );
    }
}
