"""The positioning search: its features, its model file, its constraints, warm start and hysteresis."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from sslcombo.errors import ConfigError
from sslcombo.geometry.field import load_field
from sslcombo.profiles import load_robot_profile
from sslcombo.stp.params import PlayParams
from sslcombo.stp.positioning_search import PositioningSearch, SearchParams
from sslcombo.stp.skills.shot_target import best_shot
from sslcombo.stp.success_features import FEATURES_123, FEATURES_DIRECT, MARGIN_CAP, Scene, features_123, features_direct
from sslcombo.stp.success_model import PLAY_FEATURES, PlayModel, SuccessModel, from_dict, load_success_model
from sslcombo.world.ball_model import load_ball

FIELD = load_field("f180-2006")
PROF = load_robot_profile("cmrd2006").limited(1.0)
BALL = load_ball()
SQUARES = {"123": ("redirect_angle", "leg_ab"), "direct-pass": ("leg_ac",)}


def model(weights: dict, intercept: float = -1.0) -> SuccessModel:
    """A hand-made model (for the search's mechanics; the shipped one is fitted on trials)."""
    plays = {}
    for play, names in PLAY_FEATURES.items():
        cols = list(names) + [f"{s}^2" for s in SQUARES[play]]
        coef = np.array([weights.get(c, 0.0) for c in cols])
        plays[play] = PlayModel(play, SQUARES[play], np.zeros(len(cols)), np.ones(len(cols)), coef, intercept)
    return SuccessModel(plays)


SAFE = model({"margin_ab": 2.0, "margin_bc": 2.0, "margin_ac": 2.0, "keeper_margin": 2.0, "open_angle": 4.0})


def scene(opp) -> Scene:
    return Scene(FIELD, np.asarray(opp, dtype=float), BALL, PROF, PROF, 4.0)


def test_features_of_a_known_triangle():
    a, b, c = np.array([0.0, 0.0]), np.array([1.0, 0.0]), np.array([1.0, 1.0])
    f = dict(zip(FEATURES_123, features_123(scene(np.zeros((0, 2))), a, b, c, 2.5, 2.0)[0]))
    assert f["redirect_angle"] == pytest.approx(math.pi / 2)
    assert f["leg_ab"] == pytest.approx(1.0) and f["leg_bc"] == pytest.approx(1.0)
    assert f["v_b"] == pytest.approx(float(BALL.speed_after_distance(2.5, 1.0)))
    assert f["v_c"] == pytest.approx(float(BALL.speed_after_distance(2.0, 1.0)))
    t = float(BALL.time_to_distance(2.5, 1.0) + BALL.time_to_distance(2.0, 1.0))
    assert f["t_ball"] == pytest.approx(t)
    # no opponent: every margin at its cap, the whole goal mouth open
    assert f["margin_ab"] == f["margin_bc"] == f["keeper_margin"] == MARGIN_CAP
    assert f["open_angle"] == pytest.approx(best_shot(FIELD, c, np.zeros((0, 2)), 0.1115, 0.05).width)


def test_open_angle_and_margins_see_the_opponents():
    rng = np.random.default_rng(3)
    opp = np.array([[2.3, 0.05], [1.0, 0.35], [0.4, -0.6]])
    c = rng.uniform([0.0, -1.5], [2.0, 1.5], (20, 2))
    f = features_direct(scene(opp), [-0.5, 0.0], c, 2.5)
    r = PROF.radius + BALL.radius
    for i in range(c.shape[0]):
        assert f[i, FEATURES_DIRECT.index("open_angle")] == pytest.approx(best_shot(FIELD, c[i], opp, r, 0.05).width)
    # an opponent standing on the pass line takes the ball; one far away does not
    on = features_direct(scene([[0.5, 0.0]]), [-0.5, 0.0], [[1.5, 0.0]], 2.5)[0, FEATURES_DIRECT.index("margin_ac")]
    far = features_direct(scene([[0.5, 1.5]]), [-0.5, 0.0], [[1.5, 0.0]], 2.5)[0, FEATURES_DIRECT.index("margin_ac")]
    assert on < -0.2 < 0.2 < far


def _robot_reach(t):
    """[m] from rest in t [s] (PROF's acceleration and top speed), written out for the test."""
    t_acc = PROF.max_speed / PROF.acceleration
    return 0.5 * PROF.acceleration * t * t if t <= t_acc else 0.5 * PROF.max_speed * t_acc + PROF.max_speed * (t - t_acc)


def test_keeper_features_follow_the_ball_and_see_the_gap_it_leaves():
    keeper = [FIELD.half_length - 0.12, -0.2]
    opp = np.array([keeper, [0.3, 1.2]])
    a, b, c = np.array([-0.5, 0.4]), np.array([0.6, 0.9]), np.array([1.6, 0.45])
    r = PROF.radius + BALL.radius
    kx = keeper[0]
    # B->C heads into the goal mouth: a keeper following the ball goes to where that path crosses its line
    y_cross = b[1] + (c[1] - b[1]) * (kx - b[0]) / (c[0] - b[0])
    assert abs(y_cross) < FIELD.goal_width / 2
    names = FEATURES_123
    slow = dict(zip(names, features_123(scene(opp), a, b, c, 2.0, 1.5)[0]))  # time enough to get there
    assert slow["keeper_lag"] == pytest.approx(0.0)
    moved = opp.copy()
    moved[0, 1] = y_cross
    assert slow["open_angle_kick"] == pytest.approx(best_shot(FIELD, c, moved, r, 0.05).width)
    assert slow["open_angle"] == pytest.approx(best_shot(FIELD, c, opp, r, 0.05).width)  # the still view
    # a fast redirect leaves the keeper short of that spot when C kicks
    fast = dict(zip(names, features_123(scene(opp), a, b, c, 3.5, 3.5)[0]))
    t_ab = float(BALL.time_to_distance(3.5, np.hypot(*(b - a))))
    t_bc = float(BALL.time_to_distance(3.5, np.hypot(*(c - b))))
    # A->B does not head into the goal: towards the line from the goal centre to B first
    y1 = np.clip(b[1] * (FIELD.half_length - kx) / (FIELD.half_length - b[0]), -0.35, 0.35)
    y1 = keeper[1] + np.sign(y1 - keeper[1]) * min(abs(y1 - keeper[1]), _robot_reach(t_ab))
    y_kick = y1 + np.sign(y_cross - y1) * min(abs(y_cross - y1), _robot_reach(t_bc))
    assert fast["keeper_lag"] == pytest.approx(abs(y_cross - y_kick), abs=1e-9)
    moved[0, 1] = y_kick
    assert fast["open_angle_kick"] == pytest.approx(best_shot(FIELD, c, moved, r, 0.05).width)
    # the keeper's reaction: a shot from close in beats it, one from far out does not
    near = dict(zip(names, features_123(scene(opp), a, b, [1.7, -0.3], 2.0, 1.5)[0]))
    far = dict(zip(names, features_123(scene(opp), a, b, [-0.3, -0.3], 2.0, 1.5)[0]))
    assert near["keeper_react"] > far["keeper_react"]
    # no keeper (nobody in their defence area): an open goal
    none = dict(zip(names, features_123(scene(opp[1:]), a, b, c, 2.0, 1.5)[0]))
    assert none["keeper_react"] == MARGIN_CAP and none["keeper_lag"] == 0.0
    assert none["open_angle_kick"] == pytest.approx(none["open_angle"])


def test_model_file_round_trip_and_bad_files(tmp_path):
    X = np.random.default_rng(0).normal(size=(30, len(FEATURES_123)))
    d = SAFE.to_dict()
    back = from_dict(json.loads(json.dumps(d)))
    assert np.allclose(back.predict("123", X), SAFE.predict("123", X))
    p = SAFE.plays["123"]
    z = (p.design(X) - p.mean) / p.scale @ p.coef + p.intercept
    assert np.allclose(SAFE.predict("123", X), 1 / (1 + np.exp(-z)))
    d["plays"]["123"]["features"] = ["open_angle"]
    with pytest.raises(ConfigError, match="fitted on features"):
        from_dict(d)
    with pytest.raises(ConfigError, match="does not exist"):
        load_success_model(tmp_path / "none.json")
    with pytest.raises(ConfigError, match="shape"):
        SAFE.predict("123", X[:, :3])
    shipped = load_success_model()  # the package's model file is readable and complete
    assert set(shipped.plays) == set(PLAY_FEATURES)


def _step(search, a, b, c, opp, plays=("123", "direct-pass"), budget=None):
    others = np.vstack([np.asarray(a)[None], opp])
    return search.step(FIELD, a, b, c, others, opp, PROF, BALL, plays=plays, budget=budget)


def test_search_respects_the_rules_and_rates_enough_candidates():
    opp = np.array([[2.3, 0.0], [1.2, -0.4], [0.3, 0.6]])
    a, b, c = np.array([-0.8, -0.5]), np.array([-0.2, 1.0]), np.array([1.0, 0.8])
    pp = PlayParams()
    s = PositioningSearch(SAFE, pp, np.random.default_rng(1))
    for _ in range(5):
        found = _step(s, a, b, c, opp)
    ch, dp = found["123"], found["direct-pass"]
    assert ch.rated + dp.rated >= 2000
    for spot in (ch.b, ch.c, dp.c):
        assert FIELD.in_field(spot, margin=PROF.radius + 0.1)
        assert not FIELD.in_defense_area(spot, True, PROF.radius + 0.1)
        assert np.hypot(*(opp - spot).T).min() >= 2 * PROF.radius + 0.1
    assert pp.min_pass <= np.hypot(*(ch.b - a)) <= pp.max_pass
    assert pp.min_pass <= np.hypot(*(ch.c - ch.b)) <= pp.max_pass
    assert ch.pass_speed in SearchParams().pass_speeds and ch.redirect_speed in SearchParams().redirect_speeds
    assert 0.0 <= ch.p <= 1.0 and set(ch.features) == set(FEATURES_123)
    assert ch.features["own_clearance"] >= SearchParams().min_clear  # no teammate in the ball's way
    assert np.hypot(*(ch.c - FIELD.their_goal)) <= SearchParams().max_shot
    block = PROF.radius + BALL.radius + SearchParams().opponent_clear  # no opponent on either pass
    for p0, p1 in ((a, ch.b), (ch.b, ch.c), (a, dp.c)):
        assert min(_seg_dist(q, p0, p1) for q in opp) >= block - 1e-9
    # a set-up's deadline: with 0.6 s left the spots stay within that reach of B and C
    near = _step(s, a, b, c, opp, budget=0.6)["123"]
    for spot, start in ((near.b, b), (near.c, c)):
        assert np.hypot(*(spot - start)) <= 0.5 * PROF.acceleration * 0.6 ** 2 + 1e-9


def _seg_dist(p, s, e) -> float:
    t = float(np.clip(np.dot(p - s, e - s) / np.dot(e - s, e - s), 0.0, 1.0))
    return float(np.hypot(*(p - (s + t * (e - s)))))


def test_kernel_stops_at_its_limit_and_skips_blocked_passes():
    from sslcombo.stp.success_features import rate_123

    rng = np.random.default_rng(4)
    B, C = rng.uniform([-2, -1.5], [2, 1.5], (30, 2)), rng.uniform([0.5, -1.5], [2, 1.5], (30, 2))
    ib, ic, ivp = rng.integers(0, 30, 200), rng.integers(0, 30, 200), rng.integers(0, 4, 200)
    sc, a, VP, VR = scene([[2.33, 0.05], [1.0, 0.4]]), [-0.5, 0.0], np.array([2.0, 2.5, 3.0, 3.5]), np.array([1.5, 2.5])
    e = np.zeros(0, np.int64)
    p_all, f_all, rated = rate_123(sc, a, B, C, ib, ic, ivp, e, VP, VR, model=SAFE.plays["123"])
    p, f, k, looked = rate_123(sc, a, B, C, ib, ic, ivp, e, VP, VR, model=SAFE.plays["123"], limit=101)
    assert 101 <= k <= 102 and looked < 200 and np.all(p[2 * looked:] == -1.0)
    assert np.array_equal(p[:2 * looked], p_all[:2 * looked])  # the same candidates, the rest unrated
    pb = rate_123(sc, a, B, C, ib, ic, ivp, e, VP, VR, model=SAFE.plays["123"], block=0.3)[0]
    gone = (pb < 0) & (p_all >= 0)
    assert gone.any() and np.all(pb[~gone] == p_all[~gone])
    for n in np.flatnonzero(gone[::2]):  # each dropped pair has an opponent within 0.3 m of a pass
        legs = ((np.asarray(a), B[ib[n]]), (B[ib[n]], C[ic[n]]))
        assert min(_seg_dist(q, *leg) for q in sc.opp for leg in legs) < 0.3


def test_warm_start_never_loses_and_hysteresis_stops_the_jitter():
    opp = np.array([[2.3, 0.0], [1.2, -0.4]])
    a, b, c = np.array([-0.8, -0.5]), np.array([-0.2, 1.0]), np.array([1.0, 0.8])
    s = PositioningSearch(SAFE, PlayParams(), np.random.default_rng(2))
    ps, spots = [], []
    for _ in range(30):
        ch = _step(s, a, b, c, opp, plays=("123",))["123"]
        ps.append(ch.p)
        spots.append(np.concatenate([ch.b, ch.c]))
    assert all(q >= p - 1e-12 for p, q in zip(ps, ps[1:]))  # a static world: the incumbent never gets worse
    changes = sum(not np.allclose(x, y) for x, y in zip(spots, spots[1:]))
    s0 = PositioningSearch(SAFE, PlayParams(), np.random.default_rng(2), SearchParams(hysteresis=0.0))
    spots0 = [np.concatenate([(ch := _step(s0, a, b, c, opp, plays=("123",))["123"]).b, ch.c]) for _ in range(30)]
    changes0 = sum(not np.allclose(x, y) for x, y in zip(spots0, spots0[1:]))
    assert changes < changes0


def test_search_parameters_are_checked():
    with pytest.raises(ConfigError, match="candidates"):
        SearchParams(candidates=0)
    with pytest.raises(ConfigError, match="pass_speeds"):
        SearchParams(pass_speeds=(2.0, -1.0))
    with pytest.raises(ConfigError, match="positioning"):
        PlayParams(positioning="nowhere")


def test_compiled_rating_is_the_models_prediction_for_a_mixture():
    from sslcombo.stp.success_features import rate_123
    from sslcombo.stp.success_model import PlayMix

    rng = np.random.default_rng(5)
    comps = []
    for k in range(2):
        cols = len(FEATURES_123) + len(SQUARES["123"])
        comps.append(PlayModel("123", SQUARES["123"], rng.normal(0, 0.5, cols), rng.uniform(0.5, 2, cols),
                               rng.normal(0, 1, cols), float(rng.normal()), np.full(len(FEATURES_123), -0.5),
                               np.full(len(FEATURES_123), 2.0)))
    mix = PlayMix("123", tuple(comps), np.array([0.3, 0.7]), ("stationary", "active"))
    B, C = rng.uniform([-2, -1.5], [2, 1.5], (20, 2)), rng.uniform([0.5, -1.5], [2, 1.5], (20, 2))
    ib, ic, ivp = rng.integers(0, 20, 60), rng.integers(0, 20, 60), rng.integers(0, 4, 60)
    p, f, rated = rate_123(scene([[2.33, 0.05], [1.0, 0.4]]), [-0.5, 0.0], B, C, ib, ic, ivp, np.zeros(0, np.int64),
                           np.array([2.0, 2.5, 3.0, 3.5]), np.array([1.5, 2.5, 3.5]), model=mix)
    assert rated == 180 and p.shape == (180,)
    assert np.allclose(p, mix.predict(f), atol=1e-12)  # every row at every redirect speed, clipped like numpy
    assert np.allclose(f[1::3, 2], f[0::3, 2])  # the spots' columns shared by the pair's rows
