"""Progress of a Monte Carlo run: a rich bar on a terminal, plain lines with a time estimate elsewhere.

When stdout is not a terminal (a log file, CI, ``| tee``) a live bar would print only at the
end, so ``TrialProgress`` prints one line at most every ``PLAIN_PERIOD`` seconds (and at each
tenth of the run): trials done of all, goals, time so far and the estimated time left. On both,
once the first wave of trials (one per worker) has finished, it prints the estimated time of
the whole run, so a long run says how long it will take before it takes it.
"""

from __future__ import annotations

import sys
import time

PLAIN_PERIOD = 15.0  #: [s] at most this long between two plain progress lines


def duration_text(seconds: float) -> str:
    """``42 s``, ``3 min 05 s``, ``2 h 07 min``: a duration for people."""
    s = max(0, int(round(seconds)))
    if s < 60:
        return f"{s} s"
    if s < 3600:
        return f"{s // 60} min {s % 60:02d} s"
    return f"{s // 3600} h {s % 3600 // 60:02d} min"


class TrialProgress:
    """Counts finished trials of one scenario and reports them (``advance``; ``close`` at the end).

    ``total``: trials asked for; ``done``/``goals``: those already in the journal; ``todo``:
    trials this run will run; ``workers``: how many run at once (for the first estimate).
    ``stream``: where to write (default stdout); ``live``: force the bar (True) or plain lines
    (False) instead of asking the stream whether it is a terminal; ``clock``: for tests.
    """

    def __init__(self, label: str, total: int, *, done: int = 0, goals: int = 0, todo: int | None = None,
                 workers: int = 1, stream=None, live: bool | None = None, clock=time.monotonic) -> None:
        self.label = label
        self.total = total
        self.done = done
        self.goals = goals
        self.todo = total - done if todo is None else todo
        self.workers = max(1, workers)
        self.stream = stream if stream is not None else sys.stdout
        self.clock = clock
        self.start = clock()
        self.new = 0  # trials finished by this run
        self.estimated = False
        self.last_line = self.start
        self.last_tenth = 10 * done // max(1, total)
        isatty = getattr(self.stream, "isatty", None)
        self.live = bool(isatty and isatty()) if live is None else live
        self.bar = None
        if self.live:
            from rich.console import Console
            from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeRemainingColumn

            self.bar = Progress(TextColumn("{task.description}"), BarColumn(), MofNCompleteColumn(),
                                TextColumn("[dim]{task.fields[ok]} goals"), TimeRemainingColumn(), transient=False,
                                console=Console(file=self.stream))
            self.bar.start()
            self.task = self.bar.add_task(label, total=total, completed=done, ok=goals)
        else:
            self._line(f"{label}: {todo_text(self.todo, total)} on {self.workers} worker(s)")

    # -- reporting -----------------------------------------------------------------------------
    def _line(self, text: str) -> None:
        if self.bar is not None:
            self.bar.console.print(text, highlight=False)
        else:
            print(text, file=self.stream, flush=True)

    def left(self) -> float | None:
        """[s] estimated time until every trial of this run has finished (None before any did)."""
        if self.new == 0:
            return None
        per_trial = (self.clock() - self.start) / self.new
        return per_trial * (self.todo - self.new)

    def advance(self, goal: bool) -> None:
        """One more trial finished (``goal``: it was a success)."""
        self.done += 1
        self.new += 1
        self.goals += bool(goal)
        now = self.clock()
        if not self.estimated and self.new >= min(self.workers, self.todo) and self.new < self.todo:
            self.estimated = True
            whole = (now - self.start) / self.new * self.todo
            self._line(f"{self.label}: estimated {duration_text(whole)} for {self.todo} trials "
                       f"(from the first {self.new}; {duration_text(self.left())} left)")
        if self.bar is not None:
            self.bar.update(self.task, advance=1, ok=self.goals)
            return
        tenth = 10 * self.done // max(1, self.total)
        if tenth > self.last_tenth or now - self.last_line >= PLAIN_PERIOD or self.new == self.todo:
            self.last_tenth = tenth
            self.last_line = now
            left = self.left()
            tail = "done" if self.new == self.todo else f"about {duration_text(left)} left"
            self._line(f"{self.label}: {self.done}/{self.total} trials, {self.goals} goals, "
                       f"{duration_text(now - self.start)} so far, {tail}")

    def close(self) -> None:
        if self.bar is not None:
            self.bar.stop()
            self.bar = None


def todo_text(todo: int, total: int) -> str:
    if todo == total:
        return f"running {total} trials"
    return f"running {todo} trials ({total - todo} of {total} already in the journal)"
