"""Hertz contact (wrprofile.hertz) against docs/methods.md §5 and closed forms."""

from __future__ import annotations

import math
import warnings
from types import SimpleNamespace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.special import ellipe

from wrprofile.errors import HertzError, OutsideValidityWarning
from wrprofile.hertz import (
    HERTZ_METHOD_DESCRIPTIONS,
    HERTZ_METHODS,
    HERTZ_TABLE,
    HertzFlag,
    combined_modulus,
    curvature_sums,
    flag_reason,
    hertz_along_table,
    hertz_angle,
    hertz_coefficients,
    hertz_coefficients_exact,
    hertz_contact,
    max_pressure,
    normal_force_from_wheel_load,
    semi_axes,
)

STEEL = dict(young_wheel_mpa=210000.0, young_rail_mpa=210000.0, poisson_wheel=0.25, poisson_rail=0.25)


# ----------------------------------------------------------------- docs/methods.md §5 check
@pytest.mark.parametrize("method", HERTZ_METHODS)
def test_methods_5_worked_example(method):
    """r_x1 = 460, r_y1 = r_y2 = 300, r_x2 = inf, E = 210 GPa, ν = 0.25, N = 60 kN.

    The spec quotes three significant figures computed with rounded m and n (b = 0.713 c
    = 3.206 -> "3.21"), so a and b are compared to 0.5 %, the rest to the last quoted digit.
    """
    r = hertz_contact(60000.0, 460.0, 300.0, np.inf, 300.0, method=method, **STEEL)
    assert math.degrees(float(r.hertz_angle)) == pytest.approx(59.5, abs=0.05)
    assert float(r.m) == pytest.approx(1.50, abs=0.005)
    assert float(r.n) == pytest.approx(0.713, abs=0.0005)
    assert float(r.a) == pytest.approx(6.74, rel=0.005)
    assert float(r.b) == pytest.approx(3.21, rel=0.005)
    assert float(r.area) == pytest.approx(67.9, abs=0.1)
    assert float(r.mean_pressure) == pytest.approx(884, abs=1.0)
    assert float(r.max_pressure) == pytest.approx(1326, abs=1.5)
    assert int(r.flag) == 0


def test_methods_5_chain_steps():
    """Each step of the chain separately, worked example of docs/methods.md §5."""
    A, B = curvature_sums(460.0, 300.0, np.inf, 300.0)
    assert float(A) == pytest.approx(1 / 920)
    assert float(B) == pytest.approx(1 / 300)
    theta = hertz_angle(A, B)
    assert math.degrees(float(theta)) == pytest.approx(math.degrees(math.acos((1 / 300 - 1 / 920) / (1 / 300 + 1 / 920))))
    E = combined_modulus(210000.0, 0.25, 210000.0, 0.25)
    assert float(E) == pytest.approx(112000.0)
    m, n = hertz_coefficients(theta, method="table")
    a, b = semi_axes(60000.0, A, B, m, n, E)
    assert float(max_pressure(60000.0, a, b)) == pytest.approx(3 * 60000 / (2 * math.pi * float(a) * float(b)))


def test_methods_5_table_example_130_deg():
    """docs/methods.md §5: θ = 130° gives m = 0.641, n = 1.754; 123.4° lies between 120° and 125°."""
    for method in ("table", "table-linear"):
        m, n = hertz_coefficients(math.radians(130.0), method=method)
        assert (float(m), float(n)) == pytest.approx((0.641, 1.754))
    m, n = hertz_coefficients(math.radians(123.4), method="table-linear")
    assert float(m) == pytest.approx(0.717 + (0.678 - 0.717) * 3.4 / 5)
    assert float(n) == pytest.approx(1.486 + (1.611 - 1.486) * 3.4 / 5)
    m, n = hertz_coefficients(math.radians(123.4), method="table")
    assert 0.678 < float(m) < 0.717 and 1.486 < float(n) < 1.611


def test_table_against_exact_within_1_percent_10_to_170_deg():
    """Issue 5 acceptance: the (default, logarithmically interpolated) table within 1 % of the exact a and b."""
    theta = np.radians(np.linspace(10.0, 170.0, 1601))
    mt, nt = hertz_coefficients(theta, method="table")
    me, ne = hertz_coefficients(theta, method="exact")
    assert np.max(np.abs(mt / me - 1)) < 0.01
    assert np.max(np.abs(nt / ne - 1)) < 0.01
    # a/b scale exactly like m/n for the same force and radii
    for deg in (12.0, 45.0, 123.4, 165.0):
        t = math.radians(deg)
        A, B = (1 - math.cos(t)) * 1e-3, (1 + math.cos(t)) * 1e-3  # cos θ = (B − A)/(A + B)
        rt = hertz_contact(60000.0, 0.5 / A, 0.5 / B, method="table")
        re = hertz_contact(60000.0, 0.5 / A, 0.5 / B, method="exact")
        assert float(rt.a) == pytest.approx(float(re.a), rel=0.01)
        assert float(rt.b) == pytest.approx(float(re.b), rel=0.01)


def test_table_linear_interpolation_accuracy_is_documented():
    """Linear interpolation in θ (the textbook's way) is within 0.5 % for 30°-150° but 8 % off near 15°."""
    theta = np.radians(np.linspace(30.0, 150.0, 1201))
    mt, nt = hertz_coefficients(theta, method="table-linear")
    me, ne = hertz_coefficients(theta, method="exact")
    assert np.max(np.abs(mt / me - 1)) < 0.005 and np.max(np.abs(nt / ne - 1)) < 0.005
    m15, _ = hertz_coefficients(math.radians(15.0), method="table-linear")
    e15, _ = hertz_coefficients(math.radians(15.0), method="exact")
    assert 0.05 < float(m15 / e15 - 1) < 0.1


def test_table_nodes_against_exact():
    """The tabulated values themselves agree with the exact solution (to 0.3 % from 10° to 170°)."""
    t = HERTZ_TABLE[:, 0]
    sel = (t >= 10) & (t <= 170)
    me, ne = hertz_coefficients_exact(np.radians(t[sel]))
    assert np.allclose(me, HERTZ_TABLE[sel, 1], rtol=3e-3)
    assert np.allclose(ne, HERTZ_TABLE[sel, 2], rtol=3e-3)


@settings(max_examples=50, deadline=None)
@given(st.floats(0.01, math.pi - 0.01))
def test_exact_coefficients_symmetry(theta):
    """m(θ) = n(π − θ): exchanging A and B exchanges the axes."""
    m1, n1 = hertz_coefficients_exact(theta)
    m2, n2 = hertz_coefficients_exact(math.pi - theta)
    assert float(m1) == pytest.approx(float(n2), rel=1e-9)
    assert float(n1) == pytest.approx(float(m2), rel=1e-9)


# ----------------------------------------------------------------- closed forms
@settings(max_examples=40, deadline=None)
@given(
    r1=st.floats(50.0, 2000.0),
    r2=st.one_of(st.floats(50.0, 5000.0), st.just(math.inf)),
    force=st.floats(1.0, 2e5),
)
def test_sphere_on_sphere_closed_form(r1, r2, force):
    """a = b = (3 N R / (4 E*))^(1/3), 1/R = 1/R1 + 1/R2 (Hertz 1882; Johnson 1985 eq. 4.22)."""
    R = 1.0 / (1.0 / r1 + 1.0 / r2)
    Estar = float(combined_modulus(210000.0, 0.3, 210000.0, 0.3))
    expected = (3 * force * R / (4 * Estar)) ** (1 / 3)
    for method in HERTZ_METHODS:
        res = hertz_contact(force, r1, r1, r2, r2, method=method)
        assert float(res.a) == pytest.approx(expected, rel=1e-9)
        assert float(res.b) == pytest.approx(expected, rel=1e-9)
        assert float(res.max_pressure) == pytest.approx(3 * force / (2 * math.pi * expected**2), rel=1e-8)


def test_cylinder_limit_peak_pressure():
    """A/B -> 0: the central section is the 2-D line contact, p_max = E* B b (Johnson 1985 eq. 4.45).

    With 1/R = 1/R_y1 + 1/R_y2 = 2B the line contact gives b = 2 R p0 / E*, i.e. p0 = E* B b;
    the elliptic solution approaches it as E(e) -> 1.
    """
    Estar = float(combined_modulus(210000.0, 0.3, 210000.0, 0.3))
    for r_x1 in (1e6, 1e8):
        res = hertz_contact(50000.0, r_x1, 300.0, np.inf, 300.0, method="exact")
        B = float(res.curvature_sum_b)
        assert float(res.max_pressure) / (Estar * B * float(res.b)) == pytest.approx(1.0, abs=1e-4)
        # and the exact identity behind it: A + B = p0 E(e) / (E* b)
        k = float(res.b / res.a)
        ratio = float(res.max_pressure) * ellipe(1 - k * k) / (Estar * float(res.b))
        assert ratio == pytest.approx(float(res.curvature_sum_a + res.curvature_sum_b), rel=1e-9)


def test_cylinder_limit_axis_ratio_asymptotics():
    """For k = b/a -> 0: B/A -> 1 / (k² (ln(4/k) − 1)) (K ≈ ln(4/k), E ≈ 1)."""
    for ba in (1e6, 1e8, 1e10):
        theta = 2 * math.atan(1 / math.sqrt(ba))  # cot²(θ/2) = B/A
        m, n = hertz_coefficients_exact(theta)
        k = float(n / m)
        assert 1 / (k * k * (math.log(4 / k) - 1)) == pytest.approx(ba, rel=2e-3)


def test_different_materials_combined_modulus():
    """1/E* = (1 − ν1²)/E1 + (1 − ν2²)/E2, symmetric in the two bodies."""
    E = float(combined_modulus(210000.0, 0.3, 70000.0, 0.33))
    assert 1 / E == pytest.approx((1 - 0.09) / 210000 + (1 - 0.33**2) / 70000)
    r1 = hertz_contact(60000, 460, 300, np.inf, 300, young_wheel_mpa=210000, poisson_wheel=0.3, young_rail_mpa=70000, poisson_rail=0.33)
    r2 = hertz_contact(60000, 460, 300, np.inf, 300, young_wheel_mpa=70000, poisson_wheel=0.33, young_rail_mpa=210000, poisson_rail=0.3)
    assert float(r1.a) == pytest.approx(float(r2.a))
    # a softer rail gives a larger patch and lower pressure
    r3 = hertz_contact(60000, 460, 300, np.inf, 300)
    assert float(r1.a) > float(r3.a) and float(r1.max_pressure) < float(r3.max_pressure)


def test_vectorised_and_friction():
    forces = np.array([30000.0, 60000.0, 120000.0])
    res = hertz_contact(forces, 460.0, 300.0, np.inf, 300.0, friction=0.35, **STEEL)
    assert res.a.shape == (3,)
    # a ∝ N^(1/3), p_max ∝ N^(1/3)
    assert res.a[2] / res.a[0] == pytest.approx(4 ** (1 / 3))
    assert res.max_pressure[2] / res.max_pressure[0] == pytest.approx(4 ** (1 / 3))
    assert np.allclose(res.tangential_force, 0.35 * forces)
    df = res.to_dataframe()
    assert {"a_mm", "b_mm", "p_max_mpa", "tangential_force_n", "flag"} <= set(df.columns)


def test_long_axis_across_the_rail_when_A_exceeds_B():
    """A flat-ish lateral contact (B < A) gives θ > 90° and b > a (signed Hertz angle)."""
    res = hertz_contact(60000, 460, np.inf, np.inf, 2000.0, method="exact")
    assert math.degrees(float(res.hertz_angle)) > 90
    assert float(res.b) > float(res.a)


def test_normal_force_from_wheel_load():
    assert float(normal_force_from_wheel_load(110400.0, math.radians(60))) == pytest.approx(220800.0)


# ----------------------------------------------------------------- bad input
@pytest.mark.parametrize(
    "kwargs, match",
    [
        (dict(normal_force_n=0.0), "positive"),
        (dict(normal_force_n=-5.0), "positive"),
        (dict(poisson_wheel=0.6), "Poisson"),
        (dict(poisson_rail=-0.1), "Poisson"),
        (dict(young_rail_mpa=0.0), "Young"),
        (dict(r_y1_mm=-300.0, r_y2_mm=-200.0), "concave-concave"),
        (dict(r_y1_mm=-200.0, r_y2_mm=300.0), "conformal"),
        (dict(r_x1_mm=0.0), "non-zero"),
        (dict(method="tabel"), "table, table-linear, exact"),
        (dict(friction=-0.1), "friction"),
    ],
)
def test_bad_input_raises_hertz_error(kwargs, match):
    args = dict(normal_force_n=60000.0, r_x1_mm=460.0, r_y1_mm=300.0, r_x2_mm=np.inf, r_y2_mm=300.0)
    args.update(kwargs)
    with pytest.raises(HertzError, match=match):
        hertz_contact(**args)
    assert issubclass(HertzError, ValueError)


@pytest.mark.parametrize(
    "radii, match, wrong",
    [
        # r_y1 = r_y2 = inf: B = 0, a cylinder on a plane -- used to blame a concave radius nobody gave
        (dict(r_y1_mm=np.inf, r_y2_mm=np.inf), r"both lateral radii are infinite \(r_y1 = r_y2 = inf\), so B = 0: a line "
                                         "contact", "tighter"),
        (dict(r_x1_mm=np.inf, r_x2_mm=np.inf), r"both rolling-direction radii are infinite .* so A = 0: a line contact",
         "tighter"),
        (dict(r_y1_mm=-300.0, r_y2_mm=np.inf), r"r_y1 = -300 mm is concave against a straight r_y2 = inf", "tighter"),
        (dict(r_y1_mm=300.0, r_y2_mm=-300.0), r"the concave r_y2 = -300 mm is tighter than \(or equal to\) the convex "
                                        r"r_y1 = 300 mm: a conformal contact", "line contact"),
    ],
)
def test_non_hertzian_radii_give_the_right_reason(radii, match, wrong):
    args = dict(normal_force_n=60000.0, r_x1_mm=460.0, r_y1_mm=300.0, r_x2_mm=np.inf, r_y2_mm=300.0)
    args.update(radii)
    with pytest.raises(HertzError, match=match) as exc:
        hertz_contact(**args)
    assert wrong not in str(exc.value)


def test_method_descriptions_name_the_interpolation():
    """Every method is described; 'table' says it is log-log, not the linear interpolation of docs/methods.md §5."""
    assert set(HERTZ_METHOD_DESCRIPTIONS) == set(HERTZ_METHODS)
    assert "log-log interpolation" in HERTZ_METHOD_DESCRIPTIONS["table"]
    assert "'table-linear' is the linear interpolation" in HERTZ_METHOD_DESCRIPTIONS["table"]
    assert "linearly in θ" in HERTZ_METHOD_DESCRIPTIONS["table-linear"]


def test_table_method_outside_its_range_names_exact():
    with pytest.raises(HertzError, match="exact"):
        hertz_contact(60000.0, 1e9, 300.0, np.inf, 300.0, method="table")


# ----------------------------------------------------------------- along a table
def _fake_table(**over):
    """A minimal ContactTable-like object (no setup: the curvature criterion is skipped)."""
    n = 4
    base = dict(
        y=np.arange(n, dtype=float),
        contact_angle_left=np.radians([2.0, 2.0, 2.0, 2.0]),
        contact_angle_right=np.radians([2.0, 2.0, 60.0, 2.0]),
        wheel_longitudinal_radius_left=np.full(n, 460.0),
        wheel_longitudinal_radius_right=np.full(n, 460.0),
        wheel_lateral_radius_left=np.full(n, np.inf),
        wheel_lateral_radius_right=np.array([np.inf, -250.0, np.inf, np.inf]),
        rail_lateral_radius_left=np.full(n, 300.0),
        rail_lateral_radius_right=np.full(n, 300.0),
        n_contacts_left=np.ones(n, dtype=int),
        n_contacts_right=np.array([1, 1, 1, 2]),
        wheel_contact_y_left=np.zeros(n), wheel_contact_y_right=np.zeros(n),
        rail_contact_y_left=np.zeros(n), rail_contact_y_right=np.zeros(n),
        setup=None,
    )
    for side in ("left", "right"):
        for q in ("contact_angle", "wheel_longitudinal_radius", "wheel_lateral_radius", "rail_lateral_radius",
                  "wheel_contact_y", "rail_contact_y"):
            base[f"secondary_{q}_{side}"] = np.full(n, np.nan)
    base["secondary_contact_angle_right"] = np.radians([np.nan, np.nan, np.nan, 55.0])
    base["secondary_wheel_longitudinal_radius_right"] = np.array([np.nan, np.nan, np.nan, 480.0])
    base["secondary_wheel_lateral_radius_right"] = np.array([np.nan, np.nan, np.nan, 15.0])
    base["secondary_rail_lateral_radius_right"] = np.array([np.nan, np.nan, np.nan, 13.0])
    base.update(over)
    return SimpleNamespace(**base)


def test_along_table_flags_and_warns_never_raises():
    table = _fake_table()
    with pytest.warns(OutsideValidityWarning, match="flange"):
        res = hertz_along_table(table, 100000.0, friction=0.3, invalid="nan")
    right = res.right
    assert right.flag[0] == 0 and np.isfinite(right.max_pressure[0])
    assert right.flag[1] == HertzFlag.NOT_CONVEX and np.isnan(right.a[1])  # concave tighter than the rail
    assert right.flag[2] & HertzFlag.FLANGE and np.isnan(right.max_pressure[2])
    assert flag_reason(right.flag)[2] == "flange"
    # N = Q / cos γ, and μN is available also on the flagged row
    assert right.normal_force[2] == pytest.approx(100000 / math.cos(math.radians(60)))
    assert right.tangential_force[2] == pytest.approx(0.3 * right.normal_force[2])
    sec = res.secondary_right
    assert list(sec.flag[:3]) == [HertzFlag.NO_CONTACT] * 3
    assert sec.flag[3] & HertzFlag.FLANGE
    assert np.all(res.left.flag == 0)
    assert np.all(np.isfinite(res.left.max_pressure))
    df = res.to_dataframe()
    for col in ("y_mm", "a_left_mm", "b_left_mm", "p_max_left_mpa", "a_right_mm", "b_right_mm", "p_max_right_mpa",
                "flag_left", "flag_right", "reason_right", "p_max_secondary_right_mpa"):
        assert col in df.columns
    assert res.notes  # no setup: the curvature criterion was skipped, and it says so


def test_along_table_keep_policy_and_load_sharing():
    table = _fake_table()
    with pytest.warns(OutsideValidityWarning, match="kept"):
        res = hertz_along_table(table, 100000.0, invalid="keep", load_sharing="equal")
    assert np.isfinite(res.right.max_pressure[2]) and res.right.flag[2] & HertzFlag.FLANGE
    assert np.isnan(res.right.a[1])  # not convex: no Hertz numbers at all
    # two points on the right wheel at row 3: each carries Q/2
    assert res.right.normal_force[3] == pytest.approx(50000 / math.cos(math.radians(2)))
    assert res.left.normal_force[3] == pytest.approx(100000 / math.cos(math.radians(2)))


def test_along_table_no_warning_when_all_valid():
    table = _fake_table(contact_angle_right=np.radians([2.0] * 4), wheel_lateral_radius_right=np.full(4, np.inf),
                        n_contacts_right=np.ones(4, dtype=int))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        res = hertz_along_table(table, 100000.0)
    assert np.all(res.right.flag == 0)


@pytest.mark.parametrize(
    "kwargs, match",
    [(dict(wheel_load_n=0.0), "positive"), (dict(wheel_load_n=[1e5, 1e5]), "one per shift"), (dict(method="x"), "table, table-linear, exact"), (dict(load_sharing="x"), "full, equal"),
     (dict(invalid="x"), "nan, keep"), (dict(poisson_rail=0.7), "Poisson")],
)
def test_along_table_bad_options(kwargs, match):
    args = dict(wheel_load_n=100000.0)
    args.update(kwargs)
    with pytest.raises(HertzError, match=match):
        hertz_along_table(_fake_table(), **args)


@pytest.fixture(scope="module")
def s1002_60e1_table():
    from wrprofile.assembly import Setup
    from wrprofile.contact import contact_table

    return contact_table(Setup.default(), np.arange(-10.0, 10.001, 0.5))


def test_along_sweep_s1002_60e1_1_40(s1002_60e1_table):
    """S1002 on 60E1 at 1:40 (Setup.default()), 110.4 kN wheel load (issue 5 acceptance).

    Tread (contact angle below 10°): the Hertz numbers are finite and "roughly 800-2500 MPa"
    everywhere (the near-conformal centred position gives 798 MPa, hence the 700 bound for
    the kept values), and strictly 800-2500 MPa on the rows that pass every criterion.
    Flange contact (contact angle above 45°) is flagged and NaN.  The near-conformal rows
    around the centred position, whose patch is wider than the stretch of constant
    curvature (b up to 11.6 mm on the 60E1 R300/R80 crown), are flagged as curvature
    variation.
    """
    table = s1002_60e1_table
    with pytest.warns(OutsideValidityWarning):
        res = hertz_along_table(table, 110400.0, invalid="nan")
    with pytest.warns(OutsideValidityWarning):
        kept = hertz_along_table(table, 110400.0)  # the default keeps the numbers of flagged rows
    for side in ("left", "right"):
        angle = getattr(table, f"contact_angle_{side}")
        tread = angle < math.radians(10)
        flange = angle > math.radians(45)
        assert tread.sum() >= 20 and flange.any(), "the ±10 mm sweep covers tread and flange contact"
        p_all = kept.point(side).max_pressure[tread]
        assert np.all(np.isfinite(p_all)) and p_all.min() > 700 and p_all.max() < 2500
        r = res.point(side)
        valid = tread & (r.flag == 0)
        assert valid.sum() >= 8
        assert np.all((r.max_pressure[valid] > 800) & (r.max_pressure[valid] < 2500))
        assert np.all(np.isnan(r.max_pressure[tread & (r.flag != 0)]))
        assert np.all(r.flag[tread & (r.flag != 0)] == HertzFlag.CURVATURE_VARIATION)
        assert np.all(r.flag[flange] & HertzFlag.FLANGE)
        assert np.all(np.isnan(r.max_pressure[flange]))
        # the centred position is near-conformal: flagged
        assert r.flag[np.argmin(np.abs(table.y))] & HertzFlag.CURVATURE_VARIATION
    # mirror symmetry of the symmetric pair
    assert np.allclose(res.left.max_pressure, res.right.max_pressure[::-1], equal_nan=True, rtol=1e-6)


def test_units_are_in_the_argument_names():
    """Issue 11: ``normal_force_n``, ``r_x1_mm``, ``young_wheel_mpa``, ``wheel_load_n``; the old names refused."""
    from wrprofile.errors import RenamedArgumentError

    r = hertz_contact(normal_force_n=60000.0, r_x1_mm=460.0, r_y1_mm=300.0, r_y2_mm=300.0, **STEEL)
    assert float(r.a) == pytest.approx(6.739, abs=1e-3)
    with pytest.raises(RenamedArgumentError, match=r"hertz_contact\(\): the argument 'normal_force' was renamed; "
                                                   r"use normal_force_n \[N\]"):
        hertz_contact(normal_force=60000.0, r_x1_mm=460.0, r_y1_mm=300.0)
    with pytest.raises(RenamedArgumentError, match=r"use young_wheel_mpa \[MPa\]"):
        hertz_contact(60000.0, 460.0, 300.0, young_wheel=210000.0)
    with pytest.raises(RenamedArgumentError, match="use wheel_load_n"):
        hertz_along_table(None, wheel_load=60000.0)
    with pytest.raises(RenamedArgumentError, match="use flange_threshold_rad"):
        hertz_along_table(None, 60000.0, flange_threshold=0.7)
