"""rSim's fixed geometry (its Division A and B fields, robot, kicker, ball) and how our fields map onto it.

rSim (rc-robosim 1.2) hard-codes its geometry in ``SSLConfig`` (sslconfig.h); these constants are
that, checked against ``get_field_params()`` when an engine is built. ``map_field`` puts one of our
field presets on the smallest rSim field that contains it, shifted along x so that our +x goal
line (the goal blue attacks) lies on rSim's +x goal line: the geometry relative to that goal is
the same, and every position is ours plus ``(dx, 0)`` in rSim.
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import ConfigError
from ..geometry.field import Field


@dataclass(frozen=True, slots=True)
class RsimField:
    """One of rSim's fields. Lengths in metres."""

    field_type: int  #: rSim's ``fieldType`` argument (0 Division A, 1 Division B)
    name: str
    length: float  #: [m] between the goal lines
    width: float  #: [m] between the touch lines
    goal_width: float  #: [m] between the posts
    goal_depth: float  #: [m]
    margin: float  #: [m] field lines to the inner face of the walls (``fieldMargin``)


#: rSim's SSL fields, smallest first (sslconfig.h ``Field::setFieldType``; the wall margin is 0.3 m)
RSIM_FIELDS = (RsimField(1, "Division B", 9.0, 6.0, 1.0, 0.18, 0.3),
               RsimField(0, "Division A", 12.0, 9.0, 1.8, 0.18, 0.3))
ROBOT_RADIUS = 0.09  #: [m] rSim's robot chassis radius
KICKER_OFFSET = 0.081  #: [m] robot centre to the kicker plate's front face (``distanceCenterKicker``)
KICKER_HALF_WIDTH = 0.04  #: [m] half the kicker plate's width
BALL_RADIUS = 0.0215  #: [m]


@dataclass(frozen=True, slots=True)
class FieldMapping:
    """Our field on an rSim field: rSim position = our position + (dx, 0)."""

    field: Field  #: ours (every position the engine reports is in its coordinates)
    rsim: RsimField
    dx: float  #: [m] shift along x

    def to_rsim(self, x: float, y: float) -> tuple[float, float]:
        return (x + self.dx, y)

    def from_rsim(self, x: float, y: float) -> tuple[float, float]:
        return (x - self.dx, y)


def map_field(field: Field) -> FieldMapping:
    """The smallest rSim field that contains ``field`` with its walls, our +x goal line on rSim's.

    It must hold our walls (the run-off ``boundary`` at both ends and both sides) inside rSim's,
    and our goal mouth inside rSim's (so that a ball entering our goal is not stopped by rSim's
    posts). Raises ConfigError if no rSim field does.
    """
    if not isinstance(field, Field):
        raise ConfigError(f"field must be a Field, got {type(field).__name__}")
    eps = 1e-9
    for rf in RSIM_FIELDS:
        if (field.boundary <= rf.margin + eps and field.length + field.boundary <= rf.length + rf.margin + eps
                and field.width / 2 + field.boundary <= rf.width / 2 + rf.margin + eps
                and field.goal_width <= rf.goal_width + eps):
            return FieldMapping(field, rf, rf.length / 2 - field.length / 2)
    raise ConfigError(f"field {field.name!r} ({field.length} x {field.width} m, run-off {field.boundary} m, goal "
                      f"{field.goal_width} m) fits on none of rSim's fields "
                      f"{[f'{f.name} {f.length} x {f.width} m, goal {f.goal_width} m' for f in RSIM_FIELDS]}")
