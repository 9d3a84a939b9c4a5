"""One loader and the top-level API (issue 11): wrprofile.load, names/paths/Profiles everywhere, conicity_of."""

from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

import pytest

import wrprofile
from wrprofile.errors import ProfileError, ProfileKindError

ROOT = Path(__file__).resolve().parents[1]
EXAMPLE_WHEEL = ROOT / "data" / "examples" / "contact" / "avg_wheel.whl"


def test_load_a_standard_name_a_file_and_a_profile():
    rail = wrprofile.load("60E1")
    assert rail.kind == "rail" and rail is wrprofile.standard_profile("60E1")
    wheel = wrprofile.load(EXAMPLE_WHEEL)
    assert wheel.kind == "wheel" and wheel.name == "avg_wheel"
    assert wrprofile.load(wheel) is wheel
    assert wrprofile.load(wheel, side="left").side == "left"
    assert wrprofile.load(str(EXAMPLE_WHEEL), kind="wheel").n_points == wheel.n_points


def test_load_errors_name_the_fix():
    with pytest.raises(ProfileError, match="neither a file nor a standard profile.*S1002"):
        wrprofile.load("S1003")
    with pytest.raises(ProfileKindError, match="rail"):
        wrprofile.load("60E1", kind="wheel")
    with pytest.raises(ProfileError, match="standard name, a file path or a Profile"):
        wrprofile.load(42)


def test_the_old_loaders_are_aliases():
    from wrprofile.io import load_profile, read_profile

    assert load_profile("S1002") is wrprofile.load("S1002")
    assert read_profile(EXAMPLE_WHEEL).n_points == wrprofile.load(EXAMPLE_WHEEL).n_points


def test_setup_from_profiles_takes_names_paths_and_profiles():
    a = wrprofile.Setup.from_profiles("S1002", "60E1")
    assert (a.wheel_left.name, a.wheel_right.side, a.rail_left.side) == ("S1002", "right", "left")
    b = wrprofile.Setup.from_profiles(EXAMPLE_WHEEL, wrprofile.load("60E1"))
    assert b.wheel_right.name == "avg_wheel" and b.wheel_left.side == "left"
    c = wrprofile.Setup(wheel_left="S1002", wheel_right="S1002", rail_left="60E1", rail_right="60E1")
    assert c.rail_left.side == "left" and c.describe() == a.describe()
    with pytest.raises(ProfileKindError):
        wrprofile.Setup.from_profiles("60E1", "S1002")


def test_conicity_of_applies_the_reference_amplitude_rule():
    setup = wrprofile.Setup.from_profiles("S1002", "60E1")
    r = wrprofile.conicity_of(setup)
    # TG - SR = 1435 - (1360 + 2 * 32.5) = 10 mm >= 7 mm: 3 mm (EN 14363 / TSI rule)
    assert r.reference_amplitude == 3.0 and "TG - SR = 10.000 mm" in r.reference_amplitude_basis
    assert r.tan_gamma_e_reference == pytest.approx(0.1771, abs=5e-4)
    same = wrprofile.conicity_of(wrprofile.contact_table(setup))
    assert same.tan_gamma_e_reference == pytest.approx(r.tan_gamma_e_reference, rel=1e-12)
    play = wrprofile.conicity_of(setup, tg_minus_sr_mm=6.0)
    assert play.reference_amplitude == 2.5  # ((TG - SR) - 1) / 2


def test_conicity_of_equals_the_cli(capsys):
    import json

    from wrprofile.cli import main

    assert main(["conicity", "--json"]) == 0
    cli = json.loads(capsys.readouterr().out)
    r = wrprofile.conicity_of(wrprofile.Setup.from_profiles("S1002", "60E1"))
    assert cli["tan_gamma_e_at_reference"] == pytest.approx(r.tan_gamma_e_reference, rel=1e-12)
    assert cli["reference_amplitude_basis"] == r.reference_amplitude_basis


def test_import_wrprofile_is_light_and_the_names_resolve():
    code = ("import sys, wrprofile; heavy = [m for m in ('numpy', 'pandas', 'scipy', 'matplotlib') if m in sys.modules];"
            "print(heavy); print(wrprofile.Setup.__module__, wrprofile.load.__module__, wrprofile.conicity_of.__module__)")
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=env, timeout=120)
    assert out.returncode == 0, out.stderr
    heavy, modules = out.stdout.splitlines()
    assert heavy == "[]"
    assert modules == "wrprofile.assembly wrprofile.loading wrprofile.conicity"
    assert set(wrprofile.__all__) <= set(dir(wrprofile))
    with pytest.raises(AttributeError, match="no attribute 'nope'"):
        wrprofile.nope  # noqa: B018


def test_data_path_finds_the_examples():
    p = wrprofile.data_path("examples/yq_signal.csv")
    assert p.is_file() and p.read_text().startswith("Distance [m],Ylat [kN],Qvert [kN]")
    assert wrprofile.data_path("hertz_coefficients.csv").is_file()


def test_every_api_that_takes_a_profile_takes_a_name_or_a_path():
    from wrprofile.derailment import flange_angle_from_profile
    from wrprofile.io import read_profile

    assert read_profile("60E1") is wrprofile.load("60E1")  # was a raw FileNotFoundError
    with pytest.raises(FileNotFoundError):
        read_profile("missing.whl")
    assert wrprofile.wheel_measures("S1002").flange_thickness == pytest.approx(32.5, abs=1e-6)
    # the measures take a name or a Profile; a file is loaded first (the readers use the measures)
    with pytest.raises(ProfileError, match=r"wrprofile.load"):
        wrprofile.wheel_measures(str(EXAMPLE_WHEEL))
    assert wrprofile.rail_measures("60E1").head_width == pytest.approx(72.0, abs=1e-3)
    assert wrprofile.compare_profiles("S1002", "S1002").fitted_max_distance == pytest.approx(0.0, abs=1e-9)
    assert flange_angle_from_profile("S1002") == pytest.approx(1.2217, abs=1e-4)
    with pytest.raises(ProfileKindError):
        wrprofile.wheel_measures("60E1")
