"""Warm the AI up before play: tick a throwaway copy through a synthetic 1-2-3 shoot, so numba
compiles (or loads from its cache) every kernel the plays use before the first real frame.

numba compiles a kernel on its first call with each argument types; a cold first tick took
48 s, and the first use of a skill's planner in the middle of a pass froze the AI for seconds.
``warm_up`` builds a second world model and AI from the same factory and beliefs, and feeds
them made-up vision frames: the robots stand at a 1-2-3 arrangement scaled to the field, the
ball lies at A's kicker, then rolls (on the ball model) from A to B, from B to C and from C
towards the goal, so the selection, A's pass, B's redirect, C's shot and the receivers'
interceptions all run. Nothing of it reaches the wire or the real world model.

``sslcombo.kernels.ensure_compiled`` (issue 17) fills numba's disk cache once per version of the
kernels; this loads them into the AI's process with the configuration it will play, without a
simulator. ``TeamProcess.setup`` calls it at one place (``kernels.warm_up`` also passes
``tests/protocol/test_warm_up.py`` there).
"""

from __future__ import annotations

import logging
import math
import time

import numpy as np

from ..frames import BallDetection, RobotDetection, VisionFrame

log = logging.getLogger("sslcombo.protocol")

#: (role, x / half-length, y / half-width) of our robots; the 1-2-3 shoot of the paper's experiments
ARRANGEMENT = ((0, 0.02, -0.55), (1, 0.55, -0.55), (2, 0.55, 0.2))
GOALIE = (0, 0.95, 0.0)  #: an opponent in front of their goal
#: (from robot, to: robot id or "goal", launch speed [m/s], at most this long [s]) of each leg
LEGS = ((None, None, 0.0, 0.5), (0, 1, 2.5, 1.5), (1, 2, 2.5, 1.5), (2, "goal", 4.0, 0.6))


def _frames(field, ball_model, team: str, dt: float):
    """The synthetic vision frames, in our frame (we attack +x)."""
    hl, hw = field.length / 2, field.width / 2
    pos = {i: np.array([fx * hl, fy * hw]) for i, fx, fy in ARRANGEMENT}
    goal = np.array([hl, 0.0])
    head = {0: pos[1] - pos[0], 1: pos[2] - pos[1], 2: goal - pos[2]}
    theta = {i: math.atan2(v[1], v[0]) for i, v in head.items()}
    ours = tuple(RobotDetection(i, float(p[0]), float(p[1]), theta[i]) for i, p in pos.items())
    theirs = (RobotDetection(GOALIE[0], GOALIE[1] * hl, GOALIE[2] * hw, math.pi),)
    blue, yellow = (ours, theirs) if team == "blue" else (theirs, ours)
    reach = 0.09 + ball_model.radius + 0.005  #: ball centre in front of a robot's kicker
    n, t = 0, 0.0
    ball = pos[0] + reach * head[0] / np.linalg.norm(head[0])
    for src, dst, speed, duration in LEGS:
        if src is not None:
            start = pos[src] + reach * head[src] / np.linalg.norm(head[src])
            aim = goal if dst == "goal" else pos[dst]
            vel = speed * (aim - start) / np.linalg.norm(aim - start)
        for k in range(int(round(duration / dt))):
            if src is not None:
                ball = ball_model.predict(start, vel, k * dt)[0]
                if dst != "goal" and np.linalg.norm(ball - pos[dst]) < reach:
                    break
            yield VisionFrame(n, t, t, 0, (BallDetection(float(ball[0]), float(ball[1])),), blue, yellow)
            n, t = n + 1, t + dt


def _entry_points(field) -> None:
    """Planner calls the synthetic shoot may not reach with every play's parameters (the
    receivers' meeting-point search of B's ``along-pass-line`` control)."""
    from ..motion.bangbang import time_to_reach

    targets = np.array([[0.5, 0.2], [1.0, -0.3], [field.length / 4, 0.0]])
    time_to_reach(np.zeros(2), np.array([0.3, 0.1]), targets, 2.0, 3.0, 3.0)


def warm_up(brain_factory, beliefs, field, team: str, dt: float = 1 / 60) -> float:
    """Tick a throwaway AI (``brain_factory(field, beliefs)``) through the synthetic shoot; return
    the wall time it took [s]."""
    from ..world.model import WorldModel

    log.info("warming the AI up: compiling its kernels (a first run takes a minute or more; later runs "
             "load them from the cache)")
    t0 = time.perf_counter()
    world = WorldModel(field, beliefs.ball, our_team=team, attack_positive_x=True, response=beliefs.response)
    brain = brain_factory(field, beliefs)
    for f in _frames(field, beliefs.ball, team, dt):
        world.update(f)
        out = brain.tick(world.state(f.t_sent))
        world.command_sent(getattr(out, "intended", ()) or out.commands, f.t_sent)
    _entry_points(field)
    took = time.perf_counter() - t0
    log.info("AI warm: %.1f s", took)
    return took
