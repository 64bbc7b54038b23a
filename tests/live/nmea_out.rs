//! The NMEA writer (`deadreckon::nmea_out`) read back by the crate's own reader: every
//! sentence has a valid checksum and fits in 82 characters, and the position, speed,
//! course, HDOP-derived sigma and dead-reckoning flags come back as written.

use deadreckon::filter::{Counters, Estimate, Mode};
use deadreckon::gnss::FixKind;
use deadreckon::log::{Format, ReadOptions, Record, read_all};
use deadreckon::nmea_out::{MAX_SENTENCE_LEN, NmeaEpoch, Solution, Talker, write_epoch};
use proptest::prelude::*;

fn estimate(
    lat: f64,
    lon: f64,
    heading: f64,
    speed: f64,
    sigma: f64,
    mode: Mode,
    since: f64,
) -> Estimate {
    Estimate {
        t_s: 0.0,
        lat_deg: lat,
        lon_deg: lon,
        heading_deg: heading,
        heading_sigma_deg: 2.0,
        speed_mps: speed,
        sigma_e_m: sigma,
        sigma_n_m: sigma * 1.5,
        radius95_m: 2.5 * sigma,
        mode,
        since_fix_s: since,
        dist_since_fix_m: 0.0,
        counters: Counters::default(),
    }
}

fn write(epochs: &[NmeaEpoch], talker: Talker) -> String {
    let mut out = Vec::new();
    for e in epochs {
        let bad = write_epoch(e, talker, &mut |s| {
            assert!(
                s.len() <= MAX_SENTENCE_LEN,
                "{}",
                String::from_utf8_lossy(s)
            );
            out.extend_from_slice(s);
        });
        assert_eq!(bad, 0);
    }
    String::from_utf8(out).expect("ASCII")
}

fn epoch(k: i64, est: Option<Estimate>, solution: Solution) -> NmeaEpoch {
    NmeaEpoch {
        utc: chrono::DateTime::from_timestamp(1_780_300_800 + k, 0),
        estimate: est,
        solution,
        alt_m: Some(512.3),
        sats: None,
        uere_m: 5.0,
        heading_max_sigma_deg: 10.0,
    }
}

fn fixes(text: &str) -> Vec<deadreckon::gnss::GnssFix> {
    let o = ReadOptions {
        format: Format::Nmea,
        ..ReadOptions::default()
    };
    let (recs, stats) = read_all(text.as_bytes(), &o).expect("read");
    assert_eq!(stats.rejected_total(), 0, "{}", stats.summary_line());
    recs.into_iter()
        .filter_map(|r| match r {
            Record::Fix(f) => Some(f),
            _ => None,
        })
        .collect()
}

#[test]
fn flags_read_back_as_written() {
    let e = estimate(48.1372, 11.5756, 90.0, 10.0, 2.0, Mode::Gnss, 0.5);
    let text = write(
        &[
            epoch(0, None, Solution::NoFix),
            epoch(
                1,
                Some(e),
                Solution::Gnss {
                    differential: false,
                },
            ),
            epoch(2, Some(e), Solution::Gnss { differential: true }),
            epoch(3, Some(e), Solution::DeadReckoning),
            epoch(
                4,
                Some(e),
                Solution::Degraded {
                    gnss: false,
                    differential: false,
                },
            ),
        ],
        Talker::Gn,
    );
    let f = fixes(&text);
    // The no-fix epoch has no position: four fixes.
    assert_eq!(f.len(), 4, "{text}");
    assert_eq!(f[0].kind, FixKind::Gps);
    assert_eq!(f[1].kind, FixKind::Dgps);
    assert_eq!(f[2].kind, FixKind::Dr);
    assert_eq!(f[3].kind, FixKind::Dr);
    assert!(text.contains("$GNHDT,90.0,T*"));
    assert!(
        text.contains(",6,04,"),
        "a held satellite count with altitude: {text}"
    );
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]
    #[test]
    fn position_speed_course_and_sigma_come_back(
        lat in -89.9f64..89.9,
        lon in -179.9f64..179.9,
        heading in 0.0f64..360.0,
        speed in -5.0f64..80.0,
        sigma in 0.3f64..40.0,
        talker_gp in any::<bool>(),
    ) {
        let e = estimate(lat, lon, heading, speed, sigma, Mode::Gnss, 0.2);
        let talker = if talker_gp { Talker::Gp } else { Talker::Gn };
        let text = write(&[epoch(7, Some(e), Solution::Gnss { differential: false })], talker);
        for l in text.lines() {
            let body = &l[1..l.len() - 3];
            let cs = body.bytes().fold(0u8, |a, b| a ^ b);
            prop_assert_eq!(format!("{cs:02X}"), &l[l.len() - 2..]);
            let prefix = if talker_gp { "$GP" } else { "$GN" };
            prop_assert!(l.starts_with(prefix), "{}", l);
        }
        let f = fixes(&text);
        prop_assert_eq!(f.len(), 1);
        let f = &f[0];
        prop_assert!((f.lat_deg - lat).abs() < 1e-7);
        prop_assert!((f.lon_deg - lon).abs() < 1e-7);
        let sog = f.speed_mps.unwrap();
        prop_assert!((sog - speed.abs()).abs() < 1e-3, "{} vs {}", sog, speed);
        let course = f.course_deg.unwrap();
        let want = if speed < 0.0 { (heading + 180.0) % 360.0 } else { heading };
        let d = (course - want).rem_euclid(360.0);
        prop_assert!(d.min(360.0 - d) < 0.006, "{} vs {}", course, want);
        // HDOP carries the horizontal sigma: sigma_m = HDOP × UERE / √2 per axis.
        let h = (sigma * sigma + 2.25 * sigma * sigma).sqrt();
        let back = f.sigma_m.unwrap() * 2f64.sqrt();
        let tol = if h / 5.0 < 10.0 { 0.03 } else { 0.3 };
        prop_assert!((back - h.min(99.9 * 5.0)).abs() <= tol, "{} vs {}", back, h);
        prop_assert_eq!(f.alt_m, Some(512.3));
    }
}
