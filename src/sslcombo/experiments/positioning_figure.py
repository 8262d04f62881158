"""Where the triangle and the search put B and C, over the success model's heat map.

``choices`` plays one random situation (``situations_positioning``) as the AI sees it before
the attack, robots at rest: today's rules (``positioning = "triangle"``: C's open spot, B's
triangle vertex, the scenario's kick speeds) and the real-time search (``positioning =
"search"``, ``frames`` frames warm-started with the robots standing still), both rated by the
success model. ``draw_positioning`` draws two heat maps of the model's P(success) of the 1-2-3
shoot: over B's spot with C on the searched spot, and over C's spot with B on the searched spot
(the searched kick speeds), with both choices marked.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..atomic import save_figure
from ..geometry.field import load_field
from ..profiles import load_robot_profile
from ..stp import evaluation as ev
from ..stp.params import PlayParams
from ..stp.positioning_search import PositioningSearch
from ..stp.success_features import Scene, features_123
from ..stp.success_model import load_success_model
from ..world.ball_model import load_ball
from ..world.state import BallState, RobotState, WorldState
from .figures import draw_field
from .situations_positioning import Situation, SituationSpec

GRID = 0.05  #: [m] heat map cell


def static_world(field, ball_pos, ours, theirs, t: float = 0.0) -> WorldState:
    """A world state with everything at rest: ours (ids 0.. = A, B, C) and theirs at the positions given."""
    def rs(i, p, mine):
        return RobotState(i, mine, np.asarray(p, dtype=float), 0.0, np.zeros(2))
    return WorldState(t, field, BallState(np.asarray(ball_pos, dtype=float), np.zeros(2), True, t),
                      tuple(rs(i, p, True) for i, p in enumerate(ours)),
                      tuple(rs(i, p, False) for i, p in enumerate(theirs)))


def choices(sit: Situation, spec: SituationSpec = SituationSpec(), *, frames: int = 30, seed: int = 0,
            model=None) -> dict:
    """The triangle's and the search's spots in ``sit`` and the model's P(success) of each."""
    fld = load_field(spec.field)
    prof = load_robot_profile(spec.profile).limited(spec.speed_limit)
    ball = load_ball()
    model = model or load_success_model()
    params = PlayParams(pass_speed=float(np.mean(spec.pass_speeds)), redirect_speed=float(np.mean(spec.redirect_speeds)),
                        shot_speed=spec.shot_speed)
    a, b, c = (np.asarray(p, dtype=float) for p in (sit.a, sit.b, sit.c))
    opp = np.asarray([sit.keeper, *sit.field_opponents], dtype=float)
    world = static_world(fld, a, [a, b, c], opp)
    scene = Scene(fld, opp, ball, prof, prof, params.shot_speed)
    out = {"a": a, "b0": b, "c0": c, "opponents": opp, "field": fld, "scene": scene, "model": model}
    spot = ev.open_space_for_shot(world, 2, a, prof, ball, params)
    if spot is not None:
        vertex = ev.triangle_vertex(world, 1, a, spot.pos, 2, prof, ball, params, require_safe=False)
        if vertex is not None:
            f = features_123(scene, a, vertex.pos, spot.pos, params.pass_speed, params.redirect_speed)
            out["triangle"] = {"b": vertex.pos, "c": spot.pos, "pass_speed": params.pass_speed,
                               "redirect_speed": params.redirect_speed, "p": float(model.predict("123", f)[0])}
    search = PositioningSearch(model, params, np.random.default_rng(seed))
    found = {}
    for _ in range(frames):
        found = search.step(fld, a, b, c, np.vstack([a[None], opp]), opp, prof, ball, plays=("123",))
    ch = found.get("123")
    if ch is not None:
        out["search"] = {"b": ch.b, "c": ch.c, "pass_speed": ch.pass_speed, "redirect_speed": ch.redirect_speed,
                         "p": ch.p}
    return out


def _heat(ax, fld, xs, ys, p, title):
    im = ax.imshow(p, origin="lower", extent=(xs[0] - GRID / 2, xs[-1] + GRID / 2, ys[0] - GRID / 2, ys[-1] + GRID / 2),
                   cmap="magma", vmin=0.0, vmax=1.0, alpha=0.85, zorder=1.5, interpolation="nearest")
    ax.set_title(title, fontsize=9)
    return im


def draw_positioning(ch: dict, path: str | Path, title: str) -> dict:
    """Two heat maps (over B, over C) with the triangle's and the search's spots; returns a summary."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fld, scene, model, a = ch["field"], ch["scene"], ch["model"], ch["a"]
    s = ch.get("search")
    xs = np.arange(-fld.half_length + GRID / 2, fld.half_length, GRID)
    ys = np.arange(-fld.half_width + GRID / 2, fld.half_width, GRID)
    gx, gy = np.meshgrid(xs, ys)
    pts = np.stack([gx.ravel(), gy.ravel()], axis=1)
    fig, axes = plt.subplots(1, 2, figsize=(13, 4.6))
    panels = []
    if s is not None:
        p_b = model.predict("123", features_123(scene, a, pts, s["c"], s["pass_speed"], s["redirect_speed"]))
        p_c = model.predict("123", features_123(scene, a, s["b"], pts, s["pass_speed"], s["redirect_speed"]))
        panels = [(p_b, "over B's spot (C on the searched spot)"), (p_c, "over C's spot (B on the searched spot)")]
    im = None
    for ax, (p, what) in zip(axes, panels):
        draw_field(ax, fld)
        im = _heat(ax, fld, xs, ys, p.reshape(gx.shape), f"model P(1-2-3 success) {what},\n"
                   f"kicks {s['pass_speed']:.1f} / {s['redirect_speed']:.1f} m/s")
        for o in ch["opponents"]:
            ax.add_patch(plt.Circle(o, 0.09, color="#ffd600", ec="black", zorder=5))
        ax.add_patch(plt.Circle(a, 0.09, color="#1565c0", ec="black", zorder=5))
        ax.text(a[0], a[1], "A", ha="center", va="center", color="white", fontsize=7, zorder=6)
        for key, col, mk in (("triangle", "#00e676", "s"), ("search", "#40c4ff", "o")):
            c = ch.get(key)
            if c is None:
                continue
            ax.plot([a[0], c["b"][0], c["c"][0]], [a[1], c["b"][1], c["c"][1]], color=col, lw=1.5, zorder=6,
                    label=f"{key}: P={c['p']:.2f}")
            ax.plot(*c["b"], mk, color=col, ms=9, mec="black", zorder=7)
            ax.plot(*c["c"], mk, color=col, ms=9, mec="black", zorder=7)
            ax.annotate("B", c["b"], textcoords="offset points", xytext=(6, 6), color=col, fontsize=8, zorder=8)
            ax.annotate("C", c["c"], textcoords="offset points", xytext=(6, 6), color=col, fontsize=8, zorder=8)
        for p0, lbl in ((ch["b0"], "B start"), (ch["c0"], "C start")):
            ax.plot(*p0, "x", color="white", ms=7, zorder=7)
            ax.annotate(lbl, p0, textcoords="offset points", xytext=(5, -10), color="white", fontsize=7, zorder=8)
        ax.legend(loc="lower left", fontsize=8)
    if im is not None:
        fig.colorbar(im, ax=list(axes), shrink=0.8, label="P(success)")
    fig.suptitle(title, fontsize=10)
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return {"path": str(path), **{k: {kk: (v.tolist() if isinstance(v, np.ndarray) else v) for kk, v in ch[k].items()}
                                  for k in ("triangle", "search") if k in ch}}
