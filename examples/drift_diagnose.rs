//! Where in an outage each method's radius95 stops covering its error: the default
//! simulated drive, through the real pipeline, per 10 s bin of time into the outage.
//!
//! `cargo run --release --example drift_diagnose [SEED] [GNSS_CORR_S]` (the second argument
//! overrides the correlation time of the simulated GNSS error, default 60 s).

use deadreckon::compass::CompassConfig;
use deadreckon::drift::{self, DriftConfig};
use deadreckon::filter::Method;
use deadreckon::pipeline::PipelineConfig;
use deadreckon::sim::{Scenario, SimConfig, simulate};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let seed: u64 = std::env::args()
        .nth(1)
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(1);
    let mut sim = SimConfig::default();
    if let Some(c) = std::env::args().nth(2) {
        sim.gnss.error_corr_s = c.parse()?;
    }
    let d = simulate(Scenario::Mixed, &sim, seed)?;
    let cfg = DriftConfig {
        outages_s: vec![60.0],
        pipeline: PipelineConfig {
            compass: CompassConfig {
                iron: d.exact_iron_correction(),
                ..CompassConfig::default()
            },
            ..PipelineConfig::default()
        },
        ..DriftConfig::default()
    };
    let r = drift::run(&d.records, &Method::ALL, &cfg, &mut |_, _| {})?;
    println!(
        "seed {seed}, GNSS error correlation {} s: radius95 coverage and median error/radius95 by time into 60 s outages",
        sim.gnss.error_corr_s
    );
    for m in &r.methods {
        let l = &m.lengths[0];
        let mut line = format!("{:<7}", m.name);
        for b in 0..6 {
            let (lo, hi) = (b as f64 * 10.0, (b + 1) as f64 * 10.0 + 1e-9);
            let eps: Vec<_> = l
                .outages
                .iter()
                .flat_map(|o| o.epochs.iter())
                .filter(|e| e.t_into_s > lo && e.t_into_s <= hi)
                .collect();
            let cov = eps.iter().filter(|e| e.err_m <= e.radius95_m).count() as f64
                / eps.len().max(1) as f64;
            let ratios: Vec<f64> = eps
                .iter()
                .map(|e| e.err_m / e.radius95_m.max(1e-9))
                .collect();
            let med = drift::median(&ratios).unwrap_or(f64::NAN);
            line += &format!("  {lo:>3.0}-{:<3.0}s cov {cov:.2} e/r {med:.2}", hi.floor());
        }
        println!("{line}");
    }
    Ok(())
}
