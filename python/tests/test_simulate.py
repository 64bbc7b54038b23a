"""simulate(): the CLI's log byte for byte, or the same records as dicts."""

import pytest

import deadreckon


def test_the_written_log_is_the_clis_byte_for_byte(cli, tmp_path):
    ours = deadreckon.simulate("tunnel", minutes=2, seed=3, gnss_hz=5, out=tmp_path / "py.log")
    cli("simulate", "tunnel", "--minutes", "2", "--seed", "3", "--gnss-hz", "5", "--out", tmp_path / "cli.log")
    assert ours == str(tmp_path / "py.log")
    assert (tmp_path / "py.log").read_bytes() == (tmp_path / "cli.log").read_bytes()


def test_records_are_the_logs_records(tmp_path):
    recs = deadreckon.simulate("city", minutes=1, seed=4)
    path = deadreckon.simulate("city", minutes=1, seed=4, out=tmp_path / "c.log")
    lines = [l for l in open(path) if not l.startswith("#")]
    assert len(recs) == len(lines) > 3000
    kinds = {r["kind"] for r in recs}
    assert kinds == {"fix", "mag", "acc", "gyr", "spd", "truth"}
    fix = next(r for r in recs if r["kind"] == "fix")
    assert fix["utc"].tzinfo is not None and 48 < fix["lat_deg"] < 49 and fix["fix"] == "gps"
    # The same drive for the same seed; another for another.
    assert deadreckon.simulate("city", minutes=1, seed=4)[:50] == recs[:50]
    assert deadreckon.simulate("city", minutes=1, seed=5)[:50] != recs[:50]


def test_bad_arguments_are_refused_with_the_clis_message(cli):
    _, msg = cli.message("simulate", "--minutes", "0")
    with pytest.raises(deadreckon.UsageError, match=r"^--minutes must be in \(0, 240\], got 0$"):
        deadreckon.simulate(minutes=0)
    assert msg == "--minutes must be in (0, 240], got 0"
    _, msg = cli.message("simulate", "moon")
    with pytest.raises(deadreckon.UsageError) as e:
        deadreckon.simulate("moon")
    assert str(e.value) == msg
    with pytest.raises(TypeError, match="unexpected keyword argument"):
        deadreckon.simulate(minute=3)
