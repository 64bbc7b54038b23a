"""deadreckon.fleet: the drift benchmark over many logs, locally and on Dask."""

import json
import math
import subprocess
import sys

import pandas as pd
import pytest

import deadreckon
from deadreckon.fleet import drift_many

FIGURES = ["count", "err_end_median_m", "err_end_max_m", "err_mean_m", "d_over_s_median_pct", "d_over_s_p95_pct", "cep50_m", "cep95_m", "heading_err_rms_deg", "consistency"]


@pytest.fixture(scope="module")
def fleet(drives, tmp_path_factory):
    """Three drives, a missing log and a file that is no log."""
    d = tmp_path_factory.mktemp("fleet")
    junk = d / "junk.log"
    junk.write_bytes(b"\x00\x01 not a log \xff\n" * 50)
    return [*drives, str(d / "missing.log"), str(junk)]


@pytest.fixture(scope="module")
def dask_client():
    from distributed import Client, LocalCluster

    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, dashboard_address=":0") as cluster, Client(cluster) as client:
        yield client


def same(a, b):
    return (a is None and b is None) or (isinstance(a, float) and isinstance(b, float) and math.isnan(a) and math.isnan(b)) or a == b


def check_against_cli(df, cli, logs, outages, tmp_path):
    for log in logs:
        out = tmp_path / "one.json"
        cli("drift", log, "--outage", ",".join(str(o) for o in outages), "--json", out)
        want = json.loads(out.read_text())
        rows = df[df["log"] == log]
        # The default methods are the CLI's: the navigators and the smoother.
        assert list(rows["method"].unique()) == list(deadreckon.DRIFT_METHODS)
        assert len(rows) == len(deadreckon.DRIFT_METHODS) * len(outages)
        for _, r in rows.iterrows():
            s = want["methods"][r["method"]][str(int(r["outage_s"]))]
            for k in FIGURES:
                v = r[k]
                v = None if (isinstance(v, float) and math.isnan(v)) else v
                assert same(v, s[k]), (log, r["method"], k, v, s[k])
            for t, v in s["err_at_s"].items():
                got = r[f"err_at_s.{t}"]
                assert same(None if isinstance(got, float) and math.isnan(got) else got, v)


def test_local_engine_gives_the_clis_figures_and_error_rows(cli, fleet, tmp_path):
    df = drift_many(fleet, outages=(30, 60), engine="local")
    assert list(df.columns[:3]) == ["log", "method", "outage_s"] and df.columns[-1] == "error"
    assert {"count", "err_end_median_m", "d_over_s_median_pct", "d_over_s_p95_pct", "cep50_m", "err_at_s.10"} <= set(df.columns)
    ok = df[df["error"].isna()]
    assert list(ok["log"].unique()) == fleet[:3]
    assert len(ok) == 3 * 5 * 2
    check_against_cli(ok, cli, fleet[:3], (30, 60), tmp_path)
    bad = df[df["error"].notna()].set_index("log")
    assert set(bad.index) == set(fleet[3:])
    _, msg = cli.message("drift", fleet[3])
    assert bad.loc[fleet[3], "error"] == msg
    _, msg = cli.message("drift", fleet[4])
    assert bad.loc[fleet[4], "error"] == msg


def test_dask_gives_the_same_frame(fleet, dask_client):
    local = drift_many(fleet, outages=(60,), methods=["fusion", "paper"], engine="local")
    on_dask = drift_many(fleet, outages=(60,), methods=["fusion", "paper"], client=dask_client)
    pd.testing.assert_frame_equal(local, on_dask)
    assert set(on_dask["method"].dropna()) == {"fusion", "paper"}


def test_a_local_cluster_is_started_when_no_client_is_given(fleet):
    df = drift_many(fleet[:2], outages=60, methods="hold", workers=2)
    assert len(df) == 2 and df["error"].isna().all()


def test_bad_arguments_fail_before_any_log(fleet):
    with pytest.raises(deadreckon.UsageError, match="--outage"):
        drift_many(fleet, outages=(0,), engine="local")
    with pytest.raises(deadreckon.UsageError, match="invalid value 'kalman'"):
        drift_many(fleet, methods=["kalman"], engine="local")
    with pytest.raises(deadreckon.UsageError, match="engine"):
        drift_many(fleet, engine="spark")


def test_the_shell_command(fleet, tmp_path, drives):
    folder = str(drives[0]).rsplit("/", 1)[0]
    for out in ("r.parquet", "r.csv"):
        p = subprocess.run(
            [sys.executable, "-m", "deadreckon.fleet", f"{folder}/city-*.log", fleet[3], fleet[4], "--outage", "60", "--engine", "local", "--out", str(tmp_path / out)],
            capture_output=True,
            text=True,
        )
        assert p.returncode == 0, p.stderr
        df = pd.read_parquet(tmp_path / out) if out.endswith("parquet") else pd.read_csv(tmp_path / out)
        assert sorted(df["log"].unique()) == sorted(fleet)
        assert df["error"].notna().sum() == 2
        assert "missing.log: " in p.stderr and "junk.log: " in p.stderr
        assert "5 logs, 3 scored, 2 failed" in p.stderr
    # Nothing scored: status 1; bad arguments: 2.
    p = subprocess.run([sys.executable, "-m", "deadreckon.fleet", fleet[3], "--engine", "local"], capture_output=True, text=True)
    assert p.returncode == 1 and "0 scored" in p.stderr
    p = subprocess.run([sys.executable, "-m", "deadreckon.fleet", fleet[0], "--outage", "0", "--engine", "local"], capture_output=True, text=True)
    assert p.returncode == 2 and "--outage: 0 s is out of (0, 3600]" in p.stderr
