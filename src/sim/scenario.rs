//! Named drives: `city highway hills tunnel canyon mixed`.
//!
//! Each scenario builds a road (a list of [`Segment`]s) long enough for the requested
//! duration from a seeded random stream, so a seed gives the same road every time.

use core::fmt;
use core::str::FromStr;

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::trajectory::{Env, Segment};
use crate::units::KMH_PER_MPS;

/// A simulated drive's character.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Default)]
pub enum Scenario {
    /// A city grid: 50 km/h (some 30 km/h zones), blocks of 80–220 m, right-angle turns,
    /// traffic lights and stop signs, grades within ±2 %, the odd river bridge.
    City,
    /// A motorway: on-ramp, 120–130 km/h, gentle curves, grades within ±3 %, overpasses.
    Highway,
    /// A rural hill road: 60–100 km/h, bends of 60–400 m radius, grades up to ±8 %.
    Hills,
    /// A road through a chain of tunnels of 0.6–2 km (no GNSS inside, magnetic anomalies).
    Tunnel,
    /// Downtown between tall buildings: high HDOP, multipath jumps, many lights.
    Canyon,
    /// The default 30-minute drive: a calibration circle in a car park, then city, urban
    /// canyon, a motorway with a tunnel, hills, and back into town.
    #[default]
    Mixed,
}

impl Scenario {
    /// Every scenario, in the order the CLI lists them.
    pub const ALL: [Scenario; 6] = [
        Scenario::City,
        Scenario::Highway,
        Scenario::Hills,
        Scenario::Tunnel,
        Scenario::Canyon,
        Scenario::Mixed,
    ];

    /// The name used on the command line.
    pub fn as_str(self) -> &'static str {
        match self {
            Scenario::City => "city",
            Scenario::Highway => "highway",
            Scenario::Hills => "hills",
            Scenario::Tunnel => "tunnel",
            Scenario::Canyon => "canyon",
            Scenario::Mixed => "mixed",
        }
    }

    /// A road for about `duration_s` of driving (generously long: the drive is cut at the
    /// duration), and the initial heading in degrees.
    pub fn road(self, duration_s: f64, rng: &mut ChaCha8Rng) -> (Vec<Segment>, f64) {
        let heading0 = rng.random_range(0.0..360.0);
        let budget = duration_s * 1.4 + 60.0;
        let mut road = Vec::new();
        match self {
            Scenario::City => city(&mut road, budget, false, rng),
            Scenario::Highway => highway(&mut road, budget, false, rng),
            Scenario::Hills => hills(&mut road, budget, rng),
            Scenario::Tunnel => tunnels(&mut road, budget, rng),
            Scenario::Canyon => city(&mut road, budget, true, rng),
            Scenario::Mixed => {
                car_park_circle(&mut road);
                city(&mut road, budget * 0.22, false, rng);
                city(&mut road, budget * 0.15, true, rng);
                highway(&mut road, budget * 0.33, true, rng);
                hills(&mut road, budget * 0.20, rng);
                city(&mut road, budget * 0.10, false, rng);
            }
        }
        bound_elevation(&mut road, MAX_ELEVATION_CHANGE_M);
        (road, heading0)
    }
}

/// Largest climb or descent from the start a generated road makes, m: grades are random, so
/// without a bound a long drive would wander kilometres up or down.
pub(crate) const MAX_ELEVATION_CHANGE_M: f64 = 400.0;

/// Flips the grade of every segment that would take the road beyond `limit_m` from its
/// starting height (the grades' magnitudes, and so the hills, stay as drawn).
fn bound_elevation(road: &mut [Segment], limit_m: f64) {
    let mut z = 0.0f64;
    for s in road.iter_mut() {
        let dz = s.length_m * s.grade_pct / 100.0;
        if (z + dz).abs() > limit_m && (z + dz).abs() > z.abs() {
            s.grade_pct = -s.grade_pct;
        }
        z += s.length_m * s.grade_pct / 100.0;
    }
}

impl fmt::Display for Scenario {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.as_str())
    }
}

/// An unknown scenario name, with the names that exist.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct UnknownScenario(pub String);

impl fmt::Display for UnknownScenario {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "unknown scenario {:?} (expected one of: city highway hills tunnel canyon mixed)",
            self.0
        )
    }
}

impl std::error::Error for UnknownScenario {}

impl FromStr for Scenario {
    type Err = UnknownScenario;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Scenario::ALL
            .into_iter()
            .find(|x| x.as_str().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| UnknownScenario(s.to_string()))
    }
}

fn seg_time(s: &Segment) -> f64 {
    s.length_m / s.speed_limit_mps + s.stop_s.unwrap_or(0.0) + 2.0
}

fn push_until(road: &mut Vec<Segment>, budget: f64, mut next: impl FnMut() -> Vec<Segment>) {
    let mut used = 0.0;
    while used < budget {
        for s in next() {
            used += seg_time(&s);
            road.push(s);
        }
    }
}

fn car_park_circle(road: &mut Vec<Segment>) {
    // Out of a parking space, two slow full circles (the paper's calibration drive), away.
    road.push(Segment::straight(25.0, 4.0));
    let mut c = Segment::arc(15.0, 720.0, 5.0);
    c.speed_limit_mps = 5.0;
    road.push(c);
    road.push(Segment::straight(40.0, 6.0));
}

fn city(road: &mut Vec<Segment>, budget: f64, canyon: bool, rng: &mut ChaCha8Rng) {
    let env = Env {
        canyon,
        ..Env::default()
    };
    push_until(road, budget, || {
        let mut out = Vec::new();
        let limit: f64 = if rng.random_bool(0.2) {
            30.0 / KMH_PER_MPS
        } else {
            50.0 / KMH_PER_MPS
        };
        let limit = if canyon {
            limit.min(40.0 / KMH_PER_MPS)
        } else {
            limit
        };
        let mut block = Segment::straight(rng.random_range(80.0..220.0), limit);
        block.grade_pct = rng.random_range(-2.0..2.0);
        block.env = env;
        let u: f64 = rng.random();
        let light = if canyon { 0.5 } else { 0.35 };
        if u < light {
            // A red light half the time.
            if rng.random_bool(0.5) {
                block.stop_s = Some(rng.random_range(5.0..40.0));
            }
        } else if u < light + 0.1 {
            block.stop_s = Some(rng.random_range(1.0..3.0));
        }
        if !canyon && rng.random_bool(0.03) {
            // A river bridge.
            out.push(block);
            let mut b = Segment::straight(rng.random_range(100.0..250.0), limit);
            b.env.bridge = true;
            out.push(b);
            return out;
        }
        out.push(block);
        let t: f64 = rng.random();
        if t < 0.35 {
            let right = rng.random_bool(0.5);
            let (r, ang) = if right {
                (rng.random_range(9.0..13.0), 90.0)
            } else {
                (rng.random_range(14.0..20.0), -90.0)
            };
            let mut a = Segment::arc(r, ang, limit);
            a.env = env;
            out.push(a);
        } else if t < 0.45 {
            let ang = rng.random_range(10.0..35.0) * if rng.random_bool(0.5) { 1.0 } else { -1.0 };
            let mut a = Segment::arc(rng.random_range(40.0..90.0), ang, limit);
            a.env = env;
            out.push(a);
        }
        out
    });
}

fn highway(road: &mut Vec<Segment>, budget: f64, with_tunnel: bool, rng: &mut ChaCha8Rng) {
    // On-ramp.
    road.push(Segment::arc(
        70.0,
        if rng.random_bool(0.5) { 90.0 } else { -90.0 },
        16.0,
    ));
    road.push(Segment::straight(400.0, 30.0));
    let mut tunnel_done = !with_tunnel;
    let mut used = 0.0;
    let mut grade: f64 = 0.0;
    while used < budget {
        let limit = if rng.random_bool(0.6) {
            120.0 / KMH_PER_MPS
        } else {
            130.0 / KMH_PER_MPS
        };
        grade = (grade + rng.random_range(-1.5..1.5)).clamp(-3.0, 3.0);
        let mut s = Segment::straight(rng.random_range(800.0..3000.0), limit);
        s.grade_pct = grade;
        used += seg_time(&s);
        road.push(s);
        if rng.random_bool(0.3) {
            // An overpass or a steel bridge.
            let mut b = Segment::straight(rng.random_range(40.0..200.0), limit);
            b.env.bridge = true;
            b.grade_pct = grade;
            used += seg_time(&b);
            road.push(b);
        }
        let ang = rng.random_range(5.0..25.0) * if rng.random_bool(0.5) { 1.0 } else { -1.0 };
        let mut c = Segment::arc(rng.random_range(1000.0..3000.0), ang, limit);
        c.grade_pct = grade;
        used += seg_time(&c);
        road.push(c);
        if !tunnel_done && used > budget * 0.4 {
            tunnel_done = true;
            let mut t = Segment::straight(rng.random_range(900.0..1400.0), 80.0 / KMH_PER_MPS);
            t.env.tunnel = true;
            let mut t2 = Segment::arc(1500.0, rng.random_range(-12.0..12.0), 80.0 / KMH_PER_MPS);
            t2.env.tunnel = true;
            used += seg_time(&t) + seg_time(&t2);
            road.push(t);
            road.push(t2);
        }
    }
    // Off-ramp into town.
    road.push(Segment::arc(
        60.0,
        if rng.random_bool(0.5) { 90.0 } else { -90.0 },
        14.0,
    ));
}

fn hills(road: &mut Vec<Segment>, budget: f64, rng: &mut ChaCha8Rng) {
    let mut grade: f64 = 0.0;
    push_until(road, budget, || {
        let mut out = Vec::new();
        let limit = rng.random_range(60.0..100.0) / KMH_PER_MPS;
        grade = if grade.abs() > 5.0 {
            -grade.signum() * rng.random_range(2.0..8.0)
        } else {
            rng.random_range(-8.0..8.0)
        };
        let mut s = Segment::straight(rng.random_range(100.0..600.0), limit);
        s.grade_pct = grade;
        out.push(s);
        let ang = rng.random_range(20.0..120.0) * if rng.random_bool(0.5) { 1.0 } else { -1.0 };
        let mut c = Segment::arc(rng.random_range(60.0..400.0), ang, limit);
        c.grade_pct = grade;
        out.push(c);
        out
    });
}

fn tunnels(road: &mut Vec<Segment>, budget: f64, rng: &mut ChaCha8Rng) {
    push_until(road, budget, || {
        let mut out = Vec::new();
        let limit = 80.0 / KMH_PER_MPS;
        out.push(Segment::straight(rng.random_range(800.0..2000.0), limit));
        out.push(Segment::arc(
            rng.random_range(300.0..800.0),
            rng.random_range(-40.0..40.0),
            limit,
        ));
        let mut t = Segment::straight(rng.random_range(400.0..1200.0), limit);
        t.env.tunnel = true;
        t.grade_pct = rng.random_range(-3.0..3.0);
        out.push(t);
        let mut tc = Segment::arc(
            rng.random_range(400.0..1000.0),
            rng.random_range(-30.0..30.0),
            limit,
        );
        tc.env.tunnel = true;
        tc.grade_pct = rng.random_range(-3.0..3.0);
        out.push(tc);
        out
    });
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;

    #[test]
    fn long_roads_stay_within_the_elevation_bound() {
        for s in [Scenario::Highway, Scenario::Hills, Scenario::Mixed] {
            let mut rng = ChaCha8Rng::seed_from_u64(9);
            let (road, _) = s.road(4.0 * 3600.0, &mut rng);
            let mut z = 0.0f64;
            for x in &road {
                z += x.length_m * x.grade_pct / 100.0;
                assert!(z.abs() <= MAX_ELEVATION_CHANGE_M + 1e-6, "{s}: {z}");
            }
        }
    }

    #[test]
    fn names_round_trip() {
        for s in Scenario::ALL {
            assert_eq!(s.as_str().parse::<Scenario>(), Ok(s));
        }
        assert!("moon".parse::<Scenario>().is_err());
        assert_eq!("Mixed".parse::<Scenario>(), Ok(Scenario::Mixed));
    }

    #[test]
    fn roads_are_long_enough_and_valid() {
        for s in Scenario::ALL {
            let mut rng = ChaCha8Rng::seed_from_u64(3);
            let (road, h0) = s.road(600.0, &mut rng);
            let t: f64 = road.iter().map(seg_time).sum();
            assert!(t >= 600.0, "{s}: {t}");
            assert!((0.0..360.0).contains(&h0));
            assert!(
                road.iter()
                    .all(|x| x.length_m > 0.0 && x.grade_pct.abs() <= 8.0)
            );
        }
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let (road, _) = Scenario::Mixed.road(1800.0, &mut rng);
        assert!(road.iter().any(|x| x.env.tunnel));
        assert!(road.iter().any(|x| x.env.canyon));
        assert!(road.iter().any(|x| x.grade_pct.abs() > 5.0));
    }
}
