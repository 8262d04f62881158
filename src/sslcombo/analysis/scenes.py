"""Arrangements for the dominant-region figures: the built-in ``fig2``, ``fig4``, ``fig5`` and scenario files.

A ``Scene`` is what a figure needs: the field, our robots and theirs as ``RobotMotion``, labels,
the ball, and the passes to draw and test. The built-in arrangements follow the paper's
descriptions (its figures are not in our copy, so the coordinates are ours): Fig. 2, one
teammate against one opponent, both moving; Fig. 3/4, the typical attack positioning, in which B
has an open line from A and to the goal but an opponent near the line can intercept a slow pass;
Fig. 5, three attackers whose passes A -> B -> C run inside our region around the opponents
while the direct pass A -> C does not; and ``eq3``, two robots at rest with different
accelerations, whose exact boundary is the Apollonius circle the paper's Eq. (3) gets wrong.
They use the paper's field (``f180-2006``) and robots (``cmrd2006``, ours limited to 1.0 m/s as
in sec. 5.1; ``eq3``'s teammate is a ``modern`` robot).

Any scenario TOML file (``sslcombo.scenario``) also makes a scene: its attackers A, B,
C are ours (at rest), its opponents theirs, the ball at A, and the passes A -> B, B -> C, A -> C
at the scenario's pass speed.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from ..geometry.field import Field, load_field
from ..profiles import load_robot_profile
from .arrival import RobotMotion

BUILTIN = ("fig2", "fig4", "fig5", "eq3")


@dataclass(frozen=True, slots=True)
class PassSpec:
    """A pass to draw and test: from our robot ``src`` to our robot ``dst`` at kick ``speed`` [m/s]."""

    src: int
    dst: int
    speed: float


@dataclass(frozen=True, slots=True)
class Scene:
    """Everything a dominant-region figure shows."""

    name: str
    title: str
    field: Field
    ours: tuple[RobotMotion, ...]
    theirs: tuple[RobotMotion, ...]
    our_labels: tuple[str, ...]
    their_labels: tuple[str, ...]
    ball: np.ndarray | None  #: [m] (2,) ball position; None: at the start of the first pass (if any)
    passes: tuple[PassSpec, ...]
    robot_radius: float  #: [m] drawn body radius (and the opponents' reach with the ball's radius)
    kicker_offset: float  #: [m] centre to kicker face: passes run kicker to kicker (plus the ball radius)

    def index(self, label: str) -> int:
        """Index of our robot called ``label`` (e.g. 'A')."""
        return self.our_labels.index(label)

    def segment(self, spec: PassSpec, offset: float) -> tuple[np.ndarray, np.ndarray]:
        """[m] (start, target) of a pass: kicker to kicker, each ``offset`` from a robot's centre."""
        a = self.ours[spec.src].pos
        b = self.ours[spec.dst].pos
        u = (b - a) / np.hypot(*(b - a))
        return a + u * offset, b - u * offset

    def ball_position(self, offset: float) -> np.ndarray | None:
        """[m] the ball: ``ball`` if given, else at the start of the first pass, else None."""
        if self.ball is not None:
            return self.ball
        return self.segment(self.passes[0], offset)[0] if self.passes else None


def _robot(profile, x, y, vx=0.0, vy=0.0, limit=None):
    return RobotMotion.from_profile((x, y), (vx, vy), profile, limit)


def builtin_scene(name: str) -> Scene:
    """One of the built-in arrangements ``fig2``, ``fig4``, ``fig5``."""
    field = load_field("f180-2006")
    prof = load_robot_profile("cmrd2006")
    lim = 1.0  # [m/s] our robots in the paper's experiments
    if name == "fig2":
        ours = (_robot(prof, -0.6, 0.35, 0.6, -0.3, lim),)
        theirs = (_robot(prof, 0.5, -0.3, -0.2, 0.5),)
        return Scene("fig2", "Fig. 2: one teammate against one opponent (both moving)", field, ours, theirs,
                     ("T",), ("O",), None, (), prof.radius, prof.kicker_offset)
    if name == "fig4":
        ours = (_robot(prof, -0.4, 0.9, 0, 0, lim), _robot(prof, 1.3, -0.55, 0, 0, lim))
        theirs = (_robot(prof, 0.55, 0.45), _robot(prof, 2.3, 0.0))
        return Scene("fig4", "Fig. 4: typical attack positioning (A holds the ball, B receives)", field, ours,
                     theirs, ("A", "B"), ("D", "G"), None,
                     (PassSpec(0, 1, 2.0), PassSpec(0, 1, 4.0)), prof.radius, prof.kicker_offset)
    if name == "fig5":
        # B near the third vertex of an equilateral triangle on A C (the paper's Fig. 6), D near A C
        ours = (_robot(prof, -0.5, 0.9, 0, 0, lim), _robot(prof, 0.05, -0.95, 0, 0, lim),
                _robot(prof, 1.5, 0.3, 0, 0, lim))
        theirs = (_robot(prof, 0.55, 0.75), _robot(prof, 2.3, 0.0))
        return Scene("fig5", "Fig. 5: three attackers pass around the opponents", field, ours, theirs,
                     ("A", "B", "C"), ("D", "G"), None,
                     (PassSpec(0, 1, 2.5), PassSpec(1, 2, 2.5), PassSpec(0, 2, 2.5)), prof.radius,
                     prof.kicker_offset)
    if name == "eq3":
        # two robots at rest with different accelerations: the exact boundary is an Apollonius
        # circle, which the paper's printed Eq. (3) misses
        fast = load_robot_profile("modern")
        ours = (RobotMotion.from_profile((-0.4, 0.2), (0, 0), fast),)
        theirs = (_robot(prof, 0.6, -0.1),)
        return Scene("eq3", "Eq. (3): two robots at rest, a = 3 and 2 m/s^2", field, ours, theirs, ("T",), ("O",),
                     None, (), prof.radius, prof.kicker_offset)
    raise ConfigError(f"unknown built-in scene {name!r}; expected one of {list(BUILTIN)} or a scenario file")


def scenario_scene(scenario) -> Scene:
    """A scene from a ``sslcombo.scenario.Scenario``: A, B, C ours, the opponents theirs."""
    prof = load_robot_profile(scenario.profile)
    oprof = load_robot_profile(scenario.opponent_profile)
    labels = tuple(r for r in ("A", "B", "C") if r in scenario.attackers)
    ours = tuple(_robot(prof, scenario.attackers[r].x, scenario.attackers[r].y, limit=scenario.speed_limit)
                 for r in labels)
    theirs = tuple(_robot(oprof, o.start.x, o.start.y) for o in scenario.opponents)
    their_labels = tuple(f"{o.kind.split('-')[-1][0].upper()}{i}" for i, o in enumerate(scenario.opponents))
    v = scenario.speeds.pass_
    passes = tuple(PassSpec(labels.index(p), labels.index(q), v) for p, q in (("A", "B"), ("B", "C"), ("A", "C"))
                   if p in labels and q in labels)
    return Scene(scenario.name, f"{scenario.name}: {scenario.description}", scenario.field, ours, theirs, labels,
                 their_labels, None, passes, prof.radius, prof.kicker_offset)


def load_scene(name: str) -> Scene:
    """A built-in scene by name, else a scenario file path or shipped scenario name."""
    if name in BUILTIN:
        return builtin_scene(name)
    from ..scenario import load_scenario

    try:
        scenario = load_scenario(name)
    except ConfigError as exc:
        raise ConfigError(f"{exc}; the figures' own arrangements are {list(BUILTIN)}") from None
    return scenario_scene(scenario)
