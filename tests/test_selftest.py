"""The EN 15302:2008 self-test, the Δr table reader and the ``conicity``/``selftest`` CLI.

The published benchmark (``../shared/data/en15302_2008``) is read in place.  Further
benchmark folders are built here from cases whose behaviour is derived in the test: cones
on a circular-crown rail (unequal wheel diameters, different left and right wheels,
mirrored), and the published wheels recombined (left and right from different cases,
920/918 mm diameters), whose Δr follows from the symmetric cases because without roll
each wheel touches its rail independently.
"""

from __future__ import annotations

import csv
import json
import os
import re
import subprocess
import sys
import warnings
from pathlib import Path

import numpy as np
import pytest

from wrprofile.cli import main
from wrprofile.conicity import equivalent_conicity, max_supported_amplitude
from wrprofile.errors import ConicityError, OutsideValidityWarning, UnconfirmedMethodWarning
from wrprofile.selftest import (
    END_TO_END_AMPLITUDES,
    PROFILES_MARGIN_MM,
    ROUTES,
    SIGNIFICANT_JUMP_MM,
    TABULATED_TOLERANCE,
    profiles_delta_r,
    profiles_shifts,
    read_benchmark,
    read_delta_r_csv,
    run_en15302,
)

JSON_KEYS = {"case", "route", "points_checked", "points_unsupported", "points_outside_band",
             "points_in_supplementary_band", "max_abs_error", "passed"}


def _write(path: Path, text: str) -> Path:
    path.write_text(text)
    return path


# ----------------------------------------------------------------------------- Δr table reader
@pytest.mark.parametrize(
    "text, match",
    [
        ("y_mm,delta_r_mm\n-1,-0.1\n1,0.1\n0,0\n", "not monotone"),
        ("y_mm,delta_r_mm\n-1,-0.1\n0,0\n0,0\n1,0.1\n", "repeats"),
        ("y_mm,delta_r_mm\n-1,-0.1\n0,\n1,0.1\n", "NaN"),
        ("y_mm,delta_r_mm\n-1,-0.1\n0,nan\n1,0.1\n", "NaN"),
        ("y_mm,delta_r_mm\n-1,0.1\n0,0.2\n1,0.3\n", "never changes sign"),
        ("y_mm,delta_r_mm\n-1,-0.1\n0,abc\n1,0.1\n", "not a number"),
        ("y,dr\n-1,-0.1\n0,0\n1,0.1\n", r"column\(s\) y_mm, delta_r_mm missing \(found y, dr\)"),
        ("y_mm,delta_r_mm\n-1,-0.1\n1,0.1\n", "at least 3"),
        ("", "empty"),
    ],
)
def test_read_delta_r_csv_bad_input(tmp_path, text, match):
    with pytest.raises(ConicityError, match=match):
        read_delta_r_csv(_write(tmp_path / "dr.csv", text))


def test_read_delta_r_csv_too_short_for_amplitude(tmp_path):
    y = np.round(np.arange(-3, 3.01, 0.1), 10)
    text = "y_mm,delta_r_mm\n" + "".join(f"{v:g},{0.2 * v:g}\n" for v in y)
    f = read_delta_r_csv(_write(tmp_path / "dr.csv", text), amplitude=3.0)
    assert max_supported_amplitude(f) == pytest.approx(3.0)
    with pytest.raises(ConicityError, match=r"supports amplitudes up to 3.000 mm, but 3.5 mm"):
        read_delta_r_csv(tmp_path / "dr.csv", amplitude=3.5)


def test_read_delta_r_csv_decreasing_comments_and_cases(tmp_path):
    p = _write(tmp_path / "dr.csv", "# a comment\ncase,y_mm,delta_r_mm,note\nA,1,0.2,\nA,0,0,x\nA,-1,-0.2,\nB,-1,-0.4,\nB,0,0,\nB,1,0.4,\n")
    with pytest.raises(ConicityError, match="several cases"):
        read_delta_r_csv(p)
    with pytest.raises(ConicityError, match="no case 'C'"):
        read_delta_r_csv(p, case="C")
    f = read_delta_r_csv(p, case="A")
    np.testing.assert_array_equal(f.y, [-1, 0, 1])
    assert float(equivalent_conicity(f, 0.5)) == pytest.approx(0.1)
    assert float(equivalent_conicity(read_delta_r_csv(p, case="B"), 0.5)) == pytest.approx(0.2)


# ----------------------------------------------------------------------------- conicity CLI
def _cone_table(tmp_path, lam=0.15, lo=-8.0, hi=8.0, name="cone.csv"):
    y = np.round(np.arange(lo, hi + 1e-9, 0.1), 10)
    return _write(tmp_path / name, "y_mm,delta_r_mm\n" + "".join(f"{v:.10g},{2 * lam * v:.10g}\n" for v in y))


@pytest.mark.parametrize(
    "text, match",
    [
        ("y_mm,delta_r_mm\n-1,-0.1\n1,0.1\n0,0\n", "not monotone"),
        ("y_mm,delta_r_mm\n-1,-0.1\n0,\n1,0.1\n", "NaN"),
        ("y_mm,delta_r_mm\n-1,0.1\n0,0.2\n1,0.3\n", "never changes sign"),
    ],
)
def test_cli_conicity_bad_table_exits_2(tmp_path, capsys, text, match):
    p = _write(tmp_path / "dr.csv", text)
    assert main(["conicity", "--delta-r", str(p)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("wrprofile: error:") and match in err[0]


def test_cli_conicity_table_too_short_exits_2(tmp_path, capsys):
    p = _cone_table(tmp_path, lo=-3, hi=3)
    assert main(["conicity", "--delta-r", str(p), "--amplitudes=1:6:0.1"]) == 2
    assert "supports amplitudes up to 3.000 mm" in capsys.readouterr().err


def test_cli_conicity_missing_file_and_conflicting_options_exit_2(tmp_path, capsys):
    assert main(["conicity", "--delta-r", str(tmp_path / "none.csv")]) == 2
    assert "none.csv" in capsys.readouterr().err
    p = _cone_table(tmp_path)
    assert main(["conicity", "--delta-r", str(p), "--wheel", "S1002"]) == 2
    assert "--wheel cannot be used" in capsys.readouterr().err
    with pytest.raises(SystemExit) as exc:  # argparse's own usage error, status 2
        main(["conicity", "--delta-r", str(p), "--method", "fast"])
    assert exc.value.code == 2
    assert "invalid choice: 'fast'" in capsys.readouterr().err


def test_cli_conicity_bad_input_as_subprocess_no_traceback(tmp_path):
    p = _write(tmp_path / "dr.csv", "y_mm,delta_r_mm\n-1,-0.1\n1,0.1\n0,0\n")
    run = subprocess.run([sys.executable, "-m", "wrprofile", "conicity", "--delta-r", str(p)],
                         capture_output=True, text=True, timeout=120)
    assert run.returncode == 2
    assert "Traceback" not in run.stderr and "not monotone" in run.stderr


def test_cli_conicity_csv_output_and_summary(tmp_path, capsys):
    p = _cone_table(tmp_path, lam=0.15)
    out = tmp_path / "out.csv"
    assert main(["conicity", "--delta-r", str(p), "--amplitudes=1:6:0.5", "-o", str(out), "--tg-minus-sr-mm", "6"]) == 0
    text = capsys.readouterr().out
    assert "tan γe at the reference amplitude: 0.1500" in text
    assert "reference amplitude 2.5 mm" in text and "unconfirmed choice: reference amplitude" in text
    assert "nonlinearity parameter" in text and "two-point +0.0000 1/mm" in text
    with open(out, newline="") as fh:
        rows = list(csv.reader(fh))
    assert rows[0] == ["amplitude_mm", "tan_gamma_e"]
    np.testing.assert_allclose([float(r[0]) for r in rows[1:]], np.arange(1, 6.01, 0.5))
    np.testing.assert_allclose([float(r[1]) for r in rows[1:]], 0.15, atol=1e-9)
    # no temporary left behind; the setup and method are in the sidecar
    assert sorted(os.listdir(tmp_path)) == ["cone.csv", "out.csv", "out.csv.json"]
    meta = json.loads((tmp_path / "out.csv.json").read_text())
    assert meta["method"] == "reference" and meta["delta_r_file"] == str(p)


def test_cli_conicity_json_default_amplitudes_warn_beyond_table(tmp_path, capsys):
    p = _cone_table(tmp_path, lam=0.1, lo=-5, hi=5)
    with pytest.warns(OutsideValidityWarning, match="not supported"):  # 5.1 ... 8 mm: NaN
        assert main(["conicity", "--delta-r", str(p), "--json", "--method", "harmonic", "--speed-kmh", "100"]) == 0
    cap = capsys.readouterr()
    s = json.loads(cap.out)
    assert s["method"] == "harmonic" and s["n_amplitudes"] == 76
    assert s["max_supported_amplitude_mm"] == pytest.approx(5.0)
    assert s["tan_gamma_e_at_reference"] == pytest.approx(0.1)
    L = 2 * np.pi * np.sqrt(750 * 460 / 0.1)
    assert s["klingel_wavelength_at_reference_mm"] == pytest.approx(L)
    assert s["klingel_frequency_at_reference_hz"] == pytest.approx(100 / 3.6 * 1000 / L)
    assert s["amplitudes_mm"] == [0.5, 8.0]


@pytest.fixture(scope="module")
def s1002_table():
    """The contact table of the default pair (S1002 on 60E1 at 1:40, roll, -10 ... 10 mm in 0.1 mm)."""
    from wrprofile.assembly import Setup
    from wrprofile.contact import contact_table

    return contact_table(Setup.default(), np.round(np.arange(-10, 10 + 1e-9, 0.1), 10))


def test_cli_conicity_from_pair_s1002_60e1(capsys, s1002_table):
    # S1002 on 60E1 at 1:40 (defaults): TG − SR = 1435 − (1360 + 2·32.5) = 10 mm -> 3 mm;
    # the tread/flange-root jump near |y| = 0.23 mm (docs/methods.md §2.2) is listed with its Δr step.
    assert main(["conicity", "--json", "--amplitudes=1:6:0.5"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["reference_amplitude_mm"] == 3.0
    assert "TG - SR = 10.000 mm" in s["reference_amplitude_basis"]
    jumps = np.array(s["jumps_y_mm"])
    assert np.any(np.abs(np.abs(jumps) - 0.23) < 0.05)
    assert 0.05 < s["tan_gamma_e_at_reference"] < 0.4
    f = s1002_table.delta_r_function()
    np.testing.assert_allclose([j["y_mm"] for j in s["jumps"]], f.jump_y, atol=1e-12)
    np.testing.assert_allclose([j["delta_r_step_mm"] for j in s["jumps"]], f.jump_after - f.jump_before, atol=1e-12)


def test_cli_conicity_prints_the_size_of_each_jump(capsys, s1002_table):
    assert main(["conicity", "--amplitudes=1:6:0.5"]) == 0
    out = capsys.readouterr().out
    line = next(ln for ln in out.splitlines() if ln.startswith("Δr jumps"))
    assert line.startswith("Δr jumps at y [mm] (step of Δr [mm]): ")
    f = s1002_table.delta_r_function()
    for y, d in zip(f.jump_y, f.jump_after - f.jump_before):
        assert f"{y:+.4f} ({d:+.3f})" in line


def test_cli_conicity_pair_radial_steering_and_rolling_radii_candidate(capsys, s1002_table):
    """docs/methods.md §4 through wrprofile.curving, and the 3.6 candidate Δr_before_flange / (2 r0 e0 / R)."""
    from wrprofile.curving import curving_from_table

    for radius_m in (None, 300.0):
        argv = ["conicity", "--json", "--amplitudes=1:6:0.5"] + ([] if radius_m is None else ["--curve-radius-m", "300"])
        assert main(argv) == 0
        s = json.loads(capsys.readouterr().out)
        c = s["curving"]
        R = 500.0 if radius_m is None else radius_m
        assert c["reference_curve_radius_m"] == R
        r0, e0 = s["r0_mm"], s["e0_mm"]
        assert c["delta_r_required_mm"] == pytest.approx(2 * r0 * e0 / (R * 1000))
        for side in ("right", "left"):
            d = c[f"{side}_outer"]
            ref = curving_from_table(s1002_table, R * 1000, outer_rail=side)
            assert d["delta_r_before_flange_mm"] == pytest.approx(ref.delta_r_before_flange, rel=1e-12)
            assert d["flange_contact_y_mm"] == pytest.approx(ref.flange_contact_y, rel=1e-12)
            assert d["min_radius_pure_rolling_m"] * 1000 == pytest.approx(2 * r0 * e0 / d["delta_r_before_flange_mm"])
            # candidate coefficient = Δr available / Δr needed = R / R_min
            assert d["rolling_radii_coefficient_candidate"] == pytest.approx(R / d["min_radius_pure_rolling_m"])
        assert any(u.startswith("rolling-radii coefficient: definition unconfirmed") for u in s["unconfirmed"])
    assert main(["conicity", "--amplitudes=1:6:0.5"]) == 0
    out = capsys.readouterr().out
    assert "right rail outside: flange contact from y = +6.260 mm" in out
    assert "rolling-radii coefficient (candidate, unconfirmed)" in out


@pytest.mark.parametrize(
    "extra, named",
    [
        (["--no-roll"], "--no-roll"),
        (["--inclination", "1:20", "--gauge", "1440"], "--inclination, --gauge"),
        (["--y=-5:5:0.1"], "--y"),
        (["--rail", "60E1"], "--rail"),
        (["--tolerance", "0.05"], "--tolerance"),
        (["--curve-radius-m", "300"], "--curve-radius-m"),
    ],
)
def test_cli_conicity_delta_r_rejects_pair_options(tmp_path, capsys, extra, named):
    # these used to be accepted and ignored with --delta-r
    p = _cone_table(tmp_path)
    assert main(["conicity", "--delta-r", str(p)] + extra) == 2
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert len(err) == 1 and f"{named} cannot be used with it" in err[0]
    assert "use either --delta-r or the pair options" in err[0]


def test_cli_conicity_delta_r_keeps_r0_for_klingel(tmp_path, capsys):
    p = _cone_table(tmp_path, lam=0.1)
    assert main(["conicity", "--delta-r", str(p), "--r0", "500", "--amplitudes=1:6:1", "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["klingel_wavelength_at_reference_mm"] == pytest.approx(2 * np.pi * np.sqrt(750 * 500 / 0.1))


@pytest.mark.parametrize("bad", [["--speed-kmh", "-5"], ["--speed-kmh", "nan"], ["--method", "harmonic", "--regression-step-mm", "0.1"],
                                 ["--method", "regression", "--regression-step-mm", "0"]])
def test_cli_conicity_bad_option_writes_nothing(tmp_path, capsys, bad):
    # --speed-kmh -5 used to write the CSV before failing
    p = _cone_table(tmp_path)
    out = tmp_path / "sp.csv"
    assert main(["conicity", "--delta-r", str(p), "--amplitudes=1:6:0.5", "-o", str(out)] + bad) == 2
    assert not out.exists()
    assert sorted(os.listdir(tmp_path)) == ["cone.csv"]
    assert capsys.readouterr().err.count("\n") == 1


def test_cli_conicity_regression_step_methods_3_4_e1(shared_data, capsys):
    """docs/methods.md §3.4: the unweighted regression on E1 at 3 mm gives 0.1785 (table points every 0.1 mm)."""
    dr = shared_data / "en15302_2008" / "delta_r.csv"
    base = ["conicity", "--delta-r", str(dr), "--case", "E1", "--reference-amplitude-mm", "3", "--amplitudes=1:6:0.5",
            "--method", "regression", "--json"]
    with pytest.warns(UnconfirmedMethodWarning):
        assert main(base + ["--regression-step-mm", "0.1"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert s["tan_gamma_e_at_reference"] == pytest.approx(0.1785, abs=5e-5)
    assert s["regression_step_mm"] == 0.1
    with pytest.warns(UnconfirmedMethodWarning):
        assert main(base) == 0
    assert json.loads(capsys.readouterr().out)["tan_gamma_e_at_reference"] == pytest.approx(0.1771, abs=5e-5)


def test_cli_conicity_regression_weighted_says_it_equals_harmonic(tmp_path, capsys):
    p = _cone_table(tmp_path, lam=0.1)
    with pytest.warns(UnconfirmedMethodWarning):
        assert main(["conicity", "--delta-r", str(p), "--amplitudes=1:6:1", "--method", "regression-weighted"]) == 0
    out = capsys.readouterr().out
    assert "equals the harmonic linearisation" in out


# ----------------------------------------------------------------------------- published benchmark
def test_selftest_en15302_2008_published_cases(shared_data):
    res = run_en15302(shared_data / "en15302_2008")
    assert res.passed, res.format_table()
    by = {(r.case, r.route): r for r in res.results}
    assert set(by) == {(c, r) for c in ("E1", "E2", "E3", "E4") for r in ROUTES}
    for c in ("E1", "E2", "E3", "E4"):
        tab = by[c, "tabulated"]
        assert tab.max_abs_error <= 0.001 < TABULATED_TOLERANCE
        assert tab.points_outside_band == 0 and tab.points_checked >= 59
        e2e = by[c, "profiles"]
        assert e2e.points_checked == 51 and e2e.points_outside_band == 0
        # the supplementary band is used only next to a jump
        assert e2e.points_in_supplementary_band <= int(e2e.near_jump.sum())
    # the hard parts: the E2 jump near 3.0 mm and the E3 jump near 2.5 mm are found
    assert np.any(np.abs(by["E2", "profiles"].jump_y - 2.999) < 0.01)
    assert np.any(np.abs(by["E3", "profiles"].jump_y - 2.496) < 0.01)


DOCS = Path(__file__).resolve().parents[1] / "docs"


def _close_to_printed(value: float, printed: str) -> bool:
    """``value`` rounds to ``printed`` (half a unit of its last digit)."""
    decimals = len(printed.split(".")[1]) if "." in printed else 0
    return abs(value - float(printed)) <= 0.5 * 10.0**-decimals + 1e-12


def test_docs_conicity_selftest_table_is_the_current_result(shared_data):
    """docs/conicity.md's self-test table must be what `wrprofile selftest en15302` gives now."""
    text = (DOCS / "conicity.md").read_text()
    rows = re.findall(r"^\| (E\d) \| ([\d.]+) \((\d+), (\d+)\) \| ([\d.]+) \(ŷ = ([\d.]+)\) \| (\d+) \| (\d+)", text, re.M)
    assert [r[0] for r in rows] == ["E1", "E2", "E3", "E4"]
    by = {(r.case, r.route): r for r in run_en15302(shared_data / "en15302_2008").results}
    for case, tab_err, n, unsup, e2e_err, at, outside, supp in rows:
        tab, e2e = by[case, "tabulated"], by[case, "profiles"]
        assert _close_to_printed(tab.max_abs_error, tab_err)
        assert (tab.points_checked, tab.points_unsupported) == (int(n), int(unsup))
        assert _close_to_printed(e2e.max_abs_error, e2e_err)
        worst = e2e.amplitude[int(np.argmax(np.abs(e2e.tan_gamma_e - e2e.reference)))]
        assert worst == pytest.approx(float(at))
        assert (e2e.points_outside_band, e2e.points_in_supplementary_band) == (int(outside), int(supp))


def test_docs_conicity_radial_steering_numbers_are_the_current_output(capsys):
    text = " ".join((DOCS / "conicity.md").read_text().split())
    m = re.search(r"flange contact from \|y\| = ([\d.]+) mm, Δr before it ([\d.]+) mm, R_min ([\d.]+) m, "
                  r"Δr_req\(500 m\) ([\d.]+) mm, candidate coefficient ([\d.]+)", text)
    assert m, "the S1002/60E1 radial-steering sentence is missing from docs/conicity.md"
    assert main(["conicity", "--json", "--amplitudes=1:6:0.5"]) == 0
    c = json.loads(capsys.readouterr().out)["curving"]
    for side in ("right", "left"):
        d = c[f"{side}_outer"]
        assert _close_to_printed(abs(d["flange_contact_y_mm"]), m.group(1))
        assert _close_to_printed(d["delta_r_before_flange_mm"], m.group(2))
        assert _close_to_printed(d["min_radius_pure_rolling_m"], m.group(3))
        assert _close_to_printed(d["rolling_radii_coefficient_candidate"], m.group(5))
    assert _close_to_printed(c["delta_r_required_mm"], m.group(4))


def test_cli_selftest_json(shared_data, capsys):
    assert main(["selftest", "en15302", str(shared_data / "en15302_2008"), "--json"]) == 0
    s = json.loads(capsys.readouterr().out)
    assert set(s) == {"passed", "cases"} and s["passed"] is True
    assert len(s["cases"]) == 8 and all(set(c) == JSON_KEYS for c in s["cases"])


def test_cli_selftest_table(shared_data, capsys):
    assert main(["selftest", "en15302", str(shared_data / "en15302_2008")]) == 0
    out = capsys.readouterr().out
    assert "PASSED" in out and "no roll" in out
    assert sum(line.startswith(("E1", "E2", "E3", "E4")) for line in out.splitlines()) == 8


def test_cli_selftest_missing_folder_exits_2(tmp_path, capsys):
    assert main(["selftest", "en15302", str(tmp_path / "nothing")]) == 2
    assert "No such benchmark folder" in capsys.readouterr().err
    (tmp_path / "b").mkdir()
    _write(tmp_path / "b" / "cases.csv", "case\nX\n")
    assert main(["selftest", "en15302", str(tmp_path / "b")]) == 2
    assert "missing" in capsys.readouterr().err


# ----------------------------------------------------------------------------- constructed folders
RAIL_CROWN = 20.0  # crown radius of the synthetic rail [mm]


def _cone_wheel(lam: float) -> np.ndarray:
    """Canonical wheel (y to the field side, z down) with a conical tread z = −λy and a
    smooth flange below y = −30; written z up like the benchmark files."""
    y = np.linspace(-70, 60, 1301)
    t = np.clip((-30 - y) / 25.0, 0, None)
    flange = 28 * np.where(t <= 1, 3 * t**2 - 2 * t**3, 1 - 0.6 * (t - 1) ** 2)
    return np.c_[y, -(-lam * y + flange)]


def _crown_rail() -> np.ndarray:
    """Upright rail head: circular crown of radius RAIL_CROWN, steep sides; z up."""
    y = np.linspace(-32.5, 32.5, 651)
    r = RAIL_CROWN
    z = np.where(np.abs(y) <= 15, y**2 / (2 * r), 15**2 / (2 * r) + 15 / r * (np.abs(y) - 15) + 0.3 * (np.abs(y) - 15) ** 2)
    return np.c_[y, -z]


def _save_xy(path: Path, xy: np.ndarray) -> None:
    np.savetxt(path, xy, delimiter=",", header="y_mm,z_mm", comments="", fmt="%.9f")


def _make_folder(root: Path, cases: list[dict], profiles: dict[str, object]) -> Path:
    """A benchmark folder: ``cases`` rows with their Δr table (y, d) and reference (a, ref, band...)."""
    (root / "profiles").mkdir(parents=True)
    for name, src in profiles.items():
        if isinstance(src, Path):
            os.symlink(src, root / "profiles" / name)  # published files: read in place
        else:
            _save_xy(root / "profiles" / name, src)
    with open(root / "cases.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["case", "right_wheel_profile", "left_wheel_profile", "rail_profile", "right_wheel_diameter_mm",
                    "left_wheel_diameter_mm", "type", "delta_r_grid_y_min_mm", "delta_r_grid_y_max_mm",
                    "delta_r_grid_step_mm", "n_points"])
        for c in cases:
            y = c["y"]
            w.writerow([c["case"], c["right"], c["left"], c["rail"], c["d_right"], c["d_left"], "constructed",
                        y[0], y[-1], 0.1, y.size])
    with open(root / "delta_r.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["case", "y_mm", "delta_r_mm", "note"])
        for c in cases:
            for yi, di in zip(c["y"], c["d"]):
                w.writerow([c["case"], f"{yi:.10g}", f"{di:.12g}", ""])
    with open(root / "conicity.csv", "w", newline="") as fh:
        w = csv.writer(fh)
        w.writerow(["case", "yhat_mm", "tan_gamma_e_ref", "upper", "lower", "upper_supplementary", "lower_supplementary"])
        for c in cases:
            ref = np.asarray(c["ref"])
            half = np.minimum(0.05, 0.5 * ref)
            sup = c.get("supplementary", half)
            for a, r, h, s in zip(c["a"], ref, half, np.broadcast_to(sup, ref.shape)):
                w.writerow([c["case"], f"{a:.3f}", f"{r:.12g}", f"{r + h:.12g}", f"{r - h:.12g}", f"{r + s:.12g}",
                            f"{r - s:.12g}"])
    return root


GRID = np.round(np.arange(-12, 12 + 1e-9, 0.1), 10)
AMPS = np.round(np.arange(1.0, 6.0 + 1e-9, 0.1), 10)


def _cone_case(name, lam_left, lam_right, d_left, d_right, *, ref_shift=0.0):
    """Expected behaviour of two cones on the crown rail, without roll (derived here).

    The contact on a circular crown of radius R sits where the rail slope equals the
    cone's: s = −λR (gauge side of the crown), so the wheel point is u = s − y and
    r = r0 − λu = r0 + λ²R + λy on the right, mirrored on the left.  Hence
    Δr(y) = (λR + λL) y + R (λR² − λL²) + (r0R − r0L): a cone of conicity
    (λL + λR)/2 centred at y_c = −offset/(λR + λL).
    """
    k = lam_left + lam_right
    offset = RAIL_CROWN * (lam_right**2 - lam_left**2) + 0.5 * (d_right - d_left)
    centre = -offset / k
    use = (np.abs(centre - AMPS) <= 9.0) & (np.abs(centre + AMPS) <= 9.0)  # on the cones, before flange contact
    return dict(case=name, right=f"CONE-{int(round(lam_right * 100))}", left=f"CONE-{int(round(lam_left * 100))}",
                rail="CROWN-R20", d_left=d_left, d_right=d_right, y=GRID, d=k * GRID + offset, a=AMPS[use],
                ref=np.full(use.sum(), 0.5 * k + ref_shift), centre=centre)


def _cone_folder(root: Path, cases):
    profiles = {"rail_R20.csv": _crown_rail()}
    for lam in (0.15, 0.2, 0.25):
        profiles[f"wheel_{int(round(lam * 100))}.csv"] = _cone_wheel(lam)
    return _make_folder(root, cases, profiles)


def test_selftest_constructed_cones_unequal_diameters_and_different_wheels(tmp_path):
    cases = [
        _cone_case("C1", 0.2, 0.2, 920, 920),       # symmetric: centre 0
        _cone_case("C2", 0.2, 0.2, 918, 920),       # 920/918 mm: Δr offset +1 mm, centre −2.5 mm
        _cone_case("C3", 0.15, 0.25, 920, 920),     # different wheels: offset R(λR² − λL²) = 0.8 mm
        _cone_case("C4", 0.25, 0.15, 920, 920),     # C3 mirrored: the centre changes sign
        _cone_case("C5", 0.15, 0.25, 918, 920),     # both: offset 1.8 mm, centre −4.5 mm
    ]
    folder = _cone_folder(tmp_path / "cones", cases)
    res = run_en15302(folder)
    assert res.passed, res.format_table()
    by = {(r.case, r.route): r for r in res.results}
    for c in cases:
        e2e = by[c["case"], "profiles"]
        assert e2e.points_checked == c["a"].size > 20
        assert e2e.max_abs_error < 1e-6
        assert by[c["case"], "tabulated"].max_abs_error < 1e-9
        np.testing.assert_allclose(0.5 * (e2e.y_minus + e2e.y_plus), c["centre"], atol=1e-5)
        # Δr of the contact route equals the derived straight line on the grid
        np.testing.assert_allclose(e2e.delta_r(GRID[np.abs(GRID) <= 9]), c["d"][np.abs(GRID) <= 9], atol=1e-6)
    assert cases[1]["centre"] == pytest.approx(-2.5) and cases[4]["centre"] == pytest.approx(-4.5)
    assert cases[2]["centre"] == pytest.approx(-cases[3]["centre"]) == pytest.approx(-2.0)


def test_selftest_constructed_failure_exits_1(tmp_path, capsys):
    # a reference 0.06 too high lies outside the narrow band ±min(0.05, 0.5·ref) everywhere
    cases = [_cone_case("C1", 0.2, 0.2, 920, 920, ref_shift=0.06)]
    folder = _cone_folder(tmp_path / "bad", cases)
    assert main(["selftest", "en15302", str(folder), "--json"]) == 1
    s = json.loads(capsys.readouterr().out)
    assert s["passed"] is False
    for c in s["cases"]:
        assert c["passed"] is False and c["points_outside_band"] == c["points_checked"]
        assert c["max_abs_error"] == pytest.approx(0.06, abs=1e-6)


def test_selftest_missing_profile_is_reported_per_case(tmp_path, capsys):
    cases = [_cone_case("C1", 0.2, 0.2, 920, 920)]
    folder = _cone_folder(tmp_path / "b", cases)
    os.remove(folder / "profiles" / "wheel_20.csv")
    assert main(["selftest", "en15302", str(folder)]) == 1
    out = capsys.readouterr().out
    assert "error: C1 profiles" in out and "CONE-20" in out
    assert any(line.startswith("C1") and "tabulated" in line and "pass" in line for line in out.splitlines())


@pytest.fixture(scope="module")
def published_wheels(shared_data):
    """Published benchmark wheels and rail, with the Δr of the symmetric cases E1 (A) and E2 (B)."""
    bench = read_benchmark(shared_data / "en15302_2008")
    cases = {c.case: c for c in bench.cases}
    from wrprofile.contact import contact_table
    from wrprofile.selftest import profiles_setup

    tables = {}
    for name in ("E1", "E2"):
        setup = profiles_setup(bench.folder, cases[name])
        tables[name] = contact_table(setup, cases[name].shifts, roll=False)
    return bench, cases, tables


def test_selftest_recombined_published_wheels(tmp_path, published_wheels, shared_data):
    # Right wheel R-UIC519-B (E2), left wheel R-UIC519-A (E1), and E2's wheels at 920/918 mm.
    # Without roll each wheel touches its rail independently, so
    #   mixed:    Δr(y) = r_right,E2(y) − r_left,E1(y)
    #   920/918:  Δr(y) = Δr_E2(y) + (460 − 459) mm   (the E6 = E2 + 1 mm relation, docs/methods.md §2.1)
    # and the expected conicity is that of these Δr functions.
    bench, cases, tables = published_wheels
    e1, e2 = tables["E1"], tables["E2"]
    y = cases["E2"].shifts
    mixed = e2.r_right - e1.r_left
    offset_f = e2.delta_r_function().shifted(1.0)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        from wrprofile.deltar import DeltaRFunction

        ref_mixed = equivalent_conicity(DeltaRFunction(y, mixed), AMPS)
        ref_offset = equivalent_conicity(offset_f, AMPS)
    keep_m = np.isfinite(ref_mixed)
    keep_o = np.isfinite(ref_offset)
    assert keep_o.sum() >= 10
    src = shared_data / "en15302_2008" / "profiles"
    profiles = {n: src / n for n in ("wheel_A.csv", "wheel_B.csv", "rail_A.csv")}
    rows = [
        dict(case="MIX", right="R-UIC519-B", left="R-UIC519-A", rail="S-UIC519-A", d_left=920, d_right=920,
             y=y, d=mixed, a=AMPS[keep_m], ref=ref_mixed[keep_m], supplementary=0.2),
        dict(case="D918", right="R-UIC519-B", left="R-UIC519-B", rail="S-UIC519-A", d_left=918, d_right=920,
             y=y, d=e2.delta_r + 1.0, a=AMPS[keep_o], ref=ref_offset[keep_o]),
    ]
    folder = _make_folder(tmp_path / "recombined", rows, profiles)
    res = run_en15302(folder, routes=("profiles",))
    assert res.passed, res.format_table()
    mix, d918 = res.results
    # the route sweeps the grid ±1.5 mm; on the grid its Δr is the recombined one
    on_grid = np.abs(mix.delta_r.y) <= y[-1] + 1e-9
    np.testing.assert_allclose(mix.delta_r.delta_r[on_grid], mixed, atol=1e-9)
    np.testing.assert_allclose(d918.delta_r.delta_r[on_grid], e2.delta_r + 1.0, atol=1e-9)
    inner = np.abs(d918.delta_r.jump_y) < y[-1]
    np.testing.assert_allclose(d918.delta_r.jump_y[inner], offset_f.jump_y, atol=1e-9)
    assert d918.max_abs_error < 1e-9
    # asymmetric turning points: Δr + 1 changes sign at the left jump (−3 mm), so every
    # oscillation is centred between that jump and 0
    centre = 0.5 * (d918.y_minus + d918.y_plus)
    assert np.all((centre > -3.0) & (centre < -1.0))
    # swapping the wheels would give r_right,E1(y) − r_left,E2(y), another function
    assert np.max(np.abs((e1.r_right - e2.r_left) - mixed)) > 0.1
    assert min(END_TO_END_AMPLITUDES) == 1.0


def test_profiles_delta_r_is_the_contact_delta_r(published_wheels):
    bench, cases, tables = published_wheels
    f = profiles_delta_r(bench.folder, cases["E1"], margin=0.0)
    np.testing.assert_allclose(f.delta_r, tables["E1"].delta_r, atol=1e-12)
    # the route's own sweep: the grid widened by the margin on the same step, same Δr on the grid
    wide = profiles_delta_r(bench.folder, cases["E1"])
    np.testing.assert_allclose(wide.y, profiles_shifts(cases["E1"]), atol=1e-12)
    assert wide.y[0] == pytest.approx(-6.8 - PROFILES_MARGIN_MM) and wide.y[-1] == pytest.approx(6.8 + PROFILES_MARGIN_MM)
    on_grid = np.isin(np.round(wide.y, 6), np.round(cases["E1"].shifts, 6))
    np.testing.assert_allclose(wide.delta_r[on_grid], tables["E1"].delta_r, atol=1e-9)


# ----------------------------------------------------------------------------- bad benchmark folders
def _rewrite_delta_r(folder: Path, keep) -> None:
    """Keep only the rows (case, y, Δr) of delta_r.csv for which ``keep(case, y)`` holds."""
    with open(folder / "delta_r.csv", newline="") as fh:
        rows = list(csv.reader(fh))
    kept = [rows[0]] + [r for r in rows[1:] if keep(r[0], float(r[1]))]
    with open(folder / "delta_r.csv", "w", newline="") as fh:
        csv.writer(fh).writerows(kept)


@pytest.mark.parametrize("half_width, rows", [(3.0, 61), (0.1, 3)])
def test_selftest_delta_r_table_shorter_than_its_declared_grid_is_bad_input(tmp_path, capsys, half_width, rows):
    # cases.csv declares the grid -12 ... 12 mm (241 points); a table cut to ±3 mm used to pass
    # with the amplitudes it supports, a 3-row one failed with "no amplitude given"
    folder = _cone_folder(tmp_path / "cut", [_cone_case("C1", 0.2, 0.2, 920, 920)])
    _rewrite_delta_r(folder, lambda case, y: abs(y) <= half_width + 1e-9)
    with pytest.raises(ConicityError) as exc:
        read_benchmark(folder)
    msg = str(exc.value)
    assert "delta_r.csv case C1" in msg and f"has {rows} rows" in msg
    assert "declares the grid -12 ... 12 mm in steps of 0.1 mm (241 points)" in msg
    assert main(["selftest", "en15302", str(folder)]) == 2
    err = [ln for ln in capsys.readouterr().err.splitlines() if ln.strip()]
    assert len(err) == 1 and err[0].startswith("wrprofile: error:") and "case C1" in err[0]


def test_selftest_delta_r_rows_off_the_grid_and_wrong_n_points_are_bad_input(tmp_path):
    folder = _cone_folder(tmp_path / "off", [_cone_case("C1", 0.2, 0.2, 920, 920)])
    text = (folder / "delta_r.csv").read_text()
    (folder / "delta_r.csv").write_text(text.replace("\nC1,0.5,", "\nC1,0.55,"))
    with pytest.raises(ConicityError, match=r"row y = 0.55 mm is off its grid point 0.5 mm"):
        read_benchmark(folder)
    (folder / "delta_r.csv").write_text(text)
    cases = (folder / "cases.csv").read_text()
    (folder / "cases.csv").write_text(cases.replace(",0.1,241", ",0.1,240"))
    with pytest.raises(ConicityError, match=r"case C1: n_points = 240, but the grid .* has 241 points"):
        read_benchmark(folder)


@pytest.mark.parametrize("diameter", ["0", "-920", "abc"])
def test_selftest_non_positive_wheel_diameter_is_bad_input(tmp_path, capsys, diameter):
    # a diameter of 0 used to run (r0 = 0) and FAIL with exit 1; 'abc' gave exit 2
    folder = _cone_folder(tmp_path / "d", [_cone_case("C1", 0.2, 0.2, 920, 920)])
    rows = (folder / "cases.csv").read_text().splitlines()
    cells = rows[1].split(",")
    cells[4] = diameter
    (folder / "cases.csv").write_text("\n".join([rows[0], ",".join(cells)]) + "\n")
    assert main(["selftest", "en15302", str(folder)]) == 2
    err = capsys.readouterr().err
    assert "case C1 right wheel diameter" in err and repr(diameter) in err


# ----------------------------------------------------------------------------- the sweep of the profiles route
def _narrow_grid_case(name, half_width, d_left):
    """The cone pair λ = 0.2 at 920/``d_left`` mm on a grid of ±``half_width`` mm (centre −(920 − d_left)/0.8)."""
    c = _cone_case(name, 0.2, 0.2, d_left, 920)
    grid = np.round(np.arange(-half_width, half_width + 1e-9, 0.1), 10)
    c.update(y=grid, d=0.4 * grid + 0.5 * (920 - d_left), a=AMPS, ref=np.full(AMPS.size, 0.2))
    return c


def test_selftest_profiles_route_sweeps_beyond_the_grid(tmp_path):
    # centre −2 mm (Δr offset +0.8 mm): on the ±7 mm grid only ŷ <= 5 mm is supported; the sweep over
    # the grid ±1.5 mm supports 6.5 mm, so every amplitude 1 ... 6 mm is checked (it used to FAIL
    # with 10 NaN points and max_abs_error NaN)
    c = _narrow_grid_case("N7", 7.0, 918.4)
    assert c["centre"] == pytest.approx(-2.0)
    res = run_en15302(_cone_folder(tmp_path / "n7", [c]), routes=("profiles",))
    r = res.results[0]
    assert res.passed, res.format_table()
    assert r.points_checked == 51 and r.points_unsupported == 0 and r.max_abs_error < 1e-6
    assert r.delta_r.y[0] == pytest.approx(-7.0 - PROFILES_MARGIN_MM)


def test_selftest_profiles_route_counts_unsupported_amplitudes(tmp_path):
    # centre −2 mm on a ±6 mm grid: the sweep (±7.5 mm) supports 5.5 mm; 5.6 ... 6.0 mm are not
    # checked but counted and noted, and max_abs_error is that of the computed points
    c = _narrow_grid_case("N6", 6.0, 918.4)
    res = run_en15302(_cone_folder(tmp_path / "n6", [c]))
    tab, e2e = res.results
    assert res.passed, res.format_table()
    assert e2e.points_checked == 46 and e2e.points_unsupported == 5
    assert np.isfinite(e2e.max_abs_error) and e2e.max_abs_error < 1e-6
    assert any("5 reference amplitude(s) from 5.6 to 6 mm" in n and "not checked" in n for n in e2e.notes)
    # the ±6 mm table itself supports 4 mm: 4.1 ... 6 mm are counted as unsupported there too
    assert tab.points_checked == 31 and tab.points_unsupported == 20 and tab.passed
    s = e2e.as_dict()
    assert s["points_unsupported"] == 5 and s["max_abs_error"] < 1e-6


def test_selftest_profiles_route_falls_back_to_the_grid(tmp_path):
    # wheels cut at 9 mm on the field side: the ±12 mm grid stays on the data (contact at
    # u = −λR − y >= −8... 8 mm), the sweep to ±13.5 mm does not (ShiftRangeError): the grid is used
    c = _cone_case("C1", 0.2, 0.2, 920, 920)
    profiles = {"rail_R20.csv": _crown_rail()}
    w = _cone_wheel(0.2)
    profiles["wheel_20.csv"] = w[(w[:, 0] >= -29) & (w[:, 0] <= 9)]
    res = run_en15302(_make_folder(tmp_path / "fb", [c], profiles), routes=("profiles",))
    r = res.results[0]
    assert res.passed, res.format_table()
    assert r.delta_r.y[0] == pytest.approx(-12.0) and r.delta_r.y[-1] == pytest.approx(12.0)
    assert any("do not support the sweep -13.5 ... 13.5 mm" in n and "grid -12 ... 12 mm instead" in n
               for n in r.notes)


# ----------------------------------------------------------------------------- "next to a jump"
def test_selftest_significant_jump_threshold_separates_the_benchmark_jumps(shared_data):
    """E1's resampled wheel gives 23 tread jumps of <= 0.15 mm in Δr (a property of the 1001-point
    resampling); they must not make 27 of 51 amplitudes "next to a jump" (the old rule).  The
    flange-root jumps of E1 (|y| > 6.2 mm) and every jump of E2-E4 exceed SIGNIFICANT_JUMP_MM."""
    res = run_en15302(shared_data / "en15302_2008", routes=("profiles",))
    by = {r.case: r for r in res.results}
    e1 = by["E1"]
    tread = np.abs(e1.jump_y) < 4.0
    assert tread.sum() >= 20
    assert np.max(np.abs(e1.jump_step[tread])) < SIGNIFICANT_JUMP_MM < np.min(np.abs(e1.jump_step[~tread]))
    assert e1.near_jump.sum() == 0
    for c in ("E2", "E3", "E4"):
        assert np.all(np.abs(by[c].jump_step) >= SIGNIFICANT_JUMP_MM)
    # E2/E3: the amplitudes next to their tread jump (2.999 / 2.496 mm), nothing else
    np.testing.assert_allclose(by["E2"].amplitude[by["E2"].near_jump], [2.8, 2.9, 3.0, 3.1])
    np.testing.assert_allclose(by["E3"].amplitude[by["E3"].near_jump], [2.3, 2.4, 2.5, 2.6])
