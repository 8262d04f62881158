"""kick_model's additions for calibrated models: the default law is unchanged, bit for bit."""

import numpy as np
import pytest

from sslcombo.errors import ConfigError
from sslcombo.kick_model import RedirectModel


def test_default_model_is_the_old_law_bit_for_bit():
    rng = np.random.default_rng(3)
    m = RedirectModel()
    for _ in range(200):
        kick = float(rng.uniform(0, 6))
        n = rng.normal(size=2)
        v = rng.normal(size=2) * 2
        nn = n / np.linalg.norm(n)
        vn = float(v @ nn) * nn
        old = kick * nn - 0.2 * vn + 0.9 * (v - vn)
        assert np.array_equal(m.outgoing(kick, n, v), old)


def test_settled_models_may_leave_the_physical_range():
    m = RedirectModel(-0.3, 1.2, 0.95, settled=True)
    out = m.outgoing(3.0, (1.0, 0.0), (-1.0, 1.0))
    assert np.allclose(out, [0.95 * 3.0 - 0.3, 1.2])  # kick, minus (-0.3) times v_n = (-1, 0), plus 1.2 v_t
    phi = m.heading_for(3.0, (-1.0, 1.0), (0.0, 1.0))
    assert phi is not None
    got = m.outgoing(3.0, (np.cos(phi), np.sin(phi)), (-1.0, 1.0))
    assert abs(np.arctan2(got[0], got[1])) < 1e-6
    with pytest.raises(ConfigError, match=r"redirect model normal_damping must be in \[0, 1\], got -0.3"):
        RedirectModel(-0.3, 0.9)
    with pytest.raises(ConfigError, match=r"settled redirect model tangential_keep must be in \[0, 2.5\], got 3"):
        RedirectModel(0.2, 3, settled=True)
    with pytest.raises(ConfigError, match="settled must be a bool"):
        RedirectModel(settled=1)
