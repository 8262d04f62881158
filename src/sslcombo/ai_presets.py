"""Which AI plays: ``ours`` (today's), or ``paper-2006`` (the system the paper describes), with
any of our improvements switched on one by one (``paper-2006+redirect-compensation``).

A scenario names it (``ai = "paper-2006"``), the command line overrides it (``--ai``). An AI is
a set of play parameters (``stp.params.PlayParams``) plus whether the world model predicts our
robots through their response model and through its own kicks. ``paper-2006`` is built from the paper's text and nothing
else; each of its settings says which sentence it comes from, and where the text leaves a choice
open, the plainest one is made (docs/experiments.md, "The paper's system"). No setting was
chosen by looking at a Table 1 outcome.

The improvements (``IMPROVEMENTS``), each one of ours that ``paper-2006`` lacks:

- ``redirect-compensation``: B and C aim by inverting the redirect law from where they will be
  at contact, instead of facing the target;
- ``response-model``: the world model predicts our robots through their response (radio delay,
  drive lag, limits), instead of assuming a command is followed at once;
- ``meeting-search``: in the ``along-pass-line`` mode B meets the ball at the earliest point its
  kicker can reach in time (bang-bang), instead of the point of the path nearest it;
- ``ball-aware-pass-test``: the selection's pass test asks whether an opponent reaches the
  ball's path before the ball, instead of the literal dominant-region test;
- ``bang-bang-arrival``: the dominant region's arrival model is our bang-bang one, instead of
  the paper's Eq. 2;
- ``own-kick-prediction``: the world model predicts the ball through our own armed kickers
  before vision shows the kick (``world.own_kicks``, latency compensation), instead of knowing
  only what vision has shown (the paper's B "measures the ball with vision");
- ``finish-choice``: C's finish is chosen from the measured finish table (``stp.finish_choice``:
  receive, then shoot, where that clearly does better at C's turn), instead of always the
  one-touch shot.

Calibration (``calibration = "auto"``) is the scenario's own setting, not part of an AI: the
ablation switches it on as one more row.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from .errors import ConfigError

BASES = ("ours", "paper-2006")

#: the paper-2006 AI's play parameters, each with the text it comes from
PAPER_2006 = {
    # sec. 4.4 Step 2: "The robot B turns to the robot C"; Step 4: C "kicks the ball toward the
    # goal mouth". The kick direction is the heading; nothing compensates for the incoming ball.
    "kick_aim": "face-target",
    # sec. 3 Steps 3-4: the meeting point and time from the measured ball velocity, B moves there;
    # sec. 5.3's first control "moves on the pass line back and forth": the point of the predicted
    # path nearest B's kicker (no model of how fast B gets there; the perpendicular control is
    # the crossing with the line M, geometric in both AIs)
    "meeting_rule": "geometric",
    # sec. 4.4: "if (Pass line is in the dominant region of the teammate)": the literal test ...
    "pass_test": "region",
    # ... with the dominant region of sec. 4.2, arrival times from Eq. 2
    "region_model": "paper",
    # sec. 4.4 Step 4: C kicks the ball toward the goal mouth, a direct play (one touch)
    "c_finish": "one-touch",
}

#: improvement -> (play parameters it sets, the world-model prediction it switches on or None)
IMPROVEMENTS = {
    "redirect-compensation": ({"kick_aim": "redirect-model"}, None),
    "response-model": ({}, "predict_response"),
    "meeting-search": ({"meeting_rule": "search"}, None),
    "ball-aware-pass-test": ({"pass_test": "ball-aware"}, None),
    "bang-bang-arrival": ({"region_model": "bang-bang"}, None),
    "own-kick-prediction": ({}, "predict_kicks"),
    "finish-choice": ({"c_finish": "auto"}, None),
}


@dataclass(frozen=True, slots=True)
class AiSystem:
    """One AI: its name, the play parameters it sets, and what its world model predicts."""

    name: str
    params: dict = field(default_factory=dict)  #: PlayParams fields it sets (the rest: defaults)
    predict_response: bool = True  #: the world model predicts our robots through their response model
    predict_kicks: bool = True  #: the world model predicts the ball through our own armed kickers


def parse_ai(name: str) -> AiSystem:
    """The AI called ``name``: ``ours``, ``paper-2006``, or ``paper-2006+<improvement>+...``."""
    if not isinstance(name, str) or not name:
        raise ConfigError(f"ai must be one of {list(BASES)} (paper-2006 may add +improvements), got {name!r}")
    base, *extra = name.split("+")
    if base == "ours" and not extra:
        return AiSystem("ours")
    if base != "paper-2006":
        raise ConfigError(f"unknown ai {name!r}; expected 'ours', 'paper-2006' or 'paper-2006+IMPROVEMENT+...' "
                          f"with improvements from {list(IMPROVEMENTS)}")
    params, predicts = dict(PAPER_2006), {"predict_response": False, "predict_kicks": False}
    for imp in extra:
        if imp not in IMPROVEMENTS:
            raise ConfigError(f"ai {name!r}: unknown improvement {imp!r}; expected some of {list(IMPROVEMENTS)}")
        more, resp = IMPROVEMENTS[imp]
        params.update(more)
        if resp is not None:
            predicts[resp] = True
    if len(set(extra)) != len(extra):
        raise ConfigError(f"ai {name!r} names an improvement twice")
    return AiSystem(name, params, **predicts)
