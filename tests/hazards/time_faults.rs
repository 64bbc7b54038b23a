//! Time faults (hazards C4, F7) through the public path: one corrupted stamp far ahead, a real
//! pause, estimates far past the last input, and a deterministic mutation loop of 10-minute
//! logs through the reader and the replay loop.
//!
//! The logs are simulated in-process (`deadreckon::sim`, own log format). Nothing here times
//! itself: the bounded cost shows as a bounded number of estimates, and the wall time is
//! measured outside the tests (`deadreckon replay` in release).

use deadreckon::DeadReckoner;
use deadreckon::filter::{
    AnyNavigator, Estimate, Fusion, FusionSettings, Input, Method, Mode, Navigator,
};
use deadreckon::gnss::GnssFix;
use deadreckon::log::{
    Event, Format, ReadOptions, Reader, Record, RejectReason, RejectedLine, Stats, own, read_all,
};
use deadreckon::pipeline::{Grid, PipelineConfig};
use deadreckon::replay::Replay;
use deadreckon::sim::{Scenario, SimConfig, simulate};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::sync::OnceLock;

/// The corrupted line of the issue.
const CORRUPT: &str = "3999999.990,SPD,17.0";

/// A 10-minute simulated drive, as own-format lines (one record a line).
fn ten_minutes() -> &'static [String] {
    static LINES: OnceLock<Vec<String>> = OnceLock::new();
    LINES.get_or_init(|| {
        let cfg = SimConfig {
            duration_s: 600.0,
            ..SimConfig::default()
        };
        let drive = simulate(Scenario::Mixed, &cfg, 3).expect("simulate");
        drive
            .records
            .iter()
            .map(|r| {
                let mut v = Vec::new();
                own::write_record(&mut v, r).expect("write");
                String::from_utf8(v).expect("utf-8")
            })
            .collect()
    })
}

fn join(lines: &[String]) -> Vec<u8> {
    lines.concat().into_bytes()
}

/// Every event of a read, and its counters.
fn events(bytes: &[u8], opts: &ReadOptions) -> (Vec<Record>, Vec<RejectedLine>, Stats) {
    let mut r = Reader::new(bytes, opts);
    let (mut recs, mut rejs) = (Vec::new(), Vec::new());
    while let Some(e) = r.next_event().expect("read") {
        match e {
            Event::Record(x) => recs.push(x),
            Event::Rejected(x) => rejs.push(x),
        }
    }
    (recs, rejs, r.into_stats())
}

/// Replays records through a dead reckoner with `nav`, an estimate every second.
fn replay_records(recs: &[Record], nav: AnyNavigator) -> Vec<Estimate> {
    let grid = Grid::new(1.0).expect("grid");
    let dr = DeadReckoner::with_schedule(PipelineConfig::default(), nav, grid).expect("pipeline");
    let records = recs.iter().cloned().map(Ok::<_, ()>);
    Replay::new(records, dr)
        .map(|s| s.expect("records").estimate)
        .collect()
}

fn fusion() -> AnyNavigator {
    Method::Fusion
        .navigator(&FusionSettings::default())
        .expect("fusion")
}

#[test]
fn one_corrupt_stamp_costs_one_line() {
    let lines = ten_minutes();
    let opts = ReadOptions::default();
    let (clean, clean_rej, clean_stats) = events(&join(lines), &opts);
    assert!(clean_rej.is_empty(), "{clean_stats:?}");
    let at = lines.len() / 3;
    let mut bad: Vec<String> = lines.to_vec();
    bad.insert(at, format!("{CORRUPT}\n"));
    let (recs, rej, stats) = events(&join(&bad), &opts);
    assert!(stats.balanced(), "{stats:?}");
    assert_eq!(stats.rejected(RejectReason::TimeJump), 1, "{stats:?}");
    assert_eq!(stats.rejected_total(), 1, "{}", stats.summary_line());
    assert_eq!(stats.lines, clean_stats.lines + 1);
    assert_eq!(stats.accepted, clean_stats.accepted);
    assert_eq!(rej.len(), 1);
    assert_eq!(rej[0].line, at as u64 + 1);
    assert_eq!(rej[0].excerpt, CORRUPT);
    assert!(stats.summary_line().ends_with(" time_jump=1"));
    // Every other line accepted as before: the same records, in the same order.
    assert_eq!(recs, clean);
    // And the replay is the clean log's: one estimate a second, the same estimates.
    let est = replay_records(&recs, fusion());
    assert!((590..=601).contains(&est.len()), "{}", est.len());
    assert_eq!(est, replay_records(&clean, fusion()));
}

#[test]
fn a_corrupt_stamp_at_the_start_or_the_end_costs_one_line() {
    let lines = ten_minutes();
    for at in [0, lines.len()] {
        let mut bad: Vec<String> = lines.to_vec();
        bad.insert(at, format!("{CORRUPT}\n"));
        let (recs, _, stats) = events(&join(&bad), &ReadOptions::default());
        assert_eq!(
            (
                stats.rejected(RejectReason::TimeJump),
                stats.rejected_total()
            ),
            (1, 1),
            "at {at}: {}",
            stats.summary_line()
        );
        assert_eq!(recs.len(), lines.len());
    }
}

/// The 10-minute log with the logger stopped at 300 s for two hours.
const PAUSE_S: f64 = 7200.0;

fn paused_records() -> Vec<Record> {
    let (clean, _, _) = events(&join(ten_minutes()), &ReadOptions::default());
    clean
        .into_iter()
        .map(|mut r| {
            if r.t_s() > 300.0 {
                shift(&mut r, PAUSE_S);
            }
            r
        })
        .collect()
}

fn paused_two_hours() -> Vec<u8> {
    let mut text = Vec::new();
    for r in &paused_records() {
        own::write_record(&mut text, r).expect("write");
    }
    text
}

#[test]
fn a_confirmed_two_hour_pause_is_accepted() {
    let pause_s = PAUSE_S;
    let shifted = paused_records();
    let (recs, rej, stats) = events(&paused_two_hours(), &ReadOptions::default());
    assert!(rej.is_empty(), "{}", stats.summary_line());
    assert!(stats.balanced());
    assert_eq!(recs, shifted);
    // The replay estimates up to the dead-reckoning horizon into the pause, then nothing until
    // the log goes on: no two hours of rows.
    let est = replay_records(&recs, fusion());
    let horizon = FusionSettings::default().dr_horizon_s;
    let in_gap: Vec<&Estimate> = est
        .iter()
        .filter(|e| e.t_s > 300.0 && e.t_s < 300.0 + pause_s)
        .collect();
    assert!(
        in_gap.iter().all(|e| e.t_s <= 300.0 + horizon + 1.0),
        "{:?}",
        in_gap.last().map(|e| e.t_s)
    );
    assert!(in_gap.len() as f64 <= horizon + 2.0, "{}", in_gap.len());
    assert!(in_gap.iter().all(|e| e.mode != Mode::Gnss || e.t_s < 303.0));
    assert!(est.len() as f64 <= 600.0 + horizon + 2.0, "{}", est.len());
    // The estimates resume after the pause.
    assert!(est.iter().any(|e| e.t_s > 300.0 + pause_s + 250.0));
}

fn shift(r: &mut Record, dt: f64) {
    match r {
        Record::Fix(f) => {
            f.t_s += dt;
            f.utc = f
                .utc
                .map(|u| u + chrono::Duration::milliseconds((dt * 1e3) as i64));
        }
        Record::Mag { t_s, .. }
        | Record::Acc { t_s, .. }
        | Record::Gyr { t_s, .. }
        | Record::Spd { t_s, .. }
        | Record::Heading { t_s, .. } => *t_s += dt,
        Record::Truth(t) => t.t_s += dt,
    }
}

#[test]
fn gnsslogger_and_csv_streams_reject_a_lone_jump_and_take_a_pause() {
    // GnssLogger: magnetometer at 10 Hz, a GPS fix a second; one fix stamped a year ahead.
    let header = "# Version: v3.0.6.4 Platform: 14\n\
                  # Fix,Provider,LatitudeDegrees,LongitudeDegrees,AltitudeMeters,SpeedMps,AccuracyMeters,BearingDegrees,UnixTimeMillis\n\
                  # Mag,utcTimeMillis,elapsedRealtimeNanos,MagXMicroT,MagYMicroT,MagZMicroT\n";
    let t0_ms: u64 = 1_700_000_000_000;
    let gl = |jump_at: Option<u64>, pause_ms: u64| {
        let mut s = String::from(header);
        for k in 0..300u64 {
            let mut t = t0_ms + k * 100 + if k >= 150 { pause_ms } else { 0 };
            s.push_str(&format!("Mag,{t},0,20.0,-3.0,40.0\n"));
            if k % 10 == 5 {
                if jump_at == Some(k) {
                    t += 365 * 86_400_000;
                }
                let lat = 48.0 + k as f64 * 1e-5;
                s.push_str(&format!("Fix,GPS,{lat},11.0,520.0,10.0,4.5,0.0,{t}\n"));
            }
        }
        s
    };
    let opts = ReadOptions {
        format: Format::GnssLogger,
        ..ReadOptions::default()
    };
    let (clean, _, clean_st) = events(gl(None, 0).as_bytes(), &opts);
    assert_eq!(clean_st.rejected_total(), 0, "{}", clean_st.summary_line());
    let (recs, rej, st) = events(gl(Some(95), 0).as_bytes(), &opts);
    assert_eq!(st.rejected_total(), 1, "{}", st.summary_line());
    assert_eq!(rej[0].reason, RejectReason::TimeJump);
    assert!(
        rej[0].excerpt.starts_with("Fix,GPS,48.0009"),
        "{}",
        rej[0].excerpt
    );
    assert_eq!(recs.len(), clean.len() - 1);
    let fixes = |r: &[Record]| r.iter().filter(|r| matches!(r, Record::Fix(_))).count();
    assert_eq!(fixes(&recs), fixes(&clean) - 1);
    // A real pause of an hour: everything accepted.
    let (recs, _, st) = events(gl(None, 3_600_000).as_bytes(), &opts);
    assert_eq!(st.rejected_total(), 0, "{}", st.summary_line());
    assert_eq!(recs.len(), clean.len());

    // CSV (a mapping): one row of the middle stamped 10⁶ s ahead.
    let csv = |jump_at: Option<u64>| {
        let mut s = String::from("t,la,lo,mx,my,mz\n");
        for k in 0..200u64 {
            let t = 1_700_000_000.0 + k as f64 * 0.1 + if jump_at == Some(k) { 1e6 } else { 0.0 };
            let fix = if k % 10 == 0 {
                format!("{},11.0", 48.0 + k as f64 * 1e-5)
            } else {
                ",".to_string()
            };
            s.push_str(&format!("{t},{fix},20.0,-3.0,40.0\n"));
        }
        s
    };
    let opts = ReadOptions {
        format: Format::Csv,
        csv: Some(
            "time=t,lat=la,lon=lo,mag_x=mx,mag_y=my,mag_z=mz"
                .parse()
                .unwrap(),
        ),
        ..ReadOptions::default()
    };
    let (clean, _, _) = events(csv(None).as_bytes(), &opts);
    let (recs, rej, st) = events(csv(Some(100)).as_bytes(), &opts);
    assert_eq!(st.rejected_total(), 1, "{}", st.summary_line());
    assert_eq!((rej[0].reason, rej[0].line), (RejectReason::TimeJump, 102));
    // The row had a fix and a magnetometer sample.
    assert_eq!(recs.len(), clean.len() - 2);
}

/// GGA + RMC at 1 Hz from 10:00:00, `n` epochs, with `tod(k)` the time of day of epoch `k`.
fn nmea_text(n: u32, tod: impl Fn(u32) -> String) -> String {
    let mut s = String::new();
    for k in 0..n {
        let hms = tod(k);
        let lat = format!("48{:07.4}", 1.0 + k as f64 * 0.0081);
        for body in [
            format!("GPGGA,{hms},{lat},N,01100.0000,E,1,09,0.9,520.0,M,47.0,M,,"),
            format!("GPRMC,{hms},A,{lat},N,01100.0000,E,029.2,000.0,150624,,,A"),
        ] {
            let cs = deadreckon::log::checksum(&body);
            s.push_str(&format!("${body}*{cs:02X}\r\n"));
        }
    }
    s
}

fn hms(secs: u32) -> String {
    format!(
        "{:02}{:02}{:02}.00",
        secs / 3600 % 24,
        secs / 60 % 60,
        secs % 60
    )
}

#[test]
fn plain_nmea_rejects_a_corrupted_time_of_day_with_a_good_checksum() {
    let opts = ReadOptions::default();
    let good = nmea_text(120, |k| hms(36_000 + k));
    let (clean, _, st) = events(good.as_bytes(), &opts);
    assert_eq!(st.rejected_total(), 0, "{}", st.summary_line());
    assert_eq!(clean.len(), 120);
    // Epoch 40's GGA says 19:00:40 (a digit corrupted, its checksum recomputed, as a swap
    // of two digits leaves an XOR checksum unchanged): without the check every later epoch
    // would be `time_backwards`.
    let mut lines: Vec<String> = good.lines().map(|l| format!("{l}\r\n")).collect();
    let body = format!(
        "GPGGA,{},48{:07.4},N,01100.0000,E,1,09,0.9,520.0,M,47.0,M,,",
        hms(19 * 3600 + 40),
        1.0 + 40.0 * 0.0081
    );
    let cs = deadreckon::log::checksum(&body);
    lines[80] = format!("${body}*{cs:02X}\r\n");
    let (recs, rej, st) = events(lines.concat().as_bytes(), &opts);
    assert_eq!(st.rejected_total(), 1, "{}", st.summary_line());
    assert_eq!((rej[0].reason, rej[0].line), (RejectReason::TimeJump, 81));
    // Epoch 40 still comes from its RMC; every epoch is there.
    assert_eq!(recs.len(), 120);
    let times = |r: &[Record]| r.iter().map(Record::t_s).collect::<Vec<_>>();
    assert_eq!(times(&recs), times(&clean));
    // A receiver that stops for 3 h and goes on: accepted.
    let paused = nmea_text(120, |k| {
        hms(36_000 + k + if k >= 60 { 3 * 3600 } else { 0 })
    });
    let (recs, _, st) = events(paused.as_bytes(), &opts);
    assert_eq!(st.rejected_total(), 0, "{}", st.summary_line());
    assert_eq!(recs.len(), 120);
    assert!((recs[60].t_s() - recs[59].t_s() - 3.0 * 3600.0 - 1.0).abs() < 1e-6);
}

#[test]
fn the_check_can_be_turned_off() {
    let lines = ten_minutes();
    let mut bad: Vec<String> = lines[..3000].to_vec();
    bad.insert(1000, format!("{CORRUPT}\n"));
    let opts = ReadOptions {
        time_jump_s: f64::INFINITY,
        ..ReadOptions::default()
    };
    let (_, st) = read_all(&join(&bad)[..], &opts).expect("read");
    // The old behaviour: the stamp is taken and the rest of the log is behind it.
    assert_eq!(st.rejected(RejectReason::TimeJump), 0);
    assert_eq!(st.rejected(RejectReason::TimeBackwards), 2000);
}

fn fix(t: f64, lat: f64) -> Input {
    let mut f = GnssFix::new(t, lat, 11.0);
    f.sigma_m = Some(3.0);
    f.speed_mps = Some(10.0);
    f.course_deg = Some(0.0);
    Input::Fix(f)
}

#[test]
fn estimates_far_past_the_last_input_honour_the_horizon() {
    let navs: Vec<AnyNavigator> = Method::ALL
        .iter()
        .map(|m| m.navigator(&FusionSettings::default()).expect("navigator"))
        .collect();
    for mut nav in navs {
        for k in 0..30 {
            let t = f64::from(k);
            nav.push(&fix(t, 48.0 + t * 10.0 / 111_320.0));
            nav.push(&Input::Speed {
                t_s: t + 0.5,
                mps: 10.0,
            });
        }
        let last = 29.5;
        let name = nav.name();
        for dt in [1.0, 60.0, 599.0] {
            let e = nav
                .estimate(last + dt)
                .unwrap_or_else(|| panic!("{name} +{dt}"));
            assert!(e.lat_deg.is_finite() && e.radius95_m.is_finite(), "{name}");
            assert_eq!(e.t_s, last + dt, "{name}");
        }
        for dt in [601.0, 7200.0, 4e6, 1e15] {
            assert!(nav.estimate(last + dt).is_none(), "{name} +{dt}");
        }
        // The next input brings estimates back.
        nav.push(&fix(last + 4e6, 48.0));
        assert!(nav.estimate(last + 4e6 + 1.0).is_some(), "{name}");
    }
    // A horizon of its own, and a prediction of a million seconds still finite.
    let mut f = Fusion::new(FusionSettings {
        dr_horizon_s: 1e7,
        ..FusionSettings::default()
    })
    .expect("fusion");
    for k in 0..30 {
        let t = f64::from(k);
        f.push(&fix(t, 48.0 + t * 10.0 / 111_320.0));
    }
    let e = f.estimate(1e6).expect("within the horizon");
    assert!(e.radius95_m.is_finite() && e.radius95_m > 1e3, "{e:?}");
    assert_eq!(e.mode, Mode::Degraded);
    assert!(f.estimate(2e7).is_none());
    assert!(
        Fusion::new(FusionSettings {
            dr_horizon_s: 0.0,
            ..FusionSettings::default()
        })
        .is_err()
    );
}

const SPLICES: [&str; 6] = ["nan", "999999.99", "NaN", "-0", "1e308", "inf"];

/// One to six faults of the kinds the issue lists: flipped bytes, deleted or repeated
/// stretches, `nan` and `999999.99` spliced into a field, stamps far ahead and far behind.
fn mutate(base: &[u8], rng: &mut ChaCha8Rng) -> Vec<u8> {
    let mut v = base.to_vec();
    for _ in 0..rng.random_range(1..=6) {
        if v.len() < 2 {
            break;
        }
        let at = rng.random_range(0..v.len());
        let line_start = v[..at]
            .iter()
            .rposition(|&b| b == b'\n')
            .map_or(0, |i| i + 1);
        match rng.random_range(0..7) {
            0 => v[at] ^= 1 << rng.random_range(0..8),
            1 => {
                let len = rng.random_range(1..4096).min(v.len() - at);
                v.drain(at..at + len);
            }
            2 => {
                let len = rng.random_range(1..4096).min(v.len() - at);
                let stretch = v[at..at + len].to_vec();
                v.splice(at + len..at + len, stretch);
            }
            3 => {
                // A bad number in place of a field.
                if let Some(i) = v[at..].iter().position(|&b| b == b',') {
                    let i = at + i + 1;
                    let end = v[i..]
                        .iter()
                        .position(|&b| b == b',' || b == b'\n')
                        .map_or(v.len(), |j| i + j);
                    let s = SPLICES[rng.random_range(0..SPLICES.len())];
                    v.splice(i..end, s.bytes());
                }
            }
            4 | 5 => {
                // A line's stamp replaced: far ahead or far behind.
                let end = v[line_start..]
                    .iter()
                    .position(|&b| b == b',')
                    .map_or(line_start, |j| line_start + j);
                let stamp = if rng.random_bool(0.5) {
                    ["3999999.990", "999999.99", "86400000.5"][rng.random_range(0..3)]
                } else {
                    ["0.001", "12.5", "0"][rng.random_range(0..3)]
                };
                v.splice(line_start..end, stamp.bytes());
            }
            _ => {
                // A whole line stamped far ahead, inserted.
                let line = format!("{},SPD,17.0\n", rng.random_range(1e4..1e9));
                v.splice(line_start..line_start, line.bytes());
            }
        }
    }
    v
}

#[test]
fn mutated_ten_minute_logs_keep_their_accounting_and_a_bounded_replay() {
    let base = join(ten_minutes());
    let (clean, _, _) = events(&base, &ReadOptions::default());
    let clean_rows = replay_records(&clean, fusion()).len();
    let mut rng = ChaCha8Rng::seed_from_u64(0x7135);
    let mut jumps = 0;
    for _ in 0..40 {
        let bytes = mutate(&base, &mut rng);
        let (recs, rej, st) = events(&bytes, &ReadOptions::default());
        assert!(st.balanced(), "{}", st.summary_line());
        assert_eq!(st.rejected_total(), rej.len() as u64);
        jumps += st.rejected(RejectReason::TimeJump);
        // Faults cost lines, never the rest of the log.
        assert!(
            recs.len() * 10 >= clean.len() * 9,
            "{} of {}: {}",
            recs.len(),
            clean.len(),
            st.summary_line()
        );
        // Time order per stream, as read.
        let mut last = [f64::NEG_INFINITY; 7];
        for r in &recs {
            let s = stream(r);
            assert!(r.t_s() >= last[s], "{r:?}");
            last[s] = r.t_s();
        }
        // About one estimate a second of log; no gap filled with rows.
        let rows = replay_records(&recs, fusion()).len();
        assert!(
            rows <= clean_rows + 10 && rows + 10 >= clean_rows,
            "{rows} rows, {clean_rows} clean: {}",
            st.summary_line()
        );
    }
    assert!(jumps >= 10, "{jumps} time jumps in 40 logs");
}

fn stream(r: &Record) -> usize {
    match r {
        Record::Fix(_) => 0,
        Record::Mag { .. } => 1,
        Record::Acc { .. } => 2,
        Record::Gyr { .. } => 3,
        Record::Spd { .. } => 4,
        Record::Heading { .. } => 5,
        Record::Truth(_) => 6,
    }
}

/// Writes the logs of these tests for timing `deadreckon replay` on them in release
/// (`benches/time_faults.sh`): `corrupt.log` (the clean 10-minute log with the corrupted
/// stamp a third of the way in), `clean.log`, and `mutant-NN.log` (the 40 mutated logs of
/// [`mutated_ten_minute_logs_keep_their_accounting_and_a_bounded_replay`]), into the folder
/// `DR_TIME_FAULT_LOGS` (default: `deadreckon-time-fault-logs` in the temporary folder).
/// Opt-in (it writes files).
#[test]
#[ignore = "writes files (DR_TIME_FAULT_LOGS)"]
fn write_time_fault_logs() {
    let dir = std::env::var_os("DR_TIME_FAULT_LOGS")
        .map(std::path::PathBuf::from)
        .unwrap_or_else(|| std::env::temp_dir().join("deadreckon-time-fault-logs"));
    let dir = dir.as_path();
    std::fs::create_dir_all(dir).expect("folder");
    let lines = ten_minutes();
    let base = join(lines);
    std::fs::write(dir.join("clean.log"), &base).expect("write");
    let mut bad: Vec<String> = lines.to_vec();
    bad.insert(lines.len() / 3, format!("{CORRUPT}\n"));
    std::fs::write(dir.join("corrupt.log"), join(&bad)).expect("write");
    std::fs::write(dir.join("pause.log"), paused_two_hours()).expect("write");
    let mut rng = ChaCha8Rng::seed_from_u64(0x7135);
    for k in 0..40 {
        let bytes = mutate(&base, &mut rng);
        std::fs::write(dir.join(format!("mutant-{k:02}.log")), bytes).expect("write");
    }
    // What was written reads back as the tests read it.
    let read = |name: &str| {
        let bytes = std::fs::read(dir.join(name)).expect("read back");
        events(&bytes, &ReadOptions::default()).2
    };
    assert_eq!(read("corrupt.log").rejected(RejectReason::TimeJump), 1);
    assert_eq!(read("pause.log").rejected_total(), 0);
    assert!(read("mutant-39.log").balanced());
}
