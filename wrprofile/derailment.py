"""Flange climbing: Nadal and Weinstock limits, axle checks, Y/Q signal screening (``docs/methods.md`` §6).

* **Nadal** single-wheel limit (Nadal 1896):
  ``(Y/Q)_lim = (tan β − μ) / (1 + μ tan β)`` with ``β`` the flange angle, the
  inclination of the flange contact tangent to the horizontal (the contact angle at the
  flange), and ``μ`` the friction coefficient at the flange (:func:`nadal_limit`).
* **Weinstock** axle-sum limit (Weinstock 1984): ``S_lim = (Y/Q)_Nadal + μ``, compared
  with ``S = |Y_f/Q_f| + |Y_n/Q_n|`` of the flanging and the non-flanging wheel
  (:func:`weinstock_limit`, :func:`check_axle`).
* The flange angle from a wheel profile (:func:`flange_angle_from_profile`, the maximum
  flank angle of ``wrprofile.measures``) or from a contact table (:func:`flange_angle_from_table`,
  the largest contact angle reached).
* The β × μ table of both limits (:func:`limit_table`).
* Where ``β ≤ atan μ`` the Nadal limit is ≤ 0 (``tan(β − atan μ)``): the friction angle
  exceeds the flange angle and the flange cannot hold any lateral force
  (:func:`holds_no_lateral_force`, :data:`NO_LATERAL_HOLD_NOTE`).  The friction
  coefficient must lie in ``0 … 1`` (:data:`MAX_FRICTION`).
* **EN 14363 / UIC 518 screening** of a measured Y/Q signal (:func:`screen_yq`):
  ``D = max`` over the test zone of the 2 m moving mean of ``Y/Q`` over distance (with the
  speed for a time series: ``s = ∫ v dt``), compared with 0.8 (curves ``R ≥ 300 m``).  The
  raw peak, the moving-mean maximum and the duration and distance above a threshold are
  different quantities and are reported separately.

Units: forces in N, angles in rad; the Y/Q screening takes distances in m, times in s and
speeds in km/h or m/s, with the unit in every name (``distance_m``, ``speed_kmh``).

References
----------
.. [1] ``docs/methods.md`` §6 (formulas, worked axle cases, screening).
.. [2] M. J. Nadal, "Théorie de la stabilité des locomotives, part 2: mouvement de lacet",
   Annales des Mines 10 (1896) 232.
.. [3] H. Weinstock, "Wheel climb derailment criteria for evaluation of rail vehicle
   safety", ASME Winter Annual Meeting, paper 84-WA/RT-1, 1984.
.. [4] EN 14363:2016, Railway applications - Testing and simulation for the acceptance of
   running characteristics of railway vehicles; UIC 518:2009 (2 m sliding mean of Y/Q,
   limit 0.8 for R ≥ 300 m as quoted in docs/methods.md §6).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from wrprofile._units import renamed
from wrprofile.errors import SetupError, SignalError
from wrprofile._arrays import readonly as _ro
from wrprofile._display import Display

__all__ = [
    "DEFAULT_WINDOW_M",
    "DEFAULT_YQ_LIMIT",
    "MAX_FRICTION",
    "NO_LATERAL_HOLD_NOTE",
    "nadal_limit",
    "weinstock_limit",
    "holds_no_lateral_force",
    "flange_angle_from_profile",
    "flange_angle_from_table",
    "AxleCheck",
    "check_axle",
    "LimitTable",
    "limit_table",
    "YQScreening",
    "screen_yq",
    "moving_mean",
    "length_above",
]

#: Length of the moving-mean window of the Y/Q screening (EN 14363 / UIC 518) [m].
DEFAULT_WINDOW_M = 2.0
#: Limit of the 2 m moving mean of Y/Q for curves with R ≥ 300 m (docs/methods.md §6) [-].
DEFAULT_YQ_LIMIT = 0.8
#: Largest accepted friction coefficient at the flange [-] (wheel/rail steel: 0.1-0.5; a value
#: above 1 is almost surely a typing error, e.g. a percentage).
MAX_FRICTION = 1.0
#: The remark attached to a Nadal limit ≤ 0 (``β ≤ atan μ``).
NO_LATERAL_HOLD_NOTE = "β ≤ atan μ: the flange cannot hold any lateral force (Nadal limit ≤ 0)"


def _check_angle_friction(flange_angle, friction) -> tuple[np.ndarray, np.ndarray]:
    beta = np.asarray(flange_angle, dtype=float)
    mu = np.asarray(friction, dtype=float)
    if not np.all(np.isfinite(beta) & (beta > 0) & (beta < 0.5 * math.pi)):
        bad = beta[~(np.isfinite(beta) & (beta > 0) & (beta < 0.5 * math.pi))].ravel()[0] if beta.ndim else float(beta)
        raise SetupError(
            f"flange angle {bad} rad ({math.degrees(bad):.3g}°): it must lie strictly between 0 and 90° "
            "(the angle of the flange contact tangent to the horizontal, S1002: 70°)"
        )
    ok = np.isfinite(mu) & (mu >= 0) & (mu <= MAX_FRICTION)
    if not np.all(ok):
        bad = mu[~ok].ravel()[0] if mu.ndim else float(mu)
        raise SetupError(f"friction coefficient {bad}: it must lie between 0 and {MAX_FRICTION:g} "
                         "(wheel/rail flange: about 0.1-0.5, dry steel 0.3-0.5)")
    return beta, mu


@renamed(flange_angle="flange_angle_rad [rad]")
def nadal_limit(flange_angle_rad, friction) -> np.ndarray:
    """Nadal's single-wheel flange-climbing limit ``(tan β − μ)/(1 + μ tan β)`` [-] (``docs/methods.md`` §6).

    Parameters
    ----------
    flange_angle_rad : array_like
        ``β``, flange contact angle to the horizontal [rad]; ``0 < β < π/2``.
    friction : array_like
        ``μ`` at the flange [-]; ``0 ≤ μ ≤ 1`` (:data:`MAX_FRICTION`).

    Returns
    -------
    ndarray
        Limit of ``Y/Q`` of the flanging wheel; ``≤ 0`` where ``β ≤ atan μ``: the flange
        cannot hold any lateral force (:func:`holds_no_lateral_force`).

    Raises
    ------
    SetupError
        ``β`` outside ``(0, π/2)`` or a friction coefficient outside ``0 … 1``.

    Examples
    --------
    >>> round(float(nadal_limit(math.radians(70), 0.35)), 3)
    1.222
    """
    beta, mu = _check_angle_friction(flange_angle_rad, friction)
    t = np.tan(beta)
    return (t - mu) / (1.0 + mu * t)


@renamed(flange_angle="flange_angle_rad [rad]")
def weinstock_limit(flange_angle_rad, friction) -> np.ndarray:
    """Weinstock's axle-sum limit ``(Y/Q)_Nadal + μ`` [-] (``docs/methods.md`` §6).

    Parameters
    ----------
    flange_angle_rad : array_like
        ``β`` [rad].
    friction : array_like
        ``μ`` [-].

    Examples
    --------
    >>> round(float(weinstock_limit(math.radians(70), 0.35)), 3)
    1.572
    """
    _, mu = _check_angle_friction(flange_angle_rad, friction)
    return nadal_limit(flange_angle_rad, friction) + mu


@renamed(flange_angle="flange_angle_rad [rad]")
def holds_no_lateral_force(flange_angle_rad, friction) -> np.ndarray:
    """Where the Nadal limit is ≤ 0, i.e. ``β ≤ atan μ`` (:data:`NO_LATERAL_HOLD_NOTE`).

    ``(Y/Q)_lim = tan(β − atan μ)`` (``docs/methods.md`` §6) is ≤ 0 exactly when the friction
    angle ``atan μ`` is at least the flange angle: then no positive lateral force can be
    held by the flange.

    Parameters
    ----------
    flange_angle_rad : array_like
        ``β`` [rad].
    friction : array_like
        ``μ`` [-].

    Returns
    -------
    ndarray of bool
    """
    beta, mu = _check_angle_friction(flange_angle_rad, friction)
    return np.tan(beta) <= mu


def flange_angle_from_profile(profile) -> float:
    """Maximum flank angle of a wheel profile [rad] (``wrprofile.measures.wheel_measures``; S1002: 70.0°).

    ``profile`` is a Profile, a standard name or a file path (:func:`wrprofile.load`).
    """
    from wrprofile.measures import wheel_measures
    from wrprofile.profile import Profile

    if not isinstance(profile, Profile):
        from wrprofile.loading import as_profile

        profile = as_profile(profile, kind="wheel")
    return float(wheel_measures(profile).max_flange_angle)


def flange_angle_from_table(table, side: str = "both") -> float:
    """Largest contact angle reached in a contact table [rad], primary and secondary points.

    Parameters
    ----------
    table : wrprofile.contact.ContactTable
    side : {"both", "left", "right"}

    Raises
    ------
    SetupError
        Unknown ``side`` or no finite contact angle in the table.
    """
    sides = {"both": ("left", "right"), "left": ("left",), "right": ("right",)}
    if side not in sides:
        raise SetupError(f"unknown side {side!r}; valid: {', '.join(sides)}")
    values = []
    for s in sides[side]:
        for name in (f"contact_angle_{s}", f"secondary_contact_angle_{s}"):
            v = getattr(table, name, None)
            if v is not None:
                values.append(np.asarray(v, dtype=float).ravel())
    allv = np.concatenate(values) if values else np.array([])
    if not np.any(np.isfinite(allv)):
        raise SetupError("the contact table has no finite contact angle")
    return float(np.nanmax(allv))


# ----------------------------------------------------------------------------- axle check
@dataclass(frozen=True, eq=False)
class AxleCheck(Display):
    """Measured (or simulated) wheel forces of one axle against the Nadal and Weinstock limits.

    Attributes
    ----------
    yq_flanging : ndarray
        ``Y_f / Q_f`` of the flanging wheel [-].
    yq_other : ndarray
        ``Y_n / Q_n`` of the other wheel [-] (NaN if not given).
    axle_sum : ndarray
        ``|Y_f/Q_f| + |Y_n/Q_n|`` [-] (NaN if the other wheel is not given).
    nadal_limit, weinstock_limit : ndarray
        [-]
    nadal_exceeded, weinstock_exceeded : ndarray of bool
        ``Y_f/Q_f > (Y/Q)_Nadal`` and ``S > S_lim`` (False where not evaluable).
    flange_angle : ndarray
        ``β`` [rad].
    friction : ndarray
        ``μ`` [-].
    """

    __repr__ = Display.__repr__  # short, whatever the array sizes (wrprofile._display)

    yq_flanging: np.ndarray
    yq_other: np.ndarray
    axle_sum: np.ndarray
    nadal_limit: np.ndarray
    weinstock_limit: np.ndarray
    nadal_exceeded: np.ndarray
    weinstock_exceeded: np.ndarray
    flange_angle: np.ndarray
    friction: np.ndarray

    def __post_init__(self):
        for name in ("yq_flanging", "yq_other", "axle_sum", "nadal_limit", "weinstock_limit", "flange_angle", "friction"):
            object.__setattr__(self, name, _ro(getattr(self, name)))
        for name in ("nadal_exceeded", "weinstock_exceeded"):
            object.__setattr__(self, name, _ro(getattr(self, name), bool))

    def to_dataframe(self):
        """Columns ``yq_flanging``, ``yq_other``, ``axle_sum``, limits and exceedances."""
        import pandas as pd

        cols = {
            "flange_angle_rad": self.flange_angle, "friction": self.friction,
            "yq_flanging": self.yq_flanging, "yq_other": self.yq_other, "axle_sum": self.axle_sum,
            "nadal_limit": self.nadal_limit, "weinstock_limit": self.weinstock_limit,
            "nadal_exceeded": self.nadal_exceeded, "weinstock_exceeded": self.weinstock_exceeded,
        }
        arrays = np.broadcast_arrays(*(np.atleast_1d(v) for v in cols.values()))
        return pd.DataFrame(dict(zip(cols, arrays)))


def _forces(name_y, y, name_q, q) -> tuple[np.ndarray, np.ndarray]:
    Y = np.asarray(y, dtype=float)
    Q = np.asarray(q, dtype=float)
    if not np.all(np.isfinite(Y)):
        raise SignalError(f"{name_y} = {y}: the lateral force must be a finite number [N]")
    if not np.all(np.isfinite(Q) & (Q > 0)):
        bad = Q[~(np.isfinite(Q) & (Q > 0))].ravel()[0] if Q.ndim else float(Q)
        raise SignalError(f"{name_q} = {bad} N: the vertical wheel force must be positive (a wheel that is unloaded "
                          "has no Y/Q ratio)")
    return Y, Q


@renamed(flange_angle="flange_angle_rad [rad]", **{k: f"{k}_n [N]" for k in ("y_flanging", "q_flanging", "y_other",
                                                                             "q_other")})
def check_axle(y_flanging_n=None, q_flanging_n=None, y_other_n=None, q_other_n=None, *, flange_angle_rad,
               friction) -> AxleCheck:
    """Check the wheel forces of an axle against Nadal and Weinstock (``docs/methods.md`` §6).

    Parameters
    ----------
    y_flanging_n, q_flanging_n : array_like
        Lateral and vertical force of the flanging wheel [N]; ``Q > 0``.  ``Y`` positive
        towards the flange climbing direction.
    y_other_n, q_other_n : array_like, optional
        Lateral and vertical force of the other (non-flanging) wheel of the axle [N]; both
        or neither.  The Weinstock sum uses ``|Y_n/Q_n|``.
    flange_angle_rad : array_like
        ``β`` [rad].
    friction : array_like
        ``μ`` [-].

    Returns
    -------
    AxleCheck

    Raises
    ------
    SignalError
        A non-positive vertical force, non-finite forces, only one of ``y_other``/``q_other``.
    SetupError
        Bad ``β`` or ``μ``.

    Examples
    --------
    ``docs/methods.md`` §6: ``Y_f = 70 kN, Q_f = 75 kN, Y_n = 25 kN, Q_n = 90 kN``, ``β = 70°``,
    ``μ = 0.35``:

    >>> c = check_axle(70e3, 75e3, 25e3, 90e3, flange_angle_rad=math.radians(70), friction=0.35)
    >>> round(float(c.yq_flanging), 2), round(float(c.axle_sum), 2), bool(c.weinstock_exceeded)
    (0.93, 1.21, False)
    """
    if y_flanging_n is None or q_flanging_n is None:
        raise SignalError("check_axle(): give the forces of the flanging wheel, y_flanging_n and q_flanging_n [N]")
    nadal = nadal_limit(flange_angle_rad, friction)
    weinstock = weinstock_limit(flange_angle_rad, friction)
    Yf, Qf = _forces("y_flanging_n", y_flanging_n, "q_flanging_n", q_flanging_n)
    yq_f = Yf / Qf
    y_other, q_other = y_other_n, q_other_n
    if (y_other is None) != (q_other is None):
        raise SignalError("give both y_other_n and q_other_n (the non-flanging wheel) or neither")
    if y_other is None:
        yq_n = np.full(np.shape(yq_f), np.nan)
        total = np.full(np.shape(yq_f), np.nan)
    else:
        Yn, Qn = _forces("y_other_n", y_other, "q_other_n", q_other)
        yq_n = Yn / Qn
        total = np.abs(yq_f) + np.abs(yq_n)
    return AxleCheck(
        yq_flanging=yq_f, yq_other=yq_n, axle_sum=total, nadal_limit=nadal, weinstock_limit=weinstock,
        nadal_exceeded=yq_f > nadal, weinstock_exceeded=np.where(np.isfinite(total), total > weinstock, False),
        flange_angle=np.asarray(flange_angle_rad, dtype=float), friction=np.asarray(friction, dtype=float),
    )


# ----------------------------------------------------------------------------- β × μ table
@dataclass(frozen=True, eq=False)
class LimitTable(Display):
    """Nadal and Weinstock limits on a grid of flange angles and friction coefficients.

    Attributes
    ----------
    flange_angle : ndarray, shape (n,)
        ``β`` [rad].
    friction : ndarray, shape (k,)
        ``μ`` [-].
    nadal, weinstock : ndarray, shape (n, k)
        Limits [-], rows by flange angle, columns by friction.
    """

    __repr__ = Display.__repr__  # short, whatever the array sizes (wrprofile._display)

    flange_angle: np.ndarray
    friction: np.ndarray
    nadal: np.ndarray
    weinstock: np.ndarray

    def __post_init__(self):
        for name in ("flange_angle", "friction", "nadal", "weinstock"):
            object.__setattr__(self, name, _ro(getattr(self, name)))

    @property
    def holds_no_lateral_force(self) -> np.ndarray:
        """``β ≤ atan μ`` per entry (Nadal limit ≤ 0, :data:`NO_LATERAL_HOLD_NOTE`), shape (n, k)."""
        B, M = np.meshgrid(self.flange_angle, self.friction, indexing="ij")
        return holds_no_lateral_force(B, M)

    def to_dataframe(self):
        """Long format: one row per (β, μ) with ``flange_angle_deg``, ``friction``, ``nadal_limit``,
        ``weinstock_limit`` and ``holds_no_lateral_force`` (``β ≤ atan μ``)."""
        import pandas as pd

        B, M = np.meshgrid(self.flange_angle, self.friction, indexing="ij")
        return pd.DataFrame({
            "flange_angle_deg": np.degrees(B).ravel(), "friction": M.ravel(),
            "nadal_limit": self.nadal.ravel(), "weinstock_limit": self.weinstock.ravel(),
            "holds_no_lateral_force": self.holds_no_lateral_force.ravel(),
        })


@renamed(flange_angles="flange_angles_rad [rad]")
def limit_table(flange_angles_rad=None, frictions=None) -> LimitTable:
    """Nadal and Weinstock limits for ``β = 20…80°`` and ``μ = 0.1…0.5`` (``docs/methods.md`` §6).

    Parameters
    ----------
    flange_angles_rad : array_like, optional
        ``β`` [rad]; default 20° to 80° in 5° steps.
    frictions : array_like, optional
        ``μ`` [-]; default 0.10 to 0.50 in steps of 0.05.

    Returns
    -------
    LimitTable
    """
    beta = np.radians(np.arange(20.0, 80.0 + 1e-9, 5.0)) if flange_angles_rad is None else np.atleast_1d(
        np.asarray(flange_angles_rad, dtype=float))
    mu = np.round(np.arange(0.10, 0.50 + 1e-9, 0.05), 10) if frictions is None else np.atleast_1d(
        np.asarray(frictions, dtype=float))
    B, M = np.meshgrid(beta, mu, indexing="ij")
    return LimitTable(flange_angle=beta, friction=mu, nadal=nadal_limit(B, M), weinstock=weinstock_limit(B, M))


# ----------------------------------------------------------------------------- signal screening
def _cumulative(x: np.ndarray, f: np.ndarray) -> np.ndarray:
    """``∫_{x0}^{x_i} f dx`` at the samples (trapezoid = exact for piecewise-linear ``f``)."""
    return np.concatenate(([0.0], np.cumsum(0.5 * (f[1:] + f[:-1]) * np.diff(x))))


def _integral_at(x: np.ndarray, f: np.ndarray, cum: np.ndarray, xq: np.ndarray) -> np.ndarray:
    """Exact ``∫_{x0}^{xq} f dx`` of the piecewise-linear ``f`` at arbitrary ``xq`` inside ``[x0, xN]``."""
    k = np.clip(np.searchsorted(x, xq, side="right") - 1, 0, x.size - 2)
    h = xq - x[k]
    slope = (f[k + 1] - f[k]) / (x[k + 1] - x[k])
    return cum[k] + f[k] * h + 0.5 * slope * h * h


def moving_mean(x, f, window: float) -> np.ndarray:
    """Centred moving mean of a piecewise-linear signal over a window of length ``window`` along ``x``.

    ``M(x_i) = (1/W) ∫_{x_i − W/2}^{x_i + W/2} f dx``, exact for ``f`` linear between samples,
    for non-uniform sampling.  NaN at samples whose window leaves the signal.

    Parameters
    ----------
    x : array_like
        Strictly increasing abscissa (distance) [any length unit; the same as ``window``].
    f : array_like
        Signal [any unit].
    window : float
        ``W`` [the unit of ``x``].
    """
    x = np.asarray(x, dtype=float)
    f = np.asarray(f, dtype=float)
    half = 0.5 * window
    cum = _cumulative(x, f)
    inside = (x - half >= x[0] - 1e-9) & (x + half <= x[-1] + 1e-9)
    lo = np.clip(x - half, x[0], x[-1])
    hi = np.clip(x + half, x[0], x[-1])
    m = (_integral_at(x, f, cum, hi) - _integral_at(x, f, cum, lo)) / window
    return np.where(inside, m, np.nan)


def length_above(x, f, threshold: float) -> float:
    """Total length of ``x`` over which the piecewise-linear ``f`` exceeds ``threshold``.

    Segments with a NaN end are left out.  Crossings are located by linear interpolation.
    """
    x = np.asarray(x, dtype=float)
    f = np.asarray(f, dtype=float) - threshold
    f0, f1, dx = f[:-1], f[1:], np.diff(x)
    ok = np.isfinite(f0) & np.isfinite(f1)
    f0, f1, dx = f0[ok], f1[ok], dx[ok]
    both = (f0 > 0) & (f1 > 0)
    one = (f0 > 0) != (f1 > 0)
    with np.errstate(invalid="ignore", divide="ignore"):
        frac = np.where(f0 > 0, f0 / (f0 - f1), f1 / (f1 - f0))
    return float(np.sum(dx[both]) + np.sum((frac * dx)[one]))


@dataclass(frozen=True, eq=False)
class YQScreening(Display):
    """EN 14363 / UIC 518 screening of a Y/Q signal (``docs/methods.md`` §6).

    Distances are in metres, times in seconds; every attribute with a unit carries it in
    its name.

    Attributes
    ----------
    distance_m : ndarray
        Distance along the track of each sample [m].
    time_s : ndarray or None
        Time of each sample [s], when known (given, or from distance and speed).
    yq : ndarray
        Raw ``Y/Q`` [-].
    yq_mean : ndarray
        Centred moving mean of ``Y/Q`` over ``window_m`` of distance [-] (NaN where the
        window leaves the signal).
    raw_peak, raw_peak_distance_m : float
        Largest raw ``Y/Q`` and where (first sample reaching it) [-], [m].
    mean_max, mean_max_distance_m : float
        ``D``: largest moving mean and where (first sample reaching it) [-], [m].
    threshold : float
        Threshold of the exceedance measures [-] (default the limit).
    raw_distance_above_m, mean_distance_above_m : float
        Distance over which the raw signal / the moving mean exceeds ``threshold`` [m].
    raw_duration_above_s, mean_duration_above_s : float
        The same as durations [s] (NaN without a time base).
    window_m : float
        Moving-mean window [m].
    limit : float
        Limit of ``D`` [-] (0.8 for R ≥ 300 m).
    passed : bool
        ``D ≤ limit``.
    """

    __repr__ = Display.__repr__  # short, whatever the array sizes (wrprofile._display)

    distance_m: np.ndarray
    time_s: np.ndarray | None
    yq: np.ndarray
    yq_mean: np.ndarray
    raw_peak: float
    raw_peak_distance_m: float
    mean_max: float
    mean_max_distance_m: float
    threshold: float
    raw_distance_above_m: float
    mean_distance_above_m: float
    raw_duration_above_s: float
    mean_duration_above_s: float
    window_m: float
    limit: float
    passed: bool

    def __post_init__(self):
        for name in ("distance_m", "yq", "yq_mean"):
            object.__setattr__(self, name, _ro(getattr(self, name)))
        if self.time_s is not None:
            object.__setattr__(self, "time_s", _ro(self.time_s))

    @property
    def length_m(self) -> float:
        """Length of the signal [m]."""
        return float(self.distance_m[-1] - self.distance_m[0])

    def as_dict(self) -> dict[str, float | bool]:
        """The scalar results with unit-suffixed keys (``summary()`` gives them as lines)."""
        return {
            "raw_peak": self.raw_peak, "raw_peak_distance_m": self.raw_peak_distance_m,
            "mean_max": self.mean_max, "mean_max_distance_m": self.mean_max_distance_m,
            "threshold": self.threshold,
            "raw_distance_above_m": self.raw_distance_above_m, "raw_duration_above_s": self.raw_duration_above_s,
            "mean_distance_above_m": self.mean_distance_above_m, "mean_duration_above_s": self.mean_duration_above_s,
            "window_m": self.window_m, "limit": self.limit, "passed": self.passed,
        }

    def to_dataframe(self):
        """The processed signal: ``distance_m``, (``time_s``), ``yq``, ``yq_mean``; the
        :meth:`summary` in ``attrs``."""
        import pandas as pd

        data = {"distance_m": self.distance_m}
        if self.time_s is not None:
            data["time_s"] = self.time_s
        data["yq"] = self.yq
        data["yq_mean"] = self.yq_mean
        df = pd.DataFrame(data)
        df.attrs = {"table": "wrprofile Y/Q screening", **{k: (None if isinstance(v, float) and not math.isfinite(v)
                                                              else v) for k, v in self.as_dict().items()}}
        return df


def _series(name: str, value, n: int | None) -> np.ndarray:
    arr = np.asarray(value, dtype=float).ravel()
    if n is not None and arr.size != n:
        raise SignalError(f"{name} has {arr.size} samples but the force signal has {n}")
    bad = ~np.isfinite(arr)
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise SignalError(f"{name} is not finite at sample {i} ({arr[i]}); remove or fill the gap")
    return arr


#: Old argument names of :func:`screen_yq` (distances were in mm, the speed in mm/s).
_SCREEN_YQ_RENAMES = {
    "distance": "distance_m [m]", "time": "time_s [s]", "speed": "speed_kmh [km/h] or speed_ms [m/s]",
    "window": "window_m [m]", "y_force": "y_force_n [N]", "q_force": "q_force_n [N]",
}


@renamed(**_SCREEN_YQ_RENAMES)
def screen_yq(
    y_force_n,
    q_force_n,
    *,
    distance_m=None,
    time_s=None,
    speed_kmh=None,
    speed_ms=None,
    window_m: float = DEFAULT_WINDOW_M,
    limit: float = DEFAULT_YQ_LIMIT,
    threshold: float | None = None,
    absolute: bool = False,
) -> YQScreening:
    """Screen a measured ``Y/Q`` signal the EN 14363 / UIC 518 way (``docs/methods.md`` §6).

    ``D`` is the maximum of the moving mean of ``Y/Q`` over ``window_m`` (2 m) of distance.
    A time series needs the speed: the distance is ``s = ∫ v dt`` (trapezoid).  The raw
    peak, ``D`` and the distance and duration above ``threshold`` are reported separately.

    Parameters
    ----------
    y_force_n, q_force_n : array_like
        Lateral and vertical wheel force per sample [N]; ``Q > 0``.
    distance_m : array_like, optional
        Distance of each sample [m], strictly increasing.
    time_s : array_like, optional
        Time of each sample [s], strictly increasing (needs a speed unless ``distance_m``
        is also given).
    speed_kmh, speed_ms : float or array_like, optional
        Running speed [km/h] or [m/s] (at most one), scalar or per sample; ``> 0``.  With
        ``distance_m`` alone it gives the durations.
    window_m : float
        Moving-mean window [m] (default 2).
    limit : float
        Limit of ``D`` [-] (default 0.8, for curves with ``R ≥ 300 m``).
    threshold : float, optional
        Threshold for the exceedance distance and duration [-] (default ``limit``).
    absolute : bool
        Screen ``|Y|/Q`` instead of the signed ratio.

    Returns
    -------
    YQScreening

    Raises
    ------
    SignalError
        No distance and no speed, fewer than 2 samples, non-finite values, ``Q ≤ 0``,
        distance or time not increasing, non-positive speed, a signal shorter than the
        window, or a bad window/limit.
    RenamedArgumentError
        An old argument name (``distance`` in mm, ``time``, ``speed`` in mm/s, ``window``
        in mm): the message names the new one.

    Examples
    --------
    A 5 km signal with the distance in metres (``docs/jobs.md``):

    >>> s = np.arange(0.0, 5000.0, 0.1)
    >>> q = np.full(s.size, 80e3)
    >>> y = np.where(np.abs(s - 2500.0) < 20.0, 0.79, 0.25) * q
    >>> r = screen_yq(y, q, distance_m=s)
    >>> round(r.mean_max, 2), r.passed
    (0.79, True)
    """
    Y = _series("Y", y_force_n, None)
    n = Y.size
    Q = _series("Q", q_force_n, n)
    if n < 2:
        raise SignalError(f"the signal has {n} sample(s); at least 2 are needed")
    if np.any(Q <= 0):
        i = int(np.flatnonzero(Q <= 0)[0])
        raise SignalError(f"Q = {Q[i]} N at sample {i}: the vertical wheel force must be positive (wheel lift?)")
    window = float(window_m)
    if not (math.isfinite(window) and window > 0):
        raise SignalError(f"moving-mean window {window_m} m: it must be positive (EN 14363: 2 m)")
    if not math.isfinite(limit):
        raise SignalError(f"Y/Q limit {limit}: it must be a finite number (0.8 for R ≥ 300 m)")
    thr = float(limit if threshold is None else threshold)
    if not math.isfinite(thr):
        raise SignalError(f"threshold {threshold}: it must be a finite number")

    if speed_kmh is not None and speed_ms is not None:
        raise SignalError("give the speed once: speed_kmh [km/h] or speed_ms [m/s]")
    speed, unit, factor = ((speed_kmh, "km/h", 1.0 / 3.6) if speed_kmh is not None else (speed_ms, "m/s", 1.0))
    v = None
    if speed is not None:
        raw = _series("speed", np.atleast_1d(speed), None if np.ndim(speed) == 0 else n)
        if np.any(raw <= 0):
            i = int(np.flatnonzero(raw <= 0)[0])
            raise SignalError(f"speed {raw[i]} {unit} at sample {i}: it must be positive (cut standstills from the signal)")
        v = np.broadcast_to(raw * factor, (n,))  # [m/s]
    t = None
    if time_s is not None:
        t = _series("time", time_s, n)
        if np.any(np.diff(t) <= 0):
            i = int(np.flatnonzero(np.diff(t) <= 0)[0]) + 1
            raise SignalError(f"time is not strictly increasing at sample {i} ({t[i - 1]} s then {t[i]} s)")
    if distance_m is not None:
        s = _series("distance", distance_m, n)
        if np.any(np.diff(s) <= 0):
            i = int(np.flatnonzero(np.diff(s) <= 0)[0]) + 1
            raise SignalError(f"distance is not strictly increasing at sample {i} ({s[i - 1]} m then {s[i]} m)")
        if t is None and v is not None:
            t = _cumulative(s, 1.0 / v)
    elif t is not None:
        if v is None:
            raise SignalError("a time series needs the running speed to turn the 2 m window into a distance: "
                              "give speed_kmh or speed_ms (a speed column) or a distance in metres (distance_m)")
        s = _cumulative(t, v)
    else:
        raise SignalError("the signal has neither distance nor time with speed: the 2 m moving mean is a distance "
                          "window; give distance_m [m] or time_s [s] with speed_kmh [km/h]")
    if s[-1] - s[0] < window:
        raise SignalError(
            f"the signal covers {s[-1] - s[0]:.3g} m, less than the {window:g} m moving-mean window "
            "(is the distance in metres?)"
        )

    yq = np.abs(Y) / Q if absolute else Y / Q
    mean = moving_mean(s, yq, window)
    if not np.any(np.isfinite(mean)):
        step = float(np.max(np.diff(s))) if s.size > 1 else float("nan")
        raise SignalError(
            f"no {window:g} m moving-mean window fits the {s.size} samples (largest sample spacing "
            f"{step:.3g} m): sample the signal more densely than the window, e.g. every 0.1 m or less"
        )
    i_raw = int(np.argmax(yq))
    i_mean = int(np.nanargmax(mean))
    D = float(mean[i_mean])
    return YQScreening(
        distance_m=s, time_s=t, yq=yq, yq_mean=mean,
        raw_peak=float(yq[i_raw]), raw_peak_distance_m=float(s[i_raw]),
        mean_max=D, mean_max_distance_m=float(s[i_mean]),
        threshold=thr,
        raw_distance_above_m=length_above(s, yq, thr), mean_distance_above_m=length_above(s, mean, thr),
        raw_duration_above_s=length_above(t, yq, thr) if t is not None else math.nan,
        mean_duration_above_s=length_above(t, mean, thr) if t is not None else math.nan,
        window_m=window, limit=float(limit), passed=bool(D <= limit),
    )
