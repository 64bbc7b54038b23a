//! Dead reckoning through a tunnel: a simulated drive with a known speed-sensor scale error
//! and gyro bias, replayed through the fusion filter; prints what the filter learned and its
//! error against the simulator's truth inside the tunnel.
//!
//! Run: `cargo run --release --example fusion`

use deadreckon::DeadReckoner;
use deadreckon::compass::CompassConfig;
use deadreckon::filter::{Fusion, FusionSettings, Mode};
use deadreckon::geodesy::horizontal_distance_m;
use deadreckon::pipeline::{Grid, PipelineConfig};
use deadreckon::replay::Replay;
use deadreckon::sample::Record;
use deadreckon::sim::{Scenario, SimConfig, simulate};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let cfg = SimConfig {
        duration_s: 600.0,
        ..SimConfig::default()
    };
    let drive = simulate(Scenario::Tunnel, &cfg, 4)?;
    println!(
        "simulated: speed scale error {:+.1} %, gyro bias {:+.2} °/s, gyro scale error {:+.1} %",
        100.0 * cfg.speed.scale_error,
        cfg.gyro.bias_rad_s[2].to_degrees(),
        100.0 * cfg.gyro.scale_error
    );
    // The vehicle's compass is calibrated (the simulator knows its iron exactly).
    let pipeline = PipelineConfig {
        compass: CompassConfig {
            iron: drive.exact_iron_correction(),
            ..CompassConfig::default()
        },
        ..PipelineConfig::default()
    };
    let fusion = Fusion::new(FusionSettings::default())?;
    let dr = DeadReckoner::with_schedule(pipeline, fusion, Grid::new(1.0)?)?;
    let truths: Vec<_> = drive
        .records
        .iter()
        .filter_map(|r| match r {
            Record::Truth(t) => Some(*t),
            _ => None,
        })
        .collect();

    let records = drive
        .records
        .iter()
        .cloned()
        .map(Ok::<_, std::convert::Infallible>);
    let mut replay = Replay::new(records, dr);
    let (mut worst_m, mut dr_epochs, mut covered) = (0.0f64, 0u32, 0u32);
    for s in replay.by_ref() {
        let e = s?.estimate;
        // The truth record at the estimate's time (both on 0.1 s multiples).
        let i = truths.partition_point(|t| t.t_s < e.t_s - 1e-6);
        if let (Some(t), Mode::Dr | Mode::Degraded) = (truths.get(i), e.mode) {
            let err = horizontal_distance_m(t.lat_deg, t.lon_deg, e.lat_deg, e.lon_deg);
            worst_m = worst_m.max(err);
            dr_epochs += 1;
            covered += u32::from(err <= e.radius95_m);
        }
    }
    let learned = replay
        .dead_reckoner()
        .learned()
        .ok_or("filter never initialised")?;
    println!(
        "learned:   speed scale {:.4} ± {:.4}, gyro bias {:+.3} ± {:.3} °/s, gyro scale error {:+.3}, heading bias {:+.2} ± {:.2}°",
        learned.speed_scale,
        learned.speed_scale_sigma,
        learned.gyro_bias_rad_s.to_degrees(),
        learned.gyro_bias_sigma_rad_s.to_degrees(),
        learned.gyro_scale_error,
        learned.heading_bias_deg,
        learned.heading_bias_sigma_deg
    );
    println!(
        "in tunnels: {dr_epochs} dead-reckoned seconds, worst error {worst_m:.1} m, inside radius95 {:.0} % of the time",
        100.0 * f64::from(covered) / f64::from(dr_epochs.max(1))
    );
    Ok(())
}
