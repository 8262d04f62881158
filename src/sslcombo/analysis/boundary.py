"""The exact dominant-region boundary of two robots starting at rest (an Apollonius circle).

From rest, every model of ``sslcombo.analysis.arrival`` without a speed cap gives
``t_i = sqrt(2 L_i / a_i)``, so robot 1 is first where ``L1 / a1 < L2 / a2``. The boundary
``t1 = t2`` is ``a2^2 |x - p1|^2 = a1^2 |x - p2|^2``:

* ``a1 != a2``: the circle with centre ``(a2^2 p1 - a1^2 p2) / (a2^2 - a1^2)`` and radius
  ``a1 a2 |p1 - p2| / |a2^2 - a1^2|``; it encloses the slower robot, whose region is its inside;
* ``a1 == a2``: the perpendicular bisector of ``p1 p2``.

Nakanishi et al. (2006) print this boundary as their Eq. (3),
``(a2^2 - a1^2)(x^2 + y^2) + 2(x2 - x1) x + 2(y2 - y1) y + x1^2 + y1^2 - x2^2 - y2^2 = 0``,
which keeps the weighted quadratic terms but takes the linear and constant terms of the
*unweighted* bisector; it is dimensionally inconsistent (m^4/s^4 next to m^2) and wrong
whenever ``a1 != a2``. ``paper_eq3`` evaluates the printed form so that the docs can show it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from .arrival import finite_vec2, positive_limit


@dataclass(frozen=True, slots=True)
class ApolloniusBoundary:
    """The boundary between robot 1 and robot 2 (both at rest). SI units."""

    kind: str  #: "circle" or "line"
    center: np.ndarray | None  #: [m] (2,) circle centre (None for a line)
    radius: float  #: [m] circle radius (inf for a line)
    point: np.ndarray  #: [m] (2,) a point on the boundary (the one on the segment p1 p2)
    normal: np.ndarray  #: (2,) unit vector from p1 towards p2
    inside: int  #: circle: the robot (1 or 2) whose region is the inside; line: 0
    p1: np.ndarray  #: [m] (2,)
    p2: np.ndarray  #: [m] (2,)
    a1: float  #: [m/s^2]
    a2: float  #: [m/s^2]

    def side(self, x) -> np.ndarray:
        """+1 where robot 1 is first, -1 where robot 2 is, 0 on the boundary, for x (..., 2) [m]."""
        x = np.asarray(x, dtype=float)
        f = self.a2 ** 2 * np.sum((x - self.p1) ** 2, axis=-1) - self.a1 ** 2 * np.sum((x - self.p2) ** 2, axis=-1)
        return -np.sign(f)

    def distance(self, x) -> np.ndarray:
        """[m] Euclidean distance of each point x (..., 2) from the boundary curve."""
        x = np.asarray(x, dtype=float)
        if self.kind == "line":
            return np.abs(np.sum((x - self.point) * self.normal, axis=-1))
        return np.abs(np.hypot(x[..., 0] - self.center[0], x[..., 1] - self.center[1]) - self.radius)

    def points(self, n: int = 200, half_length: float = 10.0) -> np.ndarray:
        """(n, 2) [m] points along the curve (a closed circle, or a segment of the line)."""
        if self.kind == "circle":
            a = np.linspace(0.0, 2.0 * np.pi, n)
            return self.center + self.radius * np.stack([np.cos(a), np.sin(a)], axis=-1)
        tangent = np.array([-self.normal[1], self.normal[0]])
        s = np.linspace(-half_length, half_length, n)
        return self.point + s[:, None] * tangent


def apollonius_boundary(p1, a1, p2, a2, rtol: float = 1e-12) -> ApolloniusBoundary:
    """The exact boundary between robots at ``p1``, ``p2`` [m] at rest with accelerations ``a1``, ``a2``.

    ``|a1 - a2| <= rtol * max(a1, a2)`` is treated as equal (the perpendicular bisector).
    """
    p1 = finite_vec2("p1", p1)
    p2 = finite_vec2("p2", p2)
    a1 = positive_limit("a1", a1)
    a2 = positive_limit("a2", a2)
    d = p2 - p1
    dist = float(np.hypot(d[0], d[1]))
    if dist == 0:
        raise InputError(f"the two robots stand on the same point {p1.tolist()}; there is no boundary")
    normal = d / dist
    # the boundary point on the segment: L1 / a1 = L2 / a2 with L1 + L2 = dist
    point = p1 + normal * dist * a1 / (a1 + a2)
    if abs(a1 - a2) <= rtol * max(a1, a2):
        return ApolloniusBoundary("line", None, float("inf"), point, normal, 0, p1, p2, a1, a2)
    w1, w2 = a2 * a2, a1 * a1
    center = (w1 * p1 - w2 * p2) / (w1 - w2)
    radius = a1 * a2 * dist / abs(w1 - w2)
    inside = 2 if a2 < a1 else 1  # the slower robot's region is the disc
    return ApolloniusBoundary("circle", center, float(radius), point, normal, inside, p1, p2, a1, a2)


def paper_eq3(x, y, p1, a1, p2, a2):
    """The left-hand side of Nakanishi et al. (2006) Eq. (3) as printed (it is wrong; see module doc)."""
    x1, y1 = p1
    x2, y2 = p2
    k = a2 ** 2 - a1 ** 2
    return k * x * x + k * y * y + 2 * (x2 - x1) * x + 2 * (y2 - y1) * y + x1 ** 2 + y1 ** 2 - x2 ** 2 - y2 ** 2


def corrected_eq3(x, y, p1, a1, p2, a2):
    """The corrected Eq. (3): ``a2^2 |x - p1|^2 - a1^2 |x - p2|^2`` expanded (zero on the boundary)."""
    x1, y1 = p1
    x2, y2 = p2
    w1, w2 = a2 ** 2, a1 ** 2
    return ((w1 - w2) * (x * x + y * y) - 2 * (w1 * x1 - w2 * x2) * x - 2 * (w1 * y1 - w2 * y2) * y
            + w1 * (x1 ** 2 + y1 ** 2) - w2 * (x2 ** 2 + y2 ** 2))
