"""Bytes to protobuf messages, safely: size limit, parse errors, wrong message types, drop counting.

Every datagram that arrives on a port goes through ``parse``. A datagram is dropped (and
counted under a reason, never raised) when it is empty, larger than ``MAX_PACKET``, not valid
protobuf wire format, lacks the message's required fields, or carries a field whose wire type
contradicts the expected message's field of that number (the signature of the wrong message
type on a port). Unknown field *numbers* are tolerated: newer versions of the specifications
add fields.
"""

from __future__ import annotations

import logging
import time
from collections import Counter

from google.protobuf.message import DecodeError, Message
from google.protobuf import unknown_fields

from ..errors import InputError

log = logging.getLogger("sslcombo.protocol")

MAX_PACKET = 16384  #: [bytes] largest datagram accepted (ssl-vision geometry is ~3 KB)
MAX_DEPTH = 8  #: nesting depth checked for wire-type clashes

#: reasons a packet or an item in it is dropped
REASONS = {
    "empty": "empty datagram",
    "oversized": f"datagram larger than {MAX_PACKET} bytes",
    "garbage": "not valid protobuf wire format",
    "missing_required": "required fields missing (truncated, or another message type)",
    "wrong_type": "fields of the wrong wire type (another message type on this port)",
    "no_content": "a message with none of the expected content",
    "bad_value": "NaN, infinite or out-of-range number",
    "unknown_robot": "robot id outside 0..15 or not in the simulation",
    "duplicate_robot": "the same robot twice in one packet",
    "mixed_teams": "commands for both teams from one sender on one port",
    "second_client": "a second sender on a team port (tournament mode: one client per port)",
    "too_many": "more items than any real packet carries",
    "unsupported": "a feature this simulator does not implement",
    "not_ours": "for the other team",
}


class DropCounter:
    """Counts accepted and dropped packets/items per reason; logs the first drop of each reason.

    One per receiving endpoint or process; ``line()`` is the status line.
    """

    def __init__(self, name: str):
        self.name = name
        self.accepted: Counter = Counter()
        self.dropped: Counter = Counter()
        self._last_log: dict[str, float] = {}

    def accept(self, kind: str, n: int = 1) -> None:
        self.accepted[kind] += n

    def drop(self, reason: str, detail: str = "") -> None:
        if reason not in REASONS:
            raise InputError(f"unknown drop reason {reason!r}; known: {sorted(REASONS)}")
        self.dropped[reason] += 1
        now = time.monotonic()
        last = self._last_log.get(reason)
        if last is None or now - last > 10.0:  # at most one log line per reason per 10 s
            self._last_log[reason] = now
            log.warning("%s: dropped (%s: %s)%s [%d so far]", self.name, reason, REASONS[reason],
                        f" {detail}" if detail else "", self.dropped[reason])

    @property
    def total_dropped(self) -> int:
        return sum(self.dropped.values())

    def line(self) -> str:
        ok = ", ".join(f"{k} {v}" for k, v in sorted(self.accepted.items())) or "nothing"
        bad = ", ".join(f"{k} {v}" for k, v in sorted(self.dropped.items())) or "none"
        return f"{self.name}: ok {ok}; dropped {bad}"

    def as_dict(self) -> dict:
        return {"accepted": dict(self.accepted), "dropped": dict(self.dropped)}


def _clash(msg: Message, depth: int = 0) -> str | None:
    """Path of the first unknown field whose number is a known field of ``msg`` (wire-type clash)."""
    desc = msg.DESCRIPTOR
    for f in unknown_fields.UnknownFieldSet(msg):
        if desc.fields_by_number.get(f.field_number) is not None:
            return f"{desc.name}.{desc.fields_by_number[f.field_number].name}"
    if depth >= MAX_DEPTH:
        return None
    for fd, value in msg.ListFields():
        if fd.message_type is None or fd.message_type.GetOptions().map_entry:
            continue
        items = value if fd.is_repeated else (value,)
        for item in items:
            if fd.message_type.full_name == "google.protobuf.Any":
                continue
            found = _clash(item, depth + 1)
            if found:
                return found
    return None


def parse(cls: type[Message], data: bytes, counter: DropCounter, *, allow_empty: bool = False) -> Message | None:
    """Decode ``data`` as ``cls``; None (and a counted drop) if it is not a sound ``cls``.

    ``allow_empty``: an empty datagram is the valid encoding of a message with nothing set
    (e.g. a ``RobotControl`` without commands, which a team may send to say it is there).
    """
    if not data and not allow_empty:
        counter.drop("empty")
        return None
    if len(data) > MAX_PACKET:
        counter.drop("oversized", f"({len(data)} bytes)")
        return None
    msg = cls()
    try:
        msg.ParseFromString(data)
    except (DecodeError, RecursionError, ValueError) as exc:
        counter.drop("garbage", f"({cls.DESCRIPTOR.name}: {exc})"[:200])
        return None
    clash = _clash(msg)
    if clash:
        counter.drop("wrong_type", f"(expected {cls.DESCRIPTOR.name}; {clash} has the wrong wire type)")
        return None
    if not msg.IsInitialized():
        missing = ", ".join(msg.FindInitializationErrors()[:4])
        counter.drop("missing_required", f"(expected {cls.DESCRIPTOR.name}; missing {missing})")
        return None
    return msg
