"""The messages the page may send over the WebSocket, as a schema, and their validation.

Every message is one JSON object with a ``type``; ``SCHEMA`` lists, per type, each allowed
field with its type and range (a small JSON-schema-like table of our own). Anything else --
unknown types or fields, wrong types, out-of-range numbers, over-long strings, non-JSON --
is refused with a ``MessageError`` that says what was wrong; the server answers it with an
error message and keeps the connection. Oversized messages never get here: the server's
``max_size`` closes the connection (code 1009) before they are parsed.
"""

from __future__ import annotations

import json
import math

from ..errors import InputError
from .timeline import MAX_SPEED, MIN_SPEED

MAX_MESSAGE_BYTES = 4096  #: the WebSocket's max_size for messages from the page

#: overlay names the page can switch
OVERLAYS = ("dominant", "passes", "prediction", "roles", "debug", "trails")

#: dominant-region arrival-time models the page may ask for (names from sslcombo.analysis)
DOMINANT_MODELS = ("paper", "reachable-disc", "bang-bang")

# field spec: (kind, options); kinds: "enum" (options: allowed values), "int"/"number"
# (options: (lo, hi)), "bool", "str" (options: max length). A field name ending in "?" is optional.
SCHEMA: dict[str, dict[str, tuple]] = {
    "play": {},
    "pause": {},
    "step": {"delta": ("int", (-10_000, 10_000))},
    "seek": {"index": ("int", (0, 2**53))},
    "speed": {"value": ("number", (MIN_SPEED, MAX_SPEED))},
    "overlay": {"name": ("enum", OVERLAYS), "on": ("bool", None)},
    "dominant_model": {"model": ("enum", DOMINANT_MODELS)},
    "list_trials": {},
    "open_trial": {"id": ("str", 200)},
    "compare": {"run": ("str", 200)},
    "ping": {"seq?": ("int", (0, 2**53))},
}


class MessageError(InputError):
    """A message from the page does not follow ``SCHEMA``."""


def parse_message(raw) -> dict:
    """Decode and validate one message from the page; return it as a dict."""
    if isinstance(raw, bytes):
        raise MessageError("binary messages are not accepted; send JSON text")
    try:
        msg = json.loads(raw, parse_constant=_reject_constant)
    except (json.JSONDecodeError, ValueError) as exc:
        raise MessageError(f"message is not valid JSON: {exc}") from None
    return validate_message(msg)


def _reject_constant(name: str):
    raise MessageError(f"{name} is not allowed")


def validate_message(msg) -> dict:
    """Check a decoded message against ``SCHEMA``; raise MessageError naming the problem."""
    if not isinstance(msg, dict):
        raise MessageError(f"a message must be a JSON object, got {type(msg).__name__}")
    kind = msg.get("type")
    if kind not in SCHEMA:
        raise MessageError(f"unknown message type {kind!r}; expected one of {sorted(SCHEMA)}")
    spec = SCHEMA[kind]
    names = {k.rstrip("?"): k.endswith("?") for k in spec}
    unknown = set(msg) - set(names) - {"type"}
    if unknown:
        raise MessageError(f"message {kind!r}: unknown fields {sorted(unknown)}; allowed: {sorted(names)}")
    for key, spec_key in ((k.rstrip("?"), k) for k in spec):
        if key not in msg:
            if names[key]:
                continue
            raise MessageError(f"message {kind!r} needs field {key!r}")
        _check(kind, key, msg[key], *spec[spec_key])
    return msg


def _check(kind: str, key: str, value, typ: str, opts) -> None:
    where = f"message {kind!r} field {key!r}"
    if typ == "enum":
        if value not in opts:
            raise MessageError(f"{where} must be one of {list(opts)}, got {value!r}")
    elif typ == "bool":
        if not isinstance(value, bool):
            raise MessageError(f"{where} must be true or false, got {value!r}")
    elif typ == "int":
        lo, hi = opts
        if isinstance(value, bool) or not isinstance(value, int) or not lo <= value <= hi:
            raise MessageError(f"{where} must be an integer in [{lo}, {hi}], got {value!r}")
    elif typ == "number":
        lo, hi = opts
        if (isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value)
                or not lo <= value <= hi):
            raise MessageError(f"{where} must be a number in [{lo}, {hi}], got {value!r}")
    elif typ == "str":
        if not isinstance(value, str) or not 0 < len(value) <= opts:
            raise MessageError(f"{where} must be a non-empty string of at most {opts} characters")
    else:  # pragma: no cover - a mistake in SCHEMA itself
        raise AssertionError(f"bad schema type {typ!r}")
