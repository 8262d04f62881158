"""The Gymnasium environments (issue 19): the checker passes, seeded rollouts repeat, the vector
API on processes works, an action repeated k times is k steps, observations are our world model's, the hand-made skill can succeed and
a robot standing still cannot (and the residual wrapper without a correction is that skill), and bad options and actions are refused by name."""

import math
import warnings

import gymnasium
import numpy as np
import pytest
from gymnasium.utils.env_checker import check_env

import sslcombo.gym  # noqa: F401  (registers the environments)
from sslcombo.errors import ConfigError, InputError, StateError
from sslcombo.gym import OneTwoThreeEnv, RedirectEnv
from sslcombo.gym.policies import make_policy
from sslcombo.gym.residual import ResidualAction
from sslcombo.kick_model import RedirectModel
from sslcombo.world.ball_model import load_ball

IDS = ("sslcombo/Redirect-v0", "sslcombo/OneTwoThree-v0")


@pytest.mark.parametrize("cls", [RedirectEnv, OneTwoThreeEnv])
def test_check_env_passes(cls):
    env = cls(plant="rsim-like")
    with warnings.catch_warnings(record=True) as record:  # the checker warns about what it finds
        warnings.simplefilter("always")
        check_env(env, skip_render_check=True)
    assert [str(w.message) for w in record] == []
    env.close()


def _rollout(env_id, seed, steps, **options):
    env = gymnasium.make(env_id, **options)
    obs, info = env.reset(seed=seed)
    rng = np.random.default_rng(seed)
    out = [obs]
    rewards = []
    for _ in range(steps):
        obs, r, term, trunc, info = env.step(rng.uniform(-1, 1, env.action_space.shape).astype(np.float32))
        out.append(obs)
        rewards.append(r)
        if term or trunc:
            break
    env.close()
    return np.array(out), rewards, info


@pytest.mark.parametrize("env_id", IDS)
def test_a_seeded_rollout_repeats_bit_for_bit(env_id):
    a = _rollout(env_id, 7, 120, plant="varied", plants=2)
    b = _rollout(env_id, 7, 120, plant="varied", plants=2)
    np.testing.assert_array_equal(a[0], b[0])
    assert a[1] == b[1] and a[2] == b[2]
    c = _rollout(env_id, 8, 5, plant="varied", plants=2)
    assert not np.array_equal(a[0][0], c[0][0])  # another seed, another episode


def test_an_action_repeated_k_times_is_k_steps_of_the_same_action():
    one = gymnasium.make("sslcombo/Redirect-v0", plant="varied", plants=2)
    three = gymnasium.make("sslcombo/Redirect-v0", plant="varied", plants=2, action_repeat=3)
    o1, _ = one.reset(seed=9)
    o3, _ = three.reset(seed=9)
    rng = np.random.default_rng(9)
    for _ in range(40):  # 1.2 s: through A's wait and its pass (the world model skipped in between)
        a = rng.uniform(-1, 1, 3).astype(np.float32)
        total = 0.0
        for _ in range(3):
            o1, r, term, trunc, i1 = one.step(a)
            total += r
            if term or trunc:
                break
        o3, r3, term3, trunc3, i3 = three.step(a)
        np.testing.assert_array_equal(o1, o3)
        assert (total, term, trunc, i1["t"]) == (r3, term3, trunc3, i3["t"])
        if term or trunc:
            break
    assert three.unwrapped.step_dt == pytest.approx(0.03)
    with pytest.raises(ConfigError, match="action_repeat"):
        RedirectEnv(action_repeat=0)


def test_the_vector_api_runs_on_processes_and_matches_single_environments():
    envs = gymnasium.make_vec("sslcombo/Redirect-v0", num_envs=2, vectorization_mode="async", plant="exact")
    try:
        obs, info = envs.reset(seed=3)
        assert obs.shape == (2, envs.single_observation_space.shape[0])
        actions = np.zeros((2, 3), dtype=np.float32)
        for _ in range(10):
            obs, r, term, trunc, info = envs.step(actions)
    finally:
        envs.close()
    single, _, _ = _rollout_still("sslcombo/Redirect-v0", 3, 10, plant="exact")
    np.testing.assert_array_equal(obs[0], single)  # the first sub-environment is seeded 3


def _rollout_still(env_id, seed, steps, **options):
    env = gymnasium.make(env_id, **options)
    obs, info = env.reset(seed=seed)
    for _ in range(steps):
        obs, r, term, trunc, info = env.step(np.zeros(env.action_space.shape, dtype=np.float32))
    env.close()
    return obs, r, info


def test_observations_are_our_world_models_not_the_truth_and_the_ai_keeps_nominal_models():
    env = RedirectEnv(plant="varied")
    obs, info = env.reset(seed=5)
    for _ in range(30):
        obs, *_ = env.step(np.array([0.5, 0.0, 0.3], dtype=np.float32))
    np.testing.assert_array_equal(obs, env.observe())  # made from env.world, our world model's state
    b_truth = env.setup.sim.truth().robots[("blue", env.ids["B"])]
    b_seen = env.world.our(env.ids["B"])
    L = env.world.field.half_length
    assert obs[1] == np.float32(b_seen.pos[0] / L)
    assert obs[1] != np.float32(b_truth.pos[0] / L)  # vision noise and delay: not the truth
    ctx = env.skill_context
    assert ctx.ball == load_ball() and ctx.redirect == RedirectModel()
    assert env.setup.sim.config.redirect != RedirectModel()  # ... while the plant is another


def test_the_hand_made_skill_redirects_and_standing_still_does_not():
    env = gymnasium.make("sslcombo/Redirect-v0", plant="exact")
    wins, returns = {}, {}
    for name in ("hand-made", "still"):
        policy = make_policy(name, env)
        wins[name] = 0
        for seed in (101, 104):
            obs, _ = env.reset(seed=seed)
            total = 0.0
            while True:
                obs, r, term, trunc, info = env.step(policy(obs, env.unwrapped.view()))
                total += r
                if term or trunc:
                    break
            returns[name, seed] = total
            wins[name] += info["is_success"]
            if info["is_success"]:
                assert total > 1.0  # the success's 1 and the shaped approach and aim
    assert wins == {"hand-made": 2, "still": 0}
    # the residual wrapper with no correction is the hand-made skill, step for step
    res = ResidualAction(env, 0.3)
    obs, _ = res.reset(seed=104)
    assert obs.shape == (24,) and res.observation_space.contains(obs)
    total = 0.0
    while True:
        obs, r, term, trunc, info = res.step(np.zeros(3))
        total += r
        if term or trunc:
            break
    assert info["is_success"] and total == returns["hand-made", 104]
    with pytest.raises(ConfigError, match="residual scale"):
        ResidualAction(env, 0.0)


def _reachable(root, limit=50_000):
    """Every object reachable from ``root`` through attributes, slots and containers."""
    seen, stack = {}, [root]
    while stack and len(seen) < limit:
        o = stack.pop()
        if id(o) in seen or isinstance(o, (str, bytes, int, float, type)) or o is None:
            continue
        seen[id(o)] = o
        if isinstance(o, dict):
            stack += [*o.keys(), *o.values()]
        elif isinstance(o, (list, tuple, set)):
            stack += list(o)
        else:
            stack += list(getattr(o, "__dict__", {}).values())
            stack += [getattr(o, n) for c in type(o).__mro__ for n in getattr(c, "__slots__", ()) if hasattr(o, n)]
            stack += [c.cell_contents for c in (getattr(o, "__closure__", None) or ()) if c.cell_contents is not None]
    return list(seen.values())


def test_the_hand_made_policy_holds_nothing_of_the_simulator():
    env = OneTwoThreeEnv(plant="varied")
    policy = make_policy("hand-made", env)
    obs, _ = env.reset(seed=2)
    for _ in range(40):
        obs, *_ = env.step(policy(obs, env.view()))
    found = _reachable(policy)
    assert any(type(o).__name__ == "RedirectCourse" for o in found)  # the walk does reach the skills
    sim = {id(env.setup.sim), id(env.setup.plant), id(env.setup.sim.config), id(env)}
    assert not [o for o in found if id(o) in sim or type(o).__module__.startswith("sslcombo.sim")]


def test_bad_options_and_actions_are_refused_by_name():
    with pytest.raises(ConfigError, match="plant profile 'nope'"):
        RedirectEnv(plant="nope")
    with pytest.raises(ConfigError, match="plant_seed"):
        RedirectEnv(plant_seed=-1)
    with pytest.raises(ConfigError, match="keeper"):
        OneTwoThreeEnv(keeper="none")
    env = RedirectEnv(plant="exact")
    with pytest.raises(StateError, match="reset"):
        env.step(np.zeros(3))
    with pytest.raises(ConfigError, match="unknown reset options"):
        env.reset(seed=1, options={"plnat": "exact"})
    env.reset(seed=1, options={"plant": "rsim-like", "plant_seed": 4})
    assert env.setup.plant.profile == "rsim-like"
    with pytest.raises(InputError, match="finite"):
        env.step(np.array([math.nan, 0.0, 0.0]))
    with pytest.raises(InputError, match="3 numbers"):
        env.step(np.zeros(4))
