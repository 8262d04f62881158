"""``sslcombo calibrate`` as a user runs it: the table it prints and the file it writes."""

from click.testing import CliRunner

from sslcombo.calibration import load_calibration
from sslcombo.cli import main


def test_calibrate_prints_a_table_and_writes_a_file(tmp_path):
    out = tmp_path / "cal.toml"
    res = CliRunner().invoke(main, ["calibrate", "--plant", "exact", "--robots", "2", "--quiet", "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert "robot      kick gain" in res.output and f"wrote {out}" in res.output
    assert "held out (k-fold), settled direction" in res.output
    cal = load_calibration(out)
    assert cal.measured.target == "mujoco" and cal.measured.plant == "exact" and cal.measured.complete
    assert [k.key for k in cal.kicker] == [("blue", 0), ("blue", 1)]


def test_too_small_a_budget_is_a_clear_error(tmp_path):
    res = CliRunner().invoke(main, ["calibrate", "--quiet", "--sim-time-cap", "5", "--out", str(tmp_path / "c.toml")])
    assert res.exit_code == 1 and "budget" in res.output, res.output
    assert not (tmp_path / "c.toml").exists()
