"""read_fixes(): the rows of `deadreckon fixes`, at full precision, and its accounting."""

import io

import numpy as np
import pandas as pd
import pytest

import deadreckon


def cli_fixes(cli, *args):
    _, out, err = cli("fixes", *args)
    return pd.read_csv(io.StringIO(out)), err.strip().splitlines()[-1]


def same_as_cli(df, want):
    assert len(df) == len(want) > 0
    assert list(df.columns[:10]) == list(want.columns)
    t = pd.to_datetime(want["time"], utc=True)
    dt = (df["time"] - t).abs()
    assert (dt < pd.Timedelta("1ms")).all()
    for col, decimals in [("lat", 9), ("lon", 9), ("alt_m", 3), ("speed_mps", 3), ("course_deg", 3), ("sigma_m", 3)]:
        got, exp = df[col].to_numpy(float), want[col].to_numpy(float)
        assert np.array_equal(np.isnan(got), np.isnan(exp)), col
        ok = ~np.isnan(exp)
        assert np.all(np.abs(got[ok] - exp[ok]) <= 0.5 * 10.0**-decimals + 1e-12), col
    assert (df["fix"].astype(str).to_numpy() == want["fix"].astype(str).to_numpy()).all()
    assert df["sats"].astype("float").fillna(-1).tolist() == want["sats"].fillna(-1).tolist()
    np.testing.assert_allclose(df["hdop"].to_numpy(float), want["hdop"].to_numpy(float), rtol=1e-15)


def test_nmea_with_rejected_lines(cli, golden):
    path = golden / "hazards.nmea"
    df = deadreckon.read_fixes(path)
    want, summary = cli_fixes(cli, path)
    same_as_cli(df, want)
    assert str(df["time"].dtype) == "datetime64[ns, UTC]"
    r = df.attrs["reader"]
    assert r["summary"] == summary
    assert r["rejected"] > 0 and sum(r["rejected_by_reason"].values()) == r["rejected"]
    assert r["lines"] == r["accepted"] + r["rejected"]
    assert r["examples"] and all(isinstance(line, int) for line, _, _ in r["examples"])


def test_own_log_and_reader_options(cli, drives):
    df = deadreckon.read_fixes(drives[0])
    want, summary = cli_fixes(cli, drives[0])
    same_as_cli(df, want)
    assert df.attrs["reader"]["summary"] == summary
    assert np.all(np.diff(df["t_s"]) > 0)
    with pytest.raises(deadreckon.UsageError, match=r"^--uere-m 0: want a positive number$"):
        deadreckon.read_fixes(drives[0], uere_m=0)


def test_missing_file_is_an_input_error(cli, tmp_path):
    missing = tmp_path / "nope.log"
    rc, msg = cli.message("fixes", missing)
    with pytest.raises(deadreckon.InputError) as e:
        deadreckon.read_fixes(missing)
    assert rc == 1 and str(e.value) == msg
    assert isinstance(e.value, OSError)
