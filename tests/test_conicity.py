"""Equivalent conicity (``wrprofile.conicity``) against analytic cases and EN 15302:2008.

Sources: ``docs/methods.md`` §3 (formulas, the quoted E1/E2 values of §3.3-3.5)
and the EN 15302:2008 benchmark in ``../shared/data/en15302_2008`` (Δr tables and
reference curves, read in place).
"""

from __future__ import annotations

import csv
import math
import warnings

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wrprofile.conicity import (
    INTEGRATIONS,
    METHODS,
    NONLINEARITY_DEFINITIONS,
    ConicityResult,
    conicity_function,
    equivalent_conicity,
    max_supported_amplitude,
    nonlinearity_parameters,
    reference_amplitude,
    turning_points,
)
from wrprofile.deltar import DeltaRFunction
from wrprofile.errors import ConicityError, OutsideValidityWarning, UnconfirmedMethodWarning

CASES = ("E1", "E2", "E3", "E4")


def _quiet(fn, *args, **kwargs):
    """Call ``fn`` ignoring the unconfirmed-method warning of the regression variants."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", UnconfirmedMethodWarning)
        return fn(*args, **kwargs)


def _cone(lam, y0=0.0, lo=-10.0, hi=10.0, n=201):
    y = np.linspace(lo, hi, n)
    return DeltaRFunction(y, 2.0 * lam * (y - y0), source="cone")


def _jump_case(lam=0.05, j=1.5, J=0.8, n=301):
    """Δr = 2λy + J·sign(y) for |y| > j: a cone with symmetric explicit jumps at ±j."""
    y = np.linspace(-8.0, 8.0, n)
    d = 2 * lam * y + J * np.sign(y) * (np.abs(y) > j)
    return DeltaRFunction(
        y, d, jump_y=[-j, j], jump_before=[-2 * lam * j - J, 2 * lam * j], jump_after=[-2 * lam * j, 2 * lam * j + J],
        source="cone with jumps",
    )


# ----------------------------------------------------------------------------- analytic cases
@pytest.mark.parametrize("method", METHODS)
@pytest.mark.parametrize("lam, y0", [(0.15, 0.0), (0.04, 0.0), (0.3, 0.7), (0.1, -1.3)])
def test_cone_gives_its_slope_by_every_method(method, lam, y0):
    # docs/methods.md §3.2 check: for a cone S = λy², I = π/√λ, tan γe = λ at every amplitude;
    # the linear methods give λ trivially.  Offset cones (unequal radii) give the same λ.
    a = np.round(np.arange(0.5, 7.01, 0.1), 10)
    f = _cone(lam, y0)
    tg = _quiet(equivalent_conicity, f, a, method=method)
    np.testing.assert_allclose(tg, lam, rtol=0, atol=1e-6)
    ym, yp = turning_points(f, a)
    np.testing.assert_allclose(0.5 * (ym + yp), y0, atol=1e-9)
    np.testing.assert_allclose(yp - ym, 2 * a, atol=1e-12)


def test_cone_sine_substitution_and_unaligned_grid():
    # a cone sampled on a grid that does not contain 0 or the turning points
    y = np.sort(np.random.default_rng(1).uniform(-9, 9, 157))
    f = DeltaRFunction(y, 0.24 * y)
    a = np.array([0.37, 1.0, 2.345, 5.5])
    for integ in INTEGRATIONS:
        np.testing.assert_allclose(equivalent_conicity(f, a, integration=integ), 0.12, atol=1e-6)


def _jump_reference(lam, j, J, a):
    """Closed-form wavelength integral of the cone with jumps J at ±j (a > j).

    S(y) = λy² for |y| ≤ j and λy² + J(|y| − j) beyond.  Outside, Q = S(a) − S(y) =
    λ[(a + b)² − (y + b)²] with b = J/(2λ); inside Q = λ(A² − y²), A² = a² + J(a − j)/λ.
    """
    b = J / (2 * lam)
    outer = (math.pi / 2 - math.asin((j + b) / (a + b))) / math.sqrt(lam)
    A = math.sqrt(a * a + J * (a - j) / lam)
    inner = 2 * math.asin(j / A) / math.sqrt(lam)
    I = 2 * outer + inner  # noqa: E741
    return math.pi**2 / I**2


@pytest.mark.parametrize("a", [1.0, 1.5, 1.50001, 1.6, 2.0, 3.3, 6.0])
def test_reference_method_honours_explicit_jump_exactly(a):
    lam, j, J = 0.05, 1.5, 0.8
    f = _jump_case(lam, j, J)
    tg = equivalent_conicity(f, a)
    want = lam if a <= j else _jump_reference(lam, j, J, a)
    # with a turning point on the jump (a = 1.5) the period is infinitely sensitive to the
    # last ulp of the centre (a segment ε long beyond the jump adds ~√ε): 1e-7
    assert tg == pytest.approx(want, abs=1e-9 if abs(a - j) > 1e-3 else 1e-7)


@pytest.mark.parametrize("a", [1.0, 2.0, 3.3, 6.0])
def test_other_methods_at_explicit_jump_closed_forms(a):
    # HL: λ + 2J√(a² − j²)/(πa²); unweighted regression: λ + 3J(a² − j²)/(4a³);
    # quick: λ + J/(2a) (a > j).  The arcsine-weighted regression equals HL identically
    # (the weight is the time density of the sinusoid).
    lam, j, J = 0.05, 1.5, 0.8
    f = _jump_case(lam, j, J)
    over = a > j
    hl = lam + (2 * J * math.sqrt(a * a - j * j) / (math.pi * a * a) if over else 0.0)
    reg = lam + (3 * J * (a * a - j * j) / (4 * a**3) if over else 0.0)
    quick = lam + (J / (2 * a) if over else 0.0)
    assert equivalent_conicity(f, a, method="harmonic") == pytest.approx(hl, abs=1e-12)
    assert _quiet(equivalent_conicity, f, a, method="regression-weighted") == pytest.approx(hl, abs=1e-12)
    assert _quiet(equivalent_conicity, f, a, method="regression") == pytest.approx(reg, abs=1e-12)
    assert equivalent_conicity(f, a, method="quick") == pytest.approx(quick, abs=1e-12)


def test_explicit_jump_equals_limit_of_steep_ramp():
    lam, j, J = 0.05, 1.5, 0.8
    f = _jump_case(lam, j, J)
    eps = 1e-7
    y = np.sort(np.concatenate((np.linspace(-8, 8, 301), [-j - eps, -j, j, j + eps])))
    d = 2 * lam * y + J * np.sign(y) * np.clip((np.abs(y) - j) / eps, 0, 1)
    ramp = DeltaRFunction(y, d)
    a = np.array([1.7, 2.5, 4.0])
    for m in METHODS:
        np.testing.assert_allclose(
            _quiet(equivalent_conicity, f, a, method=m), _quiet(equivalent_conicity, ramp, a, method=m), atol=1e-5
        )


def test_harmonic_cubic_nonlinearity_parameters():
    # Δr = 2λy + 2μy³: HL = λ + (3/4)μŷ² (∫ sin⁴ = 3π/4); both candidate slopes over
    # 2..4 mm equal (3/4)μ·6 = 4.5μ (a² = 9 + 6(a − 3) + (a − 3)², the last term even).
    lam, mu = 0.1, 0.004
    y = np.linspace(-10, 10, 4001)
    f = DeltaRFunction(y, 2 * lam * y + 2 * mu * y**3)
    a = np.array([1.0, 2.0, 3.5])
    np.testing.assert_allclose(equivalent_conicity(f, a, method="harmonic"), lam + 0.75 * mu * a**2, rtol=2e-6)
    nl = nonlinearity_parameters(f, method="harmonic")
    assert set(nl) == set(NONLINEARITY_DEFINITIONS)
    assert nl["two-point"] == pytest.approx(4.5 * mu, rel=1e-5)
    assert nl["regression"] == pytest.approx(4.5 * mu, rel=1e-5)


def test_plateau_gives_zero_and_centre_in_its_middle():
    # Δr = 0 on [-1, 3] (no restoring force): infinite wavelength, tan γe = 0; the centre
    # is the middle of the admissible interval (E4 has such a plateau below 1.7 mm).
    y = np.linspace(-8, 8, 161)
    d = np.where(y < -1, 0.2 * (y + 1), np.where(y > 3, 0.2 * (y - 3), 0.0))
    f = DeltaRFunction(y, d)
    ym, yp = turning_points(f, [0.5, 1.5])
    np.testing.assert_allclose(0.5 * (ym + yp), 1.0, atol=1e-9)
    for m in METHODS:
        np.testing.assert_allclose(_quiet(equivalent_conicity, f, [0.5, 1.5], method=m), 0.0, atol=1e-15)
    assert 0 < equivalent_conicity(f, 3.0) < 0.1


def test_no_valid_oscillation_is_nan_with_warning():
    # Δr falls far below zero again right of the crossing: S has a local maximum above
    # S(y±) for large amplitudes, so the wheelset would turn back earlier.
    y = np.linspace(-6, 6, 121)
    d = np.where(y < 1, y, np.where(y < 2, 1 - 8 * (y - 1), -7 + 20 * (y - 2)))
    f = DeltaRFunction(y, d)
    assert np.isfinite(equivalent_conicity(f, 0.5))
    with pytest.warns(OutsideValidityWarning, match="no oscillation"):
        tg = equivalent_conicity(f, [0.5, 1.6])
    assert np.isfinite(tg[0]) and np.isnan(tg[1])


# ----------------------------------------------------------------------------- invariants
_amps = st.lists(st.floats(0.2, 4.0), min_size=1, max_size=5)


@st.composite
def _monotone_delta_r(draw):
    n = draw(st.integers(8, 40))
    steps = draw(st.lists(st.floats(0.05, 0.6), min_size=n, max_size=n))
    slopes = draw(st.lists(st.floats(0.02, 3.0), min_size=n - 1, max_size=n - 1))
    y = np.cumsum(steps)
    y = y - y[0] - draw(st.floats(0.3, 0.7)) * (y[-1] - y[0])
    d = np.concatenate(([0.0], np.cumsum(np.asarray(slopes) * np.diff(y))))
    # strictly increasing; crosses zero at a point in the middle 40 % of the table
    y_zero = y[0] + draw(st.floats(0.3, 0.7)) * (y[-1] - y[0])
    return y, d - np.interp(y_zero, y, d)


@settings(max_examples=40, deadline=None)
@given(_monotone_delta_r(), _amps)
def test_mirror_invariance(data, amps):
    # swapping left and right: Δr_m(y) = −Δr(−y) gives the same conicity, centre mirrored
    y, d = data
    f = DeltaRFunction(y, d)
    m = DeltaRFunction(-y[::-1], -d[::-1])
    a = np.asarray(amps)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for method in METHODS:
            np.testing.assert_allclose(
                equivalent_conicity(f, a, method=method), equivalent_conicity(m, a, method=method),
                atol=1e-9, rtol=1e-9,
            )
        ym, yp = turning_points(f, a)
        mm, mp = turning_points(m, a)
    np.testing.assert_allclose(ym, -mp, atol=1e-9)


@settings(max_examples=40, deadline=None)
@given(_monotone_delta_r(), _amps, st.floats(-5, 5))
def test_translation_invariance(data, amps, t):
    y, d = data
    a = np.asarray(amps)
    f = DeltaRFunction(y, d)
    g = DeltaRFunction(y + t, d)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        np.testing.assert_allclose(equivalent_conicity(f, a), equivalent_conicity(g, a), atol=1e-9, rtol=1e-8)
        np.testing.assert_allclose(
            np.asarray(turning_points(g, a)) - t, np.asarray(turning_points(f, a)), atol=1e-8
        )


@settings(max_examples=40, deadline=None)
@given(_monotone_delta_r(), _amps, st.integers(2, 5))
def test_refinement_invariance(data, amps, k):
    # inserting points on the same straight pieces changes nothing (exact methods)
    y, d = data
    t = np.linspace(0, 1, k + 1)[:-1]
    yf = np.concatenate([y[i] + t * (y[i + 1] - y[i]) for i in range(y.size - 1)] + [y[-1:]])
    df = np.interp(yf, y, d)
    a = np.asarray(amps)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for method in ("reference", "harmonic", "regression", "regression-weighted"):
            np.testing.assert_allclose(
                equivalent_conicity(DeltaRFunction(y, d), a, method=method),
                equivalent_conicity(DeltaRFunction(yf, df), a, method=method),
                atol=1e-9, rtol=1e-8,
            )


@settings(max_examples=30, deadline=None)
@given(_monotone_delta_r(), _amps, st.floats(0.1, 10))
def test_scaling_delta_r_scales_conicity(data, amps, k):
    y, d = data
    a = np.asarray(amps)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        np.testing.assert_allclose(
            equivalent_conicity(DeltaRFunction(y, k * d), a), k * equivalent_conicity(DeltaRFunction(y, d), a),
            rtol=1e-8, atol=1e-12,
        )


def test_offset_cone_unequal_radii_same_conicity_shifted_centre():
    # 920/918 mm wheels: r_right − r_left = −1 mm, so Δr is offset by −1 mm; for a cone
    # 2λ(y − y_c) − 1 the centre moves to −(−1)/(2λ) = +1/(2λ)... here λ = 0.25: +2 mm.
    f = _cone(0.25).shifted(-1.0)
    a = np.array([1.0, 3.0, 6.0])
    np.testing.assert_allclose(equivalent_conicity(f, a), 0.25, atol=1e-9)
    ym, yp = turning_points(f, a)
    np.testing.assert_allclose(0.5 * (ym + yp), 2.0, atol=1e-9)


# ----------------------------------------------------------------------------- EN 15302:2008 data
def _read_case(shared_data, case):
    base = shared_data / "en15302_2008"
    with open(base / "delta_r.csv", newline="") as fh:
        rows = [r for r in csv.DictReader(fh) if r["case"] == case]
    f = DeltaRFunction([float(r["y_mm"]) for r in rows], [float(r["delta_r_mm"]) for r in rows], source=case)
    with open(base / "conicity.csv", newline="") as fh:
        ref = [r for r in csv.reader(fh)][1:]
    ref = np.array([[float(v) for v in r[1:3]] for r in ref if r[0] == case])
    return f, ref[:, 0], ref[:, 1]


@pytest.mark.parametrize("case", CASES)
def test_en15302_2008_tabulated_delta_r_reproduces_reference_curve(shared_data, case):
    # The reference curves are printed to 3 decimals (±0.0005); the E3 table has four
    # probable typos (data README, effect < 0.001).  Tolerance 0.001 at every amplitude
    # the table supports (docs/methods.md §3.7); amplitudes beyond it must be NaN.
    f, a, ref = _read_case(shared_data, case)
    amax = max_supported_amplitude(f)
    supported = a <= amax + 1e-9
    with pytest.warns(OutsideValidityWarning, match="not supported"):
        tg = equivalent_conicity(f, a)
    assert np.all(np.isnan(tg[~supported])) and np.all(np.isfinite(tg[supported]))
    assert np.max(np.abs(tg[supported] - ref[supported])) <= 0.001
    tg_s = equivalent_conicity(f, a[supported], integration="sine-substitution")
    np.testing.assert_allclose(tg_s, tg[supported], atol=1e-6)


def test_en15302_2008_supported_range(shared_data):
    f, _, _ = _read_case(shared_data, "E1")
    assert max_supported_amplitude(f) == pytest.approx(6.8, abs=1e-9)
    f4, _, _ = _read_case(shared_data, "E4")
    assert max_supported_amplitude(f4) == pytest.approx(7.1, abs=1e-9)


def test_methods_3_3_harmonic_higher_at_jump_e2(shared_data):
    # docs/methods.md §3.3: E2 at 3 mm, 0.090 against 0.058
    f, _, _ = _read_case(shared_data, "E2")
    assert equivalent_conicity(f, 3.0, method="harmonic") == pytest.approx(0.090, abs=0.0005)
    assert equivalent_conicity(f, 3.0) == pytest.approx(0.058, abs=0.0005)


def test_methods_3_4_unweighted_regression_runs_low_e1(shared_data):
    # docs/methods.md §3.4: E1 at 3 mm, 0.1785 against 0.188 -- that is the fit through the
    # 0.1 mm table points; the continuous fit over [−ŷ, ŷ] (default) is lower still,
    # because the point sum over-weights the two end points.
    f, _, _ = _read_case(shared_data, "E1")
    sampled = _quiet(equivalent_conicity, f, 3.0, method="regression", regression_step_mm=0.1)
    assert sampled == pytest.approx(0.1785, abs=0.00005)
    assert _quiet(equivalent_conicity, f, 3.0, method="regression") < sampled < 0.188
    fine = _quiet(equivalent_conicity, f, 3.0, method="regression", regression_step_mm=0.001)
    assert fine == pytest.approx(_quiet(equivalent_conicity, f, 3.0, method="regression"), abs=5e-5)


def test_methods_3_5_quick_wrong_near_jump_e2(shared_data):
    # docs/methods.md §3.5: E2 at 3 mm gives 0.325 against 0.058
    f, _, _ = _read_case(shared_data, "E2")
    assert equivalent_conicity(f, 3.0, method="quick") == pytest.approx(0.325, abs=0.0005)


def test_regression_variants_warn_unconfirmed():
    f = _cone(0.1)
    for m in ("regression", "regression-weighted"):
        with pytest.warns(UnconfirmedMethodWarning, match="unconfirmed"):
            equivalent_conicity(f, 2.0, method=m)


def test_regression_weighted_result_names_its_identity_with_harmonic():
    """The arcsine-weighted continuous fit is the first Fourier coefficient, i.e. HL (EN 15302:2021 Annex G)."""
    with pytest.warns(UnconfirmedMethodWarning, match="equals the harmonic linearisation"):
        res = conicity_function(_cone(0.1), [1.0, 2.0], method="regression-weighted")
    assert any("equals the harmonic linearisation" in u for u in res.unconfirmed)


def test_conicity_result_carries_the_jump_steps():
    # a cone 2·0.1·y with steps of +0.5 mm at y = ±1.05 (explicit jumps)
    y = np.round(np.arange(-5, 5 + 1e-9, 0.1), 10)
    d = 0.2 * y + np.where(y > 1.05, 0.5, 0.0) - np.where(y < -1.05, 0.5, 0.0)
    jy = np.array([-1.05, 1.05])
    f = DeltaRFunction(y, d, jump_y=jy, jump_before=np.array([-0.21 - 0.5, 0.21]),
                       jump_after=np.array([-0.21, 0.21 + 0.5]))
    res = conicity_function(f, [1.0, 2.0])
    np.testing.assert_allclose(res.jump_y, jy)
    np.testing.assert_allclose(res.jump_step, [0.5, 0.5], atol=1e-12)
    assert not res.jump_step.flags.writeable


# ----------------------------------------------------------------------------- limits and errors
def test_unsupported_amplitude_is_nan_with_warning_never_extrapolated():
    f = _cone(0.2, lo=-3.0, hi=5.0, n=81)
    assert max_supported_amplitude(f) == pytest.approx(3.0)
    with pytest.warns(OutsideValidityWarning, match=r"largest supported amplitude 3 mm"):
        tg = equivalent_conicity(f, [1.0, 3.0, 3.01, 4.0])
    assert tg[:2] == pytest.approx([0.2, 0.2])
    assert np.isnan(tg[2:]).all()


def test_no_sign_change_is_an_error():
    y = np.linspace(-5, 5, 11)
    with pytest.raises(ConicityError, match="never changes sign"):
        equivalent_conicity(DeltaRFunction(y, 0.1 * y + 2.0), 1.0)


@pytest.mark.parametrize("bad", [0.0, -1.0, np.nan, np.inf])
def test_bad_amplitude_is_an_error(bad):
    with pytest.raises(ConicityError, match="amplitude"):
        equivalent_conicity(_cone(0.1), [1.0, bad])


def test_unknown_method_lists_the_valid_ones():
    with pytest.raises(ConicityError, match="reference, harmonic, regression, regression-weighted, quick"):
        equivalent_conicity(_cone(0.1), 1.0, method="fast")
    with pytest.raises(ValueError, match="closed-form, sine-substitution"):
        equivalent_conicity(_cone(0.1), 1.0, integration="simpson")
    with pytest.raises(ConicityError, match="regression_step applies"):
        equivalent_conicity(_cone(0.1), 1.0, method="harmonic", regression_step_mm=0.1)


def test_not_a_delta_r_function_is_an_error():
    with pytest.raises(ConicityError, match="DeltaRFunction"):
        equivalent_conicity(np.linspace(-1, 1, 5), 1.0)


def test_shape_is_preserved():
    out = equivalent_conicity(_cone(0.1), np.array([[1.0, 2.0], [3.0, 4.0]]))
    assert out.shape == (2, 2)
    assert np.ndim(equivalent_conicity(_cone(0.1), 2.0)) == 0


# ----------------------------------------------------------------------------- derived values
@pytest.mark.parametrize("play, want", [(0.0, 2.0), (4.99, 2.0), (5.0, 2.0), (6.0, 2.5), (6.99, 2.995), (7.0, 3.0), (10.0, 3.0)])
def test_methods_3_6_reference_amplitude_rule(play, want):
    assert reference_amplitude(play) == pytest.approx(want)


@pytest.mark.parametrize("bad", [-0.1, float("nan"), "x"])
def test_reference_amplitude_rejects_bad_play(bad):
    with pytest.raises(ConicityError, match="TG - SR"):
        reference_amplitude(bad)


def test_conicity_function_result():
    f = _cone(0.2)
    res = conicity_function(f, [1.0, 2.0, 3.0], tg_minus_sr_mm=6.0)
    assert isinstance(res, ConicityResult)
    assert res.reference_amplitude == 2.5 and res.tan_gamma_e_reference == pytest.approx(0.2)
    assert "unconfirmed" in res.reference_amplitude_basis
    assert res.nonlinearity["two-point"] == pytest.approx(0.0, abs=1e-9)
    assert res.nonlinearity["regression"] == pytest.approx(0.0, abs=1e-9)
    # Klingel: L = 2π √(e0 r0 / λ), f = v / L (docs/methods.md §3.1, 3.6)
    np.testing.assert_allclose(res.wavelength, 2 * np.pi * np.sqrt(750 * 460 / 0.2))
    v = 100 / 3.6 * 1000  # 100 km/h in mm/s
    np.testing.assert_allclose(res.frequency(v), v / res.wavelength)
    df = res.to_dataframe()
    assert list(df.columns) == ["amplitude_mm", "tan_gamma_e", "y_centre_mm", "y_minus_mm", "y_plus_mm", "wavelength_mm"]
    assert any("nonlinearity" in u for u in res.unconfirmed)
    assert res.max_amplitude == pytest.approx(10.0)
    with pytest.raises(ValueError):
        res.tan_gamma_e[0] = 1.0


def test_conicity_function_reference_amplitude_defaults_and_override():
    f = _cone(0.2)
    res = conicity_function(f, [1.0])
    assert res.reference_amplitude == 3.0 and "assumed" in res.reference_amplitude_basis
    res = conicity_function(f, [1.0], reference_amplitude_mm=2.2, tg_minus_sr_mm=1.0)
    assert res.reference_amplitude == 2.2 and res.reference_amplitude_basis.startswith("given")


def test_conicity_function_jump_positions_and_e4_wavelength(shared_data):
    f = _jump_case()
    res = conicity_function(f, [1.0, 2.0])
    np.testing.assert_allclose(res.jump_y, [-1.5, 1.5])
    f4, a, _ = _read_case(shared_data, "E4")
    res = conicity_function(f4, [1.0, 3.0])
    assert res.tan_gamma_e[0] == 0.0 and np.isnan(res.wavelength[0]) and np.isfinite(res.wavelength[1])


def test_units_are_in_the_argument_names():
    """Issue 11: ``tg_minus_sr_mm``, ``regression_step_mm``, ``r0_mm``/``e0_mm``; the old names refused."""
    from wrprofile.conicity import conicity_of, reference_amplitude
    from wrprofile.errors import RenamedArgumentError

    assert reference_amplitude(tg_minus_sr_mm=6.0) == pytest.approx(2.5)
    with pytest.raises(RenamedArgumentError, match=r"reference_amplitude\(\): the argument 'tg_minus_sr' was "
                                                   r"renamed; use tg_minus_sr_mm \[mm\]"):
        reference_amplitude(tg_minus_sr=6.0)
    with pytest.raises(RenamedArgumentError, match="use tg_minus_sr_mm"):
        conicity_of(None, tg_minus_sr=6.0)
    with pytest.raises(RenamedArgumentError, match="use e0_mm"):
        conicity_function(_cone(0.1), [1.0], e0=750.0)
    with pytest.raises(RenamedArgumentError, match="use regression_step_mm"):
        equivalent_conicity(_cone(0.1), 1.0, method="regression", regression_step=0.1)
