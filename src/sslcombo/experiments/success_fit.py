"""Fitting the success model on the Monte Carlo trials, and how well it is calibrated.

``trial_features`` computes, from a journaled trial's scenario config, the features the AI would
compute at the play's start (``stp.success_features``: the ball at A's kicker, B and C where they
stand, the opponents where they start, the nominal ball and our robot profile as the AI assumes
it for the opponents too). ``fit`` splits the trials by index (the last ``holdout`` share is held
out), fits one logistic regression per play (on standardised features and squares; the effects
whose sign the physics fixes, ``SIGNS``, held to it; scipy's L-BFGS-B, folds from scikit-learn)
on the rest, and scores the held-out trials: Brier score beside a constant-rate baseline (the
training trials' success rate), log loss, and reliability bins with Wilson intervals;
``plot_reliability`` draws them.
"""

from __future__ import annotations

import math

import numpy as np

from ..atomic import save_figure
from ..errors import ConfigError
from ..geometry.field import load_field
from ..profiles import load_robot_profile
from ..runner.setup import BALL_GAP
from ..stp.success_features import Scene, features_123, features_direct
from ..stp.success_model import PLAY_FEATURES, PlayMix, PlayModel, SuccessModel
from ..world.ball_model import load_ball
from .stats import wilson

#: raw features whose square is a further column (success peaks at middling angles and lengths)
SQUARES = {"123": ("redirect_angle", "turn_c", "leg_ab", "leg_bc"), "direct-pass": ("turn_c", "leg_ac")}
#: features whose effect on success has a known sign (+1: more is never worse, -1: never better),
#: from the physics: a larger margin, a wider open angle, a keeper further from being set or slower
#: to the shot cannot make a goal less likely, a longer shot cannot make it more likely. The fit
#: holds those coefficients to their sign (features with a square term are left free); with a few
#: hundred trials and correlated features an unconstrained fit gives some of them the wrong sign,
#: and a maximising search then goes exactly where that error is largest.
SIGNS = {"margin_ab": 1, "margin_bc": 1, "margin_ac": 1, "open_angle": 1, "keeper_margin": 1, "keeper_lag": 1,
         "open_angle_kick": 1, "keeper_react": 1, "own_clearance": 1, "shot_distance": -1}
HOLDOUT = 0.25  #: share of the trials (the last by index) held out
#: candidate L2 strengths (scikit-learn's C, inverse) on standardised columns; the fit picks one by
#: 5-fold cross-validation of the Brier score on the training trials (never the held-out ones)
REGULARISATION = (0.01, 0.03, 0.1, 0.3, 1.0, 3.0)
FOLDS = 5
BINS = 5  #: reliability bins (equal width in predicted probability)


def scene_of(cfg: dict) -> tuple[Scene, np.ndarray]:
    """(the rating scene, the ball at A's kicker [m]) of a scenario config (``Scenario.to_dict``)."""
    fld = load_field(cfg["field"])
    ours = load_robot_profile(cfg["profile"]).limited(cfg["speed_limit"])
    ball = load_ball()
    opp = np.array([o["start"][:2] for o in cfg["opponents"]], dtype=float).reshape(-1, 2)
    scene = Scene(fld, opp, ball, ours, ours, cfg["speeds"]["shot"])
    att = {k: np.array(v[:2], dtype=float) for k, v in cfg["attackers"].items()}
    target = att["B"] if cfg["play"] == "123" else att["C"]
    u = target - att["A"]
    u = u / max(float(np.hypot(*u)), 1e-9)
    return scene, att["A"] + (ours.kicker_offset + ball.radius + BALL_GAP) * u


def searched_play(rec: dict) -> dict | None:
    """The search's choice (``Choice.to_dict``) of the play that made a trial's outcome: the last
    searched play started, unless it ended before its first kick (a re-schedule after it); None
    if there is none."""
    last = None
    for d in rec.get("decisions") or ():
        if d.get("branch") in PLAY_FEATURES and "search" in d:
            last = d["search"]
        elif d.get("branch") == "reschedule":
            last = None
    return last


def trial_features(rec: dict) -> tuple[str, np.ndarray, int] | None:
    """(play, raw features, 1 for a success) of one journaled trial. A trial whose team searched
    (``positioning = "search"``, the on-policy trials) takes the features the search logged when
    the play started, and is None when no searched play made its outcome."""
    cfg = rec["config"]
    if cfg.get("positioning") == "search":
        ch = searched_play(rec)
        if ch is None:
            return None
        feats = ch["features"]
        return ch["play"], np.array([float(feats[k]) for k in PLAY_FEATURES[ch["play"]]]), int(rec["cls"] == "success")
    scene, a = scene_of(cfg)
    att = cfg["attackers"]
    sp = cfg["speeds"]
    if cfg["play"] == "123":
        f = features_123(scene, a, att["B"][:2], att["C"][:2], sp["pass"], sp["redirect"])[0]
    elif cfg["play"] == "direct-pass":
        f = features_direct(scene, a, att["C"][:2], sp["pass"])[0]
    else:
        raise ConfigError(f"trial {rec.get('name')!r}: the success model covers the plays 123 and direct-pass, "
                          f"got {cfg['play']!r}")
    return cfg["play"], f, int(rec["cls"] == "success")


def dataset(records) -> dict:
    """{play: (X raw (N, F), y (N,), names (N,), defences (N,))}, in the records' order (trials
    without a row, ``trial_features`` None, left out)."""
    rows: dict[str, list] = {p: [] for p in PLAY_FEATURES}
    for r in records:
        row = trial_features(r)
        if row is None:
            continue
        play, f, y = row
        rows[play].append((f, y, r["name"], str((r.get("extra") or {}).get("defence", ""))))
    out = {}
    for p, rs in rows.items():
        if rs:
            out[p] = (np.array([x[0] for x in rs]), np.array([x[1] for x in rs]), [x[2] for x in rs],
                      np.array([x[3] for x in rs]))
    return out


def brier(p: np.ndarray, y: np.ndarray) -> float:
    return float(np.mean((np.asarray(p) - np.asarray(y)) ** 2))


def log_loss(p: np.ndarray, y: np.ndarray) -> float:
    p = np.clip(np.asarray(p, dtype=float), 1e-6, 1 - 1e-6)
    return float(-np.mean(y * np.log(p) + (1 - y) * np.log(1 - p)))


def reliability(p: np.ndarray, y: np.ndarray, bins: int = BINS) -> list[dict]:
    """Equal-width bins of predicted probability: mean predicted, measured rate, Wilson CI, count."""
    edges = np.linspace(0.0, 1.0, bins + 1)
    out = []
    for i in range(bins):
        m = (p >= edges[i]) & ((p < edges[i + 1]) if i < bins - 1 else (p <= 1.0))
        n = int(m.sum())
        if n == 0:
            continue
        k = int(y[m].sum())
        out.append({"lo": float(edges[i]), "hi": float(edges[i + 1]), "n": n, "success": k,
                    "predicted": float(p[m].mean()), "measured": k / n, "ci95": list(wilson(k, n))})
    return out


def logistic_fit(Z: np.ndarray, y: np.ndarray, c: float, signs: np.ndarray) -> tuple[np.ndarray, float]:
    """(coefficients, intercept) of an L2 logistic regression (scikit-learn's objective: ``c`` x the
    summed log loss + half the squared coefficients, intercept free) with coefficient k held >= 0
    where ``signs[k]`` is +1 and <= 0 where it is -1 (L-BFGS-B)."""
    from scipy.optimize import minimize

    s = 2.0 * np.asarray(y, dtype=float) - 1.0

    def f(wb):
        w, b = wb[:-1], wb[-1]
        m = s * (Z @ w + b)
        loss = np.logaddexp(0.0, -m)
        g = -s * np.exp(-np.logaddexp(0.0, m))  # d loss / d (Zw + b)
        return c * loss.sum() + 0.5 * w @ w, np.append(c * (Z.T @ g) + w, c * g.sum())

    bounds = [(0.0, None) if k > 0 else (None, 0.0) if k < 0 else (None, None) for k in signs] + [(None, None)]
    r = minimize(f, np.zeros(Z.shape[1] + 1), jac=True, method="L-BFGS-B", bounds=bounds,
                 options={"maxiter": 5000})
    if not r.success and not np.all(np.isfinite(r.x)):
        raise ConfigError(f"success model fit did not converge: {r.message}")
    return r.x[:-1], float(r.x[-1])


def _predict(Z: np.ndarray, w: np.ndarray, b: float) -> np.ndarray:
    return 1.0 / (1.0 + np.exp(-np.clip(Z @ w + b, -40.0, 40.0)))


def _component(play: str, X: np.ndarray, y: np.ndarray) -> tuple[PlayModel, dict]:
    """One logistic regression (the L2 strength by cross-validated Brier score) on (X, y); with
    fewer than two trials of either outcome, the smoothed constant rate instead."""
    from sklearn.model_selection import StratifiedKFold  # the fit only: the AI evaluates with numpy

    raw_names = PLAY_FEATURES[play]
    idx = [raw_names.index(q) for q in SQUARES[play]]
    D = np.concatenate([X, X[:, idx] ** 2], axis=1)
    mean = D.mean(axis=0)
    scale = D.std(axis=0)
    scale = np.where(scale > 1e-9, scale, 1.0)
    Z = (D - mean) / scale
    k = int(min(y.sum(), y.size - y.sum()))
    if k < 2:
        rate = (y.sum() + 0.5) / (y.size + 1.0)
        return PlayModel(play, SQUARES[play], mean, scale, np.zeros(D.shape[1]), float(np.log(rate / (1 - rate))),
                         X.min(axis=0), X.max(axis=0)), {"regularisation_C": None, "constant": True}
    folds = list(StratifiedKFold(n_splits=max(2, min(FOLDS, k)), shuffle=True, random_state=0).split(Z, y))
    signs = np.array([SIGNS.get(f, 0) if f not in SQUARES[play] else 0 for f in raw_names] + [0] * len(idx))

    def cv_brier(c: float) -> float:
        errs = []
        for tr, va in folds:
            w, b = logistic_fit(Z[tr], y[tr], c, signs)
            errs.append(brier(_predict(Z[va], w, b), y[va]))
        return float(np.mean(errs))

    cv = {c: cv_brier(c) for c in REGULARISATION}
    best_c = min(cv, key=cv.get)
    w, b = logistic_fit(Z, y, best_c, signs)
    model = PlayModel(play, SQUARES[play], mean, scale, w.astype(float), b, X.min(axis=0), X.max(axis=0))
    return model, {"regularisation_C": best_c, "cv_brier": {str(c): v for c, v in cv.items()}}


def _scores(p: np.ndarray, y: np.ndarray, base: float) -> dict:
    return {"brier": brier(p, y), "brier_constant": brier(np.full(y.size, base), y),
            "log_loss": log_loss(p, y), "log_loss_constant": log_loss(np.full(y.size, base), y)}


def held_out(sources, holdout: float = HOLDOUT) -> np.ndarray:
    """The held-out mask: the last ``holdout`` share (by order) of each source's trials."""
    sources = np.asarray(sources)
    test = np.zeros(sources.size, dtype=bool)
    for s in set(sources.tolist()):
        idx = np.flatnonzero(sources == s)
        k = int(round(holdout * idx.size))
        if k:
            test[idx[-k:]] = True
    return test


def fit_play(play: str, X: np.ndarray, y: np.ndarray, defence=None, holdout: float = HOLDOUT,
             sources=None) -> tuple[PlayMix, dict]:
    """Fit one play on the first (1 - holdout) trials of each source (``sources``: a label per
    trial, e.g. random placements and on-policy trials; None: one source), one component per
    defence (``defence``: the trials' defence labels; None: one component), weighted by each
    defence's share of them; score the rest with the mixture (what the AI predicts, not knowing
    the defence) and each component on its own defence's held-out trials."""
    n = X.shape[0]
    test = held_out(np.zeros(n, dtype=int) if sources is None else sources, holdout)
    order = np.concatenate([np.flatnonzero(~test), np.flatnonzero(test)])  # training trials first
    X, y = X[order], y[order]
    defence = None if defence is None else np.asarray(defence)[order]
    sources = None if sources is None else np.asarray(sources)[order]
    n_test = int(test.sum())
    n_train = n - n_test
    if n_train < 20 or n_test < 10:
        raise ConfigError(f"success model ({play}): {n} trials are too few (need >= 20 to fit and >= 10 held out)")
    if len(set(y[:n_train].tolist())) < 2:
        raise ConfigError(f"success model ({play}): the training trials are all {'successes' if y[0] else 'failures'}; "
                          f"run more trials")
    defence = np.full(n, "") if defence is None else np.asarray(defence)
    labels = sorted(set(defence[:n_train].tolist()))
    comps, infos, weights = [], {}, []
    for lab in labels:
        m = defence[:n_train] == lab
        c, info = _component(play, X[:n_train][m], y[:n_train][m])
        comps.append(c)
        weights.append(m.sum() / n_train)
        infos[lab or "all"] = {**info, "train": int(m.sum()), "train_success_rate": float(y[:n_train][m].mean()),
                               "coefficients": dict(zip(c.columns, map(float, c.coef)))}
    model = PlayMix(play, tuple(comps), np.array(weights), tuple(labels))
    X_test, y_test = X[n_train:], y[n_train:]
    p_test = model.predict(X_test)
    base = float(y[:n_train].mean())
    for lab, c in zip(labels, comps):
        m = defence[n_train:] == lab
        if m.any():
            infos[lab or "all"]["held_out"] = int(m.sum())
            p_c = c.predict(X_test[m])
            infos[lab or "all"].update(_scores(p_c, y_test[m], infos[lab or "all"]["train_success_rate"]),
                                       reliability=reliability(p_c, y_test[m]))
    report = {
        "trials": n, "train": n_train, "held_out": n_test,
        "sources": None if sources is None else {str(k): {"train": int((sources[:n_train] == k).sum()),
                                                          "held_out": int((sources[n_train:] == k).sum())}
                                                 for k in sorted(set(sources.tolist()))},
        "train_success_rate": base, "held_out_success_rate": float(y_test.mean()),
        **_scores(p_test, y_test, base), "reliability": reliability(p_test, y_test),
        "mixture": {lab or "all": float(w) for lab, w in zip(labels, weights)}, "components": infos,
    }
    report["brier_skill"] = 1.0 - report["brier"] / report["brier_constant"] if report["brier_constant"] > 0 else None
    return model, report


def fit(records, holdout: float = HOLDOUT, meta: dict | None = None) -> tuple[SuccessModel, dict]:
    """Both plays' models and their held-out reports."""
    data = dataset(records)
    plays, reports = {}, {}
    for play in PLAY_FEATURES:
        if play not in data:
            raise ConfigError(f"no trials of the play {play!r} to fit the success model on")
        X, y, names, defence = data[play]
        plays[play], reports[play] = fit_play(play, X, y, defence, holdout, [nm.split("-")[0] for nm in names])
    m = {**(meta or {}), "held_out": {k: {kk: v for kk, v in r.items() if kk != "components"}
                                      for k, r in reports.items()}}
    return SuccessModel(plays, m), reports


def plot_reliability(reports: dict, path, title: str) -> None:
    """Reliability diagram of the held-out trials, one panel per play: the mixture (what the AI
    predicts, not knowing the defence) and each defence's component on that defence's trials."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(1, len(reports), figsize=(5.2 * len(reports), 4.8), squeeze=False)
    for ax, (play, r) in zip(axes[0], reports.items()):
        ax.plot([0, 1], [0, 1], color="0.6", lw=1, ls="--", label="perfect calibration")
        series = [("mixture, all held-out trials", r["reliability"], "tab:blue", "o", 0.0)]
        series += [(f"{lab} component, {lab} trials (Brier {c['brier']:.3f} vs {c['brier_constant']:.3f})",
                    c["reliability"], colour, mk, dx)
                   for (lab, c), colour, mk, dx in zip(sorted((r.get("components") or {}).items()),
                                                        ("tab:green", "tab:red"), ("s", "^"), (0.012, -0.012))
                   if c.get("reliability")]
        for label, bins, colour, mk, dx in series:
            for k, b in enumerate(bins):
                lo, hi = b["ci95"]
                ax.errorbar(b["predicted"] + dx, b["measured"], yerr=[[b["measured"] - lo], [hi - b["measured"]]],
                            fmt=mk, color=colour, capsize=3, label=label if k == 0 else None)
                ax.annotate(f"{b['n']}", (b["predicted"] + dx, b["measured"]), textcoords="offset points",
                            xytext=(5, -9), fontsize=7, color=colour)
        ax.axhline(r["train_success_rate"], color="tab:orange", lw=1, label="constant rate (training trials)")
        ax.set_xlim(0, 1)
        ax.set_ylim(-0.02, 1.02)
        ax.set_xlabel("predicted P(success)")
        ax.set_ylabel("measured success rate (95 % Wilson CI)")
        name = "1-2-3 shoot" if play == "123" else "direct pass"
        ax.set_title(f"{name}: {r['held_out']} held-out trials\nBrier {r['brier']:.3f} "
                     f"(constant rate {r['brier_constant']:.3f})", fontsize=10)
        ax.legend(loc="lower right", fontsize=7)
    fig.suptitle(title + " (numbers: trials per bin)", fontsize=10)
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
    plt.close(fig)


def nan_free(doc):
    """``doc`` with non-finite floats as None (JSON without NaN)."""
    if isinstance(doc, dict):
        return {k: nan_free(v) for k, v in doc.items()}
    if isinstance(doc, (list, tuple)):
        return [nan_free(v) for v in doc]
    if isinstance(doc, float) and not math.isfinite(doc):
        return None
    return doc
