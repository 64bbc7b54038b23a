//! The checks of issue 6 on simulated distortions: hard iron up to 2× the field, soft iron
//! with a 30 % scale difference and 15° cross-coupling, noise. Figures are printed with
//! `cargo test --lib calibration::tests -- --nocapture`.

use super::*;
use crate::angle::diff_deg;
use crate::compass::tilt::Tilt;
use crate::compass::tilt::tests::{field_ned, ned_to_body};
use crate::compass::{ExpectedField, IronCorrection};
use nalgebra::{Matrix3, Rotation3, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Normal};

const F_UT: f64 = 50.0;
const DIP_DEG: f64 = 65.0;

fn place() -> ExpectedField {
    let (s, c) = DIP_DEG.to_radians().sin_cos();
    ExpectedField {
        declination_deg: 0.0,
        inclination_deg: DIP_DEG,
        horizontal_nt: F_UT * c * 1000.0,
        total_nt: F_UT * 1000.0,
        north_nt: F_UT * c * 1000.0,
        east_nt: 0.0,
        down_nt: F_UT * s * 1000.0,
        declination_sigma_deg: 0.3,
        model: "test",
    }
}

/// The vehicle's iron: raw = D·m + h, with D symmetric: principal scales 1.3 : 1 : 1.1
/// (30 % difference), axes turned 15° about z (cross-coupling) and, for 3-D, 10° about x.
struct Iron {
    d: Matrix3<f64>,
    h: Vector3<f64>,
}

impl Iron {
    fn new(three_d: bool) -> Self {
        let r = if three_d {
            Rotation3::from_euler_angles(10f64.to_radians(), 0.0, 15f64.to_radians())
        } else {
            Rotation3::from_euler_angles(0.0, 0.0, 15f64.to_radians())
        };
        let r = r.matrix();
        let d = r * Matrix3::from_diagonal(&Vector3::new(1.3, 1.0, 1.1)) * r.transpose();
        // |h| = 2 F
        let h = Vector3::new(0.6, -0.5, 0.62).normalize() * (2.0 * F_UT);
        Iron { d, h }
    }
    fn raw(&self, m: [f64; 3], noise: [f64; 3]) -> [f64; 3] {
        let v = self.d * Vector3::from(m) + self.h + Vector3::from(noise);
        [v[0], v[1], v[2]]
    }
    /// The true correction S = D⁻¹.
    fn s_true(&self) -> Matrix3<f64> {
        self.d.try_inverse().unwrap()
    }
}

fn noise(rng: &mut ChaCha8Rng, sigma: f64) -> [f64; 3] {
    let n = Normal::new(0.0, sigma).unwrap();
    [n.sample(rng), n.sample(rng), n.sample(rng)]
}

/// Level heading RMSE of a correction over 72 headings, degrees, on readings without noise
/// (the calibration's own error; 0.2 µT of noise on a 21 µT horizontal field alone adds
/// about 0.55° RMS).
fn heading_rmse(c: &IronCorrection, iron: &Iron, _rng: &mut ChaCha8Rng) -> f64 {
    let mut ss = 0.0;
    for k in 0..72 {
        let yaw = k as f64 * 5.0;
        let m = ned_to_body(
            field_ned(F_UT * DIP_DEG.to_radians().cos(), DIP_DEG),
            yaw,
            Tilt::LEVEL,
        );
        let v = c.apply(iron.raw(m, [0.0; 3]));
        let h = crate::angle::wrap_deg_360((-v[1]).atan2(v[0]).to_degrees());
        ss += diff_deg(h, yaw).powi(2);
    }
    (ss / 72.0).sqrt()
}

fn s_error(c: &IronCorrection, s_true: &Matrix3<f64>, block2: bool) -> f64 {
    let s = Matrix3::from_fn(|i, j| c.soft_iron[i][j]);
    let (a, b) = if block2 {
        (
            s.fixed_view::<2, 2>(0, 0).into_owned(),
            s_true.fixed_view::<2, 2>(0, 0).into_owned(),
        )
    } else {
        return ((s / s.norm()) - (s_true / s_true.norm())).norm();
    };
    ((a / a.norm()) - (b / b.norm())).norm()
}

fn h_error(c: &IronCorrection, h: &Vector3<f64>, dims: usize) -> f64 {
    let d: f64 = (0..dims).map(|k| (c.hard_iron[k] - h[k]).powi(2)).sum();
    d.sqrt()
}

fn level_circle(iron: &Iron, rng: &mut ChaCha8Rng, n: usize) -> Vec<[f64; 3]> {
    let h = F_UT * DIP_DEG.to_radians().cos();
    (0..n)
        .map(|i| {
            let yaw = i as f64 * 360.0 / n as f64;
            iron.raw(
                ned_to_body(field_ned(h, DIP_DEG), yaw, Tilt::LEVEL),
                noise(rng, 0.2),
            )
        })
        .collect()
}

fn tumbled(iron: &Iron, rng: &mut ChaCha8Rng, n: usize) -> Vec<[f64; 3]> {
    let h = F_UT * DIP_DEG.to_radians().cos();
    (0..n)
        .map(|_| {
            let yaw = rng.random_range(0.0..360.0);
            let roll = rng.random_range(-180.0..180.0);
            let pitch: f64 = rng.random_range(-1.0f64..1.0).asin().to_degrees();
            iron.raw(
                ned_to_body(field_ned(h, DIP_DEG), yaw, Tilt::from_deg(roll, pitch)),
                noise(rng, 0.2),
            )
        })
        .collect()
}

#[test]
fn level_circle_ellipse_beats_min_max() {
    let mut rng = ChaCha8Rng::seed_from_u64(6);
    let iron = Iron::new(false);
    let data = level_circle(&iron, &mut rng, 720);
    let p = place();
    let s = FitSettings::default();
    let e = fit(&data, FitMethod::Ellipse, Some(&p), &s).unwrap();
    let m = fit(&data, FitMethod::MinMax, Some(&p), &s).unwrap();
    let (he, hm) = (
        h_error(&e.correction, &iron.h, 2),
        h_error(&m.correction, &iron.h, 2),
    );
    let (se, sm) = (
        s_error(&e.correction, &iron.s_true(), true),
        s_error(&m.correction, &iron.s_true(), true),
    );
    let (re, rm) = (
        heading_rmse(&e.correction, &iron, &mut rng),
        heading_rmse(&m.correction, &iron, &mut rng),
    );
    println!(
        "2-D level circle, |h| = 2F, 30 % / 15° soft iron, 0.2 µT noise:\n  ellipse: h error {:.3} % of F, S error {:.3} %, heading RMSE {re:.3}°, residual {:.2} % -> {:.2} %\n  min/max: h error {:.3} % of F, S error {:.3} %, heading RMSE {rm:.3}°, residual {:.2} % -> {:.2} %",
        100.0 * he / F_UT,
        100.0 * se,
        e.report.residual_before_pct,
        e.report.residual_after_pct,
        100.0 * hm / F_UT,
        100.0 * sm,
        m.report.residual_before_pct,
        m.report.residual_after_pct,
    );
    assert!(he < 0.005 * F_UT, "h error {he}");
    assert!(se < 0.01, "S error {se}");
    assert!(re <= 0.5, "heading RMSE {re}");
    assert!(
        rm > 2.0 * re && rm > 1.0,
        "the paper's method should be worse: {rm}"
    );
    assert_eq!(e.report.coverage_8, 8);
    assert_eq!(e.report.coverage_16, 16);
    assert!((e.report.fitted_horizontal_ut - p.horizontal_nt / 1000.0).abs() < 0.1);
    // with a place the z offset follows from the model's vertical field (D has no z coupling
    // here, but the 2-D fit scales z by the mean horizontal scale: so within 15 %)
    assert!((e.correction.hard_iron[2] - iron.h[2]).abs() < 0.15 * F_UT);
    assert_eq!(
        fit_auto(&data, Some(&p), &s).unwrap().method,
        FitMethod::Ellipse
    );
    let paper = m.paper.unwrap();
    assert!(paper.xsf >= 1.0 && paper.ysf >= 1.0);
}

#[test]
fn tumbled_ellipsoid_recovers_hard_and_soft_iron() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    let iron = Iron::new(true);
    let data = tumbled(&iron, &mut rng, 1000);
    let p = place();
    let s = FitSettings::default();
    let c = fit(&data, FitMethod::Ellipsoid, Some(&p), &s).unwrap();
    let he = h_error(&c.correction, &iron.h, 3);
    let se = s_error(&c.correction, &iron.s_true(), false);
    let re = heading_rmse(&c.correction, &iron, &mut rng);
    let sp = fit(&data, FitMethod::Sphere, Some(&p), &s).unwrap();
    let dg = fit(&data, FitMethod::EllipsoidDiagonal, Some(&p), &s).unwrap();
    println!(
        "3-D tumbled, |h| = 2F, 30 % / 15°+10° soft iron, 0.2 µT noise:\n  ellipsoid: h error {:.3} % of F, S error {:.3} %, heading RMSE {re:.3}°, |B| spread {:.2} % -> {:.3} %, eigenvalue ratio {:.3}\n  diagonal: residual {:.3} %, heading RMSE {:.3}°; sphere: residual {:.3} %, heading RMSE {:.3}°",
        100.0 * he / F_UT,
        100.0 * se,
        c.report.residual_before_pct,
        c.report.residual_after_pct,
        c.report.eigenvalue_ratio,
        dg.report.residual_after_pct,
        heading_rmse(&dg.correction, &iron, &mut rng),
        sp.report.residual_after_pct,
        heading_rmse(&sp.correction, &iron, &mut rng),
    );
    assert!(he < 0.005 * F_UT, "h error {he}");
    assert!(se < 0.01, "S error {se}");
    assert!(re <= 0.5, "heading RMSE {re}");
    assert!((c.report.fitted_field_ut - F_UT).abs() < 0.1);
    assert!(c.report.eigenvalue_ratio > 1.25 && c.report.eigenvalue_ratio < 1.35);
    assert!(sp.report.residual_after_pct > 5.0 * c.report.residual_after_pct);
    assert_eq!(
        fit_auto(&data, Some(&p), &s).unwrap().method,
        FitMethod::Ellipsoid
    );
    // the paper's method on the same 3-D data (it only sees x–y extremes)
    // (fit() refuses it: the residual gate sees that no circle was fitted)
    let refused = fit(&data, FitMethod::MinMax, Some(&p), &s);
    assert!(refused.is_err());
    let mm = crate::compass::MinMax::from_samples(data.iter().map(|p| (p[0], p[1]))).unwrap();
    let paper = crate::compass::PaperCalibration::from_min_max(&mm).unwrap();
    let rm = heading_rmse(&paper.to_correction(), &iron, &mut rng);
    println!("  min/max on the same data: heading RMSE {rm:.3}° (fit() refuses it: {refused:?})");
    assert!(rm > 2.0 * re);
}

#[test]
fn auto_on_rocking_level_driving_gives_a_good_heading() {
    // level circles with the car rocking in pitch and roll by ±2°, ±4°, ±8°
    let mut rng = ChaCha8Rng::seed_from_u64(11);
    let iron = Iron::new(false);
    let h = F_UT * DIP_DEG.to_radians().cos();
    for amp in [2.0, 4.0, 8.0] {
        let data: Vec<[f64; 3]> = (0..720)
            .map(|i| {
                let yaw = i as f64 * 0.5;
                let t =
                    Tilt::from_deg(amp * (i as f64 * 0.07).sin(), amp * (i as f64 * 0.11).cos());
                iron.raw(
                    ned_to_body(field_ned(h, DIP_DEG), yaw, t),
                    noise(&mut rng, 0.2),
                )
            })
            .collect();
        let c = fit_auto(&data, Some(&place()), &FitSettings::default()).unwrap();
        let rmse = heading_rmse(&c.correction, &iron, &mut rng);
        println!(
            "rocking ±{amp}°: auto chose {:?}, heading RMSE {rmse:.3}°",
            c.method
        );
        assert!(rmse <= 0.5, "±{amp}°: {:?} gives {rmse}°", c.method);
    }
}

#[test]
fn auto_prefers_the_simplest_model_that_fits() {
    let mut rng = ChaCha8Rng::seed_from_u64(8);
    let iron = Iron {
        d: Matrix3::identity(),
        h: Vector3::new(20.0, -35.0, 12.0),
    };
    let data = tumbled(&iron, &mut rng, 500);
    let c = fit_auto(&data, None, &FitSettings::default()).unwrap();
    assert_eq!(c.method, FitMethod::Sphere);
    assert!(h_error(&c.correction, &iron.h, 3) < 0.005 * F_UT);
    // no place: scaled to the fitted radius, in the input unit
    assert!((c.report.fitted_field_ut - F_UT).abs() < 0.2);
    assert!(!c.scaled_to_place);
}

#[test]
fn degenerate_data_are_errors_not_nan() {
    let s = FitSettings::default();
    for m in [
        FitMethod::MinMax,
        FitMethod::Ellipse,
        FitMethod::Sphere,
        FitMethod::EllipsoidDiagonal,
        FitMethod::Ellipsoid,
    ] {
        // too few
        assert!(
            matches!(
                fit(&[[1.0, 2.0, 3.0]; 3], m, None, &s),
                Err(CalibrationError::TooFewSamples { .. })
            ),
            "{m:?}"
        );
        // collinear
        let line: Vec<[f64; 3]> = (0..50)
            .map(|i| [i as f64, 2.0 * i as f64, -(i as f64)])
            .collect();
        assert!(fit(&line, m, None, &s).is_err(), "{m:?} line");
        // one heading: a noisy blob around a single reading
        let mut rng = ChaCha8Rng::seed_from_u64(9);
        let blob: Vec<[f64; 3]> = (0..200)
            .map(|_| {
                let n = noise(&mut rng, 0.3);
                [20.0 + n[0], -5.0 + n[1], 40.0 + n[2]]
            })
            .collect();
        let r = fit(&blob, m, None, &s);
        assert!(r.is_err(), "{m:?} blob gave {r:?}");
        // NaN samples are skipped, never propagated
        let mut data = level_circle(&Iron::new(false), &mut rng, 100);
        data.push([f64::NAN, 0.0, 0.0]);
        if m.dims() == 2 {
            let c = fit(&data, m, None, &s).unwrap();
            assert!(c.correction.is_finite());
            assert_eq!(c.report.samples_skipped, 1);
        }
    }
    // a hyperbola is no ellipse
    let hyp: Vec<[f64; 3]> = (0..60)
        .map(|i| {
            let t = (i as f64 - 30.0) / 10.0;
            let sign = if i % 2 == 0 { 1.0 } else { -1.0 };
            [sign * t.cosh() * 10.0, t.sinh() * 10.0, 0.0]
        })
        .collect();
    assert!(matches!(
        fit(&hyp, FitMethod::Ellipse, None, &s),
        Err(CalibrationError::NotPositiveDefinite { .. })
            | Err(CalibrationError::SingleHeading { .. })
            | Err(CalibrationError::PoorFit { .. })
    ));
    // level-only data give no 3-D ellipsoid
    let flat = level_circle(&Iron::new(false), &mut ChaCha8Rng::seed_from_u64(3), 200);
    assert!(fit(&flat, FitMethod::Ellipsoid, None, &s).is_err());
}

#[test]
fn online_tracks_hard_iron_drift_and_flags_disturbance() {
    let mut rng = ChaCha8Rng::seed_from_u64(10);
    let mut iron = Iron::new(false);
    let p = place();
    let cal = fit(
        &level_circle(&iron, &mut rng, 720),
        FitMethod::Ellipse,
        Some(&p),
        &FitSettings::default(),
    )
    .unwrap();
    let mut online = OnlineCalibrator::new(cal.correction, &p, OnlineSettings::default()).unwrap();
    // the iron drifts by 3 µT in x and −2 µT in y (a magnetised part, a moved tool box)
    iron.h += Vector3::new(3.0, -2.0, 0.0);
    let start = h_error(online.correction(), &iron.h, 2);
    let h = F_UT * DIP_DEG.to_radians().cos();
    for i in 0..20_000 {
        let yaw = (i as f64 * 1.3) % 360.0;
        let raw = iron.raw(
            ned_to_body(field_ned(h, DIP_DEG), yaw, Tilt::LEVEL),
            noise(&mut rng, 0.2),
        );
        let o = online.update(raw, None).unwrap();
        assert!(o.field_ut.is_finite() && o.dip_deg.is_finite());
    }
    let end = h_error(online.correction(), &iron.h, 2);
    println!(
        "online: horizontal hard-iron error {start:.2} µT -> {end:.3} µT after 20 000 samples"
    );
    assert!(start > 3.0 && end < 0.5, "{start} -> {end}");
    // a steel bridge: 30 % stronger field: flagged, not learned from
    let before = *online.correction();
    let raw = iron.raw(
        ned_to_body(field_ned(h * 1.3, DIP_DEG), 45.0, Tilt::LEVEL),
        [0.0; 3],
    );
    let raw = [raw[0] * 1.0, raw[1], raw[2] + 0.3 * F_UT];
    let o = online.update(raw, None).unwrap();
    assert!(o.disturbed && !o.used);
    assert_eq!(*online.correction(), before);
    assert!(online.update([f64::NAN, 0.0, 0.0], None).is_none());
    assert_eq!(*online.correction(), before);
    assert!(online.counts.disturbed >= 1 && online.counts.invalid == 1);
}
