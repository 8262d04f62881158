"""A forced play on the late situations of a learning run: the adaptive selector's same-situation baseline.

``sslcombo study adaptive`` runs episode i on situation i (seed 16 by default); its goal rate from
episode 200 on is compared, in docs/plays.md, with the best forced play on *the same* situations
200-299, which this script measures (same situations, same episode seeds, the forced play).

    PYTHONPATH=src python tools/selection_baseline.py "keeper + 2 interceptors" shoot 200 300 OUT.json
"""

from __future__ import annotations

import collections
import sys

from sslcombo.experiments.results import write_json
from sslcombo.experiments.situations import situation
from sslcombo.experiments.stats import rate
from sslcombo.experiments.trials import trial_seed
from sslcombo.runner.episode import run_episode


def main(argv: list[str]) -> None:
    if len(argv) != 5:
        raise SystemExit(__doc__)
    defence, play, lo, hi, out = argv[0], argv[1], int(argv[2]), int(argv[3]), argv[4]
    per = {i: run_episode(situation(16, i, defence, play), trial_seed(16, i)).trial_class for i in range(lo, hi)}
    counts = collections.Counter(per.values())
    write_json({"defence": defence, "play": play, "situations": [lo, hi], "seed": 16, "classes": dict(counts),
                "goals": rate(counts["success"], hi - lo), "per_situation": per,
                "command": "python tools/selection_baseline.py " + " ".join(repr(a) for a in argv)}, out)
    print(defence, play, dict(counts))


if __name__ == "__main__":
    main(sys.argv[1:])
