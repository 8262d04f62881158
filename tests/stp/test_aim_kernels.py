"""The compiled redirect-aim search (``aim_kernels``) finds the root the numpy/Python search found."""

import math

import numpy as np
import pytest

from sslcombo.kick_model import RedirectModel
from sslcombo.stp.skills.aim import aim_for_kick


def _illinois(fn, a, b, fa, fb, tol=1e-12):
    side = 0
    for _ in range(100):
        if fb == fa:
            break
        x = b - fb * (b - a) / (fb - fa)
        fx = fn(x)
        if abs(fx) < tol or abs(b - a) < tol:
            return x
        if (fx < 0) == (fb < 0):
            b, fb = x, fx
            if side == -1:
                fa *= 0.5
            side = -1
        else:
            a, fa = x, fx
            if side == 1:
                fb *= 0.5
            side = 1
    return 0.5 * (a + b)


def _heading_numpy(model, v, d, kick, vc):
    """The search of ``aim_for_kick`` before issue 17 (numpy grid, Python Illinois); None: no root."""
    k, c = model.tangential_keep, model.normal_damping + model.tangential_keep

    def need(s):
        wx, wy = s * d[0] - vc[0] - k * v[0], s * d[1] - vc[1] - k * v[1]
        w = math.hypot(wx, wy)
        if w < 1e-12:
            return math.atan2(d[1], d[0]), 0.0, 0.0
        vn = (v[0] * wx + v[1] * wy) / w
        return math.atan2(wy, wx), (w + c * vn) / model.kick_gain, vn

    hi = 2.0 * (model.kick_gain * kick + abs(c) * math.hypot(v[0], v[1]) + math.hypot(vc[0], vc[1])) + 1.0
    grid = np.linspace(0.0, hi, 65)
    wx, wy = grid * d[0] - vc[0] - k * v[0], grid * d[1] - vc[1] - k * v[1]
    w = np.maximum(np.hypot(wx, wy), 1e-12)
    f = (w + c * (v[0] * wx + v[1] * wy) / w) / model.kick_gain - kick
    base, best = math.atan2(d[1], d[0]), None
    for i in np.nonzero((f[:-1] < 0) != (f[1:] < 0))[0]:
        root = _illinois(lambda x: need(x)[1] - kick, float(grid[i]), float(grid[i + 1]), float(f[i]), float(f[i + 1]))
        heading, _, vn = need(root)
        key = (vn < 0.0, -abs(math.remainder(heading - base, 2.0 * math.pi)))
        if best is None or key > best[0]:
            best = (key, heading)
    return None if best is None else best[1]


@pytest.mark.parametrize("model", [RedirectModel(), RedirectModel(normal_damping=0.3, tangential_keep=0.7, kick_gain=0.9)])
def test_kernel_finds_the_numpy_root(model):
    rng = np.random.default_rng(2)
    for _ in range(1500):
        vb = rng.normal(0, 2.5, 2)
        vc = rng.normal(0, 0.5, 2) if rng.random() < 0.7 else np.zeros(2)
        a = rng.uniform(-np.pi, np.pi)
        d = np.array([math.cos(a), math.sin(a)])
        kick = float(rng.uniform(0.5, 6.5))
        ref = _heading_numpy(model, vb - vc, d, kick, vc)
        if ref is None:
            continue
        got = aim_for_kick(model, vb, d, kick, vc)
        assert abs(math.remainder(got.heading - ref, 2 * math.pi)) < 1e-9, (vb, vc, d, kick)
