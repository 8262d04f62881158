"""The radio link of the embedded simulator: one packet per control step, lost or delayed.

``Radio.send`` turns the step's ``RobotCommand``s into one ``RadioPacket``: motion and kick
speed per robot (commanded kick speeds clamped at the profile's ``max_kick_speed``, with a
warning), and the kick modes as what they do: the robots armed to kick ON_CONTACT, and those
told to kick IMMEDIATE. It draws which robots lose the packet (``VisionProfile.command_loss``,
one uniform per robot from the simulator's generator) and queues it to arrive
``command_delay`` later. ``Radio.receive`` is the arrival: a robot that lost the packet keeps
the commands it had, the others take the new ones. What a robot then has is
``CommandsInForce``; an IMMEDIATE kick is done once it arrives (the kicker tries it), so it is
never in force.

The two records are typed ``NamedTuple``s, not frozen dataclasses: one of each is built every
control step, and a frozen dataclass's ``__init__`` costs a microsecond more (measured; the
simulator's budget is about 100 us per step); the hot paths unpack them or index them, which
Python 3.11 does faster than it reads a NamedTuple's fields by name.
"""

from __future__ import annotations

import math
import warnings
from collections import deque
from operator import attrgetter
from typing import NamedTuple

import numba
import numpy as np

from ..errors import InputError
from ..frames import KickMode, RobotCommand

_NONE, _IMMEDIATE = KickMode.NONE, KickMode.IMMEDIATE
_new = tuple.__new__  # builds a NamedTuple from a tuple of its fields, in C
_FIELDS = attrgetter("team", "robot_id", "forward", "left", "angular", "kick_mode", "kick_speed")
CODE_NONE, CODE_IMMEDIATE, CODE_ON_CONTACT = 0, 1, 2  #: ``CommandArrays.kick_mode`` codes
MODE_CODES = (CODE_NONE, CODE_IMMEDIATE, CODE_ON_CONTACT)
#: KickMode -> its ``CommandArrays.kick_mode`` code
MODE_CODE = {KickMode.NONE: CODE_NONE, KickMode.IMMEDIATE: CODE_IMMEDIATE, KickMode.ON_CONTACT: CODE_ON_CONTACT}


@numba.njit(cache=True)
def unpack_commands(motion, speed, mode, kmax):
    """One pass over ``CommandArrays``' arrays (n, 3), (n,), (n,) int64, with ``kmax`` (n,) [m/s]:
    (error code, motion, kick speed, armed, robots kicking IMMEDIATE in index order, robots whose
    kick speed was clamped) as ``Radio.send`` makes them of ``RobotCommand``s. Error code 0: fine,
    1: a mode not in MODE_CODES, 2: a number not finite, 3: a negative kick speed."""
    n = motion.shape[0]
    out_m = np.empty((n, 3))
    out_s = np.zeros(n)
    armed = np.zeros(n, dtype=np.bool_)
    now = np.empty(n, dtype=np.int64)
    k = 0
    over = 0
    code = 0
    for i in range(n):
        for j in range(3):
            v = motion[i, j]
            if not math.isfinite(v):
                code = 2
            out_m[i, j] = v
        ks = speed[i]
        md = mode[i]
        if not math.isfinite(ks):
            code = 2
        elif ks < 0.0 and code == 0:
            code = 3
        if md < CODE_NONE or md > CODE_ON_CONTACT:
            code = 1
        elif md != CODE_NONE:
            if ks > kmax[i]:
                ks = kmax[i]
                over += 1
            out_s[i] = ks
            if md == CODE_IMMEDIATE:
                now[k] = i
                k += 1
            else:
                armed[i] = True
    return code, out_m, out_s, armed, now[:k], over


class CommandArrays(NamedTuple):
    """Every robot's command of one control step as arrays by robot index (``Simulator.specs``
    order): what a list of ``RobotCommand`` (one per robot) says, without building the objects.

    ``Simulator.step`` takes either; the two give the same step, bit for bit (tests/sim)."""

    motion: np.ndarray  #: (n, 3) forward, left [m/s], angular [rad/s], robot frame
    kick_speed: np.ndarray  #: (n,) [m/s] (ignored where kick_mode is CODE_NONE)
    kick_mode: np.ndarray  #: (n,) int: CODE_NONE, CODE_IMMEDIATE or CODE_ON_CONTACT

    @classmethod
    def of(cls, commands, index: dict) -> "CommandArrays":
        """The arrays of ``RobotCommand``s, ``index``: (team, robot_id) -> robot index (robots
        without a command stop, as in ``Simulator.step``)."""
        n = len(index)
        motion, speed, mode = np.zeros((n, 3)), np.zeros(n), np.zeros(n, dtype=np.int8)
        for c in commands:
            i = index[(c.team, c.robot_id)]
            motion[i] = (c.forward, c.left, c.angular)
            speed[i] = c.kick_speed
            mode[i] = MODE_CODE[c.kick_mode]
        return cls(motion, speed, mode)


class RadioPacket(NamedTuple):
    """One control step's commands on their way to the robots (arrays by robot index).

    The kick modes are in its structure: ``armed`` robots kick ON_CONTACT, ``kick_now`` ones
    IMMEDIATE; any other robot does not kick."""

    arrival: int  #: physics step at which it reaches the robots
    motion: np.ndarray  #: (n, 3) forward, left [m/s], angular [rad/s]
    kick_speed: np.ndarray  #: (n,) [m/s] commanded kick speed, clamped (0 without a kick)
    armed: np.ndarray  #: (n,) bool: ON_CONTACT, the kicker fires when the ball touches the face
    kick_now: list[int]  #: robots told to kick IMMEDIATE (if the ball is at the kicker when it arrives)
    lost: np.ndarray | None  #: (n,) bool: robots that do not receive it; None: all do


class CommandsInForce(NamedTuple):
    """What each robot executes until its next packet: the last one it received (an IMMEDIATE
    kick is done on arrival, so it is never in force)."""

    motion: np.ndarray  #: (n, 3) forward, left [m/s], angular [rad/s]
    kick_speed: np.ndarray  #: (n,) [m/s]
    armed: np.ndarray  #: (n,) bool: ON_CONTACT

    @classmethod
    def stopped(cls, n: int) -> "CommandsInForce":
        """Every robot standing still, kicker off (before the first packet)."""
        return cls(np.zeros((n, 3)), np.zeros(n), np.zeros(n, dtype=bool))


def unpack_arrays(c: CommandArrays, keys: list, max_kick: list[float], kmax: np.ndarray, stacklevel: int = 5) -> tuple:
    """(motion, kick speed, armed, kick_now) of a ``CommandArrays`` for the robots ``keys`` (by
    index; ``max_kick``/``kmax``: their profiles' max kick speeds [m/s]), checked, kick speeds
    clamped with a warning (``stacklevel`` as ``warnings.warn``'s, from here): the same as the
    ``RobotCommand``s it stands for. New arrays (a packet's arrays become the commands in force)."""
    n = len(keys)
    motion = np.asarray(c.motion, dtype=float)
    speed = np.asarray(c.kick_speed, dtype=float)
    mode = np.asarray(c.kick_mode)
    if motion.shape != (n, 3) or speed.shape != (n,) or mode.shape != (n,):
        raise InputError(f"CommandArrays for {n} robots must have motion ({n}, 3), kick_speed ({n},) and "
                         f"kick_mode ({n},), got {motion.shape}, {speed.shape}, {mode.shape}")
    if mode.dtype.kind not in "iu":
        raise InputError(f"CommandArrays kick_mode must be integer codes {MODE_CODES}, got dtype {mode.dtype}")
    code, out_motion, out_speed, armed, now, over = unpack_commands(motion, speed, mode.astype(np.int64), kmax)
    if code:
        what = {1: f"kick_mode must be integer codes {MODE_CODES} (NONE, IMMEDIATE, ON_CONTACT), got "
                   f"{mode.tolist()!r}",
                2: f"motion and kick_speed must be finite, got motion {motion.tolist()!r}, kick_speed "
                   f"{speed.tolist()!r}",
                3: f"kick_speed must be >= 0 m/s, got {speed.tolist()!r}"}[code]
        raise InputError(f"CommandArrays {what}")
    if over:
        for i in np.flatnonzero((speed > kmax) & (mode != CODE_NONE)).tolist():
            warnings.warn(f"kick speed {speed[i]:.2f} m/s for {keys[i][0]} {keys[i][1]} exceeds the profile's "
                          f"max_kick_speed {max_kick[i]:.2f} m/s; clamped", stacklevel=stacklevel)
    return out_motion, out_speed, armed, now.tolist()


class Radio:
    """The link from the teams to the simulated robots (one per simulator)."""

    def __init__(self, keys: list[tuple[str, int]], index: dict, max_kick: list[float], loss: float,
                 delay_steps: int) -> None:
        self.keys = keys  #: robot index -> (team, robot_id)
        self.n = len(keys)
        self.index = index  #: (team, robot_id) -> robot index
        self.max_kick = max_kick  #: [m/s] per robot index
        self._kmax = np.array(max_kick, dtype=float)
        self.loss = float(loss)  #: probability that a robot loses a packet
        self.delay_steps = int(delay_steps)  #: physics steps from sending to arrival
        self.queue: deque[RadioPacket] = deque()  #: packets on their way, by arrival
        self.sent = 0  #: robot commands (one per robot per step) that went over the radio
        self.lost = 0  #: of which were lost

    def send(self, commands, step: int, rng: np.random.Generator) -> None:
        """Queue the commands given at physics step ``step`` (robots without one are told to stop);
        which robots lose them is one uniform draw per robot (one pass over the commands: this runs
        every control step). ``commands``: ``RobotCommand``s, or one ``CommandArrays`` for all robots."""
        if type(commands) is CommandArrays:
            motion, speed, armed, kick_now = self._from_arrays(commands)
        else:
            motion, speed, armed, kick_now = self._from_commands(commands)
        self._queue_packet(step, motion, speed, armed, kick_now, rng)

    def _from_commands(self, commands) -> tuple:
        """(motion, kick speed, armed, kick_now) of a sequence of ``RobotCommand``."""
        n = self.n
        if not isinstance(commands, (list, tuple)):
            commands = list(commands)
        kick_now: list[int] = []
        if not commands:
            return np.zeros((n, 3)), np.zeros(n), np.zeros(n, dtype=bool), kick_now
        RC = RobotCommand
        if len(set(map(type, commands))) != 1 or type(commands[0]) is not RC:
            for c in commands:
                if not isinstance(c, RC):
                    raise InputError(f"commands must be RobotCommand, got {type(c).__name__}")
        n3, n4 = 3 * n, 4 * n
        flat = [0.0] * (5 * n)  # one list, one array: motion (3 per robot), kick speeds, armed (1.0)
        idx = []
        index = self.index
        kmax = self.max_kick
        try:
            # the fields read in C (attrgetter), one tuple per command
            for team, rid, fwd, left, ang, km, ks in map(_FIELDS, commands):
                i = index[(team, rid)]
                idx.append(i)
                j = 3 * i
                flat[j] = fwd
                flat[j + 1] = left
                flat[j + 2] = ang
                if km is not _NONE:
                    if ks > kmax[i]:
                        warnings.warn(f"kick speed {ks:.2f} m/s for {team} {rid} exceeds the "
                                      f"profile's max_kick_speed {kmax[i]:.2f} m/s; clamped", stacklevel=4)
                        ks = kmax[i]
                    flat[n3 + i] = ks
                    if km is _IMMEDIATE:
                        kick_now.append(i)
                    else:
                        flat[n4 + i] = 1.0
        except KeyError:
            c = commands[len(idx)]
            raise InputError(f"unknown robot {c.team!r} {c.robot_id!r}; the simulator has "
                             f"{sorted(index)}") from None
        if len(set(idx)) != len(idx):
            i = next(i for i in idx if idx.count(i) > 1)
            raise InputError(f"two commands for {self.keys[i][0]} {self.keys[i][1]} in one step; "
                             f"expected at most one")
        a = np.array(flat, float)
        if len(kick_now) > 1:
            kick_now.sort()  # by robot index, as the kicks draw their errors from the generator
        return a[:n3].reshape(n, 3), a[n3:n4], a[n4:] != 0.0, kick_now

    def _from_arrays(self, c: "CommandArrays") -> tuple:
        return unpack_arrays(c, self.keys, self.max_kick, self._kmax)

    def _queue_packet(self, step: int, motion, speed, armed, kick_now: list[int], rng: np.random.Generator) -> None:
        n = self.n
        lost = None
        if self.loss > 0.0 and n:
            lost = rng.random(n) < self.loss
            nl = int(np.count_nonzero(lost))
            if nl == 0:
                lost = None
            else:
                self.lost += nl
        self.sent += n
        # tuple.__new__: the record without the NamedTuple's Python-level __new__ (one per step)
        self.queue.append(_new(RadioPacket, (step + self.delay_steps, motion, speed, armed, kick_now, lost)))

    def receive(self, packet: RadioPacket, held: CommandsInForce) -> tuple[CommandsInForce, list[int]]:
        """The commands in force once ``packet`` arrives, and the robots told to kick now (IMMEDIATE).

        The packet's arrays become the commands in force (a packet arrives once)."""
        _, motion, speed, armed, kick_now, lost = packet  # unpacked: a NamedTuple's fields are slow to read one by one
        if lost is not None:  # a robot whose packet is lost keeps what it had (no IMMEDIATE in it)
            held_motion, held_speed, held_armed = held
            np.copyto(motion, held_motion, where=lost[:, None])
            np.copyto(speed, held_speed, where=lost)
            np.copyto(armed, held_armed, where=lost)
            if kick_now:
                kick_now = [i for i in kick_now if not lost[i]]
        return _new(CommandsInForce, (motion, speed, armed)), kick_now
