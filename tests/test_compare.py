"""``wrprofile compare`` and ``wrprofile profile --plot``."""

from __future__ import annotations

import json

import pandas as pd
import pytest

from wrprofile.cli import main

from test_analyse import check_report


@pytest.fixture(scope="module")
def acceptance(tmp_path_factory, shared_data):
    """The issue's acceptance command."""
    out = tmp_path_factory.mktemp("cmp") / "cmp"
    wheel = shared_data / "contact" / "Car7216_0001r.whl"
    import contextlib
    import io

    buf, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(buf), contextlib.redirect_stderr(err):
        code = main(["compare", "--wheels", "S1002", str(wheel), "--rails", "60E1", "54E1", "--inclination", "1:40",
                     "-o", str(out)])
    assert code == 0
    return out, buf.getvalue(), err.getvalue()


def test_compare_four_rows_and_overlays(acceptance):
    out, text, err = acceptance
    # the measured wheel's smoothing is said once for the run, not once per rail
    assert sum("Car7216_0001r" in line and "smoothed" in line for line in err.splitlines()) == 1, err
    df = pd.read_csv(out / "summary.csv", dtype={"wheel": str, "rail": str})  # "60E1" is no number
    assert len(df) == 4
    assert list(zip(df.wheel.map(lambda s: s.split("/")[-1]), df.rail)) == [
        ("S1002", "60E1"), ("S1002", "54E1"), ("Car7216_0001r.whl", "60E1"), ("Car7216_0001r.whl", "54E1")]
    for col in ("tan_gamma_e_1mm", "tan_gamma_e_4mm", "tan_gamma_e_reference", "reference_amplitude_mm",
                "nonlinearity_two_point_per_mm", "n_jumps", "flange_contact_y_right_mm",
                "delta_r_before_flange_right_mm", "wheel_Sd_mm", "rail_head_width_mm", "warnings"):
        assert col in df.columns, col
    # the default pair's row is what `wrprofile conicity` gives
    assert round(df.tan_gamma_e_3mm[0], 4) == 0.1771
    assert df.wheel_Sd_mm[0] == pytest.approx(32.5, abs=0.01) and df.rail_head_width_mm[0] == pytest.approx(72.0, abs=0.05)
    for stem in ("overlay_delta_r", "overlay_conicity", "overlay_profiles", "wear_wheel_1", "wear_rail_1"):
        assert (out / f"{stem}.png").is_file() and (out / f"{stem}.svg").is_file(), stem
    check_report(out)
    assert "Car7216_0001r" in (out / "report.html").read_text(encoding="utf-8")
    assert "Car7216_0001r.whl" in text and "report written to" in text


def test_compare_globs_and_json(tmp_path, shared_data, capsys):
    pattern = str(shared_data / "contact" / "MBench_S1002_v3.pr?")
    assert main(["compare", "--wheels", pattern, "--rails", "60E1", "--y=-6:6:0.2", "--json", "--quiet",
                 "-o", str(tmp_path / "g")]) == 0
    s = json.loads(capsys.readouterr().out)
    assert len(s["rows"]) == 1 and s["rows"][0]["wheel"].endswith("MBench_S1002_v3.prw")


@pytest.mark.parametrize("args, message", [
    (["--wheels", "/nonexistent/*.whl"], "no file matches"),
    (["--wheel", "S1002"], "--wheels and --rails"),
    (["--rails", "61E9"], "61E9"),
    (["--wheels", "60E1"], "rail given where a wheel is expected"),
])
def test_compare_bad_input(args, message, tmp_path, capsys, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert main(["compare", *args]) == 2
    err = capsys.readouterr().err
    assert message in err and len(err.strip().splitlines()) == 1
    assert list(tmp_path.iterdir()) == []


@pytest.mark.parametrize("name", ["S1002", "60E1"])
def test_profile_plot(name, tmp_path, capsys):
    out = tmp_path / f"{name}.png"
    assert main(["profile", name, "--plot", str(out)]) == 0
    assert out.read_bytes()[:4] == b"\x89PNG" and f"figure written to {out}" in capsys.readouterr().out


def test_profile_plot_measured_and_bad_format(tmp_path, shared_data, capsys):
    out = tmp_path / "w.svg"
    assert main(["profile", str(shared_data / "contact" / "Car7216_0001r.whl"), "--plot", str(out)]) == 0
    assert out.read_text().lstrip().startswith("<?xml")
    assert main(["profile", "S1002", "--plot", str(tmp_path / "x.xyz")]) == 2
    assert "unknown figure format" in capsys.readouterr().err
