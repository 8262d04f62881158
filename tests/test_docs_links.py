"""Every relative link and every ``docs/*.md`` named in the README and the docs points at a file that exists."""

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_docs_name_only_files_that_exist():
    missing = []
    for md in [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]:
        text = md.read_text(encoding="utf-8")
        for target in re.findall(r"\]\(([^)#\s]+)(?:#[^)]*)?\)", text):
            if re.match(r"[a-z]+:", target):
                continue  # a URL
            if not (md.parent / target).exists():
                missing.append(f"{md.relative_to(ROOT)} -> {target}")
        for named in re.findall(r"\bdocs/[\w.-]+\.md\b", text):
            if not (ROOT / named).exists():
                missing.append(f"{md.relative_to(ROOT)} names {named}")
    assert not missing, missing
