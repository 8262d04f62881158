"""The append-only journal of finished trials (JSON lines), which makes a run resumable.

The first line is a header naming the scenario's fingerprint; every further line is one
finished trial, keyed by its index, written and flushed (and fsync'ed) as soon as the trial
ends. A run that is killed loses at most the trials that were still running; a torn last line
(killed mid-write) is dropped when the journal is opened again. Trials already in the journal
are never run again, and a trial index that appears twice is kept once.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
from pathlib import Path

from .. import __version__
from ..errors import ConfigError
from ..scenario import Scenario

FORMAT = "sslcombo-trials"
VERSION = 1


#: package parts that do not decide a trial's result, left out of ``code_hash``: the experiments
#: package itself except the trial's record (the referee in ``runner`` classifies it; a parsed
#: scenario is in the fingerprint already), the viewer, the network protocols, the CLI
_NOT_IN_TRIALS = ("experiments/", "viewer/", "protocol/", "cli.py")
_IN_TRIALS = ("experiments/trials.py",)


@functools.lru_cache(maxsize=1)
def code_hash() -> str:
    """A hash of the package's source and data files that decide a trial's result.

    Trials run by different code are different experiments: a journal written by other code is
    not resumed (the error says so), so a result never mixes trials of two versions of the AI,
    the simulator or the classification. Result files, plots and the runner itself are left out,
    so changing them keeps the journals.
    """
    root = Path(__file__).resolve().parents[1]
    h = hashlib.sha256()
    for p in sorted(root.rglob("*")):
        rel = p.relative_to(root).as_posix()
        if not p.is_file() or p.suffix not in (".py", ".toml") or "__pycache__" in rel:
            continue
        if rel.startswith(_NOT_IN_TRIALS) and rel not in _IN_TRIALS:
            continue
        h.update(rel.encode())
        h.update(p.read_bytes())
    return h.hexdigest()[:16]


def fingerprint(scenario: Scenario) -> str:
    """A hash of everything that decides the trials' results: the scenario (less its trial
    count, name and source path), its seed and the sslcombo version."""
    d = scenario.to_dict()
    for key in ("trials", "source", "name"):
        d.pop(key, None)
    blob = json.dumps({"scenario": d, "version": __version__}, sort_keys=True, separators=(",", ":"))
    return hashlib.sha256(blob.encode()).hexdigest()[:32]


class Journal:
    """An open journal: ``done`` maps trial index -> record; ``append`` adds one."""

    def __init__(self, path: Path, fp: str, done: dict[int, dict], dropped: int, created: bool = False):
        self.path = path
        self.created = created  #: True when this open started a new journal (nothing resumed)
        self.fingerprint = fp
        self.done = done
        self.dropped = dropped  #: torn or duplicate lines dropped when it was opened
        self._fh = path.open("a", encoding="utf-8")

    @classmethod
    def open(cls, path: str | Path, scenario: Scenario, *, fresh: bool = False) -> "Journal":
        """Open (or create) the journal at ``path`` for ``scenario``.

        An existing journal of another scenario, seed or version is an error, unless ``fresh``,
        which starts it anew.
        """
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        fp = fingerprint(scenario)
        if fresh or not path.exists() or path.stat().st_size == 0:
            header = {"type": "header", "format": FORMAT, "version": VERSION, "fingerprint": fp,
                      "code": code_hash(), "scenario": scenario.to_dict(), "sslcombo": __version__}
            tmp = path.with_name(path.name + ".tmp")
            tmp.write_text(json.dumps(header) + "\n", encoding="utf-8")
            os.replace(tmp, path)
            return cls(path, fp, {}, 0, created=True)
        done, dropped = cls._read(path, fp, scenario)
        return cls(path, fp, done, dropped)

    @staticmethod
    def _read(path: Path, fp: str, scenario: Scenario) -> tuple[dict[int, dict], int]:
        raw = path.read_bytes()
        lines = raw.split(b"\n")
        good_end = 0
        done: dict[int, dict] = {}
        dropped = 0
        for n, line in enumerate(lines):
            last = n == len(lines) - 1
            if last and line == b"":
                break
            if last:  # a complete record always ends with a newline: this is a torn write of a killed run
                dropped += 1
                break
            try:
                obj = json.loads(line)
            except ValueError:
                raise ConfigError(f"journal {str(path)!r} line {n + 1} is not valid JSON; it is damaged "
                                  f"(delete it or run with --fresh)") from None
            if n == 0:
                if not (isinstance(obj, dict) and obj.get("format") == FORMAT and obj.get("version") == VERSION):
                    raise ConfigError(f"{str(path)!r} is not an sslcombo trial journal (format {FORMAT} v{VERSION})")
                if obj.get("fingerprint") != fp:
                    raise ConfigError(
                        f"journal {str(path)!r} holds trials of a different scenario, seed or sslcombo version "
                        f"than {scenario.name!r} (fingerprint {obj.get('fingerprint')} != {fp}); "
                        f"use --fresh to start over, or another --out directory")
                if obj.get("code") != code_hash():
                    raise ConfigError(
                        f"journal {str(path)!r} was written by different sslcombo code (source hash "
                        f"{obj.get('code')} != {code_hash()}); its trials cannot be mixed with new ones: "
                        f"use --fresh to start over, or another --out directory")
            else:
                if not (isinstance(obj, dict) and isinstance(obj.get("trial"), int)):
                    raise ConfigError(f"journal {str(path)!r} line {n + 1} is not a trial record")
                if obj["trial"] in done:
                    dropped += 1
                else:
                    done[obj["trial"]] = obj
            good_end += len(line) + 1
        if good_end < len(raw):
            with path.open("r+b") as fh:
                fh.truncate(good_end)
        return done, dropped

    def append(self, record: dict) -> None:
        """Write one finished trial and force it to disk."""
        idx = record["trial"]
        if idx in self.done:
            return
        self._fh.write(json.dumps(record, separators=(",", ":"), allow_nan=False) + "\n")
        self._fh.flush()
        os.fsync(self._fh.fileno())
        self.done[idx] = record

    def close(self) -> None:
        self._fh.close()

    def __enter__(self) -> "Journal":
        return self

    def __exit__(self, *exc) -> None:
        self.close()
