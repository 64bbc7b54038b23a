//! Property tests of the fusion filter: any sequence of inputs keeps the state finite with a
//! symmetric positive-definite covariance, estimates never carry NaN, and a rejected input
//! leaves the state exactly as it was; with no outage and no rejection, smoothing never
//! widens the uncertainty.

use deadreckon::compass::{CompassFlags, Heading, MagneticHeading};
use deadreckon::filter::{
    AnyNavigator, Fusion, FusionSettings, HeadingObs, Input, Navigator, Outcome,
};
use deadreckon::gnss::{FixKind, GnssFix};
use deadreckon::pipeline::{DeadReckoner, Grid, PipelineConfig, Sample};
use deadreckon::replay::Replay;
use deadreckon::sample::Record;
use deadreckon::smoothing::SmoothedReplay;
use proptest::prelude::*;
use std::convert::Infallible;

/// A value that is usually ordinary and sometimes hostile.
fn value(lo: f64, hi: f64) -> impl Strategy<Value = f64> {
    prop_oneof![
        8 => lo..hi,
        1 => prop_oneof![
            Just(f64::NAN),
            Just(f64::INFINITY),
            Just(-f64::INFINITY),
            Just(1e300),
            Just(-1e300),
            Just(0.0),
        ],
    ]
}

#[derive(Debug, Clone)]
enum Step {
    Speed(f64),
    Yaw(f64),
    Heading(f64, f64, bool, bool),
    Fix(f64, f64, Option<f64>, Option<f64>, Option<f64>, bool),
}

fn step() -> impl Strategy<Value = Step> {
    prop_oneof![
        3 => value(-5.0, 40.0).prop_map(Step::Speed),
        3 => value(-1.0, 1.0).prop_map(Step::Yaw),
        2 => (value(0.0, 360.0), value(0.1, 20.0), any::<bool>(), any::<bool>())
            .prop_map(|(h, s, d, t)| Step::Heading(h, s, d, t)),
        2 => (
            value(-300.0, 300.0),
            value(-300.0, 300.0),
            proptest::option::of(value(0.0, 40.0)),
            proptest::option::of(value(0.0, 360.0)),
            proptest::option::of(value(0.1, 50.0)),
            proptest::bool::weighted(0.1),
        )
            .prop_map(|(e, n, sp, c, sg, far)| Step::Fix(e, n, sp, c, sg, far)),
    ]
}

/// Time increments: mostly small, sometimes zero, negative or a long gap.
fn dt() -> impl Strategy<Value = f64> {
    prop_oneof![
        10 => 0.0..0.5f64,
        1 => Just(0.0),
        1 => -2.0..0.0f64,
        1 => 1.0..60.0f64,
    ]
}

fn to_input(t: f64, s: &Step) -> Input {
    match *s {
        Step::Speed(v) => Input::Speed { t_s: t, mps: v },
        Step::Yaw(w) => Input::YawRate { t_s: t, rad_s: w },
        Step::Heading(h, sg, dist, tilt) => Input::Heading(HeadingObs {
            t_s: t,
            heading: Heading::Magnetic(MagneticHeading::from_deg(h)),
            sigma_deg: sg,
            flags: CompassFlags {
                magnetic_disturbance: dist,
                tilt_unreliable: tilt,
                ..CompassFlags::default()
            },
        }),
        Step::Fix(e, n, sp, c, sg, far) => {
            let (lat, lon) = if far {
                (-33.9, 151.2)
            } else {
                (48.0 + n / 111_000.0, 11.0 + e / 74_000.0)
            };
            let mut f = GnssFix::new(t, lat, lon);
            f.speed_mps = sp;
            f.course_deg = c;
            f.sigma_m = sg;
            if sg.is_some_and(|s| s > 45.0) {
                f.kind = FixKind::Dr;
            }
            Input::Fix(f)
        }
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: 64, ..ProptestConfig::default() })]

    #[test]
    fn state_stays_healthy_and_rejections_change_nothing(
        steps in proptest::collection::vec((dt(), step()), 1..200)
    ) {
        let mut f = Fusion::new(FusionSettings::default()).unwrap();
        // Start moving north so that most runs initialise.
        let mut t = 0.0;
        for i in 0..3 {
            let mut fix = GnssFix::new(t, 48.0 + 1e-4 * i as f64, 11.0);
            fix.speed_mps = Some(11.0);
            fix.course_deg = Some(0.0);
            f.push(&Input::Fix(fix));
            t += 1.0;
        }
        for (d, s) in &steps {
            t += d;
            let input = to_input(t, s);
            let before = f.state().copied();
            let outcome = f.push(&input);
            if let Some(st) = f.state() {
                prop_assert!(st.is_healthy(), "unhealthy after {input:?}: {st:?}");
            }
            if let Outcome::Rejected(why) = outcome {
                prop_assert_eq!(f.state().copied(), before, "{:?} changed the state", why);
            }
            for dt_est in [0.0, 5.0] {
                if let Some(e) = f.estimate(t + dt_est) {
                    let vals = [e.lat_deg, e.lon_deg, e.heading_deg, e.speed_mps, e.sigma_e_m,
                        e.sigma_n_m, e.radius95_m, e.since_fix_s, e.dist_since_fix_m,
                        e.heading_sigma_deg];
                    prop_assert!(vals.iter().all(|v| v.is_finite()), "{e:?}");
                    prop_assert!((0.0..360.0).contains(&e.heading_deg));
                }
            }
        }
        // Every input was counted once as accepted or rejected, or ignored.
        let c = f.counters();
        let counted = [c.gnss, c.heading, c.speed, c.yaw_rate]
            .iter()
            .map(|s| s.accepted + s.rejected)
            .sum::<u64>();
        prop_assert!(counted <= steps.len() as u64 + 3);
    }
}

#[test]
fn a_long_gap_is_subdivided_and_stays_finite() {
    let mut f = Fusion::new(FusionSettings::default()).unwrap();
    for i in 0..3 {
        let mut fix = GnssFix::new(i as f64, 48.0 + 1e-4 * i as f64, 11.0);
        fix.speed_mps = Some(11.0);
        fix.course_deg = Some(0.0);
        f.push(&Input::Fix(fix));
    }
    // One hour without input, then a speed reading.
    assert_eq!(
        f.push(&Input::Speed {
            t_s: 3602.0,
            mps: 11.0
        }),
        Outcome::Accepted
    );
    let st = f.state().unwrap();
    assert!(st.is_healthy());
    let e = f.estimate(3602.0).unwrap();
    assert!(e.radius95_m.is_finite() && e.radius95_m > 1000.0, "{e:?}");
    // A duplicate time stamp is not a prediction step; an older one is stale.
    assert_eq!(
        f.push(&Input::Speed {
            t_s: 3602.0,
            mps: 11.0
        }),
        Outcome::Accepted
    );
    assert!(matches!(
        f.push(&Input::Speed {
            t_s: 3000.0,
            mps: 11.0
        }),
        Outcome::Rejected(deadreckon::filter::Rejection::Stale)
    ));
}

/// A drive of `secs` seconds: speed and gyro at 10 Hz, a fix every second with noise.
fn smoothing_drive(v_mps: f64, turns: &[f64], noise_m: &[(f64, f64)], sigma_m: f64) -> Vec<Record> {
    let (lat0, lon0) = (48.1, 11.5);
    let m_per_deg = 111_320.0;
    let (mut e, mut n, mut psi) = (0.0f64, 0.0f64, 0.3f64);
    let mut out = Vec::new();
    let steps = turns.len() * 10;
    for k in 0..=steps {
        let t = k as f64 * 0.1;
        let w = turns[(k / 10).min(turns.len() - 1)];
        out.push(Record::Spd { t_s: t, mps: v_mps });
        out.push(Record::Gyr {
            t_s: t,
            rad_s: [0.0, 0.0, w],
        });
        if k % 10 == 0 {
            let (de, dn) = noise_m[(k / 10) % noise_m.len()];
            let mut f = GnssFix::new(
                t,
                lat0 + (n + dn) / m_per_deg,
                lon0 + (e + de) / (m_per_deg * lat0.to_radians().cos()),
            );
            f.sigma_m = Some(sigma_m);
            f.speed_mps = Some(v_mps);
            f.course_deg = Some(psi.to_degrees().rem_euclid(360.0));
            out.push(Record::Fix(f));
        }
        psi += w * 0.1;
        e += v_mps * psi.sin() * 0.1;
        n += v_mps * psi.cos() * 0.1;
    }
    out
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(24))]

    /// With no outage and no rejection, the smoothed uncertainty is never larger than the
    /// forward one, and the smoothed track is finite throughout.
    #[test]
    fn smoothing_never_widens_the_uncertainty(
        v in 3.0..30.0f64,
        turns in proptest::collection::vec(-0.15..0.15f64, 30..90),
        noise in proptest::collection::vec((-2.0..2.0f64, -2.0..2.0f64), 5..20),
        sigma in 1.0..4.0f64,
        every in prop_oneof![Just(1.0), Just(0.5), Just(0.3)],
    ) {
        let records = smoothing_drive(v, &turns, &noise, sigma);
        let grid = Grid::new(every).unwrap();
        let cfg = PipelineConfig::default();
        let nav = AnyNavigator::Fusion(Fusion::new(FusionSettings::default()).unwrap());
        let dr = DeadReckoner::with_schedule(cfg.clone(), nav, grid).unwrap();
        let input = || records.iter().cloned().map(Ok::<_, Infallible>);
        let forward: Vec<Sample> = Replay::new(input(), dr).map(Result::unwrap).collect();
        let fusion = Fusion::new(FusionSettings::default()).unwrap();
        let smoothed: Vec<Sample> = SmoothedReplay::new(input(), cfg, fusion, grid)
            .unwrap()
            .map(Result::unwrap)
            .collect();
        prop_assert_eq!(forward.len(), smoothed.len());
        prop_assert!(!forward.is_empty());
        // No rejection once the filter runs (the first fix of the acquisition may be).
        let rejected = |s: &Sample| {
            let c = &s.estimate.counters;
            c.gnss.rejected + c.speed.rejected + c.yaw_rate.rejected
        };
        prop_assume!(rejected(&forward[0]) == rejected(&forward[forward.len() - 1]));
        for (f, s) in forward.iter().zip(&smoothed) {
            let (f, s) = (&f.estimate, &s.estimate);
            prop_assert_eq!(f.t_s, s.t_s);
            prop_assert_eq!(f.mode, s.mode);
            prop_assert_eq!(f.since_fix_s, s.since_fix_s);
            for v in [s.lat_deg, s.lon_deg, s.heading_deg, s.speed_mps, s.sigma_e_m, s.sigma_n_m, s.radius95_m, s.heading_sigma_deg] {
                prop_assert!(v.is_finite());
            }
            let tol = 1e-9;
            prop_assert!(s.sigma_e_m <= f.sigma_e_m + tol, "{} > {} at {}", s.sigma_e_m, f.sigma_e_m, f.t_s);
            prop_assert!(s.sigma_n_m <= f.sigma_n_m + tol, "{} > {} at {}", s.sigma_n_m, f.sigma_n_m, f.t_s);
            prop_assert!(s.radius95_m <= f.radius95_m + tol, "{} > {} at {}", s.radius95_m, f.radius95_m, f.t_s);
            prop_assert!(s.heading_sigma_deg <= f.heading_sigma_deg + tol);
        }
    }
}
