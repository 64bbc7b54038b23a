//! `deadreckon fixes FILE|- [--format auto|nmea|log|gnsslogger|csv] [--date YYYY-MM-DD] [--json]`:
//! one row per GNSS epoch on stdout, a summary of the accounting as the last stderr line.

use super::args::InputArgs;
use super::error::CliError;
use super::input::read_records;
use clap::Args;
use deadreckon::gnss::GnssFix;
use deadreckon::log::{ReadOptions, Reader, Record, Stats};
use std::fs::File;
use std::io::{self, BufWriter, Read, Write};
use std::path::Path;

/// The CSV header, exactly.
pub const HEADER: &str = "time,lat,lon,alt_m,fix,sats,hdop,speed_mps,course_deg,sigma_m";

/// How many rejected lines are shown on stderr before the summary.
const EXAMPLES: usize = 5;

/// Arguments of `fixes`.
#[derive(Args, Debug)]
pub struct FixesArgs {
    /// Input file, `-` for stdin, or a directory (every file in it is read and the epochs
    /// merged by time: Sensor Logger writes one CSV per sensor).
    pub input: String,
    #[command(flatten)]
    pub read: InputArgs,
    /// One JSON object per line instead of CSV.
    #[arg(long)]
    pub json: bool,
}

/// Appends `x` with `decimals` fixed decimals (as `{:.N}` does, without the slow exact
/// float formatting): rounds `|x|·10^N` to an integer.
fn push_fixed(out: &mut String, x: f64, decimals: u32) {
    use std::fmt::Write as _;
    let scale = 10u64.pow(decimals);
    let scaled = (x.abs() * scale as f64).round();
    if !scaled.is_finite() || scaled >= 1e18 {
        let _ = write!(out, "{x:.prec$}", prec = decimals as usize);
        return;
    }
    let scaled = scaled as u64;
    if x < 0.0 {
        out.push('-');
    }
    let _ = write!(
        out,
        "{}.{:0w$}",
        scaled / scale,
        scaled % scale,
        w = decimals as usize
    );
}

fn push_cell(out: &mut String, v: Option<f64>, decimals: u32) {
    if let Some(x) = v {
        push_fixed(out, x, decimals);
    }
}

fn time_str(f: &GnssFix) -> Option<String> {
    f.utc
        .map(|u| u.to_rfc3339_opts(chrono::SecondsFormat::Millis, true))
}

/// Appends one CSV row under [`HEADER`] (without the line end).
pub fn push_csv_row(out: &mut String, f: &GnssFix) {
    use std::fmt::Write as _;
    if let Some(t) = time_str(f) {
        out.push_str(&t);
    }
    out.push(',');
    push_fixed(out, f.lat_deg, 9);
    out.push(',');
    push_fixed(out, f.lon_deg, 9);
    out.push(',');
    push_cell(out, f.alt_m, 3);
    out.push(',');
    out.push_str(f.kind.as_str());
    out.push(',');
    if let Some(n) = f.sats {
        let _ = write!(out, "{n}");
    }
    out.push(',');
    if let Some(h) = f.hdop {
        let _ = write!(out, "{h}");
    }
    out.push(',');
    push_cell(out, f.speed_mps, 3);
    out.push(',');
    push_cell(out, f.course_deg, 3);
    out.push(',');
    push_cell(out, f.sigma_m, 3);
}

/// One CSV row under [`HEADER`].
pub fn csv_row(f: &GnssFix) -> String {
    let mut s = String::with_capacity(96);
    push_csv_row(&mut s, f);
    s
}

/// One JSON object with the same keys; unknown values are `null`.
pub fn json_row(f: &GnssFix) -> String {
    let num = |v: Option<f64>| {
        v.map(serde_json::Value::from)
            .unwrap_or(serde_json::Value::Null)
    };
    let mut m = serde_json::Map::new();
    m.insert(
        "time".into(),
        time_str(f)
            .map(serde_json::Value::from)
            .unwrap_or(serde_json::Value::Null),
    );
    m.insert("lat".into(), num(Some(f.lat_deg)));
    m.insert("lon".into(), num(Some(f.lon_deg)));
    m.insert("alt_m".into(), num(f.alt_m));
    m.insert("fix".into(), f.kind.as_str().into());
    m.insert(
        "sats".into(),
        f.sats
            .map(serde_json::Value::from)
            .unwrap_or(serde_json::Value::Null),
    );
    m.insert("hdop".into(), num(f.hdop));
    m.insert("speed_mps".into(), num(f.speed_mps));
    m.insert("course_deg".into(), num(f.course_deg));
    m.insert("sigma_m".into(), num(f.sigma_m));
    serde_json::Value::Object(m).to_string()
}

fn write_fix(out: &mut impl Write, f: &GnssFix, json: bool) -> Result<(), CliError> {
    let mut line = if json { json_row(f) } else { csv_row(f) };
    line.push('\n');
    out.write_all(line.as_bytes())
        .map_err(|e| CliError::Io(format!("writing output: {e}")))
}

fn report(stats: &Stats) {
    for r in stats.examples.iter().take(EXAMPLES) {
        eprintln!("line {}: {}: {}", r.line, r.reason, r.excerpt);
    }
    if stats.week_rollover_corrected > 0 || stats.time_resets > 0 {
        eprintln!(
            "note: {} receiver date(s) moved forward 1024 weeks, {} time-base reset(s)",
            stats.week_rollover_corrected, stats.time_resets
        );
    }
    eprintln!("{}", stats.summary_line());
}

/// Reads one source, writing fixes as they come (streaming); `live` flushes each row (stdin
/// may be a receiver).
fn stream(
    src: impl Read,
    o: &ReadOptions,
    out: &mut impl Write,
    json: bool,
    live: bool,
) -> Result<Stats, CliError> {
    let mut r = Reader::new(src, o);
    loop {
        match r.next_record() {
            Ok(Some(Record::Fix(f))) => {
                write_fix(out, &f, json)?;
                if live {
                    out.flush()
                        .map_err(|e| CliError::Io(format!("writing output: {e}")))?;
                }
            }
            Ok(Some(_)) => {}
            Ok(None) => break,
            Err(e) => {
                report(r.stats());
                return Err(CliError::Io(e.to_string()));
            }
        }
    }
    Ok(r.into_stats())
}

/// Runs `fixes`.
pub fn run(a: FixesArgs) -> Result<(), CliError> {
    let o = a.read.read_options()?;
    let stdout = io::stdout();
    let mut out = BufWriter::new(stdout.lock());
    let emit_header = |out: &mut BufWriter<io::StdoutLock<'_>>| -> Result<(), CliError> {
        if !a.json {
            writeln!(out, "{HEADER}").map_err(|e| CliError::Io(format!("writing output: {e}")))?;
        }
        Ok(())
    };
    let stats = if a.input == "-" {
        emit_header(&mut out)?;
        stream(io::stdin().lock(), &o, &mut out, a.json, true)?
    } else if Path::new(&a.input).is_dir() {
        // Several files (one per sensor): read each, merge the epochs by time.
        let (recs, stats) = read_records(&a.input, &o)?;
        let all: Vec<GnssFix> = recs
            .into_iter()
            .filter_map(|r| match r {
                Record::Fix(f) => Some(f),
                _ => None,
            })
            .collect();
        emit_header(&mut out)?;
        for f in &all {
            write_fix(&mut out, f, a.json)?;
        }
        stats
    } else {
        let f = File::open(&a.input).map_err(|e| CliError::Io(format!("{}: {e}", a.input)))?;
        emit_header(&mut out)?;
        stream(
            io::BufReader::with_capacity(1 << 16, f),
            &o,
            &mut out,
            a.json,
            false,
        )?
    };
    out.flush()
        .map_err(|e| CliError::Io(format!("writing output: {e}")))?;
    report(&stats);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn fixed_matches_std_formatting() {
        for x in [
            0.0,
            1.0,
            -1.0,
            48.1173,
            -122.1737079613,
            5.144444,
            359.9996,
            0.0005,
            1e-12,
            12345.6789,
        ] {
            for d in [3u32, 9] {
                let mut s = String::new();
                push_fixed(&mut s, x, d);
                assert_eq!(s, format!("{x:.prec$}", prec = d as usize), "{x} {d}");
            }
        }
    }
}
