//! `deadreckon replay FILE|- [--format ...] [--mount ...] [--cal FILE] [--every SECONDS]
//! [--method fusion|hold|cv|paper] [--out PATH.csv|PATH.geojson|PATH.gpx]`: an estimate every
//! `--every` seconds, during outages too, as CSV on stdout.

use super::CliError;
use super::input::{InputArgs, Source, read_dir_records};
use super::track::{self, Point};
use clap::Args;
use deadreckon::filter::methods::navigator;
use deadreckon::filter::{Counters, Estimate, FusionSettings, Navigator};
use deadreckon::log::{Reader, Stats};
use deadreckon::pipeline::{Pipeline, PipelineConfig};
use deadreckon::replay::Replay;
use std::io::{self, BufWriter, IsTerminal, Read, Write};

/// Arguments of `replay`.
#[derive(Args, Debug)]
pub struct ReplayArgs {
    /// Input file, `-` for stdin, or a directory of per-sensor files.
    pub input: String,
    #[command(flatten)]
    pub read: InputArgs,
    /// Calibration file (JSON from `deadreckon calibrate`).
    #[arg(long)]
    pub cal: Option<String>,
    /// Seconds between estimates.
    #[arg(long, default_value_t = 1.0)]
    pub every: f64,
    /// Navigator.
    #[arg(long, default_value = "fusion", value_parser = ["fusion", "hold", "cv", "paper"])]
    pub method: String,
    /// Also write the track: `.csv`, `.geojson` (or `.json`) or `.gpx`, by extension.
    #[arg(long)]
    pub out: Option<String>,
    /// The receiver's latency (a fix stamped t describes the position at t − latency), s:
    /// set it for logs whose fixes are stamped on arrival. Default 0.
    #[arg(long, value_name = "S", default_value_t = 0.0)]
    pub gnss_latency_s: f64,
    /// Yaw rate from gyro `z` of the (mounted) body frame, or from the gyro projected on
    /// the accelerometer's `gravity` direction (any sensor orientation). Default: the
    /// pipeline's default.
    #[arg(long, value_parser = ["z", "gravity"])]
    pub yaw_source: Option<String>,
}

/// Reads `Read` and counts the bytes, for the progress bar.
struct Counting<R> {
    inner: R,
    bar: Option<indicatif::ProgressBar>,
}

impl<R: Read> Read for Counting<R> {
    fn read(&mut self, buf: &mut [u8]) -> io::Result<usize> {
        let n = self.inner.read(buf)?;
        if let Some(b) = &self.bar {
            b.inc(n as u64);
        }
        Ok(n)
    }
}

fn progress(len: u64) -> Option<indicatif::ProgressBar> {
    if !io::stderr().is_terminal() || len == 0 {
        return None;
    }
    let bar = indicatif::ProgressBar::new(len);
    if let Ok(style) = indicatif::ProgressStyle::with_template(
        "{bar:40} {bytes}/{total_bytes} {bytes_per_sec} eta {eta}",
    ) {
        bar.set_style(style);
    }
    Some(bar)
}

/// The filter's counters as ` key=value` pairs for the summary line.
pub fn counters_summary(c: &Counters) -> String {
    format!(
        " gnss_accepted={} gnss_rejected={} heading_accepted={} heading_rejected={} speed_accepted={} speed_rejected={} yaw_rate_accepted={} yaw_rate_rejected={} resets={}",
        c.gnss.accepted,
        c.gnss.rejected,
        c.heading.accepted,
        c.heading.rejected,
        c.speed.accepted,
        c.speed.rejected,
        c.yaw_rate.accepted,
        c.yaw_rate.rejected,
        c.resets
    )
}

enum OutKind {
    Csv,
    GeoJson,
    Gpx,
}

fn out_kind(path: &str) -> Result<OutKind, CliError> {
    let lower = path.to_ascii_lowercase();
    if lower.ends_with(".csv") {
        Ok(OutKind::Csv)
    } else if lower.ends_with(".geojson") || lower.ends_with(".json") {
        Ok(OutKind::GeoJson)
    } else if lower.ends_with(".gpx") {
        Ok(OutKind::Gpx)
    } else {
        Err(CliError::Usage(format!(
            "--out {path}: want a .csv, .geojson or .gpx file"
        )))
    }
}

/// Applies `--yaw-source z|gravity` (None: leave the default).
pub fn apply_yaw_source(cfg: &mut PipelineConfig, yaw_source: Option<&str>) {
    match yaw_source {
        Some("gravity") => cfg.yaw_from_gravity = true,
        Some("z") => cfg.yaw_from_gravity = false,
        _ => {}
    }
}

/// Builds the pipeline settings from the shared options, `--cal` and `--yaw-source`.
pub fn pipeline_config(
    cal: Option<&str>,
    yaw_source: Option<&str>,
) -> Result<PipelineConfig, CliError> {
    let mut cfg = PipelineConfig::default();
    apply_yaw_source(&mut cfg, yaw_source);
    if let Some(path) = cal {
        return super::calibrate::pipeline_with_cal(path, cfg);
    }
    Ok(cfg)
}

/// Runs `replay`.
pub fn run(a: ReplayArgs) -> Result<(), CliError> {
    if !(a.every.is_finite() && a.every > 0.0) {
        return Err(CliError::Usage(format!(
            "--every {}: want a positive number of seconds",
            a.every
        )));
    }
    let kind = a.out.as_deref().map(out_kind).transpose()?;
    let o = a.read.read_options()?;
    let cfg = pipeline_config(a.cal.as_deref(), a.yaw_source.as_deref())?;
    let pipeline =
        Pipeline::new(cfg).map_err(|e| CliError::Usage(format!("compass settings: {e}")))?;
    let settings = FusionSettings {
        gnss_latency_s: a.gnss_latency_s,
        ..FusionSettings::default()
    };
    settings
        .validate()
        .map_err(|e| CliError::Usage(format!("--gnss-latency-s {}: {e}", a.gnss_latency_s)))?;
    let nav: Box<dyn Navigator> = navigator(&a.method, &settings)
        .ok_or_else(|| CliError::Usage(format!("--method {}: unknown", a.method)))?;
    let mut replay = Replay::new(pipeline, nav, a.every);

    let stdout = io::stdout();
    let mut out = BufWriter::new(stdout.lock());
    writeln!(out, "{}", track::HEADER).map_err(|e| CliError::Io(format!("writing output: {e}")))?;
    let mut points: Vec<Point> = Vec::new();
    let keep = kind.is_some();
    let mut last: Option<Estimate> = None;
    let mut write_err: Option<io::Error> = None;

    let stats: Stats = {
        let mut emit = |e: &Estimate, r: &Replay<dyn Navigator>| {
            let p = Point {
                time: r
                    .pipeline()
                    .utc_at(e.t_s)
                    .map(|u| u.to_rfc3339_opts(chrono::SecondsFormat::Millis, true)),
                est: *e,
            };
            if write_err.is_none() {
                if let Err(err) = writeln!(out, "{}", track::csv_row(&p)) {
                    write_err = Some(err);
                }
            }
            last = Some(*e);
            if keep {
                points.push(p);
            }
        };
        // Estimates are collected per record and written after it, so that the UTC clock
        // used for their time is the pipeline's as of that record.
        let mut pending: Vec<Estimate> = Vec::new();
        let mut feed = |rec: &deadreckon::log::Record, replay: &mut Replay<dyn Navigator>| {
            replay.push(rec, &mut |e| pending.push(*e));
            for e in pending.drain(..) {
                emit(&e, replay);
            }
        };
        let stats = match Source::open(&a.input)? {
            Source::Dir(files) => {
                let (recs, stats) = read_dir_records(&files, &o)?;
                for r in &recs {
                    feed(r, &mut replay);
                }
                stats
            }
            src => {
                let (reader, bar): (Box<dyn Read>, _) = match src {
                    Source::File(f, len) => {
                        let bar = progress(len);
                        (
                            Box::new(Counting {
                                inner: io::BufReader::with_capacity(1 << 16, f),
                                bar: bar.clone(),
                            }),
                            bar,
                        )
                    }
                    _ => (Box::new(io::stdin().lock()), None),
                };
                let mut reader = Reader::new(reader, &o);
                loop {
                    match reader.next_record() {
                        Ok(Some(r)) => feed(&r, &mut replay),
                        Ok(None) => break,
                        Err(e) => {
                            if let Some(b) = &bar {
                                b.finish_and_clear();
                            }
                            eprintln!("{}", reader.stats().summary_line());
                            return Err(CliError::Io(e.to_string()));
                        }
                    }
                }
                if let Some(b) = &bar {
                    b.finish_and_clear();
                }
                reader.into_stats()
            }
        };
        let mut tail: Vec<Estimate> = Vec::new();
        replay.finish(&mut |e| tail.push(*e));
        for e in &tail {
            emit(e, &replay);
        }
        stats
    };
    if let Some(e) = write_err {
        return Err(CliError::Io(format!("writing output: {e}")));
    }
    out.flush()
        .map_err(|e| CliError::Io(format!("writing output: {e}")))?;

    if let (Some(path), Some(kind)) = (&a.out, kind) {
        let text = match kind {
            OutKind::Csv => {
                let mut s = String::from(track::HEADER);
                s.push('\n');
                for p in &points {
                    s.push_str(&track::csv_row(p));
                    s.push('\n');
                }
                s
            }
            OutKind::GeoJson => track::geojson(&points),
            OutKind::Gpx => track::gpx(&points, &a.input),
        };
        std::fs::write(path, text).map_err(|e| CliError::Io(format!("{path}: {e}")))?;
    }

    for r in stats.examples.iter().take(5) {
        eprintln!("line {}: {}: {}", r.line, r.reason, r.excerpt);
    }
    let counters = last.map(|e| e.counters).unwrap_or_default();
    let p = replay.pipeline().stats();
    eprintln!(
        "{}{} invalid_sensor={} stuck={} saturated={} stale_fix={} speed_disagrees_gnss={} heading_disturbed={}",
        stats.summary_line(),
        counters_summary(&counters),
        p.invalid_sensor,
        p.stuck,
        p.saturated,
        p.stale_fix,
        p.speed_disagrees_gnss,
        p.disturbed
    );
    Ok(())
}
