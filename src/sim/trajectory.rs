//! The vehicle's kinematic model: a road of segments driven with a speed profile that obeys
//! acceleration, jerk and cornering limits, stops at lights and signs, climbs grades and leans
//! in turns.
//!
//! The road is a list of [`Segment`]s (straights and circular arcs, each with a speed limit,
//! a grade, an environment and an optional stop at its end). [`drive`] integrates the
//! vehicle along it at a fixed step and returns a [`Trajectory`] of [`TruthState`]s that the
//! sensor models sample.

use super::SimError;
use super::config::{SimConfig, VehicleConfig};
use crate::angle::wrap_rad_pi;

/// What surrounds the road on a segment; sensor models react to it.
#[derive(Debug, Clone, Copy, Default, PartialEq, Eq)]
pub struct Env {
    /// Inside a tunnel: no GNSS, magnetic anomaly from reinforcing steel.
    pub tunnel: bool,
    /// Between tall buildings: high HDOP, multipath jumps, mild magnetic anomaly.
    pub canyon: bool,
    /// On a steel bridge: strong magnetic anomaly.
    pub bridge: bool,
}

/// The plan shape of a segment.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Shape {
    /// A straight line.
    Straight,
    /// A circular arc; positive curvature turns right (heading increasing).
    Arc {
        /// Signed curvature, 1/m (right turns positive).
        curvature_per_m: f64,
    },
}

/// One stretch of road.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Segment {
    /// Horizontal length, m.
    pub length_m: f64,
    /// Plan shape.
    pub shape: Shape,
    /// Speed limit, m/s.
    pub speed_limit_mps: f64,
    /// Road grade at the segment's end, percent (positive uphill). It blends linearly from
    /// the previous segment's grade over the first `min(60 m, length/2)`.
    pub grade_pct: f64,
    /// Environment.
    pub env: Env,
    /// A stop at the segment's end (light or sign) lasting this long, s; `None` to drive on.
    pub stop_s: Option<f64>,
}

impl Segment {
    /// A straight open-road segment.
    pub fn straight(length_m: f64, speed_limit_mps: f64) -> Self {
        Self {
            length_m,
            shape: Shape::Straight,
            speed_limit_mps,
            grade_pct: 0.0,
            env: Env::default(),
            stop_s: None,
        }
    }

    /// An arc turning `angle_deg` (positive right) on `radius_m`.
    pub fn arc(radius_m: f64, angle_deg: f64, speed_limit_mps: f64) -> Self {
        let k = angle_deg.signum() / radius_m.max(1.0);
        Self {
            length_m: radius_m.max(1.0) * angle_deg.abs().to_radians(),
            shape: Shape::Arc { curvature_per_m: k },
            speed_limit_mps,
            grade_pct: 0.0,
            env: Env::default(),
            stop_s: None,
        }
    }

    fn curvature(&self) -> f64 {
        match self.shape {
            Shape::Straight => 0.0,
            Shape::Arc { curvature_per_m } => curvature_per_m,
        }
    }
}

/// The true state of the vehicle at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TruthState {
    /// Time since the start, s.
    pub t_s: f64,
    /// East of the origin, m.
    pub east_m: f64,
    /// North of the origin, m.
    pub north_m: f64,
    /// Up from the origin, m.
    pub up_m: f64,
    /// True heading of the forward axis, rad, `(-π, π]`.
    pub heading_rad: f64,
    /// Speed along the road, m/s (≥ 0: the simulated driver never reverses).
    pub speed_mps: f64,
    /// Acceleration along the road, m/s².
    pub accel_mps2: f64,
    /// Rate of change of heading, rad/s (positive turning right).
    pub heading_rate_rad_s: f64,
    /// Body pitch (road grade plus squat/dive), rad, nose up positive.
    pub pitch_rad: f64,
    /// Body roll, rad, right side down positive.
    pub roll_rad: f64,
    /// Road grade angle, rad, uphill positive (the direction of the vehicle's acceleration).
    pub grade_rad: f64,
    /// Rate of change of pitch, rad/s.
    pub pitch_rate_rad_s: f64,
    /// Rate of change of roll, rad/s.
    pub roll_rate_rad_s: f64,
    /// Distance driven along the road since the start, m.
    pub odometer_m: f64,
    /// Environment.
    pub env: Env,
}

impl TruthState {
    /// Horizontal speed, m/s.
    pub fn horizontal_speed_mps(&self) -> f64 {
        self.speed_mps * crate::math::cos(self.pitch_rad)
    }
}

/// A drive sampled at a fixed step.
#[derive(Debug, Clone, PartialEq)]
pub struct Trajectory {
    /// Step between states, s.
    pub step_s: f64,
    /// States at `k × step_s`.
    pub states: Vec<TruthState>,
}

impl Trajectory {
    /// Duration, s.
    pub fn duration_s(&self) -> f64 {
        self.states.last().map(|s| s.t_s).unwrap_or(0.0)
    }

    /// The state at `t_s`, linearly interpolated (heading across the wrap), clamped to the
    /// drive. `None` for an empty trajectory or a non-finite time.
    pub fn at(&self, t_s: f64) -> Option<TruthState> {
        if !t_s.is_finite() {
            return None;
        }
        let n = self.states.len();
        let first = self.states.first()?;
        if n == 1 || t_s <= first.t_s {
            return Some(*first);
        }
        let x = t_s / self.step_s;
        let i = (x.floor() as usize).min(n - 1);
        if i + 1 >= n {
            return self.states.last().copied();
        }
        let (a, b) = (&self.states[i], &self.states[i + 1]);
        let f = (x - i as f64).clamp(0.0, 1.0);
        let l = |p: f64, q: f64| p + (q - p) * f;
        Some(TruthState {
            t_s,
            east_m: l(a.east_m, b.east_m),
            north_m: l(a.north_m, b.north_m),
            up_m: l(a.up_m, b.up_m),
            heading_rad: wrap_rad_pi(
                a.heading_rad + wrap_rad_pi(b.heading_rad - a.heading_rad) * f,
            ),
            speed_mps: l(a.speed_mps, b.speed_mps),
            accel_mps2: l(a.accel_mps2, b.accel_mps2),
            heading_rate_rad_s: l(a.heading_rate_rad_s, b.heading_rate_rad_s),
            pitch_rad: l(a.pitch_rad, b.pitch_rad),
            roll_rad: l(a.roll_rad, b.roll_rad),
            grade_rad: l(a.grade_rad, b.grade_rad),
            pitch_rate_rad_s: l(a.pitch_rate_rad_s, b.pitch_rate_rad_s),
            roll_rate_rad_s: l(a.roll_rate_rad_s, b.roll_rate_rad_s),
            odometer_m: l(a.odometer_m, b.odometer_m),
            env: if f < 0.5 { a.env } else { b.env },
        })
    }
}

/// Cumulative start distance of every segment.
fn starts(road: &[Segment]) -> Vec<f64> {
    let mut s = Vec::with_capacity(road.len() + 1);
    let mut acc = 0.0;
    for seg in road {
        s.push(acc);
        acc += seg.length_m;
    }
    s.push(acc);
    s
}

fn segment_limit(seg: &Segment, v: &VehicleConfig) -> f64 {
    let k = seg.curvature().abs();
    let corner = if k > 0.0 {
        (v.lat_accel_max_mps2 / k).sqrt()
    } else {
        f64::INFINITY
    };
    seg.speed_limit_mps
        .min(corner)
        .min(v.top_speed_mps)
        .max(0.5)
}

fn grade_at(road: &[Segment], i: usize, s_in: f64) -> f64 {
    let seg = &road[i];
    let prev = if i == 0 { 0.0 } else { road[i - 1].grade_pct };
    let blend = (seg.length_m * 0.5).min(60.0);
    let f = if blend > 0.0 {
        (s_in / blend).clamp(0.0, 1.0)
    } else {
        1.0
    };
    (prev + (seg.grade_pct - prev) * f) / 100.0
}

/// Drives `road` from rest at the origin with initial heading `heading0_deg`, for
/// `cfg.duration_s` (or until the road ends, where the vehicle stops and waits).
///
/// # Errors
/// [`SimError::InvalidRoad`] for an empty road or a segment with a non-positive or
/// non-finite length, limit or grade beyond ±20 %.
pub(crate) fn drive(
    road: &[Segment],
    heading0_deg: f64,
    cfg: &SimConfig,
) -> Result<Trajectory, SimError> {
    if road.is_empty() {
        return Err(SimError::InvalidRoad("empty road".into()));
    }
    for (i, s) in road.iter().enumerate() {
        let ok = s.length_m.is_finite()
            && s.length_m > 0.0
            && s.speed_limit_mps.is_finite()
            && s.speed_limit_mps > 0.0
            && s.grade_pct.is_finite()
            && s.grade_pct.abs() <= 20.0
            && s.curvature().is_finite()
            && s.stop_s.is_none_or(|d| d.is_finite() && d >= 0.0);
        if !ok {
            return Err(SimError::InvalidRoad(format!("segment {i}: {s:?}")));
        }
    }
    let vc = &cfg.vehicle;
    let dt = cfg.step_s;
    let n_steps = (cfg.duration_s / dt).round() as usize;
    let seg_start = starts(road);
    let road_len = seg_start[road.len()];
    let limits: Vec<f64> = road.iter().map(|s| segment_limit(s, vc)).collect();

    let mut states = Vec::with_capacity(n_steps + 1);
    let (mut east, mut north, mut up) = (0.0f64, 0.0f64, 0.0f64);
    let mut heading = heading0_deg.to_radians();
    let (mut v, mut a) = (0.0f64, 0.0f64);
    let mut s = 0.0f64; // along-road distance
    let mut i = 0usize; // current segment
    let mut stops_done = vec![false; road.len()];
    let mut dwell_left = cfg.initial_rest_s;
    let (mut roll, mut pitch_dyn) = (0.0f64, 0.0f64);
    let mut prev: Option<TruthState> = None;

    for k in 0..=n_steps {
        let t = k as f64 * dt;
        // Where we are.
        while i + 1 < road.len()
            && s >= seg_start[i + 1]
            && (road[i].stop_s.is_none() || stops_done[i])
        {
            i += 1;
        }
        let s_in = s - seg_start[i];
        let seg = &road[i];
        let kappa = seg.curvature();
        let grade = grade_at(road, i, s_in);
        let grade_angle = grade.atan();

        // Speed the driver allows here: the current limit and every braking curve ahead.
        let mut v_allow = limits[i];
        let horizon = v * v / (2.0 * vc.brake_plan_mps2) + 80.0;
        let mut j = i;
        loop {
            let d_start = seg_start[j] - s;
            if d_start > horizon {
                break;
            }
            if j > i {
                v_allow =
                    v_allow.min((limits[j].powi(2) + 2.0 * vc.brake_plan_mps2 * d_start).sqrt());
            }
            let d_end = seg_start[j + 1] - s;
            if (road[j].stop_s.is_some() && !stops_done[j]) || j + 1 == road.len() {
                v_allow = v_allow.min((2.0 * vc.brake_plan_mps2 * d_end.max(0.0)).sqrt());
                break;
            }
            j += 1;
            if j >= road.len() {
                break;
            }
        }

        // Arrival at a stop: wait, then go on.
        let d_seg_end = seg_start[i + 1] - s;
        let at_stop = (seg.stop_s.is_some() && !stops_done[i]) || i + 1 == road.len();
        if dwell_left <= 0.0 && at_stop && ((d_seg_end < 0.5 && v < 1.0) || d_seg_end <= 1e-6) {
            v = 0.0;
            a = 0.0;
            if i + 1 == road.len() {
                dwell_left = f64::INFINITY;
            } else {
                dwell_left = seg.stop_s.unwrap_or(0.0);
                stops_done[i] = true;
            }
        }

        if dwell_left > 0.0 {
            dwell_left -= dt;
            v = 0.0;
            a = 0.0;
        } else {
            let a_up = vc.accel_max_mps2 * (1.0 - v / vc.top_speed_mps).max(0.05);
            let want = ((v_allow - v) / 0.5).clamp(-vc.decel_max_mps2, a_up);
            // Jerk limit; braking may change twice as fast (a driver reacts harder).
            let jmax = if want < a {
                2.0 * vc.jerk_max_mps3
            } else {
                vc.jerk_max_mps3
            };
            a += (want - a).clamp(-jmax * dt, jmax * dt);
            // Never brake through zero.
            if v + a * dt < 0.0 {
                a = -v / dt;
            }
        }

        // Body attitude: grade plus squat/dive, roll from the lateral acceleration, both lagged.
        let lat_accel = v * v * kappa * grade_angle.cos();
        let roll_target = -(vc.roll_per_lat_accel_deg * lat_accel).to_radians();
        let pitch_target = (vc.pitch_per_long_accel_deg * a).to_radians();
        let g = (dt / vc.body_tau_s).min(1.0);
        roll += (roll_target - roll) * g;
        pitch_dyn += (pitch_target - pitch_dyn) * g;
        let pitch = grade_angle + pitch_dyn;

        let heading_rate = kappa * v * grade_angle.cos();
        let mut st = TruthState {
            t_s: t,
            east_m: east,
            north_m: north,
            up_m: up,
            heading_rad: wrap_rad_pi(heading),
            speed_mps: v,
            accel_mps2: a,
            heading_rate_rad_s: heading_rate,
            pitch_rad: pitch,
            roll_rad: roll,
            grade_rad: grade_angle,
            pitch_rate_rad_s: 0.0,
            roll_rate_rad_s: 0.0,
            odometer_m: s,
            env: seg.env,
        };
        if let Some(p) = prev {
            st.pitch_rate_rad_s = (st.pitch_rad - p.pitch_rad) / dt;
            st.roll_rate_rad_s = (st.roll_rad - p.roll_rad) / dt;
        }
        states.push(st);
        prev = Some(st);

        // Integrate to the next step (midpoint in speed and heading).
        let v_next = (v + a * dt).max(0.0);
        // Never drive through a pending stop.
        let s_cap = if at_stop && !stops_done[i] {
            seg_start[i + 1]
        } else {
            road_len
        };
        let ds = (0.5 * (v + v_next) * dt).min((s_cap - s).max(0.0));
        let ds_h = ds * grade_angle.cos();
        let h_mid = heading + 0.5 * kappa * ds_h;
        east += ds_h * h_mid.sin();
        north += ds_h * h_mid.cos();
        up += ds * grade_angle.sin();
        heading += kappa * ds_h;
        s = (s + ds).min(s_cap);
        v = v_next;
    }
    Ok(Trajectory { step_s: dt, states })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cfg(duration_s: f64) -> SimConfig {
        SimConfig {
            duration_s,
            initial_rest_s: 2.0,
            ..SimConfig::default()
        }
    }

    #[test]
    fn straight_road_reaches_the_limit_and_respects_accel() {
        let road = [Segment::straight(5000.0, 20.0)];
        let tr = drive(&road, 90.0, &cfg(120.0)).unwrap();
        let last = tr.states.last().unwrap();
        assert!((last.speed_mps - 20.0).abs() < 0.2, "{}", last.speed_mps);
        assert!(last.north_m.abs() < 1e-6);
        assert!(last.east_m > 1500.0);
        let vc = VehicleConfig::default();
        for w in tr.states.windows(2) {
            let dv = (w[1].speed_mps - w[0].speed_mps) / tr.step_s;
            assert!(dv <= vc.accel_max_mps2 + 1e-9 && dv >= -vc.decel_max_mps2 - 1e-9);
        }
        // Rest at the start.
        assert_eq!(tr.at(1.5).unwrap().speed_mps, 0.0);
    }

    #[test]
    fn stops_at_a_light_and_turns_ninety_degrees() {
        let mut a = Segment::straight(200.0, 14.0);
        a.stop_s = Some(10.0);
        let road = [
            a,
            Segment::arc(12.0, 90.0, 14.0),
            Segment::straight(4000.0, 14.0),
        ];
        let tr = drive(&road, 0.0, &cfg(120.0)).unwrap();
        let stopped = tr
            .states
            .iter()
            .filter(|s| s.t_s > 5.0 && s.speed_mps == 0.0)
            .count() as f64
            * tr.step_s;
        assert!((stopped - 10.0).abs() < 0.5, "stopped {stopped} s");
        let last = tr.states.last().unwrap();
        assert!((last.heading_rad.to_degrees() - 90.0).abs() < 0.5);
        // The turn is taken at the cornering limit or below, leaning left in a right turn.
        let max_roll = tr.states.iter().map(|s| s.roll_rad).fold(0.0, f64::min);
        assert!(max_roll < -0.3f64.to_radians());
        let vmax_turn = (2.5f64 * 12.0).sqrt();
        for s in tr.states.iter().filter(|s| s.heading_rate_rad_s != 0.0) {
            assert!(s.speed_mps <= vmax_turn + 0.05, "{}", s.speed_mps);
        }
    }

    #[test]
    fn grade_shows_in_pitch_and_height() {
        let mut a = Segment::straight(2000.0, 15.0);
        a.grade_pct = 8.0;
        let tr = drive(&[a], 0.0, &cfg(100.0)).unwrap();
        let last = tr.states.last().unwrap();
        assert!((last.pitch_rad - 0.08f64.atan()).abs() < 0.01);
        assert!(last.up_m > 50.0);
    }

    #[test]
    fn bad_road_is_an_error() {
        assert!(drive(&[], 0.0, &cfg(10.0)).is_err());
        assert!(drive(&[Segment::straight(f64::NAN, 10.0)], 0.0, &cfg(10.0)).is_err());
    }
}
