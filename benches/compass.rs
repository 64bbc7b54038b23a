//! The compass chain against the bare arithmetic of AN-203 eq. (4) plus one atan2, and the
//! declination wrapper against calling `world_magnetic_model` directly.
//!
//! Run: `cargo bench --bench compass -- --warm-up-time 1 --measurement-time 5`
//! Per-sample time = reported time / 10 M samples per iteration (1 M distinct samples, ten
//! passes; criterion's throughput line gives samples/s directly).

use chrono::NaiveDate;
use criterion::{Criterion, Throughput, criterion_group, criterion_main};
use deadreckon::compass::{Compass, CompassConfig, IronCorrection, wmm_declination, wmm_field};
use deadreckon::units::STANDARD_GRAVITY_MPS2;
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::hint::black_box;
use world_magnetic_model::GeomagneticField;
use world_magnetic_model::uom::si::angle::degree;
use world_magnetic_model::uom::si::f32::{Angle, Length};
use world_magnetic_model::uom::si::length::meter;

/// Distinct samples in memory (64 MB of inputs).
const N: usize = 1_000_000;
/// Passes over them per iteration: 10 M samples per iteration, as the issue asks.
const PASSES: usize = 10;

struct Samples {
    /// Raw magnetometer, µT, body frame (with iron).
    mag: Vec<[f64; 3]>,
    /// Accelerometer, m/s², body frame.
    accel: Vec<[f64; 3]>,
    /// Roll and pitch, rad, for the baseline (a tilt sensor's output, as in the paper).
    roll_pitch: Vec<(f64, f64)>,
}

fn samples() -> Samples {
    let mut rng = ChaCha8Rng::seed_from_u64(2);
    let (h, z) = (21.0, 44.0);
    let mut s = Samples {
        mag: Vec::with_capacity(N),
        accel: Vec::with_capacity(N),
        roll_pitch: Vec::with_capacity(N),
    };
    for _ in 0..N {
        let yaw: f64 = rng.random_range(0.0..std::f64::consts::TAU);
        let roll: f64 = rng.random_range(-0.3..0.3);
        let pitch: f64 = rng.random_range(-0.3..0.3);
        let v = [h * yaw.cos(), -h * yaw.sin(), z];
        let (sp, cp) = pitch.sin_cos();
        let (sr, cr) = roll.sin_cos();
        let b = [cp * v[0] - sp * v[2], v[1], sp * v[0] + cp * v[2]];
        let m = [b[0], cr * b[1] + sr * b[2], -sr * b[1] + cr * b[2]];
        let g = STANDARD_GRAVITY_MPS2;
        let a = [g * sp, -g * sr * cp, -g * cr * cp];
        s.mag.push([m[0] + 5.0, m[1] - 3.0, m[2] + 1.0]);
        s.accel.push(a);
        s.roll_pitch.push((roll, pitch));
    }
    s
}

fn chain(c: &mut Criterion) {
    let s = samples();
    let date = NaiveDate::from_ymd_opt(2026, 6, 1).expect("date");
    let expected = wmm_field(48.1, 11.6, 500.0, date).expect("field");
    let compass = Compass::new(CompassConfig {
        iron: IronCorrection {
            soft_iron: [[1.02, 0.01, 0.0], [0.01, 0.98, 0.0], [0.0, 0.0, 1.0]],
            hard_iron: [5.0, -3.0, 1.0],
        },
        expected: Some(expected),
        ..CompassConfig::default()
    })
    .expect("compass");

    let mut g = c.benchmark_group("compass_chain");
    g.sample_size(10);
    g.throughput(Throughput::Elements((N * PASSES) as u64));
    g.bench_function("eq4_plus_atan2_baseline", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for (m, &(roll, pitch)) in (0..PASSES).flat_map(|_| s.mag.iter().zip(&s.roll_pitch)) {
                let (st, ct) = roll.sin_cos();
                let (sp, cp) = pitch.sin_cos();
                let xh = m[0] * cp + m[1] * st * sp + m[2] * ct * sp;
                let yh = m[1] * ct - m[2] * st;
                acc += (-yh).atan2(xh);
            }
            black_box(acc)
        })
    });
    g.bench_function("compass_heading", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for (m, a) in (0..PASSES).flat_map(|_| s.mag.iter().zip(&s.accel)) {
                if let Ok(r) = compass.heading(*m, Some(*a), None) {
                    acc += r.true_heading.map_or(0.0, |t| t.deg());
                }
            }
            black_box(acc)
        })
    });
    g.bench_function("compass_read", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for (m, a) in (0..PASSES).flat_map(|_| s.mag.iter().zip(&s.accel)) {
                if let Ok(r) = compass.read(*m, Some(*a), None) {
                    acc += r.true_heading.map_or(0.0, |t| t.deg());
                }
            }
            black_box(acc)
        })
    });
    g.finish();
}

fn declination(c: &mut Criterion) {
    let date = NaiveDate::from_ymd_opt(2026, 6, 1).expect("date");
    let wmm_date =
        world_magnetic_model::time::Date::from_ordinal_date(2026, 152).expect("wmm date");
    let mut g = c.benchmark_group("declination");
    g.bench_function("world_magnetic_model_direct", |b| {
        b.iter(|| {
            let f = GeomagneticField::new(
                Length::new::<meter>(black_box(500.0f32)),
                Angle::new::<degree>(black_box(48.1f32)),
                Angle::new::<degree>(black_box(11.6f32)),
                black_box(wmm_date),
            )
            .expect("field");
            black_box(f.declination().get::<degree>())
        })
    });
    g.bench_function("wmm_declination", |b| {
        b.iter(|| {
            wmm_declination(
                black_box(48.1),
                black_box(11.6),
                black_box(500.0),
                black_box(date),
            )
            .expect("declination")
        })
    });
    g.bench_function("wmm_field_all_outputs", |b| {
        b.iter(|| {
            wmm_field(
                black_box(48.1),
                black_box(11.6),
                black_box(500.0),
                black_box(date),
            )
            .expect("field")
        })
    });
    g.finish();
}

criterion_group!(benches, chain, declination);
criterion_main!(benches);
