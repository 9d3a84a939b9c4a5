"""Bad input: each case raises its own error class from the library and exits 2 through the CLI.

Every file is written to tmp_path; the CLI is run in-process (``wrprofile.cli.main``) and
must print exactly one line on stderr, without a traceback.
"""

from __future__ import annotations

import numpy as np
import pytest

from wrprofile.cli import main
from wrprofile.errors import (
    ConventionError,
    ProfileError,
    ProfileFormatError,
    ProfileKindError,
    UnitError,
)
from wrprofile.io import read_profile
from wrprofile.standards import standard_profile


def _csv(path, y, z, header=""):
    path.write_text(header + "y_mm,z_mm\n" + "".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(y, z)))
    return path


def _s1002():
    s = standard_profile("S1002")
    return s.y[::8].copy(), s.z[::8].copy()


def _empty(tmp_path):
    f = tmp_path / "empty.csv"
    f.write_text("  \n\n")
    return f, []


def _binary(tmp_path):
    f = tmp_path / "garbage.whl"
    f.write_bytes(bytes(np.random.default_rng(1).integers(0, 256, 4000, dtype=np.uint8)))
    return f, []


def _control(tmp_path):
    f = tmp_path / "control.csv"
    f.write_bytes(bytes(range(1, 9)) * 200)
    return f, []


def _malformed(tmp_path):
    y, z = _s1002()
    f = _csv(tmp_path / "bad_row.csv", y, z)
    f.write_text(f.read_text() + "1.0,abc\n")
    return f, []


def _nan(tmp_path):
    y, z = _s1002()
    z[40] = np.nan
    return _csv(tmp_path / "nan.csv", y, z), []


def _inf(tmp_path):
    y, z = _s1002()
    y[10] = np.inf
    return _csv(tmp_path / "inf.csv", y, z), []


def _few(tmp_path):
    y, z = _s1002()
    return _csv(tmp_path / "few.csv", y[:: len(y) // 6][:7], z[:: len(y) // 6][:7]), []


def _repeated(tmp_path):
    y, z = _s1002()
    y, z = np.insert(y, 100, y[100]), np.insert(z, 100, z[100])
    return _csv(tmp_path / "repeated.csv", y, z), []


def _zigzag(tmp_path):
    y, z = _s1002()
    idx = np.arange(50, 350, 25)
    y[idx], y[idx + 1] = y[idx + 1].copy(), y[idx].copy()
    z[idx], z[idx + 1] = z[idx + 1].copy(), z[idx].copy()
    return _csv(tmp_path / "zigzag.csv", y, z), []


def _metres(tmp_path):
    y, z = _s1002()
    return _csv(tmp_path / "metres.csv", y / 1000, z / 1000), []


def _mirrored_declared(tmp_path):
    y, z = _s1002()
    # the header says +y field side but the flange is at +y: mirrored against its own declaration
    return _csv(tmp_path / "mirrored.csv", -y[::-1], z[::-1], "# convention: +y field side, +z down\n"), []


def _upside_down_option(tmp_path):
    y, z = _s1002()
    return _csv(tmp_path / "upside.csv", y, -z), ["--z-direction", "down"]


def _rail_for_wheel(tmp_path):
    r = standard_profile("60E1")
    return _csv(tmp_path / "rail.csv", r.y[::5], r.z[::5], "# kind: rail\n"), ["--kind", "wheel"]


def _rail_points_for_wheel(tmp_path):
    # review defect 2: 60E1 points without any header, read with --kind wheel
    r = standard_profile("60E1")
    f = tmp_path / "rail_points.csv"
    f.write_text("".join(f"{float(a)!r},{float(b)!r}\n" for a, b in zip(r.y[::5], r.z[::5])))
    return f, ["--kind", "wheel"]


CASES = [
    ("empty file", _empty, ProfileFormatError, "empty"),
    ("binary garbage", _binary, ProfileFormatError, "binary"),
    ("control characters", _control, ProfileFormatError, "not a text profile"),
    ("malformed row", _malformed, ProfileFormatError, "not a row of numbers"),
    ("NaN", _nan, ProfileError, "not finite"),
    ("inf", _inf, ProfileError, "not finite"),
    ("fewer than 10 points", _few, ProfileError, "at least 10"),
    ("repeated points", _repeated, ProfileError, "repeated"),
    ("zig-zag points", _zigzag, ProfileError, "turns back on itself"),
    ("metres", _metres, UnitError, "metres"),
    ("mirrored against its header", _mirrored_declared, ConventionError, "mirrored"),
    ("upside down against an option", _upside_down_option, ConventionError, "upside down"),
    ("rail where a wheel is expected", _rail_for_wheel, ProfileKindError, "a rail given where a wheel is expected"),
    ("undeclared rail points where a wheel is expected", _rail_points_for_wheel, ProfileKindError,
     "a rail given where a wheel is expected"),
]


def _library_call(f, args):
    opts = {}
    it = iter(args)
    for a in it:
        opts[a.lstrip("-").replace("-", "_")] = next(it)
    if "kind" in opts:
        from wrprofile.io import load_profile

        return load_profile(str(f), **opts)
    return read_profile(f, **opts)


@pytest.mark.parametrize("what,make,cls,text", CASES, ids=[c[0] for c in CASES])
def test_bad_input_error_class(tmp_path, what, make, cls, text):
    f, args = make(tmp_path)
    with pytest.raises(cls, match=text) as info:
        _library_call(f, args)
    assert type(info.value) is cls, f"{what}: {type(info.value).__name__} instead of {cls.__name__}"
    assert f.name in str(info.value)  # the message names the file


@pytest.mark.parametrize("what,make,cls,text", CASES, ids=[c[0] for c in CASES])
def test_bad_input_cli_exit_2_one_line(tmp_path, capsys, what, make, cls, text):
    f, args = make(tmp_path)
    assert main(["profile", str(f), *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("wrprofile: error: ") and err.count("\n") == 1 and "Traceback" not in err
    assert text.split()[0] in err


def test_the_fixes_named_in_the_messages_work(tmp_path):
    f, _ = _metres(tmp_path)
    assert read_profile(f, units="m").kind == "wheel"
    f, _ = _repeated(tmp_path)
    p = read_profile(f, drop_duplicates=True)
    assert "repeated point(s) dropped" in " ".join(p.provenance.steps)


def test_missing_file_exit_2(tmp_path, capsys):
    assert main(["profile", str(tmp_path / "nope.csv")]) == 2
    assert "no such file" in capsys.readouterr().err


def test_unknown_formats_list_the_valid_ones(tmp_path):
    f, _ = _metres(tmp_path)
    with pytest.raises(ProfileFormatError, match="csv, miniprof, simpack, kpf, vampire"):
        read_profile(f, fmt="dxf")


def test_extension_without_its_structure(tmp_path):
    y, z = _s1002()
    f = _csv(tmp_path / "plain.prw", y, z)
    with pytest.raises(ProfileFormatError, match="fmt='csv'"):
        read_profile(f)
    assert read_profile(f, fmt="csv").kind == "wheel"


def test_stitch_repair_can_be_refused(shared_data):
    with pytest.raises(ProfileError, match="turns back on itself"):
        read_profile(shared_data / "contact" / "avg_HR.BAN", repair=False)


def test_review_2_rail_shape_where_a_wheel_is_expected(tmp_path, capsys, shared_data):
    """Review defect 2: rails without a kind declaration given as wheels exit 2 with one line.

    ``contact --wheel rail_A.csv`` (EN 15302 rail A, z up) and ``contact --wheel SNX00500.mpt``
    (MiniProf rail parts) ran to completion with a rail as the wheel.
    """
    files = (shared_data / "en15302_2008" / "profiles" / "rail_A.csv", shared_data / "contact" / "SNX00500.mpt")
    for f in files:
        assert main(["contact", "--wheel", str(f), "--y=0:1:1"]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and "Traceback" not in err
        assert f"a rail given where a wheel is expected: {f} looks like a rail because its shape has no flange" in err
    f, _ = _rail_points_for_wheel(tmp_path)
    with pytest.raises(ProfileKindError, match="declare it in the file"):
        read_profile(f, kind="wheel")
    assert read_profile(f).kind == "rail"  # the detection itself is unchanged
