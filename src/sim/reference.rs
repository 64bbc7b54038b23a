//! Navigator inputs straight from a simulated drive, with the simulator's own (exactly known)
//! calibration: a stand-in for the real record → input pipeline, for tests and for the drift
//! benchmark before `crate::pipeline` is available.
//!
//! The compass here is the paper's chain with perfect knowledge of the hard iron, soft iron
//! and mounting: undo them, tilt-compensate with the accelerometer's roll and pitch (so
//! acceleration still tilts it, as in any real car compass), `atan2(−y_h, x_h)`, then add the
//! WMM declination. Readings whose magnitude or dip departs from the WMM are flagged as
//! magnetically disturbed. Speed comes from SPD, yaw rate from GYR z brought into the body
//! frame, fixes as logged.

use nalgebra::{Matrix3, Vector3};

use crate::compass::CompassFlags;
use crate::filter::{HeadingObs, Input};
use crate::log::Record;
use crate::sim::SimDrive;
use crate::sim::sensors::{m3, sensor_from_body, v3};

/// Standard deviation the reference compass claims for a clean reading, degrees.
pub const REFERENCE_HEADING_SIGMA_DEG: f64 = 2.0;

/// Inputs for a navigator from `drive`'s records, in time order.
pub fn reference_inputs(drive: &SimDrive) -> Vec<Input> {
    let cfg = &drive.config;
    let body_from_sensor: Matrix3<f64> = sensor_from_body(&cfg.mount.rpy_deg).transpose();
    let soft_inv = m3(&cfg.mag.soft_iron)
        .try_inverse()
        .unwrap_or_else(Matrix3::identity);
    let hard = v3(&cfg.mag.hard_iron_ut);
    let f_total = drive.field.total_ut();
    let dip = drive.field.inclination_deg;
    let decl = drive.field.declination_deg;
    let g = crate::sim::sensors::normal_gravity_mps2(cfg.origin.lat_deg, cfg.origin.height_m);
    let mut acc_body: Option<Vector3<f64>> = None;
    let mut out = Vec::with_capacity(drive.records.len());
    for r in &drive.records {
        match r {
            Record::Acc { mps2, .. } => acc_body = Some(body_from_sensor * v3(mps2)),
            Record::Spd { t_s, mps } => out.push(Input::Speed {
                t_s: *t_s,
                mps: *mps,
            }),
            Record::Gyr { t_s, rad_s } => {
                let w = body_from_sensor * v3(rad_s);
                out.push(Input::YawRate {
                    t_s: *t_s,
                    rad_s: w.z,
                });
            }
            Record::Fix(f) => out.push(Input::Fix(f.clone())),
            Record::Mag { t_s, ut } => {
                let Some(f) = acc_body else { continue };
                let b = body_from_sensor * (soft_inv * (v3(ut) - hard));
                let roll = (-f.y).atan2(-f.z);
                let pitch = f.x.atan2(f.y.hypot(f.z));
                let (sr, cr) = roll.sin_cos();
                let (sp, cp) = pitch.sin_cos();
                let xh = b.x * cp + (b.y * sr + b.z * cr) * sp;
                let yh = b.y * cr - b.z * sr;
                let zh = -b.x * sp + (b.y * sr + b.z * cr) * cp;
                let mag_heading = (-yh).atan2(xh).to_degrees();
                let norm = b.norm();
                let dip_here = zh.atan2(xh.hypot(yh)).to_degrees();
                let flags = CompassFlags {
                    tilt_unreliable: (f.norm() - g).abs() > 0.5,
                    magnetic_disturbance: (norm / f_total - 1.0).abs() > 0.1
                        || (dip_here - dip).abs() > 6.0,
                    near_magnetic_pole: false,
                    heading_undefined: xh.hypot(yh) < 1e-6,
                };
                if flags.heading_undefined {
                    continue;
                }
                out.push(Input::Heading(HeadingObs {
                    t_s: *t_s,
                    heading_deg: crate::angle::wrap_deg_360(mag_heading + decl),
                    is_true: true,
                    sigma_deg: REFERENCE_HEADING_SIGMA_DEG,
                    flags,
                }));
            }
            Record::Heading { .. } | Record::Truth(_) => {}
        }
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sim::{Scenario, SimConfig, simulate};

    #[test]
    fn clean_headings_follow_the_truth() {
        let cfg = SimConfig {
            duration_s: 300.0,
            ..SimConfig::default()
        };
        let d = simulate(Scenario::Highway, &cfg, 4).unwrap();
        let inputs = reference_inputs(&d);
        let mut errs = Vec::new();
        for i in &inputs {
            if let Input::Heading(h) = i {
                if h.flags.any() {
                    continue;
                }
                let st = d.trajectory.at(h.t_s).unwrap();
                let a = d.mag_anomaly_at(&st);
                if st.accel_mps2.abs() > 0.2 || st.heading_rate_rad_s.abs() > 0.003 || a > 0.3 {
                    continue;
                }
                let e = crate::angle::diff_deg(h.heading_deg, st.heading_rad.to_degrees());
                errs.push(e);
            }
        }
        assert!(errs.len() > 1000);
        let rms = (errs.iter().map(|e| e * e).sum::<f64>() / errs.len() as f64).sqrt();
        // Noise, quantisation, accelerometer bias (a 0.06 m/s² bias tilts by 0.35°, times
        // tan(dip ≈ 64°)) and residual disturbances: a degree or two.
        eprintln!("reference compass rms {rms} over {}", errs.len());
        assert!(rms < 3.0, "rms {rms}");
        assert!(inputs.iter().any(|i| matches!(i, Input::Fix(_))));
        assert!(inputs.windows(2).all(|w| w[0].t_s() <= w[1].t_s()));
    }
}
