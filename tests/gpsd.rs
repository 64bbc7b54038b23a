//! gpsd's regression captures against gpsd's own output (opt-in: needs the logs).
//!
//! `sh ../shared/tools/get-gpsd-logs.sh DEST` downloads them; set `GPSD_LOGS` to `DEST` (or
//! directly to the `test/daemon` folder). For every NMEA text log, each TPV report of gpsd
//! with a time and a position must be matched by one of our epochs with the same time
//! (±0.5 ms, or exactly 1024 weeks later: see [`ROLLOVER_S`]) and one of gpsd's reports of
//! that epoch (gpsd reports after each sentence; see the end of the test), latitude and longitude within 1e-6°, speed within 0.01 m/s and track within
//! 0.01° (when gpsd reports them); at least 99 % over all logs. Every log, binary ones
//! included, must be read to its end without a panic, within a time limit, with balanced
//! accounting.

use deadreckon::gnss::GnssFix;
use deadreckon::log::{ReadOptions, Record, RejectReason, read_all};
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

/// gpsd 3.22 moves receiver dates it finds implausible for its build (RMC dates before
/// about 2017: its leap-second count says so) forward by 1024 weeks, so its `.chk` shows a
/// 2007 log in 2026. Our default floor (2000-01-01) keeps the receiver's date: a time that
/// differs from gpsd's by exactly 1024 weeks, with the same time of day, is the same epoch.
const ROLLOVER_S: f64 = 1024.0 * 7.0 * 86_400.0;

/// Reader options: the defaults plus the opt-in time-base reset after 2 epochs, because
/// gpsd follows a receiver whose time goes back at once (`bt451` holds two sessions,
/// `humminbird-M37` repeats a stretch); `GPSD_TIME_RESET=N` changes N, `0` turns it off.
fn opts() -> ReadOptions {
    let mut o = ReadOptions::default();
    let n = std::env::var("GPSD_TIME_RESET")
        .ok()
        .and_then(|v| v.parse::<u32>().ok())
        .unwrap_or(2);
    o.epoch.time_reset_after = (n > 0).then_some(n);
    // gpsd also takes sentences without a checksum (`hp58534a`).
    o.accept_no_checksum = true;
    o
}

fn daemon_dir() -> Option<PathBuf> {
    let root = PathBuf::from(std::env::var_os("GPSD_LOGS")?);
    if root.join("gpsd-3.22").exists() || root.read_dir().ok()?.count() > 0 {
        // DEST/gpsd-*/test/daemon, or the daemon folder itself.
        for e in std::fs::read_dir(&root).ok()?.flatten() {
            let p = e.path().join("test").join("daemon");
            if p.is_dir() {
                return Some(p);
            }
        }
    }
    Some(root)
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

#[test]
#[ignore = "needs gpsd's logs: GPSD_LOGS=DEST (see ../shared/tools/get-gpsd-logs.sh)"]
fn gpsd_regression_logs() {
    let dir = daemon_dir().expect("set GPSD_LOGS to the download folder");
    let all = logs(&dir);
    assert!(all.len() >= 150, "{} logs in {}", all.len(), dir.display());
    let (mut total, mut agreed, mut agreed_any, mut nmea_logs) = (0usize, 0usize, 0usize, 0usize);
    let mut worst: Vec<(String, usize, usize)> = Vec::new();
    for p in &all {
        let bytes = std::fs::read(p).expect("log readable");
        let start = Instant::now();
        let (recs, stats) =
            read_all(&bytes[..], &opts()).unwrap_or_else(|e| panic!("{}: {e}", p.display()));
        let took = start.elapsed();
        assert!(
            took < Duration::from_secs(10),
            "{} took {took:?}",
            p.display()
        );
        assert!(stats.balanced(), "{}: {stats:?}", p.display());
        // Fix time never decreases, except once at each (opt-in) time-base reset.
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
        agreed_any += ok_any;
        total += want.len();
        agreed += ok;
        let name = p
            .file_name()
            .map(|n| n.to_string_lossy().into_owned())
            .unwrap_or_default();
        eprintln!(
            "{name}: tpv={} agreed={ok} epochs={} {} rollover={}",
            want.len(),
            stats.epochs,
            stats.summary_line(),
            stats.week_rollover_corrected
        );
        if ok < want.len() {
            worst.push((name, want.len(), ok));
        }
        let _ = stats.rejected(RejectReason::Binary);
    }
    worst.sort_by_key(|w| std::cmp::Reverse(w.1 - w.2));
    for w in worst.iter().take(15) {
        eprintln!("disagree: {} tpv={} agreed={}", w.0, w.1, w.2);
    }
    let ratio = agreed as f64 / total.max(1) as f64;
    let ratio_any = agreed_any as f64 / total.max(1) as f64;
    eprintln!(
        "gpsd: {nmea_logs} NMEA text logs, {total} TPV epochs: {agreed} agree with gpsd's last \
         report of the epoch ({:.3}%), {agreed_any} with one of its reports of the epoch ({:.3}%)",
        100.0 * ratio,
        100.0 * ratio_any
    );
    assert!(total > 1000, "too few TPV epochs compared: {total}");
    // gpsd reports after each sentence. Where sentences of one time disagree, its last report
    // of the epoch depends on where its cycle detector ends the cycle: in `bundg_zeus_9` (a
    // chartplotter re-sending RMC/GGA/GLL with different positions for one time) it never
    // reports after the GGA, in `ch-4701` (RMC a second ahead of GGA) it does. Our epoch
    // takes RMC/GLL's position; it must equal one of gpsd's reports of that epoch for 99 %
    // of the epochs (the figure), and gpsd's last report for at least 98.5 %.
    assert!(
        ratio_any >= 0.99,
        "agreement {:.3}% < 99%",
        100.0 * ratio_any
    );
    assert!(
        ratio >= 0.985,
        "last-report agreement {:.3}% < 98.5%",
        100.0 * ratio
    );
}
