"""Shared by the benchmarks: the CLI to compare with, and timing."""

from __future__ import annotations

import os
import statistics
import subprocess
import time
from pathlib import Path

REPO = Path(__file__).resolve().parents[2]


def cli_path() -> str:
    """`$DEADRECKON_CLI`, else the repository's release build (built when missing)."""
    env = os.environ.get("DEADRECKON_CLI")
    if env:
        return env
    p = REPO / "target" / "release" / "deadreckon"
    if not p.exists():
        subprocess.run(["cargo", "build", "--release", "--bin", "deadreckon"], cwd=REPO, check=True)
    return str(p)


def timed(f) -> float:
    t = time.perf_counter()
    f()
    return time.perf_counter() - t


def median(xs) -> float:
    return statistics.median(xs)


def load() -> str:
    try:
        return "load average %.2f %.2f %.2f" % os.getloadavg()
    except OSError:
        return "load average unknown"
