"""The calibration file: ``save_calibration`` writes a ``Calibration`` as TOML (atomically, with
``tomli-w``), ``load_calibration`` reads it back (``tomllib``) and checks every key.

Every value is checked for presence, type, finiteness and range; a bad file raises
``ConfigError`` naming the file, the table and key, what was expected and what was found. A file
of another format or format version is refused. The layout is documented in docs/calibration.md.
"""

from __future__ import annotations

import math
import os
import tempfile
import tomllib
from pathlib import Path

import tomli_w

from ..errors import ConfigError
from ..frames import TEAMS
from ..kick_model import PHYSICAL_RANGES, SETTLED_RANGES, RedirectModel
from ..world.ball_model import TwoPhaseBall
from .model import (FORMAT, FORMAT_VERSION, BallFit, Calibration, KickerFit, Measured, ModelScore, RedirectFit,
                    ResponseFit, VisionFit)

INF = math.inf
#: per table: key -> (kind, lo, hi, unit); kind "float", "int", "str", "bool"; "seed?" marks an optional int
MEASURED = {"target": ("str",), "plant": ("str",), "plant_seed": ("int?", 0, 2 ** 63, ""), "field": ("str",),
            "robot_profile": ("str",), "date": ("str",), "sslcombo_version": ("str",), "seed": ("int", 0, 2 ** 63, ""),
            "budget_s": ("float", 1e-9, INF, "s"), "sim_time_cap_s": ("float", 1e-9, INF, "s"),
            "wall_time_s": ("float", 0.0, INF, "s"), "sim_time_s": ("float", 0.0, INF, "s"), "complete": ("bool",)}
VISION = {"rate": ("float", 1.0, 1000.0, "Hz"), "delay": ("float", 0.0, 1.0, "s"), "frame_drop": ("float", 0.0, 1.0, ""),
          "ball_miss": ("float", 0.0, 1.0, ""), "ball_sigma": ("float", 0.0, 0.1, "m"),
          "robot_sigma": ("float", 0.0, 0.1, "m")}
BALL = {"acc_slide": ("float", 0.1, 60.0, "m/s^2"), "acc_roll": ("float", 0.01, 5.0, "m/s^2"),
        "k_switch": ("float", 0.3, 0.95, ""), "kicks": ("int", 1, 10 ** 6, ""), "speed_min": ("float", 0.0, 20.0, "m/s"),
        "speed_max": ("float", 0.0, 20.0, "m/s"), "slow_cut": ("float", 0.0, 10.0, "m/s"), "rms": ("float", 0.0, 1.0, "m"),
        "median_abs": ("float", 0.0, 1.0, "m"), "early_drop": ("bool",)}
ROBOT = {"team": ("team",), "id": ("int", 0, 15, "")}
KICKER = {**ROBOT, "gain": ("float", 0.05, 5.0, ""), "offset": ("float", -5.0, 5.0, "m/s"),
          "rms": ("float", 0.0, 5.0, "m/s"), "kicks": ("int", 1, 10 ** 6, "")}
RESPONSE = {**ROBOT, "command_delay": ("float", 0.0, 1.0, "s"), "vision_delay": ("float", 0.0, 1.0, "s"),
            "time_constant": ("float", 0.0, 1.0, "s"), "gain": ("float", 0.3, 3.0, ""), "rms": ("float", 0.0, 1.0, "m"),
            "steps": ("int", 1, 10 ** 6, "")}
LAW = ("normal_damping", "tangential_keep", "kick_gain")
REDIRECT = {"chosen": ("str",), **{k: ("float", *SETTLED_RANGES[k], "") for k in LAW},
            "bend": ("float", 0.0, 1.0, ""), "spin_kept": ("float", 0.0, 1.5, ""), "redirects": ("int", 1, 10 ** 6, ""),
            "missed": ("int", 0, 10 ** 6, ""), "skipped": ("int", 0, 10 ** 6, ""),
            "incidence_min": ("float", 0.0, 180.0, "deg"), "incidence_max": ("float", 0.0, 180.0, "deg"),
            "angle_min": ("float", 0.0, 180.0, "deg"), "angle_max": ("float", 0.0, 180.0, "deg"),
            "speed_in_min": ("float", 0.0, 20.0, "m/s"), "speed_in_max": ("float", 0.0, 20.0, "m/s"),
            "settle_time": ("float", 0.0, 10.0, "s"), "bend_deg": ("float", 0.0, 180.0, "deg")}
IMMEDIATE = {**{k: ("float", *PHYSICAL_RANGES[k], "") for k in LAW}, "spin_kept": ("float", 0.0, 1.0, "")}
SCORE = {"name": ("str",), "rms_deg": ("float", 0.0, 180.0, "deg"), "p95_deg": ("float", 0.0, 180.0, "deg"),
         "max_deg": ("float", 0.0, 180.0, "deg"), "speed_rms": ("float", 0.0, 100.0, "")}


def to_dict(cal: Calibration) -> dict:
    """The TOML document of ``cal`` (plain dicts and lists)."""
    m = cal.measured
    measured = {k: getattr(m, k) for k in MEASURED if getattr(m, k) is not None}
    b = cal.ball
    ball = {"acc_slide": b.model.acc_slide, "acc_roll": b.model.acc_roll, "k_switch": b.model.k_switch,
            **{k: getattr(b, k) for k in BALL if k not in ("acc_slide", "acc_roll", "k_switch")}}
    r = cal.redirect
    redirect = {"chosen": r.chosen, **{k: getattr(r.model, k) for k in LAW},
                **{k: getattr(r, k) for k in REDIRECT if k not in LAW and k != "chosen"},
                "immediate": {k: getattr(r.immediate, k) for k in IMMEDIATE},
                "scores": [{k: getattr(s, k) for k in SCORE} for s in r.scores]}
    return {"format": FORMAT, "format_version": FORMAT_VERSION, "measured": measured,
            "vision": {k: getattr(cal.vision, k) for k in VISION}, "ball": ball,
            "kicker": [{"team": k.team, "id": k.robot_id, **{f: getattr(k, f) for f in KICKER if f not in ROBOT}}
                       for k in cal.kicker],
            "redirect": redirect,
            "response": [{"team": x.team, "id": x.robot_id, **{f: getattr(x, f) for f in RESPONSE if f not in ROBOT}}
                         for x in cal.response]}


def save_calibration(cal: Calibration, path) -> Path:
    """Write ``cal`` to ``path`` (TOML) atomically: a temporary file in the same folder, then a rename."""
    path = Path(path)
    text = tomli_w.dumps(to_dict(cal))
    from_dict(tomllib.loads(text), str(path))  # never write a file that would not load
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", dir=path.parent)
    try:
        with os.fdopen(fd, "w", encoding="utf-8") as fh:
            fh.write("# sslcombo calibration (docs/calibration.md). SI units: m, s, m/s, m/s^2; angles in deg.\n")
            fh.write(text)
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def load_calibration(path) -> Calibration:
    """Read and check a calibration file; ``ConfigError`` names the first bad key."""
    path = Path(path)
    try:
        doc = tomllib.loads(path.read_text(encoding="utf-8"))
    except FileNotFoundError as exc:
        raise ConfigError(f"calibration file {path} does not exist") from exc
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as exc:
        raise ConfigError(f"calibration file {path} is not valid TOML: {exc}") from exc
    return from_dict(doc, str(path))


def from_dict(doc: dict, where: str = "calibration") -> Calibration:
    """A ``Calibration`` from a TOML document, every key checked."""
    fmt = doc.get("format")
    if fmt != FORMAT:
        raise ConfigError(f"{where}: format must be {FORMAT!r}, got {fmt!r} (not a calibration file?)")
    ver = doc.get("format_version")
    if ver != FORMAT_VERSION or isinstance(ver, bool):
        raise ConfigError(f"{where}: format_version must be {FORMAT_VERSION} (this sslcombo reads version "
                          f"{FORMAT_VERSION} only), got {ver!r}")
    m = _table(doc, "measured", MEASURED, where)
    vision = VisionFit(**_table(doc, "vision", VISION, where))
    b = _table(doc, "ball", BALL, where)
    model = TwoPhaseBall(name="calibrated", acc_slide=b.pop("acc_slide"), acc_roll=b.pop("acc_roll"),
                         k_switch=b.pop("k_switch"))
    kicker = tuple(KickerFit(t["team"], t["id"], t["gain"], t["offset"], t["rms"], t["kicks"])
                   for t in _array(doc, "kicker", KICKER, where))
    response = tuple(ResponseFit(t["team"], t["id"], t["command_delay"], t["vision_delay"], t["time_constant"],
                                 t["gain"], t["rms"], t["steps"]) for t in _array(doc, "response", RESPONSE, where))
    r = _table(doc, "redirect", REDIRECT, where)
    red = doc["redirect"]
    imm = _table(red, "immediate", IMMEDIATE, where, prefix="redirect.")
    scores = tuple(ModelScore(**s) for s in _array(red, "scores", SCORE, where, prefix="redirect."))
    settled = RedirectModel(*(r.pop(k) for k in LAW), settled=True)
    redirect = RedirectFit(model=settled, immediate=RedirectModel(*(imm[k] for k in LAW), spin_kept=imm["spin_kept"]),
                           scores=scores, **r)
    return Calibration(Measured(**{k: m.get(k) for k in MEASURED}), vision, BallFit(model, **b), kicker, redirect,
                       response)


def _table(doc: dict, name: str, schema: dict, where: str, prefix: str = "") -> dict:
    t = doc.get(name)
    if not isinstance(t, dict):
        raise ConfigError(f"{where}: [{prefix}{name}] must be a table, got {t!r}")
    return _check(t, schema, f"{where}: [{prefix}{name}]")


def _array(doc: dict, name: str, schema: dict, where: str, prefix: str = "") -> list[dict]:
    arr = doc.get(name)
    if not isinstance(arr, list) or not arr or not all(isinstance(t, dict) for t in arr):
        raise ConfigError(f"{where}: [[{prefix}{name}]] must be a non-empty array of tables, got {arr!r}")
    out = [_check(t, schema, f"{where}: [[{prefix}{name}]] #{i + 1}") for i, t in enumerate(arr)]
    if "team" in schema:
        keys = [(t["team"], t["id"]) for t in out]
        dup = sorted({k for k in keys if keys.count(k) > 1})
        if dup:
            raise ConfigError(f"{where}: [[{prefix}{name}]] has robots {dup} more than once; expected each once")
    return out


def _check(t: dict, schema: dict, where: str) -> dict:
    unknown = sorted(set(t) - set(schema) - {"immediate", "scores"})
    if unknown:
        raise ConfigError(f"{where}: unknown keys {unknown}; expected {sorted(schema)}")
    out = {}
    for key, spec in schema.items():
        kind = spec[0]
        if key not in t:
            if kind.endswith("?"):
                out[key] = None
                continue
            raise ConfigError(f"{where}: missing key {key!r} ({_expect(spec)})")
        v = t[key]
        ok = {"str": isinstance(v, str), "bool": isinstance(v, bool), "team": v in TEAMS,
              "int": isinstance(v, int) and not isinstance(v, bool), "int?": isinstance(v, int) and not isinstance(v, bool),
              "float": isinstance(v, (int, float)) and not isinstance(v, bool)}[kind]
        if ok and kind in ("int", "int?", "float"):
            ok = math.isfinite(v) and spec[1] <= v <= spec[2]
        if not ok:
            raise ConfigError(f"{where}: {key} must be {_expect(spec)}, got {v!r}")
        out[key] = float(v) if kind == "float" else v
    return out


def _expect(spec) -> str:
    kind = spec[0]
    if kind == "str":
        return "a string"
    if kind == "bool":
        return "true or false"
    if kind == "team":
        return f"one of {list(TEAMS)}"
    lo, hi, unit = spec[1:]
    what = "an integer" if kind.startswith("int") else "a finite number"
    return f"{what} in [{lo:g}, {hi:g}]{' ' + unit if unit else ''}"
