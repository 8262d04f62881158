"""Bounded-time fuzzing of every decoder: random bytes, mutated valid packets, and a short atheris run."""

import resource
import subprocess
import sys
from pathlib import Path

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

ROOT = Path(__file__).resolve().parents[2]
FUZZ = ROOT / "fuzz"
sys.path.insert(0, str(FUZZ))

import targets  # noqa: E402

SEEDS = {p.stem: p.read_bytes()[1:] for p in sorted((FUZZ / "corpus").glob("*.bin"))}
FAST = settings(max_examples=150, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def test_corpus_has_a_valid_seed_per_kind():
    assert set(SEEDS) == set(targets.KINDS)
    for kind, data in SEEDS.items():
        assert targets.check(kind, data) is not None, kind


@FAST
@given(kind=st.sampled_from(targets.KINDS), data=st.binary(max_size=600))
def test_random_bytes_never_crash(kind, data):
    targets.check(kind, data)


@st.composite
def mutated(draw):
    kind = draw(st.sampled_from(targets.KINDS))
    data = bytearray(SEEDS[kind])
    for _ in range(draw(st.integers(1, 6))):
        op = draw(st.sampled_from(["flip", "cut", "insert", "dup"]))
        if not data:
            break
        i = draw(st.integers(0, len(data) - 1))
        if op == "flip":
            data[i] ^= draw(st.integers(1, 255))
        elif op == "cut":
            del data[i:i + draw(st.integers(1, 16))]
        elif op == "insert":
            data[i:i] = draw(st.binary(min_size=1, max_size=12))
        else:
            data[i:i] = data[i:i + draw(st.integers(1, 40))]
    other = draw(st.sampled_from(targets.KINDS))  # and sometimes on the wrong port
    return (other if draw(st.booleans()) else kind), bytes(data)


@FAST
@given(mutated())
def test_mutated_packets_never_crash(case):
    targets.check(*case)


def test_nan_and_huge_values_in_valid_packets_are_dropped():
    from sslcombo.protocol.proto import ssl_simulation_robot_control_pb2 as rc_pb
    from sslcombo.protocol.proto import ssl_vision_wrapper_pb2 as w_pb

    w = w_pb.SSL_WrapperPacket.FromString(SEEDS["vision"])
    w.detection.robots_blue[0].x = float("nan")
    w.detection.balls[0].y = 3.4e38
    out = targets.check("vision", w.SerializeToString())
    assert len(out.frame.robots_blue) == 1 and out.frame.balls == ()
    rc = rc_pb.RobotControl.FromString(SEEDS["robot_control"])
    rc.robot_commands[0].move_command.local_velocity.angular = float("-inf")
    assert [c.robot_id for c in targets.check("robot_control", rc.SerializeToString()).commands] == [2]


def test_atheris_runs_clean_for_a_few_seconds(tmp_path):
    pytest.importorskip("atheris")
    # libFuzzer checks the peak RSS (getrusage), and Linux carries a process's peak across fork and
    # exec: the fuzzer starts with this pytest process's peak (over 1 GB late in the whole suite,
    # which made a 1 GB limit fail on CI at once). So the limit is 1 GB above what it inherits.
    inherited = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss // 1024  # [MB] (Linux: ru_maxrss in kB)
    proc = subprocess.run([sys.executable, str(FUZZ / "fuzz_inbound.py"), str(tmp_path), str(FUZZ / "corpus"),
                           "-max_total_time=4", "-timeout=5", f"-rss_limit_mb={inherited + 1024}"],
                          cwd=tmp_path, capture_output=True, text=True, timeout=60)
    assert proc.returncode == 0, proc.stderr[-3000:]
    assert "Done" in proc.stderr
    assert not list(tmp_path.glob("crash-*"))


@pytest.fixture(scope="module")
def server():
    import math

    import numpy as np

    from sslcombo.protocol.ports import SimulatorPorts
    from sslcombo.protocol.server import ServerConfig, SimServer
    from sslcombo.sim import SimConfig, Simulator, robot_specs

    sim = Simulator(SimConfig.from_names("div-b", "realistic"), robot_specs("modern", blue=3, yellow=2),
                    np.random.default_rng(0))
    cfg = ServerConfig(ports=SimulatorPorts("127.0.0.1", 0, 0, 0, 0), vision_targets=(), speed=math.inf,
                       status_every=0)
    with SimServer(sim, cfg) as s:
        yield s


PORTS = {"robot_control": ["blue", "yellow"], "simulator_command": ["control"], "grsim": ["grsim"]}


@settings(max_examples=120, deadline=None, suppress_health_check=[HealthCheck.too_slow,
                                                                  HealthCheck.function_scoped_fixture])
@given(case=mutated(), port=st.sampled_from(["blue", "yellow", "control", "grsim"]), steps=st.integers(0, 2))
def test_the_server_survives_anything_on_any_port(server, case, port, steps):
    _, data = case
    sender = ("127.0.0.1", 9)  # discard port: the answers go nowhere
    if port in ("blue", "yellow"):
        server._on_team_port(port, data, sender)
    elif port == "grsim":
        server._on_grsim(data, sender)
    else:
        server._on_control(data, sender)
    for _ in range(steps):
        server.step()
