"""Exception types shared by the whole package.

Every error names the bad value and what was expected, so a user can fix the input.
"""


class SslComboError(Exception):
    """Base class of every error this package raises on purpose."""


class ConfigError(SslComboError, ValueError):
    """A configuration, preset, profile or scenario value is unknown or out of range."""


class InputError(SslComboError, ValueError):
    """A runtime input (command, position, id, frame) is invalid."""


class StateError(SslComboError, RuntimeError):
    """An object was asked for something its state does not allow yet (e.g. a play's roles before
    its applicability was judged)."""


def require_finite(name: str, value: float) -> float:
    """Return ``value`` as float, or raise InputError naming it if it is NaN or infinite."""
    import math

    try:
        f = float(value)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be a finite number, got {value!r}") from exc
    if not math.isfinite(f):
        raise InputError(f"{name} must be a finite number, got {value!r}")
    return f


def require_positive(name: str, value: float) -> float:
    """Return ``value`` as float, or raise ConfigError if it is not finite and > 0."""
    f = require_finite(name, value)
    if f <= 0.0:
        raise ConfigError(f"{name} must be > 0, got {value!r}")
    return f
