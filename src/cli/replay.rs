//! `deadreckon replay FILE|- [--format ...] [--mount ...] [--cal FILE] [--every SECONDS]
//! [--method fusion|hold|cv|paper] [--out PATH.csv|PATH.geojson|PATH.gpx]`: an estimate every
//! `--every` seconds, during outages too, as CSV on stdout. `--smooth`: the fixed-interval
//! smoother over the fusion filter's forward pass, on the same grid and header.

use super::args::{InputArgs, NavArgs};
use super::config::{dr_error, nav_configs};
use super::error::CliError;
use super::input::Source;
use super::output::summary_tail;
use super::track::{self, Point};
use clap::Args;
use deadreckon::filter::{FusionSettings, Method};
use deadreckon::log::{Merge, Reader};
use deadreckon::pipeline::{Grid, Mounting, Pipeline, Sample};
use deadreckon::replay::{PlanError, READ_AHEAD, ReplayPlan};
use std::io::{self, BufWriter, IsTerminal, Read, Write};

/// Arguments of `replay`.
#[derive(Args, Debug)]
pub struct ReplayArgs {
    /// Input file, `-` for stdin, or a directory of per-sensor files.
    pub input: String,
    #[command(flatten)]
    pub read: InputArgs,
    #[command(flatten)]
    pub nav: NavArgs,
    /// Seconds between estimates.
    #[arg(long, default_value_t = 1.0)]
    pub every: f64,
    /// Also write the track: `.csv`, `.geojson` (or `.json`) or `.gpx`, by extension.
    #[arg(long)]
    pub out: Option<String>,
    /// Smooth: every outage constrained at both ends (a Rauch–Tung–Striebel pass backwards
    /// over the fusion filter's run). The mode and the time and distance since the last
    /// fix stay as the forward pass saw them.
    #[arg(long)]
    pub smooth: bool,
}

/// The CLI's words for why a plan cannot be made or started.
fn plan_error(e: PlanError, settings: &FusionSettings) -> CliError {
    match e {
        PlanError::SmoothNeedsFusion(method) => CliError::Usage(format!(
            "--smooth smooths the fusion filter's run: not --method {method}"
        )),
        PlanError::Settings(e) => {
            CliError::Usage(format!("--gnss-latency-s {}: {e}", settings.gnss_latency_s))
        }
        PlanError::DeadReckoner(e) => dr_error(e),
    }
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

/// Runs `replay`.
pub fn run(a: ReplayArgs) -> Result<(), CliError> {
    let grid = Grid::new(a.every).map_err(|e| CliError::Usage(format!("--every: {e}")))?;
    let kind = a.out.as_deref().map(out_kind).transpose()?;
    let o = a.read.read_options_unmounted()?;
    let (mut cfg, settings) = nav_configs(&a.nav)?;
    cfg.mount = a.read.mount_mode()?;
    let plan = ReplayPlan::new(cfg, settings, Method::from(a.nav.method), grid, a.smooth)
        .map_err(|e| plan_error(e, &settings))?;

    let stdout = io::stdout();
    let mut out = BufWriter::new(stdout.lock());
    writeln!(out, "{}", track::HEADER).map_err(|e| CliError::Io(format!("writing output: {e}")))?;
    let mut points: Vec<Point> = Vec::new();
    let keep = kind.is_some();
    let mut write = |s: &Sample| -> Result<(), CliError> {
        let p = Point {
            time: s
                .utc
                .map(|u| u.to_rfc3339_opts(chrono::SecondsFormat::Millis, true)),
            est: s.estimate,
        };
        writeln!(out, "{}", track::csv_row(&p))
            .map_err(|e| CliError::Io(format!("writing output: {e}")))?;
        if keep {
            points.push(p);
        }
        Ok(())
    };

    let (stats, dr, pipeline) = match Source::open(&a.input)? {
        Source::Dir(dir) => {
            let merged = Merge::open_dir(&dir, &o).map_err(|e| CliError::Io(e.to_string()))?;
            for (p, why) in merged.skipped() {
                eprintln!("deadreckon: {}: skipped: {why}", p.display());
            }
            let mut replay = plan
                .start(merged, READ_AHEAD)
                .map_err(|e| plan_error(e, &settings))?;
            for s in replay.by_ref() {
                write(&s.map_err(|e| CliError::Io(e.to_string()))?)?;
            }
            let (merged, dr, pipeline) = replay.into_parts();
            (merged.stats(), dr, pipeline)
        }
        src => {
            // A file is read in batches (`replay::READ_AHEAD`); stdin may be a live source,
            // whose estimates should not wait for the records after them.
            let (reader, bar, read_ahead): (Box<dyn Read>, _, _) = match src {
                Source::File(f, len) => {
                    let bar = progress(len);
                    (
                        Box::new(Counting {
                            inner: io::BufReader::with_capacity(1 << 16, f),
                            bar: bar.clone(),
                        }),
                        bar,
                        READ_AHEAD,
                    )
                }
                _ => (Box::new(io::stdin().lock()), None, 1),
            };
            let mut replay = plan
                .start(Reader::new(reader, &o), read_ahead)
                .map_err(|e| plan_error(e, &settings))?;
            let mut failed = None;
            for s in replay.by_ref() {
                match s {
                    Ok(s) => write(&s)?,
                    Err(e) => {
                        failed = Some(e);
                        break;
                    }
                }
            }
            if let Some(b) = &bar {
                b.finish_and_clear();
            }
            if let Some(e) = failed {
                eprintln!("{}", replay.records().stats().summary_line());
                return Err(CliError::Io(e.to_string()));
            }
            let (reader, dr, pipeline) = replay.into_parts();
            (reader.into_stats(), dr, pipeline)
        }
    };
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
    for w in mount_warnings(&pipeline, a.read.mount.as_deref()) {
        eprintln!("{w}");
    }
    eprintln!(
        "{}{} mount={}",
        stats.summary_line(),
        summary_tail(&dr),
        mount_text(pipeline.mounting())
    );
    Ok(())
}

/// The mounting for the summary line: its `--mount` form, `unknown` while not found.
pub fn mount_text(m: Option<Mounting>) -> String {
    m.map_or_else(|| "unknown".into(), |m| m.to_string())
}

/// `warning:` lines about the mounting: a given one that the data contradict, an automatic
/// one that could not be found.
pub fn mount_warnings(p: &Pipeline, given: Option<&str>) -> Vec<String> {
    let mut out = Vec::new();
    if let Some(found) = p.mount_contradiction() {
        out.push(format!(
            "warning: --mount {} contradicts the data: they show mount={found} (down from gravity, forward from the speed changes, the yaw sign from the GNSS course rate)",
            given.unwrap_or("")
        ));
    }
    let waited = p.stats().awaiting_mount;
    if p.mounting().is_none() {
        out.push(format!(
            "warning: the sensor mounting could not be found from the data ({waited} sensor samples unused): give --mount"
        ));
    }
    out
}
