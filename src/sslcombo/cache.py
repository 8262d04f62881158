"""Where sslcombo keeps its caches: numba's compiled kernels in the user's cache directory.

A leaf module (standard library only), imported by ``sslcombo/__init__.py`` to set numba's cache
directory before anything imports numba; ``sslcombo.kernels`` compiles into it.
"""

from __future__ import annotations

import os
import sys
from pathlib import Path


def default_cache_dir() -> Path:
    """``$SSLCOMBO_CACHE/numba``, else ``$XDG_CACHE_HOME/sslcombo/numba``, else ``~/.cache/sslcombo/numba``."""
    base = os.environ.get("SSLCOMBO_CACHE")
    if base:
        return Path(base) / "numba"
    xdg = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    return Path(xdg) / "sslcombo" / "numba"


def use_user_cache() -> None:
    """Point numba's cache at ``default_cache_dir()`` unless ``NUMBA_CACHE_DIR`` is set already.

    Called by ``sslcombo/__init__.py``, before any of the package imports numba. The variable is
    set in the environment, so worker processes inherit it; if numba was imported already (by the
    user), its config is set too, which works as long as no kernel module is imported yet. An
    unwritable cache directory leaves numba's default (next to the sources).
    """
    if os.environ.get("NUMBA_CACHE_DIR"):
        return
    path = default_cache_dir()
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError:
        return
    if not os.access(path, os.W_OK):
        return
    os.environ["NUMBA_CACHE_DIR"] = str(path)
    config = sys.modules.get("numba.core.config")
    if config is not None and not getattr(config, "CACHE_DIR", ""):
        config.CACHE_DIR = str(path)
