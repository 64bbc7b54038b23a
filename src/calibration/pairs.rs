//! The (compass, reference) pairs a deviation fit takes from a drive: at each GNSS fix taken
//! while moving straight ([`DeviationGate`]), the compass heading of the nearest magnetometer
//! sample (iron-corrected, levelled with the nearest accelerometer sample) and the fix's
//! course turned magnetic with the declination. No allocation: [`DeviationPairs`] is an
//! iterator over the fixes.

use super::deviation::DeviationGate;
use crate::angle::{diff_deg, wrap_deg_360};
use crate::compass::tilt::{Tilt, level_field, tilt_from_accel};
use crate::compass::{IronCorrection, wmm_declination};
use crate::gnss::GnssFix;
use crate::math::atan2;
use chrono::NaiveDate;

/// A magnetometer or accelerometer sample further than this from a fix is not paired with
/// it, s.
pub(crate) const MAX_PAIR_DT_S: f64 = 0.5;

/// A time-stamped body-frame vector: `(t_s, [x, y, z])`.
pub(crate) type TimedVector = (f64, [f64; 3]);

/// The pairs of (compass heading with `correction` applied, GNSS course made magnetic), one
/// per fix that passes the gate, in the fixes' order.
///
/// `mag` and `acc` must be sorted by time. A fix's course is turned magnetic with the World
/// Magnetic Model's declination at the fix (on the fix's UTC date, else `date`), else with
/// the receiver's magnetic variation; a fix with neither, without a magnetometer sample
/// within `MAX_PAIR_DT_S`, or with no horizontal field after levelling gives no pair.
/// Without an accelerometer sample within `MAX_PAIR_DT_S` (or with one that gives no
/// tilt) the sensor is taken as level. The turn rate is the course change since the
/// previous fix with a course and a speed.
#[derive(Debug, Clone)]
pub struct DeviationPairs<'a> {
    fixes: core::slice::Iter<'a, GnssFix>,
    mag: &'a [TimedVector],
    acc: &'a [TimedVector],
    correction: IronCorrection,
    gate: DeviationGate,
    date: Option<NaiveDate>,
    /// (time, course) of the previous fix with a course and a speed.
    prev: Option<(f64, f64)>,
}

/// The deviation pairs of a drive; see [`DeviationPairs`].
pub fn deviation_pairs<'a>(
    fixes: &'a [GnssFix],
    mag: &'a [TimedVector],
    acc: &'a [TimedVector],
    correction: IronCorrection,
    gate: DeviationGate,
    date: Option<NaiveDate>,
) -> DeviationPairs<'a> {
    DeviationPairs {
        fixes: fixes.iter(),
        mag,
        acc,
        correction,
        gate,
        date,
        prev: None,
    }
}

impl DeviationPairs<'_> {
    /// The pair at fix `f`, when it has one; updates the turn-rate state.
    fn pair_at(&mut self, f: &GnssFix) -> Option<(f64, f64)> {
        let (Some(course), Some(speed)) = (f.course_deg, f.speed_mps) else {
            self.prev = None;
            return None;
        };
        let rate_rad_s = match self.prev {
            Some((t0, c0)) if f.t_s > t0 => (diff_deg(course, c0) / (f.t_s - t0)).to_radians(),
            _ => f64::INFINITY,
        };
        self.prev = Some((f.t_s, course));
        if !self.gate.accept(speed, rate_rad_s) {
            return None;
        }
        // The model's declination at the fix; else the receiver's magnetic variation.
        let decl_deg = f
            .utc
            .map(|u| u.date_naive())
            .or(self.date)
            .and_then(|day| {
                let h = f.ellipsoidal_height_m().unwrap_or(0.0);
                wmm_declination(f.lat_deg, f.lon_deg, h, day).ok()
            })
            .map(|d| d.deg())
            .or(f.mag_var_deg.filter(|v| v.is_finite()))?;
        let m = nearest(self.mag, f.t_s, MAX_PAIR_DT_S)?;
        let tilt = nearest(self.acc, f.t_s, MAX_PAIR_DT_S)
            .and_then(|a| tilt_from_accel(a).ok())
            .unwrap_or(Tilt::LEVEL);
        let lv = level_field(self.correction.apply(m), tilt);
        if lv[0] == 0.0 && lv[1] == 0.0 {
            return None;
        }
        let compass = wrap_deg_360(atan2(-lv[1], lv[0]).to_degrees());
        let reference = wrap_deg_360(course - decl_deg);
        Some((compass, reference))
    }
}

impl Iterator for DeviationPairs<'_> {
    type Item = (f64, f64);

    fn next(&mut self) -> Option<(f64, f64)> {
        while let Some(f) = self.fixes.next() {
            if let Some(p) = self.pair_at(f) {
                return Some(p);
            }
        }
        None
    }
}

/// The sample of a time-sorted series nearest to `t_s`, within `max_dt_s`.
pub(crate) fn nearest(series: &[TimedVector], t_s: f64, max_dt_s: f64) -> Option<[f64; 3]> {
    let i = series.partition_point(|(ts, _)| *ts < t_s);
    [i.checked_sub(1), Some(i)]
        .into_iter()
        .flatten()
        .filter_map(|k| series.get(k))
        .filter(|(ts, _)| (ts - t_s).abs() <= max_dt_s)
        .min_by(|a, b| (a.0 - t_s).abs().total_cmp(&(b.0 - t_s).abs()))
        .map(|(_, v)| *v)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::math::{cos, sin};

    /// A level body-frame field of `h_ut` horizontal for a magnetic heading of `psi_deg`
    /// (x forward, y right: heading = atan2(−y, x)).
    fn level_mag(psi_deg: f64, h_ut: f64) -> [f64; 3] {
        let p = psi_deg.to_radians();
        [h_ut * cos(p), -h_ut * sin(p), 40.0]
    }

    fn fix(t_s: f64, course_deg: f64, speed_mps: f64, mag_var_deg: Option<f64>) -> GnssFix {
        GnssFix {
            course_deg: Some(course_deg),
            speed_mps: Some(speed_mps),
            mag_var_deg,
            ..GnssFix::new(t_s, 48.0, 11.0)
        }
    }

    #[test]
    fn nearest_takes_the_closer_neighbour_within_the_limit() {
        let s = [(0.0, [0.0; 3]), (1.0, [1.0; 3]), (2.0, [2.0; 3])];
        assert_eq!(nearest(&s, 1.2, 0.5), Some([1.0; 3]));
        assert_eq!(nearest(&s, 1.7, 0.5), Some([2.0; 3]));
        assert_eq!(nearest(&s, -0.4, 0.5), Some([0.0; 3]));
        assert_eq!(nearest(&s, 2.6, 0.5), None);
        assert_eq!(nearest(&s, 0.5, 0.4), None);
        assert_eq!(nearest(&[], 0.0, 1.0), None);
    }

    #[test]
    fn a_straight_run_pairs_compass_with_magnetic_course() {
        // Course 100° true, variation +3° (east): magnetic reference 97°. The compass reads
        // 95° through a hard iron of (5, −2, 0) that the correction removes.
        let hard = [5.0, -2.0, 0.0];
        let mag: Vec<TimedVector> = (0..20)
            .map(|k| {
                let m = level_mag(95.0, 20.0);
                (k as f64, [m[0] + hard[0], m[1] + hard[1], m[2] + hard[2]])
            })
            .collect();
        let fixes: Vec<GnssFix> = (0..20)
            .map(|k| fix(k as f64, 100.0, 12.0, Some(3.0)))
            .collect();
        let correction = IronCorrection {
            hard_iron: hard,
            ..IronCorrection::default()
        };
        let pairs: Vec<(f64, f64)> = deviation_pairs(
            &fixes,
            &mag,
            &[],
            correction,
            DeviationGate::default(),
            None,
        )
        .collect();
        // The first fix has no previous course (turn rate unknown): no pair.
        assert_eq!(pairs.len(), 19);
        for (c, r) in pairs {
            assert!((c - 95.0).abs() < 1e-9, "{c}");
            assert!((r - 97.0).abs() < 1e-9, "{r}");
        }
    }

    #[test]
    fn turns_slow_driving_and_missing_data_give_no_pair() {
        let mag: Vec<TimedVector> = (0..10).map(|k| (k as f64, level_mag(0.0, 20.0))).collect();
        let gate = DeviationGate::default();
        let count = |fixes: &[GnssFix], mag: &[TimedVector]| {
            deviation_pairs(fixes, mag, &[], IronCorrection::default(), gate, None).count()
        };
        // Turning at 10°/s.
        let turning: Vec<GnssFix> = (0..10)
            .map(|k| fix(k as f64, 10.0 * k as f64, 12.0, Some(0.0)))
            .collect();
        assert_eq!(count(&turning, &mag), 0);
        // Too slow.
        let slow: Vec<GnssFix> = (0..10)
            .map(|k| fix(k as f64, 0.0, 2.0, Some(0.0)))
            .collect();
        assert_eq!(count(&slow, &mag), 0);
        // No declination: no UTC date, no fallback date, no variation.
        let no_decl: Vec<GnssFix> = (0..10).map(|k| fix(k as f64, 0.0, 12.0, None)).collect();
        assert_eq!(count(&no_decl, &mag), 0);
        // No magnetometer sample near the fixes.
        let later: Vec<GnssFix> = (0..10)
            .map(|k| fix(100.0 + k as f64, 0.0, 12.0, Some(0.0)))
            .collect();
        assert_eq!(count(&later, &mag), 0);
        // A fix without a course breaks the turn-rate chain: the next fix has none.
        let mut gap: Vec<GnssFix> = (0..4)
            .map(|k| fix(k as f64, 0.0, 12.0, Some(0.0)))
            .collect();
        gap[2].course_deg = None;
        assert_eq!(count(&gap, &mag), 1);
    }

    #[test]
    fn the_model_declination_is_used_when_a_date_is_known() {
        let mag: Vec<TimedVector> = (0..5).map(|k| (k as f64, level_mag(0.0, 20.0))).collect();
        let fixes: Vec<GnssFix> = (0..5).map(|k| fix(k as f64, 50.0, 12.0, None)).collect();
        let day = NaiveDate::from_ymd_opt(2025, 6, 1).unwrap();
        let want = wmm_declination(48.0, 11.0, 0.0, day).unwrap().deg();
        let pairs: Vec<(f64, f64)> = deviation_pairs(
            &fixes,
            &mag,
            &[],
            IronCorrection::default(),
            DeviationGate::default(),
            Some(day),
        )
        .collect();
        assert_eq!(pairs.len(), 4);
        for (_, r) in pairs {
            assert!((r - wrap_deg_360(50.0 - want)).abs() < 1e-9, "{r}");
        }
    }
}
