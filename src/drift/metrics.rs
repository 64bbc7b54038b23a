//! Drift metrics: per outage (error at fixed times into it, at its end, its maximum, d/S,
//! heading error, radius95 consistency) and across outages (medians, percentiles, CEP).

use super::outage::Window;

/// Times into an outage at which the error is reported, s.
pub const ERR_AT_S: [f64; 4] = [10.0, 30.0, 60.0, 120.0];

/// One scored estimate inside an outage.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Epoch {
    /// Time into the outage, s.
    pub t_into_s: f64,
    /// Horizontal error against the reference, m.
    pub err_m: f64,
    /// The estimate's own 95 % radius, m.
    pub radius95_m: f64,
    /// Heading error against the reference, degrees, `(-180, 180]`, when it has a heading.
    pub heading_err_deg: Option<f64>,
    /// The estimate's latitude, degrees.
    pub lat_deg: f64,
    /// The estimate's longitude, degrees.
    pub lon_deg: f64,
}

/// One method's result on one outage.
#[derive(Debug, Clone, PartialEq)]
pub struct OutageScore {
    /// The window.
    pub window: Window,
    /// Distance the vehicle travelled during the outage (reference path), m.
    pub dist_m: f64,
    /// Scored epochs, time-ordered; the last is the end of the outage.
    pub epochs: Vec<Epoch>,
}

impl OutageScore {
    /// Error at the end of the outage, m.
    pub fn err_end_m(&self) -> Option<f64> {
        self.epochs.last().map(|e| e.err_m)
    }

    /// Mean error over the outage's scored estimates, m: the whole outage, not only its
    /// end (what a smoother improves most).
    pub fn err_mean_m(&self) -> Option<f64> {
        (!self.epochs.is_empty())
            .then(|| self.epochs.iter().map(|e| e.err_m).sum::<f64>() / self.epochs.len() as f64)
    }

    /// Largest error in the outage, m.
    pub fn err_max_m(&self) -> Option<f64> {
        self.epochs.iter().map(|e| e.err_m).reduce(f64::max)
    }

    /// Error `t_s` into the outage: the epoch closest to that time within `tol_s`, `None`
    /// when the outage is shorter or no epoch is close enough.
    pub fn err_at(&self, t_s: f64, tol_s: f64) -> Option<f64> {
        if t_s > self.window.length_s() + 1e-9 {
            return None;
        }
        self.epochs
            .iter()
            .filter(|e| (e.t_into_s - t_s).abs() <= tol_s)
            .min_by(|a, b| {
                (a.t_into_s - t_s)
                    .abs()
                    .total_cmp(&(b.t_into_s - t_s).abs())
            })
            .map(|e| e.err_m)
    }

    /// End error as a percentage of the distance travelled; `None` below 1 m travelled.
    pub fn d_over_s_pct(&self) -> Option<f64> {
        let e = self.err_end_m()?;
        (self.dist_m >= 1.0).then(|| 100.0 * e / self.dist_m)
    }
}

/// The `p`-th percentile (0–100) by linear interpolation between order statistics (the
/// usual "type 7" definition); `None` for an empty set. NaNs are ignored.
pub(crate) fn percentile(values: &[f64], p: f64) -> Option<f64> {
    let mut v: Vec<f64> = values.iter().copied().filter(|x| !x.is_nan()).collect();
    if v.is_empty() || !p.is_finite() {
        return None;
    }
    v.sort_by(f64::total_cmp);
    let h = (v.len() - 1) as f64 * (p.clamp(0.0, 100.0) / 100.0);
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    Some(v[lo] + (v[hi] - v[lo]) * (h - lo as f64))
}

/// Median (50th percentile).
pub fn median(values: &[f64]) -> Option<f64> {
    percentile(values, 50.0)
}

/// Circular error probable of radial errors: the radius holding `p` percent of them
/// (`cep(x, 50)` is CEP50).
pub(crate) fn cep(radial_errors_m: &[f64], p: f64) -> Option<f64> {
    percentile(radial_errors_m, p)
}

/// One method's figures for one outage length, across all its outages.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Outages scored (with at least one epoch).
    pub count: usize,
    /// Median end error, m.
    pub err_end_median_m: Option<f64>,
    /// Largest end error, m.
    pub err_end_max_m: Option<f64>,
    /// Median over the outages of the mean error over each outage, m.
    pub err_mean_m: Option<f64>,
    /// Median d/S, %.
    pub d_over_s_median_pct: Option<f64>,
    /// 95th percentile d/S, %.
    pub d_over_s_p95_pct: Option<f64>,
    /// CEP50 of the end errors, m.
    pub cep50_m: Option<f64>,
    /// CEP95 of the end errors, m.
    pub cep95_m: Option<f64>,
    /// Median error at each of [`ERR_AT_S`] that fits in the outage.
    pub err_at_s: Vec<ErrAt>,
    /// Largest error anywhere in any outage, m.
    pub err_max_m: Option<f64>,
    /// RMS heading error over every outage epoch, degrees.
    pub heading_err_rms_deg: Option<f64>,
    /// Share of outage epochs whose error is within the estimate's radius95, 0–1.
    pub consistency: Option<f64>,
    /// Median over outage epochs of radius95 / error (epochs with a nonzero error): how
    /// many times the error the reported radius is; near 2 for an honest Gaussian radius.
    pub radius_ratio_median: Option<f64>,
    /// Outage epochs scored.
    pub epochs: usize,
}

/// The median error a given time into the outages.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ErrAt {
    /// Time into the outage, s.
    pub t_s: f64,
    /// Median error over the outages at that time, m (`None` when no outage was scored then).
    pub median_m: Option<f64>,
}

/// Summarises the outages of one method and one outage length. `tol_s` is the tolerance
/// for [`OutageScore::err_at`].
pub(crate) fn summarize(length_s: f64, scores: &[OutageScore], tol_s: f64) -> Summary {
    let scored: Vec<&OutageScore> = scores.iter().filter(|s| !s.epochs.is_empty()).collect();
    let ends: Vec<f64> = scored.iter().filter_map(|s| s.err_end_m()).collect();
    let ds: Vec<f64> = scored.iter().filter_map(|s| s.d_over_s_pct()).collect();
    let err_at_s = ERR_AT_S
        .iter()
        .filter(|t| **t <= length_s + 1e-9)
        .map(|&t| {
            let v: Vec<f64> = scored.iter().filter_map(|s| s.err_at(t, tol_s)).collect();
            ErrAt {
                t_s: t,
                median_m: median(&v),
            }
        })
        .collect();
    let all: Vec<&Epoch> = scored.iter().flat_map(|s| s.epochs.iter()).collect();
    let h: Vec<f64> = all.iter().filter_map(|e| e.heading_err_deg).collect();
    let heading_err_rms_deg =
        (!h.is_empty()).then(|| (h.iter().map(|x| x * x).sum::<f64>() / h.len() as f64).sqrt());
    let consistency = (!all.is_empty())
        .then(|| all.iter().filter(|e| e.err_m <= e.radius95_m).count() as f64 / all.len() as f64);
    let ratios: Vec<f64> = all
        .iter()
        .filter(|e| e.err_m > 0.0 && e.radius95_m.is_finite())
        .map(|e| e.radius95_m / e.err_m)
        .collect();
    Summary {
        count: scored.len(),
        err_end_median_m: median(&ends),
        err_end_max_m: ends.iter().copied().reduce(f64::max),
        err_mean_m: median(
            &scored
                .iter()
                .filter_map(|s| s.err_mean_m())
                .collect::<Vec<_>>(),
        ),
        d_over_s_median_pct: median(&ds),
        d_over_s_p95_pct: percentile(&ds, 95.0),
        cep50_m: cep(&ends, 50.0),
        cep95_m: cep(&ends, 95.0),
        err_at_s,
        err_max_m: scored.iter().filter_map(|s| s.err_max_m()).reduce(f64::max),
        heading_err_rms_deg,
        consistency,
        radius_ratio_median: median(&ratios),
        epochs: all.len(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn ep(t: f64, err: f64, r: f64, h: Option<f64>) -> Epoch {
        Epoch {
            t_into_s: t,
            err_m: err,
            radius95_m: r,
            heading_err_deg: h,
            lat_deg: 0.0,
            lon_deg: 0.0,
        }
    }

    #[test]
    fn percentiles_and_cep_of_known_sets() {
        let x: Vec<f64> = (1..=100).map(f64::from).collect();
        assert_eq!(median(&x), Some(50.5));
        assert!((percentile(&x, 95.0).unwrap() - 95.05).abs() < 1e-12);
        assert_eq!(percentile(&[3.0], 95.0), Some(3.0));
        assert_eq!(percentile(&[], 50.0), None);
        assert_eq!(median(&[4.0, f64::NAN, 1.0, 2.0]), Some(2.0));
        // Ten points on circles of radii 1..10: CEP50 = 5.5, CEP95 = 9.55.
        let r: Vec<f64> = (1..=10).map(f64::from).collect();
        assert_eq!(cep(&r, 50.0), Some(5.5));
        assert!((cep(&r, 95.0).unwrap() - 9.55).abs() < 1e-12);
    }

    #[test]
    fn straight_line_with_a_heading_error_has_the_known_d_over_s() {
        // Driving 60 s at 20 m/s with a constant 1° heading error: the estimate is off by
        // the chord 2·S·sin(0.5°) after S = 1200 m, so d/S = 200·sin(0.5°) % = 1.745 %.
        let v = 20.0;
        let psi = 1f64.to_radians();
        let epochs: Vec<Epoch> = (1..=60)
            .map(|k| {
                let s = v * k as f64;
                let err = 2.0 * s * (psi / 2.0).sin();
                ep(k as f64, err, 0.05 * s, Some(1.0))
            })
            .collect();
        let o = OutageScore {
            window: Window {
                start_s: 100.0,
                end_s: 160.0,
            },
            dist_m: 1200.0,
            epochs,
        };
        let d = o.d_over_s_pct().unwrap();
        assert!(
            (d - 200.0 * (0.5f64).to_radians().sin()).abs() < 1e-9,
            "{d}"
        );
        assert!((o.err_at(30.0, 0.5).unwrap() - 2.0 * 600.0 * (psi / 2.0).sin()).abs() < 1e-9);
        assert_eq!(o.err_at(120.0, 0.5), None);
        let s = summarize(60.0, &[o.clone(), o], 0.5);
        assert_eq!(s.count, 2);
        assert!((s.d_over_s_median_pct.unwrap() - d).abs() < 1e-9);
        assert_eq!(s.err_at_s.len(), 3);
        assert!((s.heading_err_rms_deg.unwrap() - 1.0).abs() < 1e-12);
        // radius 5 % of S against an error of 1.745 % of S: always inside.
        assert_eq!(s.consistency, Some(1.0));
    }

    #[test]
    fn consistency_counts_epochs_inside_radius95() {
        let o = OutageScore {
            window: Window {
                start_s: 0.0,
                end_s: 30.0,
            },
            dist_m: 300.0,
            epochs: vec![
                ep(10.0, 1.0, 2.0, None),
                ep(20.0, 3.0, 2.0, None),
                ep(30.0, 2.0, 2.0, None),
            ],
        };
        let s = summarize(30.0, &[o], 1.0);
        assert!((s.consistency.unwrap() - 2.0 / 3.0).abs() < 1e-12);
        // Ratios 2, 2/3 and 1: median 1.
        assert_eq!(s.radius_ratio_median, Some(1.0));
        assert_eq!(s.err_end_max_m, Some(2.0));
        assert_eq!(s.err_max_m, Some(3.0));
        assert_eq!(s.heading_err_rms_deg, None);
        let at: Vec<(f64, Option<f64>)> = s.err_at_s.iter().map(|a| (a.t_s, a.median_m)).collect();
        assert_eq!(at, vec![(10.0, Some(1.0)), (30.0, Some(2.0))]);
    }
}
