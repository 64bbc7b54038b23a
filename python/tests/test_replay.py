"""replay(): the numbers of `deadreckon replay`, at full precision (the CLI rounds when it
prints: the comparison allows half a unit of each printed decimal)."""

import io

import numpy as np
import pandas as pd
import pytest

import deadreckon

# Column: decimals the CLI prints.
DECIMALS = {
    "lat": 8,
    "lon": 8,
    "heading_deg": 2,
    "speed_mps": 3,
    "sigma_e_m": 2,
    "sigma_n_m": 2,
    "radius95_m": 2,
    "since_fix_s": 1,
    "dist_since_fix_m": 1,
}


def cli_replay(cli, *args):
    _, out, err = cli("replay", *args)
    return pd.read_csv(io.StringIO(out)), err.strip().splitlines()[-1]


def assert_same(df, want):
    assert len(df) == len(want) > 0
    assert list(df.columns) == [*want.columns, "t_s"]
    t = pd.to_datetime(want["time"], utc=True)
    assert ((df["time"] - t).abs() < pd.Timedelta("1ms")).all()
    assert (df["mode"].astype(str).to_numpy() == want["mode"].to_numpy()).all()
    for col, d in DECIMALS.items():
        diff = df[col].to_numpy() - want[col].to_numpy()
        if col == "heading_deg":
            diff = (diff + 180.0) % 360.0 - 180.0
        assert np.max(np.abs(diff)) <= 0.5 * 10.0**-d * (1 + 1e-9) + 1e-12, col


@pytest.mark.parametrize(
    "log, method, every",
    [("city-2min.log", "fusion", 1.0), ("city-2min.log", "paper", 1.0), ("tunnel-4min.log", "fusion", 0.5), ("tunnel-4min.log", "cv", 2.0)],
)
def test_the_same_numbers_as_the_cli(cli, golden, log, method, every):
    path = golden / log
    df = deadreckon.replay(path, method=method, every=every)
    want, summary = cli_replay(cli, path, "--method", method, "--every", every)
    assert_same(df, want)
    assert df.attrs["method"] == method
    # The CLI's summary line: the reader's counters, then the dead reckoner's.
    assert summary.startswith(df.attrs["reader"]["summary"])
    order = df.attrs["dead_reckoner"]["order"]
    assert f" late={order['late']} reordered={order['reordered']}" in summary
    nav = df.attrs["dead_reckoner"]["navigator"]
    assert f"gnss_accepted={nav['gnss']['accepted']} " in summary


def test_outages_are_dead_reckoned(golden):
    df = deadreckon.replay(golden / "tunnel-4min.log")
    assert {"gnss", "dr"} <= set(df["mode"].astype(str))
    dr = df[df["mode"] == "dr"]
    assert (dr["since_fix_s"] > 2.0).all() and (dr["radius95_m"] > 0).all()
    assert str(df["time"].dtype) == "datetime64[ns, UTC]"
    np.testing.assert_allclose(np.diff(df["t_s"]), 1.0)


def test_options_reach_the_pipeline(cli, drives, tmp_path):
    path = drives[0]
    df = deadreckon.replay(path, gnss_latency_s=0.15, yaw_source="gravity", reorder_window_s=3.0)
    want, _ = cli_replay(cli, path, "--gnss-latency-s", "0.15", "--yaw-source", "gravity", "--reorder-window-s", "3")
    assert_same(df, want)
    base = deadreckon.replay(path)
    assert not np.allclose(base["lat"], df["lat"], rtol=0, atol=1e-9)


def test_smoothing_is_not_there_yet(golden):
    with pytest.raises(NotImplementedError, match="smoothing"):
        deadreckon.replay(golden / "city-2min.log", smooth=True)


@pytest.mark.parametrize(
    "kwargs, args",
    [
        ({"every": 0}, ["--every", "0"]),
        ({"method": "kalman"}, ["--method", "kalman"]),
        ({"format": "xx"}, ["--format", "xx"]),
        ({"mount": "x=q"}, ["--mount", "x=q"]),
        ({"date": "2020-13-01"}, ["--date", "2020-13-01"]),
        ({"reorder_window_s": 100}, ["--reorder-window-s", "100"]),
        ({"yaw_source": "foo"}, ["--yaw-source", "foo"]),
        ({"gnss_latency_s": 5.0}, ["--gnss-latency-s", "5"]),
        ({"time_jump_s": 0}, ["--time-jump-s", "0"]),
    ],
)
def test_bad_arguments_raise_the_clis_message(cli, golden, kwargs, args):
    path = golden / "city-2min.log"
    rc, msg = cli.message("replay", path, *args)
    with pytest.raises(deadreckon.UsageError) as e:
        deadreckon.replay(path, **kwargs)
    assert rc == 2
    assert str(e.value) == msg
    assert isinstance(e.value, ValueError)


def test_unreadable_input_raises_the_clis_message(cli, tmp_path):
    missing = tmp_path / "missing.log"
    rc, msg = cli.message("replay", missing)
    with pytest.raises(deadreckon.InputError) as e:
        deadreckon.replay(missing)
    assert rc == 1 and str(e.value) == msg
    rc, msg = cli.message("replay", tmp_path / "x.log", "--cal", missing)
    with pytest.raises(deadreckon.InputError) as e:
        deadreckon.replay(tmp_path / "x.log", cal=missing)
    assert rc == 1 and str(e.value) == msg
    with pytest.raises(TypeError, match="unexpected keyword"):
        deadreckon.replay(missing, evry=2)
