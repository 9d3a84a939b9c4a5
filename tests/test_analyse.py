"""``wrprofile analyse``, the report folder and the conicity map."""

from __future__ import annotations

import base64
import json
import os
import re
import resource
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pandas as pd
import pytest

from wrprofile.cli import main

REPO = Path(__file__).resolve().parents[1]


class _Links(HTMLParser):
    """Collects the structure of a report: tags, ids, image sources and link targets."""

    def __init__(self):
        super().__init__()
        self.tags, self.ids, self.images, self.links, self.stack = [], set(), [], [], []
        self.decl = None

    def handle_decl(self, decl):
        self.decl = decl

    def handle_starttag(self, tag, attrs):
        a = dict(attrs)
        self.tags.append(tag)
        if "id" in a:
            self.ids.add(a["id"])
        if tag == "img":
            self.images.append(a)
        if tag == "a" and "href" in a:
            self.links.append(a["href"])


def check_report(folder: Path) -> _Links:
    """The HTML structure of ``folder/report.html`` and every image and link resolving (no browser)."""
    text = (folder / "report.html").read_text(encoding="utf-8")
    p = _Links()
    p.feed(text)
    assert p.decl and p.decl.lower() == "doctype html"
    for tag in ("html", "head", "title", "style", "body", "main", "h1", "h2", "table", "figure", "img"):
        assert tag in p.tags, tag
    assert "<script" not in text.lower()  # nothing to run
    assert not re.search(r"""(src|href)=["'](https?:)?//""", text), "the report must not load anything remote"
    for img in p.images:
        src = img["src"]
        assert img.get("alt")
        if src.startswith("data:image/png;base64,"):
            assert base64.b64decode(src.split(",", 1)[1])[:8] == b"\x89PNG\r\n\x1a\n"
        else:
            assert (folder / src).is_file(), src
    assert p.links
    for href in p.links:
        if href.startswith("#"):
            assert href[1:] in p.ids, href
        else:
            assert (folder / href).is_file(), href
    return p


@pytest.fixture(scope="module")
def default_report(tmp_path_factory):
    """``wrprofile analyse`` with no argument, in an empty folder (in-process)."""
    import contextlib
    import io

    cwd = tmp_path_factory.mktemp("empty")
    old = os.getcwd()
    os.chdir(cwd)
    out = io.StringIO()
    try:
        with contextlib.redirect_stdout(out):
            assert main(["analyse"]) == 0
    finally:
        os.chdir(old)
    return cwd / "wrprofile-report", out.getvalue()


def test_default_analyse_writes_the_report(default_report):
    folder, text = default_report
    assert "report written to wrprofile-report/report.html" in text
    pngs = sorted(folder.glob("*.png"))
    assert len(pngs) >= 6
    for png in pngs:
        assert png.with_suffix(".svg").is_file()
        assert png.read_bytes()[:4] == b"\x89PNG"
    for stem in ("contact_table", "conicity", "hertz"):
        assert (folder / f"{stem}.csv").is_file()
    df = pd.read_csv(folder / "contact_table.csv")
    assert len(df) == 201 and "delta_r_mm" in df.columns
    c = pd.read_csv(folder / "conicity.csv")
    assert {"amplitude_mm", "tan_gamma_e", "tan_gamma_e_harmonic", "tan_gamma_e_quick"} <= set(c.columns)
    assert not any(p.name.startswith(".") for p in folder.parent.iterdir())  # no temporary folder left
    p = check_report(folder)
    assert len(p.images) == len(pngs)  # every figure embedded


def test_report_content(default_report):
    folder, _ = default_report
    html = (folder / "report.html").read_text(encoding="utf-8")
    for needle in ("S1002", "60E1", "inclination 1:40", "gauge 1435 mm", "flange-back 1360 mm",
                   "loaded from the shipped standard profiles",  # provenance of the inputs
                   "EN 15302", "Klingel", "Hertz", "Unconfirmed choices", "wording unconfirmed",
                   "wrprofile analyse", "0.1.0", "contact-point migration"):
        assert needle in html, needle
    s = json.loads((folder / "summary.json").read_text())
    assert s["command"] == "wrprofile analyse" and s["reference_amplitude_mm"] == 3.0
    assert "<pre>wrprofile analyse</pre>" in html


def test_parquet_when_pyarrow(default_report):
    pytest.importorskip("pyarrow")
    folder, _ = default_report
    a = pd.read_parquet(folder / "contact_table.parquet")
    b = pd.read_csv(folder / "contact_table.csv")
    assert np.allclose(a["delta_r_mm"], b["delta_r_mm"], atol=1e-8)


def test_printed_conicity_equals_the_conicity_command(default_report, capsys):
    _, text = default_report
    m = re.search(r"3 mm: (\d\.\d{4})", text)
    assert main(["conicity"]) == 0
    row = re.search(r"^\s+3\.00\s+(\d\.\d{4})", capsys.readouterr().out, re.M)
    assert m and row and m.group(1) == row.group(1) == "0.1771"
    ref = re.search(r"at the reference amplitude 3 mm: (\d\.\d{4})", text)
    assert ref.group(1) == "0.1771"


def test_summary_values(default_report):
    """Values against the modules they come from (S1002/60E1 1:40: contact jump at ±0.226 mm,
    flange contact from ±6.26 mm, TG - SR = 1435 - 1360 - 2 x 32.5 = 10 mm)."""
    folder, text = default_report
    s = json.loads((folder / "summary.json").read_text())
    assert s["lateral_play_mm"] == pytest.approx(10.0, abs=1e-6)
    assert any(abs(abs(j["y_mm"]) - 0.226) < 0.001 for j in s["jumps"])
    assert s["curving"]["right_outer"]["flange_contact_y_mm"] == pytest.approx(6.26, abs=0.01)
    # smallest radius in pure rolling: 2 r0 e0 / Δr_before_flange
    d = s["curving"]["right_outer"]
    assert d["min_radius_pure_rolling_m"] * 1000 == pytest.approx(2 * 460 * 750 / d["delta_r_before_flange_mm"])
    h = s["hertz_centred"]
    assert h["p_max_left_mpa"] == pytest.approx(h["p_max_right_mpa"], rel=1e-9)
    assert 500 < h["p_max_right_mpa"] < 1200
    assert "nonlinearity parameter" in text and "smallest curve radius in pure rolling" in text


@pytest.mark.slow
def test_analyse_subprocess_in_an_empty_folder_under_30_s(tmp_path):
    """The acceptance: no argument, an empty folder, < 30 s (CPU of the child: the 2-core CI is shared)."""
    import time

    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    env = dict(os.environ, PYTHONPATH=str(REPO))
    r = subprocess.run([sys.executable, "-m", "wrprofile", "analyse"], cwd=tmp_path, capture_output=True, text=True,
                       env=env, timeout=300)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    assert r.returncode == 0, r.stderr
    assert r.stderr == ""  # no warnings, no progress bar when stderr is not a terminal
    assert cpu < 30.0, f"cpu {cpu:.1f} s, wall {wall:.1f} s"
    check_report(tmp_path / "wrprofile-report")


def test_quiet_replace_and_refuse(tmp_path, capsys, monkeypatch):
    """--quiet prints nothing; without pyarrow no Parquet; a report is replaced, another folder refused."""
    import wrprofile.tables as tables

    target = tmp_path / "r"
    target.mkdir()
    (target / "report.html").write_text("<!DOCTYPE html><html></html>")  # an earlier report
    (target / "stale.txt").write_text("old")
    monkeypatch.setattr(tables, "parquet_available", lambda: False)
    assert main(["analyse", "--quiet", "--y=-5:5:0.5", "-o", str(target)]) == 0
    out = capsys.readouterr()
    assert out.out == "" and out.err == ""
    assert not list(target.glob("*.parquet")) and (target / "conicity.csv").is_file()
    assert not (target / "stale.txt").exists()
    check_report(target)
    other = tmp_path / "mine"
    other.mkdir()
    (other / "thesis.tex").write_text("keep me")
    assert main(["analyse", "--quiet", "--y=-5:5:0.5", "-o", str(other)]) == 2
    assert "is not a wrprofile report" in capsys.readouterr().err
    assert [p.name for p in other.iterdir()] == ["thesis.tex"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["mine", "r"]


def _garbage(tmp_path):
    bad = tmp_path / "broken.whl"
    bad.write_bytes(b"\x00\x01\x02 not a profile \xff" * 20)
    return bad


@pytest.mark.parametrize("case", ["unreadable wheel", "unknown name", "missing file", "output under a file",
                                  "output parent missing", "bad map range", "bad wheel load",
                                  "output is the current folder", "map with rails by origin"])
def test_bad_input_one_line_exit_2_nothing_written(case, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "afile").write_text("x")
    args = {
        "unreadable wheel": ["--wheel", str(_garbage(tmp_path))],
        "unknown name": ["--rail", "61E9"],
        "missing file": ["--wheel", str(tmp_path / "nope.whl")],
        "output under a file": ["-o", str(tmp_path / "afile" / "out")],
        "output parent missing": ["-o", str(tmp_path / "no" / "such" / "out")],
        "bad map range": ["--map", "--map-gauge", "1440:1430:1"],
        "bad wheel load": ["--wheel-load-n", "-5"],
        "output is the current folder": ["-o", "."],
        "map with rails by origin": ["--map", "--rail-origin-offset", "750"],
    }[case]
    before = sorted(p.name for p in tmp_path.iterdir())
    assert main(["analyse", *args]) == 2
    err = capsys.readouterr().err
    lines = err.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("wrprofile: error:"), err
    assert sorted(p.name for p in tmp_path.iterdir()) == before  # nothing half-written, no temporary folder


def test_bad_wheel_file_as_a_subprocess(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(REPO))
    bad = _garbage(tmp_path)
    r = subprocess.run([sys.executable, "-m", "wrprofile", "analyse", "--wheel", str(bad)], cwd=tmp_path,
                       capture_output=True, text=True, env=env, timeout=120)
    assert r.returncode == 2 and r.stdout == ""
    assert len(r.stderr.strip().splitlines()) == 1 and "broken.whl" in r.stderr and "Traceback" not in r.stderr
    assert sorted(p.name for p in tmp_path.iterdir()) == ["broken.whl"]


def test_failure_while_writing_leaves_nothing(tmp_path, monkeypatch, capsys):
    import wrprofile.report as report

    target = tmp_path / "r"

    def boom(*a, **k):
        raise OSError(28, "No space left on device", "figure.png")

    monkeypatch.setattr(report, "save_figure_pair", boom)
    assert main(["analyse", "--quiet", "--y=-5:5:0.5", "-o", str(target)]) == 2
    assert "No space left on device" in capsys.readouterr().err
    assert list(tmp_path.iterdir()) == []


# ---------------------------------------------------------------------- the conicity map
def test_conicity_map_cells_are_the_pair_conicity_of_each_setup():
    from wrprofile.analysis import MAP_SHIFTS, conicity_map, pair_conicity
    from wrprofile.assembly import Setup, lateral_play
    from wrprofile.contact import contact_table

    base = Setup.default()
    m = conicity_map(base, [1432.0, 1435.0], [1360.0, 1430.0])
    # 1430 mm flange-back: SR = 1430 + 65 > gauge -> NaN, with the reason
    assert np.all(np.isnan(m.tan_gamma_e[1])) and len(m.errors) == 2 and "does not fit" in m.errors[0]
    t = contact_table(base.replace(gauge=1432.0), MAP_SHIFTS)
    res, _ = pair_conicity(t)
    assert m.tan_gamma_e[0, 0] == pytest.approx(res.tan_gamma_e_reference, abs=1e-12)
    assert m.lateral_play[0, 0] == pytest.approx(lateral_play(base.replace(gauge=1432.0)))
    assert m.reference_amplitude[0, 0] == pytest.approx(3.0, abs=1e-6)  # TG - SR = 7 mm: the rule's edge
    # the centre cell equals the full analysis of the default pair (±8 mm carries the 3 mm amplitude)
    full, _ = pair_conicity(contact_table(base))
    assert m.tan_gamma_e[0, 1] == pytest.approx(full.tan_gamma_e_reference, abs=1e-9)
    df = m.to_dataframe()
    assert list(df.columns) == ["gauge_mm", "flange_back_mm", "lateral_play_mm", "reference_amplitude_mm", "tan_gamma_e"]
    assert len(df) == 4


def test_conicity_map_reference_amplitude_follows_the_play():
    """TG - SR = 1432 - 1363 - 65 = 4 mm < 5 mm -> the rule's 2 mm (EN 14363/TSI)."""
    from wrprofile.analysis import conicity_map
    from wrprofile.assembly import Setup

    m = conicity_map(Setup.default(), [1432.0], [1363.0])
    assert m.lateral_play[0, 0] == pytest.approx(4.0, abs=1e-6)
    assert m.reference_amplitude[0, 0] == 2.0


@pytest.mark.slow
def test_analyse_with_map(tmp_path, capsys):
    assert main(["analyse", "--map", "--map-gauge", "1432:1438:6", "--map-flange-back", "1358:1362:4",
                 "--y=-8:8:0.1", "-o", str(tmp_path / "m"), "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert np.array(s["conicity_map"]["tan_gamma_e"]).shape == (2, 2)
    assert (tmp_path / "m" / "conicity_map.png").is_file() and (tmp_path / "m" / "conicity_map.csv").is_file()
    check_report(tmp_path / "m")
