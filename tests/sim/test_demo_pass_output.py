"""``sslcombo demo-pass`` prints its events for people: rounded numbers with units, no Python dicts."""

import re

from click.testing import CliRunner

from sslcombo.cli import main
from sslcombo.sim.cli import detail_text


def test_event_details_are_rounded_and_readable():
    text = detail_text({"mode": "on_contact", "commanded_speed": 2.0, "speed": 2.0171234567, "direction": -3.14159,
                        "pos": [0.8986409874391903, -0.019817301069080577], "t_trigger": 0.91,
                        "v_in": [1.0, 2.0], "face": True})
    assert text == ("on contact, at 2.02 m/s, (commanded 2.00 m/s), towards -180.0 deg, "
                    "ball at (0.899, -0.020) m, triggered at 0.910 s, on the kicker face")


def test_demo_pass_prints_no_raw_dicts_or_long_floats():
    res = CliRunner().invoke(main, ["demo-pass"])
    assert res.exit_code == 0, res.output
    assert "{" not in res.output and "'" not in res.output
    assert not re.search(r"\d\.\d{4,}", res.output), res.output
    assert "kick" in res.output and "m/s" in res.output
