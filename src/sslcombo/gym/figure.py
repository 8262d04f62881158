"""The figure of a gym baseline comparison: a policy's training curve and the evaluated success rates.

``plot`` reads evaluation files (``gym.evaluate``: per plant and policy, the successes over
seeded episodes with their Wilson interval) and, optionally, the per-episode monitor files a
training wrote (``gym.train``: return, length, success of every training episode). The left
panel is the training episodes' success in a moving window against the environment steps spent;
the right one the evaluated rates, grouped by plant. ``paired`` counts, trial for trial, where
two policies evaluated on the same seeds disagree.
"""

from __future__ import annotations

import csv
import json
from pathlib import Path

from ..atomic import save_figure
from ..errors import ConfigError

WINDOW = 100  #: training episodes in the moving window of the training curve


def read_monitor(path: str | Path) -> tuple[list[int], list[float]]:
    """(environment steps at each training episode's end, its success 0/1) from a monitor file."""
    steps, success, total = [], [], 0
    with open(path, encoding="utf-8") as fh:
        rows = csv.DictReader(line for line in fh if not line.startswith("#"))
        for row in rows:
            if "l" not in row or "is_success" not in row:
                raise ConfigError(f"{str(path)!r} is not a training monitor file (columns l, is_success expected)")
            total += int(row["l"])
            steps.append(total)
            success.append(1.0 if row["is_success"] == "True" else 0.0)
    return steps, success


def read_entries(paths) -> list[dict]:
    """The entries of gym evaluation files, in order."""
    out = []
    for p in paths:
        doc = json.loads(Path(p).read_text(encoding="utf-8"))
        if doc.get("format") != "sslcombo-gym-evaluation":
            raise ConfigError(f"{str(p)!r} is not a gym evaluation file (format sslcombo-gym-evaluation expected)")
        out += doc["entries"]
    return out


def label(entry: dict) -> str:
    """A policy's name in a figure: a model's file stem, or the policy's name."""
    p = entry["policy"]
    return Path(p).stem if p.endswith(".zip") else p


def paired(a: dict, b: dict) -> dict:
    """Trial for trial over the seeds both entries ran: episodes only ``a`` won, only ``b`` won, both."""
    sa = {r["seed"]: r["success"] for r in a["episodes_detail"]}
    sb = {r["seed"]: r["success"] for r in b["episodes_detail"]}
    common = sorted(set(sa) & set(sb))
    if not common:
        raise ConfigError(f"{label(a)!r} and {label(b)!r} share no seeds: nothing to pair")
    return {"episodes": len(common), "only_a": sum(sa[s] and not sb[s] for s in common),
            "only_b": sum(sb[s] and not sa[s] for s in common), "both": sum(sa[s] and sb[s] for s in common)}


def plot(evaluations, out: str | Path, *, monitors=(), title: str = "") -> Path:
    """The figure (PNG) of ``evaluations`` (files) and the training ``monitors`` (files)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np

    entries = read_entries(evaluations)
    fig, axes = plt.subplots(1, 2 if monitors else 1, figsize=(11 if monitors else 6.5, 4.2), squeeze=False)
    if monitors:
        ax = axes[0][0]
        for m in monitors:
            steps, won = read_monitor(m)
            n = min(WINDOW, len(won))
            if n:
                rate = np.convolve(won, np.ones(n) / n, mode="valid")
                ax.plot(np.array(steps[n - 1:]) / 1000, rate, label=Path(m).name.split(".")[0])
        ax.set_xlabel("environment steps (thousands, 10 ms each)")
        ax.set_ylabel(f"training episodes' success ({WINDOW}-episode window)")
        ax.set_ylim(0, 1)
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    ax = axes[0][-1]
    plants = list(dict.fromkeys(e["options"].get("plant", "?") for e in entries))
    names = list(dict.fromkeys(label(e) for e in entries))
    width = 0.8 / max(len(names), 1)
    for j, name in enumerate(names):
        for i, plant in enumerate(plants):
            e = next((e for e in entries if label(e) == name and e["options"].get("plant") == plant), None)
            if e is None:
                continue
            x = i + (j - (len(names) - 1) / 2) * width
            lo, hi = e["ci95"]
            ax.bar(x, e["rate"], width * 0.9, color=f"C{j}", label=name if i == 0 else None)
            ax.errorbar(x, e["rate"], yerr=[[e["rate"] - lo], [hi - e["rate"]]], color="black", capsize=3)
            ax.text(x, hi + 0.02, f"{e['success']}/{e['episodes']}", ha="center", fontsize=7)
    ax.set_xticks(range(len(plants)), plants)
    ax.set_ylabel("success on fresh plants (95 % Wilson CI)")
    ax.set_ylim(0, 1.15)
    ax.legend(fontsize=8, loc="upper center", ncol=len(names))
    if title:
        fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    path = save_figure(fig, out, dpi=110)
    plt.close(fig)
    return path
