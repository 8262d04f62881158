"""rSim (rc-robosim, the engine of rSoccer) as a second physics engine, behind ``Simulator``'s interface.

``RsimEngine(config, robots, rng)`` has ``arrange``, ``place_ball``, ``step(commands) ->
Observation``, ``truth()``, ``time``, ``config``, ``field`` and ``specs`` as ``sim.Simulator`` has,
so that the episode runner can run on either. rSim's own ODE world does the physics: its ball
(which slides, then rolls), its robots (four omni-wheels on torque-limited motors) and its kicker
(grSim's: it sets the ball's linear velocity to the kick along the heading plus the incoming
tangential component and 0.2 of the reversed normal one, and keeps the ball's spin). Around it
this module puts what ``Simulator`` puts around MuJoCo:

- the field: ours on the smallest rSim field that contains it, shifted along x so that our +x goal
  line is rSim's (``sim.rsim_field.map_field``); every position is reported in ours, and goals and
  outs are decided by ``sim.referee.Referee`` on our field;
- the radio: each step's commands are one packet per robot, lost with ``command_loss`` (the
  robot keeps its last command) and delivered ``command_delay`` later;
- the robots' firmware: the profile's ``drive_gain``, then its ``max_speed`` and
  ``max_angular_speed`` caps on the command (rSim's motors set the acceleration);
- the kicker: ON_CONTACT fires when rSim's ball sensor (``isTouchingBall``: the ball within 1 cm
  in front of the plate) feels a ball that is not moving away; IMMEDIATE fires if the sensor
  feels the ball when the packet arrives; the profile's ``kick_delay`` (the kick is missed if
  the ball has left the sensor by then), ``max_kick_speed`` (clamped with a warning),
  ``kick_gain`` and ``kick_speed_sigma``; at most one kick per ``kick_cooldown``;
- the camera: ``sim.vision.Camera`` on rSim's true state, with ``config.vision``'s noise, misses,
  drops and delay, drawing from ``rng``;
- events ("kick", "touch", "goal", "out") and feedback as ``Simulator`` reports them.

rSim steps ``physics_dt`` (2 ms, its own five ODE sub-steps of 0.4 ms each) at a time; see
docs/simulator.md, "rSim backend", for why, and for what cannot be done (robot velocities
cannot be set, every placement rebuilds rSim's world, the ball's spin is not observable).
"""

from __future__ import annotations

import math
import warnings
from collections import deque
from typing import Mapping, Sequence

import numpy as np

from ..errors import ConfigError, InputError, require_finite
from ..frames import KickMode, RobotCommand
from .config import RobotSpec, SimConfig, engine_inputs
from .health import SimulationError
from .observation import Observation, RobotFeedback, RobotTruths, SimEvent, TruthState
from .radio import CODE_IMMEDIATE, CODE_NONE, CODE_ON_CONTACT, MODE_CODE, CommandArrays, unpack_arrays
from .referee import Referee
from .rsim_field import BALL_RADIUS, KICKER_HALF_WIDTH, KICKER_OFFSET, ROBOT_RADIUS, map_field
from .vision import Camera

RSIM_DT = 0.002  #: [s] default rSim step
STATE_BALL, STATE_ROBOT = 5, 11  #: rSim's state: ball x, y, z, vx, vy; per robot x, y, dir, vx, vy, w, touch, 4 wheels
APPROACH_SLACK = 0.05  #: [m/s] ON_CONTACT fires unless the ball already moves away from the plate faster
MAX_BALL_SPEED = 20.0  #: [m/s] a placed ball faster than this is refused
_MODE = {k: float(v) for k, v in MODE_CODE.items()}  # the packet's mode column: CommandArrays' codes


def _load_robosim():
    try:
        import robosim
    except ImportError as exc:
        raise ConfigError("rSim (PyPI rc-robosim) is not installed in this environment; `make rsim` builds and "
                          "installs it (tools/build_rsim.sh)") from exc
    return robosim


class RsimEngine:
    """An SSL field with robots and a ball on rSim, stepped in lockstep like ``Simulator``."""

    def __init__(self, config: SimConfig, robots: Sequence[RobotSpec], rng: np.random.Generator, *,
                 physics_dt: float = RSIM_DT) -> None:
        specs = list(engine_inputs(config, robots, rng))
        step_ms = physics_dt * 1000.0
        if not (isinstance(physics_dt, (int, float)) and math.isfinite(step_ms) and step_ms >= 1.0 - 1e-9
                and abs(step_ms - round(step_ms)) < 1e-6):
            raise ConfigError(f"rSim's physics_dt must be a whole number of milliseconds >= 1 ms, got {physics_dt!r} s")
        ratio = config.control_dt / physics_dt
        if abs(ratio - round(ratio)) > 1e-6 or round(ratio) < 1:
            raise ConfigError(f"control_dt ({config.control_dt!r} s) must be an integer multiple of rSim's "
                              f"physics_dt ({physics_dt!r} s); the ratio is {ratio:.6g}")
        if config.vision.rate * physics_dt > 1.0 + 1e-9:
            raise ConfigError(f"vision rate {config.vision.rate!r} Hz is faster than rSim's step "
                              f"({1.0 / physics_dt:.0f} Hz); expected at most one capture per step")
        robosim = _load_robosim()
        self.config = config
        self.field = config.field
        self.mapping = map_field(config.field)  #: our field on rSim's (rSim x = our x + mapping.dx)
        self.specs: tuple[RobotSpec, ...] = tuple(specs)
        self.rng = rng
        # rows in rSim's order: its blue robots, then its yellow ones
        order = [s for s in specs if s.team == "blue"] + [s for s in specs if s.team != "blue"]
        self._order = order
        self._keys = [s.key for s in order]
        self.index: dict[tuple[str, int], int] = {k: i for i, k in enumerate(self._keys)}
        self._n_blue = sum(1 for s in order if s.team == "blue")
        n = self.n = len(order)
        prof = [s.profile for s in order]
        arr = lambda key: np.array([getattr(p, key) for p in prof], dtype=float)  # noqa: E731
        self._vmax, self._wmax = arr("max_speed"), arr("max_angular_speed")
        self._kick_max, self._kick_gain, self._kick_sigma = arr("max_kick_speed"), arr("kick_gain"), arr("kick_speed_sigma")
        self._drive_gain = arr("drive_gain")
        self._dt = float(physics_dt)
        self._step_ms = int(round(step_ms))
        self._nsub = int(round(ratio))
        self._kick_delay_steps = [int(round(p.kick_delay / self._dt)) for p in prof]
        self._cmd_delay_steps = int(round(config.vision.command_delay / self._dt))
        self._loss = float(config.vision.command_loss)
        self._camera = Camera(config.vision, self._dt, self._keys)
        self._referee = Referee(self.field, BALL_RADIUS)
        self._sc = 0  # rSim steps since the start
        # state (our coordinates), read after every rSim step
        self._q = np.zeros((n, 3))  # x, y [m], theta [rad]
        self._v = np.zeros((n, 3))  # vx, vy [m/s], omega [rad/s]
        self._ball = np.zeros(2)
        self._ball_v = np.zeros(2)
        self._ball_z = BALL_RADIUS
        self._sensor = np.zeros(n, dtype=bool)  # rSim's ball sensor (isTouchingBall)
        self._contact = np.zeros(n, dtype=bool)  # the ball touches the robot (plate or body)
        self._v_pre = np.zeros((n, 2))  # [m/s] the ball's velocity before its contact with each robot began
        self._contact_step = np.full(n, -1)  # the rSim step at which that contact began
        # radio, firmware and kicker
        self._queue: deque = deque()  # (arrival step, packet (n, 5), lost (n,) or None)
        self._held = np.zeros((n, 5))  # forward, left, angular, mode, kick speed in force
        self._set = np.zeros((n, 3))  # the velocity set-point sent to rSim: forward, left [m/s], angular [rad/s]
        self._last_kick = np.full(n, -math.inf)
        self._pending: list = []  # triggered kicks: [due step, i, speed, mode, v_in, trigger time]
        self._last_touch: tuple[str, int] | None = None
        self.commands_sent = 0  #: robot commands (one per robot per step) that went over the radio
        self.commands_lost = 0  #: of which were lost
        poses = self._parking()
        self._world = robosim.SSL(self.mapping.rsim.field_type, self._n_blue, n - self._n_blue, self._step_ms,
                                  *self._placement(poses, (0.0, 0.0, 0.0, 0.0)))
        self._check_geometry()
        self._after_placement(poses, (0.0, 0.0, 0.0, 0.0))

    # -- set-up -----------------------------------------------------------------------------
    def _check_geometry(self) -> None:
        """rSim's field and robot are the ones ``sim.rsim_field`` describes (another rc-robosim may differ)."""
        p, rf = self._world.get_field_params(), self.mapping.rsim
        want = {"length": rf.length, "width": rf.width, "goal_width": rf.goal_width, "ball_radius": BALL_RADIUS,
                "rbt_radius": ROBOT_RADIUS, "rbt_distance_center_kicker": KICKER_OFFSET,
                "rbt_kicker_width": 2 * KICKER_HALF_WIDTH}
        bad = {k: (p.get(k), v) for k, v in want.items() if p.get(k) is None or abs(p[k] - v) > 1e-9}
        if bad:
            raise ConfigError(f"this rc-robosim's geometry differs from the one sim.rsim_field expects "
                              f"(name: (rSim's, expected)): {bad}; tools/build_rsim.sh pins the version it supports")

    def _parking(self) -> np.ndarray:
        """Initial poses: each team in a row along its touch line, in the run-off if it is wide enough."""
        f = self.field
        q = np.zeros((self.n, 3))
        r = ROBOT_RADIUS
        y0 = f.half_width + f.boundary / 2 if f.boundary >= 2 * r + 0.04 else f.half_width - r - 0.05
        spacing = 2 * r + 0.04
        per_row = max(1, int((f.length - 2 * r) // spacing))
        for team, sign in (("blue", -1.0), ("yellow", 1.0)):
            rows = [i for i, k in enumerate(self._keys) if k[0] == team]
            for k, i in enumerate(rows):
                row, col = divmod(k, per_row)
                q[i] = (-f.half_length + r + 0.02 + col * spacing, sign * (y0 - row * spacing),
                        0.0 if team == "blue" else math.pi)
        return q

    def _placement(self, q: np.ndarray, ball) -> tuple[list, list, list]:
        """rSim's reset arguments: ball [x, y, vx, vy], blue and yellow [x, y, dir in degrees]."""
        dx = self.mapping.dx
        rows = [[float(x + dx), float(y), math.degrees(th)] for x, y, th in q.tolist()]
        bx, by, bvx, bvy = (float(v) for v in ball)
        return [bx + dx, by, bvx, bvy], rows[:self._n_blue], rows[self._n_blue:]

    def _after_placement(self, q: np.ndarray, ball) -> None:
        """Read rSim's state after a (re)build; its first velocities are zero, so put the true ones."""
        self._read()
        self._v[:] = 0.0
        self._ball_v[:] = (ball[2], ball[3])
        self._contact = self._contact_now()

    @property
    def time(self) -> float:
        """[s] simulation time."""
        return self._sc * self._dt

    def _row(self, key) -> int:
        if not isinstance(key, tuple) or len(key) != 2:
            raise InputError(f"robot keys must be (team, robot_id), got {key!r}")
        if key not in self.index:
            raise InputError(f"unknown robot {key[0]!r} {key[1]!r}; the engine has {sorted(self.index)}")
        return self.index[key]

    def place_robot(self, team: str, robot_id: int, x: float, y: float, theta: float,
                    vx: float = 0.0, vy: float = 0.0) -> None:
        """Teleport a robot to (x, y) [m] with heading ``theta`` [rad]; rSim cannot give it a velocity."""
        self.arrange({(team, robot_id): (x, y, theta, vx, vy)})

    def arrange(self, robots: Mapping[tuple[str, int], Sequence[float]], ball: Sequence[float] | None = None) -> None:
        """Teleport several robots at once (checked against each other's new poses) and optionally the ball.

        ``robots`` maps (team, id) to (x, y, theta) or (x, y, theta, 0, 0) [m, rad] in our field's
        coordinates; ``ball`` is (x, y) or (x, y, vx, vy) [m, m/s]. rSim places only by rebuilding
        its world, so every placement stops every robot (the robots not named stay where they
        are, at rest); an unplaced ball keeps its velocity but loses its spin.
        """
        q = self._q.copy()
        moved = []
        names = ("x", "y", "theta", "vx", "vy")
        for key, pose in robots.items():
            i = self._row(key)
            vals = list(pose)
            if len(vals) not in (3, 5):
                raise InputError(f"pose of {key} must be (x, y, theta) or (x, y, theta, vx, vy), got {pose!r}")
            vals = [require_finite(f"{key[0]} {key[1]} {names[k]}", v) for k, v in enumerate(vals)]
            if len(vals) == 5 and (vals[3] != 0.0 or vals[4] != 0.0):
                raise InputError(f"{key[0]} {key[1]} velocity ({vals[3]:.3f}, {vals[4]:.3f}) m/s: rSim cannot set a "
                                 f"robot's velocity (its API places robots at rest); expected (0, 0)")
            q[i] = (vals[0], vals[1], math.remainder(vals[2], 2 * math.pi))
            moved.append(i)
        for i in moved:
            self._check_pose(i, q)
        if ball is None:
            b = (float(self._ball[0]), float(self._ball[1]), float(self._ball_v[0]), float(self._ball_v[1]))
        else:
            vals = list(ball)
            if len(vals) not in (2, 4):
                raise InputError(f"ball must be (x, y) or (x, y, vx, vy), got {ball!r}")
            vals = [require_finite(f"ball {'x y vx vy'.split()[k]}", v) for k, v in enumerate(vals)]
            b = tuple(vals) if len(vals) == 4 else (vals[0], vals[1], 0.0, 0.0)
            self._check_ball(b)
        for i in range(self.n) if ball is not None else moved:
            self._check_ball_clear(i, q, b[0], b[1])
        self._world.reset(*self._placement(q, b))
        for i in moved:
            self._last_kick[i] = -math.inf
        if ball is not None:
            self._pending = []
            self._referee.reset()
            self._last_touch = None
        elif moved:
            self._pending = [k for k in self._pending if k[1] not in moved]
        self._after_placement(q, b)

    def place_ball(self, x: float, y: float, vx: float = 0.0, vy: float = 0.0) -> None:
        """Teleport the ball to (x, y) [m], moving (vx, vy) [m/s] without spin (it slides, then rolls).

        rSim places only by rebuilding its world: the robots stay where they are, at rest."""
        self.arrange({}, ball=(x, y, vx, vy))

    def _check_pose(self, i: int, q: np.ndarray) -> None:
        f = self.field
        key = self._keys[i]
        x, y = q[i, 0], q[i, 1]
        lim_x, lim_y = f.half_length + f.boundary - ROBOT_RADIUS, f.half_width + f.boundary - ROBOT_RADIUS
        if abs(x) > lim_x or abs(y) > lim_y:
            raise InputError(f"{key[0]} {key[1]} at ({x:.3f}, {y:.3f}) m is outside the field; expected "
                             f"|x| <= {lim_x:.3f} and |y| <= {lim_y:.3f} (inside the walls)")
        for j in range(self.n):
            d = math.hypot(x - q[j, 0], y - q[j, 1])
            if j != i and d < 2 * ROBOT_RADIUS:
                o = self._keys[j]
                raise InputError(f"{key[0]} {key[1]} at ({x:.3f}, {y:.3f}) m overlaps {o[0]} {o[1]} at "
                                 f"({q[j, 0]:.3f}, {q[j, 1]:.3f}) m: centres {d:.3f} m apart, expected >= "
                                 f"{2 * ROBOT_RADIUS:.3f} m (rSim's robots)")

    def _check_ball(self, b) -> None:
        f = self.field
        x, y, vx, vy = b
        lim_x, lim_y = f.half_length + f.boundary - BALL_RADIUS, f.half_width + f.boundary - BALL_RADIUS
        if abs(x) > lim_x or abs(y) > lim_y:
            raise InputError(f"ball at ({x:.3f}, {y:.3f}) m is outside the walls; expected |x| <= {lim_x:.3f} "
                             f"and |y| <= {lim_y:.3f}")
        if math.hypot(vx, vy) > MAX_BALL_SPEED:
            raise InputError(f"ball speed {math.hypot(vx, vy):.2f} m/s is not plausible; expected <= "
                             f"{MAX_BALL_SPEED:.0f} m/s")

    def _check_ball_clear(self, i: int, q: np.ndarray, bx: float, by: float) -> None:
        gap = float(_ball_gaps(q[i:i + 1], bx, by)[0])
        if gap < -1e-6:
            key = self._keys[i]
            raise InputError(f"ball at ({bx:.3f}, {by:.3f}) m overlaps {key[0]} {key[1]} by {-gap * 1000:.1f} mm "
                             f"(rSim's robot: radius {ROBOT_RADIUS} m, kicker plate {KICKER_OFFSET} m in front); "
                             f"place the ball outside the robot, or move robots and ball together with "
                             f"arrange(robots, ball=...)")

    # -- state ------------------------------------------------------------------------------
    def _read(self) -> None:
        """rSim's state into ours (called exactly once per rSim step: its velocities are differences
        from the previous call)."""
        st = np.asarray(self._world.get_state(), dtype=float)
        if not np.all(np.isfinite(st)):
            raise SimulationError(f"rSim's state stopped being finite at t={self.time:.3f} s")
        dx = self.mapping.dx
        self._ball[:] = (st[0] - dx, st[1])
        self._ball_z = float(st[2])
        self._ball_v[:] = st[3:5]
        if not 0.0 <= self._ball_z <= 1.0:
            raise SimulationError(f"the ball left the floor (height {self._ball_z:.3f} m) at t={self.time:.3f} s")
        if self.n:
            r = st[STATE_BALL:STATE_BALL + STATE_ROBOT * self.n].reshape(self.n, STATE_ROBOT)
            self._q[:, 0] = r[:, 0] - dx
            self._q[:, 1] = r[:, 1]
            self._q[:, 2] = np.remainder(np.radians(r[:, 2]) + math.pi, 2 * math.pi) - math.pi
            self._v[:, 0:2] = r[:, 3:5]
            self._v[:, 2] = np.radians(r[:, 5])
            self._sensor = r[:, 6] > 0.5

    def _contact_now(self) -> np.ndarray:
        """Robots the ball touches now: rSim's sensor, or the ball within touch_tolerance of the body."""
        if not self.n:
            return self._sensor.copy()
        gaps = _ball_gaps(self._q, float(self._ball[0]), float(self._ball[1]))
        return self._sensor | (gaps <= self.config.touch_tolerance)

    def truth(self) -> TruthState:
        """The true state now, in our field's coordinates (rSim does not report the ball's spin: zeros)."""
        robots = RobotTruths(self._keys, self.index, self._q.ravel().copy(), self._v.ravel().copy())
        return TruthState(self.time, self._ball.copy(), self._ball_v.copy(), robots, self._ball_z, np.zeros(3))

    # -- stepping ---------------------------------------------------------------------------
    def step(self, commands: Sequence[RobotCommand] = ()) -> Observation:
        """Advance one control period. Robots without a command are commanded to stop."""
        n = self.n
        packet = self._intake(commands)
        lost = None
        if self._loss > 0.0 and n:
            lost = self.rng.random(n) < self._loss
            nl = int(np.count_nonzero(lost))
            self.commands_lost += nl
            if nl == 0:
                lost = None
        self.commands_sent += n
        self._queue.append((self._sc + self._cmd_delay_steps, packet, lost))
        events: list[SimEvent] = []
        kicked: set[int] = set()
        felt = np.zeros(n, dtype=bool)
        for _ in range(self._nsub):
            while self._queue and self._queue[0][0] <= self._sc:
                self._receive(self._queue.popleft())
            fire = self._due(events) if self._pending else {}
            actions = [[0.0, f, l, w, 0.0, 0.0, 0.0, 0.0] for f, l, w in self._set.tolist()]
            for i, kick in fire.items():
                actions[i][5] = kick[0]
            v_before, b_before = self._ball_v.copy(), self._ball.copy()
            self._world.step(actions)
            self._sc += 1
            self._read()
            for i, kick in fire.items():
                self._kick_event(i, kick, b_before, events)
                kicked.add(i)
            self._touches(v_before, kicked, events)
            felt |= self._sensor
            if self._sc == self._camera.capture_step():
                self._camera.capture_poses(self._sc, self._ball, self._q, self.rng)
        ev = self._referee.check(float(self._ball[0]), float(self._ball[1]))
        if ev is not None:
            kind, detail = ev
            lt = self._last_touch
            detail["last_touch"] = list(lt) if lt else None
            if kind == "goal":
                events.append(SimEvent(self.time, "goal", detail["scoring_team"], None, detail))
            else:
                events.append(SimEvent(self.time, "out", lt[0] if lt else None, lt[1] if lt else None, detail))
        frames = self._camera.deliver(self._sc) if self._camera.has_due(self._sc) else ()
        feedback = {k: RobotFeedback(bool(felt[i]), i in kicked) for i, k in enumerate(self._keys)}
        return Observation(self.time, frames, self.truth(), feedback, tuple(events))

    def _intake(self, commands) -> np.ndarray:
        """The step's commands as a packet (n, 5): forward, left, angular, mode (0 none, 1 IMMEDIATE,
        2 ON_CONTACT), kick speed (clamped to the profile's maximum, with a warning). ``commands``:
        ``RobotCommand``s or one ``CommandArrays``, as ``Simulator.step``."""
        if type(commands) is CommandArrays:
            motion, speed, armed, now = unpack_arrays(commands, self._keys, self._kick_max.tolist(), self._kick_max, 4)
            mode = np.where(armed, float(CODE_ON_CONTACT), float(CODE_NONE))
            mode[now] = CODE_IMMEDIATE
            return np.column_stack([motion, mode, speed])
        pkt = np.zeros((self.n, 5))
        seen = set()
        for c in commands:
            if not isinstance(c, RobotCommand):
                raise InputError(f"commands must be RobotCommand, got {type(c).__name__}")
            i = self._row((c.team, c.robot_id))
            if i in seen:
                raise InputError(f"two commands for {c.team} {c.robot_id} in one step; expected at most one")
            seen.add(i)
            ks = c.kick_speed
            if c.kick_mode is not KickMode.NONE and ks > self._kick_max[i]:
                warnings.warn(f"kick speed {ks:.2f} m/s for {c.team} {c.robot_id} exceeds the profile's "
                              f"max_kick_speed {self._kick_max[i]:.2f} m/s; clamped", stacklevel=3)
                ks = float(self._kick_max[i])
            pkt[i] = (c.forward, c.left, c.angular, _MODE[c.kick_mode], ks if c.kick_mode is not KickMode.NONE else 0.0)
        return pkt

    def _receive(self, packet) -> None:
        """A packet reaches the robots: new set-points (the firmware's gain and caps), arming, IMMEDIATE kicks."""
        _, pkt, lost = packet
        if lost is not None:  # a robot whose packet is lost keeps what it had (no IMMEDIATE in it)
            np.copyto(pkt, self._held, where=lost[:, None])
        self._held = pkt
        g = self._drive_gain
        f, l, w = pkt[:, 0] * g, pkt[:, 1] * g, pkt[:, 2] * g
        sp = np.hypot(f, l)
        scale = np.where(sp > self._vmax, self._vmax / np.where(sp > 0, sp, 1.0), 1.0)
        self._set = np.column_stack([f * scale, l * scale, np.clip(w, -self._wmax, self._wmax)])
        for i in np.flatnonzero(pkt[:, 3] == 1.0).tolist():
            if self._sensor[i] and self._charged(i):
                self._trigger(i, float(pkt[i, 4]), KickMode.IMMEDIATE, self._ball_v.copy())
            pkt[i, 3] = 0.0  # done: a robot that keeps this command (lost packets) does not kick again

    def _charged(self, i: int) -> bool:
        return self.time - self._last_kick[i] >= self.config.kick_cooldown

    def _approaching(self, i: int) -> bool:
        """The ball is not moving away from robot i's plate (relative to the plate, with a small slack)."""
        x, y, th = self._q[i]
        vx, vy, w = self._v[i]
        bx, by = self._ball
        rel_x = self._ball_v[0] - (vx - w * (by - y))
        rel_y = self._ball_v[1] - (vy + w * (bx - x))
        return rel_x * math.cos(th) + rel_y * math.sin(th) <= APPROACH_SLACK

    def _v_in(self, i: int) -> np.ndarray:
        """The ball's velocity before it reached robot i: before the step in which the contact began,
        if that was this step; else (a ball that has lain at the plate) its velocity now."""
        return (self._v_pre[i] if self._contact_step[i] == self._sc else self._ball_v).copy()

    def _trigger(self, i: int, speed: float, mode: KickMode, v_in: np.ndarray) -> None:
        """The kicker is triggered: its plate fires at the start of the next step plus ``kick_delay``."""
        self._last_kick[i] = self.time  # the capacitor is discharging: no second trigger within the cooldown
        self._pending.append((self._sc + self._kick_delay_steps[i], i, speed, mode, v_in, self.time))

    def _due(self, events: list) -> dict:
        """Triggered kicks whose time has come, {i: (speed, commanded, mode, t_trigger, v_in)}, if the
        sensor still feels the ball (rSim kicks only then); else a touch with ``kick_missed``."""
        due = [k for k in self._pending if k[0] <= self._sc]
        self._pending = [k for k in self._pending if k[0] > self._sc]
        fire = {}
        for _, i, speed, mode, v_in, t_trig in due:
            if self._sensor[i] and i not in fire:
                fire[i] = self._kick_speed(i, speed) + (mode, t_trig, v_in)
            else:
                key = self._keys[i]
                events.append(SimEvent(self.time, "touch", key[0], key[1],
                                       {"ball_vel": self._ball_v.tolist(), "face": True, "kick_missed": True,
                                        "mode": mode.value, "t_trigger": t_trig, "pos": self._ball.tolist()}))
                self._last_touch = key
        return fire

    def _kick_speed(self, i: int, commanded: float) -> tuple[float, float]:
        """(speed sent to rSim, commanded speed): the robot's kick gain and the per-kick error."""
        if commanded <= 0.0:
            return (0.0, commanded)
        e = float(self.rng.standard_normal())
        return (max(0.0, commanded * self._kick_gain[i] * (1.0 + self._kick_sigma[i] * e)), commanded)

    def _kick_event(self, i: int, kick: tuple, pos: np.ndarray, events: list) -> None:
        """The kick event of a plate that fired at the start of the last step; ``v_out`` is the ball's
        velocity over that step, as rSim reports it."""
        speed, commanded, mode, t_trig, v_in = kick
        key = self._keys[i]
        t = self.time - self._dt
        detail = {"mode": mode.value, "commanded_speed": float(commanded), "speed": float(speed),
                  "direction": float(self._q[i, 2]), "pos": pos.tolist(), "v_in": v_in.tolist(),
                  "v_out": self._ball_v.tolist()}
        if t_trig is not None:
            detail["t_trigger"] = t_trig
        events.append(SimEvent(t, "kick", key[0], key[1], detail))
        self._last_touch = key

    def _touches(self, v_before: np.ndarray, kicked: set, events: list) -> None:
        """After a step: contacts that begin, and armed kickers whose sensor feels the ball.

        A contact that begins is a touch event, unless the robot kicked in this step or the contact
        triggers its armed kicker (then it is the kick's, as in ``Simulator``)."""
        now = self._contact_now()
        started = now & ~self._contact
        self._contact = now
        for i in np.flatnonzero(started).tolist():
            self._v_pre[i] = v_before
            self._contact_step[i] = self._sc
        t = self.time
        armed = (self._held[:, 3] == 2.0) & self._sensor
        for i in np.flatnonzero(armed).tolist():
            if self._charged(i) and self._approaching(i):
                self._trigger(i, float(self._held[i, 4]), KickMode.ON_CONTACT, self._v_in(i))
                self._last_touch = self._keys[i]
                started[i] = False
        for i in np.flatnonzero(started).tolist():
            if i in kicked or any(k[1] == i for k in self._pending):
                continue
            key = self._keys[i]
            events.append(SimEvent(t, "touch", key[0], key[1], {"ball_vel": v_before.tolist(),
                                                               "face": bool(self._sensor[i]),
                                                               "pos": self._ball.tolist()}))
            self._last_touch = key


def _ball_gaps(q: np.ndarray, bx: float, by: float) -> np.ndarray:
    """[m] (n,) distance from the ball's surface to each rSim robot (disc cut flat by the kicker plate)."""
    c, s = np.cos(q[:, 2]), np.sin(q[:, 2])
    dx, dy = bx - q[:, 0], by - q[:, 1]
    lx, ly = c * dx + s * dy, -s * dx + c * dy
    body = np.hypot(dx, dy) - ROBOT_RADIUS - BALL_RADIUS
    corner = np.hypot(lx - KICKER_OFFSET, np.maximum(np.abs(ly) - KICKER_HALF_WIDTH, 0.0)) - BALL_RADIUS
    return np.where(lx > KICKER_OFFSET, corner, body)
