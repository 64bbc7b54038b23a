//! The crate's own log format (`docs/log-format.md`): one record a line, comma-separated,
//! `#` starts a comment line. This file holds the writer; reading goes through the same
//! accounting as every other format.

use super::record::{Record, Truth};
use crate::gnss::GnssFix;
use std::io::{self, Write};

fn opt(v: Option<f64>) -> String {
    v.map(|x| x.to_string()).unwrap_or_default()
}

/// Writes one `T,NMEA,<sentence>` line.
pub fn write_nmea<W: Write>(w: &mut W, t_s: f64, sentence: &str) -> io::Result<()> {
    writeln!(w, "{t_s},NMEA,{}", sentence.trim_end_matches(['\r', '\n']))
}

/// Writes one `T,FIX,...` line. The horizontal accuracy field carries `sigma_m`.
pub fn write_fix<W: Write>(w: &mut W, f: &GnssFix) -> io::Result<()> {
    let utc = f
        .utc
        .map(|u| u.to_rfc3339_opts(chrono::SecondsFormat::AutoSi, true))
        .unwrap_or_default();
    writeln!(
        w,
        "{},FIX,{},{},{},{},{},{},{}",
        f.t_s,
        utc,
        f.lat_deg,
        f.lon_deg,
        opt(f.alt_m),
        opt(f.sigma_m),
        opt(f.speed_mps),
        opt(f.course_deg)
    )
}

/// Writes one record as a line of the crate's log format. Floats use Rust's shortest
/// round-trip representation, so reading the line back gives the same `f64`s.
pub fn write_record<W: Write>(w: &mut W, r: &Record) -> io::Result<()> {
    match r {
        Record::Fix(f) => write_fix(w, f),
        Record::Mag { t_s, ut } => writeln!(w, "{t_s},MAG,{},{},{}", ut[0], ut[1], ut[2]),
        Record::Acc { t_s, mps2 } => writeln!(w, "{t_s},ACC,{},{},{}", mps2[0], mps2[1], mps2[2]),
        Record::Gyr { t_s, rad_s } => {
            writeln!(w, "{t_s},GYR,{},{},{}", rad_s[0], rad_s[1], rad_s[2])
        }
        Record::Spd { t_s, mps } => writeln!(w, "{t_s},SPD,{mps}"),
        Record::Heading {
            t_s,
            heading_deg,
            is_true,
        } => {
            // Heading records travel as NMEA heading sentences.
            let body = if *is_true {
                format!("HCHDT,{heading_deg:.1},T")
            } else {
                format!("HCHDM,{heading_deg:.1},M")
            };
            let cs = body.bytes().fold(0u8, |a, b| a ^ b);
            write_nmea(w, *t_s, &format!("${body}*{cs:02X}"))
        }
        Record::Truth(Truth {
            t_s,
            lat_deg,
            lon_deg,
            heading_deg,
            speed_mps,
        }) => writeln!(
            w,
            "{t_s},TRUTH,{lat_deg},{lon_deg},{},{}",
            opt(*heading_deg),
            opt(*speed_mps)
        ),
    }
}
