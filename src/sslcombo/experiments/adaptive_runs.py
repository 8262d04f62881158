"""The adaptive selector over a run of episodes: learning runs on the simulator, offline replays.

``learning_run``: episodes one after the other, episode i on a fresh random situation i
(``experiments.situations``) against the defence the schedule names for it, with
``selector = "adaptive"``; one ``PlayLearner`` is carried from episode to episode (and, with a
file, saved after every episode and loaded at the start, so a later run carries on where it
stopped). The learner sees only the class of the situation at its decision and the outcome.

``replay``: the same learner on the selection study's measured outcome table (for each situation
and defence: which forced plays scored). An adaptive episode runs its pick as a forced play on
the same seeds, so it is the forced episode bit for bit; a replay draws situations from the
study's pool (with replacement) instead of fresh ones, and costs no simulation. ``learning_run``
checks the equivalence: its episodes on the study's situations must give the study's outcomes.

Schedules: ``fixed(defence, n)``, ``switching(defences, n, period)`` (the defence changes every
``period`` episodes, cycling through ``defences``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..errors import ConfigError
from ..runner.episode import run_episode
from ..stp.adaptive import ARMS, LearnerConfig, PlayLearner, class_name
from .situations import DEFENCES, situation
from .trials import trial_seed

WINDOW = 25  #: episodes per point of a learning curve


def fixed(defence: str, episodes: int) -> list[str]:
    return [_known(defence)] * episodes


def switching(defences, episodes: int, period: int = 50) -> list[str]:
    ds = [_known(d) for d in defences]
    if len(ds) < 2 or period < 1:
        raise ConfigError(f"a switching schedule needs two or more defences and a period >= 1, got {ds!r}, {period!r}")
    return [ds[(i // period) % len(ds)] for i in range(episodes)]


def _known(defence: str) -> str:
    if defence not in DEFENCES:
        raise ConfigError(f"unknown defence {defence!r}; expected one of {list(DEFENCES)}")
    return defence


def new_learner(config: LearnerConfig, path=None) -> PlayLearner:
    """The learner of a run: loaded from ``path`` if that file exists (its rule must be ``config``'s), else fresh."""
    if path is not None and Path(path).exists():
        learner = PlayLearner.load(path)
        if learner.config.rule != config.rule:
            raise ConfigError(f"adaptive file {path} holds a {learner.config.rule!r} learner, not {config.rule!r}")
        return learner
    return PlayLearner(config)


def learning_run(schedule: list[str], seed: int, learner: PlayLearner, *, adapt_file=None, progress=None,
                 record: int = 0, record_dir=None) -> list[dict]:
    """Run the episodes of ``schedule`` with ``learner``; one record per episode. The last
    ``record`` episodes are recorded into ``record_dir`` (for the viewer: the pick is in the meta)."""
    out = []
    for i, defence in enumerate(schedule):
        s = situation(seed, i, defence, "auto", extra_team={"selector": "adaptive"})
        keep = record > 0 and i >= len(schedule) - record
        r = run_episode(s, trial_seed(seed, i), learner=learner, record=keep)
        if keep:
            from .. import recording

            recording.save(r.recording, Path(record_dir) / f"episode-{i:04d}.json.gz")
        a = r.metrics.get("adaptive")
        if a is None:
            raise ConfigError(f"episode {i} ({defence}) never reached a decision of the adaptive selector")
        out.append({"episode": i, "defence": defence, "class": a["class"], "play": a["play"], "goal": a["goal"],
                    "ran": r.play, "cls": r.trial_class, "values": a["after"]})
        if adapt_file is not None:
            learner.save(adapt_file)
        if progress is not None:
            progress(i)
    return out


def replay(tables: dict, schedule: list[str], learner: PlayLearner, rng: np.random.Generator) -> list[dict]:
    """``learner`` on measured outcomes: ``tables[defence] = (outcomes, lines)`` as
    ``selection.outcome_table`` gives them; each episode draws a situation of its defence's pool."""
    out = []
    for i, defence in enumerate(schedule):
        outcomes, lines = tables[defence]
        k = int(rng.integers(len(outcomes)))
        cls = class_name(lines[k], len(DEFENCES[defence][1]))
        arm = learner.choose(cls, rng)
        g = bool(outcomes[k][arm])
        learner.update(cls, arm, g)
        out.append({"episode": i, "defence": defence, "situation": k, "class": cls, "play": arm, "goal": g})
    return out


def windows(records: list[dict], width: int = WINDOW) -> list[dict]:
    """Goal rate and each play's share per ``width`` episodes."""
    pts = []
    for lo in range(0, len(records), width):
        w = records[lo:lo + width]
        pts.append({"start": lo, "end": lo + len(w), "rate": sum(r["goal"] for r in w) / len(w),
                    "defence": w[0]["defence"], "plays": {a: sum(r["play"] == a for r in w) / len(w) for a in ARMS}})
    return pts


def late_rate(records: list[dict], start: int = 200) -> float | None:
    """Goal rate of the episodes from ``start`` on (None: none)."""
    late = records[start:]
    return sum(r["goal"] for r in late) / len(late) if late else None
