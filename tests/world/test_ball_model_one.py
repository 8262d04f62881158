"""The two-phase ball model's float versions for one ball are its vectorised functions bit for bit.

The vectorised functions take the float versions when every argument is a float; the references
below pass 0-d arrays, which take numpy's path."""

import numpy as np

from sslcombo.world.ball_model import TwoPhaseBall, load_ball


def _same(a: float, b) -> bool:
    b = float(b)
    return (a == b and np.signbit(a) == np.signbit(b)) or (np.isnan(a) and np.isnan(b))


def test_one_ball_functions_equal_the_vectorised_ones():
    rng = np.random.default_rng(5)
    specials = [0.0, -0.0, 1e-300, 0.5, 2.0, 6.5]
    for model in (load_ball(), TwoPhaseBall(acc_slide=5.0, acc_roll=0.2, k_switch=0.5)):
        for _ in range(4000):
            v = float(rng.choice(specials)) if rng.random() < 0.2 else float(rng.uniform(-0.5, 7.0))
            sw = None if rng.random() < 0.4 else (float(rng.choice(specials)) if rng.random() < 0.2
                                                  else float(rng.uniform(-0.5, 7.0)))
            A = np.asarray
            sw_a = None if sw is None else A(sw)
            stop = float(model.stop_distance(A(v), sw_a))
            d = float(rng.choice([0.0, -0.1, stop, stop + 0.5, 0.5 * stop])) if rng.random() < 0.3 \
                else float(rng.uniform(-0.2, 1.2 * stop + 0.1))
            assert _same(model.stop_distance(v, sw), model.stop_distance(A(v), sw_a)), (v, sw)
            with np.errstate(all="ignore"):
                assert _same(model.time_to_distance(v, d, sw), model.time_to_distance(A(v), A(d), sw_a)), (v, d, sw)
            assert _same(model.speed_after_distance(v, d, sw), model.speed_after_distance(A(v), A(d), sw_a)), (v, d, sw)
            s_in = float(rng.uniform(-0.5, 7.0)) if rng.random() < 0.8 else float(rng.choice(specials))
            assert _same(model.kick_speed_for(d, s_in), model.kick_speed_for(A(d), A(s_in))), (d, s_in)
            assert type(model.speed_after_distance(v, d, sw)) is np.float64
