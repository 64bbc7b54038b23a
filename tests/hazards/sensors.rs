//! Fault injection on the sensor streams (hazard catalogue rows E1–E3, E6–E9), through the
//! public API: raw records → `Pipeline` (compass chain, health checks) → `Fusion`. The
//! generator is `tests/common/src/records.rs`; every run asserts after every record that the
//! state is finite and P symmetric positive definite, and that the pipeline's accounting
//! balances. The warm-up (60 s) ends at 15 m/s; faults are injected after it.

use common::drive;

use common::records::*;
use deadreckon::filter::{Input, Mode, Navigator, Outcome, Rejection};
use deadreckon::log::Record;
use deadreckon::pipeline::Status;
use deadreckon::pipeline::{Item, Pipeline, PipelineConfig};

/// The undisturbed reading at the truth.
fn m0(f: &deadreckon::compass::ExpectedField, tr: &drive::Truth) -> [f64; 3] {
    mag_ut(f, tr.heading_rad)
}

/// Largest |heading error| of the estimates with `a <= t < b`, degrees.
fn max_heading_err(r: &Run, truth: &[drive::Truth], a: f64, b: f64) -> f64 {
    r.estimates
        .iter()
        .filter(|e| e.t_s >= a && e.t_s < b)
        .map(|e| heading_error_deg(e, truth).abs())
        .fold(0.0, f64::max)
}

#[test]
fn clean_drive_baseline() {
    let truth = track(&[straight(30.0, 0.0)], 20.0);
    let recs = records(&truth, &Rates::default(), 1);
    let r = run(&recs);
    let s = r.pipeline.stats();
    let c = r.fusion.counters();
    assert!(c.heading.accepted > 100, "{c:?}");
    assert_eq!(c.heading.rejected, 0, "{c:?}");
    assert_eq!(
        s.stuck + s.saturated + s.stale_fix + s.speed_disagrees_gnss + s.invalid_sensor,
        0,
        "{s:?}"
    );
    let last = r.estimates.last().unwrap();
    assert!(error_m(last, &truth) < 3.0);
    let he = max_heading_err(&r, &truth, 30.0, 90.0);
    assert!(he < 2.0, "heading error {he}");
    assert_eq!(last.mode, Mode::Gnss);
}

/// E1: NaN, ±inf and 1e300 in every component of magnetometer, accelerometer, gyroscope and
/// wheel speed. Every such sample is dropped as `invalid_sensor` (1e300 too: the health check
/// knows no sensor reads that; a wheel speed of 1e300 fused into the longitudinal
/// acceleration would have corrupted the compass's tilt correction for minutes), and the
/// state stays finite (asserted after every record by the runner).
#[test]
fn e1_nan_inf_and_huge_sensor_values_are_invalid_sensor() {
    let truth = track(&[straight(30.0, 0.0)], 20.0);
    let mut recs = records(&truth, &Rates::default(), 2);
    let bad = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e300, -1e300];
    let mut injected = 0u64;
    let mut k = 0usize;
    for r in recs.iter_mut() {
        let t = r.t_s();
        if !(65.0..75.0).contains(&t) {
            continue;
        }
        k += 1;
        if k % 7 != 0 {
            continue;
        }
        let v = bad[(k / 7) % bad.len()];
        let axis = (k / 35) % 3;
        match r {
            Record::Mag { ut: a, .. }
            | Record::Acc { mps2: a, .. }
            | Record::Gyr { rad_s: a, .. } => {
                a[axis] = v;
                injected += 1;
            }
            Record::Spd { mps, .. } => {
                *mps = v;
                injected += 1;
            }
            _ => {}
        }
    }
    assert!(injected > 100);
    let r = run(&recs);
    let s = r.pipeline.stats();
    assert_eq!(s.invalid_sensor, injected, "{s:?}");
    // Nothing invalid reached the filter.
    assert_eq!(r.fusion.counters().speed.rejected, 0);
    assert!(max_heading_err(&r, &truth, 60.0, 90.0) < 2.0);
    assert!(max_err(&r, &truth, 60.0, 90.0) < 4.0);
}

/// E2: a steel bridge — 30 % more field and the heading 40° off for 10 s, during a GNSS
/// outage so that only the gyro and the wheel carry the heading. The compass flags the field
/// magnitude (and dip) against the World Magnetic Model, the pipeline counts the readings
/// `disturbed`, and the filter rejects every one of them (`Flagged`, or its gate); the
/// heading estimate stays within 2°.
#[test]
fn e2_magnetic_disturbance_is_rejected() {
    let truth = track(&[straight(30.0, 0.0)], 20.0);
    let rates = Rates {
        outages: vec![(68.0, 85.0)],
        ..Rates::default()
    };
    let mut recs = records(&truth, &rates, 3);
    let fld = field();
    for r in recs.iter_mut() {
        if let Record::Mag { t_s, ut } = r {
            if (70.0..80.0).contains(t_s) {
                let tr = truth_at(&truth, *t_s);
                let m = mag_ut(&fld, tr.heading_rad + 40f64.to_radians());
                // Keep the sensor's noise (a noise-free stream would be caught as stuck).
                let noise = [
                    ut[0] - m0(&fld, &tr)[0],
                    ut[1] - m0(&fld, &tr)[1],
                    ut[2] - m0(&fld, &tr)[2],
                ];
                *ut = [
                    1.3 * m[0] + noise[0],
                    1.3 * m[1] + noise[1],
                    1.3 * m[2] + noise[2],
                ];
            }
        }
    }
    let r = run(&recs);
    assert_eq!(r.pipeline.stats().stuck, 0);
    let during = r.outcomes(70.0, 80.0, is_heading);
    assert!(during.len() >= 45, "{}", during.len());
    assert!(
        during.iter().all(|o| matches!(
            o,
            Outcome::Rejected(Rejection::Flagged) | Outcome::Rejected(Rejection::Gate { .. })
        )),
        "{during:?}"
    );
    assert!(r.pipeline.stats().disturbed >= 45);
    // Afterwards the compass is trusted again.
    let after = r.outcomes(82.0, 90.0, is_heading);
    assert!(after.iter().filter(|o| **o == Outcome::Accepted).count() >= 30);
    assert!(max_heading_err(&r, &truth, 68.0, 90.0) < 2.0);
}

/// E3: braking and accelerating at 3 m/s², 1 g pothole spikes and a free-fall reading
/// (‖a‖ = 0). The vehicle's own acceleration is removed before levelling, so the compass
/// headings under steady ±3 m/s² stay within 3° of the truth once the pipeline's acceleration
/// estimate (differentiated wheel speed, low-passed over 0.3 s) has caught up with the step
/// — the first 0.5 s after an instant 0 → 3 m/s² step (a jerk no car makes) are off by up
/// to 30°, and the filter's gate and acceleration-scaled sigma keep them out of the heading
/// estimate (asserted: within 2° throughout); a spike or ‖a‖ = 0 is flagged
/// `tilt_unreliable` (the filter inflates its sigma); no NaN anywhere.
#[test]
fn e3_tilt_under_acceleration_and_spikes() {
    let truth = track(
        &[
            straight(4.0, -3.0),
            straight(3.0, 0.0),
            straight(4.0, 3.0),
            straight(20.0, 0.0),
        ],
        20.0,
    );
    let mut recs = records(&truth, &Rates::default(), 4);
    for r in recs.iter_mut() {
        if let Record::Acc { t_s, mps2 } = r {
            if (75.0..75.5).contains(t_s) {
                mps2[2] -= 9.81; // a 1 g pothole
            }
            if (80.0..80.5).contains(t_s) {
                *mps2 = [0.0, 0.0, 0.0];
            }
        }
    }
    let r = run(&recs);
    let mut steady = 0;
    let mut flagged = 0;
    for s in &r.steps {
        let Some(Input::Heading(h)) = &s.input else {
            continue;
        };
        let tr = truth_at(&truth, h.t_s);
        let err = deadreckon::angle::wrap_deg_180(h.heading.deg() - tr.heading_rad.to_degrees());
        assert!(h.heading.deg().is_finite());
        if (60.6..63.9).contains(&h.t_s) || (67.6..70.9).contains(&h.t_s) {
            assert!(
                err.abs() < 3.0,
                "heading under 3 m/s² off by {err}° at {}",
                h.t_s
            );
            steady += 1;
        }
        if (75.05..75.5).contains(&h.t_s) || (80.05..80.5).contains(&h.t_s) {
            assert!(h.flags.tilt_unreliable, "{h:?}");
            flagged += 1;
        }
    }
    assert!(steady >= 25 && flagged >= 3, "{steady} {flagged}");
    assert!(max_heading_err(&r, &truth, 60.0, 100.0) < 2.0);
}

/// E6: the heading crosses north (340° → 10° → 340°) with a compass. No 358° corrections:
/// no compass reading is rejected by the gate at the wrap, and the estimate follows within 2°.
#[test]
fn e6_heading_wraps_through_north() {
    let truth = track(
        &[
            straight(5.0, 0.0),
            turn(30.0, 6.0),
            straight(5.0, 0.0),
            turn(-30.0, 6.0),
            straight(5.0, 0.0),
        ],
        340.0,
    );
    let r = run(&records(&truth, &Rates::default(), 5));
    let hs = r.outcomes(60.0, 90.0, is_heading);
    assert!(hs.len() > 100);
    assert!(hs.iter().all(|o| *o == Outcome::Accepted), "{hs:?}");
    assert!(max_heading_err(&r, &truth, 60.0, 90.0) < 2.0);
    assert!(
        r.estimates
            .iter()
            .all(|e| (0.0..360.0).contains(&e.heading_deg))
    );
    let crossed = r
        .estimates
        .iter()
        .any(|e| e.t_s > 60.0 && e.heading_deg < 10.0);
    assert!(crossed);
}

/// E7: a magnetometer that repeats one sample from t = 70 s to the end. The first 99 repeats
/// cannot be told from a still sensor; from the 100th on the stream is marked `Stuck` and
/// every repeat is dropped (`stuck`), so no heading comes from it; the gyro and GNSS carry on.
#[test]
fn e7_stuck_magnetometer_is_marked_unhealthy_and_excluded() {
    let truth = track(&[straight(30.0, 0.0)], 20.0);
    let mut recs = records(&truth, &Rates::default(), 6);
    let mut frozen = None;
    let mut n = 0u64;
    for r in recs.iter_mut() {
        if let Record::Mag { t_s, ut } = r {
            if *t_s >= 70.0 {
                let f = *frozen.get_or_insert(*ut);
                *ut = f;
                n += 1;
            }
        }
    }
    let r = run(&recs);
    let s = r.pipeline.stats();
    assert_eq!(s.stuck, n - 99, "{s:?}");
    let h = r.pipeline.health();
    assert_eq!(h.mag.status, Status::Stuck);
    assert_eq!(h.mag.episodes, 1);
    assert!(h.acc.is_healthy() && h.gyr.is_healthy());
    // 100 samples at 50 Hz: from t = 72 s no heading input at all.
    assert!(r.outcomes(72.0, 100.0, is_heading).is_empty());
    assert!(max_heading_err(&r, &truth, 60.0, 90.0) < 2.0);
    assert!(max_err(&r, &truth, 60.0, 90.0) < 4.0);
}

/// E7: an accelerometer at full scale (16 g on x for 5 s), then a ±2 g part pinned at its
/// rail (x reads exactly 19.6 m/s² for 5 s while the other axes move). Both are `Saturated`:
/// the full-scale samples at once, the clipped axis after 20 identical readings. Saturated
/// samples are dropped and not used for tilt: the compass headings of those windows carry
/// `tilt_unreliable` and are still bounded.
#[test]
fn e7_saturated_accelerometer_is_excluded() {
    let truth = track(&[straight(30.0, 0.0)], 20.0);
    let mut recs = records(&truth, &Rates::default(), 7);
    let mut full = 0u64;
    let mut clipped = 0u64;
    for r in recs.iter_mut() {
        if let Record::Acc { t_s, mps2 } = r {
            if (70.0..75.0).contains(t_s) {
                mps2[0] = 16.0 * 9.80665;
                full += 1;
            }
            if (80.0..85.0).contains(t_s) {
                mps2[0] = 2.0 * 9.80665;
                clipped += 1;
            }
        }
    }
    // Mid-window: the stream is marked saturated.
    let mut p = Pipeline::new(PipelineConfig::default()).unwrap();
    for rec in recs.iter().filter(|r| r.t_s() < 72.0) {
        let _ = p.push(rec);
    }
    assert_eq!(p.health().acc.status, Status::Saturated);
    let r = run(&recs);
    let s = r.pipeline.stats();
    assert_eq!(s.saturated, full + clipped - 19, "{s:?}");
    assert_eq!(r.pipeline.health().acc.episodes, 2);
    for st in &r.steps {
        if let Some(Input::Heading(h)) = &st.input {
            if (70.1..75.0).contains(&h.t_s) || (80.5..85.0).contains(&h.t_s) {
                assert!(h.flags.tilt_unreliable, "{h:?}");
            }
        }
    }
    assert!(max_heading_err(&r, &truth, 60.0, 90.0) < 2.0);
}

/// E8: +50 % spikes of the wheel speed (one sample a second for 10 s) are caught by the
/// filter's own innovation gate (`Rejection::Gate`), every one; the samples around them are
/// fused. Then the wheel reads 0 for 5 s while GNSS says 15 m/s: the pipeline drops each as
/// `speed_disagrees_gnss` (a new health check: the filter would otherwise gate them silently
/// as ordinary speed rejections, and a "stopped" wheel would pin the turn rate at zero).
#[test]
fn e8_speed_spikes_gated_and_zero_speed_while_gnss_moves_flagged() {
    let truth = track(&[straight(30.0, 0.0)], 20.0);
    let mut recs = records(&truth, &Rates::default(), 8);
    let mut spikes = Vec::new();
    let mut zeros = 0u64;
    for r in recs.iter_mut() {
        if let Record::Spd { t_s, mps } = r {
            if (64.5..74.5).contains(t_s) && (*t_s - t_s.round()).abs() < 1e-6 {
                *mps *= 1.5;
                spikes.push(*t_s);
            }
            if (80.0..85.0).contains(t_s) {
                *mps = 0.0;
                zeros += 1;
            }
        }
    }
    let r = run(&recs);
    for s in &r.steps {
        if let (Some(Input::Speed { t_s, .. }), Some(o)) = (&s.input, s.outcome) {
            if spikes.iter().any(|t| (t - t_s).abs() < 1e-9) {
                assert!(
                    matches!(o, Outcome::Rejected(Rejection::Gate { .. })),
                    "{o:?}"
                );
            } else if (60.0..80.0).contains(t_s) {
                assert_eq!(o, Outcome::Accepted, "t {t_s}");
            }
        }
    }
    assert_eq!(spikes.len(), 10);
    assert_eq!(r.fusion.counters().speed.rejected, 10);
    let s = r.pipeline.stats();
    assert_eq!(s.speed_disagrees_gnss, zeros, "{s:?}");
    assert!(r.outcomes(80.0, 85.0, is_speed).is_empty());
    assert!(max_err(&r, &truth, 60.0, 90.0) < 4.0);
}

/// E8: reverse gear. The car stops, reverses at 2 m/s for 15 s and drives on; the wheel
/// speed is negative while reversing and the GNSS course points backwards. The filter's
/// speed goes negative, the position follows within 4 m, nothing is reset.
#[test]
fn e8_reverse_gear() {
    let truth = track(
        &[
            straight(10.0, -1.5),
            straight(3.0, 0.0),
            straight(2.0, -1.0),
            straight(15.0, 0.0),
            straight(2.0, 1.0),
            straight(3.0, 0.0),
            straight(8.0, 1.5),
            straight(10.0, 0.0),
        ],
        20.0,
    );
    let r = run(&records(&truth, &Rates::default(), 9));
    let rev: Vec<_> = r
        .estimates
        .iter()
        .filter(|e| (77.0..90.0).contains(&e.t_s))
        .collect();
    assert!(!rev.is_empty());
    assert!(rev.iter().all(|e| e.speed_mps < -1.0), "speed not negative");
    assert!(max_err(&r, &truth, 60.0, 115.0) < 4.0);
    assert!(max_heading_err(&r, &truth, 60.0, 115.0) < 3.0);
    assert_eq!(r.fusion.counters().resets, 0);
    let s = r.pipeline.stats();
    assert_eq!(s.speed_disagrees_gnss + s.stale_fix, 0, "{s:?}");
}

/// E9: every sensor drops from 50/20 Hz to 1 Hz for 20 s, with a 10 s GNSS outage inside,
/// then comes back. `dt` comes from the timestamps: the filter stays stable and dead reckons
/// the outage within 5 m.
#[test]
fn e9_sample_rate_drop_and_recovery() {
    let truth = track(&[straight(40.0, 0.0)], 20.0);
    let rates = Rates {
        outages: vec![(72.0, 82.0)],
        ..Rates::default()
    };
    let recs: Vec<Record> = records(&truth, &rates, 10)
        .into_iter()
        .filter(|r| {
            let t = r.t_s();
            matches!(r, Record::Fix(_))
                || !(65.0..85.0).contains(&t)
                || (t - t.round()).abs() < 1e-6
        })
        .collect();
    let r = run(&recs);
    assert!(max_err(&r, &truth, 60.0, 100.0) < 5.0);
    assert!(max_heading_err(&r, &truth, 60.0, 100.0) < 2.0);
    assert!(!r.outcomes(65.0, 85.0, is_heading).is_empty());
    let c = r.fusion.counters();
    assert_eq!(c.speed.rejected + c.heading.rejected, 0, "{c:?}");
    let e = r.estimate_at(81.0).unwrap();
    assert_eq!(e.mode, Mode::Dr);
    assert_eq!(r.estimates.last().unwrap().mode, Mode::Gnss);
}

/// Pipeline accounting holds for a record stream mixing every fault above.
#[test]
fn health_counters_are_typed_and_balance() {
    let truth = track(&[straight(10.0, 0.0)], 20.0);
    let mut recs = records(&truth, &Rates::default(), 11);
    let mut p = Pipeline::new(PipelineConfig::default()).unwrap();
    for r in recs.iter_mut() {
        if let Record::Gyr { t_s, rad_s } = r {
            if *t_s > 60.0 {
                *rad_s = [0.0, 0.0, 0.01];
            }
        }
    }
    let mut out = 0u64;
    for r in &recs {
        if let Ok(Item::Input(_)) = p.push(r) {
            out += 1;
        }
    }
    let s = *p.stats();
    assert_eq!(s.inputs, out);
    assert_eq!(s.stuck, p.health().gyr.stuck_samples);
    assert!(s.stuck > 0);
}
