"""The results browser: the trials of a ``reproduce``/``run`` output folder, listed by outcome.

It reads the experiments' layout (``sslcombo.experiments``): each scenario's trials live in a
journal ``<out>/runs/<scenario>/trials.jsonl`` (a header line with the scenario, then one JSON
record per trial: ``trial``, ``seed``, ``cls``, ``outcome``, ``failure``, ``recording``...) and
the recorded trials in ``<run dir>/recordings/<name>``. A trial with a recording replays from
it; one without is re-run from the journal's scenario and the trial's seed with
``run_episode(..., record=True)`` (the runs are deterministic). Loose recording files
(``sslcombo episode`` output) in the folder are listed too.

Trials are named by ids made here (``<run>/<index>``, ``file:<name>``); a page can only open
an id from the listing, never a path of its choosing.
"""

from __future__ import annotations

import json
import logging
from dataclasses import dataclass
from pathlib import Path

from ..errors import ConfigError, SslComboError
from ..recording import RecordingError
from ..scenario import OpponentSpec, Placement, Scenario, Speeds, validate
from .sources import RecordingSource, recording_timeline
from .timeline import Timeline

log = logging.getLogger("sslcombo.viewer")

JOURNAL_NAME = "trials.jsonl"  #: as in sslcombo.experiments.montecarlo
RECORDINGS_DIR = "recordings"
MAX_JOURNALS = 200
MAX_LOOSE_RECORDINGS = 200
MAX_DEPTH = 4


@dataclass(frozen=True, slots=True)
class Trial:
    id: str
    outcome: str  #: the trial's class: "success", a failure class, "unclassified", "error", or the recording's outcome
    label: str
    recording: Path | None  #: file to replay, None: re-run
    scenario: dict | None = None  #: the journal header's scenario (``Scenario.to_dict()``) for a re-run
    seed: int | None = None
    expected: str | None = None  #: the journal's outcome, checked against a re-run


def scenario_from_dict(d: dict) -> Scenario:
    """The Scenario that ``Scenario.to_dict()`` described (as journals and result files keep it)."""
    try:
        att = {k: Placement(float(v[0]), float(v[1]), None if v[2] is None else float(v[2]))
               for k, v in d["attackers"].items()}
        opp = tuple(OpponentSpec(o["kind"], Placement(float(o["start"][0]), float(o["start"][1]),
                                                      None if o["start"][2] is None else float(o["start"][2])))
                    for o in d["opponents"])
        sp = d["speeds"]
        s = Scenario(name=str(d["name"]), description="", field_name=d["field"], profile=d["profile"],
                     opponent_profile=d["opponent_profile"], speed_limit=d["speed_limit"], vision=d["vision"],
                     b_control=d["b_control"], play=d["play"], positioning=d["positioning"], attackers=att,
                     opponents=opp, speeds=Speeds(float(sp["pass"]), float(sp["redirect"]), float(sp["shot"])),
                     trials=int(d["trials"]), seed=int(d["seed"]), jitter=float(d["jitter"]),
                     timeout=float(d["timeout"]), source=str(d.get("source", "")))
    except (KeyError, TypeError, ValueError, IndexError) as exc:
        raise ConfigError(f"the journal's scenario is incomplete or malformed ({type(exc).__name__}: {exc})") from None
    validate(s)
    return s


def _read_journal(path: Path) -> tuple[dict | None, list[dict], int]:
    """(header, trial records, unreadable lines) of a journal; a torn last line is skipped."""
    header, records, bad = None, [], 0
    with path.open("r", encoding="utf-8", errors="replace") as fh:
        for n, line in enumerate(fh):
            line = line.strip()
            if not line:
                continue
            try:
                obj = json.loads(line)
            except json.JSONDecodeError:
                bad += 1
                continue
            if n == 0 and isinstance(obj, dict) and obj.get("type") == "header":
                header = obj
            elif isinstance(obj, dict) and isinstance(obj.get("trial"), int):
                records.append(obj)
            else:
                bad += 1
    return header, records, bad


def _walk(root: Path, name: str, depth: int = 0):
    """Files called ``name`` under ``root`` (breadth limited to MAX_DEPTH, symlinks not followed)."""
    if depth > MAX_DEPTH:
        return
    try:
        entries = sorted(root.iterdir())
    except OSError:
        return
    for e in entries:
        if e.is_symlink():
            continue
        if e.is_file() and e.name == name:
            yield e
        elif e.is_dir():
            yield from _walk(e, name, depth + 1)


class ResultsFolder:
    """The trials found in an output folder, and how to open each."""

    def __init__(self, folder: str | Path) -> None:
        self.folder = Path(folder)
        if not self.folder.is_dir():
            raise ConfigError(f"results folder {str(self.folder)!r} is not a directory")
        self.trials: dict[str, Trial] = {}
        self.problems: list[str] = []
        self._scan()

    def _scan(self) -> None:
        covered: set[Path] = set()
        journals = list(_walk(self.folder, JOURNAL_NAME))[:MAX_JOURNALS]
        for jp in journals:
            run = jp.parent.relative_to(self.folder).as_posix() if jp.parent != self.folder else jp.parent.name
            try:
                header, records, bad = _read_journal(jp)
            except OSError as exc:
                self.problems.append(f"{jp}: cannot read ({exc.strerror})")
                continue
            if bad:
                self.problems.append(f"{jp}: {bad} unreadable lines skipped")
            scenario = header.get("scenario") if isinstance(header, dict) else None
            name = scenario.get("name", run) if isinstance(scenario, dict) else run
            rec_dir = jp.parent / RECORDINGS_DIR
            for r in sorted(records, key=lambda r: r["trial"]):
                rec_name = r.get("recording")
                rec_path = None
                if isinstance(rec_name, str) and "/" not in rec_name and "\\" not in rec_name:
                    p = rec_dir / rec_name
                    if p.is_file():
                        rec_path = p
                        covered.add(p.resolve())
                cls = str(r.get("cls") or r.get("outcome") or "unclassified")
                how = "recorded" if rec_path else "re-run"
                tid = f"{run}/{r['trial']}"
                self.trials[tid] = Trial(tid, cls, f"{name} #{r['trial']} ({how})", rec_path,
                                         scenario if isinstance(scenario, dict) else None,
                                         r.get("seed") if isinstance(r.get("seed"), int) else None,
                                         r.get("outcome") if isinstance(r.get("outcome"), str) else None)
        loose = 0
        for pattern in ("*.json", "*.json.gz"):
            for p in sorted(self.folder.rglob(pattern)):
                if loose >= MAX_LOOSE_RECORDINGS or p.resolve() in covered or p.is_symlink():
                    continue
                if len(p.relative_to(self.folder).parts) > MAX_DEPTH + 1:
                    continue
                try:
                    tl = RecordingSource(p).open()
                except RecordingError as exc:
                    if _looks_like_recording(p):
                        self.problems.append(str(exc))
                    continue
                loose += 1
                rel = p.relative_to(self.folder).as_posix()
                tid = f"file:{rel}"
                meta = tl.meta
                self.trials[tid] = Trial(tid, str(meta.get("outcome", "unknown")),
                                         f"{rel} ({meta.get('scenario', '?')}, seed {meta.get('seed', '?')})", p)

    def has(self, trial_id: str) -> bool:
        return trial_id in self.trials

    def listing(self) -> dict:
        """The message that lists the trials, by outcome, then by run and trial number (#2 before #10)."""
        items = sorted(self.trials.values(), key=lambda t: (t.outcome != "success", t.outcome, *trial_order(t.id)))
        runs: dict[str, list[int]] = {}
        for t in self.trials.values():
            if not t.id.startswith("file:"):
                r = runs.setdefault(t.id.rsplit("/", 1)[0], [0, 0])
                r[0] += 1
                r[1] += t.recording is not None
        return {"type": "trials", "folder": self.folder.name,
                "trials": [{"id": t.id, "outcome": t.outcome, "label": t.label, "recorded": t.recording is not None,
                            **({"seed": str(t.seed)} if t.seed is not None else {})}
                           for t in items],
                "runs": [{"run": k, "trials": v[0], "recorded": v[1]} for k, v in sorted(runs.items())],
                "problems": self.problems[:20]}

    def opening_text(self, trial_id: str) -> str:
        t = self.trials[trial_id]
        return f"loading {t.label}…" if t.recording else f"re-running {t.label} (no recording was saved)…"

    def open(self, trial_id: str) -> Timeline:
        """The timeline of a trial (blocking: reads a file or re-runs the episode)."""
        t = self.trials[trial_id]
        if t.recording is not None:
            tl = RecordingSource(t.recording).open()
            tl.name = t.label
        elif t.scenario is None or t.seed is None:
            raise ConfigError(f"trial {trial_id} has no recording and its journal lacks the scenario or seed")
        else:
            tl = rerun(scenario_from_dict(t.scenario), t.seed, t.label, t.expected)
        tl.meta = {**tl.meta, "class": t.outcome}  # the header names the outcome as the list does
        return tl


def rerun(scenario: Scenario, seed: int, label: str, expected: str | None = None) -> Timeline:
    """Re-run one episode with a recording; warn (in the timeline's meta) if its outcome differs."""
    try:
        from ..runner.episode import run_episode
    except ImportError as exc:
        raise ConfigError(f"cannot re-run the trial: the episode runner is not available ({exc})") from None
    try:
        res = run_episode(scenario, seed, record=True)
    except SslComboError:
        raise
    if res.recording is None:
        raise ConfigError("the episode runner returned no recording")
    tl = recording_timeline(res.recording, label)
    if expected is not None and res.outcome != expected:
        msg = f"re-run gave outcome {res.outcome!r}, the journal says {expected!r} (another sslcombo version?)"
        log.warning("%s: %s", label, msg)
        tl.meta = {**tl.meta, "warning": msg}
    return tl


def trial_order(trial_id: str) -> tuple:
    """Sort key of a trial id: its run, then its trial number as a number (``run/2`` before ``run/10``)."""
    run, _, n = trial_id.rpartition("/")
    return (run, int(n), "") if n.isdigit() else (run, -1, n)


def _looks_like_recording(p: Path) -> bool:
    """True when the file claims to be a recording (so a failure to load it is worth reporting)."""
    try:
        with p.open("rb") as fh:
            head = fh.read(200)
    except OSError:
        return False
    return head[:2] == b"\x1f\x8b" or b"sslcombo-recording" in head
