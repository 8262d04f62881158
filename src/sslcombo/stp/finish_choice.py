"""C's finish in the 1-2-3 shoot: the one-touch shot, or receive the ball and then shoot it.

The choice rests on measured success, not on a fixed angle. ``FinishTable`` holds, per bin of
C's turn (the angle between the ball's way in, B -> C, and C's shot, C -> aim; 0 deg: straight
on), the successes and trials of each finish, measured on random arrangements that are not
the study's (``sslcombo study finish-table``, ``experiments.finish_table``; shipped as
``data/finish_table.json`` with the command, seeds and code hash that made it). Each finish's
success in a bin is the mean of its Beta(1, 1) posterior, with that posterior's variance.

``choose`` keeps the one-touch shot (the paper's play, and the faster one against a keeper that
moves) unless the receive's predicted success is higher by more than ``MARGIN_SD`` standard
deviations of the difference: C receives only where the trials say clearly that it does
better. A turn outside the table's bins takes the nearest bin. Without a table the one-touch
shot is kept.
"""

from __future__ import annotations

import functools
import json
import math
from dataclasses import dataclass
from importlib import resources
from pathlib import Path

import numpy as np

from ..errors import ConfigError

FORMAT = "sslcombo-finish-table"
TABLE_FILE = "finish_table.json"
FINISHES = ("one-touch", "receive")
MARGIN_SD = 1.0  #: [1] the receive must beat the one-touch shot by this many standard deviations


@dataclass(frozen=True)
class FinishTable:
    """Measured success of each finish per bin of C's turn."""

    edges: tuple  #: [deg] bin edges of C's turn, increasing
    success: dict  #: finish -> successes per bin
    trials: dict  #: finish -> trials per bin
    made: dict  #: how it was measured (command, seeds, code hash, ...)

    def __post_init__(self) -> None:
        e = np.asarray(self.edges, dtype=float)
        if e.ndim != 1 or len(e) < 2 or not np.all(np.isfinite(e)) or np.any(np.diff(e) <= 0):
            raise ConfigError(f"finish table edges must be >= 2 increasing finite numbers, got {self.edges!r}")
        for f in FINISHES:
            k, n = self.success.get(f), self.trials.get(f)
            if k is None or n is None or len(k) != len(e) - 1 or len(n) != len(e) - 1:
                raise ConfigError(f"finish table needs {len(e) - 1} success and trial counts for {f!r}")
            if any(not isinstance(x, int) or x < 0 for x in (*k, *n)) or any(a > b for a, b in zip(k, n)):
                raise ConfigError(f"finish table counts for {f!r} must be ints with 0 <= success <= trials")

    def bin_of(self, turn_deg: float) -> int:
        """The bin of ``turn_deg`` [deg] (the nearest one outside the table)."""
        if not math.isfinite(turn_deg):
            raise ConfigError(f"C's turn must be a finite angle in degrees, got {turn_deg!r}")
        i = int(np.searchsorted(np.asarray(self.edges, dtype=float), turn_deg, side="right")) - 1
        return min(max(i, 0), len(self.edges) - 2)

    def predicted(self, finish: str, turn_deg: float) -> tuple[float, float]:
        """(mean, variance) of the success of ``finish`` at C's turn ``turn_deg`` [deg]."""
        if finish not in FINISHES:
            raise ConfigError(f"finish must be one of {list(FINISHES)}, got {finish!r}")
        i = self.bin_of(turn_deg)
        a = self.success[finish][i] + 1.0
        b = self.trials[finish][i] - self.success[finish][i] + 1.0
        return a / (a + b), a * b / ((a + b) ** 2 * (a + b + 1.0))

    def to_dict(self) -> dict:
        return {"format": FORMAT, "version": 1, "feature": "c_turn_deg", "edges": list(self.edges),
                "success": {f: list(self.success[f]) for f in FINISHES},
                "trials": {f: list(self.trials[f]) for f in FINISHES}, "made": dict(self.made)}

    @classmethod
    def from_dict(cls, d: dict) -> "FinishTable":
        if not isinstance(d, dict) or d.get("format") != FORMAT:
            raise ConfigError(f"not a finish table (format {FORMAT!r} expected)")
        try:
            return cls(tuple(float(x) for x in d["edges"]), {f: list(d["success"][f]) for f in FINISHES},
                       {f: list(d["trials"][f]) for f in FINISHES}, dict(d.get("made", {})))
        except (KeyError, TypeError, ValueError) as exc:
            raise ConfigError(f"finish table is incomplete: {exc}") from exc


def load_table(path: str | Path | None = None) -> FinishTable | None:
    """The finish table in ``path``, or the shipped one (None if the package has none)."""
    if path is None:
        res = resources.files("sslcombo.data").joinpath(TABLE_FILE)
        if not res.is_file():
            return None
        text = res.read_text(encoding="utf-8")
    else:
        p = Path(path)
        if not p.is_file():
            raise ConfigError(f"finish table {str(p)!r} does not exist")
        text = p.read_text(encoding="utf-8")
    try:
        return FinishTable.from_dict(json.loads(text))
    except json.JSONDecodeError as exc:
        raise ConfigError(f"finish table is not JSON: {exc}") from exc


@functools.cache
def shipped_table() -> FinishTable | None:
    """The package's finish table, read once."""
    return load_table()


def c_turn_deg(src, spot, aim) -> float:
    """[deg] C's turn: between the ball's way in (``src`` -> ``spot``) and the shot (``spot`` -> ``aim``)."""
    u = np.asarray(spot, dtype=float) - np.asarray(src, dtype=float)
    v = np.asarray(aim, dtype=float) - np.asarray(spot, dtype=float)
    nu, nv = float(np.hypot(*u)), float(np.hypot(*v))
    if nu < 1e-9 or nv < 1e-9:
        raise ConfigError("C's turn needs distinct points (the pass's origin, C's spot, the aim)")
    return math.degrees(math.acos(float(np.clip(u @ v / (nu * nv), -1.0, 1.0))))


def choose(table: FinishTable | None, turn_deg: float) -> tuple[str, dict]:
    """(the finish, what it rests on: JSON-able) for C's turn ``turn_deg`` [deg]."""
    if table is None:
        return "one-touch", {"c_turn_deg": turn_deg, "why": "no finish table"}
    p1, v1 = table.predicted("one-touch", turn_deg)
    pr, vr = table.predicted("receive", turn_deg)
    better = pr - p1 > MARGIN_SD * math.sqrt(v1 + vr)
    return ("receive" if better else "one-touch"), {"c_turn_deg": round(turn_deg, 2), "p_one_touch": round(p1, 3),
                                                    "p_receive": round(pr, 3)}
