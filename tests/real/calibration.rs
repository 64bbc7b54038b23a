//! Course-aided deviation on real driving data (opt-in: needs DR_DATA, `../shared/data`).
//!
//! cloudpose dataset 1 (iPhone X on the dashboard, Austin TX, 2018-04-08, 342 s): the
//! crate's reader does not take this file yet (its header line is longer than the reader's
//! line limit), so the test reads the few columns it needs itself. CoreMotion's calibrated
//! field is all zeros in this file and the raw field (`locationHeadingX/Y/Z`) is dominated by
//! the phone's own hard iron (about 2 650 units against a ±30 swing) over a drive that covers
//! barely a quarter of the compass: no iron fit can be made from it (the test shows the 2-D
//! fit refusing it). The compass is therefore the phone's own magnetic heading
//! (`locationMagneticHeading`), and the course-aided deviation curve corrects it against GNSS
//! course (true north: 2018 is outside the bundled magnetic models, so the declination and
//! the landscape mounting stay in the curve's constant A). The curve is fitted on the first
//! half of the straight-driving pairs and judged on the second.

use deadreckon::angle::diff_deg;
use deadreckon::calibration::{DeviationFit, DeviationGate};
use deadreckon::calibration::{FitMethod, FitSettings, fit};

fn rms(v: &[f64]) -> f64 {
    (v.iter().map(|x| x * x).sum::<f64>() / v.len().max(1) as f64).sqrt()
}

#[test]
#[ignore = "needs DR_DATA (../shared/data)"]
fn cloudpose_deviation_curve_reduces_heading_error() {
    let path = common::real::data().join("real/cloudpose/dataset1_phone.csv");
    let text = std::fs::read_to_string(&path).expect("cloudpose file");
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().expect("header").split(',').collect();
    let col = |name: &str| {
        header
            .iter()
            .position(|h| *h == name)
            .unwrap_or_else(|| panic!("column {name}"))
    };
    let (it, isp, ico) = (
        col("locationTimestamp_since1970(s)"),
        col("locationSpeed(m/s)"),
        col("locationCourse(°)"),
    );
    let im = [
        col("locationHeadingX(µT)"),
        col("locationHeadingY(µT)"),
        col("locationHeadingZ(µT)"),
    ];
    let body = |m: [f64; 3]| [-m[2], m[1], m[0]];
    let rows: Vec<Vec<&str>> = lines.map(|l| l.split(',').collect()).collect();
    let num_at = |f: &Vec<&str>, i: usize| f.get(i).and_then(|s| s.parse::<f64>().ok());
    let raw: Vec<[f64; 3]> = rows
        .iter()
        .filter_map(|f| {
            Some(body([
                num_at(f, im[0])?,
                num_at(f, im[1])?,
                num_at(f, im[2])?,
            ]))
        })
        .collect();
    let refused = fit(&raw, FitMethod::Ellipse, None, &FitSettings::default());
    println!(
        "cloudpose: 2-D iron fit on the raw field of {} samples: {refused:?}",
        raw.len()
    );
    assert!(refused.is_err());
    let ihd = col("locationMagneticHeading(°)");
    let gate = DeviationGate::default();
    let mut pairs: Vec<(f64, f64)> = Vec::new();
    let mut last_fix: Option<(f64, f64)> = None;
    for f in &rows {
        let num = |i: usize| num_at(f, i);
        let (Some(t), Some(speed), Some(course)) = (num(it), num(isp), num(ico)) else {
            continue;
        };
        if last_fix.is_some_and(|(t0, _)| t0 == t) {
            continue; // the same fix repeated on the 10 Hz rows
        }
        let rate_rad_s = match last_fix {
            Some((t0, c0)) if t > t0 && course >= 0.0 => {
                (diff_deg(course, c0) / (t - t0)).to_radians()
            }
            _ => f64::INFINITY,
        };
        last_fix = Some((t, course));
        if course < 0.0 || !gate.accept(speed, rate_rad_s) {
            continue;
        }
        let Some(h) = num(ihd).filter(|h| *h >= 0.0) else {
            continue;
        };
        pairs.push((h, course));
    }
    assert!(pairs.len() > 100, "{} pairs", pairs.len());
    let half = pairs.len() / 2;
    let (train, test) = pairs.split_at(half);
    let (curve, table, stats) = DeviationFit::fit_pairs(train.iter().copied()).expect("fit");
    let before: Vec<f64> = test.iter().map(|(c, r)| diff_deg(*r, *c)).collect();
    let after: Vec<f64> = test
        .iter()
        .map(|(c, r)| diff_deg(*r, curve.apply(*c)))
        .collect();
    let after_table: Vec<f64> = test
        .iter()
        .map(|(c, r)| diff_deg(*r, c + table.deviation_deg(*c).unwrap_or(0.0)))
        .collect();
    println!(
        "cloudpose: {} straight-driving pairs ({} fit, {} judged), coverage {}/8, full curve {}; curve A {:+.2} B {:+.2} C {:+.2} D {:+.2} E {:+.2}; heading error vs GNSS course on the judged half: {:.2}° -> {:.2}° (curve), {:.2}° (16-sector table); in-sample {:.2}° -> {:.2}°",
        pairs.len(),
        train.len(),
        test.len(),
        stats.coverage_8,
        stats.full_curve,
        curve.a_deg,
        curve.b_deg,
        curve.c_deg,
        curve.d_deg,
        curve.e_deg,
        rms(&before),
        rms(&after),
        rms(&after_table),
        stats.rms_before_deg,
        stats.rms_after_deg,
    );
    assert!(rms(&after) < 0.5 * rms(&before));
}
