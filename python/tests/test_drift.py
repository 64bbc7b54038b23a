"""drift(): the same object as `deadreckon drift [FILE] --json`."""

import json

import pytest

import deadreckon


def cli_json(cli, tmp_path, *args):
    out = tmp_path / "drift.json"
    cli("drift", *args, "--json", out)
    return json.loads(out.read_text())


def test_a_log_gives_the_clis_json(cli, drives, tmp_path):
    ours = deadreckon.drift(drives[0], outages=(30, 60))
    want = cli_json(cli, tmp_path, drives[0], "--outage", "30,60")
    assert ours == want
    assert ours["outages"] >= 2
    fusion = ours["methods"]["fusion"]["60"]
    assert fusion["count"] >= 1 and fusion["d_over_s_median_pct"] is not None
    # The default is the CLI's: every navigator, then the smoother.
    assert set(ours["methods"]) == set(deadreckon.DRIFT_METHODS)
    assert deadreckon.DRIFT_METHODS == (*deadreckon.METHODS, "smoothed")
    smoothed = ours["methods"]["smoothed"]["60"]
    assert smoothed["count"] == fusion["count"] and smoothed["err_mean_m"] is not None


def test_smoothed_among_the_methods(cli, drives, tmp_path):
    ours = deadreckon.drift(drives[2], outages=(30,), methods=["hold", "Smoothed", "fusion"])
    want = cli_json(cli, tmp_path, drives[2], "--outage", "30", "--methods", "hold,Smoothed,fusion")
    assert ours == want
    assert set(ours["methods"]) == {"hold", "fusion", "smoothed"}
    alone = deadreckon.drift(drives[2], outages=(30,), methods="smoothed")
    assert alone == cli_json(cli, tmp_path, drives[2], "--outage", "30", "--methods", "smoothed")
    assert list(alone["methods"]) == ["smoothed"]


def test_sensors_and_mount_as_the_cli_takes_them(cli, drives, tmp_path):
    ours = deadreckon.drift(drives[0], outages=(60,), methods="fusion,cv", sensors="gnss,speed,gyro", mount="x=x,y=y,z=z")
    want = cli_json(cli, tmp_path, drives[0], "--outage", "60", "--methods", "fusion,cv", "--sensors", "gnss,speed,gyro", "--mount", "x=x,y=y,z=z")
    assert ours == want
    sim = deadreckon.drift(outages=(60,), methods="fusion", scenario="city", minutes=6, sensors="gnss,gyro")
    assert sim == cli_json(cli, tmp_path, "--outage", "60", "--methods", "fusion", "--scenario", "city", "--minutes", "6", "--sensors", "gnss,gyro")


def test_options_and_methods_as_the_cli_takes_them(cli, drives, tmp_path):
    ours = deadreckon.drift(drives[1], outages="45", methods="paper, HOLD", seed=3, every=2.0)
    want = cli_json(cli, tmp_path, drives[1], "--outage", "45", "--methods", "paper, HOLD", "--seed", "3", "--every", "2")
    assert ours == want
    assert set(ours["methods"]) == {"paper", "hold"}


def test_a_simulated_drive_without_a_path(cli, tmp_path):
    ours = deadreckon.drift(outages=[60], methods=["fusion", "paper"], scenario="city", minutes=6, seed=2)
    want = cli_json(cli, tmp_path, "--outage", "60", "--methods", "fusion,paper", "--scenario", "city", "--minutes", "6", "--seed", "2")
    assert ours == want and ours["outages"] >= 1



def test_a_drive_that_cannot_be_calibrated_warns_as_the_cli_and_goes_on(cli, tmp_path):
    # Highway seed 2: the calibration fitted from the drive itself is not an ellipse.
    args = ["--outage", "30", "--methods", "fusion", "--scenario", "highway", "--minutes", "6", "--seed", "2"]
    with pytest.warns(RuntimeWarning) as caught:
        ours = deadreckon.drift(outages=[30], methods=["fusion"], scenario="highway", minutes=6, seed=2)
    status, _, err = cli("drift", *args)
    assert status == 0
    warned = [l for l in err.splitlines() if l.startswith("warning: seed 2:")]
    assert warned and warned == [str(w.message) for w in caught]
    assert ours == cli_json(cli, tmp_path, *args) and ours["outages"] >= 1

@pytest.mark.parametrize(
    "kwargs, args",
    [
        ({"outages": 0}, ["--outage", "0"]),
        ({"outages": "x"}, ["--outage", "x"]),
        ({"outages": ()}, ["--outage", ""]),
        ({"methods": ["kalman"]}, ["--methods", "kalman"]),
        ({"methods": ","}, ["--methods", ","]),
        ({"every": 100}, ["--every", "100"]),
        ({"drives": 2}, ["--drives", "2"]),
        ({"methods": "fusion,rts"}, ["--methods", "fusion,rts"]),
        ({"sensors": "speed,gyro"}, ["--sensors", "speed,gyro"]),
        ({"sensors": "gnss,radar"}, ["--sensors", "gnss,radar"]),
        ({"mount": "x=q"}, ["--mount", "x=q"]),
    ],
)
def test_bad_arguments_raise_the_clis_message(cli, drives, kwargs, args):
    rc, msg = cli.message("drift", drives[0], *args)
    with pytest.raises(deadreckon.UsageError) as e:
        deadreckon.drift(drives[0], **kwargs)
    assert rc == 2 and str(e.value) == msg


@pytest.mark.parametrize(
    "kwargs, args",
    [
        ({"scenario": "moon"}, ["--scenario", "moon"]),
        ({"sim_cal": "foo"}, ["--sim-cal", "foo"]),
        ({"minutes": 0}, ["--minutes", "0"]),
        ({"cal": "x.json"}, ["--cal", "x.json"]),
        ({"drives": 101}, ["--drives", "101"]),
    ],
)
def test_bad_simulation_arguments_raise_the_clis_message(cli, kwargs, args):
    rc, msg = cli.message("drift", *args)
    with pytest.raises(deadreckon.UsageError) as e:
        deadreckon.drift(**kwargs)
    assert rc == 2 and str(e.value) == msg


def test_a_log_without_fixes_and_a_missing_log(cli, tmp_path):
    empty = tmp_path / "empty.log"
    empty.write_text("0.0,SPD,1.0\n0.1,SPD,1.0\n")
    rc, msg = cli.message("drift", empty)
    with pytest.raises(deadreckon.UsageError) as e:
        deadreckon.drift(empty)
    assert rc == 2 and str(e.value) == msg == "no GNSS fixes in the input: nothing to withhold"
    rc, msg = cli.message("drift", tmp_path / "missing.log")
    with pytest.raises(deadreckon.InputError) as e:
        deadreckon.drift(tmp_path / "missing.log")
    assert rc == 1 and str(e.value) == msg
