"""Flange climbing (wrprofile.derailment) against docs/methods.md §6."""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wrprofile.derailment import (
    MAX_FRICTION,
    holds_no_lateral_force,
    check_axle,
    flange_angle_from_table,
    length_above,
    limit_table,
    moving_mean,
    nadal_limit,
    screen_yq,
    weinstock_limit,
)
from wrprofile.errors import SetupError, SignalError

BETA70 = math.radians(70.0)


def test_methods_6_nadal_and_weinstock_at_70_deg():
    """β = 70°, μ = 0.35: Nadal 1.222, Weinstock 1.572 (docs/methods.md §6 quotes 1.22 and 1.57)."""
    assert float(nadal_limit(BETA70, 0.35)) == pytest.approx(1.222, abs=5e-4)
    assert float(weinstock_limit(BETA70, 0.35)) == pytest.approx(1.572, abs=5e-4)


def test_methods_6_axle_case_below_limits():
    """Y_f = 70 kN, Q_f = 75 kN, Y_n = 25 kN, Q_n = 90 kN: 0.93 and S = 1.21, below both limits."""
    c = check_axle(70e3, 75e3, 25e3, 90e3, flange_angle_rad=BETA70, friction=0.35)
    assert float(c.yq_flanging) == pytest.approx(0.93, abs=0.005)
    assert float(c.axle_sum) == pytest.approx(1.21, abs=0.005)
    assert not bool(c.nadal_exceeded) and not bool(c.weinstock_exceeded)


def test_methods_6_axle_case_above_limits():
    """With Q_f = 50 kN: 1.40 and S = 1.68, above both limits."""
    c = check_axle(70e3, 50e3, 25e3, 90e3, flange_angle_rad=BETA70, friction=0.35)
    assert float(c.yq_flanging) == pytest.approx(1.40, abs=0.005)
    assert float(c.axle_sum) == pytest.approx(1.68, abs=0.005)
    assert bool(c.nadal_exceeded) and bool(c.weinstock_exceeded)


def test_axle_check_single_wheel_and_vectorised():
    c = check_axle([70e3, 70e3], [75e3, 50e3], flange_angle_rad=BETA70, friction=0.35)
    assert list(c.nadal_exceeded) == [False, True]
    assert np.all(np.isnan(c.axle_sum)) and not c.weinstock_exceeded.any()
    assert len(c.to_dataframe()) == 2


@settings(max_examples=60, deadline=None)
@given(beta=st.floats(0.05, math.pi / 2 - 0.05), mu=st.floats(0.0, 1.0))
def test_nadal_is_the_force_balance_on_the_flange(beta, mu):
    """Nadal = (tan β − μ)/(1 + μ tan β) = tan(β − atan μ): friction angle subtracted from β."""
    assert float(nadal_limit(beta, mu)) == pytest.approx(math.tan(beta - math.atan(mu)), rel=1e-9, abs=1e-12)
    assert float(weinstock_limit(beta, mu)) == pytest.approx(float(nadal_limit(beta, mu)) + mu)


def test_limit_table_grid():
    t = limit_table()
    assert np.degrees(t.flange_angle)[[0, -1]] == pytest.approx([20.0, 80.0])
    assert t.friction[[0, -1]] == pytest.approx([0.1, 0.5])
    i = int(np.argmin(abs(np.degrees(t.flange_angle) - 70)))
    j = int(np.argmin(abs(t.friction - 0.35)))
    assert t.nadal[i, j] == pytest.approx(1.222, abs=5e-4)
    assert t.weinstock[i, j] == pytest.approx(1.572, abs=5e-4)
    # higher β and lower μ both raise the limit
    assert np.all(np.diff(t.nadal, axis=0) > 0) and np.all(np.diff(t.nadal, axis=1) < 0)
    df = t.to_dataframe()
    assert len(df) == t.flange_angle.size * t.friction.size


def test_flange_angle_from_table_largest_contact_angle():
    table = SimpleNamespace(contact_angle_left=np.radians([2.0, 30.0]), contact_angle_right=np.radians([5.0, 68.0]),
                            secondary_contact_angle_left=np.array([np.nan, np.nan]),
                            secondary_contact_angle_right=np.radians([np.nan, 69.5]))
    assert math.degrees(flange_angle_from_table(table)) == pytest.approx(69.5)
    assert math.degrees(flange_angle_from_table(table, "left")) == pytest.approx(30.0)


def test_flange_angle_from_s1002_profile_is_70_deg():
    """S1002 nominal flank angle 70.0° (docs/methods.md §1.4), through wrprofile.measures."""
    from wrprofile import standards
    from wrprofile.derailment import flange_angle_from_profile

    wheel = standards.standard_profile("S1002")
    assert math.degrees(flange_angle_from_profile(wheel)) == pytest.approx(70.0, abs=0.05)


@pytest.mark.parametrize("beta, mu, match", [(0.0, 0.3, "flange angle"), (math.pi / 2, 0.3, "flange angle"),
                                             (BETA70, -0.1, "friction"), (BETA70, 3.0, "between 0 and 1"),
                                             (BETA70, 1.0001, "between 0 and 1")])
def test_bad_angle_or_friction(beta, mu, match):
    with pytest.raises(SetupError, match=match):
        nadal_limit(beta, mu)


def test_friction_limits_of_the_accepted_range():
    assert float(nadal_limit(BETA70, 0.0)) == pytest.approx(math.tan(BETA70))
    assert float(nadal_limit(BETA70, MAX_FRICTION)) == pytest.approx(math.tan(BETA70 - math.pi / 4))
    with pytest.raises(SetupError, match="friction"):
        check_axle(70e3, 75e3, flange_angle_rad=BETA70, friction=3.0)


def test_nadal_nonpositive_exactly_where_beta_below_friction_angle():
    """(Y/Q)_lim = tan(β − atan μ) <= 0 iff β <= atan μ (docs/methods.md §6): the flange holds no lateral force."""
    beta = np.radians([10.0, 19.0, 20.0, 25.0, 70.0])
    mu = 0.35  # atan μ = 19.29°
    np.testing.assert_array_equal(holds_no_lateral_force(beta, mu), [True, True, False, False, False])
    assert np.all(nadal_limit(beta[:2], mu) < 0) and np.all(nadal_limit(beta[2:], mu) > 0)
    assert float(nadal_limit(math.radians(10), 0.35)) == pytest.approx(-0.1636, abs=5e-5)
    t = limit_table()
    np.testing.assert_array_equal(t.holds_no_lateral_force, t.nadal <= 0)
    deg = np.degrees(t.flange_angle)
    marked = {(round(float(deg[i])), round(float(t.friction[j]), 2)) for i, j in zip(*np.nonzero(t.holds_no_lateral_force))}
    assert marked == {(20, 0.4), (20, 0.45), (20, 0.5), (25, 0.5)}
    assert t.to_dataframe()["holds_no_lateral_force"].sum() == 4


def test_bad_axle_forces():
    with pytest.raises(SignalError, match="positive"):
        check_axle(70e3, 0.0, flange_angle_rad=BETA70, friction=0.35)
    with pytest.raises(SignalError, match="both"):
        check_axle(70e3, 75e3, 25e3, flange_angle_rad=BETA70, friction=0.35)


# ----------------------------------------------------------------- signal screening
def test_moving_mean_exact_for_linear_signal_nonuniform():
    """The mean of a linear function over a centred window is its centre value, whatever the sampling."""
    rng = np.random.default_rng(1)
    x = np.sort(np.concatenate(([0.0, 10000.0], rng.uniform(0, 10000, 300))))
    f = 0.3 + 1e-4 * x
    m = moving_mean(x, f, 2000.0)
    inside = (x >= 1000) & (x <= 9000)
    assert np.allclose(m[inside], f[inside], rtol=0, atol=1e-12)
    assert np.all(np.isnan(m[(x < 999.999) | (x > 9000.001)]))


def test_length_above_triangle():
    x = np.array([0.0, 1.0, 2.0])
    assert length_above(x, np.array([0.0, 1.0, 0.0]), 0.5) == pytest.approx(1.0)


def _pulse_signal(n=2001, length_m=20.0):
    """Y/Q = 0.4 with a 1 m wide rectangular bump to 1.2 at 10 m: raw peak 1.2, 2 m mean 0.8."""
    s = np.linspace(0.0, length_m, n)
    q = np.full(n, 80000.0)
    yq = np.where(np.abs(s - 10.0) <= 0.5, 1.2, 0.4)
    return s, yq * q, q


def test_screening_separates_raw_peak_mean_and_duration():
    s, y, q = _pulse_signal()
    res = screen_yq(y, q, distance_m=s, speed_kmh=72.0, threshold=1.0)  # 72 km/h = 20 m/s
    assert res.raw_peak == pytest.approx(1.2)
    # a 1 m bump at 1.2 on 0.4 in a 2 m window (10 mm sampling, linear flanks): 0.4 + 0.8 * 0.5 = 0.8
    assert res.mean_max == pytest.approx(0.8, abs=0.005)
    # the 2 m mean is flat at 0.8 while the whole bump is inside the window: the first such position
    assert 9.5 - 0.01 <= res.mean_max_distance_m <= 10.5 + 0.01
    # raw above 1.0 over about 1 m (the flanks are 10 mm long): 1 m at 20 m/s = 0.05 s
    assert res.raw_distance_above_m == pytest.approx(1.0, abs=0.01)
    assert res.raw_duration_above_s == pytest.approx(0.05, abs=0.001)
    assert res.mean_distance_above_m == 0.0
    assert res.passed == (res.mean_max <= 0.8)


def test_screening_time_series_with_speed_equals_distance_series():
    s, y, q = _pulse_signal()
    v = 25.0  # m/s
    t = s / v
    by_time = screen_yq(y, q, time_s=t, speed_ms=v)
    by_kmh = screen_yq(y, q, time_s=t, speed_kmh=v * 3.6)
    by_dist = screen_yq(y, q, distance_m=s)
    assert by_time.mean_max == pytest.approx(by_dist.mean_max, rel=1e-9)
    assert by_kmh.mean_max == pytest.approx(by_dist.mean_max, rel=1e-9)
    assert by_time.distance_m == pytest.approx(s)
    assert math.isnan(by_dist.raw_duration_above_s)  # no time base
    assert by_time.raw_duration_above_s == pytest.approx(by_time.raw_distance_above_m / v)


def test_screening_fails_above_0_8():
    s = np.linspace(0, 10.0, 501)
    q = np.full(s.size, 70000.0)
    res = screen_yq(0.9 * q, q, distance_m=s)
    assert res.mean_max == pytest.approx(0.9) and not res.passed


def test_screening_variable_speed():
    """Distance from ∫ v dt with the trapezoid rule: constant acceleration integrates exactly."""
    t = np.linspace(0.0, 2.0, 201)
    v = 10.0 + 5.0 * t  # m/s
    q = np.full(t.size, 60000.0)
    res = screen_yq(0.5 * q, q, time_s=t, speed_ms=v)
    assert res.distance_m[-1] == pytest.approx(10.0 * 2 + 2.5 * 4)


def five_km_signal():
    """5 km every 0.1 m, Y/Q = 0.25 with a 40 m flanging section at 0.79 around 2500 m."""
    s = np.round(np.arange(0.0, 5000.0 + 1e-9, 0.1), 6)
    q = np.full(s.size, 80000.0)
    yq = np.where(np.abs(s - 2500.0) <= 20.0, 0.79, 0.25)
    return s, yq * q, q


def test_screening_5_km_signal_in_metres_gives_the_right_d():
    """Issue 11: a 5 km signal with its distance in metres gives D = 0.79 (it gave 0.25 when
    the distance was taken as mm: the 2 m window then spanned 200 m of signal)."""
    s, y, q = five_km_signal()
    res = screen_yq(y, q, distance_m=s)
    assert res.mean_max == pytest.approx(0.79, abs=1e-9)
    assert 2480.0 - 0.1 <= res.mean_max_distance_m <= 2520.0
    assert res.length_m == pytest.approx(5000.0)
    assert res.window_m == 2.0 and res.passed  # D = 0.79 <= 0.8


@pytest.mark.parametrize("old, new", [("distance", "distance_m"), ("time", "time_s"), ("speed", "speed_kmh"),
                                      ("window", "window_m")])
def test_screening_refuses_the_old_argument_names(old, new):
    from wrprofile.errors import RenamedArgumentError

    s, y, q = _pulse_signal()
    with pytest.raises(RenamedArgumentError, match=f"'{old}' was renamed; use {new}"):
        screen_yq(y, q, **{old: s})


def test_check_axle_refuses_the_old_force_names():
    from wrprofile.errors import RenamedArgumentError

    with pytest.raises(RenamedArgumentError, match="use y_flanging_n"):
        check_axle(y_flanging=70e3, q_flanging_n=75e3, flange_angle_rad=BETA70, friction=0.35)
    c = check_axle(y_flanging_n=70e3, q_flanging_n=75e3, y_other_n=25e3, q_other_n=90e3, flange_angle_rad=BETA70,
                   friction=0.35)
    assert float(c.axle_sum) == pytest.approx(70 / 75 + 25 / 90)


@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(), "neither distance nor time"),
        (dict(time_s=np.arange(5.0)), "speed"),
        (dict(distance_m=np.array([0.0, 1.0, 1.0, 3.0, 4.0])), "strictly increasing"),
        (dict(distance_m=np.arange(5.0) * 0.1), "less than"),
        (dict(time_s=np.arange(5.0), speed_kmh=0.0), "positive"),
        (dict(distance_m=np.arange(5.0), q=np.array([1.0, 1.0, 0.0, 1.0, 1.0])), "positive"),
        (dict(distance_m=np.arange(5.0), q=np.array([1.0, np.nan, 1.0, 1.0, 1.0])), "not finite"),
        (dict(distance_m=np.arange(4.0)), "samples"),
        (dict(distance_m=np.arange(5.0), speed_kmh=10.0, speed_ms=3.0), "speed once"),
    ],
)
def test_screening_bad_signals(kwargs, match):
    q = kwargs.pop("q", np.full(5, 1.0))
    with pytest.raises(SignalError, match=match):
        screen_yq(np.full(5, 0.5), q, **kwargs)


def test_flange_angle_is_named_with_its_unit():
    """Issue 11: ``flange_angle_rad`` in the API (the CLI has --flange-angle-deg); the old name is refused."""
    from wrprofile.derailment import limit_table, nadal_limit
    from wrprofile.errors import RenamedArgumentError

    assert float(nadal_limit(flange_angle_rad=BETA70, friction=0.35)) == pytest.approx(1.222, abs=5e-4)
    with pytest.raises(RenamedArgumentError, match=r"nadal_limit\(\): the argument 'flange_angle' was renamed; "
                                                   r"use flange_angle_rad \[rad\]"):
        nadal_limit(flange_angle=BETA70, friction=0.35)
    with pytest.raises(RenamedArgumentError, match="use flange_angle_rad"):
        check_axle(70e3, 75e3, flange_angle=BETA70, friction=0.35)
    with pytest.raises(RenamedArgumentError, match="use flange_angles_rad"):
        limit_table(flange_angles=[BETA70])
