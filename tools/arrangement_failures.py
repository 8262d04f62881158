"""Classify the failures of an arrangements study by event and by bin of its geometry.

    .venv/bin/python tools/arrangement_failures.py OUT        # OUT of `sslcombo study arrangements --out OUT`

Reads ``OUT/study/arrangements.json`` (each arrangement's geometry) and the trial journals under
``OUT/runs/`` and prints, overall, per bin of the redirect angle at B, of each leg, of C's turn
(70-85-100-130-160 deg) and per field, how the trials ended, by the event that decided them:

- ``B no kick (body)`` / ``B no kick``: B's kicker never fired (the ball bounced off its body, or
  missed it);
- ``B kick off target``: B kicked, the ball never came within a robot radius of C's kicker;
- ``C no kick (ball at C)``: the ball reached C, C's kicker never fired (its one-touch missed,
  or its receive let the ball lie);
- ``C shot saved`` / ``C shot wide``: C shot and the shot failed;

then each arrangement, worst first, with its finish (C's ``c_finish`` decision) counts.
"""

from __future__ import annotations

import collections
import glob
import json
import os
import sys

BINS = {"redirect_angle_deg": (20, 50, 80, 110), "pass_ab": (0.8, 1.37, 1.93, 2.5),
        "pass_bc": (0.8, 1.37, 1.93, 2.5), "c_turn_deg": (70, 85, 100, 130, 160)}


def event(r: dict) -> str:
    """The event that decided trial record ``r``."""
    m, cls = r.get("metrics") or {}, r["cls"]
    if cls == "success":
        return "success"
    if "t_kick_B" not in m:
        return "B no kick (body)" if cls == "body_bounce" else "B no kick"
    if "t_kick_C" not in m:
        bc = [p for p in m.get("passes", []) if p["pass"] == "B-C"]
        return "B kick off target" if bc and not bc[0]["ball_at_kicker"] else "C no kick (ball at C)"
    return "C shot " + cls


def main(root: str) -> None:
    doc = json.load(open(os.path.join(root, "study", "arrangements.json")))
    geo = {e["arrangement"]: e["geometry"] for e in doc["experiments"]}
    rows = []
    for f in sorted(glob.glob(os.path.join(root, "runs", "*", "trials.jsonl"))):
        name = os.path.basename(os.path.dirname(f))
        arr = next((a for a in geo if name.startswith(a + "-")), None)
        if arr is None:
            continue
        for line in open(f):
            r = json.loads(line)
            if r.get("type") == "header" or r.get("cls") in (None, "error"):
                continue
            d = ((r.get("metrics") or {}).get("decisions") or [{}])[0]
            rows.append((arr, event(r), (d.get("c_finish") or {}).get("finish", "one-touch")))
    print(f"{len(rows)} trials:", dict(collections.Counter(e for _, e, _ in rows)))
    for key, edges in BINS.items():
        print("--", key)
        for lo, hi in zip(edges[:-1], edges[1:]):
            c = collections.Counter(e for a, e, _ in rows if lo <= geo[a][key] <= hi)
            n = sum(c.values())
            print(f"  {lo}-{hi}: {c['success']}/{n}", {k: v for k, v in c.items() if k != "success"})
    print("-- field")
    for fld in sorted({g["field"] for g in geo.values()}):
        c = collections.Counter(e for a, e, _ in rows if geo[a]["field"] == fld)
        print(f"  {fld}: {c['success']}/{sum(c.values())}", {k: v for k, v in c.items() if k != "success"})
    print("-- arrangements, worst first")
    per = collections.defaultdict(list)
    for a, e, fin in rows:
        per[a].append((e, fin))
    for a in sorted(per, key=lambda a: (sum(e == "success" for e, _ in per[a]) / len(per[a]), a)):
        g, es = geo[a], per[a]
        print(f"  {a}: {sum(e == 'success' for e, _ in es)}/{len(es)} turn {g['c_turn_deg']:.0f} "
              f"angle at B {g['redirect_angle_deg']:.0f} A-B {g['pass_ab']:.2f} B-C {g['pass_bc']:.2f} "
              f"finish {dict(collections.Counter(f for _, f in es))}",
              dict(collections.Counter(e for e, _ in es if e != "success")))


if __name__ == "__main__":
    if len(sys.argv) != 2:
        raise SystemExit(__doc__)
    main(sys.argv[1])
