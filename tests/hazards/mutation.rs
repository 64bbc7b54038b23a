//! A deterministic mutation loop through the whole pipeline, log bytes to estimates
//! (hazards A1–A12, B1, E1, F1): fixed seed, a few seconds, runs with every `cargo test`.
//!
//! Valid input (the crate's own log with NMEA records interleaved, and plain NMEA) is
//! mutated: bytes flipped, inserted, deleted, lines duplicated, swapped and truncated,
//! NaN/inf/huge numbers spliced into fields. For every mutant: no panic, the reader's
//! accounting holds (`lines = accepted + Σ rejected`), and the filter's state stays finite
//! with a symmetric positive definite covariance after every input.

use common::nmea::{dm, sentence as nmea};
use deadreckon::DeadReckoner;
use deadreckon::filter::{Fusion, FusionSettings, Outcome, Rejection};
use deadreckon::log::{ReadOptions, Reader, Record, own};
use deadreckon::pipeline::PipelineConfig;
use deadreckon::sim::{Scenario, SimConfig, simulate};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// GGA and RMC for one fix.
fn sentences(f: &deadreckon::gnss::GnssFix) -> [String; 2] {
    let utc = f.utc.unwrap_or_default();
    let hms = utc.format("%H%M%S%.3f").to_string();
    let lat = dm(f.lat_deg, 2);
    let ns = if f.lat_deg >= 0.0 { 'N' } else { 'S' };
    let lon = dm(f.lon_deg, 3);
    let ew = if f.lon_deg >= 0.0 { 'E' } else { 'W' };
    let gga = nmea(&format!(
        "GPGGA,{hms},{lat},{ns},{lon},{ew},1,09,0.9,{:.1},M,47.0,M,,",
        f.alt_m.unwrap_or(500.0)
    ));
    let kn = f.speed_mps.unwrap_or(0.0) / 0.514_444;
    let rmc = nmea(&format!(
        "GPRMC,{hms},A,{lat},{ns},{lon},{ew},{kn:.2},{:.1},{},,,A",
        f.course_deg.unwrap_or(0.0),
        utc.format("%d%m%y")
    ));
    [gga, rmc]
}

/// About 90 s of a simulated city drive: own-format records, every fourth fix also as
/// `T,NMEA,` GGA/RMC records; and the same fixes as a plain NMEA stream.
fn base_inputs() -> (Vec<u8>, Vec<u8>) {
    let cfg = SimConfig {
        duration_s: 90.0,
        ..SimConfig::default()
    };
    let drive = simulate(Scenario::City, &cfg, 11).expect("simulate");
    let mut log = Vec::new();
    let mut plain = Vec::new();
    let mut n = 0;
    for r in &drive.records {
        own::write_record(&mut log, r).expect("write");
        if let Record::Fix(f) = r {
            n += 1;
            for s in sentences(f) {
                if n % 4 == 0 {
                    own::write_nmea(&mut log, f.t_s, &s).expect("write");
                }
                plain.extend_from_slice(s.as_bytes());
                plain.extend_from_slice(b"\r\n");
            }
        }
    }
    (log, plain)
}

const SPLICES: [&str; 10] = [
    "NaN", "inf", "-inf", "1e39", "-0", "", "99999", "+5", "1e300", "0x10",
];

fn mutate(base: &[u8], rng: &mut ChaCha8Rng) -> Vec<u8> {
    let mut v = base.to_vec();
    let n = rng.random_range(1..=8);
    for _ in 0..n {
        if v.is_empty() {
            break;
        }
        let at = rng.random_range(0..v.len());
        match rng.random_range(0..9) {
            0 => v[at] ^= 1 << rng.random_range(0..8),
            1 => v[at] = rng.random(),
            2 => {
                let len = rng.random_range(1..64).min(v.len() - at);
                v.drain(at..at + len);
            }
            3 => {
                let junk: Vec<u8> = (0..rng.random_range(1..32)).map(|_| rng.random()).collect();
                v.splice(at..at, junk);
            }
            4 => {
                // Duplicate or move a whole line.
                let start = v[..at]
                    .iter()
                    .rposition(|&b| b == b'\n')
                    .map_or(0, |i| i + 1);
                let end = v[at..]
                    .iter()
                    .position(|&b| b == b'\n')
                    .map_or(v.len(), |i| at + i + 1);
                let line = v[start..end].to_vec();
                let to = rng.random_range(0..v.len());
                v.splice(to..to, line);
            }
            5 => {
                // Splice a bad number after a comma.
                if let Some(i) = v[at..].iter().position(|&b| b == b',') {
                    let s = SPLICES[rng.random_range(0..SPLICES.len())];
                    let i = at + i + 1;
                    let end = v[i..]
                        .iter()
                        .position(|&b| b == b',' || b == b'\n')
                        .map_or(v.len(), |j| i + j);
                    v.splice(i..end, s.bytes());
                }
            }
            6 => v.truncate(at),
            7 => {
                // A long run without a newline.
                let run = vec![b'9'; rng.random_range(100..5000)];
                v.splice(at..at, run);
            }
            _ => {
                // Swap two digits (a corruption the XOR checksum misses).
                if at + 1 < v.len() && v[at].is_ascii_digit() && v[at + 1].is_ascii_digit() {
                    v.swap(at, at + 1);
                }
            }
        }
    }
    v
}

fn run_one(bytes: &[u8]) {
    let mut reader = Reader::new(bytes, &ReadOptions::default());
    let fusion = Fusion::new(FusionSettings::default()).expect("fusion");
    let mut dr = DeadReckoner::new(PipelineConfig::default(), fusion).expect("pipeline");
    let mut last_t = f64::NEG_INFINITY;
    while let Ok(Some(r)) = reader.next_record() {
        if !matches!(dr.push(&r), Outcome::Rejected(Rejection::Dropped(_))) {
            if let Some(st) = dr.navigator().state() {
                assert!(st.x.iter().all(|v| v.is_finite()), "state not finite");
                assert!(st.is_healthy(), "state not finite or P not SPD");
            }
            let t = r.t_s();
            if t.is_finite() && t > last_t {
                last_t = t;
                if let Some(e) = dr.estimate(t) {
                    for v in [
                        e.lat_deg,
                        e.lon_deg,
                        e.heading_deg,
                        e.speed_mps,
                        e.radius95_m,
                    ] {
                        assert!(v.is_finite(), "estimate not finite: {e:?}");
                    }
                }
            }
        }
    }
    let s = reader.stats();
    assert_eq!(
        s.lines,
        s.accepted + s.rejected_total(),
        "accounting: {s:?}"
    );
}

#[test]
fn mutated_logs_never_break_the_pipeline() {
    let (log, plain) = base_inputs();
    let mut rng = ChaCha8Rng::seed_from_u64(0x5eed);
    run_one(&log);
    run_one(&plain);
    for i in 0..60 {
        let base = if i % 2 == 0 { &log } else { &plain };
        let m = mutate(base, &mut rng);
        run_one(&m);
    }
}

#[test]
fn random_bytes_never_break_the_pipeline() {
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..200 {
        let len = rng.random_range(0..4096);
        let v: Vec<u8> = (0..len).map(|_| rng.random()).collect();
        run_one(&v);
    }
}
