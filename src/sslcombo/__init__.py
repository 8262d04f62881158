"""sslcombo: cooperative passing and shooting for the RoboCup Small Size League.

The direct play, the dominant region and the 1-2-3 shoot of Nakanishi et al. (RoboCup 2006),
with a MuJoCo-based embedded simulator and the league's network protocols.
"""

__version__ = "0.1.0"

from .cache import use_user_cache  # noqa: E402  (numba's cache directory: before numba is imported)

use_user_cache()
