//! `deadreckon live --in SPEC [--in SPEC]... [--out SPEC]... [--emit nmea|json|csv]
//! [--rate HZ] [--talker GN|GP] [--pace X]` plus `replay`'s reader and filter options: read
//! a receiver and sensors as they arrive, write the fused fix as NMEA with dead-reckoning
//! flags (or gpsd-style JSON, or the replay CSV). See `docs/live.md`.

use super::args::{InputArgs, NavArgs};
use super::config::{dr_error, nav_configs};
use super::error::CliError;
use super::output::summary_tail;
use super::track::{self, Point};
use clap::Args;
use deadreckon::filter::Method;
use deadreckon::live::{Align, InSpec, LiveConfig, OutSpec, Report};
use deadreckon::live::{EpochFormat, JsonFormat, NmeaFormat, OutEpoch};
use deadreckon::log::Stats;
use deadreckon::nmea_out::Talker;
use deadreckon::pipeline::{DeadReckoner, Grid};
use std::time::Duration;

/// Highest output rate, Hz.
pub const MAX_RATE_HZ: f64 = 50.0;

/// Arguments of `live`.
#[derive(Args, Debug)]
pub struct LiveArgs {
    /// Input: `-`, FILE, `tcp://HOST:PORT`, `tcp-listen://ADDR:PORT`, `udp://ADDR:PORT`,
    /// `serial:PATH[@BAUD]` or `gpsd://HOST:PORT`. Repeat to merge inputs.
    #[arg(long = "in", value_name = "SPEC", required = true)]
    pub inputs: Vec<String>,
    /// Output: `-`, FILE, `udp://HOST:PORT`, `tcp-listen://ADDR:PORT` or `pty:PATH`.
    /// Repeat to write several. Default `-`.
    #[arg(long = "out", value_name = "SPEC")]
    pub outputs: Vec<String>,
    /// What each epoch is written as.
    #[arg(long, default_value = "nmea", value_parser = ["nmea", "json", "csv"])]
    pub emit: String,
    /// Epochs per second of the stream's clock.
    #[arg(long, value_name = "HZ", default_value_t = 1.0)]
    pub rate: f64,
    /// NMEA talker.
    #[arg(long, default_value = "GN", value_parser = ["GN", "GP"])]
    pub talker: String,
    /// Replay FILE inputs at X times their own clock; 0 reads them as fast as they can be
    /// read.
    #[arg(long, value_name = "X", default_value_t = 0.0)]
    pub pace: f64,
    #[command(flatten)]
    pub read: InputArgs,
    #[command(flatten)]
    pub nav: NavArgs,
    /// Merging inputs of different clocks: `auto` moves a log-format input that counts
    /// from its logger's start onto the receivers' UTC by arrival; `none` takes every time
    /// as it is.
    #[arg(long, default_value = "auto", value_parser = ["auto", "none"])]
    pub align: String,
    /// HDT is written while the heading sigma is at most this, degrees.
    #[arg(long, value_name = "DEG", default_value_t = NmeaFormat::DEFAULT_HEADING_MAX_SIGMA_DEG)]
    pub hdt_max_sigma_deg: f64,
    /// Print the summary line to stderr once a minute too.
    #[arg(long)]
    pub stats: bool,
}

/// `--emit csv`: the replay header and rows (epochs without a position have no row).
struct CsvFormat;

impl EpochFormat for CsvFormat {
    fn header(&self) -> Option<Vec<u8>> {
        Some(format!("{}\n", track::HEADER).into_bytes())
    }
    fn epoch(&mut self, e: &OutEpoch, out: &mut Vec<u8>) {
        let Some(est) = e.estimate.filter(|_| e.solution.has_position()) else {
            return;
        };
        let p = Point {
            time: e
                .utc
                .map(|u| u.to_rfc3339_opts(chrono::SecondsFormat::Millis, true)),
            est,
        };
        out.extend_from_slice(track::csv_row(&p).as_bytes());
        out.push(b'\n');
    }
}

/// The summary line: the reader's accounting over every input, the dead reckoner's
/// counters (as `replay` prints them), then live's own.
pub fn summary(r: &Report) -> String {
    let mut all = Stats::default();
    for i in &r.inputs {
        all.merge(&i.stats);
    }
    let mut s = format!(
        "{}{} epochs={} no_fix_epochs={} clock_epochs={} unaligned={} latency_p50_ms={:.3} latency_p99_ms={:.3} latency_max_ms={:.3} uptime_s={:.1}",
        all.summary_line(),
        summary_tail(&r.dr),
        r.epochs,
        r.no_fix_epochs,
        r.clock_epochs,
        r.unaligned,
        r.latency.p50_ms,
        r.latency.p99_ms,
        r.latency.max_ms,
        r.uptime_s
    );
    for (k, i) in r.inputs.iter().enumerate() {
        s.push_str(&format!(
            " in{k}={} in{k}_format={} in{k}_records={} in{k}_connects={} in{k}_drops={}",
            i.spec,
            i.format.map_or("unknown", |f| f.as_str()),
            i.records,
            i.connects,
            i.drops
        ));
        if i.gpsd_json > 0 {
            s.push_str(&format!(" in{k}_gpsd_json={}", i.gpsd_json));
        }
    }
    for (k, o) in r.outputs.iter().enumerate() {
        s.push_str(&format!(
            " out{k}={} out{k}_written={} out{k}_dropped={} out{k}_errors={}",
            o.spec, o.written, o.dropped, o.errors
        ));
        if o.clients > 0 || o.clients_dropped > 0 {
            s.push_str(&format!(
                " out{k}_clients={} out{k}_clients_dropped={}",
                o.clients, o.clients_dropped
            ));
        }
    }
    s
}

/// Runs `live`.
pub fn run(a: LiveArgs) -> Result<(), CliError> {
    if !(a.rate.is_finite() && a.rate > 0.0 && a.rate <= MAX_RATE_HZ) {
        return Err(CliError::Usage(format!(
            "--rate {}: want a rate in (0, {MAX_RATE_HZ}] Hz",
            a.rate
        )));
    }
    if !(a.pace.is_finite() && a.pace >= 0.0) {
        return Err(CliError::Usage(format!(
            "--pace {}: want 0 (as fast as possible) or a positive factor",
            a.pace
        )));
    }
    if !(a.hdt_max_sigma_deg.is_finite() && a.hdt_max_sigma_deg >= 0.0) {
        return Err(CliError::Usage(format!(
            "--hdt-max-sigma-deg {}: want a non-negative number",
            a.hdt_max_sigma_deg
        )));
    }
    let grid = Grid::new(1.0 / a.rate).map_err(|e| CliError::Usage(format!("--rate: {e}")))?;
    let inputs = a
        .inputs
        .iter()
        .map(|s| InSpec::parse(s).map_err(|e| CliError::Usage(format!("--in {e}"))))
        .collect::<Result<Vec<_>, _>>()?;
    let mut outputs = a
        .outputs
        .iter()
        .map(|s| OutSpec::parse(s).map_err(|e| CliError::Usage(format!("--out {e}"))))
        .collect::<Result<Vec<_>, _>>()?;
    if outputs.is_empty() {
        outputs.push(OutSpec::Stdout);
    }
    if inputs.iter().filter(|i| **i == InSpec::Stdin).count() > 1 {
        return Err(CliError::Usage("--in -: standard input given twice".into()));
    }
    let read = a.read.read_options()?;
    let (cfg, settings) = nav_configs(&a.nav)?;
    let nav = Method::from(a.nav.method)
        .navigator(&settings)
        .map_err(|e| CliError::Usage(format!("--gnss-latency-s {}: {e}", a.nav.gnss_latency_s)))?;
    let dr = DeadReckoner::with_schedule(cfg, nav, grid).map_err(dr_error)?;
    let talker = if a.talker == "GP" {
        Talker::Gp
    } else {
        Talker::Gn
    };
    let format: Box<dyn EpochFormat> = match a.emit.as_str() {
        "json" => Box::new(JsonFormat),
        "csv" => Box::new(CsvFormat),
        _ => {
            let mut f = NmeaFormat::new(talker);
            f.uere_m = read.epoch.uere_m;
            f.heading_max_sigma_deg = a.hdt_max_sigma_deg;
            Box::new(f)
        }
    };
    let live = LiveConfig {
        inputs,
        outputs,
        read,
        pace: a.pace,
        align: if a.align == "none" {
            Align::None
        } else {
            Align::Auto
        },
        stats_every: a.stats.then_some(Duration::from_secs(60)),
    };
    let stop = deadreckon::live::install_signal_handlers();
    let report = deadreckon::live::run(&live, dr, grid, format, stop, &mut |r| {
        eprintln!("{}", summary(r));
    })
    .map_err(|e| CliError::Io(e.to_string()))?;
    for i in &report.inputs {
        for r in i.stats.examples.iter().take(5) {
            eprintln!("{}: line {}: {}: {}", i.spec, r.line, r.reason, r.excerpt);
        }
        if let Some(e) = &i.error {
            eprintln!("deadreckon: {}: {e}", i.spec);
        }
    }
    eprintln!("{}", summary(&report));
    Ok(())
}
