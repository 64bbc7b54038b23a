"""Reads a deadreckon log (``docs/log-format.md``) into numpy arrays, independently of the
crate: own-format records plus NMEA RMC/GGA inside ``T,NMEA,`` lines (checksums checked,
RMC and GGA of one time of day joined into one epoch that takes the T of its first
sentence). Shared by ``check_drive.py`` and ``ekf6.py``; the generator does not use it.
"""

from __future__ import annotations

import datetime as dt
import math
from dataclasses import dataclass, field

import numpy as np

KNOT_MPS = 1852.0 / 3600.0


@dataclass
class Fix:
    t_s: float            # the line's T (when it was written)
    utc_s: float | None   # receiver UTC, seconds since the Unix epoch
    lat: float
    lon: float
    alt: float | None
    sigma_m: float | None  # per-axis 1 sigma (FIX hacc), None for NMEA
    hdop: float | None
    speed_mps: float | None
    course_deg: float | None


@dataclass
class Log:
    mag: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))
    acc: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))
    gyr: np.ndarray = field(default_factory=lambda: np.zeros((0, 4)))
    spd: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))
    truth: np.ndarray = field(default_factory=lambda: np.zeros((0, 5)))
    fixes: list = field(default_factory=list)
    problems: list = field(default_factory=list)   # (line number, reason)
    lines: int = 0
    max_line_len: int = 0
    backwards: int = 0


def nmea_ok(sentence: str) -> bool:
    if not sentence.startswith("$") or "*" not in sentence:
        return False
    body, _, ck = sentence[1:].rpartition("*")
    c = 0
    for ch in body.encode("ascii"):
        c ^= ch
    return len(ck) == 2 and ck.upper() == "%02X" % c


def _latlon(v, h, deg_digits):
    if not v:
        return None
    d = float(v[:deg_digits])
    m = float(v[deg_digits:])
    x = d + m / 60.0
    return -x if h in ("S", "W") else x


def _utc(hms: str, dmy: str | None):
    if not hms or not dmy:
        return None
    hh, mm, ss = int(hms[0:2]), int(hms[2:4]), float(hms[4:])
    day, mon, yy = int(dmy[0:2]), int(dmy[2:4]), 2000 + int(dmy[4:6])
    base = dt.datetime(yy, mon, day, tzinfo=dt.timezone.utc).timestamp()
    return base + hh * 3600 + mm * 60 + ss


def read_log(path: str) -> Log:
    lg = Log()
    mag, acc, gyr, spd, truth = [], [], [], [], []
    epoch = None          # dict for the NMEA epoch in progress
    last_date = None
    last_t = -math.inf

    def close_epoch():
        nonlocal epoch
        e = epoch
        epoch = None
        if not e or e.get("lat") is None:
            return
        utc = None
        if e.get("hms") and (e.get("dmy") or last_date):
            utc = _utc(e["hms"], e.get("dmy") or last_date)
        lg.fixes.append(Fix(e["t"], utc, e["lat"], e["lon"], e.get("alt"), None,
                            e.get("hdop"), e.get("spd"), e.get("crs")))

    with open(path, "r", newline="") as f:
        for no, raw in enumerate(f, 1):
            line = raw.rstrip("\r\n")
            lg.max_line_len = max(lg.max_line_len, len(line))
            if not line or line.startswith("#"):
                continue
            lg.lines += 1
            parts = line.split(",")
            try:
                t = float(parts[0])
            except ValueError:
                lg.problems.append((no, "bad T"))
                continue
            if t < last_t:
                lg.backwards += 1
                lg.problems.append((no, "time backwards"))
            last_t = max(last_t, t)
            kind = parts[1] if len(parts) > 1 else ""
            try:
                if kind in ("MAG", "ACC", "GYR"):
                    v = [t] + [float(x) for x in parts[2:5]]
                    if len(parts) != 5:
                        raise ValueError
                    {"MAG": mag, "ACC": acc, "GYR": gyr}[kind].append(v)
                elif kind == "SPD":
                    spd.append([t, float(parts[2])])
                elif kind == "TRUTH":
                    truth.append([t] + [float(x) if x else math.nan for x in parts[2:6]])
                elif kind == "FIX":
                    utc_s = dt.datetime.fromisoformat(parts[2].replace("Z", "+00:00")) \
                        .timestamp() if parts[2] else None
                    g = lambda i: float(parts[i]) if parts[i] else None  # noqa: E731
                    lg.fixes.append(Fix(t, utc_s, float(parts[3]), float(parts[4]), g(5),
                                        g(6), None, g(7), g(8)))
                elif kind == "NMEA":
                    s = ",".join(parts[2:])
                    if not nmea_ok(s):
                        lg.problems.append((no, "checksum"))
                        continue
                    fl = s[1:s.rindex("*")].split(",")
                    typ = fl[0][2:]
                    if typ not in ("RMC", "GGA"):
                        continue
                    hms = fl[1]
                    if epoch is not None and epoch.get("hms") != hms:
                        close_epoch()
                    if epoch is None:
                        epoch = {"t": t, "hms": hms}
                    if typ == "RMC":
                        if fl[9]:
                            epoch["dmy"] = fl[9]
                            last_date = fl[9]
                        if fl[2] == "A":
                            epoch["lat"] = _latlon(fl[3], fl[4], 2)
                            epoch["lon"] = _latlon(fl[5], fl[6], 3)
                            epoch["spd"] = float(fl[7]) * KNOT_MPS if fl[7] else None
                            epoch["crs"] = float(fl[8]) if fl[8] else None
                    else:
                        if fl[6] and fl[6] != "0":
                            if epoch.get("lat") is None:
                                epoch["lat"] = _latlon(fl[2], fl[3], 2)
                                epoch["lon"] = _latlon(fl[4], fl[5], 3)
                            epoch["hdop"] = float(fl[8]) if fl[8] else None
                            if fl[9]:
                                epoch["alt"] = float(fl[9]) + (float(fl[11]) if fl[11] else 0)
                else:
                    lg.problems.append((no, f"unknown record {kind!r}"))
            except (ValueError, IndexError):
                lg.problems.append((no, f"malformed {kind}"))
    close_epoch()
    lg.mag = np.array(mag).reshape(-1, 4)
    lg.acc = np.array(acc).reshape(-1, 4)
    lg.gyr = np.array(gyr).reshape(-1, 4)
    lg.spd = np.array(spd).reshape(-1, 2)
    lg.truth = np.array(truth).reshape(-1, 5)
    return lg


def parse_mount(spec: str | None) -> np.ndarray:
    """The crate's ``--mount`` syntax (``x=-z,y=x,z=-y`` or ``rpy=R,P,Y``) as a matrix M
    with v_body = M v_sensor, written from the convention in docs/conventions.md."""
    if not spec or spec == "identity":
        return np.eye(3)
    spec = spec.strip().lower()
    if spec.startswith("rpy="):
        r, p, y = (math.radians(float(x)) for x in spec[4:].split(","))
        cr, sr, cp, sp, cy, sy = (math.cos(r), math.sin(r), math.cos(p), math.sin(p),
                                  math.cos(y), math.sin(y))
        rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
        ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
        rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
        return rz @ ry @ rx
    m = np.zeros((3, 3))
    for part in spec.split(","):
        lhs, rhs = part.split("=")
        sign = -1.0 if rhs.startswith("-") else 1.0
        m["xyz".index(lhs.strip()), "xyz".index(rhs.strip().lstrip("-"))] = sign
    if abs(np.linalg.det(m) - 1.0) > 1e-9:
        raise ValueError(f"mount {spec}: not a proper rotation")
    return m


class LocalFrame:
    """East/north metres on a plane touching WGS84 at (lat0, lon0): scale-true near the
    anchor (meridian and prime-vertical radii there)."""

    A = 6378137.0
    E2 = (1.0 / 298.257223563) * (2.0 - 1.0 / 298.257223563)

    def __init__(self, lat0, lon0):
        self.lat0, self.lon0 = lat0, lon0
        s2 = math.sin(math.radians(lat0)) ** 2
        w = math.sqrt(1.0 - self.E2 * s2)
        self.m_per_rad_n = self.A * (1 - self.E2) / w ** 3
        self.m_per_rad_e = self.A / w * math.cos(math.radians(lat0))

    def to_en(self, lat, lon):
        dlon = (np.asarray(lon) - self.lon0 + 180.0) % 360.0 - 180.0
        return (np.radians(dlon) * self.m_per_rad_e,
                np.radians(np.asarray(lat) - self.lat0) * self.m_per_rad_n)

    def to_latlon(self, e, n):
        return (self.lat0 + np.degrees(n / self.m_per_rad_n),
                self.lon0 + np.degrees(e / self.m_per_rad_e))


def distance_m(lat1, lon1, lat2, lon2):
    """Horizontal distance between nearby points (local plane at the first point)."""
    lat1 = np.asarray(lat1, float)
    s2 = np.sin(np.radians(lat1)) ** 2
    w = np.sqrt(1.0 - LocalFrame.E2 * s2)
    mn = LocalFrame.A * (1 - LocalFrame.E2) / w ** 3
    me = LocalFrame.A / w * np.cos(np.radians(lat1))
    dlon = (np.asarray(lon2) - np.asarray(lon1) + 180.0) % 360.0 - 180.0
    return np.hypot(np.radians(dlon) * me, np.radians(np.asarray(lat2) - lat1) * mn)
