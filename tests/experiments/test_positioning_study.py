"""The positioning study's parts: the situation generator, the success model's fit, one searched episode."""

from __future__ import annotations

import numpy as np
import pytest

from sslcombo.errors import ConfigError
from sslcombo.experiments.positioning_study import study_scenarios, summarise
from sslcombo.experiments.situations_positioning import DEFENCES, SituationSpec, draw_situation, training_scenario
from sslcombo.experiments.success_fit import brier, fit_play, reliability, trial_features
from sslcombo.geometry.field import load_field
from sslcombo.stp.success_features import FEATURES_DIRECT
from sslcombo.stp.success_model import load_success_model


def test_situations_are_seeded_and_legal():
    spec = SituationSpec()
    fld = load_field(spec.field)
    a = [draw_situation(np.random.default_rng(5), spec) for _ in range(2)]
    assert a[0] == a[1]
    rng = np.random.default_rng(6)
    for _ in range(40):
        s = draw_situation(rng, spec)
        pts = [s.a, s.b, s.c, s.keeper, *s.field_opponents]
        d = [np.hypot(p[0] - q[0], p[1] - q[1]) for i, p in enumerate(pts) for q in pts[i + 1:]]
        assert min(d) >= 0.18
        for p in (s.b, s.c, *s.field_opponents):
            assert fld.in_field(p) and not fld.in_defense_area(p, True) and not fld.in_defense_area(p, False)
        assert spec.field_opponents[0] <= len(s.field_opponents) <= spec.field_opponents[1]


def test_study_scenarios_pair_the_positionings():
    sc = study_scenarios(3, 11)
    assert len(sc) == 3 * 2 * len(DEFENCES)
    assert [s.name for s in study_scenarios(2, 11)] == [s.name for s in sc[:8]]  # a prefix of a longer study
    by = {}
    for s in sc:
        by.setdefault((s.extra["situation_index"], s.extra["defence"]), []).append(s)
    for pair in by.values():
        t, s = pair
        assert (t.positioning, s.positioning) == ("triangle", "search")
        assert t.seed == s.seed and t.attackers == s.attackers and t.opponents == s.opponents
    kinds = {s.extra["defence"]: [o.kind for o in s.opponents] for s in sc}
    assert kinds["stationary"][0] == "stationary-goalie" and kinds["active"][:2] == ["active-goalie", "interceptor"]
    with pytest.raises(ConfigError, match="defence"):
        from sslcombo.experiments.situations_positioning import situation_scenario
        situation_scenario(draw_situation(np.random.default_rng(0)), "none", name="x", seed=0)


def test_fit_beats_a_constant_rate_on_data_it_can_explain():
    """Trials whose success follows the margin of the direct pass: the fit must find it."""
    rng = np.random.default_rng(0)
    recs = []
    for i in range(160):
        s = training_scenario(rng, i, i, direct_share=1.0)
        recs.append({"name": s.name, "config": s.to_dict(), "cls": "success"})
    X = np.array([trial_features(r)[1] for r in recs])
    m = X[:, FEATURES_DIRECT.index("margin_ac")]
    y = (rng.random(len(recs)) < 1 / (1 + np.exp(-4 * m))).astype(int)
    model, rep = fit_play("direct-pass", X, y)
    assert rep["train"] + rep["held_out"] == len(recs)
    assert rep["brier"] < rep["brier_constant"]
    assert rep["components"]["all"]["coefficients"]["margin_ac"] > 0
    # one component per defence, weighted by its share: the mixture is what the AI predicts
    defence = np.where(np.arange(len(recs)) % 4 == 0, "stationary", "active")
    mix, rep2 = fit_play("direct-pass", X, y, defence)
    assert mix.labels == ("active", "stationary") and mix.weights == pytest.approx([0.75, 0.25], abs=0.02)
    assert np.allclose(mix.predict(X), mix.weights @ mix.predict_each(X))
    assert set(rep2["components"]) == {"active", "stationary"}
    assert brier(np.array([1.0, 0.0]), np.array([1, 0])) == 0.0
    bins = reliability(np.array([0.05, 0.1, 0.95]), np.array([0, 0, 1]))
    assert [b["n"] for b in bins] == [2, 1]


def test_on_policy_rows_and_the_split_per_source():
    from sslcombo.experiments.success_data import ON_POLICY, make_model, on_policy_scenarios
    from sslcombo.experiments.success_fit import held_out
    from sslcombo.stp.success_features import FEATURES_123

    sc = on_policy_scenarios(3, 11)
    assert [s.positioning for s in sc] == ["search"] * 3 and sc[0].name == f"{ON_POLICY}-00000"
    assert on_policy_scenarios(2, 11)[1].to_dict() == sc[1].to_dict()  # the first k of n are the same
    feats = {k: 0.1 * i for i, k in enumerate(FEATURES_123)}
    searched = {"branch": "123", "search": {"play": "123", "features": feats}}
    rec = {"name": sc[0].name, "config": {**sc[0].to_dict(), "play": "123"}, "cls": "success",
           "decisions": [{"branch": "search"}, searched]}
    play, f, y = trial_features(rec)
    assert play == "123" and y == 1 and f[FEATURES_123.index("turn_c")] == pytest.approx(feats["turn_c"])
    # the searched play ended before its first kick, then the set-up timed out: no row
    assert trial_features({**rec, "decisions": [searched, {"branch": "reschedule"}, {"branch": "search"}]}) is None
    mask = held_out(["train"] * 8 + ["onpolicy"] * 4, 0.25)
    assert mask.tolist() == [False] * 6 + [True] * 2 + [False] * 3 + [True]
    with pytest.raises(ConfigError, match="seed other than"):
        make_model("/nonexistent", 10, 5, fit_only=True, on_policy=10, on_policy_seed=5)


def test_summary_counts_and_pairs():
    model = load_success_model()
    sc = study_scenarios(2, 3)
    recs = []
    for k, s in enumerate(sc):
        ok = s.extra["positioning"] == "search" or k % 3 == 0
        recs.append({"name": s.name, "config": s.to_dict(), "extra": s.extra, "cls": "success" if ok else "saved",
                     "decisions": [{"branch": "123", "search": {"p_success": 0.5}}] if s.positioning == "search"
                     else []})
    out = summarise(recs, model)
    for defence in DEFENCES:
        c = out["cells"][f"{defence}/search"]
        assert (c["count"], c["trials"], c["xg_per_attempt"]) == (2, 2, 0.5)
        t = out["cells"][f"{defence}/triangle"]
        assert t["attempts_started"] == 0 and t["xg_per_attempt"] == 0.0
        d = out["paired"][defence]
        assert d["search_minus_triangle"] == pytest.approx(1 - t["rate"])


@pytest.mark.timeout(120)
def test_one_searched_episode_plays_the_searched_spots():
    from sslcombo.runner.episode import run_episode

    s = study_scenarios(1, 4)[1]  # situation 0, stationary defence, search
    assert s.positioning == "search"
    res = run_episode(s, s.seed)
    dec = [d for d in res.metrics["decisions"] if d["branch"] == "123"]
    assert res.metrics["decisions"][0]["branch"] == "search"
    assert dec and dec[0]["search"]["rated"] >= 2000
    assert dec[0]["b_spot"] == dec[0]["search"]["b_spot"] and 0 <= dec[0]["search"]["p_success"] <= 1


def test_figure_positioning_command(tmp_path):
    from click.testing import CliRunner

    from sslcombo.experiments.figure_cli import figure

    out = tmp_path / "spots.png"
    res = CliRunner().invoke(figure, ["positioning", "--seed", "2", "--situation", "1", "--out", str(out)])
    assert res.exit_code == 0, res.output
    assert out.stat().st_size > 10_000 and "search: B (" in res.output
    bad = CliRunner().invoke(figure, ["positioning", "--model", str(tmp_path / "none.json"), "--out", str(out)])
    assert bad.exit_code != 0 and "does not exist" in bad.output
