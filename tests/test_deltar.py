"""DeltaRFunction: piecewise-linear Δr with explicit jumps."""

import numpy as np
import pytest

from wrprofile.deltar import DeltaRFunction
from wrprofile.errors import ConicityError


def test_jump_is_kept_exactly():
    f = DeltaRFunction([0.0, 1.0, 2.0], [0.0, 1.0, 2.0], jump_y=[1.5], jump_before=[1.5], jump_after=[3.0])
    assert f(1.5 - 1e-12) == pytest.approx(1.5)
    assert f(1.5) == pytest.approx(3.0)
    assert f(1.75) == pytest.approx(2.5)
    # S is exact for the piecewise-linear function: 0.5 + (1 + 1.5)/2 * 0.5 + (3 + 2)/2 * 0.5
    assert f.integral(2.0) == pytest.approx(0.5 + 0.625 + 1.25)
    assert np.isnan(f(2.5))


def test_two_jumps_in_one_cell():
    f = DeltaRFunction([0.0, 1.0, 2.0], [0.0, 1.0, 4.0], jump_y=[1.2, 1.6], jump_before=[1.2, 2.0],
                       jump_after=[1.8, 3.5])
    assert f(1.4) == pytest.approx(1.9)
    assert f(1.8) == pytest.approx(3.75)


@pytest.mark.parametrize("kw, match", [
    (dict(y=[0, 1, 1], delta_r=[0, 1, 2]), "strictly increasing"),
    (dict(y=[0, 1, 2], delta_r=[0, np.nan, 2]), "not finite"),
    (dict(y=[0, 1], delta_r=[0, 1]), "at least 3"),
    (dict(y=[0, 1, 2], delta_r=[0, 1, 2], jump_y=[1.0], jump_before=[1], jump_after=[2]), "inside"),
    (dict(y=[0, 1, 2], delta_r=[0, 1, 2], jump_y=[1.5, 1.5], jump_before=[1, 1], jump_after=[2, 2]), "same position"),
])
def test_bad_tables(kw, match):
    with pytest.raises(ConicityError, match=match):
        DeltaRFunction(**kw)
