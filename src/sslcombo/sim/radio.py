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

import warnings
from collections import deque
from typing import NamedTuple

import numpy as np

from ..errors import InputError
from ..frames import KickMode, RobotCommand

_NONE, _IMMEDIATE = KickMode.NONE, KickMode.IMMEDIATE
_new = tuple.__new__  # builds a NamedTuple from a tuple of its fields, in C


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


class Radio:
    """The link from the teams to the simulated robots (one per simulator)."""

    def __init__(self, keys: list[tuple[str, int]], index: dict, max_kick: list[float], loss: float,
                 delay_steps: int) -> None:
        self.keys = keys  #: robot index -> (team, robot_id)
        self.n = len(keys)
        self.index = index  #: (team, robot_id) -> robot index
        self.max_kick = max_kick  #: [m/s] per robot index
        self.loss = float(loss)  #: probability that a robot loses a packet
        self.delay_steps = int(delay_steps)  #: physics steps from sending to arrival
        self.queue: deque[RadioPacket] = deque()  #: packets on their way, by arrival
        self.sent = 0  #: robot commands (one per robot per step) that went over the radio
        self.lost = 0  #: of which were lost

    def send(self, commands, step: int, rng: np.random.Generator) -> None:
        """Queue the commands given at physics step ``step`` (robots without one are told to stop);
        which robots lose them is one uniform draw per robot (one pass over the commands: this runs
        every control step)."""
        n = self.n
        if not isinstance(commands, (list, tuple)):
            commands = list(commands)
        kick_now: list[int] = []
        if commands:
            n3, n4 = 3 * n, 4 * n
            flat = [0.0] * (5 * n)  # one list, one array: motion (3 per robot), kick speeds, armed (1.0)
            idx = []
            index = self.index
            kmax = self.max_kick
            RC = RobotCommand
            try:
                for c in commands:
                    if type(c) is not RC and not isinstance(c, RC):
                        raise InputError(f"commands must be RobotCommand, got {type(c).__name__}")
                    i = index[(c.team, c.robot_id)]
                    idx.append(i)
                    j = 3 * i
                    flat[j] = c.forward
                    flat[j + 1] = c.left
                    flat[j + 2] = c.angular
                    km = c.kick_mode
                    if km is not _NONE:
                        ks = c.kick_speed
                        if ks > kmax[i]:
                            warnings.warn(f"kick speed {ks:.2f} m/s for {c.team} {c.robot_id} exceeds the "
                                          f"profile's max_kick_speed {kmax[i]:.2f} m/s; clamped", stacklevel=3)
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
            motion, speed, armed = a[:n3].reshape(n, 3), a[n3:n4], a[n4:] != 0.0
            if len(kick_now) > 1:
                kick_now.sort()  # by robot index, as the kicks draw their errors from the generator
        else:
            motion, speed, armed = np.zeros((n, 3)), np.zeros(n), np.zeros(n, dtype=bool)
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
