//! SVG plots of a drift run (plotters):
//!
//! - [`plot_error`]: horizontal error against time into the outage, one panel per outage
//!   length, one curve per method: the median over outages with a band up to the 95th
//!   percentile, on a logarithmic error axis (hold's hundreds of metres and fusion's few
//!   metres on one chart).
//! - [`plot_track`]: the reference track in local east/north metres with the outage windows
//!   of the longest length marked and each method's bridged path through them.

use std::path::{Path, PathBuf};

use plotters::prelude::*;

use super::metrics::percentile;
use super::run::DriftResult;
use crate::geodesy::{Geodetic, LocalFrame};

/// A plot could not be drawn or written.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct PlotError(pub String);

impl core::fmt::Display for PlotError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        write!(f, "plot: {}", self.0)
    }
}

impl std::error::Error for PlotError {}

fn pe<E: std::fmt::Debug>(e: E) -> PlotError {
    PlotError(format!("{e:?}"))
}

const COLOURS: [RGBColor; 8] = [
    RGBColor(31, 119, 180),
    RGBColor(214, 39, 40),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(255, 127, 14),
    RGBColor(140, 86, 75),
    RGBColor(227, 119, 194),
    RGBColor(23, 190, 207),
];

/// Bottom of the error axis (log scale), m: errors below are drawn on it.
const Y_MIN_M: f64 = 0.5;

/// The legend of both plots: upper left, on a light background.
fn draw_legend<'a, DB: DrawingBackend + 'a, X: Ranged, Y: Ranged>(
    chart: &mut ChartContext<'a, DB, Cartesian2d<X, Y>>,
) -> Result<(), PlotError> {
    chart
        .configure_series_labels()
        .position(SeriesLabelPosition::UpperLeft)
        .background_style(WHITE.mix(0.85))
        .border_style(BLACK)
        .draw()
        .map_err(pe)
}

/// `PATH.svg` → `PATH-track.svg`.
pub fn track_path(path: &Path) -> PathBuf {
    let s = path.to_string_lossy();
    let stem = s.strip_suffix(".svg").unwrap_or(&s);
    PathBuf::from(format!("{stem}-track.svg"))
}

/// Median and p95 of the error at each time into the outage, binned to `bin_s`.
fn curves(r: &DriftResult, method: usize, length: usize, bin_s: f64) -> Vec<(f64, f64, f64)> {
    let l = &r.methods[method].lengths[length];
    let nbins = (l.length_s / bin_s).ceil() as usize + 1;
    let mut bins: Vec<Vec<f64>> = vec![Vec::new(); nbins];
    for o in &l.outages {
        for e in &o.epochs {
            let b = ((e.t_into_s / bin_s).round() as usize).min(nbins - 1);
            bins[b].push(e.err_m);
        }
    }
    bins.iter()
        .enumerate()
        .filter_map(|(i, v)| Some((i as f64 * bin_s, percentile(v, 50.0)?, percentile(v, 95.0)?)))
        .collect()
}

/// Draws the error-against-time plot to `path`, binning epochs to `bin_s` seconds.
///
/// # Errors
/// [`PlotError`] when the file cannot be written.
pub fn plot_error(r: &DriftResult, path: &Path, bin_s: f64) -> Result<(), PlotError> {
    let n = r.windows.len().max(1);
    let root = SVGBackend::new(path, (960, 360 * n as u32)).into_drawing_area();
    root.fill(&WHITE).map_err(pe)?;
    let panels = root.split_evenly((n, 1));
    for (li, (panel, w)) in panels.iter().zip(&r.windows).enumerate() {
        let (length_s, wins) = (&w.length_s, &w.windows);
        let all: Vec<Vec<(f64, f64, f64)>> = (0..r.methods.len())
            .map(|m| curves(r, m, li, bin_s.max(0.1)))
            .collect();
        let ymax = all.iter().flatten().map(|c| c.2).fold(1.0f64, f64::max) * 1.05;
        let mut chart = ChartBuilder::on(panel)
            .caption(
                format!(
                    "{length_s} s outages ({} windows): median, band to p95",
                    wins.len()
                ),
                ("sans-serif", 18),
            )
            .margin(12)
            .x_label_area_size(36)
            .y_label_area_size(60)
            .build_cartesian_2d(0f64..*length_s, (Y_MIN_M..ymax).log_scale())
            .map_err(pe)?;
        chart
            .configure_mesh()
            .x_desc("time into outage, s")
            .y_desc("horizontal error, m (log scale)")
            .draw()
            .map_err(pe)?;
        for (m, c) in all.iter().enumerate() {
            if c.is_empty() {
                continue;
            }
            let colour = COLOURS[m % COLOURS.len()];
            let y = |v: f64| v.max(Y_MIN_M);
            let mut band: Vec<(f64, f64)> = c.iter().map(|p| (p.0, y(p.2))).collect();
            band.extend(c.iter().rev().map(|p| (p.0, y(p.1))));
            chart
                .draw_series(std::iter::once(Polygon::new(
                    band,
                    colour.mix(0.15).filled(),
                )))
                .map_err(pe)?;
            chart
                .draw_series(LineSeries::new(
                    c.iter().map(|p| (p.0, p.1)),
                    colour.stroke_width(2),
                ))
                .map_err(pe)?
                .label(r.methods[m].name.clone())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                });
        }
        draw_legend(&mut chart)?;
    }
    root.present().map_err(pe)
}

/// Draws the track plot to `path`.
///
/// # Errors
/// [`PlotError`] when the file cannot be written or there is no track.
pub fn plot_track(r: &DriftResult, path: &Path) -> Result<(), PlotError> {
    let start = r
        .track
        .first()
        .ok_or_else(|| PlotError("no track".into()))?;
    let (lat0, lon0) = (start.lat_deg, start.lon_deg);
    let frame = LocalFrame::new(Geodetic {
        lat_deg: lat0,
        lon_deg: lon0,
        height_m: 0.0,
    });
    let en = |lat: f64, lon: f64| frame.lat_lon_to_en(lat, lon);
    let track: Vec<(f64, f64)> = r.track.iter().map(|p| en(p.lat_deg, p.lon_deg)).collect();
    let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
    for &(x, y) in &track {
        x0 = x0.min(x);
        x1 = x1.max(x);
        y0 = y0.min(y);
        y1 = y1.max(y);
    }
    // Equal scales on both axes.
    let span = (x1 - x0).max(y1 - y0).max(100.0) * 1.05;
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let root = SVGBackend::new(path, (1000, 1000)).into_drawing_area();
    root.fill(&WHITE).map_err(pe)?;
    // The longest outage length shows the drift best.
    let li = r
        .windows
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.length_s.total_cmp(&b.1.length_s))
        .map(|(i, _)| i);
    let title = match li {
        Some(i) => format!(
            "track with {} s outages and each method's bridged path",
            r.windows[i].length_s
        ),
        None => "track".to_string(),
    };
    let mut chart = ChartBuilder::on(&root)
        .caption(title, ("sans-serif", 20))
        .margin(12)
        .x_label_area_size(36)
        .y_label_area_size(70)
        .build_cartesian_2d(
            cx - span / 2.0..cx + span / 2.0,
            cy - span / 2.0..cy + span / 2.0,
        )
        .map_err(pe)?;
    chart
        .configure_mesh()
        .x_desc("east, m")
        .y_desc("north, m")
        .draw()
        .map_err(pe)?;
    chart
        .draw_series(LineSeries::new(
            track.iter().copied(),
            RGBColor(160, 160, 160).stroke_width(1),
        ))
        .map_err(pe)?
        .label("reference")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], RGBColor(160, 160, 160)));
    if let Some(li) = li {
        // Outage windows: the reference inside them, thick black, a circle where each starts.
        let mut labelled = false;
        for w in &r.windows[li].windows {
            let inside: Vec<(f64, f64)> = r
                .track
                .iter()
                .zip(&track)
                .filter(|(p, _)| w.contains(p.t_s))
                .map(|(_, q)| *q)
                .collect();
            let Some(&first) = inside.first() else {
                continue;
            };
            chart
                .draw_series(std::iter::once(Circle::new(first, 4, BLACK.filled())))
                .map_err(pe)?;
            let s = chart
                .draw_series(LineSeries::new(inside, BLACK.stroke_width(3)))
                .map_err(pe)?;
            if !labelled {
                s.label("outage (reference)").legend(|(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(3))
                });
                labelled = true;
            }
        }
        for (m, res) in r.methods.iter().enumerate() {
            let colour = COLOURS[m % COLOURS.len()];
            let mut labelled = false;
            for o in &res.lengths[li].outages {
                let pts: Vec<(f64, f64)> =
                    o.epochs.iter().map(|e| en(e.lat_deg, e.lon_deg)).collect();
                if pts.is_empty() {
                    continue;
                }
                let s = chart
                    .draw_series(LineSeries::new(pts, colour.stroke_width(2)))
                    .map_err(pe)?;
                if !labelled {
                    s.label(res.name.clone()).legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2))
                    });
                    labelled = true;
                }
            }
        }
    }
    draw_legend(&mut chart)?;
    root.present().map_err(pe)
}
