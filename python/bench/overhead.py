"""Python's overhead over the CLI for `replay` of a 1-hour log.

    python python/bench/overhead.py [--minutes 60] [--runs 7] [--log PATH] [--smooth]

Simulates a mixed drive (or takes --log), then alternates, run by run, the CLI
(`deadreckon replay LOG > /dev/null`) and `deadreckon.replay(LOG)` in this process (the
DataFrame built), and prints the medians and their ratio. Also the whole Python process
(`python -c "import deadreckon; deadreckon.replay(LOG)"`), interpreter start and imports
included, against the same CLI runs, and that start alone (`python -c "import deadreckon"`).
With --smooth, `replay --smooth` against `deadreckon.replay(LOG, smooth=True)`.
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
from pathlib import Path

import deadreckon
from common import cli_path, load, median, timed


def main() -> None:
    a = argparse.ArgumentParser()
    a.add_argument("--minutes", type=float, default=60)
    a.add_argument("--runs", type=int, default=7)
    a.add_argument("--log", default=None)
    a.add_argument("--smooth", action="store_true", help="the smoothed replay")
    args = a.parse_args()
    cli = cli_path()
    with tempfile.TemporaryDirectory() as d:
        log = args.log or deadreckon.simulate("mixed", minutes=args.minutes, seed=1, out=Path(d) / "drive.log")
        size_mb = Path(log).stat().st_size / 1e6
        devnull = subprocess.DEVNULL
        flags = ["--smooth"] if args.smooth else []
        run_cli = lambda: subprocess.run([cli, "replay", log, *flags], stdout=devnull, stderr=devnull, check=True)
        run_py = lambda: deadreckon.replay(log, smooth=args.smooth)
        run_py_proc = lambda: subprocess.run(
            [sys.executable, "-c", f"import deadreckon; deadreckon.replay({str(log)!r}, smooth={args.smooth})"],
            check=True,
        )
        run_import = lambda: subprocess.run([sys.executable, "-c", "import deadreckon"], check=True)
        rows = len(run_py())  # warm the page cache and the imports
        run_cli()
        t_cli, t_py, t_proc, t_imp = [], [], [], []
        for _ in range(args.runs):
            t_cli.append(timed(run_cli))
            t_py.append(timed(run_py))
            t_proc.append(timed(run_py_proc))
            t_imp.append(timed(run_import))
        print(f"log: {log} ({size_mb:.1f} MB, {rows} replay rows{', smoothed' if args.smooth else ''}); {load()}")
        print(f"CLI replay           median {median(t_cli):.3f} s  runs {', '.join(f'{x:.3f}' for x in t_cli)}")
        print(f"deadreckon.replay()  median {median(t_py):.3f} s  runs {', '.join(f'{x:.3f}' for x in t_py)}")
        print(f"python -c replay     median {median(t_proc):.3f} s  runs {', '.join(f'{x:.3f}' for x in t_proc)}")
        print(f"python -c import      median {median(t_imp):.3f} s  (interpreter, numpy, pandas)")
        print(f"ratio in-process / CLI: {median(t_py) / median(t_cli):.3f}")
        print(f"ratio whole process / CLI: {median(t_proc) / median(t_cli):.3f}")


if __name__ == "__main__":
    main()
