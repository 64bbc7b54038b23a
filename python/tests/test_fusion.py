"""Fusion: the fusion filter behind the crate's DeadReckoner, fed from Python."""

import math
import warnings

import numpy as np
import pytest

import deadreckon

LAT0, LON0 = 48.137, 11.575
M_PER_DEG_LAT = 111_200.0


def north(t, v=10.0):
    """Latitude of a car driving north at v m/s from (LAT0, LON0)."""
    return LAT0 + v * t / M_PER_DEG_LAT


def test_a_straight_drive_and_an_outage():
    f = deadreckon.Fusion()
    assert f.estimate(0.0) is None and f.learned() is None
    for i in range(60):
        t = float(i)
        f.push_speed(t + 0.05, 10.0)
        f.push_yaw_rate(t + 0.05, 0.0)
        f.push_heading(t + 0.05, 0.0, true_north=True)
        f.push_fix(t + 0.5, north(t + 0.5), LON0, sigma_m=2.0, speed_mps=10.0, course_deg=0.0)
    e = f.estimate(60.0)
    assert e["mode"] == "gnss"
    assert set(e) == {"time", "lat", "lon", "heading_deg", "speed_mps", "sigma_e_m", "sigma_n_m", "radius95_m", "mode", "since_fix_s", "dist_since_fix_m", "t_s"}
    assert abs(e["lat"] - north(60.0)) * M_PER_DEG_LAT < 5.0
    # 30 s without GNSS: speed and heading carry it.
    for i in range(60, 90):
        t = float(i)
        f.push_speed(t + 0.05, 10.0)
        f.push_heading(t + 0.05, 0.0, true_north=True)
    e = f.estimate(90.0)
    assert e["mode"] == "dr" and e["since_fix_s"] > 29.0
    err_m = math.hypot((e["lat"] - north(90.0)) * M_PER_DEG_LAT, (e["lon"] - LON0) * M_PER_DEG_LAT * math.cos(math.radians(LAT0)))
    assert err_m < 10.0 < 300.0 < e["dist_since_fix_m"] + 1.0
    assert err_m < e["radius95_m"]
    learned = f.learned()
    assert abs(learned["speed_scale"] - 1.0) < 0.02 and len(learned["deviation_deg"]) == 4
    s = f.stats()
    assert s["navigator"]["gnss"]["accepted"] > 50 and s["order"]["late"] == 0
    # A good drive demotes no stream; the keys are there for every source.
    for src in ("heading", "speed", "yaw_rate"):
        n = s["navigator"][src]
        assert (n["demoted"], n["demotions"], n["demoted_now"]) == (0, 0, False)


def test_records_give_the_replays_estimates(tmp_path):
    """Every record up to a grid time pushed as dicts gives the replay's row at that time,
    bit for bit: the same pipeline, the same filter."""
    path = deadreckon.simulate("city", minutes=3, seed=8, out=tmp_path / "c.log")
    records = deadreckon.simulate("city", minutes=3, seed=8)
    df = deadreckon.replay(path)
    for t in (40.0, 95.0, 150.0):
        f = deadreckon.Fusion()
        n = f.push_records([r for r in records if r["t_s"] <= t])
        assert n > 1000
        e = f.estimate(t)
        row = df[df["t_s"] == t].iloc[0]
        for k in ("lat", "lon", "heading_deg", "speed_mps", "sigma_e_m", "sigma_n_m", "radius95_m", "since_fix_s", "dist_since_fix_m"):
            assert e[k] == row[k], (t, k)
        assert e["mode"] == row["mode"]
        assert abs((row["time"].to_pydatetime() - e["time"]).total_seconds()) < 1e-6


def test_numpy_arrays_and_the_late_warning():
    t = np.arange(0.0, 60.0, 0.1)
    f = deadreckon.Fusion()
    fixes = f.push_fixes(t[::10] + 0.5, north(t[::10] + 0.5), np.full(60, LON0), sigma_m=np.full(60, 2.0), speed_mps=np.full(60, 10.0), course_deg=np.zeros(60))
    assert fixes > 50
    # The whole speed stream after the fixes: most of it is older than the reorder window.
    with pytest.warns(RuntimeWarning, match="reorder window"):
        f.push_speeds(t, np.full(t.size, 10.0, dtype=np.float32))
    assert f.stats()["order"]["late"] > 500
    # Interleaved in time, nothing is late.
    g = deadreckon.Fusion()
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for i in range(60):
            sl = slice(10 * i, 10 * i + 10)
            g.push_speeds(t[sl], [10.0] * 10)
            g.push_yaw_rates(t[sl], np.zeros(10))
            g.push_headings(t[sl], np.zeros(10), true_north=True)
            g.push_fix(t[10 * i] + 0.5, north(t[10 * i] + 0.5), LON0, sigma_m=2.0)
    assert g.stats()["order"]["late"] == 0
    assert g.estimate(60.0)["mode"] == "gnss"
    with pytest.raises(ValueError, match="one value per time"):
        g.push_speeds([1.0, 2.0], [1.0])


def test_settings_by_the_librarys_names():
    f = deadreckon.Fusion(gnss_latency_s=0.15, speed_sigma_mps=0.2, heading_bias_init_deg=2.0, disturbed_heading=3.0, reorder_window_s=2.0, yaw_source="gravity")
    assert "Fusion(" in repr(f)
    with pytest.raises(deadreckon.UsageError, match="gnss_latency_s"):
        deadreckon.Fusion(gnss_latency_s=-1.0)
    with pytest.raises(deadreckon.UsageError, match="reorder-window-s"):
        deadreckon.Fusion(reorder_window_s=100.0)
    with pytest.raises(TypeError, match="unexpected keyword argument.*gnss_latency"):
        deadreckon.Fusion(gnss_latency=0.1)
    with pytest.raises(TypeError, match="must be a number"):
        deadreckon.Fusion(speed_sigma_mps="fast")


def test_bad_records_are_refused_clearly():
    f = deadreckon.Fusion()
    with pytest.raises(ValueError, match="kind"):
        f.push_record({"kind": "lidar", "t_s": 1.0})
    with pytest.raises(KeyError, match="mps"):
        f.push_record({"kind": "spd", "t_s": 1.0})
    # A NaN sample is counted, not fused, and nothing breaks.
    assert f.push_speed(1.0, float("nan")) is False
    assert f.stats()["pipeline"]["invalid_sensor"] == 1
