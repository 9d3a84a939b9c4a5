"""docs/jobs.md is run: every ``$ wrprofile ...`` line and every Python block, job by job."""

from __future__ import annotations

import os
import re
import shlex
from pathlib import Path

import pytest

from wrprofile.cli import main

ROOT = Path(__file__).resolve().parents[1]
PAGE = ROOT / "docs" / "jobs.md"


def _jobs() -> dict[str, list[tuple[str, str]]]:
    """Heading -> [("console" | "python", text)] in page order."""
    jobs: dict[str, list[tuple[str, str]]] = {}
    current = None
    for part in re.split(r"^(## .*)$", PAGE.read_text(encoding="utf-8"), flags=re.M):
        if part.startswith("## "):
            current = part[3:].strip()
            jobs[current] = []
        elif current is not None:
            for lang, body in re.findall(r"```(console|python)\n(.*?)```", part, flags=re.S):
                jobs[current].append((lang, body))
    return jobs


JOBS = _jobs()


def test_the_page_has_the_six_jobs_with_commands_and_python():
    assert len(JOBS) == 6
    for name, blocks in JOBS.items():
        langs = {lang for lang, _ in blocks}
        assert langs == {"console", "python"}, name


@pytest.fixture()
def in_checkout_copy(tmp_path, monkeypatch):
    """A working directory where ``data/`` is the repository's data folder (read in place)."""
    os.symlink(ROOT / "data", tmp_path / "data")
    monkeypatch.chdir(tmp_path)
    return tmp_path


@pytest.mark.parametrize("job", list(JOBS), ids=[f"job{i + 1}" for i in range(len(JOBS))])
def test_job_runs(job, in_checkout_copy, capsys, recwarn):
    for lang, body in JOBS[job]:
        if lang == "console":
            for line in body.splitlines():
                if not line.startswith("$ "):
                    continue
                argv = shlex.split(line[2:])
                assert argv[0] == "wrprofile"
                code = main(argv[1:])
                assert code == 0, (line, capsys.readouterr())
        else:
            exec(compile(body, f"{PAGE.name}: {job}", "exec"), {"__name__": "__jobs__"})
    # every table written loads with a bare read_csv and has its sidecar
    import pandas as pd

    for csv in in_checkout_copy.glob("*.csv"):
        pd.read_csv(csv)
        if csv.name != "fleet.csv":  # the fleet table is written by wrprofile.batch (no sidecar yet)
            assert csv.with_name(csv.name + ".json").is_file(), csv


def test_every_image_in_docs_img_is_referenced():
    """No orphan figures: each file of docs/img is shown by a page of docs/ or by the README."""
    pages = [ROOT / "README.md", *sorted((ROOT / "docs").glob("*.md"))]
    text = "\n".join(p.read_text(encoding="utf-8") for p in pages)
    orphans = [f.name for f in sorted((ROOT / "docs" / "img").iterdir()) if f"img/{f.name}" not in text]
    assert orphans == []
