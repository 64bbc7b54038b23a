//! `deadreckon fixes FILE|- [--format auto|nmea|log|gnsslogger|csv] [--date YYYY-MM-DD] [--json]`:
//! one row per GNSS epoch on stdout, a summary of the accounting as the last stderr line.

use super::CliError;
use clap::Args;
use deadreckon::gnss::GnssFix;
use deadreckon::log::{CsvMapping, Format, Mount, ReadOptions, Reader, Record, Stats};
use std::fs::File;
use std::io::{self, BufWriter, Read, Write};
use std::path::{Path, PathBuf};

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
    /// Input format.
    #[arg(long, default_value = "auto", value_parser = ["auto", "nmea", "log", "gnsslogger", "csv"])]
    pub format: String,
    /// Date for inputs whose sentences carry none (GGA-only logs), YYYY-MM-DD.
    #[arg(long)]
    pub date: Option<String>,
    /// One JSON object per line instead of CSV.
    #[arg(long)]
    pub json: bool,
    /// CSV column mapping: `key=column[*scale],...`, or `@FILE` with one pair a line.
    #[arg(long)]
    pub map: Option<String>,
    /// Sensor mounting (`x=-z,y=x,z=-y` or `rpy=ROLL,PITCH,YAW` degrees); fixes are not
    /// affected, it is accepted so that one option set serves every command.
    #[arg(long)]
    pub mount: Option<String>,
    /// Receiver dates before this are moved forward 1024 weeks (GPS week rollover),
    /// YYYY-MM-DD. Default 2000-01-01.
    #[arg(long)]
    pub rollover_floor: Option<String>,
    /// User-equivalent range error (1σ, m) for sigma_m from HDOP. Default 5.
    #[arg(long)]
    pub uere_m: Option<f64>,
    /// Accept a new timeline after N consecutive epochs that went back in time (receiver
    /// reset, concatenated logs); off by default (time going backwards is rejected).
    #[arg(long, value_name = "N")]
    pub time_reset_after: Option<u32>,
    /// Accept NMEA sentences without a `*hh` checksum (rejected as no_checksum by default).
    #[arg(long)]
    pub accept_no_checksum: bool,
}

fn parse_date(s: &str, what: &str) -> Result<chrono::NaiveDate, CliError> {
    chrono::NaiveDate::parse_from_str(s, "%Y-%m-%d")
        .map_err(|_| CliError::Usage(format!("{what} `{s}`: want YYYY-MM-DD")))
}

fn options(a: &FixesArgs) -> Result<ReadOptions, CliError> {
    let mut o = ReadOptions {
        format: a.format.parse::<Format>().map_err(CliError::Usage)?,
        ..Default::default()
    };
    if let Some(d) = &a.date {
        o.epoch.time.date = Some(parse_date(d, "--date")?);
    }
    if let Some(d) = &a.rollover_floor {
        o.epoch.time.rollover_floor = parse_date(d, "--rollover-floor")?;
    }
    if let Some(u) = a.uere_m {
        if !(u.is_finite() && u > 0.0) {
            return Err(CliError::Usage(format!(
                "--uere-m {u}: want a positive number"
            )));
        }
        o.epoch.uere_m = u;
    }
    o.accept_no_checksum = a.accept_no_checksum;
    if let Some(n) = a.time_reset_after {
        if n == 0 {
            return Err(CliError::Usage("--time-reset-after: want N ≥ 1".into()));
        }
        o.epoch.time_reset_after = Some(n);
    }
    if let Some(m) = &a.mount {
        o.mount = m
            .parse::<Mount>()
            .map_err(|e| CliError::Usage(e.to_string()))?;
    }
    if let Some(m) = &a.map {
        let text = match m.strip_prefix('@') {
            Some(path) => std::fs::read_to_string(path)
                .map_err(|e| CliError::Usage(format!("--map {m}: {e}")))?,
            None => m.clone(),
        };
        o.csv = Some(
            text.parse::<CsvMapping>()
                .map_err(|e| CliError::Usage(e.to_string()))?,
        );
    }
    Ok(o)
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

fn dir_files(p: &Path) -> Result<Vec<PathBuf>, CliError> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(p)
        .map_err(|e| CliError::Io(format!("{}: {e}", p.display())))?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.is_file())
        .collect();
    v.sort();
    Ok(v)
}

/// Runs `fixes`.
pub fn run(a: FixesArgs) -> Result<(), CliError> {
    let o = options(&a)?;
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
        let mut all: Vec<GnssFix> = Vec::new();
        let mut stats = Stats::default();
        for p in dir_files(Path::new(&a.input))? {
            let f = File::open(&p).map_err(|e| CliError::Io(format!("{}: {e}", p.display())))?;
            let mut fo = o.clone();
            if fo.format == Format::Auto && p.extension().is_some_and(|e| e == "csv") {
                fo.format = Format::Csv;
            }
            let (recs, s) = match deadreckon::log::read_all(f, &fo) {
                Ok(x) => x,
                // A file of another kind in the folder (Sensor Logger's barometer.csv):
                // say so and go on.
                Err(deadreckon::log::ReadError::Format(m)) => {
                    eprintln!("deadreckon: {}: skipped: {m}", p.display());
                    continue;
                }
                Err(e) => return Err(CliError::Io(format!("{}: {e}", p.display()))),
            };
            stats.merge(&s);
            all.extend(recs.into_iter().filter_map(|r| match r {
                Record::Fix(f) => Some(f),
                _ => None,
            }));
        }
        all.sort_by(|x, y| x.t_s.total_cmp(&y.t_s));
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
