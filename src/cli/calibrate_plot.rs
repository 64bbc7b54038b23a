//! The `calibrate --plot` SVG: raw and corrected points with the fitted ellipse or circle,
//! X–Y (and X–Z, Y–Z for the 3-D methods).

use deadreckon::calibration::Calibration;
use nalgebra::{Matrix3, Vector3};
use plotters::prelude::*;

type PlotResult = Result<(), Box<dyn std::error::Error>>;

/// The fitted surface's three principal great circles, in raw (input) coordinates:
/// `p = h + S⁻¹·u` for unit `u` in each coordinate plane of the corrected frame.
fn fitted_curves(cal: &Calibration) -> Vec<Vec<[f64; 3]>> {
    let s = Matrix3::from_fn(|i, j| cal.correction.soft_iron[i][j]);
    let Some(inv) = s.try_inverse() else {
        return Vec::new();
    };
    let h = Vector3::from(cal.correction.hard_iron);
    let r = cal.report.fitted_field_ut;
    let planes: &[(usize, usize)] = if cal.method.dims() == 2 {
        &[(0, 1)]
    } else {
        &[(0, 1), (0, 2), (1, 2)]
    };
    planes
        .iter()
        .map(|&(a, b)| {
            (0..=180)
                .map(|k| {
                    let t = k as f64 * std::f64::consts::TAU / 180.0;
                    let mut u = Vector3::zeros();
                    u[a] = r * t.cos();
                    u[b] = r * t.sin();
                    if cal.method.dims() == 2 {
                        // the horizontal circle at the data's mean corrected height
                        u[2] = 0.0;
                    }
                    let p = h + inv * u;
                    [p[0], p[1], p[2]]
                })
                .collect()
        })
        .collect()
}

fn range(vals: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in vals.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if lo > hi {
        return (-1.0, 1.0);
    }
    let pad = ((hi - lo) * 0.08).max(1e-9);
    (lo - pad, hi + pad)
}

/// Writes the plot.
pub fn plot(path: &str, samples: &[[f64; 3]], cal: &Calibration) -> PlotResult {
    let corrected: Vec<[f64; 3]> = samples.iter().map(|p| cal.correction.apply(*p)).collect();
    let curves = fitted_curves(cal);
    let panels: Vec<(usize, usize, &str)> = if cal.method.dims() == 2 {
        vec![(0, 1, "X–Y")]
    } else {
        vec![(0, 1, "X–Y"), (0, 2, "X–Z"), (1, 2, "Y–Z")]
    };
    let width = 520 * panels.len() as u32;
    let root = SVGBackend::new(path, (width, 1040)).into_drawing_area();
    root.fill(&WHITE)?;
    let (top, bottom) = root.split_vertically(520);
    let tops = top.split_evenly((1, panels.len()));
    let bottoms = bottom.split_evenly((1, panels.len()));
    for (k, &(a, b, name)) in panels.iter().enumerate() {
        // raw points with the fitted ellipse
        let xs = samples
            .iter()
            .map(|p| p[a])
            .chain(curves.iter().flatten().map(|p| p[a]));
        let ys = samples
            .iter()
            .map(|p| p[b])
            .chain(curves.iter().flatten().map(|p| p[b]));
        let (x0, x1) = range(xs);
        let (y0, y1) = range(ys);
        let mut chart = ChartBuilder::on(&tops[k])
            .caption(
                format!(
                    "raw {name} ({}), fitted {}",
                    cal.method.name(),
                    if cal.method.dims() == 2 {
                        "ellipse"
                    } else {
                        "ellipsoid"
                    }
                ),
                ("sans-serif", 16),
            )
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(50)
            .build_cartesian_2d(x0..x1, y0..y1)?;
        chart.configure_mesh().draw()?;
        chart.draw_series(
            samples
                .iter()
                .filter(|p| p[a].is_finite() && p[b].is_finite())
                .map(|p| Circle::new((p[a], p[b]), 2, RGBColor(120, 120, 120).filled())),
        )?;
        // the fitted surface's principal circle in this panel's plane
        if let Some(c) = curves.get(k) {
            chart.draw_series(LineSeries::new(
                c.iter().map(|p| (p[a], p[b])),
                RED.stroke_width(2),
            ))?;
        }
        // corrected points with the circle of the fitted radius
        let r = cal.report.fitted_field_ut;
        let lim = corrected
            .iter()
            .flat_map(|p| [p[a].abs(), p[b].abs()])
            .filter(|v| v.is_finite())
            .fold(r, f64::max)
            * 1.1;
        let mut chart = ChartBuilder::on(&bottoms[k])
            .caption(
                format!("corrected {name}, circle of radius {r:.2}"),
                ("sans-serif", 16),
            )
            .margin(10)
            .x_label_area_size(30)
            .y_label_area_size(50)
            .build_cartesian_2d(-lim..lim, -lim..lim)?;
        chart.configure_mesh().draw()?;
        chart.draw_series(
            corrected
                .iter()
                .filter(|p| p[a].is_finite() && p[b].is_finite())
                .map(|p| Circle::new((p[a], p[b]), 2, BLUE.filled())),
        )?;
        chart.draw_series(LineSeries::new(
            (0..=180).map(|k| {
                let t = k as f64 * std::f64::consts::TAU / 180.0;
                (r * t.cos(), r * t.sin())
            }),
            RED.stroke_width(2),
        ))?;
    }
    root.present()?;
    Ok(())
}
