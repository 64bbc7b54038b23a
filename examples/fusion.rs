//! Dead reckoning through a tunnel: a simulated drive with a known speed-sensor scale error
//! and gyro bias, replayed through the fusion filter; prints what the filter learned and its
//! error against the simulator's truth inside the tunnel.
//!
//! Run: `cargo run --release --example fusion`

use deadreckon::compass::CompassConfig;
use deadreckon::filter::{Fusion, FusionSettings, Mode};
use deadreckon::geodesy::horizontal_distance_m;
use deadreckon::log::Record;
use deadreckon::pipeline::{Pipeline, PipelineConfig};
use deadreckon::replay::Replay;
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
    let pipeline = Pipeline::new(PipelineConfig {
        compass: CompassConfig {
            iron: drive.exact_iron_correction(),
            ..CompassConfig::default()
        },
        ..PipelineConfig::default()
    })?;
    let fusion = Fusion::new(FusionSettings::default())?;
    let mut replay = Replay::new(pipeline, Box::new(fusion), 1.0);

    let mut truth = None;
    let (mut worst_m, mut dr_epochs, mut covered) = (0.0f64, 0u32, 0u32);
    for r in &drive.records {
        if let Record::Truth(t) = r {
            truth = Some(*t);
        }
        replay.push(r, &mut |e| {
            if let (Some(t), Mode::Dr | Mode::Degraded) = (truth, e.mode) {
                let err = horizontal_distance_m(t.lat_deg, t.lon_deg, e.lat_deg, e.lon_deg);
                worst_m = worst_m.max(err);
                dr_epochs += 1;
                covered += u32::from(err <= e.radius95_m);
            }
        });
    }
    let learned = replay
        .navigator()
        .learned()
        .ok_or("filter never initialised")?;
    println!(
        "learned:   speed scale {:.4} ± {:.4}, gyro bias {:+.3} ± {:.3} °/s, gyro scale error {:+.3}, heading bias {:+.2} ± {:.2}°",
        learned.speed_scale,
        learned.speed_scale_sigma,
        learned.gyro_bias_dps,
        learned.gyro_bias_sigma_dps,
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
