#!/usr/bin/env python3
"""Checks a drive written by gen_drive.py from the log itself (plus the sidecar's declared
mounting, iron and scale), without the generator's code:

* format: T never decreases, lines <= 1024 bytes, NMEA checksums, every record parses;
* truth: integrating TRUTH speed and heading reproduces the TRUTH track (per 0.1 s step
  and over 60 s windows);
* at rest on level ground (the parked start): ACC in the body frame reads (0, 0, -g)
  (within 0.25 m/s^2 as read, within 0.02 m/s^2 with the declared bias and scale taken
  out), the gyro reads only its bias, SPD reads 0;
* gyro: body z (sign as declared) follows the TRUTH heading rate with slope ~1, positive
  turning right;
* magnetometer: corrected with the declared iron, levelled with the accelerometer, the
  heading atan2(-y, x) + declination follows TRUTH heading (conventions.md: level,
  heading psi -> x = H cos psi, y = -H sin psi);
* speed: SPD / TRUTH speed is the declared scale; accelerometer x follows dv/dt and y the
  centripetal v * yaw rate (positive turning right);
* GNSS: fixes scatter around TRUTH at their epoch time; the declared outages are gaps.

Exit status 1 when a check fails. ``--json`` prints the figures.
"""

from __future__ import annotations

import argparse
import json
import math
import sys

import numpy as np

from drivelog import LocalFrame, distance_m, parse_mount, read_log


def interp_angle_deg(t, tp, ang_deg):
    u = np.unwrap(np.radians(ang_deg))
    return np.degrees(np.interp(t, tp, u))


def wrap180(x):
    return (np.asarray(x) + 180.0) % 360.0 - 180.0


def window_mean(ts, vals, centers, half):
    """Mean of vals over [c - half, c + half) for each centre (ts sorted)."""
    cs = np.concatenate([np.zeros((1,) + vals.shape[1:]), np.cumsum(vals, axis=0)])
    lo = np.searchsorted(ts, centers - half)
    hi = np.searchsorted(ts, centers + half)
    n = np.maximum(hi - lo, 1)
    shape = (-1,) + (1,) * (vals.ndim - 1)
    return (cs[hi] - cs[lo]) / n.reshape(shape), hi - lo


def main():
    ap = argparse.ArgumentParser(description="check a gen_drive.py drive")
    ap.add_argument("log")
    ap.add_argument("--sidecar", default=None)
    ap.add_argument("--json", action="store_true")
    a = ap.parse_args()
    meta = json.load(open(a.sidecar or a.log + ".json"))
    lg = read_log(a.log)
    res = {}
    fails = []

    def check(name, ok, **fig):
        res[name] = dict(ok=bool(ok), **fig)
        if not ok:
            fails.append(name)

    check("format", lg.backwards == 0 and not lg.problems and lg.max_line_len <= 1024,
          lines=lg.lines, backwards=lg.backwards, problems=lg.problems[:5],
          max_line_len=lg.max_line_len)

    tr = lg.truth
    T0 = meta["t0_s"]
    frame = LocalFrame(tr[0, 1], tr[0, 2])
    e, n = frame.to_en(tr[:, 1], tr[:, 2])
    # --- truth consistency
    dt_ = np.diff(tr[:, 0])
    hd = np.radians(tr[:, 3])
    mid = np.arctan2(np.sin(hd[1:]) + np.sin(hd[:-1]), np.cos(hd[1:]) + np.cos(hd[:-1]))
    vm = 0.5 * (tr[1:, 4] + tr[:-1, 4])
    pe = vm * np.sin(mid) * dt_
    pn = vm * np.cos(mid) * dt_
    # displacement in metres with the radii at each point (not the anchor's)
    de = distance_m(tr[:-1, 1], tr[:-1, 2], tr[:-1, 1], tr[1:, 2]) * np.sign(
        wrap180(tr[1:, 2] - tr[:-1, 2]))
    dn = distance_m(tr[:-1, 1], tr[:-1, 2], tr[1:, 1], tr[:-1, 2]) * np.sign(
        tr[1:, 1] - tr[:-1, 1])
    step_res = np.hypot(pe - de, pn - dn)
    k = int(round(60.0 / np.median(dt_)))
    win = []
    ce, cn = np.cumsum(pe - de), np.cumsum(pn - dn)
    cd = np.cumsum(np.hypot(de, dn))
    for i in range(0, len(pe) - k, k):
        dist = cd[i + k - 1] - (cd[i - 1] if i else 0.0)
        err = math.hypot(ce[i + k - 1] - (ce[i - 1] if i else 0), cn[i + k - 1] -
                         (cn[i - 1] if i else 0))
        if dist > 100:
            win.append(100.0 * err / dist)
    check("truth_integration", step_res.max() < 0.02 and max(win) < 0.05,
          step_residual_max_m=float(step_res.max()), window60_drift_pct_max=float(max(win)))

    M = parse_mount(meta["crate_mount"])
    gsign = -1.0 if meta["gyro_flip"] else 1.0
    g = meta["gravity_mps2"]
    moving = tr[:, 4] > 0.05
    t_move = tr[np.argmax(moving), 0]
    still = (T0 + 1.0, t_move - 1.0)
    body = lambda arr: arr[:, 1:4] @ M.T  # noqa: E731

    if len(lg.acc):
        ab = body(lg.acc)
        sel = (lg.acc[:, 0] > still[0]) & (lg.acc[:, 0] < still[1])
        m = ab[sel].mean(axis=0)
        # the same with the declared bias and scale/cross-axis errors taken out (sensor frame)
        ea = meta["errors"]["acc"]
        raw = np.linalg.solve(np.array(ea["scale_cross"]),
                              (lg.acc[sel, 1:4] - np.array(ea["bias_mps2"])).T).T
        mc = (raw @ M.T).mean(axis=0)
        check("acc_at_rest", np.linalg.norm(m - [0, 0, -g]) < 0.25 and
              np.linalg.norm(mc - [0, 0, -g]) < 0.02,
              mean_body_mps2=m.round(4).tolist(), corrected_body_mps2=mc.round(4).tolist(),
              gravity_mps2=round(g, 4), samples=int(sel.sum()))
    if len(lg.gyr):
        gb = gsign * body(lg.gyr)
        sel = (lg.gyr[:, 0] > still[0]) & (lg.gyr[:, 0] < still[1])
        m = gb[sel].mean(axis=0)
        check("gyr_at_rest", np.degrees(np.abs(m)).max() < 1.5,
              mean_body_deg_s=np.degrees(m).round(4).tolist())
        # yaw rate: truth heading rate at 10 Hz vs gyro z averaged over the same 0.1 s
        hu = np.unwrap(hd)
        rate = np.gradient(hu, tr[:, 0])
        gz, cnt = window_mean(lg.gyr[:, 0], gb[:, 2:3], tr[:, 0], 0.05)
        ok = (cnt > 0) & (tr[:, 4] > 1.0)
        gz = gz[ok, 0] - np.median(gb[sel, 2])
        rr = rate[ok]
        slope = float(np.dot(gz, rr) / np.dot(rr, rr))
        corr = float(np.corrcoef(gz, rr)[0, 1])
        right = rr > math.radians(5)
        check("gyr_yaw_rate", 0.95 < slope < 1.05 and corr > 0.98 and
              np.mean(gz[right] > 0) > 0.99, slope=slope, corr=corr,
              positive_when_turning_right=float(np.mean(gz[right] > 0)))
    if len(lg.mag) and len(lg.acc):
        W = np.array(meta["errors"]["mag"]["soft_iron"])
        h = np.array(meta["errors"]["mag"]["hard_iron_ut"])
        mb = (np.linalg.solve(W, (lg.mag[:, 1:4] - h).T).T) @ M.T
        # field strength and dip (independent of the device's yaw in the hand)
        F = np.array(meta["field_ned_ut"])
        fr, _ = window_mean(lg.acc[:, 0], body(lg.acc), lg.mag[:, 0], 0.5)
        rest = (lg.mag[:, 0] > still[0]) & (lg.mag[:, 0] < still[1])
        dn = -fr[rest] / np.linalg.norm(fr[rest], axis=1, keepdims=True)
        mr = mb[rest]
        dip = np.degrees(np.arcsin(np.sum(mr * dn, 1) / np.linalg.norm(mr, axis=1)))
        fmag = float(np.median(np.linalg.norm(mb, axis=1)))
        tol = 15.0 if meta["loose_compass"] else 2.0   # the hand tilts the device (5 deg rms)
        check("mag_field", abs(fmag / np.linalg.norm(F) - 1) < 0.03 and
              abs(np.median(dip) - meta["inclination_deg"]) < tol,
              median_field_ut=fmag, declared_ut=float(np.linalg.norm(F)),
              dip_at_rest_deg=float(np.median(dip)), declared_dip_deg=meta["inclination_deg"])
    if len(lg.mag) and len(lg.acc) and not meta["loose_compass"]:
        fa, _ = window_mean(lg.acc[:, 0], body(lg.acc), lg.mag[:, 0], 0.25)
        # level with gravity alone: take the vehicle's own acceleration (from TRUTH) out
        if meta["accel_dynamics"] == "on":
            dv = np.gradient(tr[:, 4], tr[:, 0])
            yr = np.gradient(np.unwrap(hd), tr[:, 0])
            fa[:, 0] -= np.interp(lg.mag[:, 0], tr[:, 0], dv)
            fa[:, 1] -= np.interp(lg.mag[:, 0], tr[:, 0], tr[:, 4] * yr)
        d = -fa / np.linalg.norm(fa, axis=1, keepdims=True)          # down in body
        x = np.array([1.0, 0, 0])
        xh = x - (d @ x)[:, None] * d
        xh /= np.linalg.norm(xh, axis=1, keepdims=True)
        yh = np.cross(d, xh)
        mh = mb - np.sum(mb * d, axis=1, keepdims=True) * d
        psi_m = np.degrees(np.arctan2(-np.sum(mh * yh, 1), np.sum(mh * xh, 1)))
        psi_t = interp_angle_deg(lg.mag[:, 0], tr[:, 0], tr[:, 3])
        err = wrap180(psi_m + meta["declination_deg"] - psi_t)
        sel = np.interp(lg.mag[:, 0], tr[:, 0], tr[:, 4]) > 2.0
        med = float(np.median(np.abs(err[sel])))
        p95 = float(np.percentile(np.abs(err[sel]), 95))
        rest = (lg.mag[:, 0] > still[0]) & (lg.mag[:, 0] < still[1])
        check("mag_heading", med < 2.5 and p95 < 10 and
              np.median(np.abs(err[rest])) < 2.0,
              median_abs_err_deg=med, p95_abs_err_deg=p95,
              at_rest_err_deg=float(np.median(err[rest])),
              horizontal_ut=float(np.median(np.linalg.norm(mh, axis=1))))
    if len(lg.spd):
        vt = np.interp(lg.spd[:, 0], tr[:, 0], tr[:, 4])
        sel = vt > 3.0
        ratio = float(np.median(lg.spd[sel, 1] / vt[sel]))
        rest = (lg.spd[:, 0] > still[0]) & (lg.spd[:, 0] < still[1])
        check("spd_scale", abs(ratio - meta["errors"]["spd"]["scale"]) < 0.006 and
              np.all(lg.spd[rest, 1] == 0), median_ratio=ratio,
              declared=meta["errors"]["spd"]["scale"])
    if len(lg.acc) and meta["accel_dynamics"] == "on":
        ab = body(lg.acc)
        fa, cnt = window_mean(lg.acc[:, 0], ab, tr[:, 0], 0.5)
        dv = np.gradient(tr[:, 4], tr[:, 0])
        dv = np.convolve(dv, np.ones(11) / 11, mode="same")
        rate = np.convolve(np.gradient(np.unwrap(hd), tr[:, 0]), np.ones(11) / 11,
                           mode="same")
        cen = tr[:, 4] * rate
        ok = (cnt > 0) & (tr[:, 4] > 1.0)
        cx = float(np.corrcoef(fa[ok, 0], dv[ok])[0, 1])
        sy = float(np.dot(fa[ok, 1], cen[ok]) / np.dot(cen[ok], cen[ok]))
        cy = float(np.corrcoef(fa[ok, 1], cen[ok])[0, 1])
        check("acc_dynamics", cx > 0.7 and cy > 0.9 and 0.85 < sy < 1.15,
              corr_x_dvdt=cx, corr_y_centripetal=cy, slope_y_centripetal=sy)
    # --- GNSS
    fx = lg.fixes
    if fx:
        tf = np.array([f.t_s for f in fx]) - meta["fix_delay_s"]
        la = np.array([f.lat for f in fx])
        lo = np.array([f.lon for f in fx])
        tl = np.interp(tf, tr[:, 0], tr[:, 1])
        tn = np.interp(tf, tr[:, 0], tr[:, 2])
        err = distance_m(tl, tn, la, lo)
        gaps = []
        d = np.diff(tf)
        step = 1.0 / meta["gnss_hz"]
        for i in np.nonzero(d > 1.5 * step)[0]:
            gaps.append((round(float(tf[i]), 3), round(float(tf[i + 1]), 3)))
        want = [(o["start_t_s"], o["end_t_s"]) for o in meta["outages"]]
        match = len(gaps) == len(want) and all(
            a0 < w0 <= a0 + step + 1e-6 and b0 - step - 1e-6 <= w1 <= b0 + 1e-6
            for (a0, b0), (w0, w1) in zip(gaps, want))
        check("gnss", np.median(err) < 4.0 and match, fixes=len(fx),
              median_err_m=float(np.median(err)), p95_err_m=float(np.percentile(err, 95)),
              max_err_m=float(err.max()), gaps=gaps, declared_outages=want)
    if a.json:
        print(json.dumps(res, indent=1))
    else:
        for k, v in res.items():
            figs = ", ".join(f"{a}={b}" for a, b in v.items() if a != "ok")
            print(f"{'PASS' if v['ok'] else 'FAIL'} {k}: {figs}")
    sys.exit(1 if fails else 0)


if __name__ == "__main__":
    main()
