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
    assert summary.endswith(f" mount={df.attrs['mount']}")
    assert df.attrs["smooth"] is False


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


@pytest.mark.parametrize("log, every", [("tunnel-4min.log", 1.0), ("city-2min.log", 0.5)])
def test_smoothing_gives_the_numbers_of_replay_smooth(cli, golden, log, every):
    path = golden / log
    df = deadreckon.replay(path, smooth=True, every=every)
    want, summary = cli_replay(cli, path, "--smooth", "--every", every)
    assert_same(df, want)
    assert df.attrs["smooth"] is True
    assert summary.endswith(f" mount={df.attrs['mount']}")
    # The smoother moves the estimates inside the outages, not the grid or the modes.
    forward = deadreckon.replay(path, every=every)
    assert (forward["t_s"].to_numpy() == df["t_s"].to_numpy()).all()
    assert (forward["mode"].astype(str) == df["mode"].astype(str)).all()
    assert not np.allclose(forward["lat"], df["lat"], rtol=0, atol=1e-9)


def test_smoothing_a_simulated_drive_with_options(cli, drives):
    path = drives[2]
    df = deadreckon.replay(path, smooth=True, gnss_latency_s=0.15, every=2.0)
    want, _ = cli_replay(cli, path, "--smooth", "--gnss-latency-s", "0.15", "--every", "2")
    assert_same(df, want)


def test_the_mounting_is_found_and_reported_as_the_cli(cli, drives):
    path = drives[0]
    df = deadreckon.replay(path)
    _, _, err = cli("replay", path)
    lines = err.strip().splitlines()
    assert lines[-1].endswith(f" mount={df.attrs['mount']}")
    assert df.attrs["warnings"] == [l for l in lines if l.startswith("warning:")]
    fixed = deadreckon.replay(path, mount="x=x,y=y,z=z")
    want, summary = cli_replay(cli, path, "--mount", "x=x,y=y,z=z")
    assert_same(fixed, want)
    assert summary.endswith(f" mount={fixed.attrs['mount']}")
    auto = deadreckon.replay(path, mount=" AUTO ")
    assert (auto["lat"].to_numpy() == df["lat"].to_numpy()).all()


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
        ({"smooth": True, "method": "paper"}, ["--smooth", "--method", "paper"]),
        ({"smooth": True, "gnss_latency_s": 5.0}, ["--smooth", "--gnss-latency-s", "5"]),
        ({"smooth": True, "reorder_window_s": 100}, ["--smooth", "--reorder-window-s", "100"]),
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
