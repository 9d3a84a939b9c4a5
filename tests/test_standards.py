"""The standard profile library against ``docs/standards.md`` §1.1.

Every number below is quoted from the definitions in docs/standards.md (section given in each test name or
docstring); tolerances follow the number of digits printed there.
"""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st_
from scipy.optimize import brentq

from wrprofile import standards as st
from wrprofile._resources import resource_file, resource_text
from wrprofile.errors import ProfileError, ProfileFormatError
from wrprofile.profile import Profile

RAILS = ("60E1", "UIC60-21/52", "54E1", "60E2", "49E1", "56E1")


def _half(x: float, decimals: int) -> float:
    """Half a unit of the last printed digit: the tolerance of a rounded number."""
    return 0.5 * 10.0**-decimals * (1 + 1e-9)


# ============================================================================ S1002 definition
def test_profiles_2_1_value_at_taping_line_and_flange_tip():
    assert st.s1002_z(0.0) == pytest.approx(0.0, abs=1e-15)
    assert st.s1002_z(-55.0) == pytest.approx(28.0, abs=1e-9)  # section G: 16 + 12


def test_profiles_2_2_joint_values():
    """F at the joints (4 decimals printed), including F(-70) at the flange back."""
    expected = {
        -62.764705882: 25.1493,
        -49.662510381: 26.7476,
        -39.764473993: 15.6753,
        -38.426669071: 11.9997,
        -35.0: 6.8675,
        -26.0: 2.7410,
        32.15796: -0.7795,
        60.0: -2.6357,
        -70.0: 9.5193,
    }
    y = np.array(list(expected))
    assert st.s1002_z(y) == pytest.approx(np.array(list(expected.values())), abs=_half(0, 4))


def test_profiles_2_3_joint_jumps_and_kinks():
    """Value jumps D/C 1.18e-4, C/B 3.65e-5, others < 1e-7 mm; slope kinks <= 2.4e-4°."""
    dz, da = st.S1002_CURVE.joint_jumps()
    names = [f"{a.name}/{b.name}" for a, b in zip(st.S1002_CURVE.elements[:-1], st.S1002_CURVE.elements[1:])]
    jumps = dict(zip(names, np.abs(dz)))
    assert jumps["D/C"] == pytest.approx(1.18e-4, abs=_half(0, 6))
    assert jumps["C/B"] == pytest.approx(3.65e-5, abs=_half(0, 7))
    assert all(v < 1e-7 for k, v in jumps.items() if k not in ("D/C", "C/B"))
    assert np.degrees(np.abs(da)).max() <= 2.4e-4 + _half(0, 5)


def test_profiles_2_1_section_e_flank_angle_70_degrees():
    e = next(e for e in st.S1002_CURVE.elements if e.name == "E")
    assert math.degrees(math.atan(-e.gradient)) == pytest.approx(70.0, abs=1e-4)
    y = np.linspace(e.y0, e.y1, 7)[1:-1]
    assert np.degrees(np.arctan(-st.s1002_slope(y))) == pytest.approx(70.0, abs=1e-4)


def test_profiles_2_2_tread_derivatives_and_radii():
    """F'(0) = -0.0335854, F''(0) = 3.13136e-3 1/mm; radii 319.9, 93.7, -432.6, -200.6 mm."""
    assert st.s1002_slope(0.0) == pytest.approx(-0.0335854, abs=_half(0, 7))
    assert st.s1002_second_derivative(0.0) == pytest.approx(3.13136e-3, abs=_half(0, 8))
    r = 1.0 / st.s1002_curvature(np.array([0.0, -20.0, 20.0, 30.0]))
    assert r == pytest.approx([319.9, 93.7, -432.6, -200.6], abs=_half(0, 1))


def test_profiles_2_2_lateral_radius_sign_of_the_tread():
    """Profile.lateral_radius is convex-positive: S1002's tread at the taping line is hollow (-319.9 mm)."""
    p = st.standard_profile("S1002")
    r = p.lateral_radius(np.array([0.0, -20.0, 20.0, 30.0]))
    # 1e-4 relative: interpolating spline through 0.05 mm samples of the exact curve
    assert r == pytest.approx([-319.89021, -93.69592, 432.56881, 200.60802], rel=1e-5)


@pytest.mark.parametrize(
    "section, y, radius",
    [("D", -36.7, -13.0), ("F", -45.0, 20.0), ("G", -55.0, 12.0), ("H", -66.0, 20.5)],
)
def test_profiles_2_2_arc_radii(section, y, radius):
    """Arcs D/F/G/H: exact radii 13 (concave flange root) / 20 / 12 / 20.5 mm (convex)."""
    e = next(e for e in st.S1002_CURVE.elements if e.name == section)
    assert e.y0 < y < e.y1
    assert abs(1.0 / st.s1002_curvature(y)) == pytest.approx(abs(radius), rel=1e-12)
    assert st.standard_profile("S1002").lateral_radius(np.array([y]))[0] == pytest.approx(radius, rel=1e-5)


def test_profiles_2_1_range_and_optional_chamfer():
    with pytest.raises(ProfileError, match=r"outside the definition range \[-70, 60\]"):
        st.s1002_z(60.5)
    with pytest.raises(ProfileError, match="outside"):
        st.s1002_z(np.array([0.0, np.nan]))
    # GENSYS S1002.wheel: 45° from y = 60 to 65, z from -2.636 to -7.636 (3 decimals printed)
    assert st.s1002_z(np.array([60.0, 65.0]), chamfer=True) == pytest.approx([-2.636, -7.636], abs=_half(0, 3))
    assert st.s1002_slope(62.0, chamfer=True) == -1.0
    p = st.standard_profile_exact("S1002", chamfer=True)
    assert p.y[-1] == 65.0 and "chamfer" in p.provenance.source
    assert st.standard_profile("S1002").y[-1] == 60.0  # the shipped wheel has no chamfer
    with pytest.raises(ProfileError, match="S1002 wheel only"):
        st.standard_definition("60E1", chamfer=True)


@settings(max_examples=50, deadline=None)
@given(st_.lists(st_.floats(-70.0, 60.0), min_size=1, max_size=20))
def test_s1002_z_vectorised_equals_scalar(ys):
    y = np.array(ys)
    assert np.array_equal(st.s1002_z(y), np.array([float(st.s1002_z(v)) for v in ys]))


# ============================================================================ rail heads
TANGENCY = {  # docs/standards.md §1.2: arc -> flank tangency (y, z), width at tangency, width 14 mm below, flank bottom
    "60E1": ((35.99981, 14.29996), 71.99962, 71.96267, (37.0486, 35.2753)),
    "54E1": ((35.00006, 14.10005), 70.00012, 69.98934, (35.9979, 34.0574)),
    "60E2": ((35.99992, 14.30017), 71.99985, 71.95850, (37.0487, 35.2753)),
    "49E1": ((33.49990, 13.99995), 66.99980, 66.99980, (34.9129, 38.3036)),
    "56E1": ((34.92507, 14.53006), 69.85014, 69.77487, (35.8938, 33.9052)),
}
CENTRES = {  # docs/standards.md §1.2, derived centres (4 decimals)
    "60E1": [(0, 300), (7.5005, 80.1279), (23.0160, 14.9491)],
    "54E1": [(0, 300), (7.3421, 80.1225), (22.0163, 14.7492)],
    "60E2": [(0, 200), (7.7278, 70.2299), (20.6328, 17.7946), (28.0099, 14.6997)],
    "49E1": [(0, 300), (5.5979, 80.0712), (20.5218, 14.7545)],
    "56E1": [(0, 305), (4.3477, 80.0420), (22.2409, 15.1643)],
}


@pytest.mark.parametrize("name", sorted(CENTRES))
def test_profiles_3_2_arc_centres(name):
    g = st.rail_head_geometry(name)
    assert np.array(g.centres) == pytest.approx(np.array(CENTRES[name], dtype=float), abs=_half(0, 4))


def _exact_width_at_depth(curve: st.PiecewiseCurve, depth: float) -> float:
    lo, hi = curve.y_range
    f = lambda y: float(curve.z(y)) - depth
    return brentq(f, 0.0, hi, xtol=1e-13) - brentq(f, lo, 0.0, xtol=1e-13)


@pytest.mark.parametrize("name", sorted(TANGENCY))
def test_profiles_3_3_tangency_widths_and_flank_bottom(name):
    tangency, width, width14, flank_bottom = TANGENCY[name]
    g = st.rail_head_geometry(name)
    assert g.tangency == pytest.approx(tangency, abs=_half(0, 5))
    assert g.head_width_at_tangency == pytest.approx(width, abs=_half(0, 5))
    assert _exact_width_at_depth(g.curve, 14.0) == pytest.approx(width14, abs=_half(0, 5))
    assert g.flank_bottom == pytest.approx(flank_bottom, abs=_half(0, 4))
    # the last arc ends exactly where its slope is 1:n, and the flank keeps it
    n = g.definition.flank_inclination
    ty, fy = g.tangency[0], g.flank_bottom[0]
    assert float(g.curve.slope(ty)) == pytest.approx(n, rel=1e-9)
    assert float(g.curve.slope(0.5 * (ty + fy))) == n


@pytest.mark.parametrize(
    "name,nominal", [("60E1", 72.0), ("54E1", 70.0), ("60E2", 72.0), ("49E1", 67.0), ("56E1", 69.85)]
)
def test_profiles_3_3_nominal_head_width_reproduced(name, nominal):
    """The nominal head width is reproduced to <= 0.0004 mm at the tangency."""
    assert abs(st.rail_head_geometry(name).head_width_at_tangency - nominal) <= 0.0004


@pytest.mark.parametrize("name", RAILS)
def test_profiles_3_3_junctions_are_c1(name):
    """All element junctions of the rail heads: no value jump, kinks <= 9e-7°."""
    dz, da = st.rail_head_geometry(name).curve.joint_jumps()
    assert np.abs(dz).max() < 1e-12
    assert np.degrees(np.abs(da)).max() <= 9e-7


def test_profiles_3_4_gensys_construction_of_60e1():
    """R13 ended at X3 = 36.000 with a 1:20 line: dy 1.9e-4, dz 3.8e-3 mm, slope mismatch 0.017°."""
    g = st.rail_head_geometry("60E1")
    r13 = next(e for e in g.curve.elements if e.name == "R13" and e.y0 > 0)
    ty, tz = g.tangency
    z36 = float(r13.z(36.0))  # the arc continued to y = 36
    assert 36.0 - ty == pytest.approx(1.9e-4, abs=_half(0, 5))
    assert z36 - tz == pytest.approx(3.8e-3, abs=_half(0, 4))
    assert math.degrees(math.atan(float(r13.slope(36.0))) - math.atan(20.0)) == pytest.approx(0.017, abs=_half(0, 3))


def test_profiles_3_6_uic60_21_52_variant():
    """The circulated variant: 60E1 arcs with break widths 21/52; tangency at 36.010 / 14.262."""
    d = st.RAIL_HEADS["UIC60-21/52"]
    assert d.radii == st.RAIL_HEADS["60E1"].radii and d.break_widths == (21.0, 52.0)
    assert st.rail_head_geometry(d).tangency == pytest.approx((36.010, 14.262), abs=_half(0, 3))
    # (its normal distance to 60E1, at most 0.04 mm, is checked in test_measures.py)


@pytest.mark.parametrize("name", RAILS)
def test_profiles_3_5_piecewise_radii_via_lateral_radius(name):
    """Exact piecewise constant curvature (convex positive), zero on the flank, away from the breaks."""
    g = st.rail_head_geometry(name)
    p = st.standard_profile(name)
    arcs = [e for e in g.curve.elements if isinstance(e, st.CircularArc)]
    for e in arcs:
        y = np.linspace(e.y0, e.y1, 9)[2:-2]  # interior, at least 1/8 of the arc from the breaks
        assert p.lateral_radius(y) == pytest.approx(e.radius, rel=1e-4), e.name
    flank = [e for e in g.curve.elements if e.name == "flank"]
    for e in flank:
        y = np.linspace(e.y0, e.y1, 9)[2:-2]
        assert np.all(np.abs(p.lateral_radius(y)) > 1e4)


@settings(max_examples=30, deadline=None)
@given(st_.sampled_from(RAILS), st_.floats(0.0, 1.0))
def test_rail_heads_are_symmetric(name, frac):
    curve = st.standard_definition(name)
    y = frac * curve.y_range[1]
    assert float(curve.z(-y)) == pytest.approx(float(curve.z(y)), abs=1e-12)
    assert float(curve.slope(-y)) == pytest.approx(-float(curve.slope(y)), abs=1e-9)


# ============================================================================ sampling and shipped data
@pytest.mark.parametrize("name", st.STANDARD_NAMES)
def test_sampling_keeps_joints_and_spacing(name):
    curve = st.standard_definition(name)
    p = st.standard_profile_exact(name)
    steps = np.hypot(np.diff(p.y), np.diff(p.z))
    bridged = np.zeros(steps.size, dtype=bool)
    for lo, hi in curve.bridges():
        bridged |= (p.y[:-1] <= hi) & (p.y[1:] >= lo)
    assert steps[~bridged].max() <= st.DEFAULT_SPACING * (1 + 1e-9)
    assert steps.min() >= 0.5 * st.DEFAULT_JOINT_SPACING
    kept = [e.y0 for e in curve.elements] + [curve.elements[-1].y1]
    for yj in kept:
        if not any(lo < yj < hi for lo, hi in curve.bridges()):
            assert np.min(np.abs(p.y - yj)) < 1e-12, yj
    # every sample lies on the definition (arcs are sampled in angle, checked with the
    # sqrt form, which loses digits near a vertical tangent)
    assert p.z == pytest.approx(curve.z(p.y), abs=1e-9)
    assert (p.y[0], p.y[-1]) == pytest.approx(curve.y_range, abs=1e-12)


def test_s1002_bridges_are_the_two_discontinuous_joints():
    assert st.S1002_CURVE.bridges() == ((-35.25, -34.75), (-26.25, -25.75))
    for name in RAILS:
        assert st.standard_definition(name).bridges() == ()


def _shipped_text(name: str) -> str:
    return resource_text("profiles", st.csv_filename(name))


def _shipped_sidecar(name: str) -> str:
    return resource_text("profiles", st.sidecar_filename(name))


@pytest.mark.parametrize("name", st.STANDARD_NAMES)
def test_shipped_csv_equals_exact_definition(name):
    """The CSVs in the installed package equal the definition to 1e-6 mm (10 decimals written)."""
    lines, y, z = st.parse_csv(_shipped_text(name), label=name)
    assert lines == {}  # plain CSV: the metadata is in the sidecar
    header = st.parse_sidecar(_shipped_sidecar(name), label=name)
    exact = st.standard_profile_exact(name)
    assert y.size == exact.n_points
    assert np.max(np.abs(y - exact.y)) <= 1e-6 and np.max(np.abs(z - exact.z)) <= 1e-6
    assert np.max(np.abs(z - st.standard_definition(name).z(np.clip(y, *st.standard_definition(name).y_range)))) <= 1e-6
    assert header["profile"] == name
    assert header["kind"] == ("wheel" if name == "S1002" else "rail")
    assert header["side"] == "right"
    assert header["convention"] == "+y field side, +z down"
    assert header["units"] == "mm"
    assert header["inclination"] == ("none" if name == "S1002" else "upright")
    assert header["generator"] == f"wrprofile.standards version {st.GENERATOR_VERSION}"
    assert ("EN 13715" if name == "S1002" else "EN 13674-1") in header["source"]
    assert header["origin"]


@pytest.mark.parametrize("name", st.STANDARD_NAMES)
def test_shipped_csv_is_what_the_generator_writes(name):
    """tools/generate_profiles.py --check in test form: regenerate after changing the definitions."""
    assert _shipped_text(name) == st.generated_csv(name)
    assert _shipped_sidecar(name) == st.generated_sidecar(name)


def test_csv_layout_is_columns_rows_and_a_sidecar():
    import pandas as pd

    text = _shipped_text("60E1")
    lines = text.splitlines()
    assert lines[0] == "y_mm,z_mm" and not any(line.startswith("#") for line in lines)
    assert all(len(v.split(".")[1]) >= 9 for v in lines[1].split(","))
    df = pd.read_csv(resource_file("profiles", st.csv_filename("60E1")))  # bare
    assert list(df.columns) == ["y_mm", "z_mm"] and len(df) == st.standard_profile("60E1").n_points
    meta = json.loads(_shipped_sidecar("60E1"))
    assert meta["table"] == "wrprofile profile" and meta["analytic"] is True and meta["kind"] == "rail"


def test_parse_csv_reads_the_version_1_layout_with_hash_lines():
    header, y, z = st.parse_csv("# profile: x\n# kind: rail\ny_mm,z_mm\n1,2\n3,4\n", label="old.csv")
    assert header == {"profile": "x", "kind": "rail"} and list(y) == [1.0, 3.0] and list(z) == [2.0, 4.0]
    with pytest.raises(ProfileFormatError, match="not a profile sidecar"):
        st.parse_sidecar('{"table": "wrprofile contact table"}', label="x.csv.json")


def test_parse_csv_rejects_bad_files():
    with pytest.raises(ProfileFormatError, match="column line 'y_mm,z_mm'"):
        st.parse_csv("# profile: x\n1,2\n", label="bad.csv")
    with pytest.raises(ProfileFormatError, match="malformed data rows"):
        st.parse_csv("y_mm,z_mm\n1,2\n3,abc\n", label="bad.csv")


@pytest.mark.parametrize("name", st.STANDARD_NAMES)
def test_profile_from_csv_reproduces_definition(name):
    """z(y) of the shipped Profile equals the definition to 1e-6 mm.

    Inside the S1002 bridges (0.25 mm around the joints where the published sections
    jump by 1.2e-4 / 3.7e-5 mm) the spline blends the jump: there it stays within the
    jump of the definition.
    """
    p = st.standard_profile(name)
    curve = st.standard_definition(name)
    lo, hi = curve.y_range
    y = np.linspace(lo + 0.02, hi - 1e-6, 40001)
    err = np.abs(p.z_at(y) - curve.z(y))
    inside = np.zeros(y.size, dtype=bool)
    for (a, b), jump in zip(curve.bridges(), np.abs(curve.joint_jumps()[0][~curve.continuous_joints()])):
        near = (y > a - 0.05) & (y < b + 0.05)
        assert err[near].max() <= jump
        inside |= near
    assert err[~inside].max() <= 1e-6


def test_profile_from_csv_at_the_flange_back():
    """The vertical tangent at y = -70 (section H) is reproduced too."""
    p = st.standard_profile("S1002")
    y = np.array([-69.999, -69.99, -69.9])
    assert p.z_at(y) == pytest.approx(st.s1002_z(y), abs=1e-6)
    assert p.band[0] == pytest.approx(-70.0, abs=1e-9)


# ============================================================================ library API
def test_standard_profile_names_case_and_cache():
    p = st.standard_profile("S1002")
    assert isinstance(p, Profile) and p.analytic and p.kind == "wheel" and p.side == "right"
    assert st.standard_profile("s1002") is p
    assert st.standard_profile(" 60e1 ").kind == "rail"
    for name in st.STANDARD_NAMES:
        q = st.standard_profile(name)
        assert q.name == name and q.analytic
        assert q.provenance.format == "csv"
        assert ("EN 13715" if name == "S1002" else "EN 13674-1") in q.provenance.source


def test_standard_profile_uic60_is_the_legacy_name_of_60e1():
    p = st.standard_profile("UIC60")
    assert p.name == "60E1"
    assert np.array_equal(p.y, st.standard_profile("60E1").y)
    assert any("legacy name of 60E1" in s for s in p.provenance.steps)
    assert not any("legacy" in s for s in st.standard_profile("60E1").provenance.steps)
    assert st.standard_profile("uic60-21-52").name == "UIC60-21/52"
    assert any("legacy name" in s for s in st.standard_profile_exact("uic60").provenance.steps)


def test_standard_profile_unknown_name_lists_the_known_ones():
    with pytest.raises(ProfileError) as exc:
        st.standard_profile("S1003")
    for name in st.STANDARD_NAMES:
        assert name in str(exc.value)
    with pytest.raises(ProfileError, match="side must be one of"):
        st.standard_profile("S1002", side="middle")
    with pytest.raises(ProfileError, match="must be a string"):
        st.standard_profile(60)


def test_standard_profile_left_side_same_canonical_points():
    right = st.standard_profile("60E1")
    left = st.standard_profile("60E1", side="left")
    assert left.side == "left" and left is st.standard_profile("60E1", side="left")
    assert np.array_equal(left.y, right.y) and np.array_equal(left.z, right.z)


def test_shipped_files_are_package_data():
    """Every CSV is in the top-level profiles/ (shipped as wrprofile.profiles; the install test reads it)."""
    files = {f.name for f in resource_file("profiles", "").iterdir()}
    assert {st.csv_filename(n) for n in st.STANDARD_NAMES} <= files
    assert {st.sidecar_filename(n) for n in st.STANDARD_NAMES} <= files
    assert st.csv_filename("UIC60-21/52") == "UIC60-21-52.csv"


def test_sampling_rejects_bad_spacing():
    with pytest.raises(ProfileError, match="spacing must be a positive number"):
        st.S1002_CURVE.sample(0.0)
    with pytest.raises(ProfileError, match="bridge must be a non-negative"):
        st.S1002_CURVE.sample(0.05, bridge=-1.0)
    with pytest.raises(ProfileError, match="not a rail head"):
        st.rail_head_geometry("S1002")
