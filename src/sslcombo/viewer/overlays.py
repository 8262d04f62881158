"""What the server adds to a frame before it goes to the page: overlays computed from the frame.

- ``ball_path``: the two-phase model's predicted path of the ball, cut at the walls.
- ``clean_shapes``: the recording's debug shapes (``sslcombo.debug`` dicts), checked and
  grouped into the page's overlays by their ``layer`` (see ``overlay_of_layer``).
- ``encode_dominant`` and ``boundary_lines``: a dominant-region map as a compact
  one-byte-per-cell grid (base64) that the page shades, and its boundary as smooth polylines.
"""

from __future__ import annotations

import base64
import math
import re

import numpy as np

from ..geometry.field import Field
from ..world.ball_model import TwoPhaseBall

#: debug-shape layer -> page overlay; layers not listed go to "debug"
LAYER_OVERLAYS = {"pass": "passes", "shoot": "passes", "positioning": "passes", "prediction": "prediction",
                  "meeting": "prediction", "ball-path": "prediction", "roles": "roles"}

SHAPE_KINDS = ("line", "point", "path", "circle")
MAX_SHAPES = 400  #: per frame; more are dropped (and counted)
MAX_PATH_POINTS = 1000
_COLOR = re.compile(r"^#[0-9a-fA-F]{3,8}$|^[a-z]{3,20}$")

# one byte per cell of the dominant-region grid
CELL_NONE = 0  #: nobody reaches the cell (or no robots)
CELL_OURS = 1  #: 1..100: blue (our team) wins, strength = (v - 1) / 99 of the margin scale
CELL_THEIRS = 101  #: 101..200: yellow wins, strength = (v - 101) / 99


def overlay_of_layer(layer: str) -> str:
    """The page overlay a debug shape of ``layer`` belongs to."""
    return LAYER_OVERLAYS.get(layer, "debug")


def ball_path(ball: dict | None, model: TwoPhaseBall, field: Field, *, tick: float = 0.25,
              min_speed: float = 0.05, horizon: float = 10.0) -> list[list[float]]:
    """Predicted positions [m] of ``ball`` (a frame's ball dict) every ``tick`` [s], ending where it
    stops, where it reaches the walls, or at ``horizon`` [s]; empty when the ball is slower than
    ``min_speed`` [m/s] or unseen. The two-phase path is straight, so the end is exact.

    The recording does not say whether the ball is still sliding, so the model treats it as
    just kicked (sliding down to ``k_switch`` of its current speed): for a ball already rolling
    the predicted path is too short.
    """
    if not ball:
        return []
    p0 = np.array([ball["x"], ball["y"]], dtype=float)
    vel = np.array([ball.get("vx", 0.0) or 0.0, ball.get("vy", 0.0) or 0.0], dtype=float)
    speed = float(np.hypot(*vel))
    if not (math.isfinite(speed) and speed >= min_speed):
        return []
    direction = vel / speed
    t_end = min(float(model.stop_time(speed)), horizon)
    d_end = float(model.travel(speed, t_end)[0])
    # distance along the path to the walls (the ball is inside them)
    lim = np.array([field.half_length + field.boundary, field.half_width + field.boundary]) - model.radius
    with np.errstate(divide="ignore"):
        to_wall = np.where(direction > 0, (lim - p0) / direction,
                           np.where(direction < 0, (-lim - p0) / direction, np.inf))
    d_end = max(min(d_end, float(np.min(to_wall))), 0.0)
    t = np.arange(0.0, t_end, tick)
    dist = np.asarray(model.travel(speed, t)[0], dtype=float)
    dist = np.append(dist[dist < d_end], d_end)
    return np.round(p0 + dist[:, None] * direction, 4).tolist()


def _num(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v)


def _pt(v) -> bool:
    return isinstance(v, (list, tuple)) and len(v) == 2 and _num(v[0]) and _num(v[1])


def clean_shapes(shapes) -> tuple[list[dict], int]:
    """The well-formed shapes of a frame (with an added ``overlay`` key) and how many were dropped."""
    if not isinstance(shapes, list):
        return [], 0
    out: list[dict] = []
    dropped = 0
    for s in shapes:
        if len(out) >= MAX_SHAPES or not isinstance(s, dict) or s.get("kind") not in SHAPE_KINDS:
            dropped += 1
            continue
        kind = s["kind"]
        ok = ((kind == "line" and _pt(s.get("a")) and _pt(s.get("b")))
              or (kind == "point" and _pt(s.get("p")))
              or (kind == "circle" and _pt(s.get("c")) and _num(s.get("r")) and s["r"] >= 0)
              or (kind == "path" and isinstance(s.get("points"), list)
                  and 0 < len(s["points"]) <= MAX_PATH_POINTS and all(_pt(p) for p in s["points"])))
        if not ok:
            dropped += 1
            continue
        color = s.get("color", "#ffffff")
        layer = s.get("layer", "debug")
        label = s.get("label", "")
        clean = {k: s[k] for k in ("kind", "a", "b", "p", "c", "r", "points") if k in s}
        clean["color"] = color if isinstance(color, str) and _COLOR.match(color) else "#ffffff"
        clean["label"] = label[:80] if isinstance(label, str) else ""
        clean["layer"] = layer[:40] if isinstance(layer, str) else "debug"
        clean["overlay"] = overlay_of_layer(clean["layer"])
        out.append(clean)
    return out, dropped


def encode_dominant(team_won: np.ndarray, margin: np.ndarray, reached: np.ndarray, *,
                    margin_scale: float = 1.0) -> tuple[str, int, int]:
    """Encode a dominant-region map as base64 bytes, one per cell, row 0 at the lowest y.

    ``team_won`` (ny, nx): True where our team (blue) wins; ``margin`` (ny, nx) [s]: how much
    sooner the winner arrives than the best robot of the other team; ``reached``: cells anyone
    reaches. Strength is ``margin / margin_scale`` clipped to [0, 1]. Returns (data, nx, ny).
    """
    team_won = np.asarray(team_won, dtype=bool)
    margin = np.asarray(margin, dtype=float)
    reached = np.asarray(reached, dtype=bool)
    ny, nx = team_won.shape
    strength = np.clip(np.nan_to_num(margin, nan=0.0, posinf=margin_scale) / margin_scale, 0.0, 1.0)
    level = np.rint(strength * 99).astype(np.uint8)
    grid = np.where(team_won, CELL_OURS + level, CELL_THEIRS + level).astype(np.uint8)
    grid[~reached] = CELL_NONE
    return base64.b64encode(grid.tobytes()).decode("ascii"), nx, ny


def boundary_lines(xs: np.ndarray, ys: np.ndarray, signed_margin: np.ndarray, *, decimals: int = 3,
                   max_points: int = 20_000) -> list[list[list[float]]]:
    """Polylines [m] where ``signed_margin`` (ny, nx) [s] (> 0: ours first) crosses zero.

    Marching squares with linear interpolation between cell centres (``contourpy``), so the
    boundary is smooth rather than a staircase of cells. Infinite margins (one team empty)
    have no boundary. At most ``max_points`` points in all.
    """
    import contourpy

    z = np.nan_to_num(np.asarray(signed_margin, dtype=float), nan=0.0, posinf=1e6, neginf=-1e6)
    gen = contourpy.contour_generator(np.asarray(xs, float), np.asarray(ys, float), z,
                                      line_type=contourpy.LineType.Separate)
    out, n = [], 0
    for line in gen.lines(0.0):
        if len(line) < 2 or n + len(line) > max_points:
            continue
        n += len(line)
        out.append(np.round(line, decimals).tolist())
    return out
