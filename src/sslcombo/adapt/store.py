"""The adaptation file (``--adapt FILE``): what our AI has learnt, per test bed, kept across runs.

A JSON document ``{"format": "sslcombo-adapt", "version": 1, "beds": {bed: state}}``; each
state is ``Adaptation.to_dict()`` (means, covariance, robot ids, the kept spin share, counts and
the newest verdicts). A *bed* is what the AI plays on (``bed_key``: engine, plant profile, plant
seed): a team keeps one memory per field, ball and set of robots, and a run over several plants
learns each one apart. The file is written whole after every trial (``atomic``); a missing file
is an empty memory (every bed starts from the AI's nominal or calibrated models).
"""

from __future__ import annotations

import json
from pathlib import Path

from .. import atomic
from ..errors import ConfigError
from .learner import Adaptation

FORMAT = "sslcombo-adapt"
VERSION = 1


def bed_key(engine: str, plant: str, plant_seed: int | None) -> str:
    """The name of one test bed in the file: ``mujoco/varied/<seed>``, ``rsim/exact``."""
    return f"{engine}/{plant}" + ("" if plant_seed is None else f"/{int(plant_seed)}")


def load(path) -> dict[str, Adaptation]:
    """The learnt states in ``path`` by bed ({} when the file does not exist)."""
    path = Path(path)
    if not path.exists():
        return {}
    try:
        doc = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, ValueError) as exc:
        raise ConfigError(f"adaptation file {str(path)!r} is not readable JSON: {exc}") from None
    if not isinstance(doc, dict) or doc.get("format") != FORMAT or doc.get("version") != VERSION:
        raise ConfigError(f"adaptation file {str(path)!r} must have format {FORMAT!r} version {VERSION}, got "
                          f"{doc.get('format') if isinstance(doc, dict) else type(doc).__name__!r}")
    beds = doc.get("beds")
    if not isinstance(beds, dict):
        raise ConfigError(f"adaptation file {str(path)!r}: 'beds' must be a table of states, got {beds!r}")
    out = {}
    for k, v in beds.items():
        try:
            out[str(k)] = Adaptation.from_dict(v)
        except ConfigError as exc:
            raise ConfigError(f"adaptation file {str(path)!r}, bed {k!r}: {exc}") from None
    return out


def save(states: dict[str, Adaptation], path) -> Path:
    """Write every bed's state to ``path`` (atomically)."""
    doc = {"format": FORMAT, "version": VERSION,
           "beds": {k: (v.to_dict() if isinstance(v, Adaptation) else v) for k, v in sorted(states.items())}}
    return atomic.write_json(doc, path)
