"""Dominant-region figures as PNG, in the style of Nakanishi et al. (2006) Figs. 2, 4 and 5.

Our team's region is shaded (blue, deeper where our lead is larger), the opponents' is left
light; the thick black curve is the team boundary (margin = 0); the thin grey curves are the
boundaries between each teammate and each opponent (the paper's Fig. 4 "solid curves"); for
robots at rest the exact Apollonius circles are drawn dashed on top, only the arcs that are the
team boundary (``edge_pieces``: where that teammate and that opponent are each their team's
first; they must coincide with the grid boundary under the ``paper`` and ``reachable-disc``
models). Passes are arrows,
green when the ball-aware test finds them safe, red when an opponent can intercept, with the
intercept point marked. ``eq3`` also draws the paper's printed Eq. (3) (dotted red).
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.colors import ListedColormap  # noqa: E402
from matplotlib.patches import Circle, Rectangle  # noqa: E402

from ..errors import InputError  # noqa: E402
from ..world.ball_model import TwoPhaseBall, load_ball  # noqa: E402
from .boundary import apollonius_boundary, paper_eq3  # noqa: E402
from .dominant_region import arrival_grid, dominant_region_map  # noqa: E402
from .passing import pass_is_safe, pass_line_in_region  # noqa: E402
from .scenes import Scene  # noqa: E402

OUR_COLOR = "#1f5fbf"
THEIR_COLOR = "#e8c200"
MARGIN_SCALE = 1.0  #: [s] a lead this large is shaded fully


def _draw_field(ax, field) -> None:
    hl, hw = field.half_length, field.half_width
    kw = dict(color="0.35", lw=1.0, zorder=3)
    ax.add_patch(Rectangle((-hl, -hw), field.length, field.width, fill=False, **kw))
    ax.plot([0, 0], [-hw, hw], **kw)
    ax.add_patch(Circle((0, 0), field.center_circle_radius, fill=False, **kw))
    g = field.goal_width / 2
    for sx in (-1, 1):
        x0 = sx * hl
        ax.plot([x0, x0 + sx * field.goal_depth, x0 + sx * field.goal_depth, x0], [-g, -g, g, g],
                color="0.1", lw=2.0, zorder=3)
        if field.defense_shape == "rectangle":
            ax.add_patch(Rectangle((x0 - sx * field.defense_depth if sx > 0 else x0, -field.defense_width / 2),
                                   field.defense_depth, field.defense_width, fill=False, **kw))
        else:
            r, s = field.defense_radius, field.defense_stretch / 2
            a = np.linspace(0, np.pi / 2, 30)
            top = np.stack([x0 - sx * r * np.cos(a), s + r * np.sin(a)], axis=1)
            bot = np.stack([x0 - sx * r * np.cos(a[::-1]), -s - r * np.sin(a[::-1])], axis=1)
            arc = np.concatenate([bot, top])
            ax.plot(arc[:, 0], arc[:, 1], **kw)


def _draw_robot(ax, pos, vel, radius, color, label) -> None:
    ax.add_patch(Circle(pos, radius, facecolor=color, edgecolor="black", lw=1.0, zorder=6))
    ax.text(pos[0], pos[1], label, ha="center", va="center", fontsize=8, fontweight="bold", zorder=7,
            color="white" if color == OUR_COLOR else "black")
    speed = float(np.hypot(*vel))
    if speed > 1e-9:
        ax.annotate("", xy=pos + vel * 0.6, xytext=pos, zorder=7,
                    arrowprops=dict(arrowstyle="->", color="black", lw=1.2))


def draw_dominant_region(scene: Scene, *, model: str = "paper", resolution: float = 0.02,
                         pass_model: str = "bang-bang", ball_model: TwoPhaseBall | None = None,
                         ax=None) -> tuple[plt.Figure, dict]:
    """Draw ``scene``; returns the figure and a summary (our share, each pass's verdicts)."""
    ball_model = ball_model or load_ball()
    field = scene.field
    dmap = dominant_region_map(field, scene.ours, scene.theirs, resolution, model, area="walls")
    if ax is None:
        aspect = (field.width + 2 * field.boundary) / (field.length + 2 * field.boundary)
        fig, ax = plt.subplots(figsize=(10, 10 * aspect + 0.9), dpi=100)
    else:
        fig = ax.figure
    # team shading: ours blue (deeper with the lead), theirs a light yellow wash
    lead = np.clip(np.abs(dmap.margin) / MARGIN_SCALE, 0, 1)
    lead = np.where(np.isfinite(lead), lead, 1.0)
    shade = np.where(dmap.ours, 0.35 + 0.65 * lead, -(0.15 + 0.2 * lead))
    cmap = ListedColormap(np.concatenate([
        np.linspace([1.0, 0.93, 0.55], [1.0, 0.99, 0.93], 64),  # theirs: light yellow -> white
        np.linspace([0.85, 0.91, 1.0], [0.45, 0.62, 0.95], 64),  # ours: light -> mid blue
    ]))
    ax.imshow(shade, origin="lower", extent=dmap.extent, cmap=cmap, vmin=-0.35, vmax=1.0,
              interpolation="nearest", zorder=0)
    X, Y = np.meshgrid(dmap.xs, dmap.ys)
    # per-pair boundaries (teammate i vs opponent j), thin grey
    times_o = [arrival_grid(r, dmap.xs, dmap.ys, model) for r in scene.ours]
    times_t = [arrival_grid(r, dmap.xs, dmap.ys, model) for r in scene.theirs]
    for to in times_o:
        for tt in times_t:
            d = to - tt
            if d.min() < 0 < d.max():
                ax.contour(X, Y, d, levels=[0.0], colors="0.45", linewidths=0.8, zorder=2)
    # the team boundary
    finite = np.isfinite(dmap.margin)
    if finite.all() and dmap.margin.min() < 0 < dmap.margin.max():
        ax.contour(X, Y, dmap.margin, levels=[0.0], colors="black", linewidths=2.0, zorder=4)
    # exact zero-velocity boundaries
    at_rest = all(float(np.hypot(*r.vel)) == 0 for r in scene.ours + scene.theirs)
    if model in ("paper", "reachable-disc"):
        labelled = False
        for i, ro in enumerate(scene.ours):
            for j, rt in enumerate(scene.theirs):
                b = apollonius_boundary(ro.pos, ro.acc, rt.pos, rt.acc)
                for piece in edge_pieces(b, scene.ours, scene.theirs, i, j, model, dmap.extent):
                    ax.plot(piece[:, 0], piece[:, 1], ls="--", lw=1.2, color="#c03030" if not at_rest else "#f08c00",
                            zorder=5, label=None if labelled else ("exact boundary (Apollonius circle)" if at_rest
                                                                   else "exact boundary if all stood still"))
                    labelled = True
    if scene.name == "eq3":
        p1, a1, p2, a2 = scene.ours[0].pos, scene.ours[0].acc, scene.theirs[0].pos, scene.theirs[0].acc
        e = paper_eq3(X, Y, p1, a1, p2, a2)
        if e.min() < 0 < e.max():
            ax.contour(X, Y, e, levels=[0.0], colors="#d02020", linestyles=":", linewidths=2.0, zorder=5)
        ax.plot([], [], ls=":", color="#d02020", lw=2.0, label="paper's Eq. (3) as printed")
    _draw_field(ax, field)
    # passes
    offset = scene.kicker_offset + ball_model.radius
    reach = scene.robot_radius + ball_model.radius
    summary = {"scene": scene.name, "model": model, "our_share": dmap.our_share(), "passes": []}
    groups: dict[tuple[int, int], list] = {}
    for spec in scene.passes:
        groups.setdefault((min(spec.src, spec.dst), max(spec.src, spec.dst)), []).append(spec)
    for spec in scene.passes:
        s, t = scene.segment(spec, offset)
        geo = pass_line_in_region(s, t, scene.ours, scene.theirs, model=model)
        chk = pass_is_safe(ball_model, s, t, spec.speed, scene.theirs, model=pass_model, reach=reach)
        color = "#1a9a30" if chk.safe else "#d02020"
        # passes along the same line are drawn side by side
        group = groups[(min(spec.src, spec.dst), max(spec.src, spec.dst))]
        q = group.index(spec) - (len(group) - 1) / 2
        u = (t - s) / np.hypot(*(t - s))
        nrm = np.array([-u[1], u[0]])
        shift = nrm * 0.06 * q
        ax.annotate("", xy=t + shift, xytext=s + shift, zorder=8,
                    arrowprops=dict(arrowstyle="-|>", color=color, lw=2.0, shrinkA=0, shrinkB=0))
        name = f"{scene.our_labels[spec.src]}->{scene.our_labels[spec.dst]}"
        side = 1.0 if q >= 0 else -1.0
        lab = 0.5 * (s + t) + shift + nrm * side * 0.06
        verdict = "safe" if chk.safe else "intercepted"
        ax.text(lab[0], lab[1], f"{name} {spec.speed:g} m/s: {verdict} ({chk.margin:+.2f} s)", fontsize=7.5,
                color=color, zorder=9, rotation=np.degrees(np.arctan2(u[1], u[0])) if abs(u[0]) > 1e-9 else 90,
                rotation_mode="anchor", ha="center", va="bottom" if side > 0 else "top", transform_rotates_text=True,
                bbox=dict(boxstyle="round,pad=0.15", fc="white", ec="none", alpha=0.75))
        if not chk.safe and chk.opponent is not None:
            ax.plot(*(chk.intercept_point + shift), marker="x", color=color, ms=9, mew=2.5, zorder=9)
        summary["passes"].append({"pass": name, "speed": spec.speed, "in_region": geo.inside,
                                  "region_margin": geo.margin, "safe": chk.safe, "margin": chk.margin,
                                  "opponent": None if chk.opponent is None else scene.their_labels[chk.opponent]})
    for r, lab in zip(scene.ours, scene.our_labels):
        _draw_robot(ax, r.pos, r.vel, scene.robot_radius, OUR_COLOR, lab)
    for r, lab in zip(scene.theirs, scene.their_labels):
        _draw_robot(ax, r.pos, r.vel, scene.robot_radius, THEIR_COLOR, lab)
    ball = scene.ball_position(offset)
    if ball is not None:
        ax.add_patch(Circle(ball, max(ball_model.radius, 0.03), facecolor="#ff7f0e", edgecolor="black",
                            lw=0.6, zorder=10))
    x0, x1, y0, y1 = dmap.extent
    ax.set_xlim(x0, x1)
    ax.set_ylim(y0, y1)
    ax.set_aspect("equal")
    ax.set_xlabel("x [m]")
    ax.set_ylabel("y [m]")
    rated = f"; passes rated by the ball-aware test ({pass_model})" if scene.passes else ""
    ax.set_title(f"{scene.title}\nmodel {model}, cells {dmap.cell[0] * 100:.1f} cm; shaded: our region "
                 f"({100 * dmap.our_share():.0f} %){rated}", fontsize=9)
    if ax.get_legend_handles_labels()[0]:
        ax.legend(loc="lower left", fontsize=7.5, framealpha=0.85)
    fig.tight_layout()
    return fig, summary


def edge_pieces(curve, ours, theirs, i: int, j: int, model: str, extent, n: int = 1440) -> list[np.ndarray]:
    """The pieces of the boundary ``curve`` between ``ours[i]`` and ``theirs[j]`` that are the team
    boundary: where ``ours[i]`` is the first of ours and ``theirs[j]`` the first of theirs (every
    robot at rest, as the curve assumes), inside ``extent`` (x0, x1, y0, y1) [m]. Each piece is
    an (m, 2) array [m]; a pair whose circle another robot cuts off gives arcs, or nothing."""
    from dataclasses import replace

    from .arrival import arrival_times

    x0, x1, y0, y1 = extent
    pts = curve.points(n, half_length=2 * max(x1 - x0, y1 - y0))
    still = [[arrival_times(replace(r, vel=np.zeros(2)), pts, model) for r in team] for team in (ours, theirs)]
    t_o, t_t = np.stack(still[0]), np.stack(still[1])
    first = (t_o[i] <= t_o.min(axis=0) * (1 + 1e-9)) & (t_t[j] <= t_t.min(axis=0) * (1 + 1e-9))
    keep = first & (pts[:, 0] >= x0) & (pts[:, 0] <= x1) & (pts[:, 1] >= y0) & (pts[:, 1] <= y1)
    edges = np.flatnonzero(np.diff(np.concatenate([[0], keep.astype(np.int8), [0]])))
    return [pts[a:b] for a, b in zip(edges[::2], edges[1::2]) if b - a >= 2]


def save_dominant_region(scene: Scene, out: str | Path, *, dpi: int = 130, **kwargs) -> dict:
    """Draw ``scene`` (see ``draw_dominant_region``) and write it as PNG to ``out``; returns the summary."""
    out = Path(out)
    if out.suffix.lower() != ".png":
        raise InputError(f"the figure is written as PNG; give a path ending in .png, got {str(out)!r}")
    out.parent.mkdir(parents=True, exist_ok=True)
    fig, summary = draw_dominant_region(scene, **kwargs)
    fig.savefig(out, dpi=dpi)
    plt.close(fig)
    summary["path"] = str(out)
    return summary
