"""Scaling and memory of `deadreckon.fleet.drift_many` on a local Dask cluster.

    python python/bench/scaling.py [--drives 200] [--minutes 10] [--workers 2] [--small 20]

Simulates the drives (seeds 1..N, mixed scenario) into a temporary folder, then, in one run
and alternating so that the machine's load weighs on both alike:
  1. the CLI, one log after another: `deadreckon drift LOG --outage 60 --json OUT`;
  2. `drift_many(logs, outages=(60,), workers=W)`: a local cluster of W worker threads,
     started and closed inside the call (its start-up counted);
  3. the same with `processes=True`: W worker processes;
  1, 2 and 3 again; and checks that the figures are the CLI's, log by log. Memory: the peak
resident set of a fresh Python process while `drift_many` (threads) scores 2 logs, then
while it scores `--small` logs, or all N (flat in the number of logs when each log is dropped
once scored).

Beside the wall times, the CPU time each way took (this process and its children): on a
machine shared with other work, CPU / wall shows how much of the two cores the run got.
"""

from __future__ import annotations

import argparse
import json
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import deadreckon
from common import cli_path, load
from deadreckon.fleet import drift_many


class RssSampler:
    """The largest resident set of this process seen while it runs, sampled every 20 ms."""

    def __init__(self):
        import threading

        import psutil

        self.proc = psutil.Process()
        self.high = 0
        self.stop = threading.Event()
        self.thread = threading.Thread(target=self.run, daemon=True)

    def run(self):
        while not self.stop.is_set():
            self.high = max(self.high, self.proc.memory_info().rss)
            self.stop.wait(0.02)

    def __enter__(self):
        self.thread.start()
        return self

    def __exit__(self, *exc):
        self.stop.set()
        self.thread.join()
        self.high = max(self.high, self.proc.memory_info().rss)


def memory_only(folder: str, n: int, workers: int) -> None:
    """Prints the resident set while scoring 2 logs (cluster started, everything warm) and
    then while scoring `n`, in MB."""
    logs = sorted(str(p) for p in Path(folder).glob("drive-*.log"))
    with RssSampler() as warm:
        drift_many(logs[:2], outages=(60,), workers=workers)
    with RssSampler() as full:
        df = drift_many(logs[:n], outages=(60,), workers=workers)
    assert df["error"].isna().all() and len(df) == 4 * n
    print(f"{warm.high / 2**20:.1f} {full.high / 2**20:.1f}")


def cpu_s() -> float:
    """CPU time of this process (its threads) and of its finished children, s."""
    me = resource.getrusage(resource.RUSAGE_SELF)
    ch = resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + ch.ru_utime + ch.ru_stime


def cli_run(cli: str, logs, d: Path) -> tuple[float, dict]:
    t = time.perf_counter()
    want = {}
    for i, log in enumerate(logs):
        out = d / f"cli-{i}.json"
        subprocess.run([cli, "drift", log, "--outage", "60", "--json", str(out)],
                       stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=True)
        want[log] = json.loads(out.read_text())
    return time.perf_counter() - t, want


def main() -> None:
    a = argparse.ArgumentParser()
    a.add_argument("--drives", type=int, default=200)
    a.add_argument("--minutes", type=float, default=10)
    a.add_argument("--workers", type=int, default=2)
    a.add_argument("--small", type=int, default=20)
    a.add_argument("--scenario", default="mixed")
    a.add_argument("--rounds", type=int, default=2)
    a.add_argument("--memory-only", nargs=2, metavar=("FOLDER", "N"), help=argparse.SUPPRESS)
    args = a.parse_args()
    if args.memory_only:
        memory_only(args.memory_only[0], int(args.memory_only[1]), args.workers)
        return
    cli = cli_path()

    with tempfile.TemporaryDirectory() as d:
        d = Path(d)
        t = time.perf_counter()
        logs = [
            deadreckon.simulate(args.scenario, minutes=args.minutes, seed=s, out=d / f"drive-{s:04d}.log")
            for s in range(1, args.drives + 1)
        ]
        mb = sum(Path(p).stat().st_size for p in logs) / 1e6
        print(f"{args.drives} simulated {args.scenario} drives of {args.minutes:g} min ({mb:.0f} MB) "
              f"in {time.perf_counter() - t:.1f} s; {load()}")

        times = {"cli": [], "threads": [], "processes": []}
        cpus = {"cli": [], "threads": [], "processes": []}
        for r in range(args.rounds):
            c = cpu_s()
            t_cli, want = cli_run(cli, logs, d)
            cpus["cli"].append(cpu_s() - c)
            times["cli"].append(t_cli)
            print(f"round {r + 1}: CLI one after another {t_cli:.1f} s "
                  f"({t_cli / len(logs) * 1000:.0f} ms a log); {load()}", flush=True)
            for kind, processes in (("threads", False), ("processes", True)):
                c = cpu_s()
                t = time.perf_counter()
                df = drift_many(logs, outages=(60,), workers=args.workers, processes=processes)
                took = time.perf_counter() - t
                cpus[kind].append(cpu_s() - c)
                times[kind].append(took)
                assert df["error"].isna().all(), df[df["error"].notna()]
                bad = 0
                for _, row in df.iterrows():
                    s = want[row["log"]]["methods"][row["method"]]["60"]
                    for k in ("count", "err_end_median_m", "d_over_s_median_pct", "d_over_s_p95_pct", "cep50_m"):
                        v, w = row[k], s[k]
                        bad += not ((w is None and v != v) or v == w)
                print(f"round {r + 1}: drift_many, local cluster of {args.workers} worker {kind} "
                      f"(start-up included): {took:.1f} s, {took / t_cli:.3f} of the CLI's; "
                      f"{len(df)} rows, {bad} figures differing from the CLI's JSON; {load()}", flush=True)
        cli_total = sum(times["cli"])
        cli_cpu = sum(cpus["cli"])
        for kind in ("threads", "processes"):
            print(f"{kind}: {sum(times[kind]):.1f} s over {args.rounds} rounds against the CLI's "
                  f"{cli_total:.1f} s: ratio {sum(times[kind]) / cli_total:.3f}; CPU time "
                  f"{sum(cpus[kind]):.1f} s against the CLI's {cli_cpu:.1f} s "
                  f"({sum(cpus[kind]) / cli_cpu:.3f}); parallelism (CPU / wall) "
                  f"{sum(cpus[kind]) / sum(times[kind]):.2f} against the CLI's {cli_cpu / cli_total:.2f}")
        with open("/proc/pressure/cpu") if Path("/proc/pressure/cpu").exists() else open(__file__) as f:
            first = f.readline().strip()
        if first.startswith("some"):
            print(f"CPU pressure (other processes waiting for a core): {first}")

        for n in (args.small, args.drives):
            out = subprocess.run([sys.executable, __file__, "--workers", str(args.workers),
                                  "--memory-only", str(d), str(n)],
                                 capture_output=True, text=True, check=True).stdout.split()
            print(f"memory: a fresh process scoring 2 logs, then {n}: largest resident set "
                  f"{out[0]} MB, then {out[1]} MB")


if __name__ == "__main__":
    main()
