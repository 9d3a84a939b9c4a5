"""The two contact engines (numpy, numba-compiled) give the same tables; choosing one.

``docs/contact.md``, "Engines".  The rest of the suite runs with the default engine
("auto": numba where installed), so these tests are where the numpy engine's tables are
checked against it, pair by pair and column by column.
"""

from __future__ import annotations

import numpy as np
import pytest

from wrprofile import _engine
from wrprofile.assembly import Setup
from wrprofile.cli import main
from wrprofile.contact import contact_table, use_engine
from wrprofile.errors import SetupError
from wrprofile.io import read_profile
from wrprofile.standards import standard_profile

needs_numba = pytest.mark.skipif(_engine.resolve("auto") != "numba",  # installed and loading
                                 reason="the compiled engine needs numba (pip install 'wrprofile[fast]')")

#: positions, Δr, roll [mm, rad]: the engines differ by rounding only (~1e-12)
ABS = 1e-8
#: radii of curvature: near-flat points have radii of 1e5 mm and more
REL = 1e-7


def assert_same_tables(a, b):
    assert a.columns == b.columns
    ca, cb = a.column_arrays(), b.column_arrays()
    for name in ca:
        x, z = np.asarray(ca[name]), np.asarray(cb[name])
        if x.dtype.kind != "f":
            np.testing.assert_array_equal(x, z, err_msg=name)
            continue
        finite = np.isfinite(x)
        np.testing.assert_array_equal(finite, np.isfinite(z), err_msg=name)
        tol = ABS + REL * np.abs(x[finite]) if "radius" in name else ABS
        assert np.all(np.abs(x[finite] - z[finite]) <= tol), (name, np.max(np.abs(x[finite] - z[finite])))
    assert len(a.jumps) == len(b.jumps)
    for p, q in zip(a.jumps, b.jumps):
        assert (p.side, p.also) == (q.side, q.also)
        for f in ("y", "wheel_y_before", "wheel_y_after", "delta_r_before", "delta_r_after", "bracket"):
            assert abs(getattr(p, f) - getattr(q, f)) <= ABS, (f, p, q)


def _pairs(shared_data=None):
    out = {"S1002/60E1 1:40": Setup.default(),
           "S1002/60E1 1:20": Setup.from_profiles("S1002", "60E1", inclination="1:20")}
    if shared_data is not None:
        c = shared_data / "contact"
        out["Manchester"] = Setup.from_profiles(read_profile(c / "MBench_S1002_v3.prw"),
                                                read_profile(c / "MBench_UIC60_v3.prr"), inclination="inclined",
                                                gauge=1435.0, flange_back=1360.0)
        out["Car7216/60E1"] = Setup.from_profiles(read_profile(c / "Car7216_0001r.whl"), standard_profile("60E1"))
        out["Car7216/HR"] = Setup.from_profiles(read_profile(c / "Car7216_0001r.whl"), read_profile(c / "avg_HR.BAN"))
    return out


@needs_numba
@pytest.mark.parametrize("name", ["S1002/60E1 1:40", "S1002/60E1 1:20"])
@pytest.mark.parametrize("roll", [True, False])
def test_engines_agree_on_the_standard_pair(name, roll):
    setup = _pairs()[name]
    assert_same_tables(contact_table(setup, roll=roll, engine="numpy"), contact_table(setup, roll=roll, engine="numba"))


@needs_numba
@pytest.mark.parametrize("name", ["Manchester", "Car7216/60E1", "Car7216/HR"])
def test_engines_agree_on_measured_pairs(shared_data, name):
    setup = _pairs(shared_data)[name]
    y = np.round(np.arange(-70, 71) * 0.1, 10)
    assert_same_tables(contact_table(setup, y, engine="numpy"), contact_table(setup, y, engine="numba"))


@needs_numba
def test_engines_agree_on_an_asymmetric_grid(shared_data):
    # no mirror shortcut: both halves solved
    setup = _pairs(shared_data)["Car7216/60E1"]
    y = np.linspace(-6.03, 7.11, 97)
    assert_same_tables(contact_table(setup, y, engine="numpy"), contact_table(setup, y, engine="numba"))


def test_the_numpy_engine_is_mirror_exact():
    from test_contact_mirror import assert_mirror_exact

    with use_engine("numpy"):
        table = contact_table(Setup.from_profiles("S1002", "60E1", inclination="1:20"))
    assert_mirror_exact(table)


@needs_numba
def test_kernel_interpolation_is_numpys():
    from wrprofile import _kernels

    rng = np.random.default_rng(3)
    xp = np.cumsum(rng.uniform(0.001, 0.1, 500))
    fp = rng.normal(size=500)
    xs = np.concatenate((rng.uniform(xp[0] - 1, xp[-1] + 1, 2000), xp, [xp[0], xp[-1]]))
    got = np.array([_kernels._interp(x, xp, fp) for x in xs])
    np.testing.assert_array_equal(got, np.interp(xs, xp, fp))  # bit for bit


@needs_numba
def test_the_table_walk_finds_the_bisections_index():
    """``_kernels._walk`` (the fine grid's index stepped up from the previous point) returns
    ``_find``'s index for rising points, at and beyond the table's ends and for NaN too."""
    from wrprofile import _kernels

    rng = np.random.default_rng(5)
    xp = np.cumsum(rng.uniform(0.001, 0.05, 400))
    xs = np.sort(np.concatenate((rng.uniform(xp[0] - 0.5, xp[-1] + 0.5, 3000), xp[::7], [xp[0], xp[-1]])))
    j = -1
    for x in xs:
        j = _kernels._walk(x, xp, j)
        assert j == _kernels._find(x, xp), x
    assert _kernels._walk(np.nan, xp, 5) == _kernels._find(np.nan, xp)


@needs_numba
@pytest.mark.parametrize("pair", ["Car7216/60E1", "Car7216/HR"])
def test_the_pruned_roll_scan_keeps_the_cell_that_can_move_a_shift(shared_data, pair):
    """``_kernels.lowest_scan`` evaluates only the roll cells whose bound reaches the threshold;
    wherever the full scan (``contact._scan_cells``, every cell) has its highest stable crossing
    above the threshold, the pruned scan reports the same cell and height, and it reports a
    crossing above the threshold nowhere else.  Shifts over the whole flange range, at the
    solved roll and 3 mrad off it, with the solver's threshold and with lower ones (so that
    many shifts have cells above it, and many cells are still pruned)."""
    from wrprofile import _kernels, contact

    setup = _pairs(shared_data)[pair]
    sides = tuple(contact._prepare_side(setup, side, engine="numba") for side in ("left", "right"))
    y = np.round(np.arange(-95, 96) * 0.1, 10)
    phi, sl, sr = contact._solve(sides, y, True, contact.DEFAULT_TOLERANCE)
    near = contact._scan_near(sides, sl, sr)
    n_move = 0
    for off, drop in ((0.0, 0.0), (0.003, 0.0), (0.0, 0.05), (0.003, 0.2), (-0.003, 0.5)):
        p, thr = phi + off, contact._scan_threshold(sl, sr) - drop
        best, gcb = _kernels.lowest_scan(sides[0].kt, sides[1].kt, contact._KERNEL_PARAMS, y, p, contact.ROLL_SCAN,
                                         contact.ROLL_SCAN.size // 2, near[0], near[1], thr)
        fb, fg = contact._scan_cells(sides, y, p)  # every cell, the same coarse gaps
        above = (fb >= 0) & (fg > thr)
        n_move += int(above.sum())
        np.testing.assert_array_equal(best[above], fb[above])
        np.testing.assert_allclose(gcb[above], fg[above], rtol=0, atol=1e-12)
        assert not np.any((best >= 0) & (gcb > thr) & ~above)
    assert n_move > 20, "the check must see shifts whose scan can move them"


@needs_numba
@pytest.mark.parametrize("name", ["Car7216_0001r.whl", "avg_HR.BAN", "MBench_S1002_v3.prw"])
def test_the_compiled_window_curvature_is_the_numpy_fit(shared_data, name):
    """``_kernels.window_curvature`` (the lateral radii of measured profiles on the numba engine)
    is ``profile._window_curvature``'s parabola fit to rounding, over the whole profile."""
    from wrprofile import _kernels
    from wrprofile.profile import WINDOW_POINTS, _window_curvature

    p = read_profile(shared_data / "contact" / name)
    s = np.linspace(0.0, p.arc_length[-1], 2001)
    x, inner, c = p._pp
    got = _kernels.window_curvature(x, inner, c, s, 4.0, float(p.arc_length[-1]), WINDOW_POINTS)
    want = _window_curvature(p, s, 4.0)
    np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-14)


@needs_numba
@pytest.mark.parametrize("pair", ["Car7216/60E1"])
def test_the_compiled_band_scan_is_the_numpy_one(shared_data, pair):
    """``_kernels.band_scan`` (the near-contact band on the numba engine) gives the numpy
    function's band, waviness and edge flags on the same contact points (worn pairs with wide,
    wavy bands: the flags differ between rows)."""
    from dataclasses import replace

    from wrprofile import contact

    setup = _pairs(shared_data)[pair]
    y = np.round(np.arange(-95, 96) * 0.1, 10)
    wavy = []
    for side in ("left", "right"):
        sd = contact._prepare_side(setup, side, engine="numba")
        phi, sl, sr = contact._solve((contact._prepare_side(setup, "left", engine="numba"), sd) if side == "right"
                                     else (sd, contact._prepare_side(setup, "right", engine="numba")), y, True,
                                     contact.DEFAULT_TOLERANCE)
        st = sl if side == "left" else sr
        sw = st.sw[np.arange(y.size), st.primary]
        c, s = np.cos(phi), np.sin(phi)
        for reach in (contact._BAND_FIRST_REACH, contact._BAND_REACH):
            got = contact._band_scan(sd, sw, st.delta, y, c, s, reach)
            want = contact._band_scan(replace(sd, kt=None), sw, st.delta, y, c, s, reach)
            np.testing.assert_allclose(got[0], want[0], rtol=0, atol=1e-9)
            np.testing.assert_array_equal(got[1], want[1])
            np.testing.assert_array_equal(got[2], want[2])
            wavy.append(got[1])
    wavy = np.concatenate(wavy)
    assert wavy.any() and not wavy.all(), "the pair must have wavy and smooth bands"


def test_engine_choice(monkeypatch):
    monkeypatch.delenv("WRPROFILE_CONTACT_ENGINE", raising=False)
    monkeypatch.setattr(_engine, "have_numba", lambda: True)
    monkeypatch.setattr(_engine, "_KERNELS_OK", [None])  # as if the kernels had imported
    assert _engine.resolve() == "numba"  # auto, numba installed
    assert _engine.resolve("numpy") == "numpy"
    with use_engine("numpy"):
        assert _engine.resolve() == "numpy"
        assert _engine.resolve("numba") == "numba"  # the argument wins
    monkeypatch.setenv("WRPROFILE_CONTACT_ENGINE", "numpy")
    assert _engine.resolve() == "numpy"
    with use_engine("numba"):
        assert _engine.resolve() == "numba"  # the context wins over the environment
    monkeypatch.setenv("WRPROFILE_CONTACT_ENGINE", "fortran")
    with pytest.raises(SetupError, match="unknown contact engine 'fortran'.*auto, numpy, numba"):
        _engine.resolve()
    monkeypatch.delenv("WRPROFILE_CONTACT_ENGINE")
    # a numba that is installed but does not load: auto falls back, an explicit request says why
    monkeypatch.setattr(_engine, "_KERNELS_OK", [RuntimeError("no locator available")])
    assert _engine.resolve("auto") == "numpy"
    with pytest.raises(SetupError, match="does not load here.*NUMBA_CACHE_DIR"):
        _engine.resolve("numba")
    # no numba at all
    monkeypatch.setattr(_engine, "have_numba", lambda: False)
    assert _engine.resolve("auto") == "numpy"
    with pytest.raises(SetupError, match=r"pip install 'wrprofile\[fast\]'"):
        contact_table(Setup.default(), engine="numba")


def test_a_fleet_takes_the_engine_in_force_and_refuses_one_that_cannot_run(tmp_path, monkeypatch):
    from wrprofile.batch import FleetOptions, fleet_table
    from wrprofile.synthetic import wear_family, write_fleet
    from wrprofile.tables import read_metadata

    monkeypatch.delenv("WRPROFILE_CONTACT_ENGINE", raising=False)
    write_fleet(tmp_path, wear_family(1, hollow=(0.0, 1.0), n_points=400, seed=1))
    wheels = sorted(tmp_path.glob("*.whl"))
    options = FleetOptions(shifts=(-3.0, 3.0, 0.5), smoothing=0)
    assert options.contact_engine is None
    with use_engine("numpy"):  # a context does not cross into worker processes: the fleet passes it on
        fleet_table(wheels, ["60E1"], options=options, output=tmp_path / "a.csv")
    assert read_metadata(tmp_path / "a.csv")["run"]["contact_engine"] == "numpy (asked: numpy)"
    monkeypatch.setattr(_engine, "have_numba", lambda: False)
    monkeypatch.delenv("WRPROFILE_CONTACT_ENGINE", raising=False)
    with pytest.raises(SetupError, match=r"needs numba") as exc:
        fleet_table(wheels, ["60E1"], options=FleetOptions(contact_engine="numba"), output=tmp_path / "b.csv")
    assert not (tmp_path / "b.csv").exists()  # refused before any work
    assert "WRPROFILE_CONTACT_ENGINE" not in str(exc.value)
    monkeypatch.setenv("WRPROFILE_CONTACT_ENGINE", "numba")  # the fix names the variable that chose numba
    with pytest.raises(SetupError, match=r"needs numba.*set WRPROFILE_CONTACT_ENGINE=auto"):
        fleet_table(wheels, ["60E1"], options=FleetOptions(), output=tmp_path / "b.csv")


@needs_numba
def test_cli_engine_option(tmp_path, capsys, monkeypatch):
    monkeypatch.delenv("WRPROFILE_CONTACT_ENGINE", raising=False)
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    assert main(["contact", "--y", "-3:3:0.5", "-o", str(a)]) == 0
    assert main(["contact", "--y", "-3:3:0.5", "--contact-engine", "numba", "-o", str(b)]) == 0
    assert a.read_text() == b.read_text()  # the CSV carries 10 significant digits
    monkeypatch.setenv("WRPROFILE_CONTACT_ENGINE", "fortran")
    capsys.readouterr()
    assert main(["contact", "--y", "-1:1:0.5", "-o", str(a)]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "unknown contact engine 'fortran'" in err[0], err


@needs_numba
def test_nothing_is_left_to_compile_once_the_kernels_ran(shared_data):
    """``_engine.pending_compilation`` (the CLI's compile notice) lists no kernel once every one
    has run: a pair through the roll scan, dense check, branch polish, band and window fit
    (Car7216 on 60E1), and the contact check of a setup (``_has_contact``, the 1-D gaps)."""
    from wrprofile import contact

    setup = _pairs(shared_data)["Car7216/60E1"]
    contact_table(setup, engine="numba")
    assert contact._has_contact(contact._prepare_side(setup, "right", engine="numba"), np.zeros(3))
    pending, where = _engine.pending_compilation()
    assert pending == () and where


@needs_numba
@pytest.mark.parametrize("tty", [True, False])
def test_the_cli_says_when_the_kernels_compile(tmp_path, monkeypatch, tty):
    """On a terminal, a command on the numba engine says in one line that the kernels compile
    first (once per installation; 20-40 s that would otherwise pass in silence); never when
    stderr is not a terminal (logs, pipes, these tests), nor on the numpy engine."""
    import io
    import sys

    class Term(io.StringIO):
        def isatty(self):
            return tty

    monkeypatch.delenv("WRPROFILE_CONTACT_ENGINE", raising=False)
    monkeypatch.setattr(_engine, "pending_compilation", lambda: (("roll_solve",), "/cache/dir"))
    err = Term()
    monkeypatch.setattr(sys, "stderr", err)
    out = tmp_path / "a.csv"
    assert main(["contact", "--y", "-1:1:0.5", "--contact-engine", "numba", "-o", str(out)]) == 0
    said = err.getvalue()
    if tty:
        assert said.count("\n") == 1 and "compiling the numba contact kernels" in said and "/cache/dir" in said, said
    else:
        assert said == ""
    err.truncate(0)
    err.seek(0)
    assert main(["contact", "--y", "-1:1:0.5", "-o", str(out)]) == 0  # numpy: nothing to compile
    assert err.getvalue() == ""


@needs_numba
def test_fleet_rows_are_the_same_with_either_engine(tmp_path):
    from dataclasses import replace

    import pandas as pd

    from wrprofile.batch import FleetOptions, fleet_table
    from wrprofile.tables import read_metadata
    from wrprofile.synthetic import wear_family, write_fleet

    write_fleet(tmp_path, wear_family(3, hollow=(0.0, 1.5), noise_y=0.01, noise_z=0.01, n_points=800, seed=5))
    wheels = sorted(tmp_path.glob("*.whl"))
    base = FleetOptions(shifts=(-8.0, 8.0, 0.1))
    out = {}
    for engine in ("numpy", "numba"):
        out[engine] = fleet_table(wheels, ["60E1"], options=replace(base, contact_engine=engine),
                                  output=tmp_path / f"{engine}.csv")
        meta = read_metadata(tmp_path / f"{engine}.csv")
        assert meta["run"]["contact_engine"] == f"{engine} (asked: {engine})"
    a, b = out["numpy"], out["numba"]
    assert (a["status"] == "ok").all() and list(a.columns) == list(b.columns)
    for c in a.columns:
        if pd.api.types.is_float_dtype(a[c]):
            assert np.allclose(a[c], b[c], rtol=1e-7, atol=1e-8, equal_nan=True), c
        elif c not in ("seconds",):
            assert a[c].astype(str).tolist() == b[c].astype(str).tolist(), c
    with pytest.raises(SetupError, match="unknown contact engine"):
        FleetOptions(contact_engine="gpu")


@pytest.mark.parametrize("engine", ["numpy", pytest.param("numba", marks=needs_numba)])
def test_the_equilibrium_scan_bound_changes_nothing(shared_data, monkeypatch, engine):
    """The roll scan skips the shifts (and, compiled, the roll angles) its upper bound rules
    out (contact._scan_suspects, _kernels.lowest_scan); with a threshold of -inf nothing is
    skipped, and the table is the same, bit for bit (Car7216 on 60E1: steep worn flanks,
    several equilibria possible, jumps located by subdivision)."""
    from wrprofile import contact

    setup = _pairs(shared_data)["Car7216/60E1"]
    y = np.round(np.arange(-80, 81) * 0.1, 10)
    pruned = contact_table(setup, y, engine=engine)
    scanned = []
    monkeypatch.setattr(contact, "_scan_threshold",
                        lambda sl, sr: scanned.append(sl.delta.size) or np.full(sl.delta.size, -np.inf))
    full = contact_table(setup, y, engine=engine)
    assert scanned, "the pair must go through the equilibrium scan"
    ca, cb = pruned.column_arrays(), full.column_arrays()
    for name in ca:
        np.testing.assert_array_equal(np.asarray(ca[name]), np.asarray(cb[name]), err_msg=name)
    assert pruned.jumps == full.jumps
