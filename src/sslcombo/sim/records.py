"""Fast builders of the simulator's per-step records (frozen, slotted dataclasses).

A frozen dataclass's ``__init__`` sets each field through ``object.__setattr__`` (a global
lookup and a call per field): about 3 us for a ``RobotDetection`` on the shared machine, and the
camera builds one per robot per frame. The builders here make the same instance (equal, same
type, same fields) by calling the class's slot descriptors directly, about a third of the time.
They skip ``__post_init__``, so they are only for classes without one (checked), and only for
values the simulator made itself (nothing is validated).
"""

from __future__ import annotations

import dataclasses

from ..errors import ConfigError
from ..frames import BallDetection, RobotDetection, VisionFrame
from .observation import Observation

__all__ = ["ball_detection", "observation", "robot_detection", "vision_frame"]

_new = object.__new__


def _setters(cls) -> tuple:
    """The slot descriptors' ``__set__`` of ``cls``'s fields, in field order."""
    if not dataclasses.is_dataclass(cls) or not hasattr(cls, "__slots__") or hasattr(cls, "__post_init__"):
        raise ConfigError(f"{cls.__name__} must be a slotted dataclass without __post_init__ to be built by its slots")
    return tuple(cls.__dict__[f.name].__set__ for f in dataclasses.fields(cls))


_RD = _setters(RobotDetection)
_BD = _setters(BallDetection)
_VF = _setters(VisionFrame)
_OB = _setters(Observation)


def robot_detection(robot_id: int, x: float, y: float, orientation: float, confidence: float = 1.0,
                    _s=_RD, _cls=RobotDetection) -> RobotDetection:
    """``RobotDetection(robot_id, x, y, orientation, confidence)``."""
    o = _new(_cls)
    _s[0](o, robot_id)
    _s[1](o, x)
    _s[2](o, y)
    _s[3](o, orientation)
    _s[4](o, confidence)
    return o


def ball_detection(x: float, y: float, confidence: float = 1.0, _s=_BD, _cls=BallDetection) -> BallDetection:
    """``BallDetection(x, y, confidence)``."""
    o = _new(_cls)
    _s[0](o, x)
    _s[1](o, y)
    _s[2](o, confidence)
    return o


def vision_frame(frame_number, t_capture, t_sent, camera_id, balls, robots_blue, robots_yellow,
                 _s=_VF, _cls=VisionFrame) -> VisionFrame:
    """``VisionFrame(...)``, the fields in their order."""
    o = _new(_cls)
    _s[0](o, frame_number)
    _s[1](o, t_capture)
    _s[2](o, t_sent)
    _s[3](o, camera_id)
    _s[4](o, balls)
    _s[5](o, robots_blue)
    _s[6](o, robots_yellow)
    return o


def observation(time, frames, truth, feedback, events, _s=_OB, _cls=Observation) -> Observation:
    """``Observation(time, frames, truth, feedback, events)``."""
    o = _new(_cls)
    _s[0](o, time)
    _s[1](o, frames)
    _s[2](o, truth)
    _s[3](o, feedback)
    _s[4](o, events)
    return o
