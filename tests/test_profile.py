"""The Profile value object: validation, smooth curve, graph z(y), curvature, resampling."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from wrprofile.errors import ProfileError, UnitError
from wrprofile.profile import Profile, Provenance, noise_level
from wrprofile.standards import s1002_z, standard_profile


def arc(radius=100.0, half_angle=0.6, n=200, kind="rail", **kw):
    t = np.linspace(-half_angle, half_angle, n)
    return Profile("arc", radius * np.sin(t), radius - radius * np.cos(t), kind=kind, **kw)


def test_immutable_and_validated():
    p = arc(analytic=True)
    with pytest.raises(Exception):
        p.y[0] = 1.0
    with pytest.raises(Exception):
        p.name = "x"
    assert p.n_points == 200
    assert p.band[0] == pytest.approx(-100 * math.sin(0.6))


@pytest.mark.parametrize(
    "y, z, error, match",
    [
        (np.r_[np.linspace(0, 50, 20)], np.r_[np.zeros(19), np.nan], ProfileError, "not finite"),
        (np.linspace(0, 50, 20), np.r_[np.zeros(19), np.inf], ProfileError, "not finite"),
        (np.linspace(0, 50, 5), np.zeros(5), ProfileError, "at least 10"),
        (np.linspace(0, 0.05, 20), np.linspace(0, 0.01, 20), UnitError, "metres"),
        (np.r_[np.linspace(0, 50, 20), 50.0], np.zeros(21), ProfileError, "repeated"),
        (np.r_[np.linspace(0, 25, 10), 20.0, np.linspace(26, 50, 10)], np.zeros(21), ProfileError, "turns back"),
        (np.linspace(50, 0, 20), np.zeros(20), ProfileError, "reverse the point order"),
    ],
)
def test_bad_points_raise_specific_errors(y, z, error, match):
    with pytest.raises(error, match=match):
        Profile("bad", y, z, kind="rail", provenance=Provenance(file="bad.csv"))


def test_error_names_the_file():
    with pytest.raises(ProfileError, match=r"bad\.csv"):
        Profile("bad", np.linspace(0, 50, 5), np.zeros(5), provenance=Provenance(file="bad.csv"))


def test_loop_is_rejected():
    t = np.linspace(0, 2 * math.pi * 0.95, 60)
    y = np.r_[np.linspace(-30, 0, 10), 10 * np.sin(t), np.linspace(1, 30, 10)]
    z = np.r_[np.zeros(10), 10 - 10 * np.cos(t) - 5, np.zeros(10)]
    with pytest.raises(ProfileError):
        Profile("loop", y, z, kind="rail")


def test_s1002_curvature_at_the_taping_line():
    # docs/methods.md §2.3: F''(0) = 3.13136e-3 1/mm, radius 319.9 mm (hollow: concave, negative)
    w = standard_profile("S1002")
    assert w.curvature(0.0) == pytest.approx(3.13136e-3 / (1 + 0.0335854**2) ** 1.5, rel=2e-3)
    assert w.lateral_radius(0.0) == pytest.approx(-319.9, rel=2e-3)
    assert w.slope(0.0) == pytest.approx(-0.0335854, abs=1e-6)
    assert float(w.z_at(-55.0)) == pytest.approx(28.0, abs=1e-6)


def test_arc_curvature_pointwise_and_windowed():
    p = arc(analytic=True)
    yy = np.linspace(-40, 40, 9)
    np.testing.assert_allclose(p.lateral_radius(yy), 100.0, rtol=1e-4)
    np.testing.assert_allclose(p.lateral_radius(yy, window=4.0), 100.0, rtol=1e-4)
    wheel = arc(kind="wheel", analytic=True)  # z has a minimum: concave for a wheel
    np.testing.assert_allclose(wheel.lateral_radius(yy), -100.0, rtol=1e-4)


def test_measured_profile_is_smoothed_to_its_noise():
    rng = np.random.default_rng(4)
    t = np.linspace(-0.6, 0.6, 400)
    y, z = 100 * np.sin(t), 100 - 100 * np.cos(t)
    sigma = 0.003
    p = Profile("noisy", y + rng.normal(0, sigma, t.size), z + rng.normal(0, sigma, t.size), kind="rail")
    assert noise_level(p.arc_length, p.z) == pytest.approx(sigma, rel=0.25)
    rms, _ = p.smoothing_residual
    # the tangential part of the noise is absorbed by the chord-length parameter, so the
    # points-to-curve distance is about the normal noise, sigma
    assert 0.6 * sigma < rms < 1.6 * sigma
    assert "discrepancy principle" in p.smoothing_description
    # the windowed curvature of the smoothed curve recovers the radius to about 10 % (3 um noise
    # at 0.3 mm spacing; the pointwise curvature of the same curve is off by much more)
    yy = np.linspace(-40, 40, 9)
    np.testing.assert_allclose(p.lateral_radius(yy), 100.0, rtol=0.1)
    # the distance to the true circle is below the noise
    zz = p.z_at(yy)
    assert np.max(np.abs(zz - (100 - np.sqrt(100**2 - yy**2)))) < sigma


def test_exact_data_are_interpolated():
    # clean data without the analytic flag are left essentially untouched (the "noise"
    # found is the curve's own deviation from local cubics, ~h^4 / R^3 = 1e-7 mm here)
    p = arc()
    assert p.smoothing_residual[1] < 1e-6


def test_with_side_shares_the_fit():
    p = arc()
    _ = p.z_at(0.0)
    q = p.with_side("left")
    assert q.side == "left" and q._splines is p._splines
    assert p.with_side("right") is p


def test_rotation_and_translation_are_recorded():
    p = arc(analytic=True).rotated(0.025).translated(dz=1.0)
    assert len(p.provenance.steps) == 2 and "rotated" in p.provenance.steps[0]


@settings(max_examples=25, deadline=None)
@given(st.floats(min_value=0.03, max_value=0.4))
def test_resampling_keeps_z_of_y(spacing):
    # issue 2: resampling a smooth profile at other point spacings changes z(y) by < 1e-3 mm
    w = standard_profile("S1002")
    r = w.resample(spacing)
    yy = np.linspace(-60.0, 55.0, 400)
    assert np.max(np.abs(r.z_at(yy) - s1002_z(yy))) < 1e-3


def test_outside_the_band_is_an_error():
    p = arc(analytic=True)
    with pytest.raises(ProfileError, match="outside the running band"):
        p.z_at(90.0)


def test_bad_smoothing_value():
    with pytest.raises(ProfileError, match="smoothing"):
        arc(smoothing=-1.0)


def test_curve_values_are_the_public_spline_calls():
    """The direct B-spline evaluation of Profile.curve gives BSpline.__call__'s values, bit for bit."""
    from scipy.interpolate import CubicSpline

    from wrprofile.profile import _evaluate

    rng = np.random.default_rng(7)
    t = np.linspace(-0.6, 0.6, 300)
    p = Profile("noisy", 100 * np.sin(t) + rng.normal(0, 0.003, t.size),
                100 - 100 * np.cos(t) + rng.normal(0, 0.003, t.size), kind="rail")
    sy, sz, _ = p._splines
    total = p.arc_length[-1]
    for s in (0.37 * total, np.array(0.5 * total), np.linspace(0.0, total, 257),
              np.linspace(-1.0, total + 1.0, 24).reshape(4, 6)):
        for nu in (0, 1, 2):
            y, z = p.curve(s, nu)
            assert np.shape(y) == np.shape(s)
            assert np.array_equal(y, sy(s, nu)) and np.array_equal(z, sz(s, nu))
    # other splines (an analytic profile's interpolating cubic) take the public call
    cs = CubicSpline(np.arange(5.0), np.arange(5.0) ** 2)
    assert np.array_equal(_evaluate(cs, np.array([0.5, 2.5]), 1), cs(np.array([0.5, 2.5]), 1))


def test_general_band_product_is_the_dense_product():
    from wrprofile.profile import _GeneralBand

    rng = np.random.default_rng(2)
    m, n = 40, 37
    rows = np.arange(m)[:, None]
    cols = np.clip(np.arange(m)[:, None] - 3 + np.arange(5), 0, n - 1)  # repeated columns at the ends add up
    vals = rng.normal(size=(m, 5))
    dense = np.zeros((m, n))
    np.add.at(dense, (np.broadcast_to(rows, cols.shape), cols), vals)
    x = rng.normal(size=n)
    np.testing.assert_allclose(_GeneralBand(m, n, rows, cols, vals) @ x, dense @ x, rtol=1e-13, atol=1e-13)
