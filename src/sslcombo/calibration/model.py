"""The ``Calibration``: what was measured on a test bed, and the models fitted to it.

Plain frozen data, importable by the AI side (it imports nothing of the simulator or the
routine). ``sslcombo calibrate`` makes one; ``calibration.file`` writes and reads it as TOML
(docs/calibration.md). How the AI uses each part:

* ``ball`` -- a ``TwoPhaseBall``: the world model's and the skills' ball model.
* ``kicker_of(robot).command_for(speed)`` -- the kick to command for a wanted launch speed
  (``achieved(commanded)`` the other way round).
* ``redirect.model`` -- a settled ``RedirectModel`` for ``heading_for`` / ``aim_for_kick``: its
  ``outgoing(achieved kick, n, v_in)`` is the launch-equivalent velocity of the *settled* ball.
  ``redirect.immediate`` is the physical law with ``spin_kept``, for ``stp.skills.spin_aim``.
* ``response_of(robot).response(profile, period)`` -- a ``RobotResponse`` with the measured radio
  delay and drive lag; ``.gain`` is the drive's achieved / commanded velocity.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from ..errors import ConfigError
from ..kick_model import RedirectModel
from ..world.ball_model import TwoPhaseBall
from ..world.response import RobotResponse

FORMAT = "sslcombo-calibration"
FORMAT_VERSION = 1


@dataclass(frozen=True, slots=True)
class Measured:
    """What the calibration ran on, and how."""

    target: str  #: the test bed ("mujoco", "rsim"; later "grsim", "erforce")
    plant: str  #: embedded beds: the plant profile the engine ran on ("" on a real or networked bed)
    plant_seed: int | None  #: embedded beds: its plant seed (None: not drawn)
    field: str  #: field preset
    robot_profile: str  #: the nominal robot profile (its limits and geometry are taken as known)
    date: str  #: ISO 8601, UTC
    sslcombo_version: str
    seed: int  #: the routine's seed (layouts, jitter, hold-out folds)
    budget_s: float  #: [s] wall-time budget
    sim_time_cap_s: float  #: [s] cap on the bed's clock
    wall_time_s: float  #: [s] wall time used
    sim_time_s: float  #: [s] bed time used
    complete: bool  #: False: the budget cut the plan short (see the counts)


@dataclass(frozen=True, slots=True)
class VisionFit:
    """The camera as the frames show it."""

    rate: float  #: [Hz] frames per second (median capture interval)
    delay: float  #: [s] median of t_sent - t_capture
    frame_drop: float  #: [1] share of frame numbers missing
    ball_miss: float  #: [1] share of delivered frames without a ball while it lay still in view
    ball_sigma: float  #: [m] 1-sigma ball position noise (ball at rest, robust)
    robot_sigma: float  #: [m] 1-sigma robot position noise (robots at rest, robust)


@dataclass(frozen=True, slots=True)
class BallFit:
    """The two-phase ball fitted to straight kicks."""

    model: TwoPhaseBall
    kicks: int  #: straight kicks used
    speed_min: float  #: [m/s] slowest launch
    speed_max: float  #: [m/s] fastest launch
    slow_cut: float  #: [m/s] tracks were cut where the ball fell below this speed
    rms: float  #: [m] rms position residual
    median_abs: float  #: [m] median absolute position residual
    early_drop: bool  #: the fitted sliding deceleration is grSim-like (> EARLY_DROP m/s^2)


EARLY_DROP = 8.0  #: [m/s^2] sliding faster than this is the early drop of grSim and rSim


@dataclass(frozen=True, slots=True)
class KickerFit:
    """One robot's kicker: launch speed = gain * commanded + offset."""

    team: str
    robot_id: int
    gain: float  #: [1]
    offset: float  #: [m/s]
    rms: float  #: [m/s] rms of the launch speeds about the fit (includes the per-kick noise)
    kicks: int

    @property
    def key(self) -> tuple[str, int]:
        return (self.team, self.robot_id)

    def achieved(self, commanded: float) -> float:
        """[m/s] the launch speed of a kick commanded at ``commanded`` [m/s]."""
        return self.gain * commanded + self.offset if commanded > 0 else 0.0

    def command_for(self, speed: float) -> float:
        """[m/s] the kick to command for a launch speed ``speed`` [m/s] (0 for 0)."""
        return max(0.0, (speed - self.offset) / self.gain) if speed > 0 else 0.0


@dataclass(frozen=True, slots=True)
class ModelScore:
    """A redirect candidate's held-out errors (k-fold) against the measured settled ball."""

    name: str
    rms_deg: float  #: [deg] rms settled-direction error
    p95_deg: float  #: [deg]
    max_deg: float  #: [deg]
    speed_rms: float  #: [1] rms relative settled-speed error


@dataclass(frozen=True, slots=True)
class RedirectFit:
    """The kick on a moving ball, after the ball settled."""

    model: RedirectModel  #: the chosen candidate (settled; what the AI inverts)
    chosen: str  #: its name (``fit_redirect.MODELS``)
    #: the physical law fitted to the velocity just after the kick, with ``spin_kept`` (for an aim
    #: that follows the bent path, ``stp.skills.spin_aim``)
    immediate: RedirectModel
    bend: float  #: [1] spin bend b: launch-equivalent ~ immediate + b v_in (0: the kick zeroes the spin)
    spin_kept: float  #: [1] median over the redirects of the spin each kept (share of the incoming rolling spin)
    redirects: int  #: redirects fitted
    missed: int  #: trials without a measurement: the pass missed the face, the kicker did not fire, a fit failed
    skipped: int  #: grid points not tried: no front contact can give them, or no layout fits the field
    incidence_min: float  #: [deg] range of the angle between the reversed incoming ball and the kicker normal
    incidence_max: float  #: [deg]
    angle_min: float  #: [deg] range of the redirect angle (reversed incoming ball to settled ball)
    angle_max: float  #: [deg]
    speed_in_min: float  #: [m/s] range of incoming speeds
    speed_in_max: float  #: [m/s]
    settle_time: float  #: [s] median time from the kick to rolling
    bend_deg: float  #: [deg] median angle between the immediate and the settled direction
    scores: tuple[ModelScore, ...]  #: every candidate's held-out errors, the chosen one among them


@dataclass(frozen=True, slots=True)
class ResponseFit:
    """One robot's response to its velocity commands."""

    team: str
    robot_id: int
    command_delay: float  #: [s] radio: command sent to the robot acting on it
    vision_delay: float  #: [s] capture to delivery (the same for all robots)
    time_constant: float  #: [s] first-order lag of the drive
    gain: float  #: [1] achieved / commanded velocity
    rms: float  #: [m] rms position residual of the fit
    steps: int  #: step commands fitted

    @property
    def key(self) -> tuple[str, int]:
        return (self.team, self.robot_id)

    @property
    def latency(self) -> float:
        """[s] command sent to its effect seen by vision: radio + vision delay."""
        return self.command_delay + self.vision_delay

    def response(self, profile, period: float) -> RobotResponse:
        """The AI's ``RobotResponse`` of this robot: the measured delay and lag, the profile's limits."""
        return replace(RobotResponse.of(profile, period=period, command_delay=self.command_delay),
                       time_constant=self.time_constant)


@dataclass(frozen=True, slots=True)
class Calibration:
    """Everything ``sslcombo calibrate`` measured on one test bed."""

    measured: Measured
    vision: VisionFit
    ball: BallFit
    kicker: tuple[KickerFit, ...]
    redirect: RedirectFit
    response: tuple[ResponseFit, ...]

    def kicker_of(self, team: str, robot_id: int) -> KickerFit:
        """The kicker fit of one robot (ConfigError if it was not calibrated)."""
        return _of(self.kicker, team, robot_id, "kicker")

    def response_of(self, team: str, robot_id: int) -> ResponseFit:
        """The response fit of one robot (ConfigError if it was not calibrated)."""
        return _of(self.response, team, robot_id, "response")


def _of(items, team, robot_id, what):
    for it in items:
        if it.team == team and it.robot_id == robot_id:
            return it
    raise ConfigError(f"the calibration has no {what} for {team} {robot_id}; it has {[i.key for i in items]}")
