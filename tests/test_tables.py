"""Tables as the ecosystem reads them (issue 11): plain CSV + PATH.json sidecar, Parquet with metadata."""

from __future__ import annotations

import json

import numpy as np
import pandas as pd
import pytest

from wrprofile.cli import main
from wrprofile.tables import read_metadata, read_table, sidecar_path, write_table

#: Every table the CLI writes with -o (the fleet table is tested in test_batch.py).
CLI_TABLES = {
    "contact": (["contact", "--y=-3:3:0.5"], "delta_r_mm", "wrprofile contact table"),
    "conicity": (["conicity", "--y=-6:6:0.25", "--amplitudes=1:4:0.5"], "tan_gamma_e", "wrprofile conicity function"),
    "hertz": (["hertz", "--wheel-load-n", "60000", "--y=-3:3:1"], "p_max_right_mpa", "wrprofile hertz along a contact table"),
    "creep": (["creep", "--friction", "0.3", "--wheel-load-n", "110400", "--y=-3:3:1"], "force_x_right_n",
              "wrprofile creep along a contact table"),
}


@pytest.fixture(scope="module")
def yq_signal(tmp_path_factory):
    p = tmp_path_factory.mktemp("yq") / "signal.csv"
    s = np.arange(0.0, 50.0, 0.05)
    q = np.full(s.size, 80.0)
    y = np.where(np.abs(s - 25.0) < 1.0, 0.7, 0.2) * q
    pd.DataFrame({"s [m]": s, "Ylat [kN]": y, "Qvert [kN]": q}).to_csv(p, index=False)
    return p


@pytest.mark.parametrize("name", [*CLI_TABLES, "yq"])
def test_every_cli_csv_loads_with_a_bare_read_csv_and_has_a_sidecar(name, tmp_path, capsys, yq_signal, recwarn):
    out = tmp_path / f"{name}.csv"
    if name == "yq":
        argv, column, kind = (["yq", str(yq_signal), "--y-column", "Ylat [kN]", "--q-column", "Qvert [kN]",
                               "--distance-column", "s [m]"], "yq_mean", "wrprofile Y/Q screening")
    else:
        argv, column, kind = CLI_TABLES[name]
    assert main(argv + ["-o", str(out), "--quiet"]) == 0
    assert capsys.readouterr().out == ""  # --quiet
    df = pd.read_csv(out)  # bare: no comment=, no skiprows=
    assert column in df.columns and len(df) > 3
    assert np.isfinite(df[column].to_numpy(dtype=float)).any()
    meta = json.loads(sidecar_path(out).read_text())
    assert meta["command"] == f"wrprofile {name}" and meta["wrprofile_version"]
    assert meta["table"] == kind
    if name != "yq":  # a pair: the setup tells two files apart
        setup = meta.get("setup") or {}
        assert setup.get("wheel_right") == "S1002" and setup.get("rail_right") == "60E1"
    assert read_table(out).attrs == meta


@pytest.mark.parametrize("how", ["convert", "export"])
@pytest.mark.parametrize("spec,kind,side", [("S1002", "wheel", "left"), ("60E1", "rail", "right")])
def test_every_profile_csv_loads_with_a_bare_read_csv_and_has_a_sidecar(how, spec, kind, side, tmp_path, capsys):
    """``convert --format csv`` and ``profile --export``: plain y_mm,z_mm; kind, side, analytic flag in PATH.json."""
    from wrprofile.io import read_profile

    out = tmp_path / "p.csv"
    if how == "convert":
        argv = ["convert", spec, str(out), "--format", "csv", "--side", side, "--quiet"]
    else:
        argv = ["profile", spec, "--side", side, "--export", str(out), "--json"]
    assert main(argv) == 0
    capsys.readouterr()
    df = pd.read_csv(out)  # bare
    assert list(df.columns) == ["y_mm", "z_mm"] and len(df) > 500
    meta = json.loads(sidecar_path(out).read_text())
    assert meta["table"] == "wrprofile profile" and meta["wrprofile_version"]
    assert (meta["kind"], meta["side"], meta["units"], meta["analytic"]) == (kind, side, "mm", True)
    back = read_profile(out)  # the reader finds the sidecar's facts
    assert (back.kind, back.side, back.analytic) == (kind, side, True)
    np.testing.assert_allclose(back.y, df["y_mm"], atol=1e-9)


def test_shipped_standard_profiles_load_with_a_bare_read_csv():
    from wrprofile._resources import resource_file
    from wrprofile.standards import STANDARD_NAMES, csv_filename, standard_profile

    for name in STANDARD_NAMES:
        f = resource_file("profiles", csv_filename(name))
        df = pd.read_csv(f)
        assert list(df.columns) == ["y_mm", "z_mm"] and len(df) == standard_profile(name).n_points
        assert json.loads(sidecar_path(f).read_text())["profile"] == name


def test_conicity_tables_of_two_pairs_are_told_apart(tmp_path, capsys):
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    assert main(["conicity", "--y=-6:6:0.25", "--amplitudes=1:4:1", "-o", str(a), "--quiet"]) == 0
    assert main(["conicity", "--y=-6:6:0.25", "--amplitudes=1:4:1", "--inclination", "1:20", "-o", str(b),
                 "--quiet"]) == 0
    ma, mb = read_metadata(a), read_metadata(b)
    assert ma["setup"]["inclination"] != mb["setup"]["inclination"]


def test_parquet_round_trip_keeps_the_metadata(tmp_path, capsys):
    pytest.importorskip("pyarrow")
    out = tmp_path / "contact.parquet"
    assert main(["contact", "--y=-2:2:0.5", "-o", str(out), "--quiet"]) == 0
    assert not sidecar_path(out).exists()
    df = read_table(out)
    assert df.attrs["setup"]["wheel_right"] == "S1002" and df.attrs["jumps"]
    plain = pd.read_parquet(out)  # the ecosystem's own reader gets the columns
    np.testing.assert_allclose(plain["delta_r_mm"], df["delta_r_mm"])


def test_write_table_from_python_keeps_attrs(tmp_path):
    df = pd.DataFrame({"y_mm": [0.0, 1.0], "delta_r_mm": [0.0, np.nan]})
    df.attrs = {"case": "E1"}
    written = write_table(df, tmp_path / "t.csv", metadata={"method": "reference"})
    assert [p.name for p in written] == ["t.csv", "t.csv.json"]
    back = read_table(tmp_path / "t.csv")
    assert back.attrs["case"] == "E1" and back.attrs["method"] == "reference"
    assert np.isnan(back["delta_r_mm"][1])  # NaN written as 'nan', read back by pandas
    if pytest.importorskip("pyarrow"):
        write_table(df, tmp_path / "t.parquet", metadata={"method": "reference"})
        assert read_table(tmp_path / "t.parquet").attrs == back.attrs


def test_contact_table_dataframe_carries_its_metadata():
    from wrprofile.assembly import Setup
    from wrprofile.contact import contact_table

    df = contact_table(Setup.default(), np.linspace(-1, 1, 5)).to_dataframe()
    assert df.attrs["setup"]["rail_right"] == "60E1" and "roll" in df.attrs


def test_stdout_table_is_plain_csv(capsys):
    import io

    assert main(["contact", "--y=-1:1:0.5", "-o", "-"]) == 0
    df = pd.read_csv(io.StringIO(capsys.readouterr().out))
    assert list(df["y_mm"]) == [-1.0, -0.5, 0.0, 0.5, 1.0]


def test_one_table_writer_for_the_report_folders(tmp_path, monkeypatch):
    """Issue 11: wrprofile.tables writes every table; wrprofile.report stages folders and writes none itself."""
    import wrprofile.report as report
    import wrprofile.tables as tables

    assert not hasattr(report, "write_table") and not hasattr(report, "parquet_available")
    df = pd.DataFrame({"y_mm": [0.0, 1.0], "reason": [None, "flange"]})  # an object column (flag reasons)
    monkeypatch.setattr(tables, "parquet_available", lambda: False)
    assert tables.write_table_pair(df, tmp_path, "t", metadata={"k": 1}) == ["t.csv", "t.csv.json"]
    assert pd.read_csv(tmp_path / "t.csv")["y_mm"].tolist() == [0.0, 1.0]
    monkeypatch.undo()
    if tables.parquet_available():
        names = tables.write_table_pair(df, tmp_path, "u", metadata={"k": 1})
        assert names == ["u.csv", "u.csv.json", "u.parquet"]
        back = read_table(tmp_path / "u.parquet")
        assert back.attrs["k"] == 1 and back["reason"].iloc[1] == "flange"  # object columns as strings
