//! Property tests of the fusion filter: any sequence of inputs keeps the state finite with a
//! symmetric positive-definite covariance, estimates never carry NaN, and a rejected input
//! leaves the state exactly as it was.

use deadreckon::compass::CompassFlags;
use deadreckon::filter::{Fusion, FusionSettings, HeadingObs, Input, Navigator, Outcome};
use deadreckon::gnss::{FixKind, GnssFix};
use proptest::prelude::*;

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
            heading_deg: h,
            is_true: false,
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
