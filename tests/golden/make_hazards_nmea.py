#!/usr/bin/env python3
"""Writes hazards.nmea: a synthetic 1 Hz GGA+RMC drive north at 15 m/s that crosses
midnight through a leap second, with the faults of docs/hazards.md rows A1, A4, A5, B1, B2,
C2, C6, D1, D10 and a week-rollover date (C5). Run from this folder; it is deterministic."""
import math

def cs(body):
    c = 0
    for ch in body.encode():
        c ^= ch
    return "%02X" % c

def s(body):
    return "$%s*%s" % (body, cs(body))

def dm(v, w):
    a = abs(v); d = int(a); m = (a - d) * 60
    return "%0*d%07.4f" % (w, d, m)

lat0, lon0 = 48.137, 11.575
out = ["# Name: hazards.nmea (synthetic)", "# Notes: midnight, leap second, faults; see make_hazards_nmea.py"]
secs = list(range(23*3600 + 59*60 + 0, 23*3600 + 59*60 + 60)) + [None] + list(range(0, 60))
day = 31
t = 0
for k, sod in enumerate(secs):
    if sod is None:
        hms = "235960.00"   # leap second
    else:
        hh, mm, ss = sod // 3600, (sod // 60) % 60, sod % 60
        hms = "%02d%02d%02d.00" % (hh, mm, ss)
        if sod == 0:
            day = 1
    date = "311216" if day == 31 else "010117"
    north = 15.0 * t
    lat = lat0 + north / 111200.0
    jump = 60.0 / 111200.0 if 70 <= t < 72 else 0.0   # multipath jump, 2 epochs
    gga = s("GPGGA,%s,%s,N,%s,E,1,09,0.9,520.0,M,47.0,M,," % (hms, dm(lat + jump, 2), dm(lon0, 3)))
    rmc = s("GPRMC,%s,A,%s,N,%s,E,29.16,0.0,%s,,,A" % (hms, dm(lat + jump, 2), dm(lon0, 3), date))
    out += [gga, rmc]
    if t == 10: out.append(gga[:-2] + "00")                       # A1 bad checksum
    if t == 12: out.append(gga[:30] + rmc)                        # A4 glued
    if t == 14: out.append(gga + "GARBAGE")                       # A5 trailing bytes
    if t == 16: out.append(s("GPGGA,%s,NaN,N,%s,E,1,09,0.9,520.0,M,47.0,M,," % (hms, dm(lon0, 3))))  # B1
    if t == 18: out.append(s("GPGGA,%s,9959.9999,N,%s,E,1,09,0.9,520.0,M,47.0,M,," % (hms, dm(lon0, 3))))  # B2
    if t == 20: out.append(s("GPRMC,235001.00,A,%s,N,%s,E,29.16,0.0,311216,,,A" % (dm(lat, 2), dm(lon0, 3))))  # C2 backwards
    if t == 90: out.append(s("GPRMC,%s,A,0100.0000,S,17000.0000,W,29.16,0.0,%s,,,A" % (hms, date)))  # D10 far away
    t += 1
out.append(s("GPRMC,000200.00,A,%s,N,%s,E,29.16,0.0,150597,,,A" % (dm(lat0 + 15.0 * t / 111200.0, 2), dm(lon0, 3))))  # C5 rollover
open("hazards.nmea", "w", newline="\r\n").write("\n".join(out) + "\n")
