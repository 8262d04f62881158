"""What the experiment commands print: a quick refusal of a huge trial count, plain progress lines
with a time estimate off a terminal, a legend under the table, every file written named, and the
package versions in the result file."""

from __future__ import annotations

import io
import json
import time

from click.testing import CliRunner

from sslcombo.cli import main
from sslcombo.errors import ConfigError
from sslcombo.experiments.montecarlo import run_trials
from sslcombo.experiments.progress import TrialProgress, duration_text
from sslcombo.scenario import MAX_TRIALS, load_scenario


def test_a_huge_trial_count_is_refused_at_once(tmp_path):
    t0 = time.perf_counter()
    res = CliRunner().invoke(main, ["run", "experiment-1", "--trials", "1000000000000", "--out", str(tmp_path)])
    assert time.perf_counter() - t0 < 1.0
    assert res.exit_code != 0 and f"1<=x<={MAX_TRIALS}" in res.output
    t0 = time.perf_counter()
    try:  # the library refuses it too, before it builds the list of trials
        run_trials(load_scenario("experiment-1"), tmp_path / "big", trials=10**12)
    except ConfigError as exc:
        assert str(MAX_TRIALS) in str(exc) and "1000000000000" in str(exc)
    else:
        raise AssertionError("10**12 trials were accepted")
    assert time.perf_counter() - t0 < 1.0


class Clock:
    def __init__(self):
        self.t = 100.0

    def __call__(self):
        return self.t


def test_plain_progress_lines_say_how_long_is_left():
    out, clock = io.StringIO(), Clock()
    p = TrialProgress("exp", 40, done=10, goals=3, todo=30, workers=2, stream=out, clock=clock)
    for k in range(30):
        clock.t += 3.0 if k % 2 else 0.0  # two workers: a pair of trials every 3 s
        p.advance(goal=k % 3 == 0)
    p.close()
    lines = out.getvalue().splitlines()
    assert lines[0] == "exp: running 30 trials (10 of 40 already in the journal) on 2 worker(s)"
    # after the first wave (2 trials, 3 s): 1.5 s a trial -> 45 s for 30 trials, 42 s left
    assert lines[1] == "exp: estimated 45 s for 30 trials (from the first 2; 42 s left)"
    assert "exp: 12/40 trials, 4 goals, 3 s so far, about 42 s left" in lines
    assert lines[-1] == "exp: 40/40 trials, 13 goals, 45 s so far, done"
    assert 5 <= len(lines) <= 15  # a line per tenth, not one per trial
    assert duration_text(3725) == "1 h 02 min" and duration_text(65) == "1 min 05 s"


def test_run_prints_progress_a_legend_and_every_file(tmp_path):
    sc = tmp_path / "short.toml"
    sc.write_text(SHORT_SCENARIO)
    out = tmp_path / "out"
    res = CliRunner().invoke(main, ["run", str(sc), "--trials", "2", "--workers", "1", "--record", "1",
                                    "--out", str(out)])
    assert res.exit_code == 0, res.output
    text = " ".join(res.output.split())  # rich wraps at 80 columns
    assert "short: running 2 trials on 1 worker(s)" in text and "short: 2/2 trials" in text
    assert "miss = missed redirect" in text and "t/o = timeout" in text and "int = intercepted" in text
    joined = res.output.replace("\n", "")
    for name in ("result.json", "result.md", "short-trajectories.png"):
        assert str(out / name) in joined and (out / name).is_file()
    doc = json.loads((out / "result.json").read_text())
    assert doc["versions"]["mujoco"] and doc["versions"]["numpy"] and doc["versions"]["python"]


SHORT_SCENARIO = """name = "short"
timeout = 1.5
[robots]
A = { x = 0.05, y = -0.95 }
B = { x = 1.35, y = -0.95 }
C = { x = 1.35, y = 0.35 }
[[opponents]]
kind = "stationary-goalie"
x = 2.33
y = 0.0
[speeds]
pass = 2.5
redirect = 2.5
shot = 4.0
"""
