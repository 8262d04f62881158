"""The network test bed over real UDP on loopback, against our SimServer on a varied plant.

The routine's first two stages (vision, step responses, straight kicks) run on the network bed
and on the embedded bed of the same plant and must agree; the kicks the network bed infers from
vision, and two redirects, must bracket the simulator's true kicks; the grSim flavour places and
kicks too; nothing answering is a clear error. The served engine runs in a thread of this
process (lockstep, as fast as the bed answers); the test reads the simulator's true kick events
through the server's ``on_step`` hook, which the bed never sees. Tolerances: docs/calibration.md,
"Network test beds" (about twice the differences measured on this plant). The whole routine over
UDP, with its redirect fits, is measured there (too slow for a test).
"""

import math
import threading

import numpy as np
import pytest

from truth import FIELD, PROFILE, engine_on

from sslcombo.calibration.embedded import embedded_bed
from sslcombo.calibration.fit_ball import fit_ball, fit_kicker
from sslcombo.calibration.fit_redirect import measure
from sslcombo.calibration.fit_response import fit_response
from sslcombo.calibration.layout import area_of, kick_lane, parked
from sslcombo.calibration.model import KickerFit
from sslcombo.protocol.network_bed import NetworkBed
from sslcombo.calibration.routine import BALL_RADIUS, Driver, Plan, run_kicks, run_redirects, run_steps, vision_fit
from sslcombo.errors import ConfigError
from sslcombo.profiles import load_robot_profile
from sslcombo.protocol.ports import LOOPBACK, Endpoint, SimulatorPorts
from sslcombo.protocol.server import ServerConfig, SimServer
from sslcombo.protocol.transport import UdpReceiver
from sslcombo.world.response import RobotResponse

PLAN = Plan(step_speeds=(0.3, 0.6), step_on=0.6, step_off=0.5, kick_speeds=(2.0, 3.5), kick_repeats=1, redirect_angles=(45.0,),
            redirect_in_speeds=(1.5,), redirect_kicks=(2.5,), redirect_repeats=2)
PROF = load_robot_profile(PROFILE)
PLANT_SEED = 0


def served(protocol: str, lockstep: bool = True, team_port: int | None = None):
    """(bed, finish, true kicks [(t, robot id, detail)]) of the varied plant served over UDP on loopback;
    ``finish()`` stops the server's thread and closes both ends."""
    _, drawn = embedded_bed(plant="varied", plant_seed=PLANT_SEED, field=FIELD, profile=PROFILE, robots=2,
                            rng=np.random.default_rng(0))
    kicks, stop = [], threading.Event()

    def on_step(obs):
        kicks.extend((e.t, e.robot_id, e.detail) for e in obs.events if e.kind == "kick")
        return stop.is_set()

    cfg = ServerConfig(ports=SimulatorPorts(LOOPBACK, 0, 0, 0, 0), vision_targets=(), speed=math.inf if lockstep else 1.0,
                       lockstep=("blue",) if lockstep else (), lockstep_timeout=60.0, status_every=0)
    server = SimServer(engine_on(drawn, 7), cfg, on_step=on_step)
    ports = SimulatorPorts(LOOPBACK, server.port("control"), team_port or server.port("blue"), server.port("yellow"),
                           server.port("grsim"))
    bed = NetworkBed("sslcombo", protocol, Endpoint(LOOPBACK, 0), ports, [0, 1], PROF.kicker_offset + BALL_RADIUS)
    server.vision_targets.append(Endpoint(LOOPBACK, bed.vision_port))
    thread = threading.Thread(target=server.serve, kwargs={"wall_limit": 120.0}, daemon=True)
    thread.start()

    def finish():
        stop.set()
        if lockstep:
            bed.output.send([])  # the server waits for our answer: this one lets it step, and stop
        thread.join(timeout=10.0)
        bed.close()
        server.close()

    return bed, finish, kicks


def stages(bed, redirects: bool = False) -> dict:
    """Stages 1 and 2 of the routine on ``bed`` (and, with ``redirects``, the plan's two redirects)."""
    drv = Driver(bed, 300.0, 600.0)
    area = area_of(bed.field, PROF.radius, BALL_RADIUS)
    steps = run_steps(drv, area, PROF, PLAN, lambda *a: None)
    vision = vision_fit(drv.log, steps["rest"], bed.robots)
    drv.delay = vision.delay + bed.control_dt
    responses = {k: fit_response(d, RobotResponse.of(PROF, period=bed.control_dt)) for k, d in steps["data"].items()}
    kicks = []
    run_kicks(drv, area, PROF, PLAN, lambda *a: None, kicks)
    ball = fit_ball(kicks)
    kickers = {}
    for key in bed.robots:
        pairs = [(k.commanded, f.speed) for k, f in zip(kicks, ball.kicks) if k.robot == key]
        r = fit_kicker([c for c, _ in pairs], [v for _, v in pairs])
        kickers[key] = KickerFit(key[0], key[1], r.gain, r.offset, r.rms, r.kicks)
    out = {"vision": vision, "responses": responses, "kicks": kicks, "ball": ball, "kickers": kickers}
    if redirects:
        out["redirects"], out["missed"] = [], []
        run_redirects(drv, area, PROF, PLAN, lambda *a: None, out["redirects"], ball.ball, kickers,
                      np.random.default_rng(1), out["missed"])
    return out


@pytest.fixture(scope="module")
def both():
    bed, finish, truth = served("simulation")
    try:
        bed.start(timeout=60.0)
        net = stages(bed, redirects=True)
    finally:
        finish()
    emb_bed, _ = embedded_bed(plant="varied", plant_seed=PLANT_SEED, field=FIELD, profile=PROFILE, robots=2,
                              rng=np.random.default_rng(3))
    return net, stages(emb_bed), truth


def test_vision_and_responses_agree_with_the_embedded_bed(both):
    net, emb, _ = both
    nv, ev = net["vision"], emb["vision"]
    # the server sends each frame at the end of the 10 ms control step that delivered it
    assert 0.0 <= nv.delay - ev.delay < 0.012, (nv.delay, ev.delay)
    assert abs(nv.frame_drop - ev.frame_drop) < 0.05 and abs(nv.rate - ev.rate) < 2.0
    for key, r in net["responses"].items():
        e = emb["responses"][key]
        assert abs(r.command_delay - e.command_delay) < 0.005, (key, r, e)
        assert abs(r.gain / e.gain - 1) < 0.04, (key, r, e)


def test_ball_and_kickers_agree_with_the_embedded_bed(both):
    net, emb, _ = both
    nb, eb = net["ball"].ball, emb["ball"].ball
    assert abs(nb.acc_roll / eb.acc_roll - 1) < 0.03, (nb, eb)
    assert net["ball"].rms < 0.004
    for key, k in net["kickers"].items():
        e = emb["kickers"][key]
        # the rolling speed per commanded kick is what is identifiable (docs/calibration.md); two kicks per
        # robot on each bed, each with the kicker's own 3 % noise: 8 % apart was seen
        assert abs(k.gain * nb.k_switch / (e.gain * eb.k_switch) - 1) < 0.10, (key, k, e)


def test_kicks_seen_in_vision_bracket_the_true_kicks(both):
    net, _, truth = both
    true_at = {}
    for t, rid, detail in truth:
        true_at.setdefault(rid, []).append((t, detail))
    windows = [(k.robot[1], k.t_window) for k in net["kicks"]]
    windows += [(d.passer[1], d.pass_kick.t_window) for d in net["redirects"]]
    for rid, (t0, t1) in windows:
        assert any(t0 - 0.004 <= t <= t1 + 0.004 for t, _ in true_at[rid]), (rid, (t0, t1), true_at[rid])
    assert len(net["redirects"]) >= 1, net["missed"]
    for d in net["redirects"]:
        t0, t1 = d.kick_window
        hits = [detail for t, detail in true_at[d.robot[1]] if t0 - 0.004 <= t <= t1 + 0.004]
        assert len(hits) == 1 and hits[0]["mode"] == "on_contact", (d.kick_window, true_at[d.robot[1]])
        s = measure(net["ball"].ball, d)
        v_true = np.asarray(hits[0]["v_out"])
        err = math.degrees(abs(math.atan2(*s.v_out[::-1]) - math.atan2(*v_true[::-1])))
        assert min(err, 360 - err) < 3.0 and abs(np.linalg.norm(s.v_out) / np.linalg.norm(v_true) - 1) < 0.08


def test_the_grsim_flavour_places_and_kicks():
    bed, finish, truth = served("grsim")
    try:
        bed.start(timeout=60.0)
        area = area_of(bed.field, PROF.radius, BALL_RADIUS)
        key = bed.robots[0]
        pose, ball, _ = kick_lane(area, 1, PROF.kicker_offset, BALL_RADIUS)
        bed.place({key: pose, **parked(area, [k for k in bed.robots if k != key])}, ball=ball)
        drv = Driver(bed, 60.0, 60.0)
        drv.wait(0.5)
        window = drv.kick_now(key, 3.0)
    finally:
        finish()
    assert window is not None
    assert any(rid == 0 and window[0] - 0.004 <= t <= window[1] + 0.004 for t, rid, _ in truth), (window, truth)


def test_nothing_on_the_vision_port_is_a_clear_error():
    with UdpReceiver(Endpoint(LOOPBACK, 0)) as quiet:  # a port nobody sends to
        port = quiet.port
    with pytest.raises(ConfigError, match=rf"nothing arrived on 127\.0\.0\.1:{port} within 0\.3 s: expected SSL-Vision"):
        NetworkBed.connect("grsim", "grsim", Endpoint(LOOPBACK, port), SimulatorPorts(), [0, 1], 0.1, timeout=0.3)


def test_no_answer_on_the_team_port_is_a_clear_error():
    with UdpReceiver(Endpoint(LOOPBACK, 0)) as dead:  # vision comes, the commands go nowhere
        bed, finish, _ = served("simulation", lockstep=False, team_port=dead.port)
        try:
            with pytest.raises(ConfigError, match=rf"no RobotControlResponse from 127\.0\.0\.1:{dead.port}"):
                bed.start(timeout=10.0)
        finally:
            finish()
