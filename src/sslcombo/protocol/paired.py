"""Does ``sslcombo ai`` play as well as the embedded runner? The same trials both ways, trial for trial.

    python -m sslcombo.protocol.paired experiment-3 --trials 40 --plant varied --plants 1 \\
        --calibration auto --out results/networked/experiment-3.json

Trial i of the scenario (the Monte Carlo runner's seed and plant: ``experiments.trials``) runs
once on the embedded runner (``runner.episode.run_episode``) and once over UDP on loopback
(``protocol.netrun.run_episode_over_udp``: the simulator behind ``SimServer`` in lockstep, our
AI in its own process on SSL vision and the simulation protocol or grSim's packets); both
believe the same calibration (``--calibration auto``: one made on each plant's own embedded
test bed, as the embedded runner's). The JSON result has both success rates with Wilson 95 %
intervals, the trials where the two paths disagree, each path's failure classes, and the
scenario, seed, command, version and code hash; it is written atomically, and again after
every trial (an interrupted run keeps what it measured). One trial at a time: the networked path
already runs two processes.
"""

from __future__ import annotations

import argparse
import sys
import time
from collections import Counter

from .. import __version__


def _record(res) -> dict:
    return {"outcome": res.outcome, "failure": res.failure, "play": res.play, "cls": res.trial_class,
            "duration": round(float(res.duration), 3)}


def summary(trials: list[dict]) -> dict:
    """Both paths' success rates, failure classes and disagreements over ``trials``."""
    from ..experiments.stats import rate

    n = len(trials)
    out = {"trials": n}
    for path in ("embedded", "network"):
        ok = sum(t[path]["cls"] == "success" for t in trials)
        out[path] = {**rate(ok, n), "classes": dict(Counter(t[path]["cls"] for t in trials))} if n else {}
    out["disagree"] = [t["trial"] for t in trials if t["embedded"]["cls"] != t["network"]["cls"]]
    return out


def run(scenario_name: str, trials: int, *, plant: str | None = None, plants: int | None = None,
        calibration: str | None = None, protocol: str = "simulation", out: str | None = None,
        progress=None) -> dict:
    """Run ``trials`` trials both ways; return (and write to ``out``) the result document."""
    from ..experiments.batch import on_test_bed
    from ..experiments.journal import code_hash
    from ..experiments.results import write_json
    from ..experiments.trials import trial_plant, trial_seed
    from ..runner.episode import run_episode
    from ..scenario import load_scenario
    from .netrun import run_episode_over_udp

    s = on_test_bed(load_scenario(scenario_name), plant, plants, None, calibration)
    doc = {"format": "sslcombo-paired", "sslcombo": __version__, "code": code_hash(),
           "command": " ".join(["python -m sslcombo.protocol.paired", *sys.argv[1:]]) if out else None,
           "scenario": s.to_dict(), "seed": s.seed, "protocol": protocol, "trials": []}
    for i in range(trials):
        seed = trial_seed(s.seed, i)
        _, p_seed = trial_plant(s, i)
        t0 = time.perf_counter()
        emb = run_episode(s, seed, plant_seed=p_seed)
        t1 = time.perf_counter()
        net = run_episode_over_udp(s, seed, protocol=protocol, plant_seed=p_seed)
        t2 = time.perf_counter()
        ai = net.metrics.get("transport", {}).get("ai", {})
        doc["trials"].append({"trial": i, "seed": seed, "plant_seed": p_seed, "embedded": _record(emb),
                              "network": {**_record(net), "kicks_held": ai.get("kicks_held"),
                                          "lockstep_timeouts": net.metrics["transport"]["server"]["lockstep_timeouts"]},
                              "wall": {"embedded": round(t1 - t0, 2), "network": round(t2 - t1, 2)}})
        doc["summary"] = summary(doc["trials"])
        if out:
            write_json(doc, out)
        if progress is not None:
            progress(i, doc)
    return doc


def main(argv=None) -> None:
    p = argparse.ArgumentParser(prog="python -m sslcombo.protocol.paired", description=__doc__.splitlines()[0])
    p.add_argument("scenario")
    p.add_argument("--trials", type=int, default=20)
    p.add_argument("--plant", default=None, help="plant profile (data/plants.toml) [default: the scenario's]")
    p.add_argument("--plants", type=int, default=None, help="plants drawn; trial i runs on plant i %% N")
    p.add_argument("--calibration", default=None, help="'auto' or a calibration file [default: the scenario's]")
    p.add_argument("--protocol", choices=("simulation", "grsim"), default="simulation")
    p.add_argument("--out", default=None, help="JSON result file (written after every trial)")
    a = p.parse_args(argv)

    def show(i, doc):
        t, sm = doc["trials"][-1], doc["summary"]
        print(f"trial {i}: embedded {t['embedded']['cls']}, network {t['network']['cls']}  "
              f"({sm['embedded']['count']} vs {sm['network']['count']} of {sm['trials']})", flush=True)

    doc = run(a.scenario, a.trials, plant=a.plant, plants=a.plants, calibration=a.calibration, protocol=a.protocol,
              out=a.out, progress=show)
    sm = doc["summary"]
    for path in ("embedded", "network"):
        r = sm[path]
        print(f"{path:9s}: {r['count']}/{sm['trials']} = {100 * r['rate']:.0f} % "
              f"(95 % CI {100 * r['ci95'][0]:.0f}-{100 * r['ci95'][1]:.0f} %), {r['classes']}")
    print(f"disagreeing trials: {sm['disagree']}")


if __name__ == "__main__":
    main()
