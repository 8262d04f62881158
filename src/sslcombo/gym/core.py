"""The machinery both gym environments share: an episode of the embedded simulator, one step per
control period, our robots' commands from the agent's action, observations from our world model.

An episode is a ``Scenario`` built from a base scenario (the robot profile, its speed limit, the
kick speeds, the vision profile) with a freshly drawn layout (``gym.layout``) and the options'
plant, vision profile and field, run through ``runner.episode.build``: so the simulator runs on a
plant the AI does not know, and our world model is the runner's (nominal models, vision frames
only). One ``step`` is one control period (``CONTROL_DT``, 10 ms): the commands go out, the
simulator advances, the delivered frames update the world model, and the observation is made
from the world model's state. With ``action_repeat`` k > 1 one step holds the action for k
control periods (the frames update the world model in each; its state is made at the end, and
in between only while the scripted A needs it) and sums their rewards. A passes, scripted: it waits the layout's delay, then our pass
skill (``stp.skills.pass_to_point``) lines it up and kicks at the scenario's pass speed to B's
kicker, once the agent's robots have settled (as the play's A waits for B to be in place) or a
second later at the latest, aiming where B's kicker is then. The agent commands its robots' local velocity (forward, left)
and turning rate, each in [-1, 1] of the robot's limits, with the kicker armed on contact at the
role's kick speed (B: the scenario's redirect speed, C: its shot speed). The episode's referee
is the runner's (``EpisodeReferee``): the ball out, stopped, intercepted or scored ends it, the
timeout truncates it.

Seeding: ``reset(seed=s)`` seeds the environment's generator, which draws one episode seed per
reset; the episode seed draws the layout and, unless a plant is fixed, the plant (so a seeded
series of resets is reproducible, and so is every episode from its seed).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import gymnasium
import numpy as np
from gymnasium import spaces

from ..errors import ConfigError, InputError, StateError
from ..frames import KickMode, RobotCommand
from ..geometry.field import Field, load_field
from ..profiles import load_robot_profile, load_vision_profile
from ..runner.episode import build
from ..runner.outcome import EpisodeReferee
from ..runner.setup import ROLE_IDS
from ..scenario import OpponentSpec, Placement, load_scenario
from ..sim.engines import CONTROL_DT
from ..sim.plant import plant_profile_names, plant_seed
from ..world.state import WorldState
from ..stp.params import PlayParams
from ..stp.skills.base import SkillContext, command
from ..stp.skills.pass_to_point import PassState, PassToPoint
from . import observation as ob
from .judge import Crossing, cos_to
from .layout import Layout, LayoutRanges

OPTIONS = ("plant", "vision", "field", "plant_seed")  #: what ``reset(options=...)`` may change for one episode
WARMUP_STEPS = 100  #: control steps at most before the world model tracks the ball and our robots
POOL_SEED = 0  #: the scenario seed of the plant pool (``plants`` > 0)
SETTLED_SPEED = 0.15  #: [m/s] A passes once the agent's robots move slower than this ...
SETTLED_TURN = 0.5  #: [rad/s] ... and turn slower than this (as the play's A waits for B),
MAX_WAIT = 1.0  #: [s] ... or at the latest this long after the layout's pass delay
W_APPROACH = 0.1  #: [1/m] shaping: the ball coming closer to B's kicker before B's kick
W_AIM = 0.3  #: shaping: cosine of a kick's direction error (B: towards C's kicker; C: the goal)


@dataclass(frozen=True, slots=True)
class AgentView:
    """What a hand-made policy may know at a step: our world model's state and what our AI
    believes, never the simulator or its plant (``policies.HandMadePolicy`` reads only this)."""

    world: WorldState  #: our world model's state at the observation
    episode: int  #: the environment's reset count (a new value: a new episode)
    roles: tuple  #: the commanded roles, in the action's order
    ids: dict  #: role -> our robot id
    layout: Layout  #: where A, B, C started
    ball_start: tuple  #: [m] the ball at A's kicker at the start
    skill: SkillContext  #: our robots' nominal profile, ball and redirect model
    params: PlayParams  #: our play's parameters (kick speeds, control modes)


@dataclass(frozen=True, slots=True)
class EpisodeConfig:
    """The options an episode runs with."""

    plant: str
    vision: str
    field: str
    plant_seed: int | None


def _check_config(c: EpisodeConfig) -> EpisodeConfig:
    if c.plant not in plant_profile_names():
        raise ConfigError(f"unknown plant profile {c.plant!r}; expected one of {plant_profile_names()}")
    load_vision_profile(c.vision)
    load_field(c.field)
    ps = c.plant_seed
    if ps is not None and (isinstance(ps, bool) or not isinstance(ps, (int, np.integer)) or ps < 0):
        raise ConfigError(f"plant_seed must be None or an integer >= 0, got {ps!r}")
    return c


class PlayEnv(gymnasium.Env):
    """Base of ``RedirectEnv`` and ``OneTwoThreeEnv`` (see the module docstring for the episode).

    Options: ``plant`` (a plant profile of ``data/plants.toml``), ``vision`` and ``field``
    (presets; default: the base scenario's), ``plant_seed`` (one fixed plant; default None: a
    plant per episode, fresh or, with ``plants`` > 0, one of a pool of that many), ``base`` (the
    scenario that gives profiles and speeds), ``shaping`` (add the shaped terms to the reward),
    ``ranges`` (``LayoutRanges``), ``timeout`` [s], ``action_repeat`` (control periods per step).
    """

    metadata = {"render_modes": []}
    roles: tuple[str, ...] = ()  #: the roles the agent commands, in the action's order
    default_timeout = 5.0  #: [s]

    def __init__(self, *, plant: str = "varied", vision: str | None = None, field: str | None = None,
                 plant_seed: int | None = None, plants: int = 0, base: str = "experiment-3", shaping: bool = True,
                 ranges: LayoutRanges | None = None, timeout: float | None = None,
                 action_repeat: int = 1) -> None:
        super().__init__()
        self.base = load_scenario(base)
        self.config = _check_config(EpisodeConfig(plant, vision or self.base.vision, field or self.base.field_name,
                                                  plant_seed))
        if isinstance(plants, bool) or not isinstance(plants, int) or plants < 0:
            raise ConfigError(f"plants must be an integer >= 0 (0: a fresh plant every episode), got {plants!r}")
        self.plants = plants
        self.shaping = bool(shaping)
        self.ranges = ranges if ranges is not None else LayoutRanges()
        if not isinstance(self.ranges, LayoutRanges):
            raise ConfigError(f"ranges must be a LayoutRanges, got {type(self.ranges).__name__}")
        self.timeout = float(timeout if timeout is not None else self.default_timeout)
        if not (math.isfinite(self.timeout) and self.timeout > 0):
            raise ConfigError(f"timeout must be a finite number of seconds > 0, got {timeout!r}")
        if isinstance(action_repeat, bool) or not isinstance(action_repeat, (int, np.integer)) or action_repeat < 1:
            raise ConfigError(f"action_repeat must be an integer >= 1 (control periods of {CONTROL_DT * 1000:.0f} ms "
                              f"per step), got {action_repeat!r}")
        self.action_repeat = int(action_repeat)
        self.step_dt = self.action_repeat * CONTROL_DT  #: [s] simulated time per step
        self.profile = load_robot_profile(self.base.profile).limited(self.base.speed_limit)  #: our robots (nominal)
        self.kick_speeds = {"A": self.base.speeds.pass_, "B": self.base.speeds.redirect, "C": self.base.speeds.shot}
        n = len(self.roles)
        self.action_space = spaces.Box(-1.0, 1.0, (3 * n,), np.float32)
        self.observation_space = spaces.Box(-ob.LIMIT, ob.LIMIT, (ob.size(n),), np.float32)
        self.feature_names = ob.names(self.roles)
        self.setup = None  #: the running episode's ``runner.episode.EpisodeSetup``
        self.world = None  #: our world model's state at the last observation (``view()`` gives it to a policy)
        self.scenario = None  #: the running episode's scenario
        self.ids = dict(ROLE_IDS)  #: role -> our robot id
        self.layout: Layout | None = None
        self.skill_context: SkillContext | None = None  #: what our AI believes (nominal models)
        self.episode_seed: int | None = None
        self.episodes = 0  #: resets so far
        self._done = True

    # -- hooks of the environments ---------------------------------------------------------
    def draw_layout(self, fld: Field, rng: np.random.Generator) -> Layout:
        raise NotImplementedError

    def opponents(self, fld: Field) -> tuple:
        """The scenario's opponents (``OpponentSpec``)."""
        return ()

    def observe(self) -> np.ndarray:
        raise NotImplementedError

    def judge(self, truth) -> tuple[float, bool | None]:
        """(this step's reward, True/False once the environment's own success test decided, else None)."""
        raise NotImplementedError

    def begin(self) -> None:
        """Called at the end of ``reset``, with the episode built."""

    # -- the episode ------------------------------------------------------------------------
    def _episode_config(self, options) -> EpisodeConfig:
        if options is None:
            return self.config
        if not isinstance(options, dict):
            raise ConfigError(f"reset options must be a dict with some of {list(OPTIONS)}, got {options!r}")
        unknown = sorted(set(options) - set(OPTIONS))
        if unknown:
            raise ConfigError(f"unknown reset options {unknown}; expected some of {list(OPTIONS)}")
        c = self.config
        return _check_config(EpisodeConfig(options.get("plant", c.plant), options.get("vision", c.vision),
                                           options.get("field", c.field), options.get("plant_seed", c.plant_seed)))

    def _plant_seed(self, cfg: EpisodeConfig, rng: np.random.Generator, episode_seed: int) -> int:
        if cfg.plant_seed is not None:
            return int(cfg.plant_seed)
        if self.plants:
            return plant_seed(POOL_SEED, int(rng.integers(self.plants)))
        return plant_seed(episode_seed, 0)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        cfg = self._episode_config(options)
        self.episode_seed = int(self.np_random.integers(0, 2 ** 62))
        rng = np.random.default_rng(self.episode_seed)
        fld = load_field(cfg.field)
        self.layout = lay = self.draw_layout(fld, rng)
        ps = self._plant_seed(cfg, rng, self.episode_seed)
        b, c = np.array(lay.b), np.array(lay.c)
        attackers = {"A": Placement(*lay.a), "B": Placement(*lay.b),
                     "C": Placement(*lay.c, math.atan2(b[1] - c[1], b[0] - c[0]))}  # C faces B
        s = self.base.with_(name=f"{type(self).__name__}-{self.episode_seed}", field_name=cfg.field, vision=cfg.vision,
                            plant=cfg.plant, play="123", positioning="fixed", jitter=0.0, timeout=self.timeout,
                            attackers=attackers, opponents=self.opponents(fld), calibration="", engine="mujoco")
        self.scenario = s
        self.setup = setup = build(s, self.episode_seed, ps)
        self.skill_context = setup.team.ctx.skill
        #: the runner's referee of the running episode (judges on the simulator's truth; the agent never sees it)
        self.referee = EpisodeReferee(timeout=s.timeout, kicker_offset=setup.ours.kicker_offset, team="blue")
        self.referee.set_play("123", self.ids)
        u = np.array(setup.poses.ball) - b
        self.pass_target = b + self.skill_context.contact_offset * u / max(float(np.hypot(*u)), 1e-9)  #: [m]
        self._passer = PassToPoint(self.skill_context)
        self._idle = {i: command(self.skill_context, i) for i in self.ids.values()}  #: still, kicker off
        self._pass_from: float | None = None  #: [s] when A began its pass
        self._events = ()
        self._b_kick = None  #: (t [s], ball [m]) of B's first kick, from the referee's kicks
        self._crossing: Crossing | None = None
        self._d_prev: float | None = None
        self._aimed: set = set()  #: roles whose kick's aim term was paid
        self._t = 0.0
        self._done = False
        self.episodes += 1
        self._warm_up()
        self.begin()
        info = {"episode_seed": self.episode_seed, "plant": cfg.plant, "plant_seed": ps, "layout": lay.to_dict()}
        return self.observe(), info

    def _feed(self, obs, state: bool = True) -> None:
        """The delivered frames into the world models; our world model's state now if ``state``."""
        setup = self.setup
        for f in obs.frames:
            setup.blue_wm.update(f)
            if setup.yellow_wm is not None:
                setup.yellow_wm.update(f)
        self._t = float(obs.time)
        if state:
            self.world = setup.blue_wm.state(self._t)

    def _passer_watches(self) -> bool:
        """Whether the scripted A's next command needs our world model's state (it waits for the
        agent's robots to settle, or lines up its pass)."""
        return self._passer.state is not PassState.KICKED and self._t + CONTROL_DT >= self.layout.pass_delay - 1e-9

    def _warm_up(self) -> None:
        """Step with everyone still until the world model tracks the ball and our robots."""
        sim = self.setup.sim
        ids = sorted(self.ids.values())
        for _ in range(WARMUP_STEPS):
            self._feed(sim.step([command(self.skill_context, i) for i in ids]))
            w = self.world
            if w.ball.status in ("tracking", "coasting") and all(w.our(i) is not None for i in ids):
                return
        raise StateError(f"the world model did not track the ball and robots {ids} within {WARMUP_STEPS} steps")

    def _agent_commands(self, action: np.ndarray) -> dict[int, RobotCommand]:
        p = self.profile
        out = {}
        for k, role in enumerate(self.roles):
            f, l, w = (float(x) for x in action[3 * k:3 * k + 3])
            out[self.ids[role]] = RobotCommand("blue", self.ids[role], f * p.max_speed, l * p.max_speed,
                                               w * p.max_angular_speed, self.kick_speeds[role], KickMode.ON_CONTACT)
        return out

    def _settled(self) -> bool:
        """Every commanded robot stands still, as our world model sees it."""
        for role in self.roles:
            r = self.robot(role)
            if r is None or math.hypot(*r.vel) >= SETTLED_SPEED or abs(r.omega) >= SETTLED_TURN:
                return False
        return True

    def _passer_command(self) -> RobotCommand:
        """A: still until the layout's delay has passed and the agent's robots have settled (or
        ``MAX_WAIT`` more has), then the pass skill until the ball is away."""
        a = self.ids["A"]
        if self._passer.state is PassState.KICKED:
            return self._idle[a]
        if self._pass_from is None and self._t >= self.layout.pass_delay and (
                self._settled() or self._t >= self.layout.pass_delay + MAX_WAIT):
            self._pass_from = self._t
            kicker = ob.contact_point(self.robot("B"), self.skill_context.contact_offset)
            if kicker is not None:
                self.pass_target = kicker
        if self._pass_from is None:
            return self._idle[a]
        return self._passer.tick(self.world, a, self.pass_target, kick_speed=self.kick_speeds["A"]).command

    def step(self, action):
        if self._done:
            raise StateError("the episode is over (or never began): call reset() first")
        try:
            a = np.asarray(action, dtype=float).reshape(self.action_space.shape)
        except (TypeError, ValueError) as exc:
            raise InputError(f"action must be {self.action_space.shape[0]} numbers in [-1, 1], got {action!r}") from exc
        if not np.all(np.isfinite(a)):
            raise InputError(f"action must be finite, got {a.tolist()}")
        agent = self._agent_commands(np.clip(a, -1.0, 1.0))
        reward = 0.0
        for k in range(self.action_repeat):
            last = k == self.action_repeat - 1
            r, success, ended = self._period(agent, last)
            reward += r
            if success is not None or ended:
                if not last:
                    self.world = self.setup.blue_wm.state(self._t)
                break
        verdict = self.referee.verdict
        terminated = success is not None or (ended and verdict.outcome != "timeout")
        truncated = not terminated and ended
        info = {"t": self._t, "stage": self.referee.stage.value}
        if terminated or truncated:
            self._done = True
            if success is None:
                success = verdict is not None and verdict.failure is None
                info.update(outcome=verdict.outcome, failure=verdict.failure)
            else:
                info.update(outcome="within_reach" if success else "outside_reach",
                            failure=None if success else "missed_redirect")
            info["is_success"] = bool(success)
        return self.observe(), float(reward), bool(terminated), bool(truncated), info

    def _period(self, agent: dict, last: bool) -> tuple[float, bool | None, bool]:
        """One control period with the agent's commands: (reward, the success test, the referee's end)."""
        setup, t = self.setup, self._t
        ours = dict(self._idle)
        ours[self.ids["A"]] = self._passer_command()
        ours.update(agent)
        mine = [ours[i] for i in sorted(ours)]
        setup.blue_wm.command_sent(mine, t)
        ywm = setup.yellow_wm
        theirs = setup.opponents.tick(ywm.state(t) if ywm is not None else None, t)
        if ywm is not None:
            ywm.command_sent(theirs.commands, t)
        obs = setup.sim.step(mine + list(theirs.commands))
        self._feed(obs, last or self._passer_watches())
        ended = self.referee.observe(obs.truth, obs.events)
        self._events = obs.events
        if self._b_kick is None and any(k.robot_id == self.ids["B"] for k in self.referee.kicks):
            k = next(k for k in self.referee.kicks if k.robot_id == self.ids["B"])
            self._b_kick = (float(k.t), np.asarray(obs.truth.ball_pos, dtype=float).copy())
        reward, success = self.judge(obs.truth)
        return reward, success, ended

    def view(self) -> AgentView:
        """What a hand-made policy may know now (see ``AgentView``)."""
        if self.setup is None:
            raise StateError("no episode yet: call reset() first")
        return AgentView(self.world, self.episodes, self.roles, dict(self.ids), self.layout, self.setup.poses.ball,
                         self.skill_context, self.setup.team.ctx.params)

    # -- for the environments ---------------------------------------------------------------
    def kick_of(self, role: str):
        """The referee's record of ``role``'s first kick (``runner.outcome.Kick``), or None."""
        return next((k for k in self.referee.kicks if k.robot_id == self.ids[role]), None)

    def aim_term(self, role: str, frm, to) -> float:
        """Once, as soon as ``role``'s first kick has its outgoing velocity: ``W_AIM`` x the cosine
        between it and ``frm`` -> ``to`` (0 without shaping, before the kick and after)."""
        k = self.kick_of(role)
        if not self.shaping or role in self._aimed or k is None or k.v_out is None:
            return 0.0
        self._aimed.add(role)
        return W_AIM * cos_to(k.v_out, frm, to)

    def redirect_terms(self, truth) -> tuple[float, bool | None]:
        """B's part of the reward, and whether its redirect crossed C's line within C's reach
        (None: not yet). Before B's kick, with shaping, ``W_APPROACH`` per metre the ball came
        closer to B's kicker this step (a potential difference: it sums to the approach made)."""
        ball = np.asarray(truth.ball_pos, dtype=float)
        if self._b_kick is None:
            d = float(np.hypot(*(ball - self.contact_truth(truth, "B"))))
            r = W_APPROACH * (self._d_prev - d) if self.shaping and self._d_prev is not None else 0.0
            self._d_prev = d
            return r, None
        t_kick, at = self._b_kick
        if self._crossing is None:
            self._crossing = Crossing(t_kick, at, self.profile)
        c = self.contact_truth(truth, "C")
        r = self.aim_term("B", at, c)
        c_id = self.ids["C"]
        touched = any(e.kind in ("touch", "kick") and e.team == "blue" and e.robot_id == c_id for e in self._events)
        return r, self._crossing.observe(float(truth.time), ball, c, touched)

    def contact_truth(self, truth, role: str) -> np.ndarray:
        """[m] the true contact point of ``role``'s kicker (for the reward)."""
        r = truth.robots[("blue", self.ids[role])]
        return np.asarray(r.pos, dtype=float) + self.skill_context.contact_offset * np.array(
            [math.cos(r.theta), math.sin(r.theta)])

    def robot(self, role: str):
        """Our world model's state of ``role``'s robot (None: not tracked)."""
        return self.world.our(self.ids[role])

    def keeper(self, fld: Field, kind: str) -> OpponentSpec:
        """A goalkeeper of ``kind`` on the goal line we attack (where the experiments put it)."""
        return OpponentSpec(kind, Placement(fld.half_length - 0.12, 0.0))
