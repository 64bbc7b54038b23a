//! Time hazards (catalogue rows C1–C3, C5, C6) through the whole public path: NMEA bytes →
//! `log::Reader` (time reconstruction, epoch assembly, typed rejections) → `Pipeline` →
//! `Fusion`. The generator is `tests/common/src/nmea.rs`: GGA (+ RMC) of a car driving north at
//! 15 m/s.

use chrono::{Datelike, Days, NaiveDate, Timelike};
use common::nmea::*;
use deadreckon::filter::{Navigator, Outcome, Rejection};
use deadreckon::log::{EpochOptions, ReadOptions, RejectReason, TimeOptions};

fn spacing(fixes: &[deadreckon::gnss::GnssFix]) -> Vec<f64> {
    fixes.windows(2).map(|w| w[1].t_s - w[0].t_s).collect()
}

/// After initialisation every fix is fused.
fn all_fused_after_init(o: &[Outcome]) -> bool {
    o.iter()
        .skip_while(|o| **o != Outcome::Accepted)
        .all(|o| *o == Outcome::Accepted)
}

/// C1: 23:59:50 → 00:00:10 with GGA and RMC (the RMC date changes to the next day; at
/// 00:00:00 the GGA without a date comes before the RMC with the new one), and again with
/// GGA only and the date given by the caller. The epoch time increases by +1 s across
/// midnight (not −86 399 s), the date becomes day + 1, nothing is rejected, every fix fused.
#[test]
fn c1_midnight_rollover() {
    for with_rmc in [true, false] {
        let mut text = String::new();
        for k in 0..20 {
            let date = if k < 10 { "311225" } else { "010126" };
            text.push_str(&epoch(
                &hms_plus(23, 59, 50, k),
                with_rmc.then_some(date),
                k as f64,
            ));
        }
        let opts = ReadOptions::default().with_date(NaiveDate::from_ymd_opt(2025, 12, 31).unwrap());
        let r = replay(&text, &opts);
        assert_eq!(r.fixes.len(), 20, "rmc {with_rmc}");
        assert!(
            spacing(&r.fixes).iter().all(|d| (d - 1.0).abs() < 1e-6),
            "{:?}",
            spacing(&r.fixes)
        );
        assert_eq!(r.stats.rejected_total(), 0, "{:?}", r.stats);
        let u = r.fixes[10].utc.unwrap();
        assert_eq!((u.year(), u.month(), u.day(), u.hour()), (2026, 1, 1, 0));
        assert!(all_fused_after_init(&r.outcomes), "{:?}", r.outcomes);
    }
}

/// C2: 12:00:01 then 12:00:00 (reordered), later a 2 h jump back for 8 epochs (a receiver
/// reset), then the old timeline again. A backward epoch is rejected by the reader as
/// `time_backwards` (every sentence counted) and never reaches the filter, whose time never
/// decreases.
///
/// By default (`EpochOptions::time_reset_after = 2`) the single reordered epoch is only
/// rejected, while the jump is a new timeline after 2 consistent epochs: its first epoch is
/// rejected, and `time_resets` counts one reset. The fixes' UTC follows the receiver back,
/// while their time on the common clock goes on after the last epoch, so the dead reckoner
/// fuses the new timeline (nothing `Late`). With the reset off (`None`) every backward epoch
/// is rejected and the filter fuses every epoch on the good timeline; with 5 the new
/// timeline is accepted after 5 epochs.
#[test]
fn c2_time_going_backwards() {
    let mut text = String::new();
    for k in 0..10 {
        text.push_str(&epoch(&hms_plus(12, 0, 0, k), Some("150626"), k as f64));
    }
    text.push_str(&epoch(&hms_plus(12, 0, 0, 8), Some("150626"), 8.0)); // 1 s back
    for k in 0..8 {
        text.push_str(&epoch(
            &hms_plus(10, 0, 0, k),
            Some("150626"),
            10.0 + k as f64,
        ));
    }
    for k in 10..20 {
        text.push_str(&epoch(&hms_plus(12, 0, 0, k), Some("150626"), k as f64));
    }
    let with_reset = |n: Option<u32>| ReadOptions {
        epoch: EpochOptions {
            time_reset_after: n,
            ..EpochOptions::default()
        },
        ..ReadOptions::default()
    };
    let stale = |r: &TimeRun| {
        r.outcomes
            .iter()
            .filter(|o| **o == Outcome::Rejected(Rejection::Late))
            .count()
    };

    let r = replay(&text, &ReadOptions::default());
    // The reordered epoch and the first of the jump, GGA and RMC each.
    assert_eq!(
        r.stats.rejected(RejectReason::TimeBackwards),
        4,
        "{:?}",
        r.stats
    );
    assert_eq!(r.stats.time_resets, 1, "{:?}", r.stats);
    assert_eq!(r.fixes.len(), 10 + 7 + 10);
    // The fixes' UTC follows the receiver back; their time on the common clock goes on, so
    // the navigator fuses the new timeline instead of finding it late.
    assert!(
        spacing(&r.fixes).iter().all(|d| *d > 0.0),
        "{:?}",
        spacing(&r.fixes)
    );
    let utc_back = r
        .fixes
        .windows(2)
        .filter(|w| w[1].utc.unwrap() < w[0].utc.unwrap())
        .count();
    assert_eq!(utc_back, 1);
    assert_eq!(stale(&r), 0, "{:?}", r.outcomes);

    let r = replay(&text, &with_reset(None));
    // 1 + 8 backward epochs, GGA and RMC each.
    assert_eq!(
        r.stats.rejected(RejectReason::TimeBackwards),
        18,
        "{:?}",
        r.stats
    );
    assert_eq!(r.fixes.len(), 20);
    assert!(spacing(&r.fixes).iter().all(|d| *d > 0.0));
    assert!(all_fused_after_init(&r.outcomes), "{:?}", r.outcomes);
    assert_eq!(r.stats.time_resets, 0);

    let r = replay(&text, &with_reset(Some(5)));
    assert_eq!(r.stats.time_resets, 1, "{:?}", r.stats);
    assert_eq!(
        r.stats.rejected(RejectReason::TimeBackwards),
        2 + 8,
        "{:?}",
        r.stats
    );
    assert_eq!(stale(&r), 0, "{:?}", r.outcomes);
}

/// C3: the same epoch in GGA and RMC is merged into one fix; an RMC of the same time 111 km
/// away is rejected as `epoch_conflict` and changes nothing.
#[test]
fn c3_repeated_timestamps_merge_or_conflict() {
    let mut text = String::new();
    for k in 0..6 {
        text.push_str(&epoch(&hms_plus(12, 0, 0, k), Some("150626"), k as f64));
    }
    // 12:00:05 again, one degree of latitude away.
    let far = epoch(
        &hms_plus(12, 0, 5, 0),
        Some("150626"),
        5.0 + 111_000.0 / SPEED_MPS,
    );
    let rmc_far = far.lines().nth(1).unwrap();
    text.push_str(rmc_far);
    text.push_str("\r\n");
    for k in 6..10 {
        text.push_str(&epoch(&hms_plus(12, 0, 0, k), Some("150626"), k as f64));
    }
    let r = replay(&text, &ReadOptions::default());
    assert_eq!(r.fixes.len(), 10);
    assert_eq!(
        r.stats.rejected(RejectReason::EpochConflict),
        1,
        "{:?}",
        r.stats
    );
    let (lat5, _) = position(5.0);
    assert!((r.fixes[5].lat_deg - lat5).abs() < 1e-5);
    assert!(all_fused_after_init(&r.outcomes));
}

/// C5: a receiver with the 10-bit week bug reports its dates 1024 weeks early (2006 for
/// 2026). With the floor at the firmware's build year (2025) each date is corrected by +1024
/// weeks and counted (`week_rollover_corrected`), never accepted silently; the pipeline's UTC
/// (and hence the World Magnetic Model date) is the corrected one.
#[test]
fn c5_week_rollover_is_corrected_and_counted() {
    let real = NaiveDate::from_ymd_opt(2026, 6, 15).unwrap();
    let early = real.checked_sub_days(Days::new(7 * 1024)).unwrap();
    let ddmmyy = early.format("%d%m%y").to_string();
    let mut text = String::new();
    for k in 0..10 {
        text.push_str(&epoch(&hms_plus(12, 0, 0, k), Some(&ddmmyy), k as f64));
    }
    let opts = ReadOptions {
        epoch: EpochOptions {
            time: TimeOptions {
                rollover_floor: NaiveDate::from_ymd_opt(2025, 1, 1).unwrap(),
                ..TimeOptions::default()
            },
            ..EpochOptions::default()
        },
        ..ReadOptions::default()
    };
    let r = replay(&text, &opts);
    assert_eq!(r.fixes.len(), 10);
    assert!(r.stats.week_rollover_corrected >= 10, "{:?}", r.stats);
    assert!(r.fixes.iter().all(|f| f.utc.unwrap().date_naive() == real));
    let t = r.fixes[9].t_s;
    assert_eq!(r.pipeline.utc_at(t).unwrap().date_naive(), real);
    assert!(r.pipeline.stats().wmm_evaluations >= 1);
    assert!(all_fused_after_init(&r.outcomes));
}

/// C6: a leap second, 23:59:58, 23:59:59, 23:59:60, 00:00:00, 00:00:01 (2016-12-31). Our
/// own time parser accepts second 60 (nmea rejects it) and keeps it in UTC; the epoch clock
/// is strictly increasing with no duplicated second and no hole.
///
/// Differs from the row ("epoch spacing 1 s each"): the clock is POSIX seconds, which has no
/// room for 23:59:60, so the reader places it half-way (23:59:59.5) and the spacing is 1,
/// 0.5, 0.5, 1 s. The receiver's epochs are 1 s apart in real time, so the log clock runs
/// 1 s slow from then on and the dead-reckoned prediction is 1 s (15 m) short at the first
/// fix after it. Asserted here: the filter rejects nothing as stale, stays healthy and fuses
/// every fix (GNSS only, the 15 m shortfall stays inside the gate of an HDOP-0.9 fix). A
/// monotonic clock that gives the leap second its own second would need a change in
/// `log::time`, which is not this test's to make.
#[test]
fn c6_leap_second() {
    let mut text = String::new();
    let secs = [
        "235958.00",
        "235959.00",
        "235960.00",
        "000000.00",
        "000001.00",
    ];
    // Warm up on the day before the leap second.
    for k in 0..10 {
        text.push_str(&epoch(&hms_plus(23, 59, 48, k), Some("311216"), k as f64));
    }
    for (i, s) in secs.iter().enumerate() {
        let d = if i < 3 { "311216" } else { "010117" };
        text.push_str(&epoch(s, Some(d), 10.0 + i as f64));
    }
    for k in 2..15 {
        text.push_str(&epoch(
            &hms_plus(0, 0, 0, k),
            Some("010117"),
            13.0 + k as f64,
        ));
    }
    let r = replay(&text, &ReadOptions::default());
    assert_eq!(r.stats.rejected_total(), 0, "{:?}", r.stats);
    assert_eq!(r.fixes.len(), 28);
    let sp = spacing(&r.fixes);
    assert!(sp.iter().all(|d| *d > 0.0), "{sp:?}");
    assert!(
        (sp[11] - 0.5).abs() < 1e-6 && (sp[12] - 0.5).abs() < 1e-6,
        "{sp:?}"
    );
    let leap = r.fixes[12].utc.unwrap();
    assert_eq!(
        leap.to_rfc3339_opts(chrono::SecondsFormat::Secs, true),
        "2016-12-31T23:59:60Z"
    );
    assert!(!r.outcomes.contains(&Outcome::Rejected(Rejection::Stale)));
    assert_eq!(r.outcomes.len(), r.fixes.len());
    assert!(all_fused_after_init(&r.outcomes), "{:?}", r.outcomes);
    let e = r.fusion.estimate(r.fixes[27].t_s).unwrap();
    assert!(e.lat_deg.is_finite());
}
