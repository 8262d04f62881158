"""Figures of the experiments: scenario arrangements, trial trajectories, and study sweeps (PNG).

Everything is drawn with matplotlib's object API (``Figure``, no pyplot state), in the world
frame of the simulator: metres, blue (our team) attacking the goal at +x.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Arc, Circle, FancyArrowPatch, Polygon, Rectangle

from ..errors import InputError
from ..geometry.field import Field
from ..profiles import load_robot_profile
from ..scenario import Scenario
from .arrangement import geometry

GREEN = "#2e7d32"
BLUE = "#1565c0"
YELLOW = "#f9a825"
BALL = "#ef6c00"
CLASS_COLOURS = {"success": "#ffffff", "missed_redirect": "#ff1744", "body_bounce": "#ff80ab",
                 "intercepted": "#e040fb",
                 "saved": "#40c4ff", "wide": "#ffab40", "timeout": "#9e9e9e", "unclassified": "#000000",
                 "error": "#000000"}


def draw_field(ax, field: Field) -> None:
    """Field lines, walls, goals, centre circle and defence areas of ``field`` on ``ax``."""
    hl, hw, b = field.half_length, field.half_width, field.boundary
    ax.add_patch(Rectangle((-hl - b, -hw - b), 2 * (hl + b), 2 * (hw + b), color=GREEN, zorder=0))
    line = dict(color="white", lw=1.2, zorder=1, fill=False)
    ax.add_patch(Rectangle((-hl, -hw), 2 * hl, 2 * hw, **line))
    ax.plot([0, 0], [-hw, hw], color="white", lw=1.2, zorder=1)
    ax.add_patch(Circle((0, 0), field.center_circle_radius, **line))
    g, d = field.goal_width / 2, field.goal_depth
    for sgn in (1, -1):
        x0 = sgn * hl
        ax.add_patch(Polygon([(x0, -g), (x0 + sgn * d, -g), (x0 + sgn * d, g), (x0, g)], closed=False,
                             fill=False, color="#212121", lw=2.5, zorder=2))
        if field.defense_shape == "rectangle":
            ax.add_patch(Rectangle((x0 - sgn * field.defense_depth if sgn > 0 else x0, -field.defense_width / 2),
                                   field.defense_depth, field.defense_width, **line))
        else:
            r, s = field.defense_radius, field.defense_stretch / 2
            if sgn > 0:
                ax.add_patch(Arc((x0, s), 2 * r, 2 * r, theta1=90, theta2=180, color="white", lw=1.2, zorder=1))
                ax.add_patch(Arc((x0, -s), 2 * r, 2 * r, theta1=180, theta2=270, color="white", lw=1.2, zorder=1))
            else:
                ax.add_patch(Arc((x0, s), 2 * r, 2 * r, theta1=0, theta2=90, color="white", lw=1.2, zorder=1))
                ax.add_patch(Arc((x0, -s), 2 * r, 2 * r, theta1=270, theta2=360, color="white", lw=1.2, zorder=1))
            ax.plot([x0 - sgn * r, x0 - sgn * r], [-s, s], color="white", lw=1.2, zorder=1)
    ax.set_xlim(-hl - b, hl + b)
    ax.set_ylim(-hw - b, hw + b)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")


def _robot(ax, x, y, theta, radius, colour, label=None, kicker=0.08):
    ax.add_patch(Circle((x, y), radius, facecolor=colour, edgecolor="black", lw=0.8, zorder=5))
    ax.plot([x, x + kicker * math.cos(theta)], [y, y + kicker * math.sin(theta)], color="black", lw=1.2, zorder=6)
    if label:
        ax.text(x, y, label, ha="center", va="center", fontsize=9, fontweight="bold", color="white", zorder=7)


def _arrow(ax, p0, p1, colour, style="-", shrink=0.11):
    ax.add_patch(FancyArrowPatch(tuple(p0), tuple(p1), arrowstyle="-|>", mutation_scale=14, color=colour,
                                 lw=1.6, linestyle=style, shrinkA=shrink * 72, shrinkB=shrink * 72, zorder=4))


def _xy(p) -> np.ndarray:
    return np.array([p.x, p.y])


def _shot_target(s: Scenario) -> np.ndarray:
    """The middle of the largest open part of the goal mouth, seen past the goalkeepers."""
    fld = s.field
    g = fld.goal_width / 2
    r = load_robot_profile(s.opponent_profile).radius + 0.0215
    blocked = sorted((o.start.y - r, o.start.y + r) for o in s.opponents if o.kind.endswith("goalie"))
    gaps, lo = [], -g
    for b0, b1 in blocked:
        if b0 > lo:
            gaps.append((lo, min(b0, g)))
        lo = max(lo, b1)
    if lo < g:
        gaps.append((lo, g))
    best = max(gaps, key=lambda iv: iv[1] - iv[0]) if gaps else (-g, g)
    return np.array([fld.half_length, 0.5 * (best[0] + best[1])])


def plot_arrangement(s: Scenario, path: str | Path | None = None, ax=None):
    """Draw ``s``'s start arrangement: robots, ball, pass lines, shot, redirect angle, B's control.

    Returns the Figure (saved as PNG to ``path`` when given).
    """
    fig = None
    if ax is None:
        fig = Figure(figsize=(8.0, 6.0), dpi=110)
        ax = fig.add_subplot()
    fld = s.field
    draw_field(ax, fld)
    prof = load_robot_profile(s.profile)
    a, b, c = (_xy(s.attackers[k]) for k in "ABC")
    goal = fld.their_goal
    _arrow(ax, a, b, "white")
    _arrow(ax, b, c, "white")
    _arrow(ax, c, _shot_target(s), "#ffeb3b", style="--", shrink=0.02)
    g = geometry(s)
    # redirect angle at B
    ang_c = math.degrees(math.atan2(*(c - b)[::-1]))
    ang_a = math.degrees(math.atan2(*(a - b)[::-1]))
    lo, hi = sorted((ang_c, ang_a))
    if hi - lo > 180:
        lo, hi = hi, lo + 360
    ax.add_patch(Arc(tuple(b), 0.5, 0.5, theta1=lo, theta2=hi, color="white", lw=1.0, zorder=3))
    mid = math.radians((lo + hi) / 2)
    ax.text(b[0] + 0.36 * math.cos(mid), b[1] + 0.36 * math.sin(mid), f"{math.degrees(g.redirect_angle):.0f}°",
            color="white", ha="center", va="center", fontsize=9, zorder=8)
    # B's control mode: the line it moves on while the ball comes
    u = (b - a) / max(np.linalg.norm(b - a), 1e-9) if s.b_control == "along-pass-line" else None
    if u is None:
        w = (c - b) / max(np.linalg.norm(c - b), 1e-9)
        u = np.array([-w[1], w[0]])
    side = np.array([-u[1], u[0]])
    if side @ (c - b) > 0 or (s.b_control == "perpendicular" and side @ (a - b) > 0):
        side = -side
    off = b + 0.17 * side if s.b_control == "along-pass-line" else b + 0.17 * (b - c) / max(np.linalg.norm(c - b), 1e-9)
    ax.add_patch(FancyArrowPatch(tuple(off - 0.28 * u), tuple(off + 0.28 * u), arrowstyle="<|-|>", mutation_scale=10,
                                 color="#80deea", lw=1.6, zorder=4))
    ax.text(*(off + 0.12 * (off - b) / np.linalg.norm(off - b)), f"B: {s.b_control}", color="#80deea", fontsize=7,
            ha="center", va="center", zorder=8)
    for k, p in zip("ABC", (a, b, c)):
        th = s.attackers[k].theta
        if th is None:
            tgt = {"A": b, "B": a, "C": goal}[k]
            th = math.atan2(*(tgt - p)[::-1])
        _robot(ax, p[0], p[1], th, prof.radius, BLUE, k, prof.kicker_offset)
    th_a = math.atan2(*(b - a)[::-1])
    ax.add_patch(Circle(tuple(a + (prof.kicker_offset + 0.0215) * np.array([math.cos(th_a), math.sin(th_a)])),
                        0.0215, color=BALL, zorder=7))
    for i, o in enumerate(s.opponents):
        p = _xy(o.start)
        th = o.start.theta if o.start.theta is not None else math.atan2(*(a - p)[::-1])
        _robot(ax, p[0], p[1], th, prof.radius, YELLOW, None, prof.kicker_offset)
        ax.text(p[0], p[1] - 0.17, o.kind, ha="center", va="top", fontsize=7, color="white", zorder=8)
    ax.set_title(f"{s.name}: {g.pass_ab:.2f} m pass to B, {math.degrees(g.redirect_angle):.0f}° redirect, "
                 f"{g.pass_bc:.2f} m to C, B {s.b_control}", fontsize=10)
    if fig is not None and path is not None:
        fig.savefig(path, bbox_inches="tight")
    return fig


def plot_trajectories(recordings: list[dict], classes: list[str], path: str | Path, title: str = "") -> Figure:
    """Ball paths (coloured by the trial's class) and our robots' paths of a few recorded trials."""
    from ..geometry.field import Field

    fig = Figure(figsize=(8.0, 6.0), dpi=110)
    ax = fig.add_subplot()
    if not recordings:
        raise InputError(f"plot_trajectories needs at least one recording, got {len(recordings)}")
    fd = recordings[0]["field"]
    field = Field(**{k: fd[k] for k in Field.__dataclass_fields__ if k in fd})
    draw_field(ax, field)
    seen = set()
    for rec, cls in zip(recordings, classes):
        frames = rec["frames"]
        ball = np.array([[f["ball"]["x"], f["ball"]["y"]] for f in frames if f.get("ball")])
        robots: dict = {}
        for f in frames:
            for r in f["robots"]:
                robots.setdefault((r["team"], r["id"]), []).append((r["x"], r["y"]))
        for (team, _), pts in robots.items():
            pts = np.array(pts)
            ax.plot(pts[:, 0], pts[:, 1], color=BLUE if team == "blue" else YELLOW, lw=0.8, alpha=0.6, zorder=3)
            ax.plot(*pts[-1], "o", ms=4, color=BLUE if team == "blue" else YELLOW, zorder=3)
        if len(ball):
            lab = cls.replace("_", " ") if cls not in seen else None
            seen.add(cls)
            ax.plot(ball[:, 0], ball[:, 1], color=CLASS_COLOURS.get(cls, "black"), lw=1.4, alpha=0.9,
                    zorder=4 if cls == "success" else 4.5, label=lab)  # failures on top
            ax.plot(*ball[0], "o", ms=4, color=BALL, zorder=5)
    leg = ax.legend(loc="lower left", fontsize=8, title="ball path: trial result", title_fontsize=8,
                    facecolor="#1b5e20", labelcolor="white", edgecolor="white")
    leg.get_title().set_color("white")
    ax.set_title(title or "trial trajectories", fontsize=10)
    fig.savefig(path, bbox_inches="tight")
    return fig


def plot_sweep(series: dict[str, list[dict]], xlabel: str, path: str | Path, title: str = "",
               paper: list[tuple[float, float, str]] | None = None) -> Figure:
    """Success rate with 95 % CI against a swept value, one line per series.

    ``series``: label -> points ``{"x", "rate", "ci95"}`` (points with ``rate`` None are drawn
    as infeasible crosses on the axis); ``paper``: (x, rate, label) marks of the paper's figures.
    """
    fig = Figure(figsize=(7.0, 4.5), dpi=110)
    ax = fig.add_subplot()
    for i, (label, pts) in enumerate(series.items()):
        ok = [p for p in pts if p.get("rate") is not None]
        bad = [p for p in pts if p.get("rate") is None]
        if ok:
            x = np.array([p["x"] for p in ok])
            y = np.array([p["rate"] for p in ok]) * 100
            lo = y - np.array([p["ci95"][0] for p in ok]) * 100
            hi = np.array([p["ci95"][1] for p in ok]) * 100 - y
            ax.errorbar(x + (i - (len(series) - 1) / 2) * 0.004 * (x.max() - x.min() + 1e-9), y, yerr=[lo, hi],
                        marker="o", capsize=3, label=label)
        if bad:
            ax.plot([p["x"] for p in bad], [0] * len(bad), "x", color="grey", ms=8,
                    label="infeasible arrangement / no result" if i == 0 else None)
    for x, r, lab in paper or ():
        ax.plot([x], [100 * r], "*", ms=12, color="black", zorder=5)
        ax.annotate(lab, (x, 100 * r), textcoords="offset points", xytext=(6, 4), fontsize=8)
    ax.set_ylim(-3, 103)
    ax.set_xlabel(xlabel)
    ax.set_ylabel("success rate [%] (95 % CI)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title, fontsize=10)
    fig.savefig(path, bbox_inches="tight")
    return fig


def plot_grouped_rates(groups: dict[str, dict[str, dict]], path: str | Path, title: str = "",
                       ylabel: str = "success rate [%] (95 % CI)") -> Figure:
    """Bars of success rates with 95 % CIs: ``groups`` maps a group label to {bar label: measured}.

    ``measured`` is a result entry's ``{"success", "trials", "rate", "ci95"}``; a bar with no
    result (rate None) is left empty.
    """
    fig = Figure(figsize=(8.0, 4.5), dpi=110)
    ax = fig.add_subplot()
    labels = list(groups)
    bars = list(dict.fromkeys(b for g in groups.values() for b in g))
    width = 0.8 / max(len(bars), 1)
    x = np.arange(len(labels))
    for j, b in enumerate(bars):
        ms = [groups[g].get(b) for g in labels]
        y = np.array([100 * m["rate"] if m and m["rate"] is not None else np.nan for m in ms])
        lo = np.array([100 * (m["rate"] - m["ci95"][0]) if m and m["rate"] is not None else 0 for m in ms])
        hi = np.array([100 * (m["ci95"][1] - m["rate"]) if m and m["rate"] is not None else 0 for m in ms])
        ax.bar(x + (j - (len(bars) - 1) / 2) * width, np.nan_to_num(y), width, yerr=[lo, hi], capsize=3, label=b)
    ax.set_xticks(x, labels, fontsize=8)
    ax.set_ylim(0, 100)
    ax.set_ylabel(ylabel)
    ax.grid(axis="y", alpha=0.3)
    ax.legend(fontsize=8)
    ax.set_title(title, fontsize=10)
    fig.savefig(path, bbox_inches="tight")
    return fig
