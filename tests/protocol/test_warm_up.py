"""Every compiled kernel is compiled before play: after ``TeamProcess.setup`` (which warms the AI
up) a whole 1-2-3 shoot over UDP compiles nothing, and the second tick takes milliseconds.

Run in a fresh interpreter, so that no other test has compiled (or loaded) a kernel before."""

import json
import subprocess
import sys

SCRIPT = r"""
import json, logging, math, sys, time
from numba.core.registry import CPUDispatcher

from sslcombo.protocol.netrun import scenario_server_parts
from sslcombo.protocol.ports import Endpoint, SimulatorPorts
from sslcombo.protocol.server import ServerConfig, SimServer
from sslcombo.protocol.team_process import AiConfig, TeamProcess, team_ai_factory, team_beliefs
from sslcombo.scenario import load_scenario

AI_SIDE = ("sslcombo.motion", "sslcombo.analysis", "sslcombo.world", "sslcombo.stp", "sslcombo.geometry")

def signatures():
    out = {}
    for name, mod in list(sys.modules.items()):
        if name.startswith(AI_SIDE):
            for k, v in vars(mod).items():
                if isinstance(v, CPUDispatcher):
                    out[v.py_func.__module__ + "." + v.__name__] = len(v.signatures)
    return out

logging.basicConfig(level=logging.INFO)
s = load_scenario(sys.argv[1])
sim, controllers, referee = scenario_server_parts(s, 2)
LO = "127.0.0.1"
server = SimServer(sim, ServerConfig(ports=SimulatorPorts(LO, 0, 0, 0, 0), vision_targets=(), speed=math.inf,
                                     status_every=0), controllers=controllers)
cfg = AiConfig(team="blue", vision=Endpoint(LO, 0), field_name=s.field_name, status_every=0,
               simulator=SimulatorPorts(LO, 0, server.port("blue"), 0, 0))
proc = TeamProcess(cfg, team_ai_factory("blue", scenario=s), team_beliefs("blue", scenario=s))
server.vision_targets.append(Endpoint(LO, proc.vision_port))
t0 = time.perf_counter()
proc.setup()
warm = time.perf_counter() - t0
before = signatures()
ticks, done = [], False
while not done and sim.time < s.timeout:
    published = server.published
    server.step()
    obs = server._last_obs
    done = referee.observe(obs.truth, obs.events)
    if server.published > published:
        frames = proc.input.poll(1.0)
        t = time.perf_counter()
        proc.tick(frames)
        ticks.append(time.perf_counter() - t)
        server.poll(1.0)
after = signatures()
proc.close(); server.close()
print(json.dumps({"warm": warm, "ticks": ticks, "outcome": referee.outcome, "play": referee.play,
                  "kernels": len(before), "compiled": sum(1 for v in before.values() if v),
                  "new": {k: v for k, v in after.items() if v != before.get(k, 0)}}))
"""


def test_no_kernel_compiles_after_the_warm_up():
    run = subprocess.run([sys.executable, "-c", SCRIPT, "experiment-1"], capture_output=True, text=True, timeout=600)
    assert run.returncode == 0, run.stderr[-3000:]
    r = json.loads(run.stdout.strip().splitlines()[-1])
    assert "compiling its kernels" in run.stderr, "a run says that it is compiling"
    assert r["kernels"] > 20 and r["compiled"] >= 4, f"the check must see the AI's kernels: {r}"
    assert r["play"] == "123" and len(r["ticks"]) > 60, "a whole 1-2-3 shoot ran"
    assert r["new"] == {}, f"kernels compiled during play: {r['new']}"
    assert r["ticks"][1] < 0.02, f"the second tick took {1000 * r['ticks'][1]:.1f} ms"
    assert max(r["ticks"]) < 0.5, f"a tick took {max(r['ticks']):.2f} s"
