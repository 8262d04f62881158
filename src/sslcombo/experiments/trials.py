"""One Monte Carlo trial: its seed, the call of the real episode runner, and its record.

``run_trial`` is what a worker process executes; it returns a JSON-able record, the unit that
the journal stores and the summary counts. The trial's class (``cls``) is the episode referee's
verdict (``runner.outcome.trial_class``); nothing here judges a trial again. Trial ``i`` of a scenario with seed ``s`` always gets
the same seed, derived from ``np.random.SeedSequence(s).spawn(...)[i]`` (the spawn key ``(i,)``),
so a trial's result does not depend on how many trials run, on how many workers run them, or
in which order they finish.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from ..scenario import Scenario

#: the class beyond the referee's own: a trial that raised
EXTRA_CLASSES = ("error",)
#: events kept per trial record (the first ones: kicks, touches, the goal)
MAX_EVENTS = 40


def trial_seed(seed: int, index: int) -> int:
    """The episode seed of trial ``index`` of a scenario seeded ``seed`` (a 63-bit integer).

    Equal to the first word of ``SeedSequence(seed).spawn(n)[index]`` for every ``n > index``.
    """
    for name, v in (("seed", seed), ("trial index", index)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 0:
            raise ConfigError(f"{name} must be an integer >= 0, got {v!r}")
    state = np.random.SeedSequence(int(seed), spawn_key=(int(index),)).generate_state(1, np.uint64)
    return int(state[0] >> np.uint64(1))


def trial_plant(scenario: Scenario, index: int) -> tuple[int | None, int | None]:
    """(plant index, plant seed) of trial ``index``: trial i runs on plant ``i % scenario.plants``
    (``plant_seed(scenario.seed, k)``); with ``plants = 0`` every trial draws its own plant from
    its own seed (plant index None); the ``exact`` plant has no seed (None, None)."""
    if scenario.plant == "exact":
        return None, None
    if scenario.plants == 0:
        return None, trial_seed(scenario.seed, index)
    from ..sim.plant import plant_seed  # the plant is the simulator's side

    k = index % scenario.plants
    return k, plant_seed(scenario.seed, k)


@dataclass(frozen=True, slots=True)
class TrialTask:
    """What a worker needs to run one trial."""

    scenario: Scenario
    index: int  #: trial index, 0-based
    seed: int  #: episode seed (trial_seed(scenario seed, index))
    record_path: str | None = None  #: where to save the recording, None: do not record
    plant_index: int | None = None  #: which plant of the run (``trial_plant``), None: exact or per trial
    plant_seed: int | None = None  #: its seed, None: exact (or the episode seed)
    #: online adaptation: None (off), True (start from the AI's models) or an ``Adaptation.to_dict()``
    adapt: object = None
    bed: str | None = None  #: the test bed the adaptation state belongs to (``adapt.store.bed_key``)


def _jsonable(value, depth: int = 0):
    """``value`` as plain JSON data (numpy arrays and scalars become lists and numbers)."""
    if depth > 6:
        return repr(value)
    if value is None or isinstance(value, (bool, str)):
        return value
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        f = float(value)
        return f if math.isfinite(f) else None
    if isinstance(value, np.ndarray):
        return _jsonable(value.tolist(), depth + 1)
    if isinstance(value, dict):
        return {str(k): _jsonable(v, depth + 1) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_jsonable(v, depth + 1) for v in value]
    return repr(value)


def _event(e) -> dict:
    if isinstance(e, dict):
        rid = e.get("robot_id", e.get("id"))
        return {"t": _jsonable(e.get("t")), "kind": e.get("kind"), "team": e.get("team"), "robot_id": _jsonable(rid)}
    return {"t": _jsonable(getattr(e, "t", None)), "kind": getattr(e, "kind", None),
            "team": getattr(e, "team", None), "robot_id": _jsonable(getattr(e, "robot_id", None))}


def run_trial(task: TrialTask) -> dict:
    """Run one trial through the real episode runner; return its record (never raises)."""
    t0 = time.perf_counter()
    rec = {"trial": task.index, "seed": task.seed}
    if task.plant_seed is not None:
        rec.update(plant_index=task.plant_index, plant_seed=task.plant_seed)
    try:
        from ..runner.episode import run_episode  # imported here: heavy (simulator, AI)

        adapt = task.adapt
        if isinstance(adapt, dict):
            from ..adapt.learner import Adaptation

            adapt = Adaptation.from_dict(adapt)
        res = run_episode(task.scenario, task.seed, record=task.record_path is not None, plant_seed=task.plant_seed,
                          adapt=adapt)
        metrics = _jsonable(res.metrics or {})
        rec.update(outcome=res.outcome, failure=res.failure, play=res.play, duration=_jsonable(res.duration),
                   cls=res.trial_class,
                   events=[_event(e) for e in tuple(res.events or ())[:MAX_EVENTS]], metrics=metrics)
        if res.adapt is not None:  # the state after this trial: where the next one (and a resume) goes on
            rec.update(adapt_bed=task.bed, adapt_state=res.adapt.to_dict())
        if task.record_path is not None and res.recording is not None:
            from .. import recording

            recording.save(res.recording, task.record_path)
            rec["recording"] = Path(task.record_path).name
    except Exception as exc:  # a broken trial is counted and reported, not allowed to kill the run
        import traceback

        rec.update(outcome="error", failure=None, play=None, duration=None, cls="error",
                   error=f"{type(exc).__name__}: {exc}", traceback=traceback.format_exc(limit=8))
    rec["wall"] = time.perf_counter() - t0
    return rec
