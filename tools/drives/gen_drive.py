#!/usr/bin/env python3
"""Independent drive generator: writes a drive in the deadreckon log format.

Written from ``docs/conventions.md`` and ``docs/log-format.md`` only; it shares no code,
models or defaults with the crate's simulator. Python 3.11 + numpy.

Usage::

    gen_drive.py --minutes 20 --seed 701 --out drive.log          # + drive.log.json
    gen_drive.py --gnss fix --fix-delay-s 0.4 --outages 5 --outage-s 60 --out d.log
    gen_drive.py --sensors mag,acc,spd --hard-iron 15,-10,5 --out d.log
    gen_drive.py --mount phone-landscape --gyro-flip --out d.log

The same ``--seed`` gives the same road, the same driving and the same sensor errors whatever
the output options (GNSS format, fix delay, sensor selection, iron, mounting): every random
quantity comes from its own named stream, so configurations of one seed differ only in what
the options change.

Trajectory model
----------------
* Road: waypoints drawn leg by leg and joined by a centripetal Catmull-Rom spline
  (alpha = 0.5). Legs cycle town -> arterial -> motorway -> rural -> arterial -> town ...
  with random durations (town 150-300 s, arterial 90-200 s, motorway 200-420 s, rural
  180-360 s) until the drive is long enough.
  - town: a street grid at a random orientation, blocks 70-220 m; at each junction straight
    on (50 %), a left or right turn (35 %, corner radius 8-14 m), or a roundabout (15 %,
    radius 12-18 m, first/second/third exit, clockwise when driving on the left); stop
    lines with probability 0.45 (dwell exponential, mean 14 s, 3..50 s; a third of that at
    a roundabout's give-way). Limit 50 km/h.
  - arterial: waypoints 150-450 m apart, heading changes N(0, 15 deg); signals every few
    waypoints (30 %; stop with probability 0.5, dwell 5..40 s; 30 % of them a 90-degree
    turn of radius 15-25 m), roundabouts (10 %). Limit 60-70 km/h.
  - motorway: entered through a 270-degree loop ramp (radius 45-60 m), waypoints 600-1500 m
    apart with heading changes N(0, 6 deg), left through a 60-degree off-ramp to a stop.
    Limit 100-110 km/h.
  - rural: waypoints 120-450 m apart, heading changes N(0, 28 deg) (clipped to 80 deg),
    now and then a 150-degree hairpin (radius 18-30 m). Limit 80-100 km/h.
* Geometry: the spline is sampled every 0.5 m of horizontal arc length; its curvature is
  smoothed with a Gaussian (sigma 2.5 m) and the heading re-integrated from it, so heading
  and yaw rate are continuous (curvature ramps like clothoids).
* Speed: the limit of the leg times a driver factor U(0.93, 1.04), and
  v <= sqrt(a_lat / |kappa|) with a_lat 2.2 (town) / 2.5 (arterial) / 2.0 (motorway) /
  3.0 (rural) m/s^2, passed backwards with 1.8 m/s^2 of braking. A driver model tracks that
  profile up to 3 m + 1.2 s ahead (the lowest speed in that stretch): commanded acceleration (v_cmd - v) / 1.2 s, limited to
  [-3.5, min(a_drv, 45 / v)] m/s^2 (a_drv ~ U(1.6, 2.4)), jerk limited to 2.5 m/s^3 (6 m/s^3
  braking). Stops brake on sqrt(2 * 1.5 m/s^2 * distance) and dwell. The drive starts
  parked for 25 s (engine idling, level ground).
* Vertical: grade = envelope(leg) x normalised sum of three sinusoids (wavelengths
  0.8-3 km); envelope 2 % town, 3 % arterial, 4 % motorway, 9 % rural; elevation is the
  integral of grade over horizontal distance. The car's speed along the road is v; its
  horizontal speed is v cos(atan(grade)).
* Attitude: pitch = atan(grade) + 0.25 deg per m/s^2 of longitudinal acceleration (squat
  and dive, 0.3 s lag); roll = road cross-fall (2.5 % town, 2 % elsewhere, falling toward
  the near-side edge: left side down when driving on the left) or, on motorway curves that
  need more, superelevation up to 6 % into the curve; plus 0.5 deg per m/s^2 of lateral
  acceleration outwards (0.3 s lag).
* Position: latitude/longitude integrated from horizontal speed and true heading with the
  WGS84 meridian and prime-vertical radii at the current latitude (heading is therefore the
  true heading at the point). TRUTH speed is the horizontal speed.

Sensor models (defaults; every drawn value is written to the sidecar JSON)
--------------------------------------------------------------------------
Sensor-frame readings are  v_sensor = M^T v_body, with M the mounting (v_body = M v_sensor,
M = Rz(yaw) Ry(pitch) Rx(roll) for ``--mount R,P,Y``).
* Accelerometer (``--sensor-hz``): specific force f = R_bn (a_n - g_n), g from the
  Somigliana normal gravity at the place (level at rest: (0, 0, -g)); a_n = 0 with
  ``--accel-dynamics off``. Bias N(0, 0.04) m/s^2 per axis, scale/cross-axis N(0, 0.4 %),
  white noise 150 ug/sqrt(Hz), engine vibration (25 Hz + 0.8 Hz per m/s, 0.03-0.08 m/s^2,
  aliased as an unfiltered MEMS sensor does), road vibration 0.004 m/s^2 per m/s (z x2),
  quantised to 0.0012 m/s^2.
* Gyroscope: body rate from the Euler-angle rates plus the Earth's rate; bias N(0, 0.25
  deg/s) per axis, a warm-up drift of N(0, 0.08) deg/s with a 600 s time constant, a
  Gauss-Markov bias wander (0.02 deg/s, 400 s), scale error N(0, 1 %) and cross-axis
  N(0, 0.3 %), white noise 0.012 deg/s/sqrt(Hz), quantised to 0.0076 deg/s (16 bit,
  +-250 deg/s). ``--gyro-flip`` negates the whole reading (an opposite sign convention).
* Magnetometer: the place's field (``--field-ut N,E,D``) rotated into the body frame, plus
  vehicle-induced fields: three switched loads (0.3-1.2 uT each, on for about 90 s, off
  for about 240 s), a wheel-rim ripple (0.25 uT at the wheel's rotation rate) and a slow
  thermal wander (0.3 uT, 300 s); external transients (passing trucks, bridges, rails:
  1-6 uT bumps of 0.5-2 s, one a minute in town and on arterials, one per 200 s on
  motorway and rural roads, only while moving). Then soft
  and hard iron in the magnetometer frame (m = W b + h; defaults h = (-6, 4, -3) uT, W
  diagonal (1.03, 0.97, 1.00), cross terms (0.02, -0.01, 0.015)), white noise 0.2 uT,
  quantised to 0.1 uT. ``--loose-compass``: the magnetometer sits in a hand-held device
  whose yaw relative to the car wanders (Ornstein-Uhlenbeck, 20 deg, 40 s, plus re-grips of
  N(0, 40 deg) about every 2 min, turned over 1 s, and a 1 deg tremor) with 5 deg of
  roll/pitch wander; the other sensors stay in the box.
* Speed (SPD, ``--spd-hz``, default the sensor rate): an ABS wheel-tick odometer: a tone
  ring of 48 teeth (tooth spacing errors N(0, 0.5 %)) on a wheel whose true circumference
  differs from the nominal 1.94 m, so the reported speed has a scale error (default
  ``--spd-scale 1.015``); speed = 4 teeth / time over the last 4 teeth, 0 when no tooth for
  0.5 s, quantised to 0.05 km/h.
* GNSS (``--gnss-hz`` 1..10): epochs on the UTC grid; first fix 6-10 s after power-on.
  HDOP per leg (town 1.5, arterial 1.15, rural 0.95, motorway 0.85) times a slow wander
  (15 %, 120 s), clipped to 0.6..4. Horizontal error per axis: Gauss-Markov 1.0 m x HDOP,
  45 s, plus white 0.3 m; vertical 2x. Multipath jumps (one per 150 s in town, per 400 s
  arterial, per 1200 s rural, per 2000 s motorway) of 8-35 m in a random direction for
  2-12 s, decaying. Velocity error 0.08 m/s per axis; course empty below 0.5 m/s. FIX hacc
  is the receiver's own per-axis 1 sigma (1.04 m x HDOP, blind to multipath). NMEA: RMC
  then GGA per epoch, both at the epoch's T (plus ``--fix-delay-s``); in outages the
  receiver writes void RMC/GGA (``--outage-nmea void``) or nothing (``silent``).
* Outages (``--outages N --outage-s L``): N windows of L s of epochs removed, spread over
  the drive (one per equal slot), each after at least 60 s of fixes, where the car drives
  at least 150 m. Printed to stderr and written to the sidecar.
* Clock: the logger clock T starts at ``--t0`` (default 12 s) when the receiver is
  powered on, at UTC ``--date``/``--utc`` (default 2025-03-14 02:10:00.37). Sensors are
  sampled on their own phases of the logger clock.

Default place: Christchurch, New Zealand (43.532 S, 172.636 E, 30 m ellipsoidal, driving
on the left), field N, E, D = (19.0, 8.7, -53.3) uT (the published WMM2025 value for the
place, rounded: declination +24.6 deg, inclination -68.6 deg). ``--place lisbon``
(38.72 N, 9.14 W, right-hand traffic, (26.7, -0.5, 35.0) uT) or ``--start LAT,LON,H
--field-ut N,E,D`` for elsewhere.

Sidecar: ``OUT.json`` (or ``--sidecar``) holds every setting, every drawn error value, the
outage windows, the crate's ``--mount`` string for the mounting and summary statistics.
"""

from __future__ import annotations

import argparse
import datetime as dt
import json
import math
import sys

import numpy as np

# ----------------------------------------------------------------------------- constants
WGS84_A = 6378137.0
WGS84_F = 1.0 / 298.257223563
WGS84_E2 = WGS84_F * (2.0 - WGS84_F)
OMEGA_EARTH_RAD_S = 7.292115e-5
KNOT_MPS = 1852.0 / 3600.0

PLACES = {
    "christchurch": dict(lat=-43.532, lon=172.636, h=30.0, field=(19.0, 8.7, -53.3),
                         side="left", geoid=11.0),
    "lisbon": dict(lat=38.72, lon=-9.14, h=80.0, field=(26.7, -0.5, 35.0),
                   side="right", geoid=55.0),
}

# Stream ids: one independent random stream per purpose.
STREAMS = {
    "road": 1, "driver": 2, "grade": 3, "acc": 10, "gyr": 11, "mag": 12, "magenv": 13,
    "loose": 14, "spd": 15, "gnss": 20, "outage": 21,
}

LEG_KINDS = ["town", "arterial", "motorway", "rural"]
LEG = {
    "town": dict(dur=(150, 300), v_avg=7.5, vlim=13.9, alat=2.2, grade=0.02, fall=0.025,
                 hdop=1.5, mp_rate=1 / 150, ext_rate=1 / 60),
    "arterial": dict(dur=(90, 200), v_avg=12.0, vlim=(16.7, 19.4), alat=2.5, grade=0.03,
                     fall=0.02, hdop=1.15, mp_rate=1 / 400, ext_rate=1 / 60),
    "motorway": dict(dur=(200, 420), v_avg=27.0, vlim=(27.8, 30.6), alat=2.0, grade=0.04,
                     fall=0.02, hdop=0.85, mp_rate=1 / 2000, ext_rate=1 / 200),
    "rural": dict(dur=(180, 360), v_avg=19.0, vlim=(22.2, 27.8), alat=3.0, grade=0.09,
                  fall=0.02, hdop=0.95, mp_rate=1 / 1200, ext_rate=1 / 200),
}
CYCLE = ["town", "arterial", "motorway", "rural", "arterial"]
DS_M = 0.5          # road sampling step, m (horizontal arc length)
PARK_S = 25.0       # parked at the start, s


def rng_for(seed: int, name: str) -> np.random.Generator:
    return np.random.default_rng([seed, STREAMS[name]])


def die(msg: str) -> None:
    print(f"gen_drive: {msg}", file=sys.stderr)
    sys.exit(2)


# ----------------------------------------------------------------------------- geometry
def radii_m(lat_rad):
    s2 = np.sin(lat_rad) ** 2
    w = np.sqrt(1.0 - WGS84_E2 * s2)
    return WGS84_A * (1.0 - WGS84_E2) / w ** 3, WGS84_A / w   # meridian, prime vertical


def normal_gravity(lat_deg: float, h_m: float) -> float:
    s2 = math.sin(math.radians(lat_deg)) ** 2
    g0 = 9.7803253359 * (1.0 + 0.00193185265241 * s2) / math.sqrt(1.0 - WGS84_E2 * s2)
    return g0 - 3.086e-6 * h_m


def rot_x(a):
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([o, z, z], -1), np.stack([z, c, -s], -1),
                     np.stack([z, s, c], -1)], -2)


def rot_y(a):
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([c, z, s], -1), np.stack([z, o, z], -1),
                     np.stack([-s, z, c], -1)], -2)


def rot_z(a):
    c, s = np.cos(a), np.sin(a)
    o, z = np.ones_like(a), np.zeros_like(a)
    return np.stack([np.stack([c, -s, z], -1), np.stack([s, c, z], -1),
                     np.stack([z, z, o], -1)], -2)


def body_to_ned(yaw, pitch, roll):
    """R_nb (body -> north/east/down), aerospace z-y-x."""
    return rot_z(yaw) @ rot_y(pitch) @ rot_x(roll)


def unit(bearing_rad):
    """East/north unit vector of a bearing (clockwise from north)."""
    return np.array([math.sin(bearing_rad), math.cos(bearing_rad)])


# ----------------------------------------------------------------------------- the road
class Road:
    """Waypoints (east, north) with the leg kind, stops and slow points at each."""

    def __init__(self):
        self.pts: list[np.ndarray] = []
        self.kind: list[int] = []
        self.stop_s: list[float] = []     # dwell at this waypoint, 0 = none
        self.legs: list[dict] = []

    def add(self, p, kind, stop=0.0):
        p = np.asarray(p, dtype=float)
        if self.pts and np.hypot(*(p - self.pts[-1])) < 1.0:
            if stop > 0:
                self.stop_s[-1] = max(self.stop_s[-1], stop)
            return
        self.pts.append(p)
        self.kind.append(LEG_KINDS.index(kind))
        self.stop_s.append(stop)

    @property
    def pos(self):
        return self.pts[-1]

    def heading(self):
        d = self.pts[-1] - self.pts[-2]
        return math.atan2(d[0], d[1])

    def arc(self, turn_rad, radius_m, kind, step_deg=15.0, stop=0.0):
        """Waypoints along a circular turn from the current point and heading."""
        h = self.heading()
        side = 1.0 if turn_rad > 0 else -1.0
        c = self.pos + radius_m * unit(h + side * math.pi / 2)
        b0 = h - side * math.pi / 2
        n = max(2, int(math.ceil(abs(math.degrees(turn_rad)) / step_deg)))
        if stop > 0:
            self.stop_s[-1] = max(self.stop_s[-1], stop)
        for k in range(1, n + 1):
            b = b0 + turn_rad * k / n
            self.add(c + radius_m * unit(b), kind)

    def straight(self, length_m, kind, piece_m=60.0, stop=0.0):
        h = self.heading()
        n = max(1, int(math.ceil(length_m / piece_m)))
        p0 = self.pos.copy()
        for k in range(1, n + 1):
            self.add(p0 + length_m * k / n * unit(h), kind,
                     stop=stop if k == n else 0.0)

    def roundabout(self, exit_turn_rad, radius_m, traffic_side, kind, stop=0.0):
        """Enter, circulate (clockwise when driving on the left), leave."""
        h = self.heading()
        sig = 1.0 if traffic_side == "left" else -1.0   # +1: bearing increasing
        approach = 12.0
        self.straight(approach, kind, stop=stop)
        c = self.pos + (radius_m + 4.0) * unit(h)
        b_in = h + math.pi
        b_out = h + exit_turn_rad
        arc = (sig * (b_out - b_in)) % (2 * math.pi)
        if arc < math.radians(60):
            arc += 2 * math.pi
        start = b_in + sig * math.radians(25)
        end = b_in + sig * (arc - math.radians(25))
        n = max(2, int(math.ceil(abs(end - start) / math.radians(30))))
        for k in range(n + 1):
            b = start + (end - start) * k / n
            self.add(c + radius_m * unit(b), kind)
        self.add(c + (radius_m + 4.0) * unit(b_out), kind)
        self.add(c + (radius_m + 4.0 + approach) * unit(b_out), kind)


def build_road(rng, minutes, side):
    road = Road()
    road.add((0.0, 0.0), "town")
    h0 = rng.uniform(0, 2 * math.pi)
    road.add(5.0 * unit(h0), "town")
    road.add(15.0 * unit(h0), "town")
    need_s = 1.25 * minutes * 60.0 + 120.0
    planned = 0.0
    i = 0
    while planned < need_s:
        kind = CYCLE[i % len(CYCLE)]
        i += 1
        p = LEG[kind]
        dur = rng.uniform(*p["dur"])
        dist = dur * p["v_avg"]
        start_n = len(road.pts)
        if kind == "town":
            town_leg(road, rng, dist, side)
        elif kind == "arterial":
            arterial_leg(road, rng, dist, side)
        elif kind == "motorway":
            motorway_leg(road, rng, dist)
        else:
            rural_leg(road, rng, dist)
        road.legs.append(dict(kind=kind, first_waypoint=start_n, planned_s=round(dur, 1)))
        planned += dur
    # a long straight run-out so that the profile never runs off the end
    road.straight(2000.0, "arterial")
    return road


def town_leg(road, rng, dist, side):
    grid = rng.uniform(0, math.pi / 2)
    h = road.heading()
    # snap onto the grid with a first corner
    k = round((h - grid) / (math.pi / 2))
    target = grid + k * math.pi / 2
    turn = (target - h + math.pi) % (2 * math.pi) - math.pi
    if abs(turn) > math.radians(3):
        road.arc(turn, rng.uniform(15, 30), "town")
    done = 0.0
    while done < dist:
        L = rng.uniform(70, 220)
        road.straight(L, "town", piece_m=40.0)
        done += L
        r = rng.random()
        stop = float(np.clip(rng.exponential(14.0), 3, 50)) if rng.random() < 0.45 else 0.0
        if r < 0.5:
            if stop:
                road.stop_s[-1] = stop
            continue
        if r < 0.85:
            turn = math.pi / 2 * (1 if rng.random() < 0.5 else -1)
            road.arc(turn, rng.uniform(8, 14), "town", stop=stop)
        else:
            exit_turn = rng.choice([-math.pi / 2, 0.0, math.pi / 2])
            road.roundabout(exit_turn, rng.uniform(12, 18), side, "town",
                            stop=stop * 0.3)
        done += 25.0


def arterial_leg(road, rng, dist, side):
    done = 0.0
    while done < dist:
        L = rng.uniform(150, 450)
        h = road.heading() + math.radians(np.clip(rng.normal(0, 15), -40, 40))
        p = road.pos + L * unit(h)
        signal = rng.random() < 0.3
        stop = float(rng.uniform(5, 40)) if signal and rng.random() < 0.5 else 0.0
        road.add(p, "arterial", stop=stop)
        done += L
        if signal and rng.random() < 0.3:
            road.straight(20.0, "arterial")
            road.arc(math.pi / 2 * (1 if rng.random() < 0.5 else -1), rng.uniform(15, 25),
                     "arterial")
            road.straight(30.0, "arterial")
        elif rng.random() < 0.1:
            road.straight(20.0, "arterial")
            road.roundabout(rng.choice([-math.pi / 2, 0.0, math.pi / 2]),
                            rng.uniform(14, 20), side, "arterial")


def motorway_leg(road, rng, dist):
    road.straight(40.0, "arterial")
    sign = 1 if rng.random() < 0.5 else -1
    road.arc(sign * 1.5 * math.pi, rng.uniform(45, 60), "arterial", step_deg=20)
    road.straight(250.0, "motorway", piece_m=80.0)
    done = 0.0
    while done < dist:
        L = rng.uniform(600, 1500)
        h = road.heading() + math.radians(rng.normal(0, 6))
        p0 = road.pos.copy()
        n = int(math.ceil(L / 150.0))
        for k in range(1, n + 1):
            road.add(p0 + L * k / n * unit(h), "motorway")
        done += L
    road.straight(200.0, "motorway", piece_m=100.0)
    road.arc(math.radians(60) * (1 if rng.random() < 0.5 else -1), rng.uniform(120, 180),
             "arterial", step_deg=10)
    road.straight(150.0, "arterial", piece_m=50.0, stop=float(rng.uniform(5, 30)))


def rural_leg(road, rng, dist):
    done = 0.0
    while done < dist:
        if rng.random() < 0.06:
            road.straight(40.0, "rural")
            road.arc(math.radians(150) * (1 if rng.random() < 0.5 else -1),
                     rng.uniform(18, 30), "rural")
            road.straight(60.0, "rural")
            done += 150
            continue
        L = rng.uniform(120, 450)
        h = road.heading() + math.radians(np.clip(rng.normal(0, 28), -80, 80))
        road.add(road.pos + L * unit(h), "rural")
        done += L


def catmull_rom(points, alpha=0.5, step_m=0.25):
    """Dense centripetal Catmull-Rom through points; returns (samples, index of each knot)."""
    P = np.asarray(points)
    P = np.vstack([2 * P[0] - P[1], P, 2 * P[-1] - P[-2]])
    out = []
    knot_at = []
    for i in range(1, len(P) - 2):
        p0, p1, p2, p3 = P[i - 1], P[i], P[i + 1], P[i + 2]
        t0 = 0.0
        t1 = t0 + np.linalg.norm(p1 - p0) ** alpha
        t2 = t1 + np.linalg.norm(p2 - p1) ** alpha
        t3 = t2 + np.linalg.norm(p3 - p2) ** alpha
        n = max(2, int(math.ceil(np.linalg.norm(p2 - p1) / step_m)))
        t = np.linspace(t1, t2, n, endpoint=False)[:, None]
        a1 = (t1 - t) / (t1 - t0) * p0 + (t - t0) / (t1 - t0) * p1
        a2 = (t2 - t) / (t2 - t1) * p1 + (t - t1) / (t2 - t1) * p2
        a3 = (t3 - t) / (t3 - t2) * p2 + (t - t2) / (t3 - t2) * p3
        b1 = (t2 - t) / (t2 - t0) * a1 + (t - t0) / (t2 - t0) * a2
        b2 = (t3 - t) / (t3 - t1) * a2 + (t - t1) / (t3 - t1) * a3
        c = (t2 - t) / (t2 - t1) * b1 + (t - t1) / (t2 - t1) * b2
        knot_at.append(sum(len(o) for o in out))
        out.append(c)
    knot_at.append(sum(len(o) for o in out))
    out.append(P[-2][None, :])
    return np.vstack(out), np.array(knot_at)


def gaussian_smooth(x, sigma_samples):
    r = int(math.ceil(4 * sigma_samples))
    k = np.exp(-0.5 * (np.arange(-r, r + 1) / sigma_samples) ** 2)
    k /= k.sum()
    xp = np.concatenate([np.full(r, x[0]), x, np.full(r, x[-1])])
    return np.convolve(xp, k, mode="valid")


def road_profile(road, rng_grade, side):
    dense, knots = catmull_rom(road.pts)
    seg = np.hypot(*np.diff(dense, axis=0).T)
    s_dense = np.concatenate([[0.0], np.cumsum(seg)])
    s_knot = s_dense[knots]
    s = np.arange(0.0, s_dense[-1], DS_M)
    e = np.interp(s, s_dense, dense[:, 0])
    n = np.interp(s, s_dense, dense[:, 1])
    psi_mid = np.unwrap(np.arctan2(np.diff(e), np.diff(n)))
    kappa_raw = np.diff(psi_mid) / DS_M
    kappa_raw = np.concatenate([[0.0], kappa_raw, [0.0]])
    kappa = gaussian_smooth(kappa_raw, 2.5 / DS_M)
    psi = psi_mid[0] + np.concatenate([[0.0], np.cumsum(0.5 * (kappa[1:] + kappa[:-1]) * DS_M)])
    # leg kind along s
    kind_knot = np.array(road.kind)
    kind = kind_knot[np.clip(np.searchsorted(s_knot, s, side="right") - 1, 0,
                             len(kind_knot) - 1)]
    # grade
    env = np.array([LEG[LEG_KINDS[k]]["grade"] for k in kind])
    env = gaussian_smooth(env, 150.0 / DS_M)
    env *= np.clip((s - 60.0) / 200.0, 0.0, 1.0)      # level car park at the start
    wav = rng_grade.uniform(800.0, 3000.0, 3)
    ph = rng_grade.uniform(0, 2 * math.pi, 3)
    amp = rng_grade.uniform(0.5, 1.0, 3)
    u = sum(a * np.sin(2 * math.pi * s / w + p) for a, w, p in zip(amp, wav, ph)) / amp.sum()
    grade = env * u / max(1e-9, np.max(np.abs(u)))
    # cross-fall / superelevation (roll of the road surface), radians
    fall = np.array([LEG[LEG_KINDS[k]]["fall"] for k in kind])
    near = -1.0 if side == "left" else 1.0        # near-side edge down
    road_roll = near * fall
    vdes = np.array([LEG[LEG_KINDS[k]]["vlim"] if np.isscalar(LEG[LEG_KINDS[k]]["vlim"])
                     else LEG[LEG_KINDS[k]]["vlim"][1] for k in kind], dtype=float)
    need = np.clip(0.6 * vdes ** 2 * kappa / 9.81, -0.06, 0.06)
    mw = kind == LEG_KINDS.index("motorway")
    road_roll = np.where(mw & (np.abs(need) > fall), need, road_roll)
    road_roll = gaussian_smooth(road_roll, 15.0 / DS_M)
    road_roll *= np.clip((s - 30.0) / 30.0, 0.0, 1.0)
    road_roll = np.arctan(road_roll)
    stops = [(float(s_knot[i]), float(d)) for i, d in enumerate(road.stop_s) if d > 0
             and i < len(s_knot)]
    return dict(s=s, kappa=kappa, psi=psi, kind=kind, grade=grade, road_roll=road_roll,
                stops=stops, s_knot=s_knot)


def speed_profile(prof, rng_drv):
    kind = prof["kind"]
    factor = rng_drv.uniform(0.93, 1.04)
    vl = np.empty(len(LEG_KINDS))
    for i, k in enumerate(LEG_KINDS):
        v = LEG[k]["vlim"]
        vl[i] = v if np.isscalar(v) else rng_drv.uniform(*v)
    alat = np.array([LEG[k]["alat"] for k in LEG_KINDS])[kind]
    vmax = vl[kind] * factor
    vmax = np.minimum(vmax, np.sqrt(alat / np.maximum(np.abs(prof["kappa"]), 1e-6)))
    vmax = np.maximum(vmax, 2.0)
    v = vmax.copy()
    b = 1.8
    for i in range(len(v) - 2, -1, -1):
        lim = math.sqrt(v[i + 1] ** 2 + 2 * b * DS_M)
        if v[i] > lim:
            v[i] = lim
    return v, dict(driver_factor=factor, leg_speed_mps={k: float(vl[i]) for i, k in
                                                       enumerate(LEG_KINDS)})


def drive(prof, vprof, rng_drv, duration_s, dt_s):
    """Driver model in time: returns t, s (horizontal), v (along road), a (along road)."""
    a_drv = rng_drv.uniform(1.6, 2.4)
    stops = list(prof["stops"])
    grade = prof["grade"]
    n_s = len(vprof)
    vp = vprof.tolist()
    cosg = np.cos(np.arctan(grade)).tolist()
    smax = (n_s - 1) * DS_M
    n = int(round(duration_s / dt_s)) + 1
    ts = np.arange(n) * dt_s
    S = np.zeros(n)
    V = np.zeros(n)
    A = np.zeros(n)
    s = v = a = 0.0
    dwell = PARK_S
    j = 0
    stops_done = 0
    for k in range(n):
        S[k], V[k], A[k] = s, v, a
        if dwell > 0:
            dwell -= dt_s
            continue
        i0 = min(n_s - 1, int(s / DS_M))
        i = min(n_s - 1, int((s + 3.0 + 1.2 * v) / DS_M))
        v_cmd = min(vp[i0:i + 1])
        while j < len(stops) and stops[j][0] < s - 30.0:
            j += 1          # a stop passed without stopping (should not happen)
        if j < len(stops):
            d = stops[j][0] - s
            v_cmd = min(v_cmd, math.sqrt(2 * 1.5 * max(d, 0.0)))
            if d < 2.0 and v < 0.03:
                v = a = 0.0
                dwell = stops[j][1]
                j += 1
                stops_done += 1
                continue
        if s > smax - 50:
            v_cmd = 0.0
        a_max = min(a_drv, 45.0 / max(v, 1.0))
        a_cmd = min(max((v_cmd - v) / 1.2, -3.5), a_max)
        da = a_cmd - a
        a += min(max(da, -6.0 * dt_s), 2.5 * dt_s) if a_cmd < 0 or a < 0 else \
            min(max(da, -2.5 * dt_s), 2.5 * dt_s)
        v += a * dt_s
        if v <= 0.0:
            v = 0.0
            a = max(a, 0.0)
        s += v * cosg[min(n_s - 1, int(s / DS_M))] * dt_s
    return ts, S, V, A, dict(a_driver=a_drv, stops_made=stops_done)


def first_order_lag(x, dt_s, tau_s):
    y = np.empty_like(x)
    al = dt_s / (tau_s + dt_s)
    acc = x[0]
    for i, xi in enumerate(x.tolist()):
        acc += al * (xi - acc)
        y[i] = acc
    return y


def ou_process(rng, n, dt_s, sigma, tau_s, shape=()):
    """Stationary Ornstein-Uhlenbeck samples, exact discretisation."""
    a = math.exp(-dt_s / tau_s)
    q = sigma * math.sqrt(1 - a * a)
    w = rng.normal(0, 1, (n,) + shape)
    x = np.empty((n,) + shape)
    x[0] = sigma * w[0]
    for i in range(1, n):
        x[i] = a * x[i - 1] + q * w[i]
    return x


# ----------------------------------------------------------------------------- formatting
def fnum(x, nd):
    s = "%.*f" % (nd, x)
    if "." in s:
        s = s.rstrip("0").rstrip(".")
    if s in ("-0", ""):
        s = "0"
    return s


def nmea_checksum(body: str) -> str:
    c = 0
    for ch in body.encode("ascii"):
        c ^= ch
    return "%02X" % c


def nmea(body: str) -> str:
    return "$" + body + "*" + nmea_checksum(body)


def nmea_lat(lat):
    h = "N" if lat >= 0 else "S"
    a = abs(lat)
    d = int(a)
    m = (a - d) * 60.0
    if round(m, 5) >= 60.0:
        d, m = d + 1, 0.0
    return "%02d%08.5f" % (d, m), h


def nmea_lon(lon):
    h = "E" if lon >= 0 else "W"
    a = abs(lon)
    d = int(a)
    m = (a - d) * 60.0
    if round(m, 5) >= 60.0:
        d, m = d + 1, 0.0
    return "%03d%08.5f" % (d, m), h


# ----------------------------------------------------------------------------- options
def parse_vec(s, n, what):
    try:
        v = [float(x) for x in s.split(",")]
    except ValueError:
        die(f"{what}: not numbers: {s!r}")
    if len(v) != n or not all(math.isfinite(x) for x in v):
        die(f"{what}: want {n} comma-separated finite numbers, got {s!r}")
    return v


PHONE_MOUNTS = {
    # rows: body x, y, z as signed sensor axes (v_body = M v_sensor)
    # flat on the console, screen up, top of the phone forward
    "phone-flat": np.array([[0, 1, 0], [1, 0, 0], [0, 0, -1]], float),
    # upright in portrait on the dashboard, screen to the driver
    "phone-portrait": np.array([[0, 0, -1], [1, 0, 0], [0, -1, 0]], float),
    # upright in landscape, screen to the driver, top of the phone to the left
    "phone-landscape": np.array([[0, 0, -1], [0, -1, 0], [-1, 0, 0]], float),
}


def mount_matrix(spec):
    if spec in (None, "", "none", "identity"):
        return np.eye(3), "identity"
    if spec in PHONE_MOUNTS:
        m = PHONE_MOUNTS[spec]
        names = "xyz"
        parts = []
        for bi in range(3):
            j = int(np.argmax(np.abs(m[bi])))
            parts.append(f"{names[bi]}={'-' if m[bi, j] < 0 else ''}{names[j]}")
        return m, ",".join(parts)
    r, p, y = parse_vec(spec, 3, "--mount")
    m = body_to_ned(np.array(math.radians(y)), np.array(math.radians(p)),
                    np.array(math.radians(r)))
    return np.asarray(m), f"rpy={fnum(r, 6)},{fnum(p, 6)},{fnum(y, 6)}"


def parse_args(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                 formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--minutes", type=float, default=20.0)
    ap.add_argument("--seed", type=int, default=1)
    ap.add_argument("--sensor-hz", type=float, default=50.0)
    ap.add_argument("--spd-hz", type=float, default=None,
                    help="speed sensor rate (default: --sensor-hz)")
    ap.add_argument("--gnss-hz", type=float, default=1.0)
    ap.add_argument("--gnss", choices=["nmea", "fix"], default="nmea")
    ap.add_argument("--fix-delay-s", type=float, default=0.0,
                    help="write each fix (FIX line, or RMC+GGA) this long after its epoch")
    ap.add_argument("--outages", type=int, default=0)
    ap.add_argument("--outage-s", type=float, default=60.0)
    ap.add_argument("--outage-nmea", choices=["void", "silent"], default="void")
    ap.add_argument("--sensors", default="mag,acc,gyr,spd",
                    help="comma list of mag,acc,gyr,spd to write, or none (GNSS only)")
    ap.add_argument("--hard-iron", default="-6,4,-3", help="uT, magnetometer frame")
    ap.add_argument("--soft-iron", default="1.03,0.97,1.0,0.02,-0.01,0.015",
                    help="sxx,syy,szz,sxy,sxz,syz (symmetric matrix W, m = W b + h)")
    ap.add_argument("--loose-compass", action="store_true")
    ap.add_argument("--mount", default=None,
                    help="ROLL,PITCH,YAW degrees or phone-flat|phone-portrait|phone-landscape")
    ap.add_argument("--gyro-flip", action="store_true",
                    help="gyro sign convention opposite to the accelerometer's")
    ap.add_argument("--accel-dynamics", choices=["on", "off"], default="on")
    ap.add_argument("--place", choices=sorted(PLACES), default="christchurch")
    ap.add_argument("--start", default=None, help="LAT,LON,H (needs --field-ut)")
    ap.add_argument("--field-ut", default=None, help="N,E,D uT")
    ap.add_argument("--drive-side", choices=["left", "right"], default=None)
    ap.add_argument("--date", default="2025-03-14")
    ap.add_argument("--utc", default="02:10:00.37")
    ap.add_argument("--t0", type=float, default=12.0, help="logger clock at power-on, s")
    ap.add_argument("--spd-scale", type=float, default=1.015)
    ap.add_argument("--gnss-sigma-m", type=float, default=1.0,
                    help="correlated per-axis error at HDOP 1, m")
    ap.add_argument("--multipath", choices=["on", "off"], default="on")
    ap.add_argument("--mag-disturbance", choices=["on", "off"], default="on")
    ap.add_argument("--out", default="-")
    ap.add_argument("--sidecar", default=None)
    a = ap.parse_args(argv)
    if not 1.0 <= a.gnss_hz <= 10.0:
        die("--gnss-hz: want 1..10 Hz")
    if not 1.0 <= a.sensor_hz <= 400.0:
        die("--sensor-hz: want 1..400")
    if not 0.5 <= a.minutes <= 240.0:
        die("--minutes: want 0.5..240")
    if not 0.0 <= a.fix_delay_s <= 5.0:
        die("--fix-delay-s: want 0..5 s")
    if a.outages < 0 or not 1.0 <= a.outage_s <= 1800.0:
        die("--outages N --outage-s L: N >= 0, L in 1..1800 s")
    sens = [x.strip() for x in a.sensors.split(",") if x.strip() and x.strip() != "none"]
    bad = [x for x in sens if x not in ("mag", "acc", "gyr", "spd")]
    if bad:
        die(f"--sensors: unknown {bad} (want a list of mag,acc,gyr,spd)")
    a.sensor_set = set(sens)
    return a


# ----------------------------------------------------------------------------- main model
def main(argv=None):
    a = parse_args(argv)
    seed = a.seed
    if a.start:
        lat0, lon0, h0 = parse_vec(a.start, 3, "--start")
        if not a.field_ut:
            die("--start needs --field-ut N,E,D for the place")
        side = a.drive_side or "right"
        geoid = 0.0
        place = "custom"
    else:
        pl = PLACES[a.place]
        lat0, lon0, h0 = pl["lat"], pl["lon"], pl["h"]
        side = a.drive_side or pl["side"]
        geoid = pl["geoid"]
        place = a.place
    if a.field_ut:
        field_ned = np.array(parse_vec(a.field_ut, 3, "--field-ut"), float)
    else:
        field_ned = np.array(PLACES[a.place]["field"], float)
    hard = np.array(parse_vec(a.hard_iron, 3, "--hard-iron"))
    si = parse_vec(a.soft_iron, 6, "--soft-iron")
    W = np.array([[si[0], si[3], si[4]], [si[3], si[1], si[5]], [si[4], si[5], si[2]]])
    M, mount_str = mount_matrix(a.mount)
    gsign = -1.0 if a.gyro_flip else 1.0
    try:
        utc0 = dt.datetime.fromisoformat(f"{a.date}T{a.utc}+00:00")
    except ValueError:
        die("--date YYYY-MM-DD --utc HH:MM:SS[.fff]")
    g = normal_gravity(lat0, h0)
    duration = a.minutes * 60.0
    base_dt = min(0.01, 0.5 / a.sensor_hz)

    # --- trajectory
    road = build_road(rng_for(seed, "road"), a.minutes, side)
    prof = road_profile(road, rng_for(seed, "grade"), side)
    vprof, drv_info = speed_profile(prof, rng_for(seed, "driver"))
    t, S, V, A, drv2 = drive(prof, vprof, rng_for(seed, "driver"), duration + 2.0, base_dt)
    drv_info.update(drv2)
    sg = prof["s"]
    psi = np.interp(S, sg, prof["psi"])
    kap = np.interp(S, sg, prof["kappa"])
    grade = np.interp(S, sg, prof["grade"])
    rroll = np.interp(S, sg, prof["road_roll"])
    kind = prof["kind"][np.clip((S / DS_M).astype(int), 0, len(sg) - 1)]
    gam = np.arctan(grade)
    VH = V * np.cos(gam)
    a_lat = VH ** 2 * kap
    pitch = gam + first_order_lag(np.radians(0.25) * A, base_dt, 0.3)
    roll = rroll + first_order_lag(-np.radians(0.5) * a_lat, base_dt, 0.3)
    # position: two passes for the latitude-dependent radii
    h = h0 + np.concatenate([[0.0], np.cumsum(0.5 * (VH[1:] * grade[1:] + VH[:-1] * grade[:-1])
                                              * base_dt)])
    lat_r = np.full_like(t, math.radians(lat0))
    for _ in range(2):
        Mr, Nr = radii_m(lat_r)
        dlat = VH * np.cos(psi) / (Mr + h)
        dlon = VH * np.sin(psi) / ((Nr + h) * np.cos(lat_r))
        lat_new = math.radians(lat0) + np.concatenate(
            [[0.0], np.cumsum(0.5 * (dlat[1:] + dlat[:-1]) * base_dt)])
        lat_r = lat_new
    lon_r = math.radians(lon0) + np.concatenate(
        [[0.0], np.cumsum(0.5 * (dlon[1:] + dlon[:-1]) * base_dt)])
    lat_d, lon_d = np.degrees(lat_r), np.degrees(lon_r)
    lon_d = (lon_d + 180.0) % 360.0 - 180.0
    # kinematics in NED
    vn = np.stack([VH * np.cos(psi), VH * np.sin(psi), -VH * grade], -1)
    if a.accel_dynamics == "on":
        an = np.gradient(vn, base_dt, axis=0)
    else:
        an = np.zeros_like(vn)
    psid = np.gradient(psi, base_dt)
    thd = np.gradient(pitch, base_dt)
    phd = np.gradient(roll, base_dt)
    sth, cth = np.sin(pitch), np.cos(pitch)
    sph, cph = np.sin(roll), np.cos(roll)
    w_body = np.stack([phd - psid * sth, thd * cph + psid * sph * cth,
                       -thd * sph + psid * cph * cth], -1)
    D_road = np.concatenate([[0.0], np.cumsum(0.5 * (V[1:] + V[:-1]) * base_dt)])

    def at(times, arr):
        if arr.ndim == 1:
            return np.interp(times, t, arr)
        return np.stack([np.interp(times, t, arr[:, i]) for i in range(arr.shape[1])], -1)

    T0 = a.t0
    records = []   # (T, order, line)

    # --- sensor sample times (own phases on the logger clock)
    def sample_times(hz, phase_s):
        n = int(math.floor((duration - phase_s) * hz)) + 1
        return phase_s + np.arange(n) / hz

    rate_spd = a.spd_hz or a.sensor_hz

    def env_rate(times, key):
        kk = kind[np.clip(np.searchsorted(t, times), 0, len(t) - 1)]
        return np.array([LEG[LEG_KINDS[k]][key] for k in range(len(LEG_KINDS))])[kk]

    # accelerometer
    info = {}
    r = rng_for(seed, "acc")
    ba = r.normal(0, 0.04, 3)
    Sa = np.eye(3) + r.normal(0, 0.004, (3, 3))
    vib_amp = r.uniform(0.03, 0.08)
    r.uniform(0, 2 * math.pi, 3)   # drawn and unused: keeps the stream of later draws
    vib_dir = r.normal(0, 1, 3)
    vib_dir /= np.linalg.norm(vib_dir)
    ta = sample_times(a.sensor_hz, 0.003)
    R_nb = body_to_ned(at(ta, psi), at(ta, pitch), at(ta, roll))
    fn = at(ta, an) - np.array([0.0, 0.0, g])
    fb = np.einsum("nji,nj->ni", R_nb, fn)
    vv = at(ta, V)
    f_eng = 25.0 + 0.8 * vv
    phase_eng = 2 * math.pi * np.cumsum(f_eng) / a.sensor_hz
    vib = vib_amp * np.sin(phase_eng)[:, None] * vib_dir[None, :]
    road_vib = r.normal(0, 1, (len(ta), 3)) * (0.004 * vv)[:, None] * np.array([1, 1, 2])
    white = r.normal(0, 150e-6 * 9.80665 * math.sqrt(a.sensor_hz / 2), (len(ta), 3))
    fs = (fb @ M) @ Sa.T + ba + vib + road_vib + white
    fs = np.round(fs / 0.0012) * 0.0012
    info["acc"] = dict(bias_mps2=ba.tolist(), scale_cross=Sa.tolist(),
                       engine_vibration_mps2=vib_amp)
    if "acc" in a.sensor_set:
        for ti, x in zip(ta.tolist(), fs.tolist()):
            records.append((T0 + ti, 2, f"ACC,{fnum(x[0], 4)},{fnum(x[1], 4)},{fnum(x[2], 4)}"))

    # gyroscope
    r = rng_for(seed, "gyr")
    bg0 = np.radians(r.normal(0, 0.25, 3))
    bg_warm = np.radians(r.normal(0, 0.08, 3))
    Sg = np.eye(3) + np.diag(r.normal(0, 0.01, 3))
    Sg += (r.normal(0, 0.003, (3, 3)) * (1 - np.eye(3)))
    tg = sample_times(a.sensor_hz, 0.007)
    slow_t = np.arange(0, duration + 2, 1.0)
    wander = ou_process(r, len(slow_t), 1.0, math.radians(0.02), 400.0, (3,))
    bias_t = bg0 + bg_warm * (1 - np.exp(-tg / 600.0))[:, None] + \
        np.stack([np.interp(tg, slow_t, wander[:, i]) for i in range(3)], -1)
    R_nb = body_to_ned(at(tg, psi), at(tg, pitch), at(tg, roll))
    latg = np.radians(at(tg, lat_d))
    w_ie = OMEGA_EARTH_RAD_S * np.stack([np.cos(latg), np.zeros_like(latg), -np.sin(latg)], -1)
    wb = at(tg, w_body) + np.einsum("nji,nj->ni", R_nb, w_ie)
    ws = (wb @ M) @ Sg.T + bias_t + \
        r.normal(0, math.radians(0.012) * math.sqrt(a.sensor_hz / 2), (len(tg), 3))
    q = math.radians(0.0076)
    ws = gsign * np.round(ws / q) * q
    info["gyr"] = dict(bias_rad_s=bg0.tolist(), warmup_rad_s=bg_warm.tolist(),
                       scale_cross=Sg.tolist(), sign=gsign)
    if "gyr" in a.sensor_set:
        for ti, x in zip(tg.tolist(), ws.tolist()):
            records.append((T0 + ti, 3, f"GYR,{fnum(x[0], 6)},{fnum(x[1], 6)},{fnum(x[2], 6)}"))

    # magnetometer
    r = rng_for(seed, "mag")
    re = rng_for(seed, "magenv")
    tm = sample_times(a.sensor_hz, 0.011)
    R_nb = body_to_ned(at(tm, psi), at(tm, pitch), at(tm, roll))
    Bn = np.broadcast_to(field_ned, (len(tm), 3)).copy()
    Bb_dist = np.zeros((len(tm), 3))
    mag_info = {}
    if a.mag_disturbance == "on":
        # external transients (navigation frame)
        rate = env_rate(tm, "ext_rate") * (at(tm, V) > 1.0)
        n_ev = re.poisson(float(np.sum(rate) / a.sensor_hz))
        cdf = np.cumsum(rate)
        ev_t = np.interp(re.uniform(0, cdf[-1], n_ev), cdf, tm) if n_ev else np.array([])
        for te in ev_t:
            w_s = re.uniform(0.5, 2.0)
            vec = re.normal(0, 1, 3)
            vec *= re.uniform(1.0, 6.0) / np.linalg.norm(vec)
            sl = slice(np.searchsorted(tm, te - 4 * w_s), np.searchsorted(tm, te + 4 * w_s))
            Bn[sl] += np.exp(-0.5 * ((tm[sl] - te) / w_s) ** 2)[:, None] * vec[None, :]
        # switched loads (body frame)
        loads = []
        for _ in range(3):
            vec = r.normal(0, 1, 3)
            vec *= r.uniform(0.3, 1.2) / np.linalg.norm(vec)
            state = np.zeros(len(tm))
            tt, on = r.uniform(0, 240), False
            while tt < duration:
                dur = r.exponential(90.0 if not on else 240.0)
                on = not on
                if on:
                    state[(tm >= tt) & (tm < tt + dur)] = 1.0
                tt += dur
            state = first_order_lag(state, 1.0 / a.sensor_hz, 0.2)
            Bb_dist += state[:, None] * vec[None, :]
            loads.append(vec.tolist())
        rim_dir = r.normal(0, 1, 3)
        rim_dir *= 0.25 / np.linalg.norm(rim_dir)
        rim = np.sin(2 * math.pi * at(tm, D_road) / 1.94 + r.uniform(0, 6.3))
        Bb_dist += rim[:, None] * rim_dir[None, :]
        therm = ou_process(r, len(slow_t), 1.0, 0.3, 300.0, (3,))
        Bb_dist += np.stack([np.interp(tm, slow_t, therm[:, i]) for i in range(3)], -1)
        mag_info = dict(external_events=int(n_ev), switched_loads_ut=loads)
    Bb = np.einsum("nji,nj->ni", R_nb, Bn) + Bb_dist
    Bs = Bb @ M                           # sensor (box) frame
    if a.loose_compass:
        rl = rng_for(seed, "loose")
        yaw = ou_process(rl, len(slow_t), 1.0, math.radians(20), 40.0)
        n_j = rl.poisson(duration / 120.0)
        for tj in rl.uniform(0, duration, n_j):
            jump = math.radians(rl.normal(0, 40))
            yaw += jump * np.clip(slow_t - tj, 0.0, 1.0)
        yaw_m = np.interp(tm, slow_t, yaw) + math.radians(1.0) * np.sin(
            2 * math.pi * 1.1 * tm + rl.uniform(0, 6.3))
        pr = ou_process(rl, len(slow_t), 1.0, math.radians(5), 20.0, (2,))
        R_dev = body_to_ned(yaw_m, np.interp(tm, slow_t, pr[:, 0]),
                            np.interp(tm, slow_t, pr[:, 1]))
        Bs = np.einsum("nji,nj->ni", R_dev, Bs)    # device frame
        mag_info["loose_yaw_deg_rms"] = float(np.degrees(np.sqrt(np.mean(yaw_m ** 2))))
    ms = Bs @ W.T + hard + r.normal(0, 0.2, (len(tm), 3))
    ms = np.round(ms / 0.1) * 0.1
    info["mag"] = dict(hard_iron_ut=hard.tolist(), soft_iron=W.tolist(), **mag_info)
    if "mag" in a.sensor_set:
        for ti, x in zip(tm.tolist(), ms.tolist()):
            records.append((T0 + ti, 1, f"MAG,{fnum(x[0], 2)},{fnum(x[1], 2)},{fnum(x[2], 2)}"))

    # speed: ABS tone ring
    r = rng_for(seed, "spd")
    teeth = 48
    tooth_err = r.normal(0, 0.005, teeth)
    d_true = 1.94 / teeth / a.spd_scale
    n_ticks = int(D_road[-1] / d_true) + 1
    kk = np.arange(1, n_ticks)
    x_tick = d_true * (kk + tooth_err[kk % teeth] - tooth_err[0])
    x_tick = x_tick[x_tick < D_road[-1]]
    Dm = D_road + 1e-9 * t
    t_tick = np.interp(x_tick, Dm, t)
    tsp = sample_times(rate_spd, 0.013)
    idx = np.searchsorted(t_tick, tsp, side="right") - 1
    spd = np.zeros(len(tsp))
    ok = idx >= 4
    tl = np.where(ok, t_tick[np.maximum(idx, 0)], 0.0)
    tf = np.where(ok, t_tick[np.maximum(idx - 4, 0)], 0.0)
    valid = ok & (tsp - tl < 0.5) & (tl - tf > 0)
    d_nom = 1.94 / teeth
    spd[valid] = 4 * d_nom / (tl[valid] - tf[valid])
    qs = 0.05 / 3.6
    spd = np.round(spd / qs) * qs
    info["spd"] = dict(scale=a.spd_scale, teeth=teeth, quant_mps=qs)
    if "spd" in a.sensor_set:
        for ti, x in zip(tsp.tolist(), spd.tolist()):
            records.append((T0 + ti, 0, f"SPD,{fnum(x, 3)}"))

    # --- GNSS
    r = rng_for(seed, "gnss")
    utc0_ms = int(round(utc0.timestamp() * 1000.0))
    ttff = r.uniform(6.0, 10.0)
    # epochs on the UTC grid: whole milliseconds, k / rate after each UTC second
    base_ms = utc0_ms // 1000 * 1000
    kk_ep = np.arange(int((duration + 12.0) * a.gnss_hz) + 1)
    ep_ms = base_ms + np.round(kk_ep * 1000.0 / a.gnss_hz).astype(np.int64)
    ep_ms = ep_ms[(ep_ms >= utc0_ms + int(ttff * 1000)) &
                  (ep_ms < utc0_ms + int(duration * 1000))]
    te = (ep_ms - utc0_ms) / 1000.0            # drive time of each epoch
    ne = len(te)
    slow_hd = ou_process(r, len(slow_t), 1.0, 0.15, 120.0)
    hd_base = env_rate(te, "hdop")
    hdop = np.clip(hd_base * (1.0 + np.interp(te, slow_t, slow_hd)), 0.6, 4.0)
    corr = ou_process(r, len(slow_t), 1.0, 1.0, 45.0, (3,))
    corr_e = np.stack([np.interp(te, slow_t, corr[:, i]) for i in range(3)], -1)
    err = corr_e * (a.gnss_sigma_m * hdop)[:, None] * np.array([1, 1, 2]) + \
        r.normal(0, 0.3, (ne, 3)) * np.array([1, 1, 2])
    mp_log = []
    if a.multipath == "on":
        rate = env_rate(te, "mp_rate")
        cdf = np.cumsum(rate) / a.gnss_hz
        n_mp = r.poisson(float(cdf[-1])) if ne else 0
        for tmp in np.interp(r.uniform(0, cdf[-1], n_mp), cdf, te) if n_mp else []:
            mag_m = r.uniform(8.0, 35.0)
            b = r.uniform(0, 2 * math.pi)
            dur = r.uniform(2.0, 12.0)
            sel = (te >= tmp) & (te < tmp + dur)
            decay = np.exp(-(te[sel] - tmp) / (0.6 * dur))
            err[sel, 0] += mag_m * math.sin(b) * decay
            err[sel, 1] += mag_m * math.cos(b) * decay
            mp_log.append(dict(t_logger_s=round(T0 + float(tmp), 3), size_m=round(mag_m, 1),
                               dur_s=round(dur, 1)))
    lat_e, lon_e, h_e = at(te, lat_d), at(te, lon_d), at(te, h)
    Mr, Nr = radii_m(np.radians(lat_e))
    fix_lat = lat_e + np.degrees(err[:, 1] / (Mr + h_e))
    fix_lon = lon_e + np.degrees(err[:, 0] / ((Nr + h_e) * np.cos(np.radians(lat_e))))
    fix_h = h_e - err[:, 2]
    vel = at(te, vn)[:, :2] + r.normal(0, 0.08, (ne, 2))
    gspd = np.hypot(vel[:, 0], vel[:, 1])
    gcrs = np.degrees(np.arctan2(vel[:, 1], vel[:, 0])) % 360.0
    hacc = np.round(1.04 * a.gnss_sigma_m * hdop, 2)
    sats = np.clip(np.round(4 + 9.5 / hdop), 5, 20).astype(int)

    # outages
    outages = place_outages(rng_for(seed, "outage"), a.outages, a.outage_s, te, D_road, t,
                            T0)
    in_out = np.zeros(ne, bool)
    for o in outages:
        in_out |= (te + T0 >= o["start_t_s"]) & (te + T0 < o["end_t_s"])

    for k in range(ne):
        T = T0 + te[k] + a.fix_delay_s
        utc = dt.datetime.fromtimestamp(ep_ms[k] / 1000.0, tz=dt.timezone.utc)
        if a.gnss == "fix":
            if in_out[k]:
                continue
            crs = "" if gspd[k] < 0.5 else fnum(round(gcrs[k], 1) % 360.0, 1)
            records.append((T, 4, "FIX,%s,%s,%s,%s,%s,%s,%s" % (
                utc.strftime("%Y-%m-%dT%H:%M:%S.") + "%03dZ" % (ep_ms[k] % 1000),
                fnum(fix_lat[k], 8), fnum(fix_lon[k], 8), fnum(fix_h[k], 2),
                fnum(hacc[k], 2), fnum(gspd[k], 3), crs)))
        else:
            cs = int(ep_ms[k] + 5) // 10          # centiseconds, rounded
            u10 = dt.datetime.fromtimestamp(cs / 100.0, tz=dt.timezone.utc)
            hms = u10.strftime("%H%M%S") + ".%02d" % (cs % 100)
            dmy = u10.strftime("%d%m%y")
            if in_out[k]:
                if a.outage_nmea == "void":
                    records.append((T, 4, "NMEA," + nmea(f"GPRMC,{hms},V,,,,,,,{dmy},,,N")))
                    records.append((T, 5, "NMEA," + nmea(f"GPGGA,{hms},,,,,0,00,99.99,,M,,M,,")))
                continue
            la, lah = nmea_lat(fix_lat[k])
            lo, loh = nmea_lon(fix_lon[k])
            kn = "%.2f" % (gspd[k] / KNOT_MPS)
            crs = "" if gspd[k] < 0.5 else "%.1f" % (round(gcrs[k], 1) % 360.0)
            records.append((T, 4, "NMEA," + nmea(
                f"GPRMC,{hms},A,{la},{lah},{lo},{loh},{kn},{crs},{dmy},,,A")))
            records.append((T, 5, "NMEA," + nmea(
                f"GPGGA,{hms},{la},{lah},{lo},{loh},1,{sats[k]:02d},{hdop[k]:.2f},"
                f"{fix_h[k] - geoid:.2f},M,{geoid:.1f},M,,")))

    # --- truth at 10 Hz
    tt = np.arange(0.0, duration + 1e-9, 0.1)
    tl_, to_, tp_, tv_ = at(tt, lat_d), at(tt, lon_d), at(tt, psi), at(tt, VH)
    for ti, la, lo, ps, vh in zip(tt.tolist(), tl_.tolist(), to_.tolist(), tp_.tolist(),
                                  tv_.tolist()):
        hd = round(math.degrees(ps) % 360.0, 4) % 360.0
        records.append((T0 + ti, 6, f"TRUTH,{fnum(la, 9)},{fnum(lo, 9)},{fnum(hd, 4)},"
                                    f"{fnum(vh, 3)}"))

    # --- write
    rec = [(round(T, 4), o, line) for T, o, line in records]
    rec.sort(key=lambda x: (x[0], x[1]))
    out = sys.stdout if a.out == "-" else open(a.out, "w", newline="\n")
    out.write(f"# deadreckon log: independent drive, tools/drives/gen_drive.py seed {seed}\n")
    out.write(f"# {a.minutes:g} min, sensors {','.join(sorted(a.sensor_set)) or 'none'} "
              f"at {a.sensor_hz:g} Hz, GNSS {a.gnss} at {a.gnss_hz:g} Hz\n")
    buf = []
    for T, _, line in rec:
        buf.append(f"{fnum(T, 4)},{line}\n")
        if len(buf) > 20000:
            out.write("".join(buf))
            buf = []
    out.write("".join(buf))
    if out is not sys.stdout:
        out.close()

    # --- sidecar and stderr
    dist = float(D_road[np.searchsorted(t, duration)])
    for o in outages:
        print(f"outage: T {o['start_t_s']:.3f}..{o['end_t_s']:.3f} s ({o['length_s']:g} s, "
              f"{o['distance_m']:.0f} m driven)", file=sys.stderr)
    side_path = a.sidecar or (a.out + ".json" if a.out != "-" else None)
    meta = dict(
        generator="tools/drives/gen_drive.py", seed=seed, argv=sys.argv[1:] if argv is None
        else argv, minutes=a.minutes, place=place, start_lat_deg=lat0, start_lon_deg=lon0,
        start_h_m=h0, drive_side=side, utc_start=utc0.isoformat().replace("+00:00", "Z"),
        t0_s=T0, gravity_mps2=g, field_ned_ut=field_ned.tolist(),
        declination_deg=math.degrees(math.atan2(field_ned[1], field_ned[0])),
        inclination_deg=math.degrees(math.atan2(field_ned[2], math.hypot(*field_ned[:2]))),
        sensors=sorted(a.sensor_set), sensor_hz=a.sensor_hz, spd_hz=rate_spd,
        gnss=a.gnss, gnss_hz=a.gnss_hz, fix_delay_s=a.fix_delay_s,
        mount=a.mount or "identity", crate_mount=mount_str, gyro_flip=a.gyro_flip,
        loose_compass=a.loose_compass, accel_dynamics=a.accel_dynamics,
        outages=outages, multipath_events=mp_log, errors=info, driver=drv_info,
        distance_m=round(dist, 1), max_speed_mps=round(float(V.max()), 2),
        legs=[dict(kind=l["kind"], planned_s=l["planned_s"]) for l in road.legs],
    )
    if side_path:
        with open(side_path, "w") as f:
            json.dump(meta, f, indent=1)
    print(f"drive: {dist / 1000:.2f} km in {a.minutes:g} min, {drv_info['stops_made']} stops, "
          f"max {V.max() * 3.6:.0f} km/h, {len(rec)} records", file=sys.stderr)


def place_outages(rng, n, length_s, te, D_road, t, T0):
    if n == 0:
        return []
    if len(te) == 0:
        die("--outages: the drive has no GNSS epochs")
    first = te[0]
    last = te[-1]
    span = last - 5.0 - first
    slot = span / n
    out = []
    prev_end = first
    for i in range(n):
        lo = max(first + i * slot, prev_end + 60.0)
        hi = first + (i + 1) * slot - length_s
        if hi < lo:
            die(f"--outages {n} --outage-s {length_s:g}: the drive is too short for them "
                "(each needs 60 s of fixes before it)")
        best = None
        for attempt in range(400):
            s0 = rng.uniform(lo, hi)
            d = float(np.interp(s0 + length_s, t, D_road) - np.interp(s0, t, D_road))
            if d >= 150.0:
                best = (s0, d)
                break
            if best is None or d > best[1]:
                best = (s0, d)
        s0, d = best
        out.append(dict(start_t_s=round(T0 + s0, 3), end_t_s=round(T0 + s0 + length_s, 3),
                        length_s=length_s, distance_m=round(d, 1)))
        prev_end = s0 + length_s
    return out


if __name__ == "__main__":
    main()
