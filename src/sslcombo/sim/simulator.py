"""The embedded simulator: lockstep ``step(commands) -> Observation`` on a MuJoCo world.

One ``step`` is one control period (``SimConfig.control_dt``). The step's commands are one radio
packet per robot: each may be lost (``VisionProfile.command_loss``; the robot keeps the last
command it received) and arrives ``VisionProfile.command_delay`` later. When a packet arrives
the robots' velocities are updated by the drive model (``sim.limits.drive_response``: the
profile's speed and acceleration limits, a first-order lag of ``drive_time_constant`` and a
relative drive error ``drive_noise``) and held until the next one; IMMEDIATE kicks trigger if
the ball is at the kicker. MuJoCo advances the period: in one call (``mj_step`` with ``nstep``)
when no robot can reach the ball within it, otherwise by conservative advancement down to 1 ms
at a time, checking after each physics step which robot touches the ball (``sim.contact_scan``)
and triggering armed (ON_CONTACT) kickers when the ball touches the kicker face. A triggered
kick fires ``RobotProfile.kick_delay`` later, and hits only if the ball is then still in front of
the face within ``SimConfig.kick_reach``; otherwise it is a touch. Vision captures are taken on
their physics step and delivered after the profile's delay. Goals and outs are checked at the end
of each period.

A kick sets the ball's velocity (world frame; zero spin, or its spin kept with
``SimConfig.kick_keeps_spin``) to
``v_robot + RedirectModel.outgoing(speed, heading, v_in - v_robot)``, where speed (times the robot's
``kick_gain``) and heading carry the profile's random errors and ``v_in`` is the ball's velocity just before it reached the
face (ON_CONTACT) or when the plate hits it (IMMEDIATE); commanded speeds above
``max_kick_speed`` are clamped with a warning.
"""

from __future__ import annotations

import math
import warnings
from collections import deque
from typing import Mapping, Sequence

import mujoco
import numpy as np

from ..errors import ConfigError, InputError, SslComboError, require_finite
from ..frames import KickMode, RobotCommand
from .config import RobotSpec, SimConfig
from .contact_scan import free_steps, touch_scan, watched
from .limits import N_PARAMS, P_ACC, P_ALPHA, P_BRAKE, P_BX, P_BY, P_LAG, P_VMAX, P_WMAX, drive_response, near_ball
from .mjcf import build_mjcf
from .observation import Observation, RobotFeedback, RobotTruths, SimEvent, TruthState
from .referee import Referee
from .vision import Camera

BALL_QPOS, BALL_QVEL = 7, 6  # sizes of the ball's free joint
APPROACH_SLACK = 0.05  #: [m/s] ON_CONTACT fires unless the ball already moves away from the face faster
CLOSING_SLACK = 0.2  #: [m/s] added to the ball's and robots' speeds when bounding how soon they can meet
GAP_SLACK = 0.002  #: [m] added to the touch tolerance in the same bound
_NONE, _IMMEDIATE, _ON_CONTACT = KickMode.NONE, KickMode.IMMEDIATE, KickMode.ON_CONTACT


class SimulationError(SslComboError, RuntimeError):
    """MuJoCo became unstable or the state stopped being finite."""


class Simulator:
    """A Small Size League field with robots and a ball, stepped in lockstep."""

    def __init__(self, config: SimConfig, robots: Sequence[RobotSpec], rng: np.random.Generator) -> None:
        if not isinstance(config, SimConfig):
            raise ConfigError(f"config must be a SimConfig, got {type(config).__name__}")
        if not isinstance(rng, np.random.Generator):
            raise ConfigError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
        specs = list(robots)
        for s in specs:
            if not isinstance(s, RobotSpec):
                raise ConfigError(f"robots must be RobotSpec, got {type(s).__name__}")
        keys = [s.key for s in specs]
        dup = sorted({k for k in keys if keys.count(k) > 1})
        if dup:
            raise ConfigError(f"duplicate robots {dup}; each (team, robot_id) must appear once")
        self.config = config
        self.field = config.field
        self.specs: tuple[RobotSpec, ...] = tuple(specs)
        self.rng = rng
        self.index: dict[tuple[str, int], int] = {k: i for i, k in enumerate(keys)}
        self.xml = build_mjcf(config, specs)
        self.model = mujoco.MjModel.from_xml_string(self.xml)
        self.data = mujoco.MjData(self.model)
        n = len(specs)
        self.n = n
        prof = [s.profile for s in specs]
        arr = lambda key: np.array([getattr(p, key) for p in prof], dtype=float)  # noqa: E731
        self._radius = arr("radius")
        self._ko = arr("kicker_offset")
        self._half_face = np.sqrt(np.maximum(self._radius ** 2 - self._ko ** 2, 0.0))
        self._vmax = arr("max_speed")
        self._acc = arr("acceleration")
        self._brake = arr("braking")
        self._wmax = arr("max_angular_speed")
        self._alpha = arr("angular_acceleration")
        self._kick_max = arr("max_kick_speed")
        self._rb = config.ball.radius
        f = config.field
        self._bound_x = f.half_length + f.boundary - self._radius
        self._bound_y = f.half_width + f.boundary - self._radius
        self._boost = 2.0 * float(self._vmax.max(initial=0.0)) + float(self._kick_max.max(initial=0.0))
        self._keys = [s.key for s in specs]
        self._rsum = self._radius + self._rb
        self._no_feedback = {s.key: RobotFeedback(False, False) for s in specs}
        self._dt = config.physics_dt
        self._nsub = config.substeps
        self._step_count = 0
        self._camera = Camera(config.vision, config.physics_dt, self._keys)
        self._referee = Referee(self.field, self._rb)
        self._last_kick = np.full(n, -math.inf)
        self._touching = np.zeros(n, dtype=bool)
        self._last_touch: tuple[str, int] | None = None
        self._warn_counts = self._warnings()
        self._warn_rec = self.data.warning[mujoco.mjtWarning.mjWARN_BADQACC]
        # views into MuJoCo's state
        self._qpos = self.data.qpos
        self._qvel = self.data.qvel
        self._rq = self._qpos[BALL_QPOS:].reshape(n, 3) if n else np.zeros((0, 3))
        self._rv = self._qvel[BALL_QVEL:].reshape(n, 3) if n else np.zeros((0, 3))
        self._rx, self._ry, self._rth = (self._rq[:, k] for k in range(3))
        self._rvx, self._rvy, self._rw = (self._rv[:, k] for k in range(3))
        # the radio link, the drive model and the kicker's delay
        vis = config.vision
        self._loss = float(vis.command_loss)
        self._cmd_delay_steps = int(round(vis.command_delay / self._dt))
        self._queue: deque = deque()  # (arrival step, cmd (n, 3), kicks [(i, mode, speed)], lost (n,) or None)
        self._held = np.zeros((n, 5))  # the packet in force per robot (see _intake), IMMEDIATE cleared
        self._cmd = self._held[:, 0:3]  # the command each robot executes: forward, left [m/s], angular [rad/s]
        self._armed = np.zeros(n, dtype=bool)  # ON_CONTACT in force
        self._arm_speed = np.zeros(n)  # [m/s] its kick speed
        self._face_seen = np.zeros(n, dtype=bool)  # the ball sensor felt the ball during this step
        tau = arr("drive_time_constant")
        T = config.control_dt
        self._par = np.empty((n, N_PARAMS))
        for col, val in ((P_VMAX, self._vmax), (P_ACC, self._acc), (P_BRAKE, self._brake), (P_WMAX, self._wmax),
                         (P_ALPHA, self._alpha), (P_BX, self._bound_x), (P_BY, self._bound_y)):
            self._par[:, col] = val
        with np.errstate(divide="ignore"):
            self._par[:, P_LAG] = np.where(tau > 0, -np.expm1(-T / np.where(tau > 0, tau, 1.0)), 1.0)
        self._drive_sigma = arr("drive_noise")
        self._noisy_drive = bool((self._drive_sigma > 0).any())
        self._noise_steps = max(1, int(round(config.drive_noise_interval / self._dt)))
        self._next_noise = 0  # physics step of the next drive-error draw
        # drive errors per robot (sim.limits.drive_response): the persistent gain error of each
        # robot's drive (forward, left, angular) plus the redrawn noise
        self._gain_err = np.zeros((n, 5))
        for col in (0, 3, 4):
            self._gain_err[:, col] = arr("drive_gain") - 1.0
        self._err = self._gain_err.copy()
        self._kick_gain = arr("kick_gain")
        self._kick_delay_steps = np.array([int(round(p.kick_delay / self._dt)) for p in prof], dtype=np.int64)
        self._pending: list = []  # triggered kicks: [due step, i, speed, mode, v_in or None, trigger time]
        self.commands_sent = 0  #: robot commands (one per robot per step) that went over the radio
        self.commands_lost = 0  #: of which were lost
        self._w_qpos = self.data.warning[mujoco.mjtWarning.mjWARN_BADQPOS]
        self._w_qvel = self.data.warning[mujoco.mjtWarning.mjWARN_BADQVEL]
        self._w_sum = self._warn_sum()
        self._cand_empty = np.zeros(0, dtype=np.int64)
        self._face_dirty = False  # face_seen has a True in it
        self._kick_max_list = self._kick_max.tolist()
        self._geo = np.column_stack([self._ko, self._half_face, self._radius]) if n else np.zeros((0, 3))
        f = self.field
        self._ref_x = f.half_length  # inside these the referee has nothing to say (fast path)
        self._ref_y = f.half_width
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

    def _ball_gap(self, bx: float, by: float, i: int) -> float:
        """[m] distance from the ball's surface to robot i's body (negative: overlapping)."""
        x, y, th = self._rx[i], self._ry[i], self._rth[i]
        c, s = math.cos(th), math.sin(th)
        dx, dy = bx - x, by - y
        lx, ly = c * dx + s * dy, -s * dx + c * dy
        ko, hf, r = self._ko[i], self._half_face[i], self._radius[i]
        if lx > ko:
            if abs(ly) <= hf:
                return lx - ko - self._rb
            return math.hypot(lx - ko, abs(ly) - hf) - self._rb
        return math.hypot(dx, dy) - r - self._rb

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
            self._last_kick[i] = -math.inf
            self._touching[i] = False
        if poses and self._pending:
            self._pending = [k for k in self._pending if k[1] not in poses]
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
        gap = self._ball_gap(bx, by, i)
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
        self._referee.reset()
        self._touching[:] = False
        self._last_touch = None
        self._pending = []
        mujoco.mj_forward(self.model, d)

    # -- state ------------------------------------------------------------------------------
    def truth(self) -> TruthState:
        """The true state now (the robots' entries are built when first read)."""
        qp = self._qpos.copy()
        qv = self._qvel.copy()
        robots = RobotTruths(self._keys, self.index, qp, qv, BALL_QPOS, BALL_QVEL)
        # the free joint's angular velocity is in the ball's frame: rotate it by the ball's
        # quaternion (w, x, y, z): v + 2 w (u x v) + 2 u x (u x v), u = (x, y, z)
        w, x, y, z = qp[3:7].tolist()
        a, b, c = qv[3:6].tolist()
        tx, ty, tz = 2.0 * (y * c - z * b), 2.0 * (z * a - x * c), 2.0 * (x * b - y * a)
        spin = np.array([a + w * tx + (y * tz - z * ty), b + w * ty + (z * tx - x * tz), c + w * tz + (x * ty - y * tx)])
        return TruthState(self._step_count * self._dt, qp[0:2], qv[0:2], robots, float(qp[2]), spin)

    _WARNINGS = (("bad acceleration", mujoco.mjtWarning.mjWARN_BADQACC),
                 ("bad position", mujoco.mjtWarning.mjWARN_BADQPOS),
                 ("bad velocity", mujoco.mjtWarning.mjWARN_BADQVEL),
                 ("contact buffer full", mujoco.mjtWarning.mjWARN_CONTACTFULL),
                 ("constraint buffer full", mujoco.mjtWarning.mjWARN_CNSTRFULL))

    def _warnings(self) -> tuple[int, ...]:
        w = self.data.warning
        return tuple(int(w[k].number) for _, k in self._WARNINGS)

    def _warn_sum(self) -> int:
        return self._warn_rec.number + self._w_qpos.number + self._w_qvel.number

    def _check_health(self) -> None:
        """Raise SimulationError if MuJoCo warned (it resets an unstable or non-finite state) or the ball left the floor."""
        d = self.data
        z = d.qpos[2]
        if self._warn_sum() != self._w_sum or not 0.0 <= z <= 1.0:
            w = self._warnings()
            what = [name for (name, _), a, b in zip(self._WARNINGS, w, self._warn_counts) if a != b]
            self._warn_counts = w
            self._w_sum = self._warn_sum()
            if what:
                raise SimulationError(f"MuJoCo reported {', '.join(what)} at t={self.time:.3f} s; the simulation "
                                      f"is unstable (check physics_dt and contact settings)")
            if not math.isfinite(float(d.qpos.sum() + d.qvel.sum())):
                raise SimulationError(f"the state stopped being finite at t={self.time:.3f} s")
            raise SimulationError(f"the ball left the floor (height {z:.3f} m) at t={self.time:.3f} s")

    # -- stepping ---------------------------------------------------------------------------
    def step(self, commands: Sequence[RobotCommand] = ()) -> Observation:
        """Advance one control period. Robots without a command are commanded to stop."""
        n = self.n
        packet, immediate = self._intake(commands)
        lost = None
        if self._loss > 0.0 and n:
            lost = self._lost_draw()
        self.commands_sent += n
        queue = self._queue
        queue.append((self._step_count + self._cmd_delay_steps, packet, immediate, lost))

        events: list[SimEvent] = []
        kicked: set[int] = set()
        face_seen = self._face_seen
        if self._face_dirty:
            face_seen[:] = False
            self._face_dirty = False
        end = self._step_count + self._nsub
        cfg = self.config
        tol = cfg.touch_tolerance
        cooldown = cfg.kick_cooldown
        margin = tol + GAP_SLACK
        model, data, camera = self.model, self.data, self._camera
        qpos, qvel = self._qpos, self._qvel
        rq, rv, rsum = self._rq, self._rv, self._rsum
        dt = self._dt
        mj_step = mujoco.mj_step
        cap = camera.capture_step()
        cand = self._cand_empty
        fresh = False  # cand is up to date
        sc = self._step_count
        while sc < end:
            if queue[0][0] <= sc if queue else False:
                while queue and queue[0][0] <= sc:
                    self._receive(queue.popleft(), events, kicked)
                fresh = False
            pending = self._pending
            if pending:
                due = min(k[0] for k in pending)
                if due <= sc:
                    self._fire_due(events, kicked)
                    fresh = False
            if not fresh:
                cand = watched(rq, rv, rsum, qpos, qvel, (end - sc) * dt, margin, CLOSING_SLACK, self._boost) \
                    if n else self._cand_empty
                fresh = True
            limit = cap if cap < end else end
            if queue and queue[0][0] < limit:
                limit = queue[0][0]
            if self._pending:
                due = min(k[0] for k in self._pending)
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
                code = touch_scan(rq, cand, self._geo, self._rb, qpos, tol, self._touching, face_seen, self._armed,
                                  self._last_kick, sc * dt, cooldown)
                if code:
                    self._face_dirty = True
                    if code == 2 and self._check_touches(cand, np.array([pvx, pvy]), events, kicked, tol):
                        fresh = False
            else:
                mj_step(model, data, room)
                sc += room
                self._step_count = sc
            if sc == cap:
                self._capture()
                cap = camera.capture_step()
        touching = self._touching
        if not len(cand):
            touching[:] = False
        elif len(cand) < n:
            keep = np.zeros(n, dtype=bool)
            keep[cand] = True
            touching &= keep
        self._check_health()
        x, y = qpos[0], qpos[1]
        ref = self._referee
        if ref.status != "in" or abs(x) > self._ref_x or abs(y) > self._ref_y:
            ev = ref.check(float(x), float(y))
            if ev is not None:
                kind, detail = ev
                lt = self._last_touch
                detail["last_touch"] = list(lt) if lt else None
                if kind == "goal":
                    events.append(SimEvent(self.time, "goal", detail["scoring_team"], None, detail))
                else:
                    events.append(SimEvent(self.time, "out", lt[0] if lt else None, lt[1] if lt else None, detail))
        frames = camera.deliver(sc) if camera.has_due(sc) else ()
        if kicked or self._face_dirty:
            feedback = dict(self._no_feedback)
            for i in kicked | set(np.flatnonzero(face_seen).tolist()):
                feedback[self._keys[i]] = RobotFeedback(ball_contact=bool(face_seen[i]), kicked=i in kicked)
        else:
            feedback = self._no_feedback
        return Observation(sc * dt, frames, self.truth(), feedback, tuple(events))

    def _lost_draw(self) -> np.ndarray | None:
        """This step's lost packets (n,) bool, or None if none is lost (one uniform per robot)."""
        lost = self.rng.random(self.n) < self._loss
        nl = int(np.count_nonzero(lost))
        if nl == 0:
            return None
        self.commands_lost += nl
        return lost

    def _intake(self, commands) -> tuple[np.ndarray, bool]:
        """The step's commands as a packet (n, 5): forward, left, angular, kick mode (0 none, 1
        IMMEDIATE, 2 ON_CONTACT), kick speed (clamped); and whether any IMMEDIATE kick is in it."""
        n = self.n
        if not isinstance(commands, (list, tuple)):
            commands = list(commands)
        if not commands:
            return np.zeros((n, 5)), False
        flat = [0.0] * (5 * n)
        idx = []
        index = self.index
        kmax = self._kick_max_list
        immediate = False
        RC = RobotCommand
        try:
            for c in commands:
                if type(c) is not RC and not isinstance(c, RC):
                    raise InputError(f"commands must be RobotCommand, got {type(c).__name__}")
                i = index[(c.team, c.robot_id)]
                idx.append(i)
                j = 5 * i
                flat[j] = c.forward
                flat[j + 1] = c.left
                flat[j + 2] = c.angular
                mode = c.kick_mode
                if mode is not _NONE:
                    ks = c.kick_speed
                    if ks > kmax[i]:
                        warnings.warn(f"kick speed {ks:.2f} m/s for {c.team} {c.robot_id} exceeds the profile's "
                                      f"max_kick_speed {kmax[i]:.2f} m/s; clamped", stacklevel=3)
                        ks = kmax[i]
                    if mode is _IMMEDIATE:
                        flat[j + 3] = 1.0
                        immediate = True
                    else:
                        flat[j + 3] = 2.0
                    flat[j + 4] = ks
        except KeyError:
            c = commands[len(idx)]
            self._robot(c.team, c.robot_id)
            raise
        if len(set(idx)) != len(idx):
            i = next(i for i in idx if idx.count(i) > 1)
            raise InputError(f"two commands for {self._keys[i][0]} {self._keys[i][1]} in one step; "
                             f"expected at most one")
        return np.array(flat).reshape(n, 5), immediate

    def _receive(self, packet, events: list, kicked: set) -> None:
        """A step's commands reach the robots: new commands in force, the drive update, IMMEDIATE kicks."""
        _, pkt, immediate, lost = packet
        if lost is not None:  # a robot whose packet is lost keeps what it had (no IMMEDIATE in it)
            np.copyto(pkt, self._held, where=lost[:, None])
            immediate = immediate and bool((pkt[:, 3] == 1.0).any())
        self._held = pkt
        self._cmd = pkt[:, 0:3]
        self._armed = pkt[:, 3] == 2.0
        self._arm_speed = pkt[:, 4]
        if self.n:
            sc = self._step_count
            if self._noisy_drive and sc >= self._next_noise:
                self._err = self._gain_err + self._drive_sigma[:, None] * self.rng.standard_normal((self.n, 5))
                while self._next_noise <= sc:
                    self._next_noise += self._noise_steps
            drive_response(self._rq, self._rv, self._cmd, self._err, self._par, self.config.control_dt)
        if immediate:
            t = self.time
            for i in np.flatnonzero(pkt[:, 3] == 1.0).tolist():  # IMMEDIATE: now, if the ball is at the kicker
                if self._can_fire(i, t) and self._at_face(i, self.config.kick_reach):
                    self._trigger(i, float(pkt[i, 4]), KickMode.IMMEDIATE, None, events, kicked)
                pkt[i, 3] = 0.0  # done: a robot that keeps this command (lost packets) does not kick again

    def _trigger(self, i: int, speed: float, mode: KickMode, v_in, events: list, kicked: set) -> None:
        """The kicker is triggered: it fires now, or after the profile's ``kick_delay``."""
        k = int(self._kick_delay_steps[i])
        if k == 0:
            self._fire(i, speed, mode, events, v_in if v_in is not None else self._qvel[0:2].copy())
            kicked.add(i)
        else:
            t = self.time
            self._last_kick[i] = t  # the capacitor is discharging: no second trigger
            self._pending.append([self._step_count + k, i, speed, mode, v_in, t])

    def _fire_due(self, events: list, kicked: set) -> None:
        """Fire the triggered kicks whose delay is over: a kick if the ball is in the plate's reach, else a touch."""
        sc = self._step_count
        due = [k for k in self._pending if k[0] <= sc]
        self._pending = [k for k in self._pending if k[0] > sc]
        reach = self.config.kick_reach
        for _, i, speed, mode, v_in, t_trig in due:
            if self._at_face(i, reach):
                self._fire(i, speed, mode, events, v_in if v_in is not None else self._qvel[0:2].copy(),
                           t_trigger=t_trig)
                kicked.add(i)
            else:
                s = self.specs[i]
                q = self._qpos
                events.append(SimEvent(self.time, "touch", s.team, s.robot_id,
                                       {"ball_vel": self._qvel[0:2].tolist(), "face": True, "kick_missed": True,
                                        "mode": mode.value, "t_trigger": t_trig, "pos": [float(q[0]), float(q[1])]}))
                self._last_touch = s.key

    def _check_touches(self, cand, pre_v, events, kicked, tol) -> bool:
        """After a physics step: touches, and armed kickers the ball touches. True if the ball was disturbed."""
        d = self.data
        bx, by = float(d.qpos[0]), float(d.qpos[1])
        t = self.time
        changed = False
        for i in cand.tolist():
            gap = self._ball_gap(bx, by, i)
            touching = gap <= tol
            if not touching:
                self._touching[i] = False
                continue
            face = self._at_face(i, tol)
            if face:
                self._face_seen[i] = True
            if face and self._armed[i] and self._can_fire(i, t) and self._approaching(i, pre_v):
                self._trigger(i, float(self._arm_speed[i]), KickMode.ON_CONTACT, pre_v, events, kicked)
                changed = True
                if i in kicked:
                    bx, by = float(d.qpos[0]), float(d.qpos[1])
                else:  # a delayed kick: the contact is a touch until the plate fires
                    self._last_touch = self.specs[i].key
            elif not self._touching[i]:
                s = self.specs[i]
                events.append(SimEvent(t, "touch", s.team, s.robot_id,
                                       {"ball_vel": pre_v.tolist(), "face": bool(face), "pos": [bx, by]}))
                self._last_touch = s.key
                changed = True
            self._touching[i] = True
        return changed

    def _capture(self) -> None:
        self._camera.capture_poses(self._step_count, self._qpos, self._rq, self.rng)

    def _candidates(self, horizon: float) -> np.ndarray:
        """Robots that could touch the ball within ``horizon`` [s] (int64 indices); the stepping watches only these."""
        if self.n == 0:
            return self._cand_empty
        q, v = self._qpos, self._qvel
        vb = math.hypot(v[0], v[1]) + CLOSING_SLACK
        return near_ball(self._rx, self._ry, self._rvx, self._rvy, self._rsum, float(q[0]), float(q[1]), vb,
                         horizon, self.config.touch_tolerance + GAP_SLACK, self._boost)

    def _can_fire(self, i: int, t: float) -> bool:
        return t - self._last_kick[i] >= self.config.kick_cooldown

    def _at_face(self, i: int, reach: float) -> bool:
        """The ball's centre lies in front of the kicker face, its surface at most ``reach`` [m] from it."""
        bx, by = self._qpos[0], self._qpos[1]
        x, y, th = self._rx[i], self._ry[i], self._rth[i]
        c, s = math.cos(th), math.sin(th)
        dx, dy = bx - x, by - y
        lx, ly = c * dx + s * dy, -s * dx + c * dy
        gap = lx - self._ko[i] - self._rb
        return abs(ly) <= self._half_face[i] and -self._rb < gap <= reach

    def _contact_velocity(self, i: int, bx: float, by: float) -> np.ndarray:
        """[m/s] velocity of robot i's body at the ball's position (translation plus rotation)."""
        x, y, _ = self._rq[i]
        vx, vy, w = self._rv[i]
        return np.array([vx - w * (by - y), vy + w * (bx - x)])

    def _approaching(self, i: int, v_ball: np.ndarray) -> bool:
        th = self._rq[i, 2]
        n = np.array([math.cos(th), math.sin(th)])
        rel = v_ball - self._contact_velocity(i, float(self.data.qpos[0]), float(self.data.qpos[1]))
        return float(rel @ n) <= APPROACH_SLACK

    def _fire(self, i: int, speed_cmd: float, mode: KickMode, events: list, v_ball: np.ndarray,
              t_trigger: float | None = None) -> None:
        """Kick: set the ball's velocity by the redirect model, with the profile's speed and angle errors."""
        p = self.specs[i].profile
        e_speed, e_angle = self.rng.standard_normal(2)
        speed = max(0.0, speed_cmd * self._kick_gain[i] * (1.0 + p.kick_speed_sigma * e_speed)) if speed_cmd > 0 else 0.0
        x, y, th = (float(v) for v in self._rq[i])
        ang = th + p.kick_angle_sigma * e_angle
        n = np.array([math.cos(ang), math.sin(ang)])
        d = self.data
        bx, by = float(d.qpos[0]), float(d.qpos[1])
        pos = [bx, by]
        v_c = self._contact_velocity(i, bx, by)
        v_rel = v_ball - v_c
        out = v_c + self.config.redirect.outgoing(speed, n, v_rel)
        # put the ball just in front of the face so that it does not start inside the robot
        c, s = math.cos(th), math.sin(th)
        ly = -s * (bx - x) + c * (by - y)
        lx = self._ko[i] + self._rb + 0.0005
        spin = self.truth().ball_spin if self.config.kick_keeps_spin else (0.0, 0.0, 0.0)
        d.qpos[0:3] = (x + c * lx - s * ly, y + s * lx + c * ly, self._rb)
        d.qpos[3:7] = (1.0, 0.0, 0.0, 0.0)  # with the identity orientation the spin is in the world frame
        d.qvel[0:6] = (out[0], out[1], 0.0, float(spin[0]), float(spin[1]), float(spin[2]))
        self._last_kick[i] = self.time
        sp = self.specs[i]
        self._last_touch = sp.key
        detail = {"mode": mode.value, "commanded_speed": float(speed_cmd), "speed": float(speed),
                  "direction": float(ang), "pos": pos, "v_in": v_ball.tolist(), "v_out": out.tolist()}
        if t_trigger is not None:
            detail["t_trigger"] = t_trigger
        events.append(SimEvent(self.time, "kick", sp.team, sp.robot_id, detail))
