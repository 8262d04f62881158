"""The calibration file: a round trip keeps everything; bad files give errors naming the key and range."""

import math

import pytest
import tomli_w

from sslcombo.calibration import load_calibration, save_calibration
from sslcombo.calibration.file import from_dict, to_dict
from sslcombo.calibration.model import (BallFit, Calibration, KickerFit, Measured, ModelScore, RedirectFit,
                                        ResponseFit, VisionFit)
from sslcombo.errors import ConfigError
from sslcombo.kick_model import RedirectModel
from sslcombo.profiles import load_robot_profile
from sslcombo.world.ball_model import TwoPhaseBall


def sample() -> Calibration:
    measured = Measured("mujoco", "varied", 3, "f180-2006", "cmrd2006", "2026-01-01T00:00:00+00:00", "0.1.0", 5,
                        300.0, 1800.0, 6.1, 130.0, True)
    vision = VisionFit(60.0, 0.035, 0.1, 0.05, 0.0014, 0.0013)
    ball = BallFit(TwoPhaseBall(name="calibrated", acc_slide=3.9, acc_roll=0.41, k_switch=0.66), 12, 1.4, 4.1, 0.9,
                   0.002, 0.0015, False)
    kicker = (KickerFit("blue", 0, 0.97, 0.0, 0.08, 4), KickerFit("blue", 1, 1.03, 0.1, 0.05, 4))
    redirect = RedirectFit(RedirectModel(-0.3, 1.2, 0.96, settled=True), "settled", RedirectModel(0.2, 0.7, spin_kept=0.9), 0.45, 0.8,
                           30, 5, 4, 10.0, 70.0, 18.0, 115.0, 0.9, 2.5, 0.25, 14.0,
                           (ModelScore("immediate", 15.0, 25.0, 27.0, 0.2), ModelScore("settled", 1.8, 3.0, 4.0, 0.04)))
    response = (ResponseFit("blue", 0, 0.009, 0.035, 0.05, 0.98, 0.0027, 8),
                ResponseFit("blue", 1, 0.010, 0.035, 0.06, 1.01, 0.0028, 8))
    return Calibration(measured, vision, ball, kicker, redirect, response)


def test_round_trip(tmp_path):
    cal = sample()
    path = save_calibration(cal, tmp_path / "sub" / "cal.toml")
    back = load_calibration(path)
    assert back == cal
    assert to_dict(back) == to_dict(cal)
    assert not list(path.parent.glob(".cal.toml.*")), "no temporary file is left behind"


def test_round_trip_without_plant_seed(tmp_path):
    from dataclasses import replace

    cal = sample()
    cal = replace(cal, measured=replace(cal.measured, plant="", plant_seed=None))
    assert load_calibration(save_calibration(cal, tmp_path / "c.toml")) == cal


def test_api_of_the_parts():
    cal = sample()
    k = cal.kicker_of("blue", 1)
    assert k.command_for(k.achieved(3.0)) == pytest.approx(3.0)
    assert k.achieved(0.0) == 0.0 and k.command_for(0.0) == 0.0
    r = cal.response_of("blue", 0).response(load_robot_profile("cmrd2006"), period=0.01)
    assert (r.command_delay, r.time_constant, r.period) == (0.009, 0.05, 0.01)
    assert cal.response_of("blue", 0).latency == pytest.approx(0.044)
    with pytest.raises(ConfigError, match="no kicker for yellow 0"):
        cal.kicker_of("yellow", 0)


def write(tmp_path, doc) -> str:
    p = tmp_path / "bad.toml"
    p.write_text(tomli_w.dumps(doc))
    return str(p)


def doc():
    return to_dict(sample())


@pytest.mark.parametrize("edit, message", [
    (lambda d: d["ball"].pop("acc_roll"), r"\[ball\]: missing key 'acc_roll' \(a finite number in \[0.01, 5\] m/s\^2\)"),
    (lambda d: d["ball"].update(acc_roll="fast"), r"\[ball\]: acc_roll must be a finite number in \[0.01, 5\] m/s\^2, got 'fast'"),
    (lambda d: d["ball"].update(k_switch=math.nan), r"\[ball\]: k_switch must be a finite number in \[0.3, 0.95\], got nan"),
    (lambda d: d["vision"].update(delay=-0.1), r"\[vision\]: delay must be a finite number in \[0, 1\] s, got -0.1"),
    (lambda d: d["redirect"].update(tangential_keep=3.0), r"\[redirect\]: tangential_keep must be a finite number in \[0, 2.5\]"),
    (lambda d: d["redirect"]["immediate"].update(normal_damping=1.5), r"\[redirect.immediate\]: normal_damping must be .* \[0, 1\]"),
    (lambda d: d["kicker"][0].update(team="red"), r"\[\[kicker\]\] #1: team must be one of \['blue', 'yellow'\], got 'red'"),
    (lambda d: d["kicker"][1].update(id=0), r"\[\[kicker\]\] has robots \[\('blue', 0\)\] more than once"),
    (lambda d: d["response"][0].update(steps=2.5), r"\[\[response\]\] #1: steps must be an integer in \[1, 1e\+06\], got 2.5"),
    (lambda d: d["measured"].update(complete="yes"), r"\[measured\]: complete must be true or false"),
    (lambda d: d.update(response=[]), r"\[\[response\]\] must be a non-empty array of tables"),
    (lambda d: d.pop("vision"), r"\[vision\] must be a table, got None"),
    (lambda d: d["ball"].update(colour="white"), r"\[ball\]: unknown keys \['colour'\]"),
    (lambda d: d.update(format_version=2), r"format_version must be 1 \(this sslcombo reads version 1 only\), got 2"),
    (lambda d: d.update(format="sslcombo-scenario"), r"format must be 'sslcombo-calibration', got 'sslcombo-scenario'"),
])
def test_bad_files_name_the_key_and_the_expected_range(tmp_path, edit, message):
    d = doc()
    edit(d)
    with pytest.raises(ConfigError, match=message):
        load_calibration(write(tmp_path, d))


def test_not_toml_and_missing_file(tmp_path):
    p = tmp_path / "x.toml"
    p.write_text("this is = = not toml")
    with pytest.raises(ConfigError, match="is not valid TOML"):
        load_calibration(p)
    with pytest.raises(ConfigError, match="does not exist"):
        load_calibration(tmp_path / "none.toml")


def test_save_refuses_what_it_could_not_load(tmp_path):
    from dataclasses import replace

    cal = sample()
    bad = replace(cal, vision=replace(cal.vision, delay=math.inf))
    with pytest.raises(ConfigError, match="delay must be a finite number"):
        save_calibration(bad, tmp_path / "c.toml")
    assert not (tmp_path / "c.toml").exists()
    assert from_dict(to_dict(cal)) == cal


def test_the_data_type_imports_nothing_of_the_simulator_or_the_routine():
    import subprocess
    import sys

    code = ("import sys, sslcombo.calibration as c; c.load_calibration; "
            "bad = sorted(m for m in sys.modules if m.startswith(('sslcombo.sim', 'sslcombo.calibration.routine', "
            "'sslcombo.calibration.embedded', 'mujoco', 'scipy'))); print(bad); sys.exit(1 if bad else 0)")
    res = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert res.returncode == 0, res.stdout + res.stderr
