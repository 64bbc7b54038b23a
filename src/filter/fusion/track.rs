//! The heading from the track (policy only, no filter maths): the direction in which a run of
//! GNSS positions moved, for a filter that has no course and no compass, or whose heading the
//! positions contradict.
//!
//! The displacement between two fixes gives the direction of travel with a sigma of about
//! `hypot(σ₁, σ₂) / baseline`: with 11 m fixes 13 m apart it says nothing (the direction may be
//! off by any angle), so a direction is taken only once the baseline is
//! [`BASELINE_SIGMAS`] times the fixes' combined sigma. In a turn the chord between two fixes
//! points along the heading at the middle of the turn; the heading change the filter
//! integrated between them (from the gyro) carries it to the last fix.

use crate::angle::wrap_rad_pi;
use crate::math::{atan2, hypot};
use core::f64::consts::PI;

/// A direction is taken from a displacement only when it is this many combined sigmas long.
pub(crate) const BASELINE_SIGMAS: f64 = 6.0;
/// Shortest baseline whatever the sigmas, m: below it the fixes of a car manoeuvring (a
/// car park, pulling away) trace no direction worth starting a heading from, and a course
/// usually comes first (the simulated drives do not change).
pub(crate) const MIN_BASELINE_M: f64 = 50.0;
/// Floor of the sigma of a heading from the track, rad (1.5°): the fixes' errors are
/// correlated over tens of seconds, so they are not independent across the baseline.
pub(crate) const SIGMA_FLOOR_RAD: f64 = 1.5 * PI / 180.0;
/// Sigma added per radian the vehicle turned along the baseline (the turn rate was not
/// constant, the gyro's scale is not known).
pub(crate) const SIGMA_PER_TURN: f64 = 0.2;
/// Most turning along a baseline for a heading from it, rad (120°).
pub(crate) const MAX_TURN_RAD: f64 = 2.0 * PI / 3.0;

/// The shortest displacement between fixes of per-axis sigmas `sigma_a_m` and `sigma_b_m` from
/// which a direction of travel is taken, m.
pub(crate) fn min_baseline_m(sigma_a_m: f64, sigma_b_m: f64) -> f64 {
    (BASELINE_SIGMAS * hypot(sigma_a_m, sigma_b_m)).max(MIN_BASELINE_M)
}

/// The direction of travel from a displacement `(de, dn)` between fixes of sigmas `sigma_a_m`
/// and `sigma_b_m`, rad, with its sigma; `None` when the baseline is too short.
pub(crate) fn direction(
    de_m: f64,
    dn_m: f64,
    sigma_a_m: f64,
    sigma_b_m: f64,
) -> Option<(f64, f64)> {
    let d = hypot(de_m, dn_m);
    (d.is_finite() && d >= min_baseline_m(sigma_a_m, sigma_b_m)).then(|| {
        (
            atan2(de_m, dn_m),
            hypot(hypot(sigma_a_m, sigma_b_m) / d, SIGMA_FLOOR_RAD),
        )
    })
}

/// One fix of a track: where it was and the filter's heading then.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TrackPoint {
    /// Time, s.
    pub t_s: f64,
    /// East, m (the filter's frame).
    pub e_m: f64,
    /// North, m.
    pub n_m: f64,
    /// Per-axis sigma, m.
    pub sigma_m: f64,
    /// The filter's heading at the fix, rad (only its changes matter).
    pub psi_rad: f64,
}

/// The direction of travel from a track, at its last fix.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct TrackHeading {
    /// Direction of travel at the last fix, rad, (−π, π].
    pub travel_rad: f64,
    /// Its sigma, rad.
    pub sigma_rad: f64,
    /// Mean speed along the chord, m/s.
    pub speed_mps: f64,
    /// Length of the chord, m.
    pub baseline_m: f64,
}

/// The first and last fixes of a run, and how much the filter's heading turned between them.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub(crate) struct Track {
    first: Option<TrackPoint>,
    last: Option<TrackPoint>,
    /// Signed sum of the heading changes between successive fixes, rad.
    turn_rad: f64,
    /// Sum of their magnitudes, rad.
    turn_abs_rad: f64,
}

impl Track {
    /// Empties the track.
    pub(crate) fn clear(&mut self) {
        *self = Track::default();
    }

    /// Restarts the track at `p`.
    pub(crate) fn start(&mut self, p: TrackPoint) {
        *self = Track {
            first: Some(p),
            last: Some(p),
            turn_rad: 0.0,
            turn_abs_rad: 0.0,
        };
    }

    /// Adds `p`; restarts at it when the track is empty, when time went backwards, or when
    /// it comes more than `max_gap_s` after the last fix.
    pub(crate) fn extend(&mut self, p: TrackPoint, max_gap_s: f64) {
        match self.last {
            Some(last) if (0.0..=max_gap_s).contains(&(p.t_s - last.t_s)) => {
                let d = wrap_rad_pi(p.psi_rad - last.psi_rad);
                self.turn_rad += d;
                self.turn_abs_rad += d.abs();
                self.last = Some(p);
            }
            _ => self.start(p),
        }
    }

    /// The direction of travel at the last fix, once the chord from the first is long enough
    /// for the sigmas and the vehicle has not turned too much along it.
    pub(crate) fn heading(&self) -> Option<TrackHeading> {
        let (a, b) = (self.first?, self.last?);
        let dt = b.t_s - a.t_s;
        if dt.is_nan() || dt <= 0.0 || self.turn_abs_rad > MAX_TURN_RAD {
            return None;
        }
        let (de, dn) = (b.e_m - a.e_m, b.n_m - a.n_m);
        let (chord, sigma) = direction(de, dn, a.sigma_m, b.sigma_m)?;
        // The chord points along the heading half-way through the turn.
        let travel = wrap_rad_pi(chord + 0.5 * self.turn_rad);
        let baseline = hypot(de, dn);
        Some(TrackHeading {
            travel_rad: travel,
            sigma_rad: hypot(sigma, SIGMA_PER_TURN * self.turn_abs_rad),
            speed_mps: baseline / dt,
            baseline_m: baseline,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pt(t: f64, e: f64, n: f64, psi_deg: f64) -> TrackPoint {
        TrackPoint {
            t_s: t,
            e_m: e,
            n_m: n,
            sigma_m: 5.0,
            psi_rad: psi_deg.to_radians(),
        }
    }

    #[test]
    fn short_baselines_give_no_direction() {
        // 13 m between 11 m fixes (the GENIVI start): nothing.
        assert!(direction(7.4, -11.0, 11.0, 11.0).is_none());
        assert!(min_baseline_m(11.0, 11.0) > 60.0);
        let (c, s) = direction(60.0, -104.0, 5.0, 5.0).unwrap();
        assert!((c.to_degrees() - 150.0).abs() < 0.1);
        assert!(s.to_degrees() < 5.0 && s >= SIGMA_FLOOR_RAD);
    }

    #[test]
    fn track_heading_straight_and_in_a_turn() {
        let mut tr = Track::default();
        tr.extend(pt(0.0, 0.0, 0.0, 10.0), 5.0);
        assert!(tr.heading().is_none());
        for k in 1..=10 {
            // Due east at 10 m/s; the filter's heading (wrong by 80°) does not turn.
            tr.extend(pt(k as f64, 10.0 * k as f64, 0.0, 10.0), 5.0);
        }
        let h = tr.heading().unwrap();
        assert!((h.travel_rad.to_degrees() - 90.0).abs() < 1e-9);
        assert!((h.speed_mps - 10.0).abs() < 1e-9);
        // A quarter circle from north to east: the chord points at 45°, the heading at the
        // end is 90°, the filter saw it turn by 90°.
        let r = 100.0;
        let mut tr = Track::default();
        for k in 0..=9 {
            let a = (k as f64 * 10.0).to_radians();
            tr.extend(
                pt(
                    k as f64,
                    r - r * a.cos(),
                    r * a.sin(),
                    200.0 + 10.0 * k as f64,
                ),
                5.0,
            );
        }
        let h = tr.heading().unwrap();
        assert!((h.travel_rad.to_degrees() - 90.0).abs() < 1e-6, "{h:?}");
        // A gap restarts the track.
        tr.extend(pt(20.0, 0.0, 0.0, 0.0), 5.0);
        assert!(tr.heading().is_none());
    }
}
