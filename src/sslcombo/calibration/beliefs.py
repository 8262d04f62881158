"""What our AI believes about its ball and robots: the nominal models, or what a calibration measured.

``our_beliefs`` is the one place that turns a calibration (or none) into the models our AI and
its world model run with; the embedded episode runner (``runner.episode.build``) and the
networked team process (``sslcombo ai``, ``protocol.team_process``) both call it, so the two
paths believe the same things. AI side: it imports nothing of the simulator or the routine.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

from ..errors import ConfigError
from ..kick_model import RedirectModel
from ..stp.actuation import Actuation, RobotActuation
from ..world.ball_model import TwoPhaseBall
from ..world.response import RobotResponse

#: a calibrated share of kept spin below this is the fit's noise (0.01-0.02 on plants whose kick
#: resets the spin, 0.6-0.7 on those that keep it: docs/calibration.md)
SPIN_FLOOR = 0.15


@dataclass(frozen=True, slots=True)
class Beliefs:
    """The models one team's AI runs with."""

    ball: TwoPhaseBall  #: the world model's and the skills' ball
    redirect: RedirectModel  #: the kick on a moving ball, as the skills aim it
    response: object  #: ``RobotResponse`` (all robots) or robot id -> ``RobotResponse``
    actuation: Actuation | None  #: calibrated kickers and drives (None: commands sent as meant)
    #: the ball was measured on this test bed: a geometry packet's ball model does not replace it
    measured_ball: bool = False


def our_beliefs(cal, ball: TwoPhaseBall, ours, vision, our_ids, redirect_aim: str = "spin", *, period: float,
                team: str = "blue") -> Beliefs:
    """The beliefs of ``team``'s AI commanding its robots every ``period`` [s]: the nominal
    ``ball``, redirect law and response of profile ``ours`` with ``vision``'s radio; or, with a
    calibration ``cal``, what it measured for the robots ``our_ids``, aiming with its settled or
    its spin law (``redirect_aim``). The opponents keep the nominal models: our calibration is ours."""
    if cal is None:
        return Beliefs(ball, RedirectModel(), RobotResponse.of(ours, vision, period=period), None)
    if redirect_aim not in ("spin", "settled"):
        raise ConfigError(f"redirect_aim must be 'spin' or 'settled', got {redirect_aim!r}")
    redirect = cal.redirect.model if redirect_aim == "settled" else cal.redirect.immediate
    if redirect.spin_kept < SPIN_FLOOR:  # within the fit's noise on plants that reset the spin
        redirect = replace(redirect, spin_kept=0.0)
    response = {i: cal.response_of(team, i).response(ours, period) for i in our_ids}
    actuation = Actuation({i: RobotActuation(cal.kicker_of(team, i).gain, cal.kicker_of(team, i).offset,
                                             cal.response_of(team, i).gain) for i in our_ids},
                          max_kick_speed=ours.max_kick_speed, max_speed=ours.max_speed)
    return Beliefs(cal.ball.model, redirect, response, actuation, measured_ball=True)


def calibrated_ids(cal, team: str) -> list[int]:
    """The ids of ``team``'s robots that ``cal`` measured (both their kicker and their response)."""
    kick = {k.robot_id for k in cal.kicker if k.team == team}
    ids = sorted(kick & {r.robot_id for r in cal.response if r.team == team})
    if not ids:
        raise ConfigError(f"the calibration has no {team} robots (it has kickers "
                          f"{[k.key for k in cal.kicker]}); calibrate this team's robots")
    return ids
