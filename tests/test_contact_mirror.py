"""Mirror exactness, jump limits and penetration of the contact engine (issue 9).

* For a mirror-symmetric setup and any shift grid symmetric about zero, every column is
  exactly (anti)symmetric and the jump list is mirror-symmetric; each jump's Δr before and
  after are the limits of the sampled Δr on either side of it (property test).
* No reported state lets a wheel penetrate its rail anywhere on the profiles
  (``ContactTable.penetration``), on the measured pairs of ``../shared/data/contact``.
"""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import HealthCheck, Phase, example, given, settings
from hypothesis import strategies as st

from wrprofile.assembly import Setup
from wrprofile.contact import CONFORMAL_WIDTH, JUMP_RESOLUTION, contact_table, shift_grid
from wrprofile.curving import curving_from_table
from wrprofile.io import read_profile
from wrprofile.standards import standard_profile

#: columns that change sign under the mirror (the others keep their value, sides swapped)
ANTISYMMETRIC = {"y", "delta_r", "roll", "delta_tan_gamma"}
#: the tolerance of "no penetration" [mm]: 0.2 µm (the issue's missed contacts were 0.7-1.7 µm)
PENETRATION_TOL = 2e-4
#: the tolerance of "both wheels touch" [mm]: 2e-6 mm (the lowest of the sampled points refined by
#: a parabola reads up to 6e-7 mm above the rail on the measured pairs; the unconverged roll it
#: guards against left a wheel 0.053 mm clear)
LIFT_TOL = 2e-6


def assert_mirror_exact(table):
    n = table.y.size
    for name in table.columns:
        v = getattr(table, name)
        if name.endswith("_left") or name.endswith("_right"):
            base, side = name.rsplit("_", 1)
            other = getattr(table, f"{base}_{'right' if side == 'left' else 'left'}")
            expect = -other[::-1] if base == "track_contact_y" else other[::-1]
        else:
            expect = -v[::-1] if name in ANTISYMMETRIC else v[::-1]
        if name == "y":  # the shifts as given (np.linspace is symmetric to rounding only)
            np.testing.assert_allclose(v, expect, rtol=0, atol=1e-10)
            continue
        np.testing.assert_array_equal(np.nan_to_num(v, nan=1e300), np.nan_to_num(expect, nan=1e300), err_msg=name)
    jumps = sorted(table.jumps, key=lambda j: j.y)
    assert len(jumps) == len({(round(j.y, 9), j.side) for j in jumps})
    for j, m in zip(jumps, reversed(jumps)):
        assert j.y == pytest.approx(-m.y, abs=1e-9)
        assert {j.side, m.side} == {"left", "right"} or j.y == 0.0
        assert j.delta_r_before == pytest.approx(-m.delta_r_after, abs=1e-9)
        assert j.wheel_y_before == pytest.approx(m.wheel_y_after, abs=1e-9)
    assert n == table.delta_r.size


def assert_jump_limits(table, setup, roll=True):
    """Δr sampled just below and above each jump equals its before/after values.

    Exactly (1e-6 mm) for jumps solved as the crossing of two branches (``bracket == 0``).
    Jumps located by subdivision lie in near-conformal flange-root bands, where the contact
    point sweeps millimetres within micrometres of shift and the state at one shift is not
    unique to better than the solver tolerance: there the values must lie within the range
    of Δr sampled across ±1e-4 mm (no assignment to a jump elsewhere).
    """
    for j in table.jumps:
        if j.bracket == 0:
            # 1e-8 mm either side: the crossing is located to its residual (1e-9 mm of gap)
            # over the difference of the branches' slopes, 1.6e-9 mm for a tread-to-tread
            # jump of a measured wheel at 1:20 (a fresh solve 1e-9 mm below it was on the
            # other branch); Δr changes by less than 1e-8 mm across the probe
            y = np.array([j.y - 1e-8, j.y + 1e-8])
            t = contact_table(setup, y, roll=roll, refine_jumps=False)
            assert t.delta_r[0] == pytest.approx(j.delta_r_before, abs=1e-6), j
            assert t.delta_r[1] == pytest.approx(j.delta_r_after, abs=1e-6), j
        else:
            y = j.y + np.linspace(-1e-4, 1e-4, 9)
            t = contact_table(setup, y, roll=roll, refine_jumps=False)
            if t.side("conformal_band", j.side).max() > CONFORMAL_WIDTH:
                continue  # a near-conformal band: the state is not unique there (docs/contact.md, Limits)
            lo, hi = t.delta_r.min() - 1e-3, t.delta_r.max() + 1e-3
            assert lo <= j.delta_r_before <= hi and lo <= j.delta_r_after <= hi, j


@pytest.fixture(scope="module")
def mirrored_measured_wheel(shared_data):
    # a measured right wheel used on both sides (the assembly mirrors it for the left)
    return read_profile(shared_data / "contact" / "Car7216_0001r.whl")


def _symmetric_grid(half):
    half = np.unique(np.round(np.abs(np.asarray(half, dtype=float)), 6))
    half = half[half > 0]
    return np.concatenate((-half[::-1], [0.0], half))


setups = st.fixed_dictionaries({
    "inclination": st.sampled_from(["1:20", "1:25", "1:30", "1:40", "none"]),
    "gauge": st.floats(1432.0, 1440.0),
    "flange_back": st.floats(1355.0, 1365.0),
    "wheel": st.sampled_from(["S1002", "measured"]),
    "half": st.lists(st.floats(0.05, 7.5), min_size=3, max_size=10),
    "roll": st.booleans(),
})


def _check_setup(params, measured, limits: bool = True):
    wheel = standard_profile("S1002") if params["wheel"] == "S1002" else measured
    setup = Setup.from_profiles(wheel, standard_profile("60E1"), inclination=params["inclination"],
                                gauge=params["gauge"], flange_back=params["flange_back"])
    y = _symmetric_grid(params["half"])
    table = contact_table(setup, y, roll=params["roll"])
    assert_mirror_exact(table)
    # a valid state on every row: both wheels on their rails, neither inside
    assert table.lift().max() <= LIFT_TOL, (table.y[np.argmax(table.lift())], table.lift().max())
    assert table.penetration().max() <= PENETRATION_TOL, (table.y[np.argmax(table.penetration())],
                                                          table.penetration().max())
    if limits:
        assert_jump_limits(table, setup, params["roll"])


NO_SHRINK = [Phase.explicit, Phase.reuse, Phase.generate]  # a failing setup is reported as drawn (shrinking is slow)


@settings(max_examples=6, deadline=None, phases=NO_SHRINK, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(setups)
# a tread-to-tread jump of the measured wheel at 1:20 located 1.6e-9 mm above the true switch
# (a random draw that failed the jump limits when they were probed 1e-9 mm from the jump)
@example(params={"roll": True, "wheel": "measured", "gauge": 1435.307329311966, "flange_back": 1355.6132326208665,
                 "inclination": "1:20", "half": [2.75, 7.176707727531693, 0.3333333333333333, 1.5, 6.834420443638893,
                                                 4.911631036864628, 1.4705594652015994, 6.963889927618277,
                                                 3.550769302956697, 2.00001]})
def test_mirror_exact_property(mirrored_measured_wheel, params):
    _check_setup(params, mirrored_measured_wheel)


@pytest.mark.slow
@settings(max_examples=200, deadline=None, phases=NO_SHRINK,
          suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(setups)
def test_mirror_exact_property_200_setups(mirrored_measured_wheel, params):
    # the mirror only (the jump limits, a few solves per jump, are checked on the default examples)
    _check_setup(params, mirrored_measured_wheel, limits=False)


def test_grids_from_any_function_are_mirror_exact():
    setup = Setup.default()
    for y in (shift_grid(-10, 10, 0.1), np.arange(-100, 101) * 0.1, np.linspace(-9.95, 9.95, 200)):
        assert_mirror_exact(contact_table(setup, y))


def test_issue_1_20_case_is_mirror_equal():
    """``wrprofile conicity --inclination 1:20``: identical jump positions and summaries both sides."""
    setup = Setup.default(inclination="1:20")
    table = contact_table(setup, shift_grid(-10, 10, 0.1))
    assert_mirror_exact(table)
    assert_jump_limits(table, setup)
    right = curving_from_table(table, 500e3, outer_rail="right")
    left = curving_from_table(table, 500e3, outer_rail="left")
    assert right.delta_r_before_flange == pytest.approx(left.delta_r_before_flange, abs=1e-9)
    assert right.min_radius_pure_rolling == pytest.approx(left.min_radius_pure_rolling, rel=1e-9)
    assert right.flange_contact_y == pytest.approx(-left.flange_contact_y, abs=1e-9)


def test_asymmetric_setup_is_solved_on_the_whole_grid():
    """Unequal wheels: no mirror shortcut (the rows at -y differ from the mirrored +y)."""
    a = standard_profile("S1002")
    b = a.with_points(a.y, a.z + 0.3 * np.exp(-((a.y + 5.0) / 12.0) ** 2), "hollow wear")
    setup = Setup.from_profiles(a, standard_profile("60E1"), wheel_right=b)
    t = contact_table(setup, shift_grid(-3, 3, 0.5))
    assert np.max(np.abs(t.delta_r + t.delta_r[::-1])) > 1e-3


# ---------------------------------------------------------------------- penetration
WHEELS = ("Car7216_0001r.whl", "avg_wheel.whl", "left-wheel-v1-pre-dry.whl")
RAILS = ("avg_HR.BAN", "60E1", "MBench_UIC60_v3.prr")


def _pair(shared_data, wheel, rail):
    d = shared_data / "contact"
    w = read_profile(d / wheel)
    if rail == "60E1":
        return Setup.from_profiles(w, standard_profile("60E1"))
    r = read_profile(d / rail)
    kw = {"inclination": "inclined"} if rail.startswith("MBench") else {}
    return Setup.from_profiles(w, r, **kw)


def _sweep(setup, step):
    from wrprofile.errors import ShiftRangeError

    for half in (8.0, 6.0, 4.0):
        try:
            return contact_table(setup, shift_grid(-half, half, step))
        except ShiftRangeError:
            continue
    pytest.fail("the pair runs off its profiles even within ±4 mm: the sweep cannot check it")


def assert_no_penetration(table):
    """No penetration beyond PENETRATION_TOL; on rows flagged near-conformal (a wavy band
    within CONFORMAL_GAP of the contact) the lowest point is ambiguous and a point of the
    band may lie up to CONFORMAL_GAP lower than the one reported — the flag says so."""
    from wrprofile.contact import CONFORMAL_GAP

    pen = table.penetration()
    flagged = table.conformal_left | table.conformal_right
    clear = np.where(flagged, 0.0, pen)
    assert clear.max() <= PENETRATION_TOL, (table.y[np.argmax(clear)], clear.max())
    assert pen.max() <= CONFORMAL_GAP, (table.y[np.argmax(pen)], pen.max())
    # and both wheels on their rails: no wheel left standing clear (an unconverged roll)
    lift = table.lift()
    assert lift.max() <= LIFT_TOL, (table.y[np.argmax(lift)], lift.max())


@pytest.mark.parametrize("wheel", WHEELS)
@pytest.mark.parametrize("rail", RAILS)
def test_no_penetration_on_measured_pairs(shared_data, wheel, rail):
    assert_no_penetration(_sweep(_pair(shared_data, wheel, rail), 0.1))


@pytest.mark.slow
@pytest.mark.parametrize("wheel", WHEELS)
@pytest.mark.parametrize("rail", RAILS)
def test_no_penetration_on_measured_pairs_at_0_01_mm(shared_data, wheel, rail):
    assert_no_penetration(_sweep(_pair(shared_data, wheel, rail), 0.01))


def test_both_wheels_touch_on_the_default_pair():
    # S1002 on 60E1 at 1:40 on the CLI's grid: at y = ±6.2 mm the roll iteration used to close
    # on a jump of f (a point followed by polishing that was not the lowest of its basin)
    # and left the right wheel 53 µm above its rail, Δr 0.113 mm off
    for inclination in ("1:40", "1:20"):
        t = contact_table(Setup.default(inclination=inclination), shift_grid(-10, 10, 0.1))
        assert t.lift().max() <= LIFT_TOL, (inclination, t.y[np.argmax(t.lift())], t.lift().max())
        assert t.penetration().max() <= PENETRATION_TOL


def test_lift_detects_a_raised_wheelset():
    t = contact_table(Setup.default(), np.array([-1.0, 0.0, 1.0]))
    assert t.lift().max() < LIFT_TOL
    from dataclasses import replace

    raised = replace(t, z_ws=t.z_ws - 0.01)  # z down: the wheelset 10 µm higher
    assert raised.lift().min() == pytest.approx(0.01, abs=1e-6)
    assert raised.penetration().max() == 0.0


def test_penetration_detects_a_lowered_wheelset():
    t = contact_table(Setup.default(), np.array([-1.0, 0.0, 1.0]))
    assert t.penetration().max() < 1e-8
    from dataclasses import replace

    lowered = replace(t, z_ws=t.z_ws + 0.01)
    assert lowered.penetration().min() == pytest.approx(0.01, abs=1e-6)


def test_conformal_flag_and_band(shared_data):
    # S1002's tread on the R300 crown: a wide but smooth basin, not flagged
    t = contact_table(Setup.default(), shift_grid(-3, 3, 0.5))
    assert not (t.conformal_left | t.conformal_right).any()
    assert (t.conformal_band_right > 1.0).all()  # about 4 mm at 2 µm
    # the worn average wheel has wavy near-conformal bands where its curve follows the noise (GCV:
    # the default noise-level fit is smooth enough to leave none)
    w = read_profile(shared_data / "contact" / "avg_wheel.whl", smoothing="gcv")
    tw = contact_table(Setup.from_profiles(w, standard_profile("60E1")), shift_grid(-4, 4, 0.1))
    flagged = tw.conformal_left | tw.conformal_right
    assert flagged.any()
    from wrprofile.conicity import conicity_function

    res = conicity_function(tw.delta_r_function(), [1.0, 3.0])
    assert res.conformal.shape == (2,) and res.conformal.any()
    assert JUMP_RESOLUTION == 1e-4


def test_secondary_points_do_not_depend_on_the_other_shifts(shared_data):
    # the candidates of a row are those of a full search at its converged roll, whatever
    # other shifts share the solve (the roll iteration followed the candidates of its last
    # full search, and a second point at y = 1.2 mm on the left was found or not by the path)
    setup = _pair(shared_data, "Car7216_0001r.whl", "60E1")
    grid = shift_grid(-10, 10, 0.1)
    every = contact_table(setup, grid, refine_jumps=False)
    idx = np.arange(0, grid.size, 7)
    few = contact_table(setup, grid[idx], refine_jumps=False)
    for side in ("left", "right"):
        assert np.array_equal(every.side("n_contacts", side)[idx], few.side("n_contacts", side)), side
        a, b = every.side("secondary_wheel_contact_y", side)[idx], few.side("secondary_wheel_contact_y", side)
        assert np.array_equal(np.isnan(a), np.isnan(b)), side
        assert np.nanmax(np.abs(a - b)) < 1e-6, side
