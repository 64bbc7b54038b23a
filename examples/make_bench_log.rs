//! Writes the replay benchmark's log: a simulated one-hour mixed drive with 10 Hz GNSS and
//! 100 Hz MAG, ACC and SPD, the streams issue 4's replay target names. `--gyro` adds a
//! 100 Hz GYR stream and `--truth` the simulator's 10 Hz ground truth.
//!
//! Run: `cargo run --release --example make_bench_log -- /tmp/bench-1h.log [--gyro] [--truth]`,
//! then compare `deadreckon replay` with `deadreckon fixes` on it (README, "Benchmarks").

use deadreckon::log::Record;
use deadreckon::log::own::write_record;
use deadreckon::sim::{Scenario, SimConfig, simulate};
use std::io::{BufWriter, Write};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let gyro = args.iter().any(|a| a == "--gyro");
    let truth = args.iter().any(|a| a == "--truth");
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
        "# one hour, 10 Hz GNSS, 100 Hz MAG/ACC/SPD{}{}, seed 1",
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
        if keep {
            write_record(&mut out, r)?;
            n += 1;
        }
    }
    out.flush()?;
    eprintln!("{n} records to {path}");
    Ok(())
}
