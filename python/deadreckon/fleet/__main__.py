"""``python -m deadreckon.fleet LOG_OR_GLOB... --outage 60 --out results.parquet|csv``:
the drift benchmark over many logs (see :func:`deadreckon.fleet.drift_many`).

Logs that are missing or cannot be read are reported on stderr and get a row with an
``error``; the others are scored. Exit status 0 when at least one log was scored, 1 when
none was, 2 for bad arguments.
"""

from __future__ import annotations

import argparse
import glob
import os
import sys
import time
from typing import List, Optional

import deadreckon
from deadreckon.fleet import drift_many

PROG = "python -m deadreckon.fleet"


def expand(patterns: List[str]) -> List[str]:
    """Each argument as a path, or, when it names no file or directory, as a glob (``**``
    recursive); a pattern that matches nothing is kept as given, so that it is reported."""
    out: List[str] = []
    for p in patterns:
        if os.path.exists(p) or not glob.has_magic(p):
            out.append(p)
            continue
        hits = sorted(glob.glob(p, recursive=True))
        out.extend(hits if hits else [p])
    return out


def parser() -> argparse.ArgumentParser:
    a = argparse.ArgumentParser(
        prog=PROG,
        description="How far each method drifts through GNSS outages, over many logs "
        "(the drift benchmark of `deadreckon drift FILE --json`, one row per log, method "
        "and outage length).",
    )
    a.add_argument("logs", nargs="+", metavar="LOG_OR_GLOB", help="log files, directories of per-sensor files, or globs")
    a.add_argument("--outage", default="60", help="outage lengths, s, comma-separated (default 60)")
    a.add_argument("--methods", default=None, help="methods, comma-separated: fusion, hold, cv, paper, smoothed (default: all)")
    a.add_argument("--seed", type=int, default=1, help="seed of the outage placement (default 1)")
    a.add_argument("--every", type=float, default=1.0, help="sampling interval inside outages, s (default 1)")
    a.add_argument("--cal", default=None, help="compass calibration file, for every log")
    a.add_argument("--format", default=None, help="input format: auto nmea log gnsslogger csv (default auto)")
    a.add_argument("--date", default=None, help="date for logs whose sentences carry none, YYYY-MM-DD")
    a.add_argument("--mount", default=None, help="sensor mounting, for every log")
    a.add_argument("--gnss-latency-s", type=float, default=None, help="receiver latency, s (default 0)")
    a.add_argument("--engine", choices=("dask", "local"), default="dask", help="dask (default) or local (in this process)")
    a.add_argument("--scheduler", default=None, metavar="ADDRESS", help="a running Dask scheduler (tcp://host:8786); default: a local cluster")
    a.add_argument("--workers", type=int, default=None, help="workers of the local cluster (default: one per core)")
    a.add_argument("--processes", action="store_true", help="local cluster of processes instead of threads")
    a.add_argument("--out", default=None, help="results.parquet or results.csv (default: CSV on stdout)")
    return a


def main(argv: Optional[List[str]] = None) -> int:
    args = parser().parse_args(argv)
    out = args.out
    if out is not None and not out.lower().endswith((".parquet", ".csv")):
        print(f"{PROG}: --out {out}: want a .parquet or .csv file", file=sys.stderr)
        return 2
    logs = expand(args.logs)
    options = {
        k: v
        for k, v in {
            "seed": args.seed,
            "every": args.every,
            "cal": args.cal,
            "format": args.format,
            "date": args.date,
            "mount": args.mount,
            "gnss_latency_s": args.gnss_latency_s,
        }.items()
        if v is not None
    }
    client = None
    if args.scheduler:
        from distributed import Client

        client = Client(args.scheduler)
    start = time.perf_counter()
    try:
        df = drift_many(
            logs,
            outages=args.outage,
            methods=args.methods,
            engine=args.engine,
            client=client,
            workers=args.workers,
            processes=args.processes,
            **options,
        )
    except deadreckon.UsageError as e:
        print(f"{PROG}: {e}", file=sys.stderr)
        return 2
    finally:
        if client is not None:
            client.close()
    failed = df[df["error"].notna()]
    for log, why in zip(failed["log"], failed["error"]):
        print(f"{PROG}: {log}: {why}", file=sys.stderr)
    if out is None:
        df.to_csv(sys.stdout, index=False)
    elif out.lower().endswith(".parquet"):
        df.to_parquet(out, index=False)
    else:
        df.to_csv(out, index=False)
    scored = len(logs) - failed["log"].nunique()
    took = time.perf_counter() - start
    where = f"; results in {out}" if out else ""
    print(
        f"{PROG}: {len(logs)} logs, {scored} scored, {len(logs) - scored} failed, {took:.1f} s{where}",
        file=sys.stderr,
    )
    return 0 if scored > 0 else 1


if __name__ == "__main__":
    sys.exit(main())
