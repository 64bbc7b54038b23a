"""Real logs (opt-in: `DR_DATA` names the folder of real data, as for `cargo test -- --ignored`;
CI sets it): replay, fixes and drift give the CLI's numbers on logs nobody here wrote,
files and a directory of per-sensor files alike, and the fleet runs over them."""

import io
import json
import os
from pathlib import Path

import pandas as pd
import pytest

import deadreckon
from deadreckon.fleet import drift_many
from test_replay import assert_same

DATA = os.environ.get("DR_DATA")
pytestmark = pytest.mark.skipif(not DATA, reason="opt-in: set DR_DATA to the real-data folder")

LOGS = [
    "real/genivi/munich-gps.nmea",
    "real/signalk/signalk_gps.log",
    "real/cloudpose/dataset1_phone.csv",
    "real/android_gnsslogger/android__measurements__pixel6.txt",
    "real/pixel6a_sensorlogger/20230806_144805",
]


def path(rel: str) -> str:
    return str(Path(DATA) / rel)


@pytest.mark.parametrize("rel", LOGS)
def test_replay_and_fixes_as_the_cli(cli, rel):
    p = path(rel)
    df = deadreckon.replay(p)
    _, out, err = cli("replay", p)
    assert_same(df, pd.read_csv(io.StringIO(out)))
    assert err.strip().splitlines()[-1].startswith(df.attrs["reader"]["summary"])
    fx = deadreckon.read_fixes(p)
    _, out, _ = cli("fixes", p)
    want = pd.read_csv(io.StringIO(out))
    assert len(fx) == len(want) > 0
    # Nine decimals printed: half a unit, and the float error of the difference.
    assert (fx["lat"] - want["lat"]).abs().max() <= 5e-10 + 1e-11


@pytest.mark.parametrize("rel", [LOGS[0], LOGS[4]])
def test_smoothed_replay_and_the_mounting_as_the_cli(cli, rel):
    p = path(rel)
    df = deadreckon.replay(p, smooth=True)
    _, out, err = cli("replay", p, "--smooth")
    assert_same(df, pd.read_csv(io.StringIO(out)))
    lines = err.strip().splitlines()
    assert lines[-1].endswith(f" mount={df.attrs['mount']}")
    assert df.attrs["warnings"] == [l for l in lines if l.startswith("warning:")]


@pytest.mark.parametrize("rel", LOGS[:3])
def test_drift_as_the_cli(cli, rel, tmp_path):
    p = path(rel)
    out = tmp_path / "d.json"
    cli("drift", p, "--outage", "30", "--json", out)
    assert deadreckon.drift(p, outages=(30,)) == json.loads(out.read_text())


def test_the_fleet_over_real_logs(cli, tmp_path):
    logs = [path(r) for r in LOGS[:3]]
    df = drift_many(logs, outages=(30,), engine="local")
    for log in logs:
        out = tmp_path / "d.json"
        cli("drift", log, "--outage", "30", "--json", out)
        want = json.loads(out.read_text())
        for _, r in df[df["log"] == log].iterrows():
            s = want["methods"][r["method"]]["30"]
            assert r["count"] == s["count"]
            v = r["d_over_s_median_pct"]
            assert (s["d_over_s_median_pct"] is None and v != v) or v == s["d_over_s_median_pct"]
