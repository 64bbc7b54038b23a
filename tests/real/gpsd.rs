//! gpsd's regression captures against gpsd's own output (opt-in: needs the logs).
//!
//! `sh ../shared/tools/get-gpsd-logs.sh DEST` downloads them; set `GPSD_LOGS` to `DEST` (or
//! directly to the `test/daemon` folder). The reader runs with its default options. For
//! every NMEA text log, each TPV report of gpsd with a time and a position must be matched
//! by one of our epochs with the same time (±0.5 ms, or exactly 1024 weeks later: see
//! [`ROLLOVER_S`]) and one of gpsd's reports of that epoch (gpsd reports after each sentence
//! until it knows the cycle; see the end of the test): latitude and longitude within 1e-6°,
//! speed within 0.01 m/s and track within 0.01° (when gpsd reports them); at least 99.5 %
//! over all logs. The test prints a table: per log, gpsd's TPV epochs, how many we match
//! (any of gpsd's reports of the epoch, its last report), our epochs and how they were
//! closed. Every log, binary ones included, must be read to its end without a panic, within
//! a time limit, with balanced accounting.
//!
//! ```sh
//! GPSD_LOGS=$HOME/gpsd-logs cargo test --release --test real gpsd:: -- --ignored --nocapture
//! ```

use deadreckon::gnss::GnssFix;
use deadreckon::log::CycleStats;
use deadreckon::log::{ReadOptions, Reader, Record};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// gpsd 3.22 moves receiver dates it finds implausible for its build (RMC dates before
/// about 2017: its leap-second count says so) forward by 1024 weeks, so its `.chk` shows a
/// 2007 log in 2026. Our default floor (2000-01-01) keeps the receiver's date: a time that
/// differs from gpsd's by exactly 1024 weeks, with the same time of day, is the same epoch.
const ROLLOVER_S: f64 = 1024.0 * 7.0 * 86_400.0;

/// The reader's defaults: the parity must hold without options.
fn opts() -> ReadOptions {
    ReadOptions::default()
}

fn logs(dir: &Path) -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(dir)
        .expect("GPSD_LOGS readable")
        .flatten()
        .map(|e| e.path())
        .filter(|p| p.extension().is_some_and(|e| e == "log"))
        .collect();
    v.sort();
    v
}

struct Tpv {
    t_s: f64,
    lat: f64,
    lon: f64,
    speed: Option<f64>,
    track: Option<f64>,
}

/// gpsd's TPV reports with a time and a position, grouped by time: gpsd reports after
/// each sentence, so one epoch has several reports, the last being the most complete.
fn tpvs(chk: &str) -> Vec<Vec<Tpv>> {
    let mut out: Vec<Vec<Tpv>> = Vec::new();
    for line in chk.lines() {
        if !line.starts_with("{\"class\":\"TPV\"") {
            continue;
        }
        let Ok(v) = serde_json::from_str::<serde_json::Value>(line) else {
            continue;
        };
        let (Some(time), Some(lat), Some(lon)) = (
            v.get("time").and_then(|t| t.as_str()),
            v.get("lat").and_then(|t| t.as_f64()),
            v.get("lon").and_then(|t| t.as_f64()),
        ) else {
            continue;
        };
        if v.get("mode").and_then(|m| m.as_i64()).unwrap_or(0) < 2 {
            continue;
        }
        let Ok(t) = chrono::DateTime::parse_from_rfc3339(time) else {
            continue;
        };
        let t_s = t.timestamp_millis() as f64 / 1000.0;
        let tpv = Tpv {
            t_s,
            lat,
            lon,
            speed: v.get("speed").and_then(|t| t.as_f64()),
            track: v.get("track").and_then(|t| t.as_f64()),
        };
        match out.last_mut() {
            Some(g) if g.last().is_some_and(|l: &Tpv| l.t_s == t_s) => g.push(tpv),
            _ => out.push(vec![tpv]),
        }
    }
    out
}

fn agrees(t: &Tpv, f: &GnssFix) -> bool {
    let pos = (t.lat - f.lat_deg).abs() <= 1e-6 && (t.lon - f.lon_deg).abs() <= 1e-6;
    let speed = match (t.speed, f.speed_mps) {
        // A TPV with a speed and no track carries a speed gpsd derived from successive
        // positions (the receiver sent none for that report): not the receiver's value.
        (Some(_), Some(_)) if t.track.is_none() => true,
        (Some(a), Some(b)) => (a - b).abs() <= 0.01 + 1e-9,
        // gpsd derives a speed from successive positions when the receiver sends none; we
        // report only what the receiver said.
        _ => true,
    };
    let track = match (t.track, f.course_deg) {
        (Some(a), Some(b)) => {
            let d = (a - b).abs();
            d.min(360.0 - d) <= 0.01 + 1e-9
        }
        _ => true,
    };
    pos && speed && track
}

fn is_nmea_text(bytes: &[u8]) -> bool {
    // Past the `#` header, mostly printable ASCII with `$` sentences.
    let body: Vec<u8> = bytes
        .split(|&b| b == b'\n')
        .filter(|l| !l.starts_with(b"#"))
        .flat_map(|l| l.iter().copied().chain(std::iter::once(b'\n')))
        .collect();
    if body.is_empty() {
        return false;
    }
    let text = body
        .iter()
        .filter(|&&b| b == b'\n' || b == b'\r' || (0x20..0x7f).contains(&b))
        .count();
    let dollars = body.iter().filter(|&&b| b == b'$').count();
    text as f64 / body.len() as f64 > 0.99 && dollars > 0
}

/// One log's row of the table.
struct Row {
    name: String,
    tpv: usize,
    any: usize,
    last: usize,
    epochs: u64,
    cycle: CycleStats,
    summary: String,
}

#[test]
#[ignore = "needs gpsd's logs: GPSD_LOGS=DEST (see ../shared/tools/get-gpsd-logs.sh)"]
fn gpsd_regression_logs() {
    let dir = common::real::gpsd_daemon_dir().expect("set GPSD_LOGS to the download folder");
    let all = logs(&dir);
    assert!(all.len() >= 150, "{} logs in {}", all.len(), dir.display());
    let mut nmea_logs = 0usize;
    let mut rows: Vec<Row> = Vec::new();
    let mut cycle_total = CycleStats::default();
    for p in &all {
        let bytes = std::fs::read(p).expect("log readable");
        let start = Instant::now();
        let mut reader = Reader::new(&bytes[..], &opts());
        let mut recs = Vec::new();
        while let Some(r) = reader
            .next_record()
            .unwrap_or_else(|e| panic!("{}: {e}", p.display()))
        {
            recs.push(r);
        }
        let cycle = *reader.cycle_stats();
        let stats = reader.into_stats();
        let took = start.elapsed();
        assert!(
            took < Duration::from_secs(10),
            "{} took {took:?}",
            p.display()
        );
        assert!(stats.balanced(), "{}: {stats:?}", p.display());
        // Fix time never decreases, except once at each time-base reset.
        let mut last = f64::NEG_INFINITY;
        let mut steps_back = 0u64;
        for r in &recs {
            if let Record::Fix(f) = r {
                if f.t_s < last {
                    steps_back += 1;
                }
                last = f.t_s;
            }
        }
        assert!(
            steps_back <= stats.time_resets,
            "{}: time decreased",
            p.display()
        );
        if !is_nmea_text(&bytes) {
            continue;
        }
        nmea_logs += 1;
        let chk = p.with_extension("log.chk");
        let Ok(chk) = std::fs::read_to_string(&chk) else {
            continue;
        };
        let fixes: Vec<&GnssFix> = recs
            .iter()
            .filter_map(|r| match r {
                Record::Fix(f) => Some(f),
                _ => None,
            })
            .collect();
        let want = tpvs(&chk);
        let same_time = |t: &Tpv, f: &&GnssFix| {
            f.utc.is_some_and(|u| {
                let d = t.t_s - u.timestamp_millis() as f64 / 1000.0;
                d.abs() < 0.0005 || (d - ROLLOVER_S).abs() < 0.0005
            })
        };
        let (mut ok, mut ok_any) = (0, 0);
        for group in &want {
            let Some(t) = group.last() else { continue };
            let hit = fixes
                .iter()
                .filter(|f| same_time(t, f))
                .any(|f| agrees(t, f));
            let hit_any = group.iter().any(|t| {
                fixes
                    .iter()
                    .filter(|f| same_time(t, f))
                    .any(|f| agrees(t, f))
            });
            ok += usize::from(hit);
            ok_any += usize::from(hit_any);
            if !hit_any
                && std::env::var("GPSD_DEBUG").is_ok_and(|d| p.to_string_lossy().contains(&d))
            {
                let near: Vec<String> = fixes
                    .iter()
                    .filter(|f| {
                        f.utc.is_some_and(|u| {
                            let d = t.t_s - u.timestamp_millis() as f64 / 1000.0;
                            d.abs() < 1.5 || (d - ROLLOVER_S).abs() < 1.5
                        })
                    })
                    .map(|f| {
                        format!(
                            "{:?} {} {} {:?} {:?}",
                            f.utc, f.lat_deg, f.lon_deg, f.speed_mps, f.course_deg
                        )
                    })
                    .collect();
                eprintln!(
                    "  gpsd t={} {} {} {:?} {:?} | ours {near:?}",
                    t.t_s, t.lat, t.lon, t.speed, t.track
                );
            }
        }
        for (sum, x) in [
            (&mut cycle_total.at_cycle_end, cycle.at_cycle_end),
            (&mut cycle_total.by_timeout, cycle.by_timeout),
            (&mut cycle_total.by_next_epoch, cycle.by_next_epoch),
            (&mut cycle_total.at_finish, cycle.at_finish),
            (&mut cycle_total.late_sentences, cycle.late_sentences),
            (&mut cycle_total.late_changed, cycle.late_changed),
            (&mut cycle_total.enders_learned, cycle.enders_learned),
        ] {
            *sum += x;
        }
        rows.push(Row {
            name: p
                .file_name()
                .map(|n| n.to_string_lossy().into_owned())
                .unwrap_or_default(),
            tpv: want.len(),
            any: ok_any,
            last: ok,
            epochs: stats.epochs,
            cycle,
            summary: stats.summary_line(),
        });
    }
    // The per-log table: gpsd's TPV epochs, how many of them one of our epochs matches (any
    // of gpsd's reports of the epoch / its last report), our epochs and how they were closed
    // (at the receiver's cycle end, by the next epoch, at the end; late sentences).
    eprintln!(
        "{:<34} {:>5} {:>5} {:>5} {:>6} {:>5} {:>5} {:>3} {:>4} {:>4}  reader",
        "log", "tpv", "any", "last", "epochs", "cycle", "next", "end", "late", "chg"
    );
    for r in &rows {
        eprintln!(
            "{:<34} {:>5} {:>5} {:>5} {:>6} {:>5} {:>5} {:>3} {:>4} {:>4}  {}",
            r.name,
            r.tpv,
            r.any,
            r.last,
            r.epochs,
            r.cycle.at_cycle_end,
            r.cycle.by_next_epoch,
            r.cycle.at_finish,
            r.cycle.late_sentences,
            r.cycle.late_changed,
            r.summary
        );
    }
    let total: usize = rows.iter().map(|r| r.tpv).sum();
    let agreed: usize = rows.iter().map(|r| r.last).sum();
    let agreed_any: usize = rows.iter().map(|r| r.any).sum();
    let mut worst: Vec<&Row> = rows.iter().filter(|r| r.any < r.tpv).collect();
    worst.sort_by_key(|r| std::cmp::Reverse(r.tpv - r.any));
    for r in &worst {
        eprintln!(
            "missed: {} {}/{} (last report {}/{})",
            r.name, r.any, r.tpv, r.last, r.tpv
        );
    }
    let ratio = agreed as f64 / total.max(1) as f64;
    let ratio_any = agreed_any as f64 / total.max(1) as f64;
    eprintln!(
        "gpsd: {nmea_logs} NMEA text logs, {total} TPV epochs: {agreed_any} agree with one of \
         gpsd's reports of the epoch ({:.3}%), {agreed} with its last report ({:.3}%); epochs \
         closed at the cycle end {}, by the next epoch {}, at the end {}, by timeout {}; late \
         sentences {} ({} would have changed the fix)",
        100.0 * ratio_any,
        100.0 * ratio,
        cycle_total.at_cycle_end,
        cycle_total.by_next_epoch,
        cycle_total.at_finish,
        cycle_total.by_timeout,
        cycle_total.late_sentences,
        cycle_total.late_changed
    );
    assert!(total > 1000, "too few TPV epochs compared: {total}");
    // gpsd reports after each sentence until it has learned the cycle, then at each sentence
    // it has seen end a cycle. Where sentences of one time disagree, its last report of the
    // epoch depends on where its cycle detector ends the cycle: in `bundg_zeus_9` (a
    // chartplotter re-sending RMC/GGA/GLL with different positions for one time) it never
    // reports after the GGA. With the reader's default options, our epoch must equal one of
    // gpsd's reports of that epoch for 99.5 % of the epochs, and its last report for 98.5 %.
    assert!(
        ratio_any >= 0.995,
        "agreement {:.3}% < 99.5%",
        100.0 * ratio_any
    );
    assert!(
        ratio >= 0.985,
        "last-report agreement {:.3}% < 98.5%",
        100.0 * ratio
    );
    // Most epochs are handed on at their cycle end, not when the next one starts (the rest:
    // the first epoch of each log, receivers whose cycle changes from one epoch to the next).
    let closed = cycle_total.at_cycle_end + cycle_total.by_next_epoch + cycle_total.at_finish;
    assert!(
        cycle_total.at_cycle_end as f64 >= 0.85 * closed as f64,
        "{cycle_total:?}"
    );
}
