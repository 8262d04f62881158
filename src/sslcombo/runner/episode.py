"""One episode: a scenario and a seed, the AI against the opponents on the embedded simulator.

``run_episode`` builds the simulator from the scenario (field, our profile with its speed limit,
the opponents' profile, the vision profile), places the robots at their seeded, jittered start
poses with the ball at A's kicker, and then, every control step, feeds the delivered vision
frames to each team's own world model, ticks our ``TeamAI`` (blue) and the opponents (yellow),
and steps the simulator with both teams' commands. The ``EpisodeReferee`` ends the episode at a goal,
an interception, the ball leaving the field or stopping, or the timeout; the loop is bounded by
the timeout in control steps, so it never hangs.

The simulator runs on a *plant* (``sim.plant``) drawn from the scenario's plant profile: the
ball, the kicker's law on a moving ball, the camera and radio, each robot's drive and kicker.
The AIs never see it: they are built from the nominal models only, as a team starts before it
has measured its robots.

Randomness: one ``np.random.default_rng(seed)`` spawned into independent child generators, one
each for the simulator (kick errors, vision noise), the start jitter and our AI (the positioning
search's candidates with ``positioning = "search"``, the adaptive selector's choices with
``selector = "adaptive"``); the plant has its own seed (``plant_seed``).

With ``learner`` (a ``stp.adaptive.PlayLearner``, for ``selector = "adaptive"``) the team picks its
play with it, and the learner is updated after the episode with what the team observes of the
outcome: the referee's goal or no goal (``metrics["adaptive"]``). Same scenario, seed and plant
seed, same episode, bit for bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np

from .. import recording
from ..ai_presets import parse_ai
from ..errors import ConfigError
from ..calibration.beliefs import our_beliefs
from ..opponents.team import OpponentTeam
from ..profiles import load_robot_profile, load_vision_profile
from ..scenario import Scenario, scenario_table, scenario_thetas
from ..sim.config import RobotSpec, SimConfig
from ..sim.engines import CONTROL_DT, PHYSICS_DT, make_engine
from ..sim.plant import Plant, draw_plant, load_plant_profile
from ..stp.team import TeamAI
from ..world.ball_model import load_ball
from ..world.model import WorldModel
from ..world.own_kicks import OwnKickModel
from ..world.response import RobotResponse
from .outcome import EpisodeReferee, PassPlan, trial_class
from .setup import ROLE_IDS, episode_rngs, our_team_ai, play_params, start_poses



@dataclass(frozen=True, slots=True)
class EpisodeResult:
    """How one episode ended."""

    outcome: str  #: "goal", "intercepted", "out_of_field", "ball_stopped" or "timeout"
    failure: str | None  #: None (a goal from the shooter's shot) or one of ``outcome.FAILURE_CLASSES``
    play: str  #: the play that ran ("shoot", "direct-pass", "123"; "select" if none started)
    duration: float  #: [s] simulated time until the end
    events: tuple  #: the simulator's events as dicts {"t", "kind", "team", "id", "detail"}
    metrics: dict  #: per-episode figures (see ``EpisodeReferee.summary``) plus the selection's decisions
    recording: dict | None = None  #: ``sslcombo.recording`` document when ``record=True``
    scenario: str = ""
    seed: int = 0
    adapt: object = None  #: ``adapt.learner.Adaptation`` after the episode's kicks (when run with ``adapt``)

    @property
    def success(self) -> bool:
        return self.trial_class == "success"

    @property
    def trial_class(self) -> str:
        """"success" or the failure class, as the episode's referee judged it (``outcome.trial_class``)."""
        return trial_class(self.outcome, self.failure)


@dataclass(frozen=True, slots=True)
class EpisodeSetup:
    """Everything an episode runs: the engine on its plant, and each team's own AI."""

    sim: object  #: the engine (``sim.Simulator`` or ``sim.rsim_backend.RsimEngine``) on ``plant``
    blue_wm: WorldModel  #: our world model (nominal models: it never sees the plant)
    team: TeamAI
    yellow_wm: WorldModel | None
    opponents: OpponentTeam
    poses: object  #: ``runner.setup.StartPoses``
    ours: object  #: our robots' nominal profile (what the AI believes)
    plant: Plant  #: what the simulator is: hidden from both AIs, recorded in the result
    adapt: object = None  #: our AI's ``Adaptation`` (online learning), None: off
    observer: object = None  #: its ``KickObserver``


def scenario_calibration(s: Scenario, plant_seed: int):
    """The calibration our AI uses in scenario ``s`` on plant ``plant_seed`` (None: nominal models)."""
    if not s.calibration:
        return None
    if s.calibration == "auto":
        from ..calibration.auto import calibration_for

        return calibration_for(engine=s.engine, plant=s.plant, plant_seed=None if s.plant == "exact" else int(plant_seed),
                               field=s.field_name, profile=s.profile)
    from ..calibration.file import load_calibration

    return load_calibration(s.calibration)


def build(s: Scenario, seed: int, plant_seed: int | None = None, learner=None, adapt=None) -> EpisodeSetup:
    """The engine on its plant, both teams' world models and AIs, and the start poses.

    The plant is drawn from the scenario's plant profile with ``plant_seed`` (default: ``seed``,
    a new plant per episode); the AIs are built from the nominal models only, never from the
    plant or the simulator's config (``tests/runner/test_plant_hidden.py`` checks it).
    """
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)):
        raise ConfigError(f"episode seed must be an integer, got {seed!r}")
    sim_rng, jitter_rng, ai_rng = episode_rngs(seed)
    fld = s.field
    plant_seed = int(seed) if plant_seed is None else plant_seed
    # What the AIs believe: the nominal models, as a team knows them before it measures anything;
    # our AI may have measured this plant's test bed instead (a calibration: vision only).
    nominal_ball = load_ball()
    ours = load_robot_profile(s.profile).limited(s.speed_limit)
    theirs = load_robot_profile(s.opponent_profile)
    vision = load_vision_profile(s.vision)
    beliefs = our_beliefs(scenario_calibration(s, plant_seed), nominal_ball, ours, vision,
                          [ROLE_IDS[r] for r in sorted(s.attackers)], s.redirect_aim, period=CONTROL_DT)
    observer = None
    if adapt is not None and adapt is not False:
        from ..adapt.learner import Adaptation
        from ..adapt.observer import KickObserver

        if adapt is True:
            adapt = Adaptation.from_beliefs(beliefs.redirect, beliefs.actuation, [ROLE_IDS[r] for r in sorted(s.attackers)])
        beliefs = adapt.adapted(beliefs, max_kick_speed=ours.max_kick_speed, max_speed=ours.max_speed)
        observer = KickObserver(beliefs.ball, ours.kicker_offset + beliefs.ball.radius, team="blue")
    else:
        adapt = None
    # What the simulator is: a plant drawn around the same nominal figures, from fresh copies.
    nominal = [RobotSpec("blue", ROLE_IDS[r], load_robot_profile(s.profile).limited(s.speed_limit))
               for r in sorted(s.attackers)]
    nominal += [RobotSpec("yellow", i, load_robot_profile(s.opponent_profile)) for i in range(len(s.opponents))]
    plant = draw_plant(load_plant_profile(s.plant), plant_seed, ball=load_ball(), vision=load_vision_profile(s.vision),
                       robots=nominal)
    cfg = SimConfig(field=fld, vision=plant.vision, ball=plant.ball, physics_dt=PHYSICS_DT,
                    control_dt=CONTROL_DT, redirect=plant.redirect, kick_keeps_spin=plant.kick_keeps_spin)
    sim = make_engine(s.engine, cfg, plant.specs(), sim_rng)
    poses = start_poses(s, jitter_rng, ours, nominal_ball)
    arrangement = {("blue", ROLE_IDS[r]): (p.x, p.y, p.theta) for r, p in poses.attackers.items()}
    arrangement.update({("yellow", i): (p.x, p.y, p.theta) for i, p in enumerate(poses.opponents)})
    sim.arrange(arrangement, ball=poses.ball)
    # Each team knows the response of its own robots (radio delay, drive lag, limits): the nominal
    # one, or the calibrated one; never the plant's draws. The paper-2006 AI has no such model.
    ai = parse_ai(s.ai)
    if not ai.predict_response:
        beliefs = replace(beliefs, response=None)
    blue_wm = WorldModel(fld, beliefs.ball, our_team="blue", attack_positive_x=True, response=beliefs.response,
                         own_kicks=(OwnKickModel(beliefs.redirect, ours.kicker_offset, ours.radius)
                                    if s.predict_kicks and ai.predict_kicks else None))
    adaptive = play_params(s).selector == "adaptive"
    if adaptive and learner is None:
        raise ConfigError(f"scenario {s.name!r} asks for selector 'adaptive': give the episode a PlayLearner "
                          f"(sslcombo study adaptive [--adapt FILE])")
    team = our_team_ai(fld, ours, beliefs, "blue", CONTROL_DT, s, rng=ai_rng,
                       learner=learner if adaptive else None)
    opponents = OpponentTeam(fld, theirs, nominal_ball, [o.kind for o in s.opponents],
                             [(p.x, p.y) for p in poses.opponents], team="yellow", world_attacks_positive_x=False,
                             dt=CONTROL_DT)
    yellow_wm = (WorldModel(fld, nominal_ball, our_team="yellow", attack_positive_x=False,
                            response=RobotResponse.of(theirs, vision, period=CONTROL_DT))
                 if opponents.needs_world else None)
    return EpisodeSetup(sim, blue_wm, team, yellow_wm, opponents, poses, ours, plant, adapt, observer)


def run_episode(scenario: Scenario, seed: int, *, record: bool = False, plant_seed: int | None = None,
                learner=None, adapt=None, probe=None) -> EpisodeResult:
    """Run one episode of ``scenario`` with ``seed``; with ``record`` also return its recording.

    ``plant_seed``: which plant of the scenario's plant profile the simulator runs on (default:
    ``seed``); the drawn truths are in ``metrics["plant"]``. ``adapt`` (see ``build``): every kick of
    ours the world model sees updates a copy of it, returned in ``EpisodeResult.adapt`` and
    summarised in ``metrics["adapt"]``; the AI plays the episode on the state it started with.
    ``probe(obs, world)``: called every control step with the simulator's observation (truth
    included) and our world state, for measurements outside the AI (``benchmarks/``).

    Bad scenarios are refused before the run (``ConfigError``): the scenario parser checks the
    roles, kinds and placements; the jittered start poses and ``extra.team`` are checked here.
    """
    s = scenario
    setup = build(s, seed, plant_seed, learner,
                  adapt.copy() if hasattr(adapt, "copy") else adapt)  # the caller's stays
    adaptation, observer, verdicts = setup.adapt, setup.observer, []
    sim, blue_wm, team, yellow_wm, opponents, ours = (setup.sim, setup.blue_wm, setup.team, setup.yellow_wm,
                                                      setup.opponents, setup.ours)
    ref = EpisodeReferee(timeout=s.timeout, kicker_offset=ours.kicker_offset, team="blue",
                         ball_radius=sim.config.ball.radius, robot_radius=ours.radius)
    doc = None
    if record:
        doc = recording.new_recording(s.field, {
            "scenario": s.name, "scenario_source": s.source, "seed": int(seed),
            "scenario_table": scenario_table(s), "scenario_thetas": scenario_thetas(s),
            "plant_seed": None if plant_seed is None else int(plant_seed)})
    max_steps = int(math.ceil(s.timeout / CONTROL_DT)) + 1
    commands: list = []
    last_roles: dict = {}
    b_pos_at = {}
    for _ in range(max_steps):
        obs = sim.step(commands)
        for f in obs.frames:
            blue_wm.update(f)
            if yellow_wm is not None:
                yellow_wm.update(f)
        world = blue_wm.state(obs.time)
        if probe is not None:
            probe(obs, world)
        blue = team.tick(world)
        if observer is not None:
            verdicts += [adaptation.observe(k) for k in observer.tick(world, blue_wm.ball_detections, blue.commands)]
        blue_wm.command_sent(blue.intended, obs.time)
        yellow = opponents.tick(yellow_wm.state(obs.time) if yellow_wm is not None else None, obs.time)
        if yellow_wm is not None:
            yellow_wm.command_sent(yellow.commands, obs.time)
        ref.set_play(blue.play, blue.roles)
        ref.set_plan({k: PassPlan(*v) for k, v in team.pass_plan().items()})
        last_roles = blue.roles or last_roles
        done = ref.observe(obs.truth, obs.events)
        if ref.kicks and "C" in last_roles and "B" in last_roles and not b_pos_at:
            _remember_positions(ref, obs.truth, last_roles, b_pos_at, ours.kicker_offset + sim.config.ball.radius)
        commands = list(blue.commands) + list(yellow.commands)
        if doc is not None:
            doc["frames"].append(_frame(obs.truth, blue, yellow, commands))
        if done:
            break
    else:  # the loop bound is one step past the timeout, so the referee has ended it; be safe
        ref.observe(obs.truth, ())
        ref.time_out(float(obs.time))
    metrics = ref.summary(b_pos_at or None)
    if observer is not None:
        verdicts += [adaptation.observe(k) for k in observer.flush(blue_wm.ball_detections)]
        metrics["adapt"] = {**adaptation.summary(), "kicks": verdicts, "skipped": dict(observer.skipped)}
    metrics["decisions"] = [d.to_dict() for d in team.decisions]
    metrics["plant"] = setup.plant.to_dict()
    metrics["engine"] = s.engine
    choice = team.selector.choice
    if choice is not None:  # the adaptive selector learns what the team saw: a goal or not
        goal = trial_class(ref.outcome, ref.failure) == "success"
        learner.update(choice["class"], choice["play"], goal)
        metrics["adaptive"] = {**choice, "goal": goal, "after": learner.values(choice["class"])}
    if doc is not None:
        doc["events"] = list(ref.events)
        doc["meta"].update(outcome=ref.outcome, failure=ref.failure, play=ref.play or blue.play,
                           duration=ref.end_time)
        if "adaptive" in metrics:
            doc["meta"]["adaptive"] = metrics["adaptive"]
        if observer is not None:  # what the AI had learnt after the episode, and its verdicts
            doc["meta"]["adapt"] = metrics["adapt"]
    return EpisodeResult(ref.outcome, ref.failure, ref.play or blue.play, float(ref.end_time), tuple(ref.events),
                         metrics, doc, s.name, int(seed), adaptation)


def _remember_positions(ref: EpisodeReferee, truth, roles: dict, out: dict, contact_offset: float) -> None:
    """The redirect's reference line at B's kick, for its direction error: from the ball (where B
    kicked it) to C's contact point (``contact_offset`` [m] in front of C's centre along its heading),
    which is where B aims; C's centre would put a perfect redirect several degrees off."""
    b_id = roles.get("B")
    if any(k.robot_id == b_id and k.team == "blue" for k in ref.kicks):
        rc = truth.robots.get(("blue", roles["C"]))
        if rc is not None:
            out["B"] = (float(truth.ball_pos[0]), float(truth.ball_pos[1]))
            out["C"] = (float(rc.pos[0] + contact_offset * math.cos(rc.theta)),
                        float(rc.pos[1] + contact_offset * math.sin(rc.theta)))


def _frame(truth, blue, yellow, commands) -> dict:
    """One recording frame: the true state, the plays and tactics, the commands and debug shapes."""
    robots = []
    for (tm, rid), rt in sorted(truth.robots.items()):
        robots.append({"team": tm, "id": int(rid), "x": float(rt.pos[0]), "y": float(rt.pos[1]),
                       "theta": float(rt.theta), "vx": float(rt.vel[0]), "vy": float(rt.vel[1])})
    tactics = {f"blue:{k}": v for k, v in sorted(blue.tactics.items())}
    tactics.update({f"yellow:{k}": v for k, v in sorted(yellow.tactics.items())})
    return {
        "t": float(truth.time),
        "ball": {"x": float(truth.ball_pos[0]), "y": float(truth.ball_pos[1]),
                 "vx": float(truth.ball_vel[0]), "vy": float(truth.ball_vel[1])},
        "robots": robots,
        "play": blue.play,
        "step": blue.step,
        "tactics": tactics,
        "commands": [{"team": c.team, "id": c.robot_id, "forward": c.forward, "left": c.left, "angular": c.angular,
                      "kick_speed": c.kick_speed, "kick_mode": c.kick_mode.value} for c in commands],
        "debug": [sh.to_dict() for sh in blue.debug] + [sh.to_dict() for sh in yellow.debug],
    }
