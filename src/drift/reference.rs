//! What the drift benchmark scores against: the log's truth, interpolated, or (a real log
//! without truth) the withheld fixes themselves; and the times inside an outage window at
//! which it scores.

use super::metrics::ERR_AT_S;
use super::outage::Window;
use super::run::ReferenceKind;
use crate::angle::diff_deg;
use crate::gnss::GnssFix;
use crate::sample::Truth;

/// Reference positions: interpolated truth, or withheld fixes.
pub(super) struct Reference<'a> {
    pub(super) truths: &'a [Truth],
    pub(super) fixes: Vec<&'a GnssFix>,
}

pub(super) struct RefPoint {
    pub(super) lat_deg: f64,
    pub(super) lon_deg: f64,
    pub(super) heading_deg: Option<f64>,
}

impl Reference<'_> {
    pub(super) fn kind(&self) -> ReferenceKind {
        if self.truths.is_empty() {
            ReferenceKind::WithheldFixes
        } else {
            ReferenceKind::Truth
        }
    }

    /// Truth at `t`, linearly interpolated between records at most 2 s apart.
    pub(super) fn truth_at(&self, t: f64) -> Option<RefPoint> {
        let tr = self.truths;
        let i = tr.partition_point(|x| x.t_s < t);
        let b = tr.get(i)?;
        if (b.t_s - t).abs() < 1e-9 {
            return Some(RefPoint {
                lat_deg: b.lat_deg,
                lon_deg: b.lon_deg,
                heading_deg: b.heading_deg,
            });
        }
        let a = tr.get(i.checked_sub(1)?)?;
        if b.t_s - a.t_s > 2.0 {
            return None;
        }
        let f = (t - a.t_s) / (b.t_s - a.t_s);
        let heading_deg = match (a.heading_deg, b.heading_deg) {
            (Some(x), Some(y)) => Some(crate::angle::wrap_deg_360(x + diff_deg(y, x) * f)),
            (h, None) | (None, h) => h,
        };
        Some(RefPoint {
            lat_deg: a.lat_deg + (b.lat_deg - a.lat_deg) * f,
            lon_deg: a.lon_deg + (b.lon_deg - a.lon_deg) * f,
            heading_deg,
        })
    }

    /// Sample times inside `w` and the distance travelled through it.
    pub(super) fn schedule(&self, w: &Window, every_s: f64) -> (Vec<f64>, f64) {
        match self.kind() {
            ReferenceKind::Truth => {
                let mut ts: Vec<f64> = Vec::new();
                let mut k = 1.0;
                while k * every_s < w.length_s() - 1e-9 {
                    ts.push(w.start_s + k * every_s);
                    k += 1.0;
                }
                for t in ERR_AT_S {
                    if t < w.length_s() {
                        ts.push(w.start_s + t);
                    }
                }
                ts.push(w.end_s);
                ts.sort_by(f64::total_cmp);
                ts.dedup_by(|a, b| (*a - *b).abs() < 1e-6);
                // Path length along the truth through the window.
                let mut pts = vec![w.start_s];
                pts.extend(
                    self.truths
                        .iter()
                        .map(|x| x.t_s)
                        .filter(|t| *t > w.start_s && *t < w.end_s),
                );
                pts.push(w.end_s);
                let ll: Vec<(f64, f64)> = pts
                    .iter()
                    .filter_map(|t| self.truth_at(*t).map(|p| (p.lat_deg, p.lon_deg)))
                    .collect();
                (ts, path_length_m(&ll))
            }
            ReferenceKind::WithheldFixes => {
                let inside: Vec<&GnssFix> = self
                    .fixes
                    .iter()
                    .copied()
                    .filter(|f| w.contains(f.t_s))
                    .collect();
                let before = self.fixes.iter().copied().rfind(|f| f.t_s < w.start_s);
                let mut ll: Vec<(f64, f64)> =
                    before.iter().map(|f| (f.lat_deg, f.lon_deg)).collect();
                ll.extend(inside.iter().map(|f| (f.lat_deg, f.lon_deg)));
                let mut ts: Vec<f64> = Vec::new();
                let mut next = w.start_s + every_s;
                for f in &inside {
                    if f.t_s + 1e-9 >= next || Some(f.t_s) == inside.last().map(|l| l.t_s) {
                        ts.push(f.t_s);
                        next = f.t_s + every_s;
                    }
                }
                (ts, path_length_m(&ll))
            }
        }
    }

    pub(super) fn at(&self, t: f64) -> Option<RefPoint> {
        match self.kind() {
            ReferenceKind::Truth => self.truth_at(t),
            ReferenceKind::WithheldFixes => {
                let i = self.fixes.partition_point(|f| f.t_s < t - 1e-9);
                let f = self.fixes.get(i).filter(|f| (f.t_s - t).abs() < 1e-6)?;
                Some(RefPoint {
                    lat_deg: f.lat_deg,
                    lon_deg: f.lon_deg,
                    heading_deg: f
                        .course_deg
                        .filter(|_| f.speed_mps.is_some_and(|v| v > 2.0)),
                })
            }
        }
    }
}

fn path_length_m(ll: &[(f64, f64)]) -> f64 {
    ll.windows(2)
        .map(|w| crate::geodesy::horizontal_distance_m(w[0].0, w[0].1, w[1].0, w[1].1))
        .sum()
}
