"""The adaptive play selector: which play to run, learnt from the outcomes of earlier attacks.

``PlayLearner`` keeps, per coarse *situation class* (``situation_class``: does A have a shoot
line, how many opponents stand outside their defence area), a value for each of the three plays
(``ARMS``) and picks one per attack:

* ``rule = "thompson"``: Thompson sampling over Beta posteriors of each play's goal rate,
  discounted: each update first shrinks the counts of the play that ran by ``discount``, so that
  a play remembers about ``1 / (1 - discount)`` of its own outcomes and a play that stopped
  scoring (the opponent changed its defence) loses its lead (a per-arm variant of discounted
  Thompson sampling, Raj and Kalyani 2017; discounting every arm at every update, as they do,
  forgets the plays that are not run and keeps re-trying them). Prior Beta(1, 1).
* ``rule = "stp"``: the play weights of CMDragons' STP (Bowling, Browning and Veloso, ICAPS
  2004): a play is chosen with probability proportional to its weight; after it ran, its weight
  is multiplied by ``win`` if it scored and by ``loss`` if not, then the class's weights are
  rescaled to a mean of 1 and kept above ``floor``, so that no play is ever ruled out.

The learner sees only what our team observes: the world state at the decision (the class) and
the outcome the referee announces (a goal or not). The chosen play runs as a forced play
(``PlayParams.play``). State is plain data (``to_dict`` / ``from_dict``), saved atomically as
JSON (``save`` / ``load``); the random generator is passed in and never saved.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..atomic import write_text
from ..errors import ConfigError
from ..world.state import WorldState

ARMS = ("shoot", "direct-pass", "123")  #: the plays the learner chooses between
RULES = ("thompson", "stp")
FORMAT = "sslcombo-adaptive"
FORMAT_VERSION = 1
MAX_FIELD_DEFENDERS = 3  #: the class counts field defenders up to this ("3" means 3 or more)


@dataclass(frozen=True, slots=True)
class LearnerConfig:
    """The learning rule and its constants (design choices, docs/plays.md)."""

    rule: str = "thompson"
    #: Thompson: share of a play's counts kept when it runs again (0.97: a memory of about 33 of
    #: its outcomes, shorter than the 50-attack spells of the switching opponent of the issue)
    discount: float = 0.97
    win: float = 1.5  #: stp: weight factor after a goal
    loss: float = 0.85  #: stp: weight factor after no goal
    floor: float = 0.05  #: stp: least weight of a play (of a class mean of 1)

    def __post_init__(self) -> None:
        if self.rule not in RULES:
            raise ConfigError(f"adaptive rule must be one of {list(RULES)}, got {self.rule!r}")
        if not (isinstance(self.discount, (int, float)) and 0.0 < self.discount <= 1.0):
            raise ConfigError(f"adaptive discount must be in (0, 1], got {self.discount!r}")
        if not (isinstance(self.win, (int, float)) and self.win > 1.0):
            raise ConfigError(f"adaptive win factor must be > 1, got {self.win!r}")
        if not (isinstance(self.loss, (int, float)) and 0.0 < self.loss < 1.0):
            raise ConfigError(f"adaptive loss factor must be in (0, 1), got {self.loss!r}")
        if not (isinstance(self.floor, (int, float)) and 0.0 < self.floor < 1.0):
            raise ConfigError(f"adaptive floor must be in (0, 1), got {self.floor!r}")

    def to_dict(self) -> dict:
        return {"rule": self.rule, "discount": self.discount, "win": self.win, "loss": self.loss, "floor": self.floor}


def class_name(shoot_line_open: bool, field_defenders: int) -> str:
    """``"line-2"`` (A has a shoot line, two opponents outside their defence area), ``"noline-0"``,
    ...; field defenders are counted up to ``MAX_FIELD_DEFENDERS``."""
    return f"{'line' if shoot_line_open else 'noline'}-{min(int(field_defenders), MAX_FIELD_DEFENDERS)}"


def situation_class(world: WorldState, shoot_line_open: bool) -> str:
    """The coarse class (``class_name``) of a situation as our team sees it in ``world``."""
    fld = world.field
    n = sum(1 for r in world.theirs if not bool(fld.in_defense_area(np.asarray(r.pos, dtype=float), True, 0.0)))
    return class_name(shoot_line_open, n)


class PlayLearner:
    """Values of the plays per situation class; ``choose`` one, ``update`` with its outcome."""

    def __init__(self, config: LearnerConfig = LearnerConfig(), state: dict | None = None) -> None:
        self.config = config
        #: class -> {"a": [..], "b": [..]} (thompson) or {"w": [..]} (stp), one entry per arm; "n": updates
        self.classes: dict[str, dict] = {}
        self.episodes = 0  #: updates so far
        if state:
            for cls, v in state.items():
                self.classes[str(cls)] = self._checked(cls, v)

    # -- state ------------------------------------------------------------------------------
    def _fresh(self) -> dict:
        k = len(ARMS)
        if self.config.rule == "thompson":
            return {"a": [1.0] * k, "b": [1.0] * k, "n": 0}
        return {"w": [1.0] * k, "n": 0}

    def _checked(self, cls, v) -> dict:
        keys = ("a", "b") if self.config.rule == "thompson" else ("w",)
        if not isinstance(v, dict) or any(k not in v for k in keys):
            raise ConfigError(f"adaptive state of class {cls!r} must have {list(keys)} for rule "
                              f"{self.config.rule!r}, got {v!r}")
        out = {"n": int(v.get("n", 0))}
        for k in keys:
            vals = v[k]
            if not isinstance(vals, list) or len(vals) != len(ARMS) or not all(
                    isinstance(x, (int, float)) and not isinstance(x, bool) and math.isfinite(x) and x > 0 for x in vals):
                raise ConfigError(f"adaptive state {cls!r}.{k} must be {len(ARMS)} positive numbers "
                                  f"(one per play {list(ARMS)}), got {vals!r}")
            out[k] = [float(x) for x in vals]
        return out

    def _of(self, cls: str) -> dict:
        if cls not in self.classes:
            self.classes[cls] = self._fresh()
        return self.classes[cls]

    # -- choosing ---------------------------------------------------------------------------
    def values(self, cls: str) -> dict:
        """What the learner believes of each play in ``cls`` (JSON-able): posterior mean goal
        rates (thompson) or selection probabilities (stp)."""
        c = self.classes.get(cls) or self._fresh()
        if self.config.rule == "thompson":
            return {arm: a / (a + b) for arm, a, b in zip(ARMS, c["a"], c["b"])}
        w = np.asarray(c["w"])
        return {arm: float(x) for arm, x in zip(ARMS, w / w.sum())}

    def choose(self, cls: str, rng: np.random.Generator) -> str:
        """The play to run in a situation of class ``cls``."""
        c = self._of(cls)
        if self.config.rule == "thompson":
            draws = rng.beta(np.asarray(c["a"]), np.asarray(c["b"]))
            return ARMS[int(np.argmax(draws))]
        w = np.asarray(c["w"])
        return ARMS[int(rng.choice(len(ARMS), p=w / w.sum()))]

    def update(self, cls: str, arm: str, goal: bool) -> None:
        """Learn that ``arm`` scored (``goal``) or not in a situation of class ``cls``."""
        if arm not in ARMS:
            raise ConfigError(f"adaptive update: unknown play {arm!r}; expected one of {list(ARMS)}")
        c = self._of(cls)
        i = ARMS.index(arm)
        cfg = self.config
        if cfg.rule == "thompson":
            g = cfg.discount
            c["a"][i] = 1.0 + g * (c["a"][i] - 1.0) + float(goal)
            c["b"][i] = 1.0 + g * (c["b"][i] - 1.0) + float(not goal)
        else:
            w = np.asarray(c["w"])
            w[i] *= cfg.win if goal else cfg.loss
            w = w / w.mean()
            w = np.maximum(w, cfg.floor)
            c["w"] = [float(x) for x in w]
        c["n"] += 1
        self.episodes += 1

    # -- persistence ------------------------------------------------------------------------
    def to_dict(self) -> dict:
        return {"format": FORMAT, "format_version": FORMAT_VERSION, "arms": list(ARMS),
                "config": self.config.to_dict(), "episodes": self.episodes,
                "classes": {k: dict(v) for k, v in sorted(self.classes.items())}}

    @classmethod
    def from_dict(cls, doc: dict, source: str = "<dict>") -> "PlayLearner":
        if not isinstance(doc, dict) or doc.get("format") != FORMAT:
            raise ConfigError(f"{source}: not an sslcombo adaptive-selector file (format {FORMAT!r})")
        if doc.get("format_version") != FORMAT_VERSION:
            raise ConfigError(f"{source}: format_version {doc.get('format_version')!r}, expected {FORMAT_VERSION}")
        if doc.get("arms") != list(ARMS):
            raise ConfigError(f"{source}: arms {doc.get('arms')!r}, expected {list(ARMS)}")
        conf = doc.get("config")
        if not isinstance(conf, dict):
            raise ConfigError(f"{source}: config must be a table, got {conf!r}")
        try:
            config = LearnerConfig(**conf)
        except TypeError as exc:
            raise ConfigError(f"{source}: bad config {conf!r}: {exc}") from None
        classes = doc.get("classes")
        if not isinstance(classes, dict):
            raise ConfigError(f"{source}: classes must be a table, got {classes!r}")
        out = cls(config, classes)
        out.episodes = int(doc.get("episodes", 0))
        return out

    def save(self, path) -> Path:
        """Write the state to ``path`` (JSON) atomically: a temporary file beside it, then a rename."""
        return write_text(path, json.dumps(self.to_dict(), indent=1, allow_nan=False) + "\n")

    @classmethod
    def load(cls, path) -> "PlayLearner":
        path = Path(path)
        try:
            doc = json.loads(path.read_text(encoding="utf-8"))
        except FileNotFoundError:
            raise ConfigError(f"adaptive-selector file {path} does not exist") from None
        except (json.JSONDecodeError, UnicodeDecodeError) as exc:
            raise ConfigError(f"adaptive-selector file {path} is not valid JSON: {exc}") from None
        return cls.from_dict(doc, str(path))

