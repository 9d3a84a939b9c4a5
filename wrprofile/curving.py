"""Curving in pure rolling and Klingel's kinematic oscillation (``docs/methods.md`` §3.1, §3.6, §4).

Curving (``docs/methods.md`` §4)
---------------------------
Pure rolling of a free wheelset in a curve of radius ``R`` needs
``r_out / r_in = (R + e0)/(R − e0)``; with ``r_out + r_in = 2 r0`` this is
``Δr_req = 2 r0 e0 / R`` (:func:`required_rolling_radius_difference`).  With a constant
conicity ``λ`` (``Δr = 2 λ y``) the wheelset settles at ``y_R = r0 e0 / (λ R)``
(:func:`lateral_shift_linear`, radial steering).  On a real pair the equation
``Δr(y_R) = Δr_req`` is solved on the computed Δr function with its jumps
(:func:`pure_rolling_shift`): the smallest ``y`` that reaches ``Δr_req``, possibly by a
jump, and whether that lies on the tread or needs flange contact.  The smallest radius
negotiable in pure rolling before flange contact is ``R_min = 2 r0 e0 / Δr(y_flange⁻)``
with ``y_flange`` the shift at which flange contact starts (contact angle above 45° by
default) and ``Δr(y_flange⁻)`` the largest Δr reached before it
(:func:`min_radius_pure_rolling`).

Sign convention (``docs/methods.md`` §1.2): ``y`` positive towards the right rail,
``Δr = r_right − r_left``.  In a curve whose outer rail is the right one the wheelset moves
to ``y > 0`` and needs ``Δr = +Δr_req``; with the left rail outside, ``y < 0`` and
``Δr = −Δr_req``.

Klingel (``docs/methods.md`` §3.1, §3.6)
-----------------------------------
``L = 2π √(e0 r0 / tan γe)`` (:func:`klingel_wavelength`), ``f = v / L``
(:func:`klingel_frequency`); for a conicity function ``tan γe(ŷ)`` per amplitude.

Units: lengths in mm (also ``R`` and ``L``), speed in mm/s, frequency in Hz; every
argument carries its unit in its name (``curve_radius_mm``, ``r0_mm``, ``speed_mm_s``,
``flange_threshold_rad``); the old names (``curve_radius=``...) are refused, naming the new one.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Literal

import numpy as np

from wrprofile._display import Display
from wrprofile.contact import FLANGE_ANGLE_THRESHOLD, flange_contact_start
from wrprofile.deltar import DeltaRFunction
from wrprofile.errors import ConicityError, OutsideValidityWarning, SetupError
from wrprofile._arrays import readonly as _ro
from wrprofile._units import renamed

__all__ = [
    "OuterRail",
    "OUTER_RAILS",
    "CURVING_STATUSES",
    "DEFAULT_FLANGE_THRESHOLD",
    "MM_PER_S_PER_KMH",
    "required_rolling_radius_difference",
    "lateral_shift_linear",
    "delta_r_before_flange",
    "min_radius_pure_rolling",
    "CurvingResult",
    "pure_rolling_shift",
    "flange_contact_start",
    "curving_from_table",
    "klingel_wavelength",
    "klingel_frequency",
    "KlingelResult",
    "klingel",
]

OuterRail = Literal["right", "left"]
#: Which rail is on the outside of the curve (source of truth for ``outer_rail=``).
OUTER_RAILS: tuple[str, ...] = ("right", "left")
#: Values of :attr:`CurvingResult.status`: ``"tread"`` -- pure rolling reached before
#: flange contact; ``"flange"`` -- it needs flange contact (reached at or beyond
#: ``y_flange``, or not reached before the flange within the table); ``"not_reached"``
#: -- not reached within the table and no flange contact in it; ``"unknown"`` -- reached,
#: but where flange contact starts is not known.
CURVING_STATUSES: tuple[str, ...] = ("tread", "flange", "not_reached", "unknown")
#: Contact angle above which flange contact starts (``docs/methods.md`` §4 default) [rad].
DEFAULT_FLANGE_THRESHOLD = FLANGE_ANGLE_THRESHOLD  # 45°, one definition (wrprofile.contact)
#: 1 km/h in mm/s.
MM_PER_S_PER_KMH = 1e6 / 3600.0


def _positive(name: str, value, unit: str, fix: str) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if not np.all(np.isfinite(arr) & (arr > 0)):
        bad = arr[~(np.isfinite(arr) & (arr > 0))].ravel()[0] if arr.ndim else float(arr)
        raise SetupError(f"{name} = {bad} {unit}: it must be a positive finite number ({fix})")
    return arr


def _check_outer(outer_rail: str) -> None:
    if outer_rail not in OUTER_RAILS:
        raise SetupError(f"unknown outer rail {outer_rail!r}; valid: {', '.join(OUTER_RAILS)}")


#: Curve radii below this are taken for a unit slip (metres given where mm are expected) [mm].
MIN_PLAUSIBLE_RADIUS = 10_000.0


def _check_radius(R, e0) -> None:
    """A curve radius must exceed ``e0`` by far; below 10 m it is almost surely metres for mm."""
    R = np.asarray(R, dtype=float)
    e0 = np.asarray(e0, dtype=float)
    if np.any(R <= 10 * e0) or np.any(R < MIN_PLAUSIBLE_RADIUS):
        bad = float(np.min(R))
        raise SetupError(
            f"curve radius {bad:g} mm ({bad / 1000:g} m) is not a plausible track curve (the formulas of methods.md "
            f"§4 need R >> e0 = {float(np.max(e0)):g} mm; railway curves are 50 m and more): radii are in mm here "
            "(500 m = 500000), or use --curve-radius-m"
        )


@renamed(r0="r0_mm [mm]", e0="e0_mm [mm]", curve_radius="curve_radius_mm [mm]")
def required_rolling_radius_difference(r0_mm, e0_mm, curve_radius_mm) -> np.ndarray:
    """Rolling-radius difference for pure rolling in a curve, ``Δr_req = 2 r0 e0 / R`` [mm] (``docs/methods.md`` §4).

    Parameters
    ----------
    r0_mm : array_like
        Nominal rolling radius [mm].
    e0_mm : array_like
        Half the lateral distance between the nominal contact points [mm] (750).
    curve_radius_mm : array_like
        Curve radius ``R`` [mm].

    Raises
    ------
    SetupError
        A non-positive radius or distance.
    """
    r0_mm = _positive("r0", r0_mm, "mm", "nominal rolling radius, e.g. 460")
    e0_mm = _positive("e0", e0_mm, "mm", "half distance of the contact points, e.g. 750")
    R = _positive("curve radius", curve_radius_mm, "mm", "a curve of 500 m is 500000 mm")
    _check_radius(R, e0_mm)
    return 2.0 * r0_mm * e0_mm / R


@renamed(r0="r0_mm [mm]", e0="e0_mm [mm]", curve_radius="curve_radius_mm [mm]")
def lateral_shift_linear(conicity, r0_mm, e0_mm, curve_radius_mm) -> np.ndarray:
    """Pure-rolling shift for a constant conicity, ``y_R = r0 e0 / (λ R)`` [mm] (``docs/methods.md`` §4).

    Parameters
    ----------
    conicity : array_like
        Conicity ``λ`` (``Δr = 2 λ y``) [-]; positive.
    r0_mm, e0_mm, curve_radius_mm : array_like
        [mm], see :func:`required_rolling_radius_difference`.

    Raises
    ------
    ConicityError
        A non-positive conicity.
    SetupError
        A non-positive radius or distance.

    Examples
    --------
    ``docs/methods.md`` §4: ``r0 = 0.5 m``, ``λ = 0.05``, ``e0 = 0.75 m``, ``R = 500 m``:

    >>> float(lateral_shift_linear(0.05, 500.0, 750.0, 500000.0))
    15.0
    """
    lam = np.asarray(conicity, dtype=float)
    if not np.all(np.isfinite(lam) & (lam > 0)):
        raise ConicityError(f"conicity {conicity}: it must be positive and finite for the linear curving formula")
    return required_rolling_radius_difference(r0_mm, e0_mm, curve_radius_mm) / (2.0 * lam)


def _oriented(delta_r: DeltaRFunction, outer_rail: str):
    """Vertices ``(x, left, right)`` of ``s · Δr(s · y)`` with ``s = +1`` (right) or ``−1`` (left)."""
    x, left, right = delta_r.breakpoints()
    if outer_rail == "right":
        return x, left, right
    return -x[::-1], -right[::-1], -left[::-1]


def _first_reaching(x, left, right, target: float) -> tuple[float, bool]:
    """Smallest ``x`` at which the piecewise-linear function reaches ``target``; (NaN, False) if never.

    Returns the position and whether it is reached by a jump (the value steps over ``target``).
    """
    x0, x1 = x[:-1], x[1:]
    v0, v1 = right[:-1], left[1:]
    seg = x1 > x0
    start = seg & (v0 >= target)
    cross = seg & (v0 < target) & (v1 >= target)
    hit = start | cross
    if not hit.any():
        return math.nan, False
    k = int(np.flatnonzero(hit)[0])
    if start[k]:
        # reached at the start of the segment: by a jump there (left < target <= right) or at the table start
        return float(x[k]), bool(left[k] < target)
    t = (target - v0[k]) / (v1[k] - v0[k])
    return float(x0[k] + t * (x1[k] - x0[k])), False


@renamed(flange_contact_y="flange_contact_y_mm [mm]")
def delta_r_before_flange(delta_r: DeltaRFunction, flange_contact_y_mm: float, *, outer_rail: OuterRail = "right") -> float:
    """Largest rolling-radius difference reached before flange contact starts [mm].

    For the right outer rail: ``max Δr(y)`` over the table up to ``y_flange`` (its left
    limit there, i.e. before a jump onto the flange); for the left outer rail the same for
    ``−Δr`` from ``y_flange`` upwards.

    Parameters
    ----------
    delta_r : DeltaRFunction
        Δr(y) with its jumps [mm].
    flange_contact_y_mm : float
        Shift at which the outer wheel's flange contact starts [mm] (NaN if never).
    outer_rail : {"right", "left"}

    Returns
    -------
    float
        [mm]; NaN if ``flange_contact_y`` is NaN or outside the table.
    """
    _check_outer(outer_rail)
    yf = float(flange_contact_y_mm)
    if not math.isfinite(yf):
        return math.nan
    x, left, right = _oriented(delta_r, outer_rail)
    yf = yf if outer_rail == "right" else -yf
    if yf <= x[0] or yf > x[-1]:
        return math.nan
    before = x < yf
    values = np.concatenate((left[before], right[before]))
    # left limit of the function at yf
    k = int(np.searchsorted(x, yf, side="left")) - 1
    k = max(k, 0)
    v0, v1 = right[k], left[k + 1]
    t = (yf - x[k]) / (x[k + 1] - x[k]) if x[k + 1] > x[k] else 1.0
    at = v0 + t * (v1 - v0)
    return float(max(values.max(), at))


@renamed(r0="r0_mm [mm]", e0="e0_mm [mm]", flange_contact_y="flange_contact_y_mm [mm]")
def min_radius_pure_rolling(delta_r: DeltaRFunction, r0_mm, e0_mm, flange_contact_y_mm: float, *,
                            outer_rail: OuterRail = "right") -> float:
    """Smallest curve radius negotiable in pure rolling before flange contact [mm] (``docs/methods.md`` §4).

    ``R_min = 2 r0 e0 / Δr(y_flange⁻)`` with ``Δr(y_flange⁻)`` from :func:`delta_r_before_flange`.

    Parameters
    ----------
    delta_r : DeltaRFunction
        Δr(y) [mm].
    r0_mm, e0_mm : float
        Nominal rolling radius and half distance of the contact points [mm].
    flange_contact_y_mm : float
        Shift at which flange contact of the outer wheel starts [mm].
    outer_rail : {"right", "left"}

    Returns
    -------
    float
        [mm]; ``inf`` if no positive Δr is available before the flange; NaN if flange
        contact does not start within the table.
    """
    r0_mm = float(_positive("r0", r0_mm, "mm", "nominal rolling radius, e.g. 460"))
    e0_mm = float(_positive("e0", e0_mm, "mm", "half distance of the contact points, e.g. 750"))
    d = delta_r_before_flange(delta_r, flange_contact_y_mm, outer_rail=outer_rail)
    if math.isnan(d):
        return math.nan
    if d <= 0:
        return math.inf
    return 2.0 * r0_mm * e0_mm / d


@dataclass(frozen=True, eq=False)
class CurvingResult(Display):
    """Pure rolling of a wheelset in curves (one entry per curve radius).

    Attributes
    ----------
    curve_radius : ndarray
        ``R`` [mm].
    delta_r_required : ndarray
        ``Δr_req = 2 r0 e0 / R`` [mm] (magnitude).
    lateral_shift : ndarray
        Smallest shift (towards the outer rail) at which ``|Δr|`` reaches ``Δr_req`` [mm];
        NaN where not reached within the table.
    reached_by_jump : ndarray of bool
        The shift is a contact jump at which Δr steps over ``Δr_req``.
    status : ndarray of str
        See :data:`CURVING_STATUSES`.
    needs_flange : ndarray of bool
        ``status == "flange"``.
    flange_contact_y : float
        Shift at which flange contact of the outer wheel starts [mm] (NaN if unknown).
    delta_r_before_flange : float
        Largest ``|Δr|`` before flange contact [mm].
    min_radius_pure_rolling : float
        ``R_min = 2 r0 e0 / Δr(y_flange⁻)`` [mm].
    r0, e0 : float
        [mm]
    outer_rail : str
    """

    __repr__ = Display.__repr__  # short, whatever the array sizes (wrprofile._display)

    curve_radius: np.ndarray
    delta_r_required: np.ndarray
    lateral_shift: np.ndarray
    reached_by_jump: np.ndarray
    status: np.ndarray
    needs_flange: np.ndarray
    flange_contact_y: float
    delta_r_before_flange: float
    min_radius_pure_rolling: float
    r0: float
    e0: float
    outer_rail: str

    def __post_init__(self):
        for name in ("curve_radius", "delta_r_required", "lateral_shift"):
            object.__setattr__(self, name, _ro(getattr(self, name)))
        for name in ("reached_by_jump", "needs_flange"):
            object.__setattr__(self, name, _ro(getattr(self, name), bool))
        object.__setattr__(self, "status", _ro(self.status, object))

    def to_dataframe(self):
        """One row per curve radius, unit-suffixed columns."""
        import pandas as pd

        n = np.atleast_1d(self.curve_radius).size
        return pd.DataFrame({
            "curve_radius_mm": np.atleast_1d(self.curve_radius),
            "delta_r_required_mm": np.atleast_1d(self.delta_r_required),
            "lateral_shift_mm": np.atleast_1d(self.lateral_shift),
            "reached_by_jump": np.atleast_1d(self.reached_by_jump),
            "status": np.atleast_1d(self.status),
            "needs_flange": np.atleast_1d(self.needs_flange),
            "flange_contact_y_mm": np.full(n, self.flange_contact_y),
            "min_radius_pure_rolling_mm": np.full(n, self.min_radius_pure_rolling),
        })


@renamed(r0="r0_mm [mm]", e0="e0_mm [mm]", curve_radius="curve_radius_mm [mm]",
         flange_contact_y="flange_contact_y_mm [mm]")
def pure_rolling_shift(
    delta_r: DeltaRFunction,
    r0_mm: float,
    e0_mm: float,
    curve_radius_mm,
    *,
    outer_rail: OuterRail = "right",
    flange_contact_y_mm: float = math.nan,
) -> CurvingResult:
    """Solve ``Δr(y_R) = Δr_req`` on a Δr function with jumps (``docs/methods.md`` §4, nonlinear form).

    The shift reported is the smallest ``y`` of the table (for the right outer rail; the
    largest for the left one, i.e. the first one met coming from the other side) at which
    ``Δr`` reaches ``+Δr_req`` (``−Δr_req``), exactly on the piecewise-linear function; if
    it is reached by a contact jump, the jump position.  With ``flange_contact_y`` the
    result also says whether that is on the tread or needs flange contact.

    Parameters
    ----------
    delta_r : DeltaRFunction
        Δr(y) = r_right − r_left with explicit jumps [mm].
    r0_mm, e0_mm : float
        Nominal rolling radius and half distance of the contact points [mm].
    curve_radius_mm : float or array_like
        Curve radii [mm].
    outer_rail : {"right", "left"}
        The rail on the outside of the curve.
    flange_contact_y_mm : float, optional
        Shift at which the outer wheel's flange contact starts [mm]
        (``ContactTable.flange_contact_y``).

    Returns
    -------
    CurvingResult

    Raises
    ------
    SetupError
        Non-positive ``r0``, ``e0`` or radius; unknown ``outer_rail``.
    """
    _check_outer(outer_rail)
    if not isinstance(delta_r, DeltaRFunction):
        raise SetupError(f"delta_r must be a wrprofile.deltar.DeltaRFunction, got {type(delta_r).__name__}")
    R = np.atleast_1d(np.asarray(curve_radius_mm, dtype=float))
    req = np.atleast_1d(required_rolling_radius_difference(r0_mm, e0_mm, R))
    x, left, right = _oriented(delta_r, outer_rail)
    sign = 1.0 if outer_rail == "right" else -1.0
    yf = float(flange_contact_y_mm)
    yf_o = sign * yf if math.isfinite(yf) else math.nan
    shifts = np.full(R.shape, np.nan)
    jumps = np.zeros(R.shape, dtype=bool)
    status = np.empty(R.shape, dtype=object)
    for i, target in enumerate(req):
        yo, by_jump = _first_reaching(x, left, right, float(target))
        shifts[i] = sign * yo if math.isfinite(yo) else math.nan
        jumps[i] = by_jump
        if math.isfinite(yo):
            status[i] = "unknown" if math.isnan(yf_o) else ("flange" if yo >= yf_o else "tread")
        else:
            status[i] = "flange" if (math.isfinite(yf_o) and x[0] < yf_o <= x[-1]) else "not_reached"
    d_before = delta_r_before_flange(delta_r, yf, outer_rail=outer_rail)
    r_min = min_radius_pure_rolling(delta_r, r0_mm, e0_mm, yf, outer_rail=outer_rail)
    scalar = np.ndim(curve_radius_mm) == 0
    pick = (lambda a: a[0]) if scalar else (lambda a: a)
    return CurvingResult(
        curve_radius=pick(R), delta_r_required=pick(req), lateral_shift=pick(shifts), reached_by_jump=pick(jumps),
        status=pick(status), needs_flange=pick(status == "flange"), flange_contact_y=yf,
        delta_r_before_flange=d_before, min_radius_pure_rolling=r_min, r0=float(r0_mm), e0=float(e0_mm),
        outer_rail=outer_rail,
    )


@renamed(curve_radius="curve_radius_mm [mm] (500 m = 500000)", flange_threshold="flange_threshold_rad [rad]")
def curving_from_table(table, curve_radius_mm, *, outer_rail: OuterRail = "right",
                       flange_threshold_rad: float = DEFAULT_FLANGE_THRESHOLD) -> CurvingResult:
    """:func:`pure_rolling_shift` on a contact table: its Δr function, flange start and setup.

    ``r0`` is the mean of the two nominal rolling radii of the setup, ``e0`` the setup's
    half distance between the taping lines, ``y_flange`` from :func:`flange_contact_start`.

    Parameters
    ----------
    table : wrprofile.contact.ContactTable
    curve_radius_mm : float or array_like
        Curve radii [mm].
    outer_rail : {"right", "left"}
    flange_threshold_rad : float
        Contact angle at which flange contact starts [rad] (default 45°).

    Returns
    -------
    CurvingResult
    """
    _check_outer(outer_rail)
    setup = getattr(table, "setup", None)
    if setup is None:
        raise SetupError("the contact table carries no setup: r0 and e0 are unknown; use pure_rolling_shift()")
    r0 = 0.5 * (float(setup.r0_left) + float(setup.r0_right))
    yf = flange_contact_start(table, outer_rail, flange_threshold_rad)
    return pure_rolling_shift(table.delta_r_function(), r0, float(setup.e0), curve_radius_mm,
                              outer_rail=outer_rail, flange_contact_y_mm=yf)


# ----------------------------------------------------------------------------- Klingel
@renamed(r0="r0_mm [mm]", e0="e0_mm [mm]")
def klingel_wavelength(conicity, r0_mm, e0_mm) -> np.ndarray:
    """Klingel wavelength ``L = 2π √(e0 r0 / λ)`` [mm] (``docs/methods.md`` §3.1, §3.6).

    Parameters
    ----------
    conicity : array_like
        Conicity ``λ`` or equivalent conicity ``tan γe(ŷ)`` per amplitude [-].
    r0_mm, e0_mm : float
        Nominal rolling radius and half distance of the contact points [mm].

    Returns
    -------
    ndarray
        [mm]; NaN (with an :class:`~wrprofile.errors.OutsideValidityWarning`) where the
        conicity is not positive (no kinematic oscillation), NaN for NaN.

    Raises
    ------
    SetupError
        Non-positive ``r0`` or ``e0``.

    Examples
    --------
    ``docs/methods.md`` §7: ``e0 = 0.75 m``, ``r0 = 0.5 m``, ``λ = 1/20``:

    >>> round(float(klingel_wavelength(0.05, 500.0, 750.0)) / 1000, 1)
    17.2
    """
    r0_mm = _positive("r0", r0_mm, "mm", "nominal rolling radius, e.g. 460")
    e0_mm = _positive("e0", e0_mm, "mm", "half distance of the contact points, e.g. 750")
    lam = np.asarray(conicity, dtype=float)
    bad = np.isfinite(lam) & (lam <= 0)
    if np.any(bad):
        warnings.warn(
            f"{int(np.count_nonzero(bad))} conicity value(s) ≤ 0: no kinematic oscillation, wavelength NaN there",
            OutsideValidityWarning, stacklevel=2,
        )
    with np.errstate(invalid="ignore", divide="ignore"):
        return np.where(lam > 0, 2.0 * math.pi * np.sqrt(e0_mm * r0_mm / np.where(lam > 0, lam, 1.0)), np.nan)


@renamed(wavelength="wavelength_mm [mm]", speed="speed_mm_s [mm/s]")
def klingel_frequency(wavelength_mm, speed_mm_s) -> np.ndarray:
    """Frequency of the kinematic oscillation ``f = v / L`` [Hz] (``docs/methods.md`` §3.6).

    Parameters
    ----------
    wavelength_mm : array_like
        ``L`` [mm].
    speed_mm_s : array_like
        Running speed ``v`` [mm/s] (km/h × :data:`MM_PER_S_PER_KMH`).

    Raises
    ------
    SetupError
        A negative or non-finite speed.
    """
    v = np.asarray(speed_mm_s, dtype=float)
    if not np.all(np.isfinite(v) & (v >= 0)):
        raise SetupError(f"speed {speed_mm_s} mm/s: it must be a finite number ≥ 0")
    with np.errstate(invalid="ignore", divide="ignore"):
        return v / np.asarray(wavelength_mm, dtype=float)


@dataclass(frozen=True, eq=False)
class KlingelResult(Display):
    """Klingel wavelength (and frequency) per conicity value.

    Attributes
    ----------
    conicity : ndarray
        ``λ`` or ``tan γe(ŷ)`` [-].
    wavelength : ndarray
        [mm]
    frequency : ndarray
        [Hz]; NaN without a speed.
    speed : float
        [mm/s]; NaN if not given.
    amplitude : ndarray or None
        ``ŷ`` of each conicity value [mm], when given.
    r0, e0 : float
        [mm]
    """

    __repr__ = Display.__repr__  # short, whatever the array sizes (wrprofile._display)

    conicity: np.ndarray
    wavelength: np.ndarray
    frequency: np.ndarray
    speed: float
    amplitude: np.ndarray | None
    r0: float
    e0: float

    def __post_init__(self):
        for name in ("conicity", "wavelength", "frequency"):
            object.__setattr__(self, name, _ro(getattr(self, name)))
        if self.amplitude is not None:
            object.__setattr__(self, "amplitude", _ro(self.amplitude))

    def to_dataframe(self):
        """Unit-suffixed columns (``amplitude_mm``, ``conicity``, ``wavelength_mm``, ``frequency_hz``)."""
        import pandas as pd

        data = {}
        if self.amplitude is not None:
            data["amplitude_mm"] = np.atleast_1d(self.amplitude)
        data["conicity"] = np.atleast_1d(self.conicity)
        data["wavelength_mm"] = np.atleast_1d(self.wavelength)
        data["frequency_hz"] = np.atleast_1d(self.frequency)
        return pd.DataFrame(data)


@renamed(r0="r0_mm [mm]", e0="e0_mm [mm]", speed="speed_mm_s [mm/s]", amplitude="amplitude_mm [mm]")
def klingel(conicity, r0_mm, e0_mm, *, speed_mm_s: float | None = None, amplitude_mm=None) -> KlingelResult:
    """Klingel wavelength and frequency for a conicity or a conicity function (``docs/methods.md`` §3.1, §3.6).

    Parameters
    ----------
    conicity : array_like
        ``λ`` or ``tan γe(ŷ)`` [-].
    r0_mm, e0_mm : float
        [mm]
    speed_mm_s : float, optional
        [mm/s]
    amplitude_mm : array_like, optional
        Amplitudes ``ŷ`` belonging to ``conicity`` [mm] (same shape).

    Returns
    -------
    KlingelResult

    Raises
    ------
    ConicityError
        ``amplitude`` and ``conicity`` of different shapes.
    """
    lam = np.asarray(conicity, dtype=float)
    amp = None
    if amplitude_mm is not None:
        amp = np.asarray(amplitude_mm, dtype=float)
        if amp.shape != lam.shape:
            raise ConicityError(f"{amp.size} amplitudes for {lam.size} conicity values: give one amplitude per value")
    L = klingel_wavelength(lam, r0_mm, e0_mm)
    if speed_mm_s is None:
        f = np.full(L.shape, np.nan)
        v = math.nan
    else:
        f = klingel_frequency(L, speed_mm_s)
        v = float(speed_mm_s)
    return KlingelResult(conicity=lam, wavelength=L, frequency=f, speed=v, amplitude=amp, r0=float(r0_mm), e0=float(e0_mm))
