"""The success model's Monte Carlo data: random situations with B and C placed at random, and
trials at the search's own choices (on-policy).

``training_scenarios(n, seed)``: n one-trial scenarios from ``situations_positioning`` (drawn in
order from ``default_rng(seed)``, so the first k of n are the same for every n); ``collect``
runs them (``single_trials``) into ``<out>/success/trials-seedS.jsonl``. Each line keeps the
scenario's config, from which ``stp.success_features`` later computes the features the AI would
compute before the play: the AI's view is the scenario's nominal start, nothing from the simulator.

``on_policy_scenarios(n, seed)``: n random situations (the study's generator, a seed of their
own) played with ``positioning = "search"``: the team searches with the model it ships, walks to
its choice and plays it; the features are those the search logged when the play started (the
AI's world then). A maximiser goes where its model errs high, and random placements rarely go
there: these trials put data exactly where the search's choices are (journal
``<out>/success/trials-onpolicy-seedS.jsonl``).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from .. import __version__
from ..errors import ConfigError
from ..scenario import Scenario
from .journal import code_hash
from .results import document, write_json
from .single_trials import run_single_trials
from .situations_positioning import DEFENCES, SituationSpec, draw_situation, situation_scenario, training_scenario
from .success_fit import fit, nan_free, plot_reliability

DATA_DIR = "success"
TRIALS_FILE = "trials.jsonl"


def training_scenarios(n: int, seed: int, spec: SituationSpec = SituationSpec()) -> list[Scenario]:
    """The first ``n`` training trials of ``seed``; trial i's episode seed is derived from (seed, i)."""
    rng = np.random.default_rng(seed)
    return [training_scenario(rng, i, int(np.random.SeedSequence(seed, spawn_key=(i,)).generate_state(1)[0]), spec)
            for i in range(n)]


def on_policy_scenarios(n: int, seed: int, spec: SituationSpec = SituationSpec(),
                        direct_share: float = 0.3) -> list[Scenario]:
    """``n`` random situations (``draw_situation``) against a defence drawn at random, the 1-2-3
    shoot or (share ``direct_share``) the direct pass, B and C placed by the search (``positioning
    = "search"``); the first k of n are the same for every n."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        sit = draw_situation(rng, spec)
        defence = DEFENCES[int(rng.integers(0, 2))]
        play = "direct-pass" if rng.random() < direct_share else "123"
        ep = int(np.random.SeedSequence(seed, spawn_key=(i,)).generate_state(1)[0])
        out.append(situation_scenario(sit, defence, name=f"{ON_POLICY}-{i:05d}", seed=ep, positioning="search",
                                      play=play, spec=spec, extra={"defence": defence, "on_policy": True}))
    return out


ON_POLICY = "onpolicy"  #: name prefix and journal tag of the on-policy trials


def collect(out: str | Path, n: int, seed: int, *, workers: int = 1, backend: str = "local",
            progress: bool = False, on_policy: bool = False) -> tuple[list[dict], int]:
    """Run (or resume) the ``n`` training trials of ``seed`` (``on_policy``: the on-policy ones);
    (records, errors)."""
    scen = on_policy_scenarios(n, seed) if on_policy else training_scenarios(n, seed)
    return run_single_trials(scen, trials_path(out, seed, on_policy), workers=workers, backend=backend,
                             progress=progress)


def trials_path(out: str | Path, seed: int, on_policy: bool = False) -> Path:
    return Path(out) / DATA_DIR / (f"trials-{ON_POLICY}-seed{seed}.jsonl" if on_policy else f"trials-seed{seed}.jsonl")


def journaled(out: str | Path, n: int, seed: int, on_policy: bool = False) -> list[dict]:
    """The trials of the first ``n`` of ``seed`` already in the journal (none is run), in order."""
    from .single_trials import read_lines

    done = read_lines(trials_path(out, seed, on_policy))
    prefix = ON_POLICY if on_policy else "train"
    return [done[f"{prefix}-{i:05d}"] for i in range(n) if f"{prefix}-{i:05d}" in done]


def make_model(out: str | Path, n: int, seed: int, *, workers: int = 1, backend: str = "local",
               progress: bool = False, model_out: str | Path | None = None, fit_only: bool = False,
               on_policy: int = 0, on_policy_seed: int | None = None) -> dict:
    """Collect (or resume) the trials, fit the model, write it and its report.

    ``on_policy`` trials of ``on_policy_seed`` (``on_policy_scenarios``) join the data; each
    source's last share is held out.

    Writes ``<out>/success/success_model.json`` (and ``model_out`` too, e.g. the package's
    ``data/success_model.json``), ``<out>/success/report.json``, ``<out>/success/reliability.png``
    and ``<out>/success/features.csv`` (the fit's data: one row per trial, its features and outcome).
    ``fit_only``: fit on those of the ``n`` trials already journaled, run none.
    """
    if on_policy and on_policy_seed is None:
        raise ConfigError("on-policy trials need a seed of their own (on_policy_seed), got None")
    if on_policy and on_policy_seed == seed:
        raise ConfigError(f"the on-policy trials need a seed other than the training trials' ({seed})")
    sources = [(n, seed, False)] + ([(on_policy, on_policy_seed, True)] if on_policy else [])
    records, errors = [], 0
    for k, s_seed, pol in sources:
        if fit_only:
            records += journaled(out, k, s_seed, pol)
        else:
            recs, err = collect(out, k, s_seed, workers=workers, backend=backend, progress=progress, on_policy=pol)
            records, errors = records + recs, errors + err
    doc = document([], workers=workers, backend=backend)
    n_pol = sum(1 for r in records if r["name"].startswith(ON_POLICY))
    meta = {"command": doc["command"], "date": doc["date"], "sslcombo": __version__, "trials": len(records),
            "trials_requested": n, "errors": errors, "seed": seed, "data": str(trials_path(out, seed)),
            "on_policy": {"trials": n_pol, "requested": on_policy, "seed": on_policy_seed,
                          "data": str(trials_path(out, on_policy_seed, True))} if on_policy else None,
            "code": sorted({r.get("code") for r in records if r.get("code")}), "model_code": code_hash()}
    model, reports = fit(records, meta=meta)
    d = Path(out) / DATA_DIR
    write_json(nan_free(model.to_dict()), d / "success_model.json")
    if model_out is not None:
        write_json(nan_free(model.to_dict()), model_out)
    write_features_csv(records, d / "features.csv")
    report = nan_free({"format": "sslcombo-success-report", "meta": meta, "plays": reports})
    write_json(report, d / "report.json")
    plot_reliability(reports, d / "reliability.png",
                     f"success model on held-out trials (seed {seed}, {len(records) - n_pol} trials"
                     + (f"; {n_pol} on-policy trials of seed {on_policy_seed})" if on_policy else ")"))
    return report


def write_features_csv(records, path: Path) -> None:
    """The fit's data as CSV: trial name, play, defence, outcome class, success, then the play's features."""
    import csv
    import io

    from ..stp.success_model import PLAY_FEATURES
    from .results import write_atomic
    from .success_fit import trial_features

    cols = sorted({f for names in PLAY_FEATURES.values() for f in names})
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["name", "play", "defence", "cls", "success", *cols])
    for r in records:
        row = trial_features(r)
        if row is None:
            continue  # an on-policy trial whose play never started
        play, f, y = row
        vals = dict(zip(PLAY_FEATURES[play], f))
        w.writerow([r["name"], play, r["extra"].get("defence", ""), r["cls"], y,
                    *(f"{vals[c]:.6g}" if c in vals else "" for c in cols)])
    write_atomic(path, buf.getvalue())
