//! The compass chain on one simulated drive around a level circle and up a slope.
//!
//! Run: `cargo run --example compass`

use chrono::NaiveDate;
use deadreckon::compass::{
    Compass, CompassConfig, IronCorrection, MinMax, PaperCalibration, eight_point, wmm_field,
};
use deadreckon::units::STANDARD_GRAVITY_MPS2;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // What the model expects in Munich in mid-2026.
    let expected = wmm_field(
        48.14,
        11.58,
        520.0,
        NaiveDate::from_ymd_opt(2026, 6, 1).ok_or("date")?,
    )?;
    println!(
        "WMM: declination {:+.2}° ± {:.2}°, dip {:.2}°, H {:.0} nT, F {:.0} nT ({})",
        expected.declination_deg,
        expected.declination_sigma_deg,
        expected.inclination_deg,
        expected.horizontal_nt,
        expected.total_nt,
        expected.model
    );
    let (h, z) = (expected.horizontal_ut(), expected.down_nt / 1000.0);

    // The vehicle's iron: an offset and an axis-aligned scale error (what min/max can fix).
    let distort = |m: [f64; 3]| [m[0] + 6.0, 0.8 * m[1] - 4.0, m[2] + 2.0];

    // Drive a level circle and calibrate the paper's way (eqs. 5-7).
    let circle: Vec<(f64, f64)> = (0..360)
        .map(|d| {
            let r = f64::from(d).to_radians();
            let m = distort([h * r.cos(), -h * r.sin(), z]);
            (m[0], m[1])
        })
        .collect();
    let paper = PaperCalibration::from_min_max(&MinMax::from_samples(circle.iter().copied())?)?;
    println!(
        "min/max: Xsf {:.3} Ysf {:.3} Xoff {:.2} Yoff {:.2}",
        paper.xsf, paper.ysf, paper.xoff, paper.yoff
    );
    let mut iron: IronCorrection = paper.to_correction();
    iron.hard_iron[2] = 2.0;

    let compass = Compass::new(CompassConfig {
        iron,
        expected: Some(expected),
        ..CompassConfig::default()
    })?;

    // Read a few headings, level and then nose-up 8° (the accelerometer leans forward).
    for (heading_deg, pitch_deg) in [(0.0, 0.0), (60.0, 0.0), (200.0, 0.0), (200.0, 8.0)] {
        let (y, p) = (f64::to_radians(heading_deg), f64::to_radians(pitch_deg));
        let level = [h * y.cos(), -h * y.sin(), z];
        let body = [
            p.cos() * level[0] - p.sin() * level[2],
            level[1],
            p.sin() * level[0] + p.cos() * level[2],
        ];
        let accel = [
            STANDARD_GRAVITY_MPS2 * p.sin(),
            0.0,
            -STANDARD_GRAVITY_MPS2 * p.cos(),
        ];
        let r = compass.read(distort(body), Some(accel), None)?;
        let m = r.magnetic.ok_or("heading undefined")?;
        let point = eight_point(h * y.cos(), -h * y.sin(), h)?;
        println!(
            "driven {heading_deg:5.1}° magnetic, pitch {pitch_deg:3.0}°: magnetic {:6.2}°, true {:6.2}°, {}, |B| {:.1} µT, dip {:.1}°, flags {:?}",
            m.deg(),
            r.true_heading.map(|t| t.deg()).unwrap_or(f64::NAN),
            point.name(),
            r.field_ut,
            r.dip_deg,
            r.flags.names().collect::<Vec<_>>()
        );
    }
    Ok(())
}
