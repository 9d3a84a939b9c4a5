"""Start-up of the command line and of a contact run (issue 9 item 4): what is imported, and
that the shortcuts give what the general paths give."""

from __future__ import annotations

import contextlib
import io
import pkgutil
import os
import subprocess
import sys

import numpy as np
import pytest

import wrprofile
from wrprofile.errors import ProfileError, ProfileFormatError, ProfileKindError


def _run_code(code: str) -> str:
    env = {k: v for k, v in os.environ.items() if k != "WRPROFILE_CONTACT_ENGINE"}  # the defaults are tested
    return subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env).stdout


def test_version_answers_as_argparse_does():
    from wrprofile.cli import build_parser, main

    fast = io.StringIO()
    with contextlib.redirect_stdout(fast):
        assert main(["--version"]) == 0
    slow = io.StringIO()
    with contextlib.redirect_stdout(slow), pytest.raises(SystemExit) as exc:
        build_parser(["--version"]).parse_args(["--version"])
    assert exc.value.code == 0
    assert fast.getvalue() == slow.getvalue() == f"wrprofile {wrprofile.__version__}\n"


def test_version_imports_no_argparse_parser_machinery():
    out = _run_code("import sys; from wrprofile.cli import main\nmain(['--version'])\n"
                    "print('LOADED', sorted(m for m in ('numpy', 'pkgutil', 'inspect', 'difflib', 'typing') "
                    "if m in sys.modules))")
    assert out.splitlines()[-1] == "LOADED []"


def test_command_modules_are_what_pkgutil_lists():
    import wrprofile.cli as cli

    listed = sorted(m.name for m in pkgutil.iter_modules(cli.__path__) if not m.name.startswith("_"))
    assert cli.command_modules() == listed
    assert "contact" in listed and "_pair" not in listed


def test_a_contact_run_on_standard_names_imports_no_reader_shapely_or_pandas(tmp_path):
    # nor numba: one pair runs on the numpy engine unless --contact-engine says otherwise
    out = tmp_path / "c.csv"
    code = ("import sys; from wrprofile.cli import main\n"
            f"assert main(['contact', '--y=-1:1:0.5', '-o', {str(out)!r}]) == 0\n"
            "mods = ('wrprofile.io', 'wrprofile.convention', 'shapely', 'pandas', 'matplotlib', 'html', 'numba')\n"
            "print('LOADED', sorted(m for m in mods if m in sys.modules))")
    assert _run_code(code).splitlines()[-1] == "LOADED []"
    assert out.read_text().count("\n") == 6  # header + 5 shifts


def test_a_contact_run_on_a_file_still_reads_it(tmp_path, capsys):
    from wrprofile.cli import main
    from wrprofile.standards import generated_csv

    wheel = tmp_path / "s1002.csv"
    wheel.write_text(generated_csv("S1002"))
    out = tmp_path / "c.csv"
    assert main(["contact", "--wheel", str(wheel), "--y=-1:1:1", "-o", str(out)]) == 0
    assert "s1002" in capsys.readouterr().out.lower()


@pytest.mark.parametrize("spec, kind, side", [("S1002", "wheel", "left"), ("uic60", "rail", "right"),
                                              ("60E1", None, None), ("UIC60-21/52", "rail", "left")])
def test_a_standard_name_loads_as_the_file_loader_gives_it(spec, kind, side):
    from wrprofile.io import load_profile

    fast = wrprofile.load(spec, kind=kind, side=side)
    general = load_profile(spec, kind=kind, side=side)
    assert fast is general  # the cached standard instance
    fast, general = wrprofile.load(spec, kind=kind, side=side, align=False), \
        load_profile(spec, kind=kind, side=side, align=False)
    assert fast.provenance == general.provenance and "not aligned" in fast.provenance.steps[-1]
    assert np.array_equal(fast.y, general.y) and fast.side == general.side


@pytest.mark.parametrize("spec, kind, error", [("S1003", None, ProfileError), ("worn.whl", None, ProfileError),
                                               ("S1002", "rail", ProfileKindError),
                                               ("60E1", "axle", ProfileError)])
def test_a_bad_name_is_the_same_error_from_both_loaders(spec, kind, error):
    from wrprofile.io import load_profile

    with pytest.raises(error) as fast:
        wrprofile.load(spec, kind=kind)
    with pytest.raises(error) as general:
        load_profile(spec, kind=kind)
    assert str(fast.value) == str(general.value)
    assert ("standard profiles: S1002" in str(fast.value)) == (error is ProfileError and kind is None)


def test_reading_options_on_a_standard_name_are_still_refused():
    with pytest.raises(ProfileError, match="reading options apply to files"):
        wrprofile.load("S1002", smoothing=0.5)


def test_shipped_csv_rows_must_hold_two_numbers():
    from wrprofile.standards import parse_csv

    _, y, z = parse_csv("y_mm,z_mm\n1,2\n\n  \n3,4\n")  # blank lines are skipped, as before
    assert y.tolist() == [1.0, 3.0] and z.tolist() == [2.0, 4.0]
    for bad in ("y_mm,z_mm\n1\n2\n", "y_mm,z_mm\n1,2,3\n4,5,6\n", "y_mm,z_mm\n1,2\n3\n"):
        with pytest.raises(ProfileFormatError, match="two numbers per row"):
            parse_csv(bad, label="bad.csv")
    assert parse_csv("y_mm,z_mm\n")[1].size == 0


@pytest.mark.parametrize("analytic", [False, True])
def test_a_loop_is_still_refused_where_y_turns_back(analytic):
    from wrprofile.profile import Profile

    t = np.linspace(-np.pi, np.pi, 301)  # a trochoid with one loop, y turning back inside it
    with pytest.raises(ProfileError, match="intersects itself"):
        Profile("loop", 5 * t - 12 * np.sin(t), 12 * np.cos(t), kind="rail", analytic=analytic)


def test_the_direction_test_sees_graphs_and_their_rotations():
    from wrprofile.profile import advances_along_one_direction
    from wrprofile.standards import standard_profile

    rail = standard_profile("60E1")
    assert advances_along_one_direction(rail.y, rail.z)
    for a in (1 / 20, -0.3, 1.2, 3.0):  # a rotated graph is still one
        c, s = np.cos(a), np.sin(a)
        assert advances_along_one_direction(c * rail.y - s * rail.z, s * rail.y + c * rail.z)
    t = np.linspace(-np.pi, np.pi, 301)
    assert not advances_along_one_direction(5 * t - 12 * np.sin(t), 12 * np.cos(t))  # the loop
    assert not advances_along_one_direction([0.0, 1.0, 1.0, 0.0], [0.0, 0.0, 1.0, 1.0])  # turns 180° in all


def test_inclined_standard_rails_need_no_shapely():
    code = ("import sys, io, contextlib; from wrprofile.cli import main\n"
            "with contextlib.redirect_stdout(io.StringIO()):\n"
            "    assert main(['contact', '--inclination', '1:20', '--y=-1:1:1']) == 0\n"
            "print('LOADED', 'shapely' in sys.modules)")
    assert _run_code(code).splitlines()[-1] == "LOADED False"


try:
    from hypothesis import given, settings
    from hypothesis import strategies as st
except ImportError:  # pragma: no cover - hypothesis is a test dependency
    given = None

if given is not None:
    @settings(max_examples=300, deadline=None)
    @given(st.lists(st.tuples(st.floats(-10, 10), st.floats(-10, 10)), min_size=2, max_size=12),
           st.floats(0.0, 2 * np.pi))
    def test_the_direction_test_is_never_wrong_about_a_crossing(points, angle):
        """Whenever the test says "advances along one direction", shapely finds the polyline simple;
        and a polyline built to advance along a direction is recognised (whatever its wiggles)."""
        from shapely import LineString

        from wrprofile.profile import advances_along_one_direction

        p = np.array(points, dtype=float)
        keep = np.concatenate(([True], np.hypot(*np.diff(p, axis=0).T) > 1e-6))
        p = p[keep]
        if len(p) >= 2 and advances_along_one_direction(p[:, 0], p[:, 1]):
            assert LineString(p).is_simple
        # along u = (cos a, sin a): increasing steps along u, arbitrary ones across it
        q = np.array(points, dtype=float)  # at least two points
        steps = np.abs(q[:, 0]) + 0.1
        across = q[:, 1]
        c, s = np.cos(angle), np.sin(angle)
        along = np.cumsum(steps)
        y, z = c * along - s * across, s * along + c * across
        assert advances_along_one_direction(y, z)
        assert LineString(np.column_stack((y, z))).is_simple
