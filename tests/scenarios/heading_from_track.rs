//! The heading from the track of the fixes (`filter::fusion::track`): a car with a speed
//! sensor and a gyro, no compass, fixes without course, coarse fixes (1e-4°, like the GENIVI
//! log: ~11 m north, ~7 m east) whose first displacement says nothing or points the wrong
//! way. The filter must end with the right heading and a bounded error.

use deadreckon::filter::{Fusion, FusionSettings, Input, Navigator, ResetReason};
use deadreckon::geodesy::{Geodetic, LocalFrame};
use deadreckon::gnss::GnssFix;

const SPEED_MPS: f64 = 14.0;
const HEADING0_DEG: f64 = 150.0;
const TURN_AT_S: f64 = 60.0;
const TURN_RATE_DPS: f64 = 15.0;
const TURN_S: f64 = 6.0; // 90° to the right
const END_S: f64 = 150.0;

fn frame() -> LocalFrame {
    LocalFrame::new(Geodetic {
        lat_deg: 48.2266,
        lon_deg: 11.5865,
        height_m: 0.0,
    })
}

fn quantise(x: f64) -> f64 {
    (x * 1e4).round() / 1e4
}

/// Runs the drive; the first fix is moved `first_ahead_m` along the track (a receiver still
/// settling). Returns the filter and the truth at the end.
fn run(sigma_m: f64, first_ahead_m: f64) -> (Fusion, (f64, f64, f64)) {
    let fr = frame();
    let mut nav = Fusion::new(FusionSettings::default()).unwrap();
    // Sensors at 50 Hz, fixes at 1 Hz; the truth is integrated once, in order.
    let dt = 0.02;
    let steps = (END_S / dt).round() as usize;
    let (mut psi, mut e, mut n) = (HEADING0_DEG, 0.0, 0.0);
    let mut end = (psi, e, n);
    for i in 0..=steps {
        let t = i as f64 * dt;
        let rate = if (TURN_AT_S..TURN_AT_S + TURN_S).contains(&t) {
            TURN_RATE_DPS
        } else {
            0.0
        };
        nav.push(&Input::Speed {
            t_s: t,
            mps: SPEED_MPS,
        });
        nav.push(&Input::YawRate {
            t_s: t,
            rad_s: rate.to_radians(),
        });
        if i % 50 == 0 {
            let (mut fe, mut fn_) = (e, n);
            if i == 0 {
                let r = HEADING0_DEG.to_radians();
                fe += first_ahead_m * r.sin();
                fn_ += first_ahead_m * r.cos();
            }
            let (lat, lon) = fr.en_to_lat_lon(fe, fn_);
            let mut fix = GnssFix::new(t, quantise(lat), quantise(lon));
            fix.sigma_m = Some(sigma_m);
            nav.push(&Input::Fix(fix));
        }
        end = (psi, e, n);
        let pm = (psi + 0.5 * rate * dt).to_radians();
        e += SPEED_MPS * pm.sin() * dt;
        n += SPEED_MPS * pm.cos() * dt;
        psi += rate * dt;
    }
    (nav, end)
}

fn check_end(nav: &Fusion, (psi, e, n): (f64, f64, f64), label: &str) {
    let est = nav.estimate(END_S).expect("initialised");
    let err_deg = (est.heading_deg - psi.rem_euclid(360.0) + 540.0).rem_euclid(360.0) - 180.0;
    let (ee, en) = frame().lat_lon_to_en(est.lat_deg, est.lon_deg);
    let err_m = (ee - e).hypot(en - n);
    println!(
        "{label}: heading {:.1}° (truth {:.1}°), error {err_deg:.2}°, position error {err_m:.1} m, \
         speed {:.2}, resets {}",
        est.heading_deg,
        psi.rem_euclid(360.0),
        est.speed_mps,
        est.counters.resets
    );
    assert!(err_deg.abs() < 5.0, "{label}: heading error {err_deg:.1}°");
    assert!(err_m < 30.0, "{label}: position error {err_m:.1} m");
    assert!(est.heading_sigma_deg < 10.0, "{label}: {est:?}");
    assert!(est.speed_mps > 0.0, "{label}: drives forward");
}

/// 11 m fixes 14 m apart: the first displacement gives no heading; the filter starts with it
/// unknown and takes it from the track once the fixes are far enough apart.
#[test]
fn heading_starts_from_the_track_of_coarse_fixes() {
    let (nav, end) = run(11.0, 0.0);
    check_end(&nav, end, "coarse fixes");
    // Never a large jump after the start: the heading was right from the track on.
    let (events, _) = nav.resets();
    for ev in events {
        assert!(
            ev.t_s < 30.0 || ev.jump_m < 60.0,
            "late reset {ev:?}: the heading did not hold"
        );
    }
}

/// 4 m fixes, the first one 70 m ahead: the first displacement points backwards (326°
/// where the road runs 150°) and is long enough (56 m) to start the heading from it. The fixes then
/// disagree with the dead-reckoned track; the reset that follows takes the heading from them.
#[test]
fn a_reversed_start_is_turned_round_by_the_disagreeing_fixes() {
    let (nav, end) = run(4.0, 70.0);
    check_end(&nav, end, "reversed start");
    let (events, _) = nav.resets();
    let events: Vec<_> = events.collect();
    assert!(
        events
            .iter()
            .any(|ev| ev.reason == ResetReason::HeadingFromTrack && ev.t_s < 30.0),
        "{events:?}"
    );
}
