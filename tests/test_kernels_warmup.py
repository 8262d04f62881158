"""numba's cache in the user's cache directory, the kernel list, and the first-run message."""

import os
import subprocess
import sys
from pathlib import Path

from sslcombo import kernels

SRC = Path(__file__).resolve().parents[1] / "src"


def _cache_dir_in_child(env_changes: dict) -> str:
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env.update(env_changes)
    env["PYTHONPATH"] = str(SRC)
    code = "import sslcombo, numba; print(numba.config.CACHE_DIR)"
    return subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                          check=True).stdout.strip()


def test_numba_cache_goes_to_the_user_cache_directory(tmp_path):
    assert _cache_dir_in_child({"SSLCOMBO_CACHE": str(tmp_path)}) == str(tmp_path / "numba")
    assert (tmp_path / "numba").is_dir()
    # numba imported before sslcombo still gets it (no kernel module was imported yet)
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    env.update(SSLCOMBO_CACHE=str(tmp_path / "b"), PYTHONPATH=str(SRC))
    out = subprocess.run([sys.executable, "-c", "import numba, sslcombo; print(numba.config.CACHE_DIR)"], env=env,
                         capture_output=True, text=True, check=True).stdout.strip()
    assert out == str(tmp_path / "b" / "numba")
    # a NUMBA_CACHE_DIR the user set is kept
    assert _cache_dir_in_child({"SSLCOMBO_CACHE": str(tmp_path), "NUMBA_CACHE_DIR": str(tmp_path / "mine")}) == \
        str(tmp_path / "mine")


def test_every_module_with_kernels_is_listed():
    pkg = SRC / "sslcombo"
    found = set()
    for path in pkg.rglob("*.py"):
        text = path.read_text()
        if "import numba" in text or "from numba" in text:
            found.add(".".join(path.relative_to(SRC).with_suffix("").parts))
    found.discard("sslcombo.kernels")
    assert found == set(kernels.KERNEL_MODULES)


def test_first_run_says_it_compiles_then_is_quiet(tmp_path, monkeypatch):
    kernels.compiled()  # imports the kernel modules: their numba caches stay where they are
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "numba"))  # the marker's directory
    ran, said = [], []
    monkeypatch.setattr(kernels, "warm_up", lambda: ran.append(1) or {})
    assert not kernels.is_warm()
    assert kernels.ensure_compiled(said.append) is True
    assert said[0].startswith("compiling kernels (first run only)") and len(ran) == 1
    assert kernels.is_warm()
    said.clear()
    assert kernels.ensure_compiled(said.append) is False and said == [] and len(ran) == 1


def test_warm_up_compiles_the_kernels_of_play():
    got = kernels.warm_up()
    assert set(got) >= {"sslcombo.motion._kernels.times_robot", "sslcombo.sim.contact_scan.touch_scan"}
    for name in ("motion._kernels.times_robot", "motion._kernels.profile_1d", "sim.limits.drive_response",
                 "sim.contact_scan.touch_scan", "sim.vision.noisy_poses", "analysis._kernels.worst_margins",
                 "analysis._kernels.grid_map", "analysis._kernels.bangbang_guess"):
        assert got[f"sslcombo.{name}"] >= 1, name


def test_cli_compiles_before_the_commands_that_run_kernels_not_for_help(monkeypatch):
    from click.testing import CliRunner

    from sslcombo.cli import main

    calls = []
    monkeypatch.setattr(kernels, "ensure_compiled", lambda *a: calls.append(1) or False)
    runner = CliRunner()
    assert runner.invoke(main, ["run", "--help"]).exit_code == 0
    assert runner.invoke(main, ["figure", "dominant-region", "--help"]).exit_code == 0
    assert calls == []
    runner.invoke(main, ["run", "no-such-scenario.toml"])  # fails in the command, after the warm-up
    assert calls == [1]
