"""Curving in pure rolling and Klingel (wrprofile.curving) against docs/methods.md §3.1, §4, §7."""

from __future__ import annotations

import math
import warnings
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wrprofile.curving import (
    MM_PER_S_PER_KMH,
    curving_from_table,
    delta_r_before_flange,
    flange_contact_start,
    klingel,
    klingel_frequency,
    klingel_wavelength,
    lateral_shift_linear,
    min_radius_pure_rolling,
    pure_rolling_shift,
    required_rolling_radius_difference,
)
from wrprofile.deltar import DeltaRFunction
from wrprofile.errors import ConicityError, OutsideValidityWarning, SetupError


def cone(conicity=0.05, half_range=25.0, step=0.5):
    y = np.arange(-half_range, half_range + step / 2, step)
    return DeltaRFunction(y, 2 * conicity * y, source="cone")


def test_methods_4_radial_steering_example():
    """r0 = 0.5 m, λ = 0.05, e0 = 0.75 m, R = 500 m gives y_R = 15 mm (docs/methods.md §4)."""
    assert float(lateral_shift_linear(0.05, 500.0, 750.0, 500000.0)) == pytest.approx(15.0)
    res = pure_rolling_shift(cone(0.05), 500.0, 750.0, 500000.0)
    assert float(res.lateral_shift) == pytest.approx(15.0, abs=1e-12)
    assert float(res.delta_r_required) == pytest.approx(1.5)
    assert not bool(res.reached_by_jump)
    assert res.status == "unknown"  # no flange start given


def test_required_delta_r_is_exact_for_pure_rolling():
    """r_out / r_in = (R + e0)/(R − e0) with r_out + r_in = 2 r0 (docs/methods.md §4)."""
    r0, e0, R = 460.0, 750.0, 300000.0
    d = float(required_rolling_radius_difference(r0, e0, R))
    assert (r0 + d / 2) / (r0 - d / 2) == pytest.approx((R + e0) / (R - e0), rel=1e-14)


@settings(max_examples=40, deadline=None)
@given(lam=st.floats(0.02, 0.5), R=st.floats(1.5e5, 5e6))
def test_nonlinear_solution_equals_linear_on_a_cone(lam, R):
    res = pure_rolling_shift(cone(lam), 460.0, 750.0, R)
    expected = float(lateral_shift_linear(lam, 460.0, 750.0, R))
    if expected <= 25.0:
        assert float(res.lateral_shift) == pytest.approx(expected, rel=1e-9)
    else:
        assert math.isnan(float(res.lateral_shift)) and res.status == "not_reached"


def test_left_outer_rail_mirrors():
    res = pure_rolling_shift(cone(0.05), 500.0, 750.0, [500000.0, 1e6], outer_rail="left")
    assert np.allclose(res.lateral_shift, [-15.0, -7.5])


def jump_function():
    """Δr = 0.1 y on the tread, a jump onto the flange at y = 6.25 (0.625 -> 3.0), steep beyond."""
    y = np.arange(-10.0, 10.01, 0.5)
    d = np.where(y < 6.25, 0.1 * y, 3.0 + 1.0 * (y - 6.25))
    d = np.where(y > -6.25, d, -(3.0 + 1.0 * (-y - 6.25)))
    return DeltaRFunction(y, d, jump_y=[-6.25, 6.25], jump_before=[-3.0, 0.625], jump_after=[-0.625, 3.0])


def test_solution_through_a_jump_onto_the_flange():
    f = jump_function()
    # R = 375 m: Δr_req = 2 * 500 * 750 / 375000 = 2.0, inside the jump 0.625 -> 3.0
    res = pure_rolling_shift(f, 500.0, 750.0, 375000.0, flange_contact_y_mm=6.25)
    assert float(res.lateral_shift) == pytest.approx(6.25)
    assert bool(res.reached_by_jump)
    assert res.status == "flange" and bool(res.needs_flange)
    # R = 1500 m: Δr_req = 0.5 -> y = 5 on the tread
    res = pure_rolling_shift(f, 500.0, 750.0, 1500000.0, flange_contact_y_mm=6.25)
    assert float(res.lateral_shift) == pytest.approx(5.0)
    assert res.status == "tread" and not bool(res.needs_flange)
    # R_min uses Δr just before the jump (0.625), not after it
    assert res.delta_r_before_flange == pytest.approx(0.625)
    assert res.min_radius_pure_rolling == pytest.approx(2 * 500 * 750 / 0.625)
    left = pure_rolling_shift(f, 500.0, 750.0, 1500000.0, outer_rail="left", flange_contact_y_mm=-6.25)
    assert float(left.lateral_shift) == pytest.approx(-5.0)
    assert left.min_radius_pure_rolling == pytest.approx(2 * 500 * 750 / 0.625)


def test_min_radius_on_a_cone():
    """R_min = 2 r0 e0 / Δr(y_flange): λ = 0.05, flange from 8 mm -> Δr = 0.8, R_min = 937.5 m."""
    f = cone(0.05)
    assert delta_r_before_flange(f, 8.0) == pytest.approx(0.8)
    assert min_radius_pure_rolling(f, 500.0, 750.0, 8.0) == pytest.approx(937500.0)
    assert math.isnan(min_radius_pure_rolling(f, 500.0, 750.0, math.nan))
    res = pure_rolling_shift(f, 500.0, 750.0, [2e6, 937500.0 * 0.99], flange_contact_y_mm=8.0)
    assert list(res.status) == ["tread", "flange"]


def test_curving_bad_input():
    with pytest.raises(SetupError, match="curve radius"):
        required_rolling_radius_difference(460, 750, 0.0)
    with pytest.raises(SetupError, match="r0"):
        pure_rolling_shift(cone(), -1.0, 750.0, 5e5)
    with pytest.raises(SetupError, match="right, left"):
        pure_rolling_shift(cone(), 460.0, 750.0, 5e5, outer_rail="outer")
    with pytest.raises(ConicityError, match="positive"):
        lateral_shift_linear(0.0, 460, 750, 5e5)


def _fake_table(angles, jumps=()):
    y = np.arange(-5.0, 5.01, 1.0)
    return SimpleNamespace(y=y, contact_angle_right=np.radians(angles), contact_angle_left=np.radians(angles[::-1]),
                           jumps=tuple(jumps))


def test_flange_contact_start_refined_in_the_cell():
    angles = np.array([3, 3, 3, 3, 3, 3, 3, 10, 30, 50, 70], dtype=float)
    t = _fake_table(angles)
    # 30° at y = 3, 50° at y = 4: 45° at y = 3.75
    assert flange_contact_start(t, "right") == pytest.approx(3.75)
    assert flange_contact_start(t, "left") == pytest.approx(-3.75)
    t = _fake_table(angles, jumps=[SimpleNamespace(y=3.4)])
    assert flange_contact_start(t, "right") == pytest.approx(3.4)
    assert math.isnan(flange_contact_start(_fake_table(np.full(11, 3.0)), "right"))


# ------------------------------------------------------------------ Klingel
def test_methods_7_klingel_example():
    """e0 = 0.75 m, r0 = 0.5 m, λ = 1/20 (= 0.05, issue 5): L ≈ 17.2 m, 2.58 Hz at 160 km/h (docs/methods.md §7)."""
    L = float(klingel_wavelength(0.05, 500.0, 750.0))
    assert L / 1000 == pytest.approx(17.2, abs=0.05)
    assert L == pytest.approx(2 * math.pi * math.sqrt(750 * 500 / 0.05))
    f = float(klingel_frequency(L, 160 * MM_PER_S_PER_KMH))
    assert f == pytest.approx(2.58, abs=0.005)


def test_klingel_per_amplitude_vectorised():
    amp = np.array([1.0, 2.0, 3.0])
    lam = np.array([0.2, 0.1, 0.05])
    res = klingel(lam, 460.0, 750.0, speed_mm_s=50_000.0, amplitude_mm=amp)
    assert res.wavelength[1] / res.wavelength[0] == pytest.approx(math.sqrt(2))
    assert np.allclose(res.frequency, 50_000.0 / res.wavelength)
    assert list(res.to_dataframe().columns) == ["amplitude_mm", "conicity", "wavelength_mm", "frequency_hz"]


def test_klingel_non_positive_conicity_is_nan_with_warning():
    with pytest.warns(OutsideValidityWarning, match="conicity"):
        L = klingel_wavelength([0.1, 0.0, -0.1, np.nan], 460.0, 750.0)
    assert np.isfinite(L[0]) and np.all(np.isnan(L[1:]))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        klingel_wavelength([0.1, np.nan], 460.0, 750.0)  # NaN alone is not warned about
    with pytest.raises(SetupError, match="e0"):
        klingel_wavelength(0.1, 460.0, 0.0)
    with pytest.raises(ConicityError, match="amplitude"):
        klingel([0.1, 0.2], 460.0, 750.0, amplitude_mm=[1.0])


def test_curving_on_the_contact_table_s1002_60e1():
    """S1002 on 60E1 at 1:40: Δr on the tread reaches the 1000 m requirement before flange contact."""
    from wrprofile.assembly import Setup
    from wrprofile.contact import contact_table

    table = contact_table(Setup.default(), np.arange(-10.0, 10.001, 0.25))
    res = curving_from_table(table, [1e6, 1e5])
    yf = res.flange_contact_y
    assert 0 < yf < 10
    assert math.isfinite(res.min_radius_pure_rolling) and res.min_radius_pure_rolling > 0
    # R = 1000 m needs 2 r0 e0 / R = 0.69 mm
    assert 0 < res.lateral_shift[0] < yf and res.status[0] == "tread"
    assert res.status[1] == ("tread" if 1e5 >= res.min_radius_pure_rolling else "flange")


def test_old_argument_names_are_refused_naming_the_new_one():
    """Issue 11: units in the names of the Python API as on the command line (one shared helper)."""
    from wrprofile.errors import RenamedArgumentError

    with pytest.raises(RenamedArgumentError, match=r"curving_from_table\(\): the argument 'curve_radius' was renamed; "
                                                   r"use curve_radius_mm \[mm\]"):
        curving_from_table(None, curve_radius=5e5)
    with pytest.raises(TypeError, match="use r0_mm"):  # a TypeError, as Python's own for a wrong keyword
        klingel_wavelength(0.05, r0=460.0, e0_mm=750.0)
    with pytest.raises(RenamedArgumentError, match="use speed_mm_s"):
        klingel([0.1], 460.0, 750.0, speed=1e4)
    assert float(klingel_wavelength(0.05, r0_mm=500.0, e0_mm=750.0)) == pytest.approx(17207.2, abs=0.1)
    import inspect

    assert list(inspect.signature(curving_from_table).parameters)[:2] == ["table", "curve_radius_mm"]
