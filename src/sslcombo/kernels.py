"""The compiled (numba) kernels as a whole: where their cache lives, and compiling them ahead of play.

numba compiles a kernel the first time it is called with a given signature and, with
``cache=True``, keeps the machine code on disk. ``sslcombo/__init__.py`` points numba's cache at
the user's cache directory (``sslcombo.cache``) before anything imports numba, so the cache does
not depend on the package's own folder being writable and survives reinstalls of the same code.

``warm_up()`` compiles (or loads from that cache) every kernel play uses, by running the work
that uses them: one episode of each shipped experiment, one with the opponents that move and
the play that selects its passes with the dominant region, and the analysis' maps and pass
tests in both float types. Call it before a real-time loop (a team process) so that the first
frames do not wait for the compiler. ``ensure_compiled()`` does it once per version of the
kernels' source, printing "compiling kernels (first run only)" while it does: the command
line calls it before the commands that run kernels; ``make`` calls it at install.
"""

from __future__ import annotations

import dataclasses
import hashlib
import os
import sys
import time
from pathlib import Path

from .cache import default_cache_dir

#: the modules that define numba kernels (``tests/test_kernels_warmup.py`` checks the list is complete)
KERNEL_MODULES = ("sslcombo.motion._kernels", "sslcombo.analysis._kernels", "sslcombo.sim.limits",
                  "sslcombo.sim.radio", "sslcombo.sim.contact_scan", "sslcombo.sim.vision", "sslcombo.stp.success_features",
                  "sslcombo.world.kick_fit", "sslcombo.stp.skills.aim_kernels",
                  "sslcombo.stp.skills.shot_kernels",
                  "sslcombo.stp.skills.corridor_kernel",
                  "sslcombo.stp.skills.meeting_kernel")
MESSAGE = "compiling kernels (first run only)"


def cache_dir() -> Path | None:
    """numba's cache directory in this process (None: numba's default, next to the sources)."""
    path = os.environ.get("NUMBA_CACHE_DIR")
    return Path(path) if path else None


def _stamp() -> str:
    """A digest of the kernels' sources (their text, and their modification time and size, which
    is what numba's cache index checks), numba's and Python's versions: a new one means new machine code."""
    import importlib.util

    import numba

    h = hashlib.sha1(f"{numba.__version__} {sys.version}".encode())
    for name in KERNEL_MODULES:
        path = Path(importlib.util.find_spec(name).origin)
        st = path.stat()
        h.update(path.read_bytes())
        h.update(f"{st.st_mtime} {st.st_size}".encode())
    return h.hexdigest()[:16]


def _marker() -> Path:
    return (cache_dir() or default_cache_dir()) / f"warm-{_stamp()}"


def is_warm() -> bool:
    """Whether ``ensure_compiled`` has compiled this version of the kernels into the cache."""
    return _marker().exists()


def warm_up() -> dict:
    """Compile (or load from the cache) every kernel used in play; returns {kernel: signatures}.

    Runs real work so that the kernels get the signatures play gives them: one episode of each
    shipped experiment (the simulator and our AI), an episode of experiment-3 with an active
    goalie and an interceptor and the pass-selecting play (the opponents' interception, the pass
    tests and spot scores of the dominant region), one with the positioning search (the success
    model's features), and the analysis' maps and pass tests in
    float64 and float32. Takes about a second when everything is cached.
    """
    import numpy as np

    from .analysis.arrival import RobotMotion
    from .analysis.dominant_region import dominant_region_map, point_times
    from .analysis.passing import pass_lines_in_region, passes_are_safe
    from .geometry.field import load_field
    from .profiles import load_robot_profile
    from .runner.episode import run_episode
    from .scenario import load_scenario
    from .world.ball_model import load_ball

    for name in ("experiment-1", "experiment-2", "experiment-3"):
        s = load_scenario(name)
        run_episode(s, s.seed)
    s = load_scenario("experiment-3")
    movers = tuple(dataclasses.replace(o, kind=k) for o, k in zip(s.opponents, ("active-goalie", "interceptor")))
    run_episode(dataclasses.replace(s, opponents=movers + s.opponents[len(movers):], play="auto"), s.seed)
    run_episode(dataclasses.replace(s, positioning="search", play="auto"), s.seed)  # the success model's search
    field, prof, ball = load_field("div-b"), load_robot_profile("modern"), load_ball()
    rng = np.random.default_rng(0)
    team = [RobotMotion.from_profile(rng.uniform(-2, 2, 2), rng.normal(0, 1, 2), prof) for _ in range(3)]
    starts, ends = rng.uniform(-2, 2, (4, 2)), rng.uniform(-2, 2, (4, 2))
    for dtype in (np.float64, np.float32):
        for model in ("paper", "reachable-disc", "bang-bang"):
            dominant_region_map(field, team[:2], team[2:], 0.5, model, dtype=dtype)
            point_times(team, starts[:, 0], starts[:, 1], model, dtype=dtype)
    for model in ("paper", "reachable-disc", "bang-bang"):
        passes_are_safe(ball, starts, ends, np.full(4, 3.0), team, model=model)
        pass_lines_in_region(starts, ends, team[:1], team[1:], model=model)
    return compiled()


def compiled() -> dict:
    """{"module.kernel": number of compiled signatures} of every kernel in ``KERNEL_MODULES``."""
    import importlib

    from numba.core.registry import CPUDispatcher

    out = {}
    for name in KERNEL_MODULES:
        for attr, value in vars(importlib.import_module(name)).items():
            if isinstance(value, CPUDispatcher):
                out[f"{name}.{attr}"] = len(value.signatures)
    return out


def ensure_compiled(echo=None) -> bool:
    """Run ``warm_up`` unless this version of the kernels is already in the cache; True if it ran.

    ``echo`` (default: print to stderr) gets "compiling kernels (first run only) ..." before and
    the time taken after. A marker file next to numba's cache records that the work is done.
    """
    marker = _marker()
    if marker.exists():
        return False
    say = echo or (lambda text: print(text, file=sys.stderr, flush=True))
    say(f"{MESSAGE} ...")
    t0 = time.perf_counter()
    warm_up()
    try:
        marker.parent.mkdir(parents=True, exist_ok=True)
        marker.write_text(f"warmed in {time.perf_counter() - t0:.1f} s\n")
    except OSError:  # a read-only cache: numba compiles in memory, we say so again next time
        pass
    say(f"kernels ready ({time.perf_counter() - t0:.0f} s)")
    return True


if __name__ == "__main__":
    ensure_compiled()
