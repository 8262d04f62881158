"""The success model: P(success | features) of the 1-2-3 shoot and of the direct pass, in numpy.

A logistic regression per play and defence on the features of ``stp.success_features`` and the
squares of some of them (a ``PlayMix`` of them, weighted by a prior over how the defence
behaves, since the AI cannot tell before the play), standardised (``(x - mean) / scale``). It is fitted offline on our own Monte Carlo
trials (``sslcombo study success-model``, ``experiments.success_fit``) and shipped as a small JSON
file in the package data (``data/success_model.json``): feature names, means, scales,
coefficients, intercept, and how it was made (command, trials, seed, code hash, held-out Brier
scores). At play time the AI evaluates it with numpy only; scikit-learn is needed for the fit.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field
from importlib import resources
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from .success_features import FEATURES_123, FEATURES_DIRECT

PLAY_FEATURES = {"123": FEATURES_123, "direct-pass": FEATURES_DIRECT}
MODEL_FILE = "success_model.json"
FORMAT = "sslcombo-success-model"


@dataclass(frozen=True)
class PlayModel:
    """One play's logistic regression. ``w_raw``, ``w_sq``, ``w0``, ``sq_idx`` (set on construction):
    the standardisation folded into the weights, z = raw @ w_raw + raw[:, sq_idx]^2 @ w_sq + w0,
    which is how the compiled rating (``success_features.rate_123``) evaluates it."""

    play: str  #: "123" or "direct-pass"
    squares: tuple  #: raw features whose square is a further column, in order
    mean: np.ndarray  #: (F,) of the design columns (raw features, then squares)
    scale: np.ndarray  #: (F,)
    coef: np.ndarray  #: (F,)
    intercept: float
    #: (len(raw features),) the range of each raw feature in the fit's data: a feature is clipped
    #: to it before the logistic, so the model never extrapolates beyond its trials (None: no limit)
    lo: np.ndarray | None = None
    hi: np.ndarray | None = None

    def __post_init__(self) -> None:
        raw = PLAY_FEATURES.get(self.play)
        if raw is None:
            raise ConfigError(f"success model play must be one of {list(PLAY_FEATURES)}, got {self.play!r}")
        bad = [s for s in self.squares if s not in raw]
        if bad:
            raise ConfigError(f"success model ({self.play}): squares of unknown features {bad}; expected some of {list(raw)}")
        f = len(raw) + len(self.squares)
        for name in ("mean", "scale", "coef"):
            v = getattr(self, name)
            if v.shape != (f,) or not np.all(np.isfinite(v)):
                raise ConfigError(f"success model ({self.play}): {name} must be {f} finite numbers, got shape {v.shape}")
        if np.any(self.scale <= 0):
            raise ConfigError(f"success model ({self.play}): scales must be > 0")
        if not math.isfinite(self.intercept):
            raise ConfigError(f"success model ({self.play}): intercept must be finite, got {self.intercept!r}")
        n_raw = len(raw)
        for name, inf in (("lo", -np.inf), ("hi", np.inf)):
            v = getattr(self, name)
            v = np.full(n_raw, inf) if v is None else np.asarray(v, dtype=float)
            if v.shape != (n_raw,) or np.any(np.isnan(v)):
                raise ConfigError(f"success model ({self.play}): {name} must be {n_raw} numbers, got shape {v.shape}")
            object.__setattr__(self, name, np.ascontiguousarray(v))
        if np.any(self.lo > self.hi):
            raise ConfigError(f"success model ({self.play}): a feature range has lo > hi")
        # the standardisation folded into the weights: z = raw @ w_raw + (raw[:, sq] ** 2) @ w_sq + w0
        w = self.coef / self.scale
        object.__setattr__(self, "w_raw", np.ascontiguousarray(w[:len(raw)]))
        object.__setattr__(self, "w_sq", np.ascontiguousarray(w[len(raw):]))
        object.__setattr__(self, "w0", float(self.intercept - np.sum(self.mean * w)))
        object.__setattr__(self, "sq_idx", np.array([raw.index(s) for s in self.squares], dtype=np.int64))

    @property
    def columns(self) -> tuple:
        return tuple(PLAY_FEATURES[self.play]) + tuple(f"{s}^2" for s in self.squares)

    def design(self, raw: np.ndarray) -> np.ndarray:
        """The design matrix (N, F) of raw features (N, len(raw features)), unscaled."""
        raw = np.asarray(raw, dtype=float)
        names = PLAY_FEATURES[self.play]
        if raw.ndim != 2 or raw.shape[1] != len(names):
            raise ConfigError(f"success model ({self.play}) needs features of shape (N, {len(names)}), got {raw.shape}")
        idx = [names.index(s) for s in self.squares]
        return np.concatenate([raw, raw[:, idx] ** 2], axis=1)

    def predict(self, raw: np.ndarray) -> np.ndarray:
        """P(success) (N,) of raw features (N, len(raw features))."""
        raw = np.asarray(raw, dtype=float)
        names = PLAY_FEATURES[self.play]
        if raw.ndim != 2 or raw.shape[1] != len(names):
            raise ConfigError(f"success model ({self.play}) needs features of shape (N, {len(names)}), got {raw.shape}")
        raw = np.clip(raw, self.lo, self.hi)
        sq = raw[:, self.sq_idx]
        z = raw @ self.w_raw + (sq * sq) @ self.w_sq + self.w0
        return 1.0 / (1.0 + np.exp(-np.clip(z, -40.0, 40.0)))

    def to_dict(self) -> dict:
        return {"play": self.play, "features": list(PLAY_FEATURES[self.play]), "squares": list(self.squares),
                "mean": self.mean.tolist(), "scale": self.scale.tolist(), "coef": self.coef.tolist(),
                "intercept": float(self.intercept),
                "lo": [float(v) if np.isfinite(v) else None for v in self.lo],
                "hi": [float(v) if np.isfinite(v) else None for v in self.hi]}


@dataclass(frozen=True)
class PlayMix:
    """One play's model as a mixture over how the defence behaves: P = sum_k weight_k P_k, each
    P_k a ``PlayModel`` fitted on the trials against one defence (``labels``: "stationary",
    "active"). The AI cannot tell the defences apart before the play, so it plans against all of
    them, weighted by ``weights`` (the share of each in the fit's trials: a prior a team could
    update from what it sees the opponents do)."""

    play: str
    components: tuple  #: PlayModel per defence, all with the same features and squares
    weights: np.ndarray  #: (K,) > 0, summing to 1
    labels: tuple = ()

    def __post_init__(self) -> None:
        w = np.asarray(self.weights, dtype=float).reshape(-1)
        if len(self.components) == 0 or w.shape != (len(self.components),):
            raise ConfigError(f"success model ({self.play}): {len(self.components)} components but weights {w.tolist()}")
        if not (np.all(np.isfinite(w)) and np.all(w > 0) and abs(float(w.sum()) - 1.0) < 1e-6):
            raise ConfigError(f"success model ({self.play}): mixture weights must be > 0 and sum to 1, got {w.tolist()}")
        if any(c.play != self.play or c.squares != self.components[0].squares for c in self.components):
            raise ConfigError(f"success model ({self.play}): components must share the play and the squares")
        object.__setattr__(self, "weights", w)

    def predict(self, raw: np.ndarray) -> np.ndarray:
        return sum(w * c.predict(raw) for w, c in zip(self.weights, self.components))

    def predict_each(self, raw: np.ndarray) -> np.ndarray:
        """(K, N): each component's P."""
        return np.array([c.predict(raw) for c in self.components])

    def to_dict(self) -> dict:
        return {"play": self.play, "features": list(PLAY_FEATURES[self.play]),
                "components": [{"defence": lab, "weight": float(w), **c.to_dict()}
                               for lab, w, c in zip(self.labels or [""] * len(self.components), self.weights,
                                                    self.components)]}


def as_mix(m) -> PlayMix:
    """A ``PlayModel`` as a one-component mixture (a ``PlayMix`` as it is)."""
    return m if isinstance(m, PlayMix) else PlayMix(m.play, (m,), np.ones(1), ("",))


@dataclass(frozen=True)
class SuccessModel:
    """Both plays' models and how they were made."""

    plays: dict  #: play -> PlayMix (or a single PlayModel)
    meta: dict = field(default_factory=dict)  #: command, trials, seed, code hash, Brier scores

    def predict(self, play: str, raw: np.ndarray) -> np.ndarray:
        m = self.plays.get(play)
        if m is None:
            raise ConfigError(f"the success model has no play {play!r}; it has {sorted(self.plays)}")
        return m.predict(raw)

    def to_dict(self) -> dict:
        return {"format": FORMAT, "version": 1, "meta": self.meta,
                "plays": {k: m.to_dict() for k, m in self.plays.items()}}


def from_dict(d: dict, where: str = "<dict>") -> SuccessModel:
    """A ``SuccessModel`` from its JSON document (``SuccessModel.to_dict``)."""
    if not isinstance(d, dict) or d.get("format") != FORMAT:
        raise ConfigError(f"{where}: not a success model file (format {FORMAT!r} expected)")
    plays = {}
    for k, m in (d.get("plays") or {}).items():
        if list(m.get("features", ())) != list(PLAY_FEATURES.get(k, ())):
            raise ConfigError(f"{where}: play {k!r} was fitted on features {m.get('features')}, "
                              f"this code computes {list(PLAY_FEATURES.get(k, ()))}; fit it again")
        if "components" in m:
            comps = [_logistic_of(k, c) for c in m["components"]]
            plays[k] = PlayMix(k, tuple(comps), np.array([float(c["weight"]) for c in m["components"]]),
                               tuple(str(c.get("defence", "")) for c in m["components"]))
        else:
            plays[k] = _logistic_of(k, m)
    missing = set(PLAY_FEATURES) - set(plays)
    if missing:
        raise ConfigError(f"{where}: the success model lacks the plays {sorted(missing)}")
    return SuccessModel(plays, dict(d.get("meta") or {}))


def _logistic_of(play: str, m: dict) -> PlayModel:
    return PlayModel(play, tuple(m["squares"]), np.asarray(m["mean"], dtype=float), np.asarray(m["scale"], dtype=float),
                     np.asarray(m["coef"], dtype=float), float(m["intercept"]), _bound(m.get("lo"), -np.inf),
                     _bound(m.get("hi"), np.inf))


def _bound(v, inf: float):
    """A feature range from JSON (None entries: no limit)."""
    return None if v is None else np.array([inf if x is None else float(x) for x in v], dtype=float)


def load_success_model(path: str | Path | None = None) -> SuccessModel:
    """The shipped model (``data/success_model.json``), or the one in ``path``."""
    if path is None:
        with resources.files("sslcombo.data").joinpath(MODEL_FILE).open("r", encoding="utf-8") as fh:
            return from_dict(json.load(fh), f"sslcombo/data/{MODEL_FILE}")
    p = Path(path)
    try:
        d = json.loads(p.read_text(encoding="utf-8"))
    except FileNotFoundError:
        raise ConfigError(f"success model file {p} does not exist") from None
    except json.JSONDecodeError as exc:
        raise ConfigError(f"success model file {p} is not JSON: {exc}") from None
    return from_dict(d, str(p))
