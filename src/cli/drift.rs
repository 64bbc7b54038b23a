//! `deadreckon drift [FILE] [--outage 30,60,120] [--every SECONDS] [--seed N]
//! [--methods fusion,paper,cv,hold] [--json PATH] [--plot PATH.svg] [--cal FILE] [--mount ...]
//! [--format ...]`: how far each method drifts through GNSS outages.
//!
//! Without FILE it simulates the default drive (`--scenario`, `--minutes`) and scores against
//! its truth.

use std::fs::File;
use std::io::{self, BufWriter, IsTerminal, Write};
use std::path::PathBuf;

use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};

use super::args::{
    DriftMethodArg, InputArgs, NameList, NameListParser, ScenarioArg, SimCalArg, Trimmed,
    YawSource, value_name,
};
use super::config::{pipeline_config, sim_config};
use super::error::CliError;
use super::input::read_records;
use deadreckon::drift::{self, DriftConfig, plot, report};
use deadreckon::filter::{FusionSettings, Method};
use deadreckon::log::Record;
use deadreckon::pipeline::{MountEstimator, MountMode, MountState, Mounting, PipelineConfig};
use deadreckon::sample::Sensors;
use deadreckon::sim::{Scenario, simulate, uncalibrated_warning};

/// Arguments of `drift`.
#[derive(Args, Debug)]
pub struct DriftArgs {
    /// A log (file, `-` for stdin, or a directory of per-sensor files) to replay with
    /// injected outages; several are pooled, as `--drives` pools simulated drives; without
    /// one, a simulated drive.
    #[arg(value_name = "FILE")]
    pub files: Vec<String>,
    #[command(flatten)]
    pub read: InputArgs,
    /// Outage lengths, s, comma-separated.
    #[arg(long, default_value = "30,60,120")]
    pub outage: String,
    /// Sampling interval inside outages, s.
    #[arg(long, default_value_t = 1.0)]
    pub every: f64,
    /// Seed for the simulated drive and the outage placement.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Methods to compare, comma-separated: fusion, hold, cv, paper, and smoothed (the
    /// smoother over the fusion filter's run). Default: all of them.
    #[arg(long, value_parser = NameListParser::<DriftMethodArg>::new(), ignore_case = true,
          hide_possible_values = true)]
    pub methods: Option<NameList<DriftMethodArg>>,
    /// Write the figures as JSON here.
    #[arg(long)]
    pub json: Option<PathBuf>,
    /// Draw error against time into the outage here (SVG); PATH-track.svg gets the track.
    #[arg(long)]
    pub plot: Option<PathBuf>,
    /// Compass calibration file (for FILE input).
    #[arg(long)]
    pub cal: Option<String>,
    /// Scenario of the simulated drive (without FILE).
    #[arg(long, default_value = "mixed", value_parser = Trimmed::<ScenarioArg>::new(),
          ignore_case = true, hide_possible_values = true)]
    pub scenario: ScenarioArg,
    /// Length of the simulated drive, minutes (without FILE).
    #[arg(long, default_value_t = 30.0)]
    pub minutes: f64,
    /// GNSS fix rate of the simulated drive, Hz (1–10; without FILE).
    #[arg(long, default_value_t = 1.0)]
    pub gnss_hz: f64,
    /// Compass calibration of the simulated drive: `fitted` (the crate's 2-D ellipse fit on
    /// the drive's first 3 minutes, the mixed drive's car-park circles; `calibrate`'s
    /// automatic fit on the whole drive if those do not suffice) or `exact` (the simulator's
    /// own iron, a perfect calibration).
    #[arg(long, value_enum, default_value_t = SimCalArg::Fitted)]
    pub sim_cal: SimCalArg,
    /// Pool this many simulated drives (seeds SEED, SEED+1, ...) for more outages (without
    /// FILE).
    #[arg(long, default_value_t = 1)]
    pub drives: u32,
    /// Yaw rate from gyro `z` of the (mounted) body frame, or from the gyro projected on
    /// the accelerometer's `gravity` direction (any sensor orientation). Default: the
    /// pipeline's default.
    #[arg(long, value_enum)]
    pub yaw_source: Option<YawSource>,
    /// The receiver's latency for the fusion filter (a fix stamped t describes the position
    /// at t − latency), s. Default: the simulator's receiver latency for simulated drives
    /// (0.15 s), 0 for a log FILE (receiver epoch times).
    #[arg(long, value_name = "S")]
    pub gnss_latency_s: Option<f64>,
    /// How far behind the newest record a record may arrive and still be fused at its own
    /// time, s; older ones are counted `late`.
    #[arg(long, value_name = "S", default_value_t = 1.5)]
    pub reorder_window_s: f64,
    /// The sensors the vehicle has, comma-separated (`gnss,speed,compass,accel,gyro`): the
    /// records of the others are left out, on a log and on a simulated drive alike. `gnss` is
    /// needed. Default: all.
    #[arg(long, value_name = "LIST", value_parser = parse_sensors)]
    pub sensors: Option<Sensors>,
}

fn parse_sensors(s: &str) -> Result<Sensors, String> {
    s.parse::<Sensors>().map_err(|e| e.to_string())
}

/// One drive's records and the pipeline settings for it (its compass calibration).
type Drive = (Vec<Record>, PipelineConfig);

fn parse_outages(s: &str) -> Result<Vec<f64>, CliError> {
    let mut out = Vec::new();
    for part in s.split(',').map(str::trim).filter(|p| !p.is_empty()) {
        let v: f64 = part
            .parse()
            .map_err(|_| CliError::Usage(format!("--outage: not a number of seconds: {part:?}")))?;
        if !(v.is_finite() && v > 0.0 && v <= 3600.0) {
            return Err(CliError::Usage(format!(
                "--outage: {v} s is out of (0, 3600]"
            )));
        }
        if !out.contains(&v) {
            out.push(v);
        }
    }
    if out.is_empty() {
        return Err(CliError::Usage("--outage: no lengths given".into()));
    }
    Ok(out)
}

/// The navigators `--methods` names, each once, in its order, and whether it names
/// `smoothed`; all of them without it.
fn methods(given: Option<&[DriftMethodArg]>) -> (Vec<Method>, bool) {
    let Some(given) = given else {
        return (Method::ALL.to_vec(), true);
    };
    let mut out: Vec<Method> = Vec::new();
    for m in given.iter().filter_map(|m| m.navigator()) {
        if !out.contains(&m) {
            out.push(m);
        }
    }
    (out, given.contains(&DriftMethodArg::Smoothed))
}

/// The drives to benchmark on, and a line saying what they are.
fn load(a: &DriftArgs) -> Result<(Vec<Drive>, String), CliError> {
    if !a.files.is_empty() {
        if a.drives != 1 {
            return Err(CliError::Usage(
                "--drives applies to simulated drives only".into(),
            ));
        }
        let o = a.read.read_options_unmounted()?;
        let mut cfg = pipeline_config(a.cal.as_deref(), a.yaw_source)?;
        cfg.reorder_window_s = a.reorder_window_s;
        cfg.mount = a.read.mount_mode()?;
        let mut drives = Vec::with_capacity(a.files.len());
        for file in &a.files {
            let (records, stats) = read_records(file, &o)?;
            eprintln!("{}", stats.summary_line());
            report_mount(file, &records, &cfg, a.read.mount.as_deref());
            drives.push((records, cfg.clone()));
        }
        let what = match a.files.as_slice() {
            [one] => format!("log {one}"),
            many => format!("{} logs pooled: {}", many.len(), many.join(" ")),
        };
        return Ok((drives, what));
    }
    if a.cal.is_some() || a.read.mount.is_some() {
        return Err(CliError::Usage(
            "--cal and --mount apply to a log FILE only".into(),
        ));
    }
    if !(1..=100).contains(&a.drives) {
        return Err(CliError::Usage(format!(
            "--drives must be in 1..=100, got {}",
            a.drives
        )));
    }
    let scenario = Scenario::from(a.scenario);
    let cfg = sim_config(a.minutes, a.gnss_hz)?;
    let sim_cal = value_name(&a.sim_cal);
    let mut drives = Vec::new();
    for k in 0..u64::from(a.drives) {
        let seed = a.seed.wrapping_add(k);
        let d = simulate(scenario, &cfg, seed).map_err(|e| CliError::Usage(e.to_string()))?;
        let (compass, fit_failed) = d
            .compass_config_or_uncalibrated(a.sim_cal.into())
            .map_err(|e| CliError::Usage(e.to_string()))?;
        if let Some(e) = fit_failed {
            eprintln!("{}", uncalibrated_warning(seed, &e));
        }
        let mut pcfg = PipelineConfig {
            compass,
            reorder_window_s: a.reorder_window_s,
            ..PipelineConfig::default()
        };
        YawSource::apply(a.yaw_source, &mut pcfg);
        drives.push((d.records, pcfg));
    }
    let what = if a.drives == 1 {
        format!(
            "simulated {scenario} drive, {} min, seed {}, {} compass calibration",
            a.minutes, a.seed, sim_cal
        )
    } else {
        format!(
            "{} simulated {scenario} drives of {} min pooled, seeds {}..={}, {} compass calibration",
            a.drives,
            a.minutes,
            a.seed,
            a.seed.wrapping_add(u64::from(a.drives) - 1),
            sim_cal
        )
    };
    Ok((drives, what))
}

/// Says on stderr what mounting the whole log shows (`mount: FILE: mount=...`), and warns
/// when a given `--mount` contradicts it.
fn report_mount(file: &str, records: &[Record], cfg: &PipelineConfig, given: Option<&str>) {
    let mut e = MountEstimator::new(cfg.mount_settings);
    for r in records {
        e.push_record(r);
    }
    let found = match e.state() {
        MountState::Settled(m) => m.to_string(),
        MountState::NoAccelerometer => "identity (no accelerometer)".into(),
        _ => "unknown".into(),
    };
    eprintln!("mount: {file}: mount={found}");
    if let (MountMode::Fixed(g), MountState::Settled(m)) = (cfg.mount, e.state()) {
        if !m.agrees_with(&g, Mounting::CONTRADICTION_DEG) {
            eprintln!(
                "warning: --mount {} contradicts the data: they show mount={m} (down from gravity, forward from the speed changes, the yaw sign from the GNSS course rate)",
                given.unwrap_or("")
            );
        }
    }
}

/// Runs `drift`.
pub fn run(a: &DriftArgs) -> Result<(), CliError> {
    let outages_s = parse_outages(&a.outage)?;
    if !(a.every.is_finite() && a.every > 0.0 && a.every <= 60.0) {
        return Err(CliError::Usage(format!(
            "--every must be in (0, 60] s, got {}",
            a.every
        )));
    }
    let latency_s = match a.gnss_latency_s {
        Some(l) => l,
        None if a.files.is_empty() => deadreckon::sim::SimConfig::default().gnss.latency_s,
        None => 0.0,
    };
    let settings = FusionSettings {
        gnss_latency_s: latency_s,
        ..FusionSettings::default()
    };
    settings
        .validate()
        .map_err(|e| CliError::Usage(format!("--gnss-latency-s {latency_s}: {e}")))?;
    let (methods, smoothed) = methods(a.methods.as_ref().map(|l| l.0.as_slice()));
    let (drives, what) = load(a)?;
    let bar = io::stderr().is_terminal().then(|| {
        let b = ProgressBar::new(1);
        if let Ok(s) = ProgressStyle::with_template("{bar:40} {percent:>3}% {msg}") {
            b.set_style(s);
        }
        b.set_message("drift");
        b
    });
    let progress = |done: u64, total: u64| {
        if let Some(b) = &bar {
            b.set_length(total.max(1));
            b.set_position(done);
        }
    };
    let n = drives.len() as u64;
    let mut results = Vec::with_capacity(drives.len());
    let mut cfg = DriftConfig {
        outages_s,
        every_s: a.every,
        seed: a.seed,
        fusion: settings,
        sensors: a.sensors.unwrap_or_default(),
        smoothed,
        ..DriftConfig::default()
    };
    let what = match a.sensors {
        Some(s) if s != Sensors::ALL => format!("{what}, sensors {s}"),
        _ => what,
    };
    for (k, (records, pipeline)) in drives.into_iter().enumerate() {
        let k = k as u64;
        cfg.pipeline = pipeline;
        let r = drift::run(&records, &methods, &cfg, &mut |d, t| {
            progress(k * t + d, n * t)
        })
        .map_err(|e| CliError::Usage(e.to_string()))?;
        results.push(r);
    }
    // The track plot shows the first drive; the figures pool every drive.
    let first = results.first().cloned();
    let result =
        drift::pool(results, &cfg).ok_or_else(|| CliError::Usage("no drives to pool".into()))?;
    if let Some(b) = &bar {
        b.finish_and_clear();
    }
    let out = io::stdout();
    let mut w = BufWriter::new(out.lock());
    let printed = writeln!(w, "# {what}")
        .and_then(|_| report::write_table(&mut w, &result))
        .and_then(|_| w.flush());
    match printed {
        Err(e) if e.kind() == io::ErrorKind::BrokenPipe => {}
        r => r.map_err(|e| CliError::Io(format!("stdout: {e}")))?,
    }
    if let Some(p) = &a.json {
        let text = serde_json::to_string_pretty(&report::to_json(&result))
            .map_err(|e| CliError::Io(format!("{}: {e}", p.display())))?;
        File::create(p)
            .and_then(|mut f| {
                f.write_all(text.as_bytes())
                    .and_then(|_| f.write_all(b"\n"))
            })
            .map_err(|e| CliError::Io(format!("{}: {e}", p.display())))?;
    }
    if let Some(p) = &a.plot {
        plot::plot_error(&result, p, a.every.max(1.0))
            .map_err(|e| CliError::Io(format!("{}: {e}", p.display())))?;
        let tp = plot::track_path(p);
        plot::plot_track(first.as_ref().unwrap_or(&result), &tp)
            .map_err(|e| CliError::Io(format!("{}: {e}", tp.display())))?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn outage_lists_parse_and_fail_clearly() {
        assert_eq!(parse_outages("30,60,120").unwrap(), vec![30.0, 60.0, 120.0]);
        assert_eq!(parse_outages(" 45 , 45").unwrap(), vec![45.0]);
        assert!(parse_outages("30,x").is_err());
        assert!(parse_outages("-1").is_err());
        assert!(parse_outages("").is_err());
    }

    #[test]
    fn methods_are_each_taken_once_and_all_by_default() {
        let (m, smoothed) = methods(Some(&[
            DriftMethodArg::Paper,
            DriftMethodArg::Hold,
            DriftMethodArg::Paper,
        ]));
        assert_eq!(m, [Method::Paper, Method::Hold]);
        assert!(!smoothed);
        let (m, smoothed) = methods(Some(&[DriftMethodArg::Smoothed, DriftMethodArg::Fusion]));
        assert_eq!(m, [Method::Fusion]);
        assert!(smoothed);
        assert_eq!(methods(None), (Method::ALL.to_vec(), true));
    }
}
