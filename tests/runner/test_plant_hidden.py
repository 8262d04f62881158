"""The plant is hidden from the AI: no AI or world-model object is built from, or holds, a value of
the simulator's config or of the plant it runs on (issue 12).

The check walks every object reachable from our team's AI, both world models and the opponents'
AI (attributes, slots, containers, numpy arrays) and looks for (a) any object of the simulator's
side (the engine, its config, the plant and its parts) and (b) any of the plant's drawn numbers.
Drawn numbers are 53-bit uniforms: an AI object holding an equal float got it from the plant.
The walk must also find the nominal figures the AI does hold, so it cannot pass by seeing nothing.
"""

import numpy as np
import pytest

from sslcombo.kick_model import RedirectModel
from sslcombo.runner.episode import build, run_episode
from sslcombo.scenario import load_scenario
from sslcombo.sim.plant import plant_seed
from sslcombo.world.ball_model import load_ball


def walk(root, limit: int = 200_000):
    """Every object reachable from ``root`` (ids deduplicated), and every float in it."""
    seen: set[int] = set()
    objects, floats = [], []
    stack = [root]
    while stack and len(seen) < limit:
        o = stack.pop()
        if id(o) in seen or o is None or isinstance(o, (str, bytes, bool, int, type)) or callable(o) and not hasattr(o, "__dict__"):
            continue
        seen.add(id(o))
        if isinstance(o, float):
            floats.append(o)
            continue
        if isinstance(o, np.generic):
            floats.append(float(o))
            continue
        objects.append(o)
        if isinstance(o, np.ndarray):
            if o.dtype.kind == "f" and o.size < 100_000:
                floats.extend(o.ravel().tolist())
            elif o.dtype == object:
                stack.extend(o.ravel().tolist())
            continue
        if isinstance(o, dict):
            stack.extend(o.keys())
            stack.extend(o.values())
            continue
        if isinstance(o, (list, tuple, set, frozenset)) or type(o).__name__ == "deque":
            stack.extend(o)
            continue
        d = getattr(o, "__dict__", None)
        if d is not None:
            stack.extend(d.values())
        for cls in type(o).__mro__:
            for name in getattr(cls, "__slots__", ()):
                try:
                    stack.append(getattr(o, name))
                except AttributeError:
                    pass
    return objects, floats


def plant_numbers(plant) -> set[float]:
    d = plant.to_dict()
    nums = {*d["ball"].values(), d["redirect"]["normal_damping"], d["redirect"]["tangential_keep"],
            *d["vision"].values()}
    for r in d["robots"].values():
        nums.update(r.values())
    return {float(v) for v in nums if isinstance(v, float)}


@pytest.fixture(scope="module")
def setup():
    s = load_scenario("experiment-3").with_(plant="varied")
    return build(s, 11, plant_seed(s.seed, 3))


def test_no_ai_object_is_or_holds_a_part_of_the_simulator(setup):
    sim = setup.sim
    forbidden = {id(x): name for name, x in [("engine", sim), ("config", sim.config), ("plant", setup.plant),
                                             ("plant ball", setup.plant.ball), ("plant redirect", setup.plant.redirect),
                                             ("plant vision", setup.plant.vision), ("sim ball", sim.config.ball),
                                             ("sim redirect", sim.config.redirect), ("sim vision", sim.config.vision)]}
    forbidden.update({id(p): f"plant robot {k}" for k, p in setup.plant.robots})
    forbidden.update({id(sp): "sim robot spec" for sp in sim.specs})
    for label, root in (("team", setup.team), ("blue world model", setup.blue_wm),
                        ("yellow world model", setup.yellow_wm), ("opponents", setup.opponents)):
        objects, _ = walk(root)
        hits = [forbidden[id(o)] for o in objects if id(o) in forbidden]
        assert not hits, f"{label} holds {hits}"
        assert not any(type(o).__module__.startswith("sslcombo.sim") for o in objects), label


def test_no_ai_object_holds_a_drawn_plant_value(setup):
    drawn = plant_numbers(setup.plant)
    nominal = {3.6, 0.35, 0.69, 0.2, 0.9, 0.035, 0.01, 0.05}
    assert len(drawn - nominal) >= 10, "the varied plant should differ from nominal in many numbers"
    for label, root in (("team", setup.team), ("blue world model", setup.blue_wm), ("opponents", setup.opponents)):
        _, floats = walk(root)
        leaked = sorted(set(floats) & (drawn - nominal))
        assert not leaked, f"{label} holds plant values {leaked}"
    # the walk does reach the AI's models: it finds the nominal figures the AI believes in
    _, floats = walk(setup.team)
    assert {3.6, 0.35, 0.69, 0.2, 0.9} <= set(floats)
    _, wm_floats = walk(setup.blue_wm)
    assert 0.05 in set(wm_floats)  # the nominal drive lag of its response model


def test_the_simulator_does_run_on_the_plant(setup):
    cfg = setup.sim.config
    p = setup.plant
    assert cfg.ball is p.ball and cfg.redirect is p.redirect and cfg.vision is p.vision
    assert [s.profile for s in setup.sim.specs] == [prof for _, prof in p.robots]


def test_the_exact_plant_is_the_nominal_models_and_episodes_record_their_plant():
    s = load_scenario("experiment-3")
    res = run_episode(s.with_(timeout=0.5), 5)
    assert res.metrics["plant"]["profile"] == "exact" and res.metrics["plant"]["seed"] is None
    ex = build(s, 5)
    assert ex.sim.config.ball == load_ball() and ex.sim.config.redirect == RedirectModel()
    varied = run_episode(s.with_(plant="varied", timeout=0.5), 5, plant_seed=99)
    assert varied.metrics["plant"]["seed"] == 99
    assert varied.metrics["plant"] == build(s.with_(plant="varied"), 1, 99).plant.to_dict()


def test_the_online_adaptation_holds_nothing_of_the_plant():
    """Built to learn (``adapt=True``), the AI's adaptation state and kick observer hold no simulator
    object and no drawn number: they start from the nominal models and only ever see vision."""
    s = load_scenario("experiment-3").with_(plant="varied")
    st = build(s, 11, plant_seed(s.seed, 3), adapt=True)
    drawn = plant_numbers(st.plant) - {3.6, 0.35, 0.69, 0.2, 0.9, 0.035, 0.01, 0.05}
    for label, root in (("adaptation", st.adapt), ("kick observer", st.observer), ("team", st.team),
                        ("blue world model", st.blue_wm)):
        objects, floats = walk(root)
        assert not any(type(o).__module__.startswith("sslcombo.sim") for o in objects), label
        assert not set(floats) & drawn, label
    assert {0.2, 0.9} <= set(walk(st.adapt)[1])  # it does start from the nominal law


def test_the_served_geometry_packet_publishes_the_nominal_ball_not_the_plant():
    """A networked AI without a calibration takes the geometry packet's ball model: our server
    publishes the nominal one (what ssl-vision's operators would have configured), never the plant's."""
    from sslcombo.protocol import convert
    from sslcombo.protocol.netrun import scenario_server_parts
    from sslcombo.protocol.ports import LOOPBACK, Endpoint, SimulatorPorts
    from sslcombo.protocol.proto import ssl_vision_wrapper_pb2 as wrapper_pb
    from sslcombo.protocol.server import ServerConfig, SimServer
    from sslcombo.protocol.transport import UdpReceiver

    s = load_scenario("experiment-3").with_(plant="varied")
    sim, controllers, _ = scenario_server_parts(s, 11, plant_seed=plant_seed(s.seed, 3))
    assert sim.config.ball != load_ball()  # the plant differs from nominal ...
    cfg = ServerConfig(ports=SimulatorPorts(LOOPBACK, 0, 0, 0, 0), vision_targets=(), status_every=0)
    with SimServer(sim, cfg, controllers=controllers) as server:
        with UdpReceiver(Endpoint(LOOPBACK, 0)) as rx:
            server.vision_targets.append(Endpoint(LOOPBACK, rx.port))
            server.publish_geometry()
            data, _ = rx.recv(2.0)
            geometry = wrapper_pb.SSL_WrapperPacket.FromString(data).geometry
    published = convert.geometry_to_ball(geometry, load_ball())
    nominal = load_ball()
    assert (published.acc_slide, published.acc_roll, published.k_switch) == pytest.approx(
        (nominal.acc_slide, nominal.acc_roll, nominal.k_switch))  # ... the packet says what the AI assumes
    drawn = plant_numbers(build(s, 11, plant_seed(s.seed, 3)).plant)
    assert not {published.acc_slide, published.acc_roll, published.k_switch} & drawn
