"""Trial seeds and the resumable journal."""

import json

import numpy as np
import pytest

from sslcombo.errors import ConfigError
from sslcombo.experiments.journal import Journal, fingerprint
from sslcombo.experiments.trials import trial_seed
from sslcombo.scenario import load_scenario


def test_trial_seed_matches_seedsequence_spawn_and_ignores_count():
    for n in (5, 50):
        kids = np.random.SeedSequence(7).spawn(n)
        for i in range(5):
            assert trial_seed(7, i) == int(kids[i].generate_state(1, np.uint64)[0] >> np.uint64(1))
    seeds = [trial_seed(7, i) for i in range(1000)]
    assert len(set(seeds)) == 1000
    assert trial_seed(8, 0) != trial_seed(7, 0)
    with pytest.raises(ConfigError):
        trial_seed(-1, 0)


def _rec(i):
    return {"trial": i, "seed": trial_seed(1, i), "cls": "success", "outcome": "goal"}


def test_journal_resume_drops_torn_line_and_duplicates(tmp_path):
    s = load_scenario("experiment-1")
    p = tmp_path / "j.jsonl"
    with Journal.open(p, s) as j:
        for i in (0, 2, 1):
            j.append(_rec(i))
        j.append(_rec(1))  # ignored: already there
    text = p.read_text()
    assert text.count('"trial"') == 3
    # a duplicate written by another process, then a torn last line (killed mid-write)
    with p.open("a") as fh:
        fh.write(json.dumps(_rec(2)) + "\n")
        fh.write('{"trial": 3, "se')
    j = Journal.open(p, s)
    assert sorted(j.done) == [0, 1, 2]
    assert j.dropped == 2
    j.append(_rec(3))
    j.close()
    j = Journal.open(p, s)
    assert sorted(j.done) == [0, 1, 2, 3] and j.dropped == 1  # the old duplicate line is still there
    j.close()
    for line in p.read_text().splitlines():
        json.loads(line)  # the torn line was cut off, every line parses


def test_journal_refuses_other_scenario_unless_fresh(tmp_path):
    s1, s3 = load_scenario("experiment-1"), load_scenario("experiment-3")
    assert fingerprint(s1) != fingerprint(s3)
    assert fingerprint(s1) == fingerprint(s1.with_(trials=7, name="renamed"))  # count and name do not matter
    p = tmp_path / "j.jsonl"
    with Journal.open(p, s1) as j:
        j.append(_rec(0))
    with pytest.raises(ConfigError, match="different scenario"):
        Journal.open(p, s3)
    with Journal.open(p, s3, fresh=True) as j:
        assert j.done == {}


def test_journal_damaged_middle_line_is_an_error(tmp_path):
    s = load_scenario("experiment-1")
    p = tmp_path / "j.jsonl"
    with Journal.open(p, s) as j:
        j.append(_rec(0))
    with p.open("a") as fh:
        fh.write("garbage\n" + json.dumps(_rec(1)) + "\n")
    with pytest.raises(ConfigError, match="damaged"):
        Journal.open(p, s)


def test_journal_of_other_code_is_not_resumed(tmp_path):
    s = load_scenario("experiment-1")
    p = tmp_path / "j.jsonl"
    with Journal.open(p, s) as j:
        j.append(_rec(0))
    lines = p.read_text().splitlines()
    header = json.loads(lines[0])
    header["code"] = "0000000000000000"  # as if written before the AI changed
    p.write_text("\n".join([json.dumps(header), *lines[1:]]) + "\n")
    with pytest.raises(ConfigError, match="different sslcombo code"):
        Journal.open(p, s)
