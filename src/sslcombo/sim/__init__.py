"""The embedded SSL simulator on MuJoCo: physics, kicker, vision model, referee essentials.

``Simulator(SimConfig, [RobotSpec...], rng)``; ``sim.step(commands) -> Observation`` (commands: a
list of ``RobotCommand``, or ``CommandArrays``, the same by robot index). See
docs/simulator.md.
"""

from .config import RobotSpec, SimConfig, robot_specs
from .observation import EVENT_KINDS, Observation, RobotFeedback, RobotTruth, SimEvent, TruthState
from .health import SimulationError
from .radio import CommandArrays
from .simulator import Simulator

__all__ = ["CommandArrays", "EVENT_KINDS", "Observation", "RobotFeedback", "RobotSpec", "RobotTruth", "SimConfig", "SimEvent",
           "SimulationError", "Simulator", "TruthState", "robot_specs"]
