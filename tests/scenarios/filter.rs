//! Scenario tests of the fusion filter on synthetic drives: each ends in a drift budget and a
//! check that radius95 covers the error. The generator is `tests/common/src/drive.rs`.

use common::drive::*;
use deadreckon::filter::{Fusion, FusionSettings, Input, Mode, Navigator, Outcome, Rejection};

fn fusion() -> Fusion {
    Fusion::new(FusionSettings::default()).unwrap()
}

fn straight(dur_s: f64, accel: f64) -> Phase {
    Phase {
        dur_s,
        accel_mps2: accel,
        yaw_rate_rad_s: 0.0,
    }
}

fn turn(deg: f64, rate_deg_s: f64) -> Phase {
    Phase {
        dur_s: (deg / rate_deg_s).abs(),
        accel_mps2: 0.0,
        yaw_rate_rad_s: rate_deg_s.to_radians() * deg.signum(),
    }
}

/// Sensors as a car has them, with typical errors (the filter learns them before the outage).
fn car() -> Sensors {
    Sensors {
        speed_scale: 1.02,
        gyro_bias_rad_s: 0.3f64.to_radians(),
        gyro_bias_walk_rad_s_per_sqrt_s: 0.0015f64.to_radians(),
        gyro_scale_error: 0.01,
        compass_bias_deg: 3.0,
        compass_deviation_deg: [2.0, -1.5, 1.0, 0.5],
        compass_accel_deg_per_mps2: 10.0,
        gnss_latency_s: 0.15,
        speed_cutoff_mps: 0.4,
        speed_quantum_mps: 0.1 / 3.6,
        ..Sensors::default()
    }
}

/// A warm-up that makes everything observable: a loop of four turns at city speed.
fn warm_up() -> Vec<Phase> {
    let mut p = vec![straight(3.0, 0.0), straight(8.0, 1.5)];
    for _ in 0..2 {
        for _ in 0..4 {
            p.push(straight(15.0, 0.0));
            p.push(straight(4.0, -1.5));
            p.push(turn(90.0, 25.0));
            p.push(straight(4.0, 1.5));
        }
    }
    p.push(straight(20.0, 0.0));
    p
}

/// Runs `phases` after the warm-up with a 60 s outage starting right after the warm-up; returns
/// the score and the filter.
fn outage_run(extra: &[Phase], s: Sensors, seed: u64) -> (Score, Fusion, Vec<(f64, f64)>) {
    let (d, outages) = outage_drive(extra, s, seed);
    let mut f = fusion();
    let sc = run(&mut f, &d, &outages);
    (sc, f, outages)
}

/// The drive of [`outage_run`] and its outage.
fn outage_drive(extra: &[Phase], s: Sensors, seed: u64) -> (Drive, Vec<(f64, f64)>) {
    let mut phases = warm_up();
    let t0: f64 = phases.iter().map(|p| p.dur_s).sum();
    phases.extend_from_slice(extra);
    phases.push(straight(30.0, 0.0));
    let truth = integrate(&phases, 40.0);
    let outages = vec![(t0 + 5.0, t0 + 65.0)];
    let s = Sensors {
        outages: outages.clone(),
        ..s
    };
    (sense(&truth, &s, seed), outages)
}

/// Two right-angle turns, braking into and accelerating out of the first.
fn two_turns() -> [Phase; 7] {
    [
        straight(10.0, 0.0),
        straight(4.0, -1.5),
        turn(90.0, 20.0),
        straight(4.0, 1.5),
        straight(15.0, 0.0),
        turn(-90.0, 20.0),
        straight(25.0, 0.0),
    ]
}

fn check(label: &str, sc: &Score, budget_pct: f64) {
    assert_eq!(sc.ends.len(), 1, "{label}: outage not scored");
    let (err, dist) = sc.ends[0];
    let pct = 100.0 * err / dist;
    println!(
        "{label}: end error {err:.2} m over {dist:.0} m = {pct:.2}%, covered {}/{}",
        sc.covered, sc.epochs
    );
    assert!(
        pct < budget_pct,
        "{label}: drift {pct:.2}% over budget {budget_pct}%"
    );
    assert!(
        sc.covered as f64 >= 0.9 * sc.epochs as f64,
        "{label}: radius95 covered {}/{}",
        sc.covered,
        sc.epochs
    );
}

#[test]
fn straight_road_tunnel() {
    let (sc, f, _) = outage_run(&[straight(80.0, 0.0)], car(), 1);
    check("straight tunnel", &sc, 1.0);
    let l = f.learned().unwrap();
    assert!((l.speed_scale - 1.02).abs() < 0.003, "{l:?}");
    assert!((l.heading_bias_deg - 3.0).abs() < 2.0, "{l:?}");
    assert!((l.gyro_bias_rad_s.to_degrees() - 0.3).abs() < 0.05, "{l:?}");
}

#[test]
fn turns_in_the_tunnel() {
    let (sc, _, _) = outage_run(&two_turns(), car(), 2);
    check("turns", &sc, 1.5);
}

#[test]
fn stop_and_go_in_the_tunnel() {
    let extra = [
        straight(10.0, 0.0),
        straight(8.0, -1.5),
        straight(15.0, 0.0),
        straight(8.0, 1.5),
        straight(30.0, 0.0),
    ];
    let (sc, f, _) = outage_run(&extra, car(), 3);
    check("stop and go", &sc, 1.5);
    // Stopped: the heading is held.
    assert!(f.counters().speed.rejected == 0);
}

#[test]
fn sideways_phone() {
    let s = Sensors {
        compass_bias_deg: 90.0,
        ..car()
    };
    let extra = [straight(20.0, 0.0), turn(90.0, 20.0), straight(40.0, 0.0)];
    let (sc, f, _) = outage_run(&extra, s, 4);
    check("sideways phone", &sc, 1.5);
    let l = f.learned().unwrap();
    assert!((l.heading_bias_deg - 90.0).abs() < 2.0, "{l:?}");
}

#[test]
fn speed_scale_three_percent_and_gyro_bias() {
    let s = Sensors {
        speed_scale: 0.97,
        gyro_bias_rad_s: 0.8f64.to_radians(),
        ..car()
    };
    let (sc, f, _) = outage_run(
        &[straight(30.0, 0.0), turn(-90.0, 20.0), straight(30.0, 0.0)],
        s,
        5,
    );
    check("speed scale 3% + gyro bias", &sc, 1.0);
    let l = f.learned().unwrap();
    assert!((l.speed_scale - 0.97).abs() < 0.003, "{l:?}");
    assert!((l.gyro_bias_rad_s.to_degrees() - 0.8).abs() < 0.05, "{l:?}");
}

#[test]
fn multipath_jumps_are_rejected() {
    // Jumps of 40–80 m for 1–5 epochs in GNSS mode, no outage.
    let phases = warm_up();
    let truth = integrate(&phases, 10.0);
    let s = Sensors {
        jumps: vec![
            (100.0, 3.0, 60.0, 0.0),
            (130.0, 1.0, 0.0, -80.0),
            (160.0, 5.0, -40.0, 30.0),
        ],
        ..car()
    };
    let d = sense(&truth, &s, 6);
    let mut f = fusion();
    let sc = run(&mut f, &d, &[]);
    let c = f.counters();
    println!(
        "multipath: max GNSS-mode error {:.2} m, {c:?}",
        sc.max_gnss_err_m
    );
    assert!(c.gnss.rejected >= 9, "{c:?}");
    assert!(sc.max_gnss_err_m < 5.0, "{}", sc.max_gnss_err_m);
    assert_eq!(c.resets, 0);
}

#[test]
fn bogus_fix_after_the_tunnel_is_rejected() {
    let mut phases = warm_up();
    let t0: f64 = phases.iter().map(|p| p.dur_s).sum();
    phases.push(straight(100.0, 0.0));
    let truth = integrate(&phases, 40.0);
    let outages = vec![(t0 + 5.0, t0 + 65.0)];
    // The first fix after the outage lands in Sydney.
    let s = Sensors {
        outages: outages.clone(),
        bogus: vec![t0 + 65.0],
        ..car()
    };
    let d = sense(&truth, &s, 7);
    let mut f = fusion();
    let mut saw_bogus = false;
    for input in &d.inputs {
        let out = f.push(input);
        if let Input::Fix(fix) = input {
            if fix.lat_deg < 0.0 {
                saw_bogus = true;
                assert_eq!(out, Outcome::Rejected(Rejection::ImplausibleMotion));
            }
        }
    }
    assert!(saw_bogus);
    let sc = run(&mut fusion(), &d, &outages);
    check("bogus fix after tunnel", &sc, 1.0);
    let est = f.estimate(truth.last().unwrap().t_s).unwrap();
    assert_eq!(est.mode, Mode::Gnss);
    assert!(sc.max_gnss_err_m < 5.0 && sc.max_jump_m < 5.0, "{sc:?}");
}

#[test]
fn reverse_gear() {
    // Drive, stop, reverse 20 s at 2 m/s, stop, drive on; a tunnel over the reverse.
    let extra = [
        straight(10.0, 0.0),
        straight(8.0, -1.5),
        straight(3.0, 0.0),
        straight(2.0, -1.0),
        straight(15.0, 0.0),
        straight(2.0, 1.0),
        straight(3.0, 0.0),
        straight(8.0, 1.5),
        straight(20.0, 0.0),
    ];
    let (sc, f, _) = outage_run(&extra, car(), 8);
    check("reverse", &sc, 2.0);
    assert_eq!(f.counters().resets, 0);
}

#[test]
fn persistent_offset_ends_in_a_logged_reset() {
    // The receiver jumps 200 m and stays there: after `reset_after_s` the filter follows.
    let mut phases = warm_up();
    phases.push(straight(60.0, 0.0));
    let truth = integrate(&phases, 0.0);
    let s = Sensors {
        jumps: vec![(120.0, 1e9, 200.0, 0.0)],
        ..car()
    };
    let d = sense(&truth, &s, 9);
    let mut f = fusion();
    let mut first_reset_t = None;
    for input in &d.inputs {
        f.push(input);
        if first_reset_t.is_none() && f.counters().resets > 0 {
            first_reset_t = Some(input.t_s());
        }
    }
    let t_reset = first_reset_t.expect("never reset");
    let (events, n) = f.resets();
    let ev: Vec<_> = events.collect();
    println!("reset at {t_reset}: {ev:?}");
    assert_eq!(n, 1);
    assert!(t_reset - 120.0 <= 1.0 + f.settings().reset_after_s + 2.0);
    assert!((ev[0].jump_m - 200.0).abs() < 20.0);
    // Afterwards the estimate follows the (offset) fixes again.
    let tl = truth.last().unwrap();
    let est = f.estimate(tl.t_s).unwrap();
    let (e, n) = d.frame.lat_lon_to_en(est.lat_deg, est.lon_deg);
    assert!(((e - tl.e_m - 200.0).powi(2) + (n - tl.n_m).powi(2)).sqrt() < 10.0);
    assert_eq!(est.mode, Mode::Gnss);
}

#[test]
fn disturbed_compass_is_skipped() {
    let mut phases = warm_up();
    phases.push(straight(40.0, 0.0));
    let truth = integrate(&phases, 0.0);
    let t0: f64 = warm_up().iter().map(|p| p.dur_s).sum();
    let outages = vec![(t0, t0 + 35.0)];
    let s = Sensors {
        gyro: false,
        outages: outages.clone(),
        disturbed: vec![(t0 + 5.0, t0 + 15.0)],
        ..car()
    };
    let d = sense(&truth, &s, 10);
    let mut f = fusion();
    let sc = run(&mut f, &d, &outages);
    assert!(f.counters().heading.rejected >= 190, "{:?}", f.counters());
    check("disturbed compass", &sc, 2.0);
}

#[test]
fn gnss_only_extrapolates_a_curve_better_than_a_straight_line() {
    // A steady 90°-per-minute curve through a 20 s outage. With GNSS alone the turn rate is
    // mean-reverting (real turns decorrelate within about a second), so the filter carries
    // only part of the turn: a straight line at the last course is off by 62 m over the
    // 240 m arc (26 %); the filter must do better.
    let phases = [
        straight(3.0, 0.0),
        straight(6.0, 2.0),
        straight(20.0, 0.0),
        Phase {
            dur_s: 120.0,
            accel_mps2: 0.0,
            yaw_rate_rad_s: 1.5f64.to_radians(),
        },
    ];
    let truth = integrate(&phases, 0.0);
    let outages = vec![(100.0, 120.0)];
    let s = Sensors {
        speed: false,
        gyro: false,
        compass: false,
        gnss_hz: 5.0,
        outages: outages.clone(),
        ..Sensors::default()
    };
    let d = sense(&truth, &s, 11);
    let mut f = fusion();
    let sc = run(&mut f, &d, &outages);
    // Measured: 22.4 %, the radius covering every epoch.
    check("gnss only", &sc, 25.0);
}

#[test]
fn gnss_and_speed_straight() {
    let s = Sensors {
        gyro: false,
        compass: false,
        ..car()
    };
    let (sc, _, _) = outage_run(&[straight(80.0, 0.0)], s, 12);
    // No heading sensor: the heading is held from the course at the outage start.
    check("gnss + speed, straight", &sc, 3.0);
}

#[test]
fn gnss_and_compass() {
    let s = Sensors {
        gyro: false,
        speed: false,
        compass_accel_deg_per_mps2: 0.0,
        ..car()
    };
    let (sc, _, _) = outage_run(&[straight(80.0, 0.0)], s, 13);
    check("gnss + compass, straight", &sc, 2.0);
}

#[test]
fn modes_through_an_outage() {
    let (_, _, _) = outage_run(&[straight(80.0, 0.0)], car(), 14);
    let mut phases = warm_up();
    let t0: f64 = phases.iter().map(|p| p.dur_s).sum();
    phases.push(straight(200.0, 0.0));
    let truth = integrate(&phases, 0.0);
    let outages = vec![(t0, t0 + 150.0)];
    let s = Sensors {
        compass: false,
        outages: outages.clone(),
        ..car()
    };
    let d = sense(&truth, &s, 14);
    let mut f = fusion();
    assert!(f.estimate(0.0).is_none());
    let mut modes = Vec::new();
    for input in &d.inputs {
        f.push(input);
        if let Some(e) = f.estimate(input.t_s()) {
            if modes.last() != Some(&e.mode) {
                modes.push(e.mode);
            }
            if e.mode == Mode::Dr {
                assert!(e.since_fix_s > 2.0 && e.dist_since_fix_m > 0.0);
            }
        }
    }
    println!("modes {modes:?}");
    assert_eq!(modes[0], Mode::Gnss);
    assert!(modes.contains(&Mode::Dr));
    assert!(modes.contains(&Mode::Degraded));
    assert_eq!(*modes.last().unwrap(), Mode::Gnss);
}

/// A 100 Hz speed sensor and gyro: batched into 0.1 s means (the default) the filter drifts
/// as little as fusing every sample, and counts every sample.
#[test]
fn batched_100_hz_motion_matches_sample_by_sample() {
    let s = Sensors {
        speed_hz: 100.0,
        gyro_hz: 100.0,
        ..car()
    };
    let (d, outages) = outage_drive(&two_turns(), s, 2);
    let n_speed = d
        .inputs
        .iter()
        .filter(|i| matches!(i, Input::Speed { .. }))
        .count() as u64;
    let mut ends = Vec::new();
    let mut counted = Vec::new();
    for window_s in [0.0, 0.1] {
        let mut f = Fusion::new(FusionSettings {
            motion_window_s: window_s,
            ..FusionSettings::default()
        })
        .unwrap();
        let sc = run(&mut f, &d, &outages);
        check(&format!("100 Hz, window {window_s} s"), &sc, 1.5);
        let c = f.counters().speed;
        // Every sample after the initialisation is counted (the first ones are ignored).
        assert!(
            c.accepted + c.rejected > n_speed * 99 / 100,
            "{c:?} of {n_speed}"
        );
        assert!(c.rejected < n_speed / 100, "{c:?}");
        counted.push(c.accepted + c.rejected);
        ends.push(sc.ends[0].0);
    }
    assert_eq!(counted[0], counted[1], "both count every sample");
    assert!(
        (ends[0] - ends[1]).abs() < 1.0,
        "end errors {ends:?} m: sample by sample vs batched"
    );
}

/// Samples waiting in a batch already count in the estimate, and a speed glitch is rejected
/// on its own without entering the batch.
#[test]
fn waiting_samples_count_and_glitches_are_gated() {
    let mut f = fusion();
    let mut t = 0.0;
    for i in 0..5 {
        let mut fix = deadreckon::gnss::GnssFix::new(t, 48.0 + 9e-5 * i as f64, 11.0);
        fix.speed_mps = Some(10.0);
        fix.course_deg = Some(0.0);
        f.push(&Input::Speed { t_s: t, mps: 10.0 });
        f.push(&Input::Fix(fix));
        t += 1.0;
    }
    let t_state = f.state().unwrap().t_s;
    // Speed up to 10.4 m/s in 100 Hz samples inside one window.
    for k in 1..=5 {
        let outcome = f.push(&Input::Speed {
            t_s: t_state + 0.01 * k as f64,
            mps: 10.4,
        });
        assert_eq!(outcome, Outcome::Accepted);
    }
    assert_eq!(
        f.state().unwrap().t_s,
        t_state,
        "the batch is still waiting"
    );
    let est = f.estimate(t_state + 0.05).unwrap();
    assert!(est.speed_mps > 10.2, "the waiting samples count: {est:?}");
    // A 40 m/s glitch among them is rejected by its own gate.
    let glitch = f.push(&Input::Speed {
        t_s: t_state + 0.06,
        mps: 40.0,
    });
    assert!(
        matches!(glitch, Outcome::Rejected(Rejection::Gate { .. })),
        "{glitch:?}"
    );
    assert_eq!(f.counters().speed.rejected, 1);
}
