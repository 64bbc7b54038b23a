#!/usr/bin/env python3
"""Runs the checks and the 6-state EKF over a held-out set written by make_heldout.sh,
and (with ``--crate PATH``) the crate's readers: ``deadreckon fixes LOG`` and
``deadreckon replay LOG`` (rejected lines from the summary on stderr, and whether replay
produced estimates).

    score_heldout.py DIR [--crate target/release/deadreckon] [--json OUT] [--jobs 2]

The EKF is given what a user of a textbook filter would configure, per configuration:
the place's declination (+24.6 deg, the published value for the default place) where it
uses the compass, the mounting and gyro sign of (i) in the crate's --mount syntax, and for
(c) both runs: the fixes taken at their line time (``plain``) and at line time - 0.4 s
(``told``). Nothing else differs between configurations.
"""

from __future__ import annotations

import argparse
import concurrent.futures as cf
import json
import os
import re
import subprocess
import sys

HERE = os.path.dirname(os.path.abspath(__file__))
DECL = "24.6"

EKF_RUNS = {
    "a-nmea": [("", [])],
    "b-fix": [("", [])],
    "c-fix-late": [("plain", []), ("told", ["--fix-latency-s", "0.4"])],
    "d-nogyro": [("", ["--declination-deg", DECL])],
    "e-nogyro-iron": [("", ["--declination-deg", DECL])],
    "f-noodo": [("", []), ("compass", ["--compass", "on", "--declination-deg", DECL])],
    "g-gnss-only": [("", [])],
    "h-loose-compass": [("", []), ("compass", ["--compass", "on", "--declination-deg", DECL])],
    "i-phone-flipped": [("", ["--mount", "x=-z,y=-y,z=-x", "--gyro-sign", "-1"])],
}


def run(cmd):
    p = subprocess.run(cmd, capture_output=True, text=True)
    return p.returncode, p.stdout, p.stderr


def ekf_job(log, label, extra, tmp):
    out = os.path.join(tmp, os.path.basename(log) + (f".{label}" if label else "") +
                       ".ekf6.json")
    rc, _, err = run([sys.executable, os.path.join(HERE, "ekf6.py"), log, "--json", out]
                     + extra)
    if rc != 0:
        return dict(error=err.strip()[-300:])
    return json.load(open(out))


def crate_job(crate, log):
    res = {}
    for cmd in ("fixes", "replay"):
        rc, out, err = run([crate, cmd, log])
        m = re.search(r"summary: lines=(\d+) accepted=(\d+) rejected=(\d+)", err)
        res[cmd] = dict(rc=rc, lines=int(m.group(1)) if m else None,
                        rejected=int(m.group(3)) if m else None,
                        output_rows=max(0, len(out.splitlines()) - 1),
                        summary=err.strip().splitlines()[-1] if err.strip() else "")
    return res


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("dir")
    ap.add_argument("--crate", default=None)
    ap.add_argument("--json", default=None)
    ap.add_argument("--jobs", type=int, default=2)
    a = ap.parse_args()
    rows = [l.rstrip("\n").split("\t") for l in open(os.path.join(a.dir, "MANIFEST.tsv"))][1:]
    tmp = os.path.join(a.dir, "scores")
    os.makedirs(tmp, exist_ok=True)
    jobs = {}
    with cf.ThreadPoolExecutor(a.jobs) as ex:
        for name, seed, cfg, *_ in rows:
            log = os.path.join(a.dir, name + ".log")
            jobs[(name, "check")] = ex.submit(
                run, [sys.executable, os.path.join(HERE, "check_drive.py"), log])
            for label, extra in EKF_RUNS[cfg]:
                jobs[(name, "ekf:" + label)] = ex.submit(ekf_job, log, label, extra, tmp)
            if a.crate:
                jobs[(name, "crate")] = ex.submit(crate_job, a.crate, log)
        res = {k: f.result() for k, f in jobs.items()}
    report = []
    print(f"{'drive':<24} {'check':<5} {'ekf6 run':<9} {'median d/S %':>12} {'max':>7} "
          f"{'cov95 ends':>10} {'cov95 in':>8} {'fixes rej':>9}"
          + ("  crate fixes/replay rejected, replay rows" if a.crate else ""))
    for name, seed, cfg, _sha, opts in rows:
        rc, out, _ = res[(name, "check")]
        fails = [l.split(":")[0][5:] for l in out.splitlines() if l.startswith("FAIL")]
        entry = dict(name=name, seed=int(seed), config=cfg, options=opts,
                     check="pass" if rc == 0 else "fail: " + ",".join(fails), ekf6={})
        crate = res.get((name, "crate"))
        if crate:
            entry["crate"] = crate
        for label, _ in EKF_RUNS[cfg]:
            e = res[(name, "ekf:" + label)]
            entry["ekf6"][label or "default"] = e.get("summary", e)
            s = e.get("summary", {})
            c = e.get("counts", {})
            cr = ""
            if crate:
                cr = (f"  {crate['fixes']['rejected']}/{crate['replay']['rejected']}, "
                      f"{crate['replay']['output_rows']}")
            print(f"{name:<24} {'ok' if rc == 0 else 'FAIL':<5} {label or '-':<9} "
                  f"{s.get('median_d_over_s_pct', 'err')!s:>12} "
                  f"{s.get('max_d_over_s_pct', '')!s:>7} "
                  f"{s.get('radius95_coverage_gap_ends', '')!s:>10} "
                  f"{s.get('radius95_coverage_in_gaps', '')!s:>8} "
                  f"{c.get('fix_rejected', '')!s:>9}{cr}")
        report.append(entry)
    if a.json:
        with open(a.json, "w") as f:
            json.dump(report, f, indent=1)


if __name__ == "__main__":
    main()
