"""Online adaptation in ``sslcombo ai --adapt FILE``: what the networked AI learns from its kicks, kept in FILE.

The same store (``adapt.store``: one state per test bed) and the same learning as the embedded
runner's ``--adapt``: ``adapt.observer.KickObserver`` is fed every tick with the world state the
AI played on, the ball detections its world model logged and the commands that went out on the
wire (after ``KickGate``); each kick it measures updates ``adapt.learner.Adaptation``. The AI
plays an *episode* on the state it started it with; at the next episode its beliefs are rebuilt
from what was learnt (``Adaptation.adapted``), as the embedded runner rebuilds them between
trials. On the network an episode ends when the referee stops play after it ran (STOP, HALT, a
timeout), when the world model starts afresh (a new side or field) and when the process ends;
the next begins when play resumes. The state is written to FILE (atomically, the other beds'
states kept) at every episode's end, on exit and every ``save_every`` seconds of wall time.
"""

from __future__ import annotations

import logging
import time
from collections import Counter
from dataclasses import dataclass, field

from ..adapt import store
from ..adapt.learner import Adaptation
from ..adapt.observer import KickObserver
from ..calibration.beliefs import Beliefs

log = logging.getLogger("sslcombo.protocol")

SAVE_EVERY = 10.0  #: [s] of wall time between periodic saves


@dataclass
class TeamAdaptation:
    """The networked AI's learning: the state of bed ``bed`` in ``path``; see the module docstring.

    ``robots``: our robot ids the state starts with; ``kicker_face`` [m] (kicker offset + ball
    radius) and the profile's limits for the actuation."""

    path: str
    bed: str
    robots: tuple[int, ...]
    kicker_face: float
    max_kick_speed: float
    max_speed: float
    team: str = "blue"
    save_every: float = SAVE_EVERY
    state: Adaptation | None = None
    observer: KickObserver | None = None
    episodes: int = 0  #: episodes started
    loaded: dict | None = None  #: the state's summary as read from the file (None: a new bed)
    verdicts: list = field(default_factory=list)
    skipped: Counter = field(default_factory=Counter)  #: kicks that gave no observation, by reason
    _last_save: float = field(default_factory=time.monotonic)

    def beliefs(self, base: Beliefs) -> Beliefs:
        """What the AI believes at the start of an episode: ``base`` with what was learnt (the state
        is read from the file the first time, or started from ``base``)."""
        if self.state is None:
            states = store.load(self.path)
            self.state = states.get(self.bed)
            if self.state is None:
                self.state = Adaptation.from_beliefs(base.redirect, base.actuation, self.robots)
            else:
                self.loaded = self.state.summary()
            log.info("adaptation: bed %r in %s, %s", self.bed, self.path,
                     f"{self.state.accepted} kicks learnt before" if self.loaded else "a new bed")
        adapted = self.state.adapted(base, max_kick_speed=self.max_kick_speed, max_speed=self.max_speed)
        self.observer = KickObserver(adapted.ball, self.kicker_face, team=self.team)
        self.episodes += 1
        return adapted

    def tick(self, world, detections, commands) -> None:
        """One tick of the AI: the kicks measured now update the state; a periodic save."""
        if self.observer is None:
            return
        for k in self.observer.tick(world, detections, commands):
            self.verdicts.append(self.state.observe(k))
        if time.monotonic() - self._last_save >= self.save_every:
            self.save()

    def end_episode(self, detections) -> None:
        """The episode ended: fit the pending kick with what was seen, and save."""
        if self.observer is not None:
            for k in self.observer.flush(detections):
                self.verdicts.append(self.state.observe(k))
            self.skipped.update(self.observer.skipped)
            self.observer = None
        self.save()

    def save(self) -> None:
        """Write the state into the file (the other beds' states as they are there now)."""
        self._last_save = time.monotonic()
        if self.state is None:
            return
        states = store.load(self.path)
        states[self.bed] = self.state
        store.save(states, self.path)

    def summary(self) -> dict:
        """For the AI's summary: the bed, the file, what was learnt, this run's verdicts."""
        return {"file": str(self.path), "bed": self.bed, "episodes": self.episodes, "loaded": self.loaded,
                "learnt": None if self.state is None else self.state.summary(),
                "kicks": sum(v["accepted"] for v in self.verdicts), "rejected": sum(not v["accepted"] for v in self.verdicts),
                "skipped": dict(self.skipped + (self.observer.skipped if self.observer is not None else Counter()))}
