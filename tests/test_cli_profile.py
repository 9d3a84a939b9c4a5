"""``wrprofile profile`` and ``wrprofile convert``: in-process (``wrprofile.cli.main``) and as a subprocess."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

from wrprofile.cli import main
from wrprofile.io import read_profile


def _json(capsys, argv):
    assert main(argv) == 0
    return json.loads(capsys.readouterr().out)


def test_profile_json_standard_wheel(capsys):
    d = _json(capsys, ["profile", "S1002", "--json"])
    assert d["kind"] == "wheel" and d["name"] == "S1002" and d["n_points"] > 1000
    # docs/standards.md §1.1: Sh 28.000, Sd 32.500, qR 10.793816, flank 70.0°
    assert d["flange_height_mm"] == pytest.approx(28.0, abs=1e-5)
    assert d["flange_thickness_mm"] == pytest.approx(32.5, abs=1e-5)
    assert d["qr_mm"] == pytest.approx(10.793816, abs=1e-4)
    assert d["max_flange_angle_deg"] == pytest.approx(70.0, abs=0.01)
    assert d["y_range_mm"] == pytest.approx([-70.0, 60.0])
    assert "exact definition" in d["smoothing"]


def test_profile_json_measured_wheel(capsys, shared_data):
    f = shared_data / "contact" / "Car7216_0001r.whl"
    d = _json(capsys, ["profile", str(f), "--json"])
    for key in ("kind", "n_points", "flange_height_mm", "flange_thickness_mm", "qr_mm", "max_flange_angle_deg",
                "name", "format", "file", "side", "provenance_steps", "smoothing", "y_range_mm"):
        assert key in d, key
    assert d["kind"] == "wheel" and d["format"] == "miniprof" and d["file"] == str(f) and d["side"] == "right"
    assert 25 <= d["flange_height_mm"] <= 38 and d["flange_thickness_mm"] == pytest.approx(33.1, abs=0.15)
    steps = " ".join(d["provenance_steps"])
    assert "vertical:" in steps and "flange back found" in steps and "tread reference" in steps


def test_profile_json_rail(capsys, shared_data):
    d = _json(capsys, ["profile", str(shared_data / "contact" / "uic60_true.prr"), "--json"])
    assert d["kind"] == "rail"
    assert d["head_width_mm"] == pytest.approx(80.84, abs=0.01)  # vertical sides 2 x 40.436 mm
    assert d["gauge_point_y_mm"] == pytest.approx(-40.344, abs=0.01)
    d = _json(capsys, ["profile", "60E1", "--json"])
    assert d["head_width_mm"] == pytest.approx(71.9996, abs=1e-3)  # docs/standards.md §1.2
    assert d["gauge_point_y_mm"] == pytest.approx(-35.9813, abs=1e-3)


def test_profile_text_summary(capsys, shared_data):
    assert main(["profile", str(shared_data / "contact" / "avg_wheel.whl")]) == 0
    out = capsys.readouterr().out
    assert "avg_wheel: wheel (right)" in out and "flange thickness Sd" in out and "steps:" in out
    assert "32.58/37.11/14.71" in out  # the header values are reported as metadata, not used


def test_profile_options_are_applied(capsys, tmp_path):
    from wrprofile.standards import standard_profile

    s = standard_profile("S1002")
    f = tmp_path / "m.csv"
    f.write_text("y,z\n" + "".join(f"{a / 1000:.12f},{-b / 1000:.12f}\n" for a, b in zip(s.y[::4], s.z[::4])))
    d = _json(capsys, ["profile", str(f), "--units", "m", "--z-direction", "up", "--no-align", "--json"])
    steps = " ".join(d["provenance_steps"])
    assert "units given as m" in steps and "z-direction option (up)" in steps and "not aligned" in steps
    assert d["flange_height_mm"] == pytest.approx(28.0, abs=1e-3)


def test_profile_export_canonical_csv(capsys, tmp_path, shared_data):
    src = shared_data / "contact" / "MBench_UIC60_v3.ban"
    out = tmp_path / "rail.csv"
    d = _json(capsys, ["profile", str(src), "--json", "--export", str(out)])
    assert d["export"] == str(out)
    text = out.read_text()
    assert text.startswith("y_mm,z_mm\n")  # plain CSV; the metadata in rail.csv.json
    assert json.loads((tmp_path / "rail.csv.json").read_text())["profile"] == "MBench_UIC60_v3"
    back = read_profile(out)
    orig = read_profile(src)
    assert np.abs(back.y - orig.y).max() < 1e-6 and np.abs(back.z - orig.z).max() < 1e-6


@pytest.mark.parametrize("fmt,ext", [("csv", ".csv"), ("simpack", ".prw"), ("kpf", ".wheel"), ("miniprof", ".whl")])
def test_convert(capsys, tmp_path, shared_data, fmt, ext):
    src = shared_data / "contact" / "avg_wheel.whl"
    out = tmp_path / f"w{ext}"
    assert main(["convert", str(src), str(out), "--format", fmt, "--quiet"]) == 0
    assert "-> " in capsys.readouterr().out
    a, b = read_profile(src), read_profile(out)
    assert np.abs(a.y - b.y).max() < 1e-6 and np.abs(a.z - b.z).max() < 1e-6


def test_convert_reading_options_and_errors(capsys, tmp_path, shared_data):
    src = shared_data / "contact" / "avg_HR.BAN"
    assert main(["convert", str(src), str(tmp_path / "r.rail"), "--kind", "rail"]) == 0
    assert "stitch repair" in capsys.readouterr().out
    assert main(["convert", str(src), str(tmp_path / "r.whl")]) == 2  # a rail into a wheel file
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "use .ban" in err
    assert main(["convert", "S1002", str(tmp_path / "x.unknown")]) == 2
    assert "output format" in capsys.readouterr().err


def test_argparse_errors_exit_2(capsys):
    with pytest.raises(SystemExit) as e:
        main(["profile", "S1002", "--kind", "axle"])
    assert e.value.code == 2
    assert "invalid choice" in capsys.readouterr().err


def test_standard_name_with_file_options_is_refused(capsys):
    assert main(["profile", "S1002", "--units", "m"]) == 2
    assert "reading options apply to files, not to the standard profile S1002: units='m'" in capsys.readouterr().err


def test_review_10_reading_options_on_a_standard_profile_are_not_ignored(capsys):
    """Review defect 10: ``profile S1002 --smoothing 5`` and ``profile 60E1 --no-align`` were silently ignored.

    --smoothing on a standard is refused (exit 2, one line, naming the option); --no-align is
    meaningful and recorded: the standard's own origin is the canonical one, so nothing moves.
    """
    from wrprofile.errors import ProfileError
    from wrprofile.io import load_profile
    from wrprofile.standards import standard_profile

    assert main(["profile", "S1002", "--smoothing", "5"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1
    assert "reading options apply to files, not to the standard profile S1002: smoothing=5.0 (CLI --smoothing)" in err
    for name in ("60E1", "S1002"):
        d = _json(capsys, ["profile", name, "--no-align", "--json"])
        assert any(s.startswith("not aligned (align=False): the standard's own origin is kept")
                   for s in d["provenance_steps"])
        p, q = load_profile(name, align=False), standard_profile(name)
        assert np.array_equal(p.y, q.y) and np.array_equal(p.z, q.z)
    assert "not aligned" not in " ".join(load_profile("60E1").provenance.steps)
    # the defaults of read_profile are not "options given"; an unknown keyword is a TypeError
    assert load_profile("60E1", repair=True, drop_duplicates=False, smoothing=None).name == "60E1"
    with pytest.raises(ProfileError, match="smoothing='gcv'"):
        load_profile("S1002", smoothing="gcv")
    with pytest.raises(TypeError, match="smothing"):
        load_profile("S1002", smothing=5)


def _run(*args):
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)
    return subprocess.run([sys.executable, "-m", "wrprofile", *args], capture_output=True, text=True, env=env,
                          timeout=120)


def test_subprocess_profile_json_and_error(tmp_path):
    r = _run("profile", "60E1", "--json")
    assert r.returncode == 0, r.stderr
    d = json.loads(r.stdout)
    assert d["kind"] == "rail" and d["gauge_point_y_mm"] == pytest.approx(-35.9813, abs=1e-3)
    f = tmp_path / "empty.csv"
    f.write_text("")
    r = _run("profile", str(f))
    assert r.returncode == 2 and r.stderr.startswith("wrprofile: error:") and r.stderr.count("\n") == 1


def test_side_from_the_file_unless_given(capsys, shared_data):
    f = str(shared_data / "contact" / "left-wheel-v1-pre-dry.whl")
    assert _json(capsys, ["profile", f, "--json"])["side"] == "left"
    assert _json(capsys, ["profile", f, "--side", "right", "--json"])["side"] == "right"


def test_review_5_cli_warns_about_an_implausible_lateral_reference(capsys, tmp_path):
    """Review defect 5: S1002 without its flange back, moved by +10 mm (Sd 42.2): exit 0, one warning line on stderr."""
    from wrprofile.standards import standard_profile

    s = standard_profile("S1002")
    keep = s.y > -69.6
    for dy, warned in ((0.0, False), (10.0, True)):
        f = tmp_path / f"shift{dy:g}.csv"
        f.write_text("".join(f"{a + dy:.10f},{b:.10f}\n" for a, b in zip(s.y[keep][::3], s.z[keep][::3])))
        for extra in ([], ["--no-align"]):
            assert main(["profile", str(f), "--json", *extra]) == 0
            cap = capsys.readouterr()
            d = json.loads(cap.out)
            assert bool(d["warnings"]) is warned, (dy, extra)
            if warned:
                assert d["flange_thickness_mm"] == pytest.approx(42.2, abs=0.05)  # the taping line moved too
                assert cap.err.count("\n") == 1
                assert cap.err.startswith("wrprofile: warning: the lateral reference is probably wrong: Sd = 42.2 mm")
            else:
                assert cap.err == ""


def test_review_8_cli_head_width_of_49e1_and_of_a_canted_rail(capsys, shared_data):
    """49E1 gets its width with its own 1:17.2 flank (docs/standards.md §1.2: 66.99980); the canted
    Manchester rail is measured levelled, and the output says so."""
    d = _json(capsys, ["profile", "49E1", "--json"])
    assert d["head_width_mm"] == pytest.approx(66.9998, abs=2e-4) and d["flank_inclination_1_to_n"] == 17.2
    assert d["head_width_levelled_by_deg"] is None and d["measure_notes"] == []
    for ext in (".ban", ".prr"):
        d = _json(capsys, ["profile", str(shared_data / "contact" / f"MBench_UIC60_v3{ext}"), "--json"])
        assert d["head_width_mm"] == pytest.approx(72.031, abs=2e-3), ext
        assert d["head_width_levelled_by_deg"] == pytest.approx(-1.432, abs=1e-3)
        assert any("levelling the rail by -1.432°" in n for n in d["measure_notes"])
