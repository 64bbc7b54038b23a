//! Writes the replay benchmark's log: a simulated one-hour mixed drive with 10 Hz GNSS and
//! 100 Hz MAG, ACC and SPD, the streams issue 4's replay target names. `--gyro` adds a
//! 100 Hz GYR stream and `--truth` the simulator's 10 Hz ground truth; `--nmea` writes each
//! fix as a receiver would, one `$GPRMC` and one `$GPGGA` line at the fix's `T` (degrees and
//! minutes, valid checksums), instead of a `FIX` line.
//!
//! Run: `cargo run --release -p deadreckon-tools --bin make_bench_log -- /tmp/bench-1h.log [--gyro] [--truth]
//! [--nmea]`, then compare `deadreckon replay` with `deadreckon fixes` on it (README,
//! "Benchmarks").

use chrono::{Datelike, Timelike};
use deadreckon::gnss::{FixKind, GnssFix};
use deadreckon::log::Record;
use deadreckon::log::checksum;
use deadreckon::log::{write_nmea, write_record};
use deadreckon::sim::{Scenario, SimConfig, simulate};
use std::io::{BufWriter, Write};

/// `value` as NMEA degrees and minutes: `deg_digits` digits of degrees, minutes to 1e-5,
/// and the hemisphere letter.
fn degrees_minutes(value: f64, deg_digits: usize, pos: char, neg: char) -> String {
    let a = value.abs();
    // Rounded as a whole, so that 59.999996 minutes carry into the degrees.
    let e5_min = (a * 60.0 * 1e5).round() as u64;
    let (deg, rest) = (e5_min / (60 * 100_000), e5_min % (60 * 100_000));
    let hemisphere = if value < 0.0 { neg } else { pos };
    format!(
        "{deg:0deg_digits$}{:02}.{:05},{hemisphere}",
        rest / 100_000,
        rest % 100_000
    )
}

fn sentence(body: &str) -> String {
    format!("${body}*{:02X}", checksum(body))
}

/// GGA fix quality for a fix kind.
fn quality(kind: FixKind) -> u8 {
    match kind {
        FixKind::None => 0,
        FixKind::Gps => 1,
        FixKind::Dgps => 2,
        FixKind::Rtk => 4,
        FixKind::RtkFloat => 5,
        FixKind::Dr => 6,
        FixKind::Manual => 7,
        FixKind::Sim => 8,
    }
}

/// One RMC and one GGA sentence for `f` (which must carry UTC).
fn rmc_gga(f: &GnssFix) -> Option<(String, String)> {
    let u = f.utc?;
    let ms = u.timestamp_subsec_millis();
    let hms = if ms % 10 == 0 {
        format!(
            "{:02}{:02}{:02}.{:02}",
            u.hour(),
            u.minute(),
            u.second(),
            ms / 10
        )
    } else {
        format!("{:02}{:02}{:02}.{ms:03}", u.hour(), u.minute(), u.second())
    };
    let date = format!("{:02}{:02}{:02}", u.day(), u.month(), u.year() % 100);
    let pos = format!(
        "{},{}",
        degrees_minutes(f.lat_deg, 2, 'N', 'S'),
        degrees_minutes(f.lon_deg, 3, 'E', 'W')
    );
    let status = if f.kind.is_gnss_position() { 'A' } else { 'V' };
    let knots = f
        .speed_mps
        .map(|v| format!("{:.3}", v * 3600.0 / 1852.0))
        .unwrap_or_default();
    let course = f.course_deg.map(|c| format!("{c:.2}")).unwrap_or_default();
    let rmc = sentence(&format!(
        "GPRMC,{hms},{status},{pos},{knots},{course},{date},,,A"
    ));
    let sats = f.sats.map(|n| format!("{n:02}")).unwrap_or_default();
    let hdop = f.hdop.map(|h| format!("{h:.1}")).unwrap_or_default();
    let alt = f.alt_m.map(|a| format!("{a:.1}")).unwrap_or_default();
    let gga = sentence(&format!(
        "GPGGA,{hms},{pos},{},{sats},{hdop},{alt},M,0.0,M,,",
        quality(f.kind)
    ));
    Some((rmc, gga))
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let gyro = args.iter().any(|a| a == "--gyro");
    let truth = args.iter().any(|a| a == "--truth");
    let nmea = args.iter().any(|a| a == "--nmea");
    if let Some(a) = args
        .iter()
        .find(|a| a.starts_with("--") && !["--gyro", "--truth", "--nmea"].contains(&a.as_str()))
    {
        return Err(format!("unknown option {a}: want --gyro, --truth, --nmea").into());
    }
    let path = args
        .iter()
        .find(|a| !a.starts_with("--"))
        .cloned()
        .unwrap_or_else(|| "/tmp/bench-1h.log".into());
    let mut cfg = SimConfig {
        duration_s: 3600.0,
        ..SimConfig::default()
    };
    cfg.gnss.rate_hz = 10.0;
    cfg.mag.rate_hz = 100.0;
    cfg.acc.rate_hz = 100.0;
    cfg.gyro.rate_hz = 100.0;
    cfg.speed.rate_hz = 100.0;
    let drive = simulate(Scenario::Mixed, &cfg, 1)?;
    let mut out = BufWriter::new(std::fs::File::create(&path)?);
    writeln!(
        out,
        "# one hour, 10 Hz GNSS{}, 100 Hz MAG/ACC/SPD{}{}, seed 1",
        if nmea { " (RMC + GGA)" } else { "" },
        if gyro { "/GYR" } else { "" },
        if truth { ", 10 Hz truth" } else { "" }
    )?;
    let mut n = 0usize;
    for r in &drive.records {
        let keep = match r {
            Record::Gyr { .. } => gyro,
            Record::Truth(_) => truth,
            _ => true,
        };
        if !keep {
            continue;
        }
        match r {
            Record::Fix(f) if nmea => {
                let (rmc, gga) = rmc_gga(f).ok_or("a simulated fix without UTC")?;
                write_nmea(&mut out, f.t_s, &rmc)?;
                write_nmea(&mut out, f.t_s, &gga)?;
            }
            _ => write_record(&mut out, r)?,
        }
        n += 1;
    }
    out.flush()?;
    eprintln!("{n} records to {path}");
    Ok(())
}
