"""Parameters of our team's plays: kick speeds, B's control mode, which tests decide, search ranges.

Frozen and validated on construction. The defaults follow the paper where it says something
(the shoot line is geometric) and are documented design choices where it does not or where its
literal reading cannot work (the pass test: docs/plays.md). None is tuned to a shipped
scenario.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from ..errors import ConfigError

PLAYS = ("auto", "shoot", "direct-pass", "123")
POSITIONING = ("triangle", "play", "search", "fixed")  #: "play" is the old name of "triangle"
B_CONTROLS = ("perpendicular", "along-pass-line")
PASS_TESTS = ("region", "ball-aware", "both")
SHOT_TESTS = ("geometric", "ball-aware")
ARRIVAL_MODELS = ("paper", "reachable-disc", "bang-bang")
C_FINISH = ("auto", "one-touch", "receive")
SELECTORS = ("procedure", "adaptive")
KICK_AIMS = ("redirect-model", "face-target")
MEETING_RULES = ("search", "geometric")


def _positive(name: str, v, *, zero_ok: bool = False) -> None:
    ok = isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and (v >= 0 if zero_ok else v > 0)
    if not ok:
        raise ConfigError(f"play parameter {name} must be a finite number {'>= 0' if zero_ok else '> 0'}, got {v!r}")


def _choice(name: str, v, options) -> None:
    if v not in options:
        raise ConfigError(f"play parameter {name} must be one of {list(options)}, got {v!r}")


@dataclass(frozen=True, slots=True)
class PlayParams:
    """How our team plays. SI units."""

    pass_speed: float = 2.5  #: [m/s] A's kick speed for its pass
    redirect_speed: float = 2.5  #: [m/s] B's kick speed (added to the damped incoming ball)
    shot_speed: float = 4.0  #: [m/s] the shot's kick speed (A's in the shoot play, C's otherwise)
    b_control: str = "perpendicular"  #: redirect control mode of B (paper sec. 5.3)
    play: str = "auto"  #: "auto" (the selection procedure of sec. 4.4) or a forced play
    #: "triangle" (alias "play"): C takes the best open spot, B the triangle vertex (the paper's
    #: rules, ``evaluation``); "search": B's and C's spots and the kick speeds from the real-time
    #: search over the success model (``stp.positioning_search``); "fixed": they stay where they are
    positioning: str = "triangle"
    #: "ball-aware" (no opponent reaches the ball's path before the ball), "region" (the paper's
    #: literal test: the pass line lies in our dominant region), or "both"; see docs/plays.md for
    #: why the default is the ball-aware one (with an opponent on A-C the literal test rejects
    #: every vertex B)
    pass_test: str = "ball-aware"
    shot_test: str = "geometric"  #: "geometric" (paper: no opponent on the line) or "ball-aware" too
    region_model: str = "bang-bang"  #: arrival-time model of the dominant region
    region_margin: float = 0.0  #: [s] the pass tests' margin (negative: the "weakened criterion" of sec. 4.3)
    #: control mode of C's one-touch shot (the same in every experiment): meet the ball at the earliest
    #: point C reaches along its path; the perpendicular rule's line nearly follows the incoming
    #: path at C's turns, so a small change of the seen direction moved its meeting point far
    #: (docs/adaptation.md, "C's one-touch")
    c_control: str = "along-pass-line"
    #: C's shot in the 1-2-3 shoot: "one-touch" (a direct play at the goal), "receive" (then shoot it
    #: from the kicker), or "auto": the play picks the finish the measured success table predicts
    #: better (``stp.finish_choice``); the direct pass's C takes "auto" as "one-touch"
    c_finish: str = "auto"
    #: how B and C aim a kick on a moving ball: "redirect-model" (invert the redirect law, from
    #: where the robot will be at contact) or "face-target" (the paper's: the kicker faces the target)
    kick_aim: str = "redirect-model"
    #: B's meeting point in the along-pass-line mode: "search" (the earliest point its kicker can
    #: reach in time) or "geometric" (the paper-2006 AI's: the point of the path nearest its kicker)
    meeting_rule: str = "search"
    min_open_angle: float = 0.06  #: [rad] a shoot line needs an open goal interval at least this wide
    #: [rad] a one-touch kick (redirect or shot) is planned only if the ball comes at the kicker
    #: face within this angle of its normal, with the heading the redirect model asks for; at
    #: grazing incidence the ball hits the robot's rim, from behind it cannot be kicked at all
    max_incidence: float = 1.2
    min_pass: float = 0.7  #: [m] shortest pass considered when placing B and C
    max_pass: float = 3.5  #: [m] longest pass considered
    leg_ratios: tuple = (0.75, 0.9, 1.0, 1.15, 1.3, 1.5)  #: B's triangle: legs as multiples of |AC|
    max_leg_ratio: float = 1.45  #: near-equilateral: longest / shortest side at most this
    reschedules: int = 3  #: C spots tried before the team waits and starts over
    retry_delay: float = 0.5  #: [s] wait before starting over after every spot failed
    setup_timeout: float = 4.0  #: [s] B and C must be in place by then (else re-schedule)
    kick_timeout: float = 2.0  #: [s] A must have kicked by then
    arrival_slack: float = 2.0  #: [s] a pass may take this much longer than predicted before the play fails
    stop_speed: float = 0.05  #: [m/s] a ball slower than this for ``stop_time`` counts as stopped
    stop_time: float = 0.3  #: [s]
    #: "procedure": the selection procedure of sec. 4.4 (or the forced ``play``); "adaptive": a
    #: learner (``stp.adaptive.PlayLearner``, given to the team) picks the play per attack from
    #: the outcomes of earlier ones, and it runs as a forced play
    selector: str = "procedure"

    def __post_init__(self) -> None:
        if not (isinstance(self.max_incidence, (int, float)) and 0 < self.max_incidence < math.pi / 2):
            raise ConfigError(f"play parameter max_incidence must be in (0, pi/2) rad, got {self.max_incidence!r}")
        for key in ("pass_speed", "shot_speed", "min_open_angle", "min_pass", "max_pass", "max_leg_ratio",
                    "setup_timeout", "kick_timeout", "arrival_slack", "stop_speed", "stop_time"):
            _positive(key, getattr(self, key))
        if not (isinstance(self.region_margin, (int, float)) and math.isfinite(self.region_margin)):
            raise ConfigError(f"play parameter region_margin must be a finite number of seconds, got {self.region_margin!r}")
        for key in ("redirect_speed", "retry_delay"):
            _positive(key, getattr(self, key), zero_ok=True)
        _choice("play", self.play, PLAYS)
        _choice("positioning", self.positioning, POSITIONING)
        _choice("b_control", self.b_control, B_CONTROLS)
        _choice("pass_test", self.pass_test, PASS_TESTS)
        _choice("shot_test", self.shot_test, SHOT_TESTS)
        _choice("region_model", self.region_model, ARRIVAL_MODELS)
        _choice("c_control", self.c_control, B_CONTROLS)
        _choice("c_finish", self.c_finish, C_FINISH)
        _choice("selector", self.selector, SELECTORS)
        _choice("kick_aim", self.kick_aim, KICK_AIMS)
        _choice("meeting_rule", self.meeting_rule, MEETING_RULES)
        if self.min_pass >= self.max_pass:
            raise ConfigError(f"play parameter min_pass ({self.min_pass}) must be < max_pass ({self.max_pass})")
        if self.max_leg_ratio < 1.0:
            raise ConfigError(f"play parameter max_leg_ratio must be >= 1, got {self.max_leg_ratio!r}")
        if not self.leg_ratios or not all(isinstance(r, (int, float)) and math.isfinite(r) and r > 0 for r in self.leg_ratios):
            raise ConfigError(f"play parameter leg_ratios must be positive numbers, got {self.leg_ratios!r}")
        if isinstance(self.reschedules, bool) or not isinstance(self.reschedules, int) or self.reschedules < 1:
            raise ConfigError(f"play parameter reschedules must be an int >= 1, got {self.reschedules!r}")
