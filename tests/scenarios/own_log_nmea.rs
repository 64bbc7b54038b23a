//! The crate's own log with NMEA (`docs/log-format.md`): `T,NMEA,` lines interleaved with
//! 50 Hz MAG/ACC/GYR/SPD lines, generated from a simulated city drive. Every fix must carry
//! the logger time `T` of its epoch's first sentence, and be handed on as soon as the
//! receiver's cycle ends: after the line that ends the cycle and before every sensor sample
//! that follows it. Before the cycle is learned (the first epoch), and when a cycle end
//! never comes, the fix comes out within `EpochOptions::cycle_timeout_s` of its first
//! sentence.

use common::nmea::{dm, sentence as nmea};
use deadreckon::gnss::GnssFix;
use deadreckon::log::{EpochOptions, ReadOptions, Reader, Record, own};
use deadreckon::sim::{Scenario, SimConfig, simulate};

/// The receiver's cycle for one fix: `(delay after its first sentence, s, sentence)`.
/// `full`: RMC, VTG, GGA, GSA spread over 80 ms; otherwise RMC and GGA at the same `T`
/// (what a converter of `FIX` lines writes).
fn cycle(f: &GnssFix, full: bool) -> Vec<(f64, String)> {
    let utc = f.utc.unwrap_or_default();
    let hms = utc.format("%H%M%S%.3f").to_string();
    let (lat, lon) = (dm(f.lat_deg, 2), dm(f.lon_deg, 3));
    let ns = if f.lat_deg >= 0.0 { 'N' } else { 'S' };
    let ew = if f.lon_deg >= 0.0 { 'E' } else { 'W' };
    let kn = f.speed_mps.unwrap_or(0.0) / 0.514_444;
    let course = f.course_deg.map(|c| format!("{c:.1}")).unwrap_or_default();
    let rmc = nmea(&format!(
        "GPRMC,{hms},A,{lat},{ns},{lon},{ew},{kn:.2},{course},{},,,A",
        utc.format("%d%m%y")
    ));
    let gga = nmea(&format!(
        "GPGGA,{hms},{lat},{ns},{lon},{ew},1,10,1.0,{:.1},M,47.0,M,,",
        f.alt_m.unwrap_or(500.0)
    ));
    if !full {
        return vec![(0.0, rmc), (0.0, gga)];
    }
    let vtg = nmea(&format!(
        "GPVTG,{course},T,,M,{kn:.2},N,{:.2},K,A",
        kn * 1.852
    ));
    let gsa = nmea("GPGSA,A,3,04,05,09,12,24,,,,,,,,1.8,1.0,1.5");
    vec![(0.0, rmc), (0.02, vtg), (0.05, gga), (0.08, gsa)]
}

/// One epoch as written: the `T` of its first and of its last sentence.
struct Written {
    first_t: f64,
    end_t: f64,
}

/// The drive as the crate's log: sensor lines as the simulator gives them, each fix as its
/// NMEA cycle. `cut(k)`: the k-th cycle loses its last sentence (its end never comes);
/// `gap(k)`: the k-th fix is not sent at all (an outage).
fn write_log(
    full: bool,
    cut: impl Fn(usize) -> bool,
    gap: impl Fn(usize) -> bool,
) -> (Vec<u8>, Vec<Written>) {
    let cfg = SimConfig {
        duration_s: 40.0,
        ..SimConfig::default()
    };
    let drive = simulate(Scenario::City, &cfg, 7).expect("simulate");
    // (T, order, line): NMEA sentences after the first go where their `T` puts them.
    let mut lines: Vec<(f64, usize, Vec<u8>)> = Vec::new();
    let mut written = Vec::new();
    let mut k = 0;
    for r in &drive.records {
        match r {
            Record::Fix(f) => {
                k += 1;
                if gap(k) {
                    continue;
                }
                let mut c = cycle(f, full);
                if cut(k) {
                    c.pop();
                }
                let end_t = f.t_s + c.last().map_or(0.0, |s| s.0);
                written.push(Written {
                    first_t: f.t_s,
                    end_t,
                });
                for (dt, s) in c {
                    let mut line = Vec::new();
                    own::write_nmea(&mut line, f.t_s + dt, &s).expect("write");
                    lines.push((f.t_s + dt, lines.len(), line));
                }
            }
            Record::Truth(_) => {}
            r => {
                let mut line = Vec::new();
                own::write_record(&mut line, r).expect("write");
                lines.push((r.t_s(), lines.len(), line));
            }
        }
    }
    lines.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    (lines.into_iter().flat_map(|l| l.2).collect(), written)
}

/// Reads the log; returns the records in the order they were handed on.
fn read(log: &[u8]) -> (Vec<Record>, deadreckon::log::CycleStats) {
    let mut r = Reader::new(log, &ReadOptions::default());
    let mut out = Vec::new();
    while let Some(rec) = r.next_record().expect("read") {
        out.push(rec);
    }
    let st = r.stats();
    assert!(st.balanced(), "{st:?}");
    assert_eq!(st.rejected_total(), 0, "{}", st.summary_line());
    (out, *r.cycle_stats())
}

/// Sensor samples handed on before and after the fix at `i`: the latest before, the
/// earliest after.
fn around(recs: &[Record], i: usize) -> (f64, f64) {
    let sensor = |r: &&Record| !matches!(r, Record::Fix(_));
    let before = recs[..i]
        .iter()
        .filter(sensor)
        .map(Record::t_s)
        .fold(f64::NEG_INFINITY, f64::max);
    let after = recs[i + 1..]
        .iter()
        .filter(sensor)
        .map(Record::t_s)
        .fold(f64::INFINITY, f64::min);
    (before, after)
}

fn fixes(recs: &[Record]) -> Vec<(usize, &GnssFix)> {
    recs.iter()
        .enumerate()
        .filter_map(|(i, r)| match r {
            Record::Fix(f) => Some((i, f)),
            _ => None,
        })
        .collect()
}

#[test]
fn fixes_come_out_at_their_cycle_end_with_the_first_sentences_time() {
    let timeout_s = EpochOptions::default().cycle_timeout_s;
    for full in [false, true] {
        let (log, written) = write_log(full, |_| false, |_| false);
        let (recs, cycle) = read(&log);
        let got = fixes(&recs);
        assert_eq!(got.len(), written.len(), "full {full}");
        assert!(written.len() >= 35, "{}", written.len());
        for (k, ((i, f), w)) in got.iter().zip(&written).enumerate() {
            assert_eq!(
                f.t_s, w.first_t,
                "full {full}, fix {k}: the first sentence's T"
            );
            let (before, after) = around(&recs, *i);
            if k == 0 {
                // The cycle is not known yet: the next epoch's start or the timeout.
                assert!(before <= w.first_t + timeout_s, "fix 0: {before}");
            } else {
                assert!(
                    before <= w.end_t && after >= w.end_t,
                    "full {full}, fix {k}: cycle end {}, samples before up to {before}, \
                     after from {after}",
                    w.end_t
                );
            }
        }
        // Every epoch but the first is handed on at its cycle end; nothing comes late.
        assert_eq!(cycle.at_cycle_end, written.len() as u64 - 1, "{cycle:?}");
        assert_eq!(cycle.late_sentences, 0, "{cycle:?}");
    }
}

#[test]
fn a_cycle_whose_end_never_comes_is_handed_on_by_the_timeout() {
    let timeout_s = EpochOptions::default().cycle_timeout_s;
    // Fix 10 loses its GSA and fixes 11 to 15 are not sent: an outage right after it.
    let (log, written) = write_log(true, |k| k == 10, |k| (11..=15).contains(&k));
    let (recs, cycle) = read(&log);
    let got = fixes(&recs);
    assert_eq!(got.len(), written.len());
    let (i, f) = got[9];
    let w = &written[9];
    assert_eq!(f.t_s, w.first_t);
    let (before, after) = around(&recs, i);
    let deadline = w.first_t + timeout_s;
    // Out at the first line past the deadline: after every sample up to it, before the rest.
    assert!(
        before <= deadline && after > deadline && before > w.end_t,
        "deadline {deadline}: samples before up to {before}, after from {after}"
    );
    assert!(after - deadline < 0.1, "{after}");
    // This epoch and the first (before the cycle is known) are the only ones not handed on
    // at their cycle end, and nothing came late.
    assert!(cycle.by_timeout >= 1, "{cycle:?}");
    assert_eq!(cycle.by_timeout + cycle.by_next_epoch, 2, "{cycle:?}");
    assert_eq!(cycle.at_cycle_end, written.len() as u64 - 2, "{cycle:?}");
    assert_eq!(cycle.late_sentences, 0, "{cycle:?}");
    // The epoch after the outage starts where the cycle is known: at its end again.
    let (i, _) = got[10];
    let (before, after) = around(&recs, i);
    assert!(before <= written[10].end_t && after >= written[10].end_t);
}
