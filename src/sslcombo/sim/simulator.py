"""The embedded simulator: lockstep ``step(commands) -> Observation`` on a MuJoCo world.

One ``step`` is one control period (``SimConfig.control_dt``). This module is the stepping: it
builds the world, teleports robots and ball, and advances MuJoCo; the other concerns are their
own modules, each owned by the ``Simulator``:

- ``sim.radio``: the step's commands are one radio packet per robot, which may be lost (the
  robot keeps the commands it had) and arrives ``VisionProfile.command_delay`` later;
- ``sim.drive``: on arrival the robots' velocities follow the commands through the drive model
  (limits, lag, errors) and are held until the next packet;
- ``sim.kicker``: IMMEDIATE kicks trigger if the ball is at the kicker, armed (ON_CONTACT)
  kickers when the ball touches the face; a kick fires ``RobotProfile.kick_delay`` later;
- ``sim.vision``: captures are taken on their physics step and delivered after the delay;
- ``sim.events``: touches, goals and outs (checked at the end of each period), robot feedback;
- ``sim.health``: MuJoCo's warnings and a finite state.

MuJoCo advances the period in one call (``mj_step`` with ``nstep``) when no robot can reach the
ball within it, otherwise by conservative advancement down to 1 ms at a time, checking after
each physics step which robot touches the ball (``sim.contact_scan``, compiled).
"""

from __future__ import annotations

import math
from typing import Mapping, Sequence

import mujoco
import numpy as np

from ..errors import InputError, require_finite
from ..frames import KickMode, RobotCommand
from .config import RobotSpec, SimConfig, engine_inputs
from .contact_scan import free_steps, touch_scan, watched
from .drive import Drive
from .events import BallEvents
from .health import Health, SimulationError
from .kicker import NO_KICK_DUE, Kicker
from .mjcf import build_mjcf
from .observation import Observation, RobotTruths, SimEvent, TruthState, sim_truth
from .radio import CommandsInForce, Radio, RadioPacket
from .records import observation
from .vision import Camera

__all__ = ["BALL_QPOS", "BALL_QVEL", "SimulationError", "Simulator"]

BALL_QPOS, BALL_QVEL = 7, 6  # sizes of the ball's free joint
CLOSING_SLACK = 0.2  #: [m/s] added to the ball's and robots' speeds when bounding how soon they can meet
GAP_SLACK = 0.002  #: [m] added to the touch tolerance in the same bound
NEVER = NO_KICK_DUE  #: a physics step that never comes (no packet on its way)


class Simulator:
    """A Small Size League field with robots and a ball, stepped in lockstep."""

    def __init__(self, config: SimConfig, robots: Sequence[RobotSpec], rng: np.random.Generator) -> None:
        specs = engine_inputs(config, robots, rng)
        self.config = config
        self.field = config.field
        self.specs: tuple[RobotSpec, ...] = specs
        self.rng = rng
        self._keys = [s.key for s in specs]
        self.index: dict[tuple[str, int], int] = {k: i for i, k in enumerate(self._keys)}
        self.xml = build_mjcf(config, specs)
        self.model = mujoco.MjModel.from_xml_string(self.xml)
        self.data = mujoco.MjData(self.model)
        n = self.n = len(specs)
        # views into MuJoCo's state
        self._qpos = self.data.qpos
        self._qvel = self.data.qvel
        self._rq = self._qpos[BALL_QPOS:].reshape(n, 3) if n else np.zeros((0, 3))
        self._rv = self._qvel[BALL_QVEL:].reshape(n, 3) if n else np.zeros((0, 3))
        self._dt = config.physics_dt
        self._nsub = config.substeps
        self._step_count = 0
        self._rb = config.ball.radius
        prof = [s.profile for s in specs]
        self._radius = np.array([p.radius for p in prof], dtype=float)
        self._vmax = np.array([p.max_speed for p in prof], dtype=float)
        kick_max = np.array([p.max_kick_speed for p in prof], dtype=float)
        self._boost = 2.0 * float(self._vmax.max(initial=0.0)) + float(kick_max.max(initial=0.0))
        self._rsum = self._radius + self._rb
        self.ball_events = BallEvents(self._keys, self.field, self._rb)  #: touches, goals, outs, feedback
        self.kicker = Kicker(config, specs, self._qpos, self._qvel, self._rq, self._rv, rng, self.ball_events,
                             self.truth)
        self._geo = (np.column_stack([self.kicker.ko, self.kicker.half_face, self._radius]) if n
                     else np.zeros((0, 3)))
        self.radio = Radio(self._keys, self.index, kick_max.tolist(), config.vision.command_loss,
                           int(round(config.vision.command_delay / self._dt)))
        self.drive = Drive(config, specs)
        self._held = CommandsInForce.stopped(n)
        self._camera = Camera(config.vision, config.physics_dt, self._keys)
        self._health = Health(self.data)
        self._cand_empty = np.zeros(0, dtype=np.int64)
        self._park()
        self.place_ball(0.0, 0.0)

    # -- set-up -----------------------------------------------------------------------------
    def _park(self) -> None:
        """Initial poses: each team in a row along its touch line (in the run-off if it is wide enough)."""
        f = self.field
        for team, sign in (("blue", -1.0), ("yellow", 1.0)):
            members = [i for i, s in enumerate(self.specs) if s.team == team]
            r = max((self._radius[i] for i in members), default=0.09)
            y = f.half_width + f.boundary / 2 if f.boundary >= 2 * r + 0.04 else f.half_width - r - 0.05
            spacing = 2 * r + 0.04
            per_row = max(1, int((f.length - 2 * r) // spacing))
            for k, i in enumerate(members):
                row, col = divmod(k, per_row)
                x = -f.half_length + r + 0.02 + col * spacing
                self._rq[i] = (x, sign * (y - row * spacing), 0.0 if team == "blue" else math.pi)
                self._rv[i] = 0.0
        mujoco.mj_forward(self.model, self.data)

    @property
    def time(self) -> float:
        """[s] simulation time."""
        return self._step_count * self._dt

    @property
    def commands_sent(self) -> int:
        """Robot commands (one per robot per step) that went over the radio."""
        return self.radio.sent

    @property
    def commands_lost(self) -> int:
        """Of ``commands_sent``, those that were lost."""
        return self.radio.lost

    @property
    def commands_in_force(self) -> CommandsInForce:
        """What each robot executes now: the last packet it received."""
        return self._held

    @property
    def robot_poses(self) -> np.ndarray:
        """(n, 3) x, y [m], theta [rad] of every robot now, by robot index (a copy)."""
        return self._rq.copy()

    def ball_gap(self, bx: float, by: float, i: int) -> float:
        """[m] distance from the surface of a ball at (bx, by) to robot i's body (negative: overlapping)."""
        return self.kicker.ball_gap(bx, by, i)

    def _robot(self, team, robot_id) -> int:
        key = (team, robot_id)
        if key not in self.index:
            known = sorted(self.index)
            raise InputError(f"unknown robot {team!r} {robot_id!r}; the simulator has {known}")
        return self.index[key]

    def _check_pose(self, i: int, x: float, y: float, others: Mapping[int, tuple[float, float]]) -> None:
        f = self.field
        s = self.specs[i]
        r = self._radius[i]
        lim_x, lim_y = f.half_length + f.boundary - r, f.half_width + f.boundary - r
        if abs(x) > lim_x or abs(y) > lim_y:
            raise InputError(f"{s.team} {s.robot_id} at ({x:.3f}, {y:.3f}) m is outside the field; "
                             f"expected |x| <= {lim_x:.3f} and |y| <= {lim_y:.3f} (inside the walls)")
        for j, (ox, oy) in others.items():
            if j == i:
                continue
            d = math.hypot(x - ox, y - oy)
            if d < r + self._radius[j]:
                o = self.specs[j]
                raise InputError(f"{s.team} {s.robot_id} at ({x:.3f}, {y:.3f}) m overlaps {o.team} {o.robot_id} "
                                 f"at ({ox:.3f}, {oy:.3f}) m: centres {d:.3f} m apart, expected >= "
                                 f"{r + self._radius[j]:.3f} m")

    def place_robot(self, team: str, robot_id: int, x: float, y: float, theta: float,
                    vx: float = 0.0, vy: float = 0.0) -> None:
        """Teleport a robot to (x, y) [m] with heading ``theta`` [rad] and world velocity (vx, vy) [m/s]."""
        self.arrange({(team, robot_id): (x, y, theta, vx, vy)})

    def arrange(self, robots: Mapping[tuple[str, int], Sequence[float]], ball: Sequence[float] | None = None) -> None:
        """Teleport several robots at once (checked against each other's new poses) and optionally the ball.

        ``robots`` maps (team, id) to (x, y, theta) or (x, y, theta, vx, vy); ``ball`` is (x, y) or
        (x, y, vx, vy). Robots not named stay where they are.
        """
        poses: dict[int, tuple[float, ...]] = {}
        for key, pose in robots.items():
            if not isinstance(key, tuple) or len(key) != 2:
                raise InputError(f"robot keys must be (team, robot_id), got {key!r}")
            i = self._robot(*key)
            vals = list(pose)
            if len(vals) not in (3, 5):
                raise InputError(f"pose of {key} must be (x, y, theta) or (x, y, theta, vx, vy), got {pose!r}")
            names = ("x", "y", "theta", "vx", "vy")
            vals = [require_finite(f"{key[0]} {key[1]} {names[k]}", v) for k, v in enumerate(vals)]
            if len(vals) == 3:
                vals += [0.0, 0.0]
            sp = math.hypot(vals[3], vals[4])
            if sp > self._vmax[i] + 1e-9:
                raise InputError(f"{key[0]} {key[1]} velocity {sp:.3f} m/s exceeds the profile's max_speed "
                                 f"{self._vmax[i]:.3f} m/s")
            poses[i] = tuple(vals)
        final = {j: (float(self._rq[j, 0]), float(self._rq[j, 1])) for j in range(self.n)}
        for i, p in poses.items():
            final[i] = (p[0], p[1])
        for i in poses:
            self._check_pose(i, final[i][0], final[i][1], final)
        for i, (x, y, th, vx, vy) in poses.items():
            self._rq[i] = (x, y, math.remainder(th, 2 * math.pi))
            self._rv[i] = (vx, vy, 0.0)
            self.ball_events.touching[i] = False
        if poses:
            self.kicker.robots_placed(poses)
        if ball is not None:
            b = list(ball)
            if len(b) not in (2, 4):
                raise InputError(f"ball must be (x, y) or (x, y, vx, vy), got {ball!r}")
            self.place_ball(*b)
        else:
            bx, by = self.data.qpos[0], self.data.qpos[1]
            for i in poses:
                self._check_ball_clear(i, bx, by)
        mujoco.mj_forward(self.model, self.data)

    def _check_ball_clear(self, i: int, bx: float, by: float) -> None:
        gap = self.kicker.ball_gap(bx, by, i)
        if gap < -1e-6:
            s = self.specs[i]
            raise InputError(f"ball at ({bx:.3f}, {by:.3f}) m overlaps {s.team} {s.robot_id} by {-gap * 1000:.1f} mm; "
                             f"place the ball outside the robot (e.g. at its kicker face), or move robots and "
                             f"ball together with arrange(robots, ball=...)")

    def place_ball(self, x: float, y: float, vx: float = 0.0, vy: float = 0.0) -> None:
        """Teleport the ball to (x, y) [m], on the floor, moving (vx, vy) [m/s] without spin (sliding)."""
        x, y = require_finite("ball x", x), require_finite("ball y", y)
        vx, vy = require_finite("ball vx", vx), require_finite("ball vy", vy)
        f = self.field
        lim_x, lim_y = f.half_length + f.boundary - self._rb, f.half_width + f.boundary - self._rb
        if abs(x) > lim_x or abs(y) > lim_y:
            raise InputError(f"ball at ({x:.3f}, {y:.3f}) m is outside the walls; expected |x| <= {lim_x:.3f} "
                             f"and |y| <= {lim_y:.3f}")
        if math.hypot(vx, vy) > 20.0:
            raise InputError(f"ball speed {math.hypot(vx, vy):.2f} m/s is not plausible; expected <= 20 m/s")
        for i in range(self.n):
            self._check_ball_clear(i, x, y)
        d = self.data
        d.qpos[0:7] = (x, y, self._rb, 1.0, 0.0, 0.0, 0.0)
        d.qvel[0:6] = (vx, vy, 0.0, 0.0, 0.0, 0.0)
        self.ball_events.ball_placed()
        self.kicker.ball_placed()
        mujoco.mj_forward(self.model, d)

    # -- state ------------------------------------------------------------------------------
    def truth(self) -> TruthState:
        """The true state now (the robots' entries and the ball's spin are computed when first read)."""
        qp = self._qpos.copy()
        qv = self._qvel.copy()
        return sim_truth(self._step_count * self._dt, qp, qv, RobotTruths(self._keys, self.index, qp, qv, BALL_QPOS,
                                                                          BALL_QVEL))

    # -- stepping ---------------------------------------------------------------------------
    def step(self, commands: Sequence[RobotCommand] = ()) -> Observation:
        """Advance one control period. ``commands``: ``RobotCommand``s (robots without one are commanded
        to stop) or one ``CommandArrays`` (every robot, by index; the same step, bit for bit)."""
        self.radio.send(commands, self._step_count, self.rng)
        events: list[SimEvent] = []
        kicked: set[int] = set()
        cand = self._advance(self._step_count + self._nsub, events, kicked)
        sc = self._step_count
        t = sc * self._dt
        self._health.check(t)
        qpos = self._qpos
        feedback = self.ball_events.end_step(cand, t, qpos[0], qpos[1], events, kicked)
        camera = self._camera
        frames = camera.deliver(sc) if camera.has_due(sc) else ()
        return observation(t, frames, self.truth(), feedback, tuple(events))

    def _advance(self, end: int, events: list, kicked: set) -> np.ndarray:
        """Step MuJoCo to physics step ``end``: packets arrive, kicks fire, the camera captures, touches
        are scanned where a robot can reach the ball. Returns the robots watched last (int64 indices)."""
        n = self.n
        cfg = self.config
        tol = cfg.touch_tolerance
        cooldown = cfg.kick_cooldown
        margin = tol + GAP_SLACK
        model, data, camera = self.model, self.data, self._camera
        qpos, qvel = self._qpos, self._qvel
        rq, rv, rsum = self._rq, self._rv, self._rsum
        queue = self.radio.queue
        kicker = self.kicker
        contacts = self.ball_events
        face_seen, touching, last_kick = contacts.face_seen, contacts.touching, kicker.last_kick
        dt = self._dt
        mj_step = mujoco.mj_step
        cap = camera.capture_step()
        cand = self._cand_empty
        fresh = False  # cand is up to date
        sc = self._step_count
        # the next packet's arrival, the next delayed kick and the armed kickers, refreshed when they change
        arrival = queue[0][0] if queue else NEVER  # RadioPacket.arrival (by index: faster)
        due = kicker.next_due
        armed = self._held[2]  # CommandsInForce.armed (by index: faster)
        while sc < end:
            if arrival <= sc:
                while queue and queue[0][0] <= sc:
                    self._receive(queue.popleft(), events, kicked)
                arrival = queue[0][0] if queue else NEVER
                due = kicker.next_due
                armed = self._held[2]
                fresh = False
            if due <= sc:
                kicker.fire_due(sc, events, kicked)
                due = kicker.next_due
                fresh = False
            if not fresh:
                cand = watched(rq, rv, rsum, qpos, qvel, (end - sc) * dt, margin, CLOSING_SLACK, self._boost) \
                    if n else self._cand_empty
                fresh = True
            limit = cap if cap < end else end
            if arrival < limit:
                limit = arrival
            if due < limit:
                limit = due
            room = limit - sc
            if len(cand):
                free = free_steps(rq, rv, cand, rsum, qpos, qvel, dt, margin, CLOSING_SLACK)
                if free < room:
                    room = free
                if room > 1:
                    mj_step(model, data, room - 1)
                # the last physics step before a possible touch: check the near robots after it
                pvx, pvy = qvel[0], qvel[1]
                mj_step(model, data)
                sc += room
                self._step_count = sc
                code = touch_scan(rq, cand, self._geo, self._rb, qpos, tol, touching, face_seen, armed,
                                  last_kick, sc * dt, cooldown)
                if code:
                    contacts.face_dirty = True
                    if code == 2:
                        if kicker.on_contact(cand, np.array([pvx, pvy]), armed, self._held[1], sc, events,
                                             kicked, tol):
                            fresh = False
                        due = kicker.next_due
            else:
                mj_step(model, data, room)
                sc += room
                self._step_count = sc
            if sc == cap:
                camera.capture_poses(sc, qpos, rq, self.rng)
                cap = camera.capture_step()
        return cand

    def _receive(self, packet: RadioPacket, events: list, kicked: set) -> None:
        """A step's commands reach the robots: new commands in force, the drive update, IMMEDIATE kicks."""
        held, immediate = self.radio.receive(packet, self._held)
        self._held = held
        motion, kick_speed, _ = held
        sc = self._step_count
        self.drive.respond(self._rq, self._rv, motion, sc, self.rng)
        if immediate:
            kicker, t = self.kicker, self.time
            for i in immediate:  # IMMEDIATE: now, if the ball is at the kicker
                if kicker.can_fire(i, t) and kicker.at_face(i, self.config.kick_reach):
                    kicker.trigger(i, float(kick_speed[i]), KickMode.IMMEDIATE, None, sc, events, kicked)
