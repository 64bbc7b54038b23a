//! Writes the replay benchmark's log: a simulated one-hour mixed drive with 10 Hz GNSS and
//! 100 Hz MAG, ACC, GYR and SPD (issue 4's replay performance target).
//!
//! Run: `cargo run --release --example make_bench_log -- /tmp/bench-1h.log`, then compare
//! `deadreckon replay` with `deadreckon fixes` on it (README, "Benchmarks").

use deadreckon::log::own::write_record;
use deadreckon::sim::{Scenario, SimConfig, simulate};
use std::io::{BufWriter, Write};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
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
        "# one hour, 10 Hz GNSS, 100 Hz MAG/ACC/GYR/SPD, seed 1"
    )?;
    for r in &drive.records {
        write_record(&mut out, r)?;
    }
    out.flush()?;
    eprintln!("{} records to {path}", drive.records.len());
    Ok(())
}
