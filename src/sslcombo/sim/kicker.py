"""The robots' kickers in the embedded simulator: triggering, the kick delay, and the kick itself.

A kicker is triggered by an IMMEDIATE command while the ball is at its face, or, armed
(ON_CONTACT), when the ball touches the face while coming towards it (``on_contact``, after a
physics step in which the ball touched a robot). It fires ``RobotProfile.kick_delay`` later (a
``PendingKick`` until then) and hits only if the ball is then still in front of the face within
``SimConfig.kick_reach``; otherwise the contact is a touch. Between kicks the capacitor needs
``SimConfig.kick_cooldown``.

A kick sets the ball's velocity (world frame; zero spin, or its spin kept with
``SimConfig.kick_keeps_spin``) to ``v_robot + RedirectModel.outgoing(speed, heading, v_in - v_robot)``,
where speed (times the robot's ``kick_gain``) and heading carry the profile's random errors and
``v_in`` is the ball's velocity just before it reached the face (ON_CONTACT) or when the plate
hits it (IMMEDIATE).
"""

from __future__ import annotations

import math
import sys
from dataclasses import dataclass
from typing import Callable

import numpy as np

from ..frames import KickMode
from .config import RobotSpec, SimConfig
from .events import BallEvents
from .observation import SimEvent, TruthState

APPROACH_SLACK = 0.05  #: [m/s] ON_CONTACT fires unless the ball already moves away from the face faster
NO_KICK_DUE = sys.maxsize  #: ``Kicker.next_due`` when no kick is pending


@dataclass(frozen=True, slots=True)
class PendingKick:
    """A triggered kicker waiting for its ``kick_delay``."""

    due: int  #: physics step at which it fires
    robot: int  #: robot index
    speed: float  #: [m/s] commanded kick speed (clamped)
    mode: KickMode  #: IMMEDIATE or ON_CONTACT
    v_in: np.ndarray | None  #: [m/s] (2,) the ball's velocity when it reached the face (None: take it at the firing)
    t_trigger: float  #: [s] when it was triggered


class Kicker:
    """The kickers of all robots of one simulator, with the robots' front geometry."""

    def __init__(self, config: SimConfig, specs: tuple[RobotSpec, ...], qpos: np.ndarray, qvel: np.ndarray,
                 rq: np.ndarray, rv: np.ndarray, rng: np.random.Generator, contacts: BallEvents,
                 truth: Callable[[], TruthState]) -> None:
        prof = [s.profile for s in specs]
        arr = lambda key: np.array([getattr(p, key) for p in prof], dtype=float)  # noqa: E731
        self.config = config
        self.specs = specs
        self.dt = config.physics_dt
        self.rb = config.ball.radius
        self.radius = arr("radius")
        self.ko = arr("kicker_offset")  #: [m] centre to kicker face
        self.half_face = np.sqrt(np.maximum(self.radius ** 2 - self.ko ** 2, 0.0))  #: [m] half the face's width
        self.kick_gain = arr("kick_gain")
        self.delay_steps = np.array([int(round(p.kick_delay / self.dt)) for p in prof], dtype=np.int64)
        self.last_kick = np.full(len(specs), -math.inf)  #: [s] when each kicker last fired or was triggered
        self.pending: list[PendingKick] = []
        self.next_due = NO_KICK_DUE  #: the earliest ``due`` of ``pending``
        self.qpos, self.qvel, self.rq, self.rv = qpos, qvel, rq, rv
        self.rng = rng
        self.contacts = contacts
        self.truth = truth  #: the simulator's true state now (for the ball's spin)

    # -- geometry ---------------------------------------------------------------------------
    def ball_gap(self, bx: float, by: float, i: int) -> float:
        """[m] distance from the ball's surface to robot i's body (negative: overlapping)."""
        x, y, th = self.rq[i]
        c, s = math.cos(th), math.sin(th)
        dx, dy = bx - x, by - y
        lx, ly = c * dx + s * dy, -s * dx + c * dy
        ko, hf, r = self.ko[i], self.half_face[i], self.radius[i]
        if lx > ko:
            if abs(ly) <= hf:
                return lx - ko - self.rb
            return math.hypot(lx - ko, abs(ly) - hf) - self.rb
        return math.hypot(dx, dy) - r - self.rb

    def at_face(self, i: int, reach: float) -> bool:
        """The ball's centre lies in front of the kicker face, its surface at most ``reach`` [m] from it."""
        bx, by = self.qpos[0], self.qpos[1]
        x, y, th = self.rq[i]
        c, s = math.cos(th), math.sin(th)
        dx, dy = bx - x, by - y
        lx, ly = c * dx + s * dy, -s * dx + c * dy
        gap = lx - self.ko[i] - self.rb
        return abs(ly) <= self.half_face[i] and -self.rb < gap <= reach

    def contact_velocity(self, i: int, bx: float, by: float) -> np.ndarray:
        """[m/s] velocity of robot i's body at the ball's position (translation plus rotation)."""
        x, y, _ = self.rq[i]
        vx, vy, w = self.rv[i]
        return np.array([vx - w * (by - y), vy + w * (bx - x)])

    def approaching(self, i: int, v_ball: np.ndarray) -> bool:
        th = self.rq[i, 2]
        n = np.array([math.cos(th), math.sin(th)])
        rel = v_ball - self.contact_velocity(i, float(self.qpos[0]), float(self.qpos[1]))
        return float(rel @ n) <= APPROACH_SLACK

    def can_fire(self, i: int, t: float) -> bool:
        return t - self.last_kick[i] >= self.config.kick_cooldown

    # -- robots and ball moved by hand -------------------------------------------------------
    def robots_placed(self, robots) -> None:
        """Robots (indices) were teleported: their kickers are charged, their pending kicks void."""
        for i in robots:
            self.last_kick[i] = -math.inf
        if self.pending:
            self._set_pending([k for k in self.pending if k.robot not in robots])

    def ball_placed(self) -> None:
        self._set_pending([])

    def _set_pending(self, kicks: list[PendingKick]) -> None:
        self.pending = kicks
        self.next_due = min((k.due for k in kicks), default=NO_KICK_DUE)

    # -- kicking ----------------------------------------------------------------------------
    def trigger(self, i: int, speed: float, mode: KickMode, v_in, step: int, events: list, kicked: set) -> None:
        """Robot i's kicker is triggered at physics step ``step``: it fires now, or after its ``kick_delay``."""
        k = int(self.delay_steps[i])
        if k == 0:
            self.fire(i, speed, mode, events, v_in if v_in is not None else self.qvel[0:2].copy(), step)
            kicked.add(i)
        else:
            t = step * self.dt
            self.last_kick[i] = t  # the capacitor is discharging: no second trigger
            self.pending.append(PendingKick(step + k, i, speed, mode, v_in, t))
            if step + k < self.next_due:
                self.next_due = step + k

    def fire_due(self, step: int, events: list, kicked: set) -> None:
        """Fire the triggered kicks whose delay is over: a kick if the ball is in the plate's reach, else a touch."""
        due = [k for k in self.pending if k.due <= step]
        self._set_pending([k for k in self.pending if k.due > step])
        reach = self.config.kick_reach
        for k in due:
            i = k.robot
            if self.at_face(i, reach):
                self.fire(i, k.speed, k.mode, events, k.v_in if k.v_in is not None else self.qvel[0:2].copy(), step,
                          t_trigger=k.t_trigger)
                kicked.add(i)
            else:
                q = self.qpos
                self.contacts.touch(step * self.dt, i, {"ball_vel": self.qvel[0:2].tolist(), "face": True,
                                                        "kick_missed": True, "mode": k.mode.value,
                                                        "t_trigger": k.t_trigger, "pos": [float(q[0]), float(q[1])]},
                                    events)

    def on_contact(self, cand: np.ndarray, pre_v: np.ndarray, armed: np.ndarray, arm_speed: np.ndarray,
                   step: int, events: list, kicked: set, tol: float) -> bool:
        """After a physics step in which the ball touched a watched robot (``cand``): armed kickers
        the ball comes into trigger, other new contacts are touches. True if the ball was disturbed."""
        qpos = self.qpos
        contacts = self.contacts
        touching, face_seen = contacts.touching, contacts.face_seen
        bx, by = float(qpos[0]), float(qpos[1])
        t = step * self.dt
        changed = False
        for i in cand.tolist():
            gap = self.ball_gap(bx, by, i)
            if not gap <= tol:
                touching[i] = False
                continue
            face = self.at_face(i, tol)
            if face:
                face_seen[i] = True
            if face and armed[i] and self.can_fire(i, t) and self.approaching(i, pre_v):
                self.trigger(i, float(arm_speed[i]), KickMode.ON_CONTACT, pre_v, step, events, kicked)
                changed = True
                if i in kicked:
                    bx, by = float(qpos[0]), float(qpos[1])
                else:  # a delayed kick: the contact is a touch until the plate fires
                    contacts.last_touch = self.specs[i].key
            elif not touching[i]:
                contacts.touch(t, i, {"ball_vel": pre_v.tolist(), "face": bool(face), "pos": [bx, by]}, events)
                changed = True
            touching[i] = True
        return changed

    def fire(self, i: int, speed_cmd: float, mode: KickMode, events: list, v_ball: np.ndarray, step: int,
             t_trigger: float | None = None) -> None:
        """Kick: set the ball's velocity by the redirect model, with the profile's speed and angle errors."""
        p = self.specs[i].profile
        e_speed, e_angle = self.rng.standard_normal(2)
        speed = max(0.0, speed_cmd * self.kick_gain[i] * (1.0 + p.kick_speed_sigma * e_speed)) if speed_cmd > 0 else 0.0
        x, y, th = (float(v) for v in self.rq[i])
        ang = th + p.kick_angle_sigma * e_angle
        n = np.array([math.cos(ang), math.sin(ang)])
        qpos, qvel = self.qpos, self.qvel
        bx, by = float(qpos[0]), float(qpos[1])
        pos = [bx, by]
        v_c = self.contact_velocity(i, bx, by)
        v_rel = v_ball - v_c
        out = v_c + self.config.redirect.outgoing(speed, n, v_rel)
        # put the ball just in front of the face so that it does not start inside the robot
        c, s = math.cos(th), math.sin(th)
        ly = -s * (bx - x) + c * (by - y)
        lx = self.ko[i] + self.rb + 0.0005
        spin = self.truth().ball_spin if self.config.kick_keeps_spin else (0.0, 0.0, 0.0)
        qpos[0:3] = (x + c * lx - s * ly, y + s * lx + c * ly, self.rb)
        qpos[3:7] = (1.0, 0.0, 0.0, 0.0)  # with the identity orientation the spin is in the world frame
        qvel[0:6] = (out[0], out[1], 0.0, float(spin[0]), float(spin[1]), float(spin[2]))
        t = step * self.dt
        self.last_kick[i] = t
        sp = self.specs[i]
        self.contacts.last_touch = sp.key
        detail = {"mode": mode.value, "commanded_speed": float(speed_cmd), "speed": float(speed),
                  "direction": float(ang), "pos": pos, "v_in": v_ball.tolist(), "v_out": out.tolist()}
        if t_trigger is not None:
            detail["t_trigger"] = t_trigger
        events.append(SimEvent(t, "kick", sp.team, sp.robot_id, detail))
