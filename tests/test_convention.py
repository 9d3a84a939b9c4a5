"""Convention detection, resolution and alignment (wrprofile.convention).

Synthetic profiles are built from the shipped standards (S1002 wheel, 60E1 rail) moved
into other conventions, so every expected answer is known exactly.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from wrprofile import convention as cv
from wrprofile.convention import Hint
from wrprofile.errors import ConventionError, ProfileError, ProfileKindError, UnitError
from wrprofile.profile import Profile
from wrprofile.standards import standard_profile


@pytest.fixture(scope="module")
def s1002():
    return standard_profile("S1002")


@pytest.fixture(scope="module")
def rail60():
    return standard_profile("60E1")


def _circle_wheel(radius=100.0, half=50.0, n=501):
    y = np.linspace(-half, half, n)
    return y, np.sqrt(radius**2 - y**2) - radius  # barrel wheel, z down: largest z in the middle


# ---------------------------------------------------------------------------- units
def test_units_mm_undeclared_within_contact_size_range():
    factor, step = cv.resolve_units([0, 130], [0, 30], label="f")
    assert factor == 1.0 and "millimetres" in step


def test_units_metres_undeclared_refused_with_the_fix():
    with pytest.raises(UnitError, match="--units m"):
        cv.resolve_units([0, 0.13], [0, 0.03], label="f")


def test_units_metres_declared_converted_and_recorded():
    factor, step = cv.resolve_units([0, 0.13], [0, 0.03], option="m", label="f")
    assert factor == 1000.0 and "multiplied by 1000" in step


def test_units_declared_mm_on_metre_data_is_a_unit_error():
    with pytest.raises(UnitError, match="0.13 mm"):
        cv.resolve_units([0, 0.13], [0, 0.03], declared=Hint("mm", "file", "the CSV header"), label="f")


def test_units_simpack_factor_string():
    factor, _ = cv.resolve_units([0, 0.13], [0, 0.03], declared=Hint("1000.0", "file", "units.len.f = 1"))
    assert factor == 1000.0


def test_unknown_option_values_list_the_valid_ones():
    with pytest.raises(ConventionError, match="field, track"):
        cv.check_direction("left", "y")
    with pytest.raises(UnitError, match="mm, m"):
        cv.check_units("inch")
    with pytest.raises(ProfileError, match="wheel, rail"):
        cv.check_kind("axle")


# ---------------------------------------------------------------------------- shape tests
def test_flange_found_only_in_the_right_vertical_reading(s1002):
    f = cv.find_flange(s1002.y, s1002.z)
    assert f is not None and f.end == -1
    assert f.tip_y == pytest.approx(-55.0, abs=0.05) and f.tip_z == pytest.approx(28.0, abs=1e-3)
    assert cv.find_flange(s1002.y, -s1002.z) is None


def test_rail_head_found_only_with_z_down(rail60):
    h = cv.find_head(rail60.y, rail60.z)
    assert h is not None and h.top_y == pytest.approx(0.0, abs=0.05)
    assert cv.find_head(rail60.y, -rail60.z) is None
    assert cv.find_flange(rail60.y, rail60.z) is None and cv.find_flange(rail60.y, -rail60.z) is None


def test_flangeless_wheel_gives_no_flange():
    y, z = _circle_wheel()
    assert cv.find_flange(y, z) is None and cv.find_flange(y, -z) is None


# ---------------------------------------------------------------------------- orientation
@pytest.mark.parametrize("sy,sz", [(1, 1), (-1, 1), (1, -1), (-1, -1)])
def test_wheel_orientation_from_the_flange_in_all_four_conventions(s1002, sy, sz):
    u, v = sy * s1002.y, sz * s1002.z
    o = cv.orient(u, v, label="w")
    assert o.kind == "wheel" and o.kind_source == "shape"
    assert (o.y_sign, o.z_sign) == (sy, sz)


def test_rail_vertical_direction_from_the_head_lateral_from_the_format(rail60):
    o = cv.orient(rail60.y, -rail60.z, kind=[Hint("rail", "extension", "ext .ban")],
                  y=[Hint("track", "format", "fmt")], z=[Hint("down", "format", "MiniProf rail (Y up) - wrong here")],
                  label="r")
    assert o.z_sign == -1 and o.y_sign == -1
    assert "overrules" in o.steps[1] and "cannot be told" in o.steps[2]


def test_format_convention_overruled_by_the_shape_and_reported(s1002):
    o = cv.orient(s1002.y, -s1002.z, z=[Hint("down", "format", "the CSV default (+z down)")], label="w")
    assert o.z_sign == -1
    assert "contrary to the CSV default" in o.steps[1]


def test_option_contradicting_the_flange_is_a_convention_error(s1002):
    with pytest.raises(ConventionError, match="mirrored"):
        cv.orient(-s1002.y, s1002.z, y=[Hint("field", "option", "--y-direction field")], label="w")
    with pytest.raises(ConventionError, match="upside down"):
        cv.orient(s1002.y, -s1002.z, z=[Hint("down", "option", "--z-direction down")], label="w")


def test_file_declaration_contradicting_the_flange_is_a_convention_error(s1002):
    with pytest.raises(ConventionError, match="declaration"):
        cv.orient(s1002.y, -s1002.z, z=[Hint("down", "file", "the CSV header (+z down)")], label="w")


def test_flangeless_wheel_without_any_declaration_cannot_be_resolved():
    y, z = _circle_wheel()
    with pytest.raises(ConventionError, match="cannot be resolved"):
        cv.orient(y, z, kind=[Hint("wheel", "file", "the CSV header (kind: wheel)")], label="w")


def test_review_2_kind_option_does_not_override_a_weak_rail_head(rail60):
    """A rail head and no flange: the caller's kind option alone cannot make it a wheel.

    Review defect 2: 60E1 points read with kind="wheel" became a "wheel" with Sh 28.7,
    Sd 0.935 and a flank of 87°.  Only the file (a declaration or a wheel extension) may
    override the weak shape guess.
    """
    for u, v in ((rail60.y, rail60.z), _circle_wheel()):
        with pytest.raises(ProfileKindError, match=r"a rail given where a wheel is expected: w looks like a rail "
                                                   r"because its shape has no flange.*declare it in the file"):
            cv.orient(u, v, kind=[Hint("wheel", "option", "the kind option (wheel)")],
                      z=[Hint("down", "format", "fmt")], y=[Hint("field", "format", "fmt")], label="w")
    y, z = _circle_wheel()
    fmt = {"z": [Hint("down", "format", "fmt")], "y": [Hint("field", "format", "fmt")], "label": "w"}
    for declared in (Hint("wheel", "file", "SIMPACK type = 1"), Hint("wheel", "extension", "the extension .prw")):
        o = cv.orient(y, z, kind=[Hint("wheel", "option", "the kind option (wheel)"), declared], **fmt)
        assert o.kind == "wheel" and o.kind_source == "option"
    o = cv.orient(rail60.y, rail60.z, kind=[Hint("rail", "option", "the kind option (rail)")], **fmt)
    assert o.kind == "rail"


def test_flangeless_wheel_with_format_convention_is_resolved_and_says_so():
    y, z = _circle_wheel()
    o = cv.orient(y, z, kind=[Hint("wheel", "file", "type = 1")], y=[Hint("field", "format", "SIMPACK")],
                  z=[Hint("down", "format", "SIMPACK")], label="w")
    assert (o.y_sign, o.z_sign) == (1, 1) and "shape cannot tell" in o.steps[1]


def test_kind_option_against_a_flange_is_a_kind_error(s1002):
    with pytest.raises(ProfileKindError, match="flange"):
        cv.orient(s1002.y, s1002.z, kind=[Hint("rail", "option", "the kind option (rail)")], label="w")


def test_kind_neither_wheel_nor_rail_is_a_kind_error():
    y = np.linspace(0, 100, 50)
    with pytest.raises(ProfileKindError, match="cannot tell"):
        cv.orient(y, 0.1 * y, label="line")


# ---------------------------------------------------------------------------- stitch repair
def test_stitch_spike_removed_and_reported(rail60):
    u, v = rail60.y.copy(), rail60.z.copy()
    k = 1000
    u = np.insert(u, k + 1, u[k] - 0.01)  # one point stepping back: a seam
    v = np.insert(v, k + 1, v[k])
    u2, v2, steps = cv.repair_stitches(u, v, label="r")
    assert len(steps) == 1 and "stitch repair" in steps[0]
    assert u2.size == u.size - 1
    assert (cv._turn_angles(u2, v2) <= 150.0).all()


def test_many_zigzags_are_an_error(s1002):
    u, v = s1002.y.copy(), s1002.z.copy()
    idx = np.arange(100, 400, 20)
    u[idx], u[idx + 1] = u[idx + 1].copy(), u[idx].copy()  # swapped pairs: an unsorted list
    v[idx], v[idx + 1] = v[idx + 1].copy(), v[idx].copy()
    with pytest.raises(ProfileError, match="unsorted"):
        cv.repair_stitches(u, v, label="w")


# ---------------------------------------------------------------------------- alignment
def test_align_wheel_moves_a_measured_flange_back_to_minus_70(s1002):
    p = Profile("w", s1002.y + 1.25, s1002.z - 0.5, kind="wheel", analytic=True)
    a = cv.align_wheel(p)
    assert a.y[0] == pytest.approx(-70.0, abs=1e-9)
    assert float(a.z_at(0.0)) == pytest.approx(0.0, abs=1e-9)
    assert any("flange back found" in s for s in a.provenance.steps)


def test_align_wheel_keeps_lateral_reference_without_flange_back(s1002):
    keep = s1002.y > -68.0  # data starting on the flange-back rounding (like avg_wheel.whl)
    p = Profile("w", s1002.y[keep] + 0.7, s1002.z[keep], kind="wheel", analytic=True)
    a = cv.align_wheel(p)
    assert a.y[0] == pytest.approx(s1002.y[keep][0] + 0.7, abs=1e-12)
    assert any("flange back not aligned" in s for s in a.provenance.steps)


def test_align_rail_top_and_head_centre(rail60):
    p = Profile("r", rail60.y - 4.0, rail60.z + 2.0, kind="rail", analytic=True)
    a = cv.align_rail(p)
    assert float(a.z.min()) == pytest.approx(0.0, abs=1e-9)
    # 60E1 is symmetric: the head centre at 14 mm is its centre line
    assert np.abs(a.y - rail60.y).max() < 1e-6


def test_align_rail_gauge_side_only_uses_nominal_gauge_point(rail60):
    keep = rail60.y < 8.0  # field side stops 1 mm or so below the top (like avg_HR.BAN)
    p = Profile("r", rail60.y[keep] + 3.0, rail60.z[keep], kind="rail", analytic=True)
    a = cv.align_rail(p)
    from wrprofile.measures import gauge_point

    g = gauge_point(a)
    assert g[0] == pytest.approx(cv.NOMINAL_GAUGE_POINT_Y, abs=1e-6)
    # 60E1 upright: the nominal point is its own gauge point, so the rail lands on itself
    assert np.abs(a.y - rail60.y[keep]).max() < 1e-3


def test_align_flangeless_wheel_vertical_only():
    y, z = _circle_wheel()
    p = Profile("c", y + 2.0, z + 1.0, kind="wheel", analytic=True)
    a = cv.align_wheel(p)
    assert a.y[0] == pytest.approx(-48.0) and float(a.z_at(0.0)) == pytest.approx(0.0, abs=1e-9)
    assert any("no flange" in s for s in a.provenance.steps)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(dy=st.floats(-15, 15), dz=st.floats(-8, 8), kind=st.sampled_from(["wheel", "rail"]))
def test_translation_is_undone_by_alignment(s1002, rail60, dy, dz, kind):
    """Hypothesis: translating the input points by (dy, dz) does not change the aligned profile (1e-6 mm)."""
    base = s1002 if kind == "wheel" else rail60
    ref = cv.align_profile(Profile("p", base.y, base.z, kind=kind, smoothing=None))
    moved = cv.align_profile(Profile("p", base.y + dy, base.z + dz, kind=kind, smoothing=None))
    assert np.abs(moved.y - ref.y).max() <= 1e-6
    assert np.abs(moved.z - ref.z).max() <= 1e-6


def test_flange_back_locator_agrees_with_the_measures(s1002):
    from wrprofile.measures import wheel_measures

    fb = cv.flange_back(s1002)
    m = wheel_measures(s1002)
    assert fb.present and m.flange_back_reference == "face"
    assert fb.y == pytest.approx(m.flange_back_y, abs=1e-6)
    assert math.isclose(fb.y, -70.0, abs_tol=1e-6)


def _s1002_without_flange_back(s1002, dy=0.0):
    """S1002 points from y = -69.6 on, where the flange-back rounding is 11° from vertical (as MBench S1002)."""
    keep = s1002.y > -69.6
    return Profile("cut", s1002.y[keep][::3] + dy, s1002.z[keep][::3], kind="wheel")


def test_review_5_wrong_lateral_reference_without_flange_back_is_not_silent(s1002):
    """Review defect 5: S1002 moved by +10 mm with the flange back not in the data gave Sd 42.5, silently.

    The flange back cannot be found, so the reference is kept (a translation is *not* undone);
    the plausibility check names Sd (real wheels 20-40 mm) and the start of the data 10.4 mm
    inside y = -70.
    """
    ok = cv.align_profile(_s1002_without_flange_back(s1002))
    assert not cv.flange_back(ok).present
    assert not any(s.startswith("warning:") for s in ok.provenance.steps)
    assert cv.lateral_reference_warning(ok) is None
    bad = cv.align_profile(_s1002_without_flange_back(s1002, 10.0))
    assert np.abs(bad.y - ok.y - 10.0).max() < 1e-9  # kept: alignment cannot undo it without the flange back
    (w,) = [s for s in bad.provenance.steps if s.startswith("warning:")]
    assert w.startswith("warning: the lateral reference is probably wrong: Sd = 42.")
    assert "10.4 mm inside the flange back at y = -70" in w and "'# origin: flange back'" in w
    assert w == cv.lateral_reference_warning(bad)
    # a flange back in the data is checked by the alignment itself: no warning even for odd measures
    assert cv.lateral_reference_warning(s1002.translated(10.0, 0.0)) is None


def test_review_5_start_of_data_far_inside_the_flange_back_alone_warns(s1002):
    """Sd within 20-40 mm but the data start 6 mm inside the flange back: the reference is doubted."""
    keep = s1002.y > -64.0
    p = cv.align_profile(Profile("short", s1002.y[keep][::3], s1002.z[keep][::3], kind="wheel"))
    w = cv.lateral_reference_warning(p)
    assert w is not None and "Sd =" not in w and "6.0 mm inside the flange back" in w
