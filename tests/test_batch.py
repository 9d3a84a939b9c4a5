"""Fleet runs: error rows instead of crashes, atomic output, the same rows in parallel."""

from __future__ import annotations

import json
import shutil

import pandas as pd
import pytest

from wrprofile.batch import COLUMNS, FleetOptions, analyse_fleet, analyse_wheel, expand_paths, write_rows
from wrprofile.cli import main

WHEELS = ("Car7216_0001r.whl", "avg_wheel.whl", "left-wheel-v1-pre-dry.whl", "MBench_S1002_v3.prw")


@pytest.fixture(scope="module")
def fleet_dir(shared_data, tmp_path_factory):
    d = tmp_path_factory.mktemp("fleet")
    for name in WHEELS:
        shutil.copy(shared_data / "contact" / name, d / name)
    shutil.copy(shared_data / "contact" / "avg_HR.BAN", d / "avg_HR.BAN")  # a rail among the wheels
    (d / "empty.csv").write_text("")
    (d / "metres.csv").write_text("y_mm,z_mm\n" + "".join(f"{0.001 * i:.4f},{0.0001 * i * i:.6f}\n" for i in range(20)))
    return d


QUICK = FleetOptions(shifts=(-8.0, 8.0, 0.2))


def test_bad_files_become_error_rows(fleet_dir):
    # a directory contributes its wheel files (the .BAN rail is left out); named files are all taken
    assert "avg_HR.BAN" not in {p.name for p in expand_paths([fleet_dir])}
    rows = analyse_fleet(expand_paths([fleet_dir]) + [fleet_dir / "avg_HR.BAN"], QUICK)
    by = {r["file"].rsplit("/", 1)[-1]: r for r in rows}
    assert set(by) == set(WHEELS) | {"avg_HR.BAN", "empty.csv", "metres.csv"}
    for name in WHEELS:
        r = by[name]
        assert r["status"] == "ok", r["error"]
        assert 25 < r["flange_height_mm"] < 38 and 20 < r["flange_thickness_mm"] < 37
        assert r["reference_amplitude_mm"] in (2.0, 3.0) or 2.0 <= r["reference_amplitude_mm"] <= 3.0
        assert r["tan_gamma_e_reference"] > 0
    assert by["avg_HR.BAN"]["error_type"] == "ProfileKindError"
    assert by["empty.csv"]["status"] == "error" and "empty" in by["empty.csv"]["error"].lower()
    assert by["metres.csv"]["error_type"] == "UnitError"
    # the Manchester S1002 on 60E1 1:40: TG - SR = 10 mm -> 3 mm, the jump near the centre
    m = by["MBench_S1002_v3.prw"]
    assert m["reference_amplitude_mm"] == 3.0 and 0.12 < m["tan_gamma_e_reference"] < 0.25


def test_missing_file_is_an_error_row(tmp_path):
    r = analyse_wheel(tmp_path / "nope.whl", QUICK)
    assert r["status"] == "error" and "nope.whl" in r["error"]


def test_parallel_gives_the_same_rows(fleet_dir):
    paths = expand_paths([fleet_dir / "*.whl"])
    assert len(paths) == 3
    assert analyse_fleet(paths, QUICK, jobs=2) == analyse_fleet(paths, QUICK, jobs=1)


def test_write_rows_is_atomic_and_complete(tmp_path):
    rows = [analyse_wheel(tmp_path / "nope.whl", QUICK)]
    out = tmp_path / "fleet.csv"
    write_rows(rows, out)
    df = pd.read_csv(out)
    assert list(df.columns) == list(COLUMNS) and df.status.tolist() == ["error"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fleet.csv"]


def test_cli_fleet_exit_status_and_json(fleet_dir, tmp_path, capsys):
    out = tmp_path / "f.csv"
    assert main(["fleet", str(fleet_dir / "*.whl"), "--y=-8:8:0.2", "-o", str(out)]) == 0
    assert "3 ok, 0 error(s)" in capsys.readouterr().out
    assert main(["fleet", str(fleet_dir), "--y=-8:8:0.2", "--json"]) == 1
    rows = json.loads(capsys.readouterr().out)
    assert sum(r["status"] == "error" for r in rows) == 2  # empty.csv and metres.csv
    left = [r for r in rows if r["file"].endswith("left-wheel-v1-pre-dry.whl")][0]
    assert left["side"] == "left"  # the side the MiniProf file declares (Side=L)
