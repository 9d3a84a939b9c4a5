"""Profile measures: wheel flange measures, rail head measures and profile comparison.

All functions take a :class:`~wrprofile.profile.Profile` in the canonical frame
(``docs/conventions.md``, ``docs/methods.md`` §1.1) and work on its smooth
curve (``Profile.curve``), never on header values of the file it came from.

Wheels (``docs/methods.md`` §1.4, EN 15313 quantities as profile gauges measure them):

* flange height ``Sh = z(flange tip) - z(taping line)``;
* flange thickness ``Sd`` = lateral distance from the flange back to the flank point
  10 mm radially outside the taping line (``z = z_taping + 10``);
* ``qR`` = lateral distance between the ``Sd`` point and the flank point 2 mm from the
  flange tip (``z = z_tip - 2``);
* the maximum flank angle between the flange tip and the taping line.

The flange tip is the point of largest ``z`` (largest radius) of the curve.  The
**flange-back reference** is a named, switchable choice (:data:`FLANGE_BACK_REFERENCES`):

* ``"face"``: the innermost lateral point (smallest ``y``) of the curve between its
  start and the flange tip, i.e. where the reference face of a profile gauge touches
  the flange back.  It is accepted only when the curve is within
  :data:`FLANGE_BACK_FACE_MAX_TILT` of vertical there (the data reach the face);
* ``"frame"``: ``y = -taping_line_offset`` (-70 mm), where the canonical frame puts the
  flange back (``docs/methods.md`` §1.1; readers align MiniProf data with X = 0 at the face);
* ``"auto"`` (default): ``"face"`` when the data reach the face, else ``"frame"``.

The taping line lies ``taping_line_offset`` (70 mm) field-side of the flange back.  For
an aligned profile (S1002, a converted MiniProf wheel) both references give
``y = -70`` and the taping line at ``y = 0``.

Rails (``docs/methods.md`` §1.3, ``docs/standards.md`` §1.2): the highest point (smallest ``z``),
the gauge point (the gauge-face point nearest the track centre, i.e. smallest ``y``,
between the top and ``depth`` below it), the head width where the side slopes reach
the flank inclination 1:n (EN 13674-1 nominal head width, e.g. 72 mm for 60E1; a standard
rail's own 1:n, 1:20 for measured rails; optionally levelled by the flank symmetry,
:func:`rail_cant`) and the width at a depth below the top.

Any two profiles: normal distances from the points of one to the smooth curve of the
other and the area between the curves (wear area) over their common lateral range.
"""

from __future__ import annotations

import functools
import math
from dataclasses import asdict, dataclass
from typing import Literal, NamedTuple

import numpy as np
from scipy.optimize import brentq, minimize_scalar
from scipy.spatial import cKDTree

from wrprofile.errors import ConventionError, ProfileError, ProfileKindError
from wrprofile.profile import Profile
from wrprofile._display import Display

__all__ = [
    "FlangeShape",
    "find_flange",
    "FlangeBackReference",
    "FLANGE_BACK_REFERENCES",
    "TAPING_LINE_OFFSET",
    "SD_HEIGHT",
    "QR_TIP_DISTANCE",
    "GAUGE_DEPTH",
    "FLANK_INCLINATION",
    "FLANGE_BACK_FACE_MAX_TILT",
    "FLANK_ANGLE_TOLERANCE",
    "FLANK_HOLD_LENGTH",
    "FLANK_HOLD_TOLERANCE",
    "FLANK_WINDOW",
    "standard_flank_inclination",
    "rail_cant",
    "CantEstimate",
    "estimate_rail_cant",
    "CANT_FIT_DEPTH",
    "WheelMeasures",
    "wheel_measures",
    "flange_height",
    "flange_thickness",
    "flange_slope_qr",
    "max_flange_angle",
    "RailMeasures",
    "rail_measures",
    "highest_point",
    "GaugePoint",
    "gauge_point",
    "head_width",
    "head_width_at_depth",
    "FitMode",
    "FIT_MODES",
    "ProfileComparison",
    "compare_profiles",
]

# --- flange shape test (used by the measures and by wrprofile.convention's detection) [mm];
# thresholds chosen from the ranges of real wheels, see docs/formats.md §5.2
#: Largest lateral distance from the flange-side end of the data to the flange tip.
FLANGE_MAX_OFFSET = 45.0
#: Smallest lateral extent of the data from the flange tip towards the field side.
TREAD_MIN_LENGTH = 50.0
#: Lateral distance from the tip beyond which every point must be well below the tip.
TREAD_CHECK_DISTANCE = 40.0
#: Smallest height of the flange tip above every point further than TREAD_CHECK_DISTANCE.
FLANGE_MIN_HEIGHT = 10.0
#: Depth below the flange tip at which the flange width is measured, and its least width.
FLANGE_WIDTH_DEPTH = 5.0
FLANGE_MIN_WIDTH = 5.0
#: Least drop from the flange tip on the flange-back side (the tip is interior).
FLANGE_BACK_MIN_DROP = 2.0


@dataclass(frozen=True)
class FlangeShape:
    """A flange found in points ``(y, z)`` with ``z`` down (tip = largest ``z``).

    Attributes: ``tip_index``, ``tip_y``, ``tip_z`` [mm]; ``end`` = -1 when the flange is
    at the low-``y`` end of the data, +1 at the high end; ``height`` (tip above the highest
    point further than 40 mm towards the tread) and ``width`` (lateral width 5 mm below the
    tip) [mm].
    """

    tip_index: int
    tip_y: float
    tip_z: float
    end: int
    height: float
    width: float


def find_flange(y, z) -> FlangeShape | None:
    """Look for a wheel flange in ``(y, z)`` read with ``z`` downwards.

    The largest ``z`` is a flange tip when (thresholds are module constants):

    * it lies within ``FLANGE_MAX_OFFSET`` (45 mm) of one end of the data and the data run
      at least ``TREAD_MIN_LENGTH`` (50 mm) towards the other end (flange near the flange
      back, tread beyond — CONTACT's check (i), ``docs/formats.md`` §3.1);
    * every point further than 40 mm from it towards the tread is at least
      ``FLANGE_MIN_HEIGHT`` (10 mm) lower;
    * the flange is at least ``FLANGE_MIN_WIDTH`` (5 mm) wide 5 mm below the tip (this
      rejects the bottom of a vertical side face, the extreme of an upside-down wheel);
    * the data fall at least 2 mm on the flange-back side (the tip is interior).

    Returns
    -------
    FlangeShape or None
    """
    y = np.asarray(y, float)
    z = np.asarray(z, float)
    i = int(np.argmax(z))
    yt, zt = float(y[i]), float(z[i])
    if i == 0 or i == z.size - 1:
        return None
    low, high = yt - float(y.min()), float(y.max()) - yt
    end = -1 if low <= high else 1
    short, long_ = (low, high) if end < 0 else (high, low)
    if short > FLANGE_MAX_OFFSET or long_ < TREAD_MIN_LENGTH:
        return None
    towards_tread = (y - yt) * (-end)  # lateral distance from the tip, positive towards the tread
    far = towards_tread > TREAD_CHECK_DISTANCE
    if not far.any():
        return None
    height = zt - float(z[far].max())
    if height < FLANGE_MIN_HEIGHT:
        return None
    back = towards_tread < 0
    if not back.any() or zt - float(z[back].min()) < FLANGE_BACK_MIN_DROP:
        return None
    # contiguous run of points around the tip within FLANGE_WIDTH_DEPTH of it
    high_enough = z >= zt - FLANGE_WIDTH_DEPTH
    a = i
    while a > 0 and high_enough[a - 1]:
        a -= 1
    b = i
    while b < z.size - 1 and high_enough[b + 1]:
        b += 1
    width = float(np.ptp(y[a : b + 1]))
    if width < FLANGE_MIN_WIDTH:
        return None
    return FlangeShape(i, yt, zt, end, height, width)



def _profile_arg(profile, kind: str | None = None) -> Profile:
    """A Profile, or the standard profile of that name (``"S1002"``).

    A file path is refused with the fix (``wrprofile.load(path)`` first): the readers use
    these measures, so loading files from here would be an import circle.
    """
    if isinstance(profile, Profile):
        return profile
    from wrprofile import standards

    try:
        p = standards.standard_profile(str(profile))
    except ProfileError:
        raise ProfileError(
            f"{profile!r} is not a standard profile name; for a file, load it first: "
            f"wrprofile.wheel_measures(wrprofile.load({str(profile)!r})) (standard names: "
            f"{', '.join(standards.STANDARD_NAMES)})"
        ) from None
    if kind is not None and p.kind != kind:
        raise ProfileKindError(f"{p.name} is a standard {p.kind} profile, but a {kind} is expected here")
    return p


FlangeBackReference = Literal["auto", "face", "frame"]
#: Flange-back references of the wheel measures (see the module docstring).
FLANGE_BACK_REFERENCES: tuple[str, ...] = ("auto", "face", "frame")
#: Lateral distance flange back -> taping line [mm] (EN 13715 / EN 15313; ``docs/methods.md`` §1.3).
TAPING_LINE_OFFSET = 70.0
#: Height above the taping line of the ``Sd`` point [mm] (EN 15313; ``docs/methods.md`` §1.4).
SD_HEIGHT = 10.0
#: Distance below the flange tip of the ``qR`` point [mm] (EN 15313; ``docs/methods.md`` §1.4).
QR_TIP_DISTANCE = 2.0
#: Gauge measuring depth below the top of rail [mm] (EN 13848-1; ``docs/methods.md`` §1.3).
GAUGE_DEPTH = 14.0
#: Head flank inclination 1:n of the EN 13674-1 heads [-] (``docs/standards.md`` §1.2): the default
#: for measured rails.  A standard rail uses its own (``wrprofile.standards.RAIL_HEADS``; 49E1: 17.2).
FLANK_INCLINATION = 20.0
#: Largest angle from vertical of the curve at the innermost point for it to count as
#: the flange-back face [rad] (3°: the R20.5 rounding of S1002 is that steep only within
#: 0.03 mm of its vertical tangent).
FLANGE_BACK_FACE_MAX_TILT = math.radians(3.0)

#: Tolerance on the flank angle for :func:`head_width` [rad]: a side has reached the
#: flank inclination where its angle is within this of ``atan(n)``.  Exact equality is
#: ill-conditioned (the angle *equals* ``atan(n)`` all along a straight flank, so any
#: ripple of the curve moves an exact crossing along the flank); on an EN 13674 head the
#: tolerance places the points 0.0013 mm of arc, 7e-5 mm laterally, before the tangency.
FLANK_ANGLE_TOLERANCE = 1e-4

#: A side has reached the flank only where it then *holds* the flank inclination (angle at
#: least ``atan(n) - angle_tolerance - FLANK_HOLD_TOLERANCE``) over ``FLANK_HOLD_LENGTH`` of
#: arc, inside the data:
#: a steep spot at the end of the data (``MBench_UIC60_v3.prr``: the last 0.05 mm of the
#: field side at 87.7° on a flank of 85.7°) or a spike is not the flank [mm], [rad].
FLANK_HOLD_LENGTH = 1.0
FLANK_HOLD_TOLERANCE = math.radians(0.5)
#: Depths below the top between which the flank angle of each side is taken for
#: :func:`rail_cant` [mm]: below the last head arc of every EN 13674-1 head (tangency at
#: 11.9-14.3 mm), above the head's lower corner (>= 33 mm).
FLANK_WINDOW = (16.0, 24.0)

#: Arc-length step of the dense scan of the curve before root refinement [mm].
_SCAN_DS = 0.02
_XTOL = 1e-12


# ============================================================================ helpers
class _Scan:
    """Dense samples of a profile curve with first derivatives, and exact refinement."""

    def __init__(self, profile: Profile, ds: float = _SCAN_DS):
        self.profile = profile
        self.length = float(profile.arc_length[-1])
        n = max(math.ceil(self.length / ds) + 1, 2 * profile.n_points)
        self.s = np.linspace(0.0, self.length, n)
        self.y, self.z = profile.curve(self.s)
        self.dy, self.dz = profile.curve(self.s, 1)

    def point(self, s: float) -> tuple[float, float]:
        y, z = self.profile.curve(s)
        return float(y), float(z)

    def tangent(self, s: float) -> tuple[float, float]:
        dy, dz = self.profile.curve(s, 1)
        return float(dy), float(dz)

    def index(self, s: float) -> int:
        return int(np.clip(np.searchsorted(self.s, s), 0, self.s.size - 1))

    def crossing(self, f, values: np.ndarray, lo: int, hi: int, *, last: bool) -> float | None:
        """The root of ``f(s)`` on ``[s[lo], s[hi]]`` with the smallest (``last=False``) or
        largest ``s``, refined by Brent's method (``values = f(self.s)``); None if none."""
        v = values[lo : hi + 1]
        sgn = np.sign(v)
        zero = np.flatnonzero(sgn == 0)
        change = np.flatnonzero(sgn[:-1] * sgn[1:] < 0)
        cands = [(lo + k, lo + k) for k in zero] + [(lo + k, lo + k + 1) for k in change]
        if not cands:
            return None
        a, b = max(cands) if last else min(cands)
        if a == b:
            return float(self.s[a])
        return float(brentq(f, self.s[a], self.s[b], xtol=_XTOL))

    def extremum(self, values: np.ndarray, i0: int, i1: int, f, *, maximum: bool) -> float:
        """Arc length of the extremum of ``f`` on ``[s[i0], s[i1]]`` (dense scan, then bounded refinement)."""
        lo, hi = min(i0, i1), max(i0, i1)
        seg = values[lo : hi + 1]
        k = lo + int(np.argmax(seg) if maximum else np.argmin(seg))
        a, b = self.s[max(k - 1, lo)], self.s[min(k + 1, hi)]
        if b <= a:
            return float(self.s[k])
        g = (lambda t: -float(f(t))) if maximum else (lambda t: float(f(t)))
        res = minimize_scalar(g, bounds=(a, b), method="bounded", options={"xatol": 1e-10})
        best = min((res.x, a, b, self.s[k]), key=g)
        return float(best)

    def stationary(self, comp: int, i0: int, i1: int, *, maximum: bool) -> float:
        """Arc length of the extremum of ``y(s)`` (``comp=0``) or ``z(s)`` (``comp=1``) on ``[s[i0], s[i1]]``.

        The dense-scan extremum, refined as the root of the derivative (well conditioned
        even where the curve is flat, unlike a search on the value itself).
        """
        values = (self.y, self.z)[comp]
        deriv = (self.dy, self.dz)[comp]
        lo, hi = min(i0, i1), max(i0, i1)
        seg = values[lo : hi + 1]
        k = lo + int(np.argmax(seg) if maximum else np.argmin(seg))
        a, b = max(k - 1, lo), min(k + 1, hi)
        f = lambda t: float(self.profile.curve(t, 1)[comp])
        for u, v in ((a, k), (k, b)):
            if u < v and deriv[u] * deriv[v] < 0:
                return float(brentq(f, self.s[u], self.s[v], xtol=_XTOL))
        return float(self.s[k])


def _positive(value: float, what: str, unit: str = "mm") -> float:
    if not (isinstance(value, (int, float)) and math.isfinite(value) and value > 0):
        raise ProfileError(f"{what} must be a positive number ({unit}), got {value!r}")
    return float(value)


def _need_kind(profile: Profile, kind: str, what: str) -> None:
    if profile.kind != kind:
        raise ProfileKindError(f"{profile.label}: {what} needs a {kind} profile, got a {profile.kind}")


#: Measures already computed, by curve (``Profile.content_key``: points, smoothing, analytic), kind
#: and arguments.  A fleet pair asks for the same wheel's measures five times (its row, the fit
#: check of the setup for both wheels, TG - SR for both) and for the same rail's top and gauge
#: point on every pair; copies of a profile (other side, other name) share the entry.  The
#: results are immutable (frozen dataclasses, floats); an error is not kept (its message names
#: the profile).  Oldest entries go first beyond :data:`_MEMO_SIZE`.
_MEMO: dict = {}
_MEMO_SIZE = 512


def _memoised(fn):
    """``fn(profile, ...)`` computed once per curve, kind and arguments (:data:`_MEMO`)."""

    @functools.wraps(fn)
    def memo(profile, *args, **kwargs):
        if not isinstance(profile, Profile):
            return fn(profile, *args, **kwargs)
        try:
            key = (fn.__name__, profile.content_key, profile.kind, args, tuple(sorted(kwargs.items())))
            hit = _MEMO.get(key)
        except TypeError:  # an unhashable argument: no memo
            return fn(profile, *args, **kwargs)
        if hit is None:
            hit = fn(profile, *args, **kwargs)
            if len(_MEMO) >= _MEMO_SIZE:
                _MEMO.pop(next(iter(_MEMO)))
            _MEMO[key] = hit
        return hit

    return memo


# ============================================================================ wheels
@dataclass(frozen=True)
class WheelMeasures(Display):
    """EN 15313 flange measures of a wheel profile (``docs/methods.md`` §1.4).

    Attributes
    ----------
    flange_height : float
        ``Sh = z_tip - z_taping`` [mm].
    flange_thickness : float
        ``Sd = y_Sd - y_back`` [mm].
    qr : float
        ``qR = y_Sd - y_qR`` [mm].
    max_flange_angle : float
        Largest flank angle ``atan(-dz/dy)`` between the flange tip and the taping line [rad].
    flange_tip_y, flange_tip_z : float
        Flange tip (largest ``z``) [mm].
    flange_back_y : float
        Flange-back reference [mm].
    flange_back_reference : {"face", "frame"}
        Which reference was used (``"auto"`` resolved).
    taping_line_y, taping_line_z : float
        Taping line, ``flange_back_y + taping_line_offset``, and ``z`` there [mm].
    sd_point_y, qr_point_y : float
        Flank points at ``z_taping + 10`` and ``z_tip - 2`` [mm].
    max_flange_angle_y : float
        Where the flank angle is largest [mm].
    """

    __repr__ = Display.__repr__  # short, whatever the array sizes (wrprofile._display)

    flange_height: float
    flange_thickness: float
    qr: float
    max_flange_angle: float
    flange_tip_y: float
    flange_tip_z: float
    flange_back_y: float
    flange_back_reference: str
    taping_line_y: float
    taping_line_z: float
    sd_point_y: float
    qr_point_y: float
    max_flange_angle_y: float

    @property
    def max_flange_angle_deg(self) -> float:
        """Maximum flank angle [deg] (for display)."""
        return math.degrees(self.max_flange_angle)

    def as_dict(self) -> dict[str, float | str]:
        """Values keyed with unit suffixes (``flange_height_mm``, ``max_flange_angle_rad`` ...)."""
        out: dict[str, float | str] = {}
        for k, v in asdict(self).items():
            if k == "flange_back_reference":
                out[k] = v
            elif k == "max_flange_angle":
                out["max_flange_angle_rad"] = v
                out["max_flange_angle_deg"] = self.max_flange_angle_deg
            else:
                out[f"{k}_mm"] = v
        return out


def _check_reference(flange_back: str) -> None:
    if flange_back not in FLANGE_BACK_REFERENCES:
        raise ProfileError(f"flange_back must be one of {FLANGE_BACK_REFERENCES}, got {flange_back!r}")


@_memoised
def wheel_measures(
    profile: Profile,
    *,
    flange_back: FlangeBackReference = "auto",
    taping_line_offset: float = TAPING_LINE_OFFSET,
) -> WheelMeasures:
    """Flange height, flange thickness, qR and maximum flank angle of a wheel.

    Parameters
    ----------
    profile : Profile
        Wheel profile in the canonical frame (flange at negative ``y``).
    flange_back : {"auto", "face", "frame"}
        Flange-back reference (module docstring); ``"auto"`` uses the face when the
        data reach it.
    taping_line_offset : float
        Flange back -> taping line [mm] (70 mm, EN 13715).

    Returns
    -------
    WheelMeasures

    Raises
    ------
    ProfileKindError
        Not a wheel.
    ConventionError
        The largest ``z`` (flange tip) is not on the flange side of the taping line and
        the points have a flange (the wheel is mirrored or upside down).
    ProfileError
        No flange in the points (a flangeless or test wheel, ``circ_r100.prw``: "no flange
        found: flange measures do not apply"); ``flange_back="face"`` but the data do not
        reach the face; the flank does not reach the ``Sd`` or ``qR`` heights; unknown
        ``flange_back``.

    References
    ----------
    EN 15313 (flange measures Sh, Sd, qR); ``docs/methods.md`` §1.4; ``docs/standards.md`` §1.1
    (S1002: Sh 28.000, Sd 32.500, qR 10.793816, 70.0°).
    """
    profile = _profile_arg(profile, "wheel")
    _need_kind(profile, "wheel", "wheel_measures")
    _check_reference(flange_back)
    offset = _positive(taping_line_offset, "taping_line_offset")
    sc = _Scan(profile)
    label = profile.label

    # flange tip: largest z (largest radius) of the curve
    i_tip = int(np.argmax(sc.z))
    s_tip = sc.stationary(1, 0, sc.s.size - 1, maximum=True)
    y_tip, z_tip = sc.point(s_tip)

    # flange back
    ref = flange_back
    s_in = sc.stationary(0, 0, i_tip, maximum=False)
    y_in, _ = sc.point(s_in)
    ty, tz = sc.tangent(s_in)
    tilt = math.atan2(abs(ty), abs(tz))
    face_ok = tilt <= FLANGE_BACK_FACE_MAX_TILT
    if ref == "auto":
        ref = "face" if face_ok else "frame"
    if ref == "face" and not face_ok:
        raise ProfileError(
            f"{label}: the data do not reach the flange-back face (the curve at its innermost point "
            f"y={y_in:.3f} mm is {math.degrees(tilt):.1f}° from vertical, more than "
            f"{math.degrees(FLANGE_BACK_FACE_MAX_TILT):g}°); use flange_back='frame' (flange back at y=-{offset:g} mm)"
        )
    y_back = y_in if ref == "face" else -offset
    y_tl = y_back + offset
    if not (y_tip < y_tl):
        if find_flange(profile.y, profile.z) is None and find_flange(profile.y, -profile.z) is None:
            raise ProfileError(
                f"{label}: no flange found: flange measures do not apply (the points show no flange in either "
                f"vertical direction - a flangeless or test wheel; its largest z is at y={y_tip:.3f} mm)"
            )
        raise ConventionError(
            f"{label}: the flange tip (largest z, at y={y_tip:.3f} mm) is not on the flange side of the taping line "
            f"(y={y_tl:.3f} mm); the wheel is mirrored or upside down - check its convention"
        )
    lo, hi = profile.band
    if not (lo <= y_tl <= hi):
        raise ProfileError(
            f"{label}: the taping line y={y_tl:.3f} mm is outside the profile's running band [{lo:.3f}, {hi:.3f}] mm"
        )
    s_tl = float(profile.s_at(y_tl))
    z_tl = float(profile.curve(s_tl)[1])
    i_tl = sc.index(s_tl)

    def flank_point(z_level: float, what: str) -> float:
        f = lambda t: float(profile.curve(t)[1]) - z_level
        s = sc.crossing(f, sc.z - z_level, i_tip, i_tl, last=False)
        if s is None:
            raise ProfileError(
                f"{label}: the flange flank does not reach the {what} height z={z_level:.3f} mm between the flange "
                f"tip (z={z_tip:.3f}) and the taping line (z={z_tl:.3f})"
            )
        return sc.point(s)[0]

    y_sd = flank_point(z_tl + SD_HEIGHT, "Sd")
    y_qr = flank_point(z_tip - QR_TIP_DISTANCE, "qR")

    # flank angle atan2(-z', y') between tip and taping line
    window = profile.curvature_window
    if window > 0:
        # measured profile: the angle of the flank over the same arc-length window as the
        # curvature (4 mm), so that measurement waviness (Car7216: ±13° over 1 mm on the
        # flank, in the points themselves) does not make the maximum
        s_ang, max_angle = _windowed_max_angle(sc, i_tip, i_tl, window)
    else:
        ang = np.arctan2(-sc.dz, sc.dy)
        s_ang = sc.extremum(ang, i_tip, i_tl, lambda t: math.atan2(-sc.tangent(t)[1], sc.tangent(t)[0]), maximum=True)
        dy, dz = sc.tangent(s_ang)
        max_angle = math.atan2(-dz, dy)
    return WheelMeasures(
        flange_height=z_tip - z_tl,
        flange_thickness=y_sd - y_back,
        qr=y_sd - y_qr,
        max_flange_angle=max_angle,
        flange_tip_y=y_tip,
        flange_tip_z=z_tip,
        flange_back_y=y_back,
        flange_back_reference=ref,
        taping_line_y=y_tl,
        taping_line_z=z_tl,
        sd_point_y=y_sd,
        qr_point_y=y_qr,
        max_flange_angle_y=sc.point(s_ang)[0],
    )


def _windowed_max_angle(sc: "_Scan", i0: int, i1: int, window: float) -> tuple[float, float]:
    """Largest flank angle [rad] of the principal axis of the curve over ``window`` mm of arc.

    For each dense sample between ``i0`` and ``i1`` the samples within ``±window / 2`` are
    reduced to their principal direction (``θ = ½ atan2(2 c_yz, c_yy - c_zz)``, moving sums),
    i.e. the orientation of the total-least-squares line through that stretch of flank.
    Returns the arc length of the maximum and the angle ``atan2(-dz, dy)``.
    """
    ds = float(sc.s[1] - sc.s[0])
    h = max(1, int(round(0.5 * window / ds)))
    idx = np.arange(max(i0, h), min(i1, sc.y.size - 1 - h) + 1)
    if idx.size == 0:
        idx = np.arange(i0, i1 + 1)
        h = 0
    # moving sums over the samples the windows cover only (the flank, not the whole curve)
    first = int(idx[0]) - h
    y, z = sc.y[first:int(idx[-1]) + h + 1], sc.z[first:int(idx[-1]) + h + 1]
    c = lambda a: np.concatenate(([0.0], np.cumsum(a)))  # noqa: E731
    cy, cz, cyy, czz, cyz = c(y), c(z), c(y * y), c(z * z), c(y * z)
    lo, hi = idx - h - first, idx + h + 1 - first
    n = (hi - lo).astype(float)
    my, mz = (cy[hi] - cy[lo]) / n, (cz[hi] - cz[lo]) / n
    vyy = (cyy[hi] - cyy[lo]) / n - my * my
    vzz = (czz[hi] - czz[lo]) / n - mz * mz
    vyz = (cyz[hi] - cyz[lo]) / n - my * mz
    theta = 0.5 * np.arctan2(2.0 * vyz, vyy - vzz)  # direction (cos θ, sin θ), y component >= 0
    ang = np.arctan2(-np.sin(theta), np.cos(theta))
    k = int(np.argmax(ang))
    return float(sc.s[idx[k]]), float(ang[k])


def flange_height(profile: Profile, **kwargs) -> float:
    """Flange height ``Sh`` [mm] (EN 15313; ``docs/methods.md`` §1.4); keywords of :func:`wheel_measures`."""
    return wheel_measures(profile, **kwargs).flange_height


def flange_thickness(profile: Profile, **kwargs) -> float:
    """Flange thickness ``Sd`` [mm] (EN 15313; ``docs/methods.md`` §1.4); keywords of :func:`wheel_measures`."""
    return wheel_measures(profile, **kwargs).flange_thickness


def flange_slope_qr(profile: Profile, **kwargs) -> float:
    """Flange slope measure ``qR`` [mm] (EN 15313; ``docs/methods.md`` §1.4); keywords of :func:`wheel_measures`."""
    return wheel_measures(profile, **kwargs).qr


def max_flange_angle(profile: Profile, **kwargs) -> float:
    """Maximum flank angle [rad] (S1002: 70.0°, ``docs/standards.md`` §1.1); keywords of :func:`wheel_measures`."""
    return wheel_measures(profile, **kwargs).max_flange_angle


# ============================================================================ rails
def _top(sc: _Scan) -> float:
    return sc.stationary(1, 0, sc.s.size - 1, maximum=False)


@_memoised
def highest_point(profile: Profile) -> tuple[float, float]:
    """The highest point (smallest ``z``) of the curve, ``(y, z)`` [mm].

    For an upright EN 13674 rail it is ``(0, 0)``; for 60E1 rotated 1:40 about the
    crown it is at ``y = +7.4977`` mm, ``z = -0.093706`` mm (``docs/methods.md`` §1.3).
    """
    sc = _Scan(profile)
    return sc.point(_top(sc))


def _depth_crossings(sc: _Scan, s_top: float, depth: float, *, field: bool = True) -> tuple[float, float | None]:
    """Arc lengths where the gauge (and, with ``field``, the field) side pass ``depth`` below the top."""
    p = sc.profile
    z_lim = sc.point(s_top)[1] + depth
    f = lambda t: float(p.curve(t)[1]) - z_lim
    v = sc.z - z_lim
    i_top = sc.index(s_top)
    sg = sc.crossing(f, v, 0, i_top, last=True)
    sf = sc.crossing(f, v, i_top, sc.s.size - 1, last=False) if field else None
    if sg is None or (field and sf is None):
        side = "gauge" if sg is None else "field"
        raise ProfileError(
            f"{p.label}: the {side} side of the profile does not reach {depth:g} mm below its highest point "
            f"(z={z_lim - depth:.3f} mm); the data end too high"
        )
    return sg, sf


class GaugePoint(NamedTuple):
    """A gauge point ``(y, z)`` [mm]; ``float(point)`` is its lateral position ``y``."""

    y: float
    z: float

    def __float__(self) -> float:
        return float(self.y)


@_memoised
def gauge_point(profile: Profile, depth: float = GAUGE_DEPTH) -> GaugePoint:
    """The gauge point ``(y, z)`` of a rail [mm].

    The point of the gauge face nearest the track centre (smallest ``y`` in the
    canonical right-rail frame) between the highest point of the rail and ``depth``
    below it (``docs/methods.md`` §1.3).  Use it on the rail as laid (inclined).

    Parameters
    ----------
    profile : Profile
        Rail in the canonical frame (gauge face at negative ``y``).
    depth : float
        Gauge measuring depth below the top [mm] (14 mm, EN 13848-1).

    Returns
    -------
    GaugePoint
        ``(y, z)`` [mm] (a named tuple; ``float()`` of it gives ``y``).  Upright 60E1: ``y = -35.9813``; at 1:40 (rotated about the
        crown) ``-35.5347``; at 1:20 ``-35.0122`` (``docs/methods.md`` §1.3).
    """
    _need_kind(profile, "rail", "gauge_point")
    depth = _positive(depth, "gauge depth")
    sc = _Scan(profile)
    s_top = _top(sc)
    # only the gauge side needs to reach the depth (a MiniProf rail often stops higher on
    # the field side, e.g. CONTACT's avg_HR.BAN)
    s_d, _ = _depth_crossings(sc, s_top, depth, field=False)
    i_d, i_top = sc.index(s_d), sc.index(s_top)
    s = sc.stationary(0, i_d, i_top, maximum=False)
    if sc.point(s_d)[0] <= sc.point(s)[0]:
        s = s_d
    return GaugePoint(*sc.point(s))


def head_width_at_depth(profile: Profile, depth: float = GAUGE_DEPTH) -> float:
    """Width of the rail head ``depth`` below its highest point [mm].

    The lateral distance between the gauge-side and field-side points of the curve at
    ``z = z_top + depth`` (60E1 at 14 mm: 71.96267 mm, ``docs/standards.md`` §1.2).
    """
    _need_kind(profile, "rail", "head_width_at_depth")
    depth = _positive(depth, "depth")
    sc = _Scan(profile)
    sg, sf = _depth_crossings(sc, _top(sc), depth)
    return sc.point(sf)[0] - sc.point(sg)[0]


def standard_flank_inclination(profile: Profile) -> float | None:
    """``n`` of the flank inclination 1:n of a standard rail profile, None for any other.

    A profile counts as the standard rail of its name when it is analytic (sampled from
    the definition, :func:`wrprofile.standards.standard_profile`, or its canonical CSV read
    back) and its name is an EN 13674-1 head of :data:`wrprofile.standards.RAIL_HEADS`.
    """
    if profile.kind != "rail" or not profile.analytic:
        return None
    from wrprofile import standards

    try:
        name = standards.canonical_name(profile.name)
    except ProfileError:
        return None
    head = standards.RAIL_HEADS.get(name)
    return None if head is None else float(head.flank_inclination)


def _flank_inclination(profile: Profile, flank_inclination: float | None) -> tuple[float, str]:
    """The ``n`` to use and where it comes from."""
    if flank_inclination is not None:
        return _positive(flank_inclination, "flank_inclination", "n of 1:n"), "given"
    n = standard_flank_inclination(profile)
    if n is not None:
        return n, f"the {profile.name} standard (EN 13674-1)"
    return FLANK_INCLINATION, "the default for measured rails"


def _side_angle(sc: _Scan) -> np.ndarray:
    """Angle of the curve from the horizontal, ``atan2(|dz|, dy)`` [rad], at the dense samples."""
    return np.arctan2(np.abs(sc.dz), sc.dy)


def _flank_reached(sc: _Scan, steep: np.ndarray, f, i_top: int, *, outward: int) -> float | None:
    """Arc length where a side, going outwards from the top, first reaches and holds the flank.

    ``steep`` is the angle minus the target at the dense samples (>= 0: steep enough);
    ``outward`` is -1 for the gauge side (decreasing ``s``) and +1 for the field side.
    A candidate crossing is accepted when the side stays within ``FLANK_HOLD_TOLERANCE`` of
    the target (``steep >= -FLANK_HOLD_TOLERANCE``) over the next ``FLANK_HOLD_LENGTH`` of
    arc and the data go on that far.
    """
    idx = np.arange(i_top, -1, -1) if outward < 0 else np.arange(i_top, sc.s.size)
    v = steep[idx]
    for j in range(1, idx.size):
        if not (v[j - 1] < 0 <= v[j]):
            continue
        a, b = sorted((int(idx[j - 1]), int(idx[j])))
        s_c = float(brentq(f, sc.s[a], sc.s[b], xtol=_XTOL)) if steep[a] * steep[b] < 0 else float(sc.s[idx[j]])
        s_end = s_c + outward * FLANK_HOLD_LENGTH
        if not (0.0 <= s_end <= sc.length):
            return None  # the data end before the flank is held: no later candidate can do better
        lo, hi = sorted((s_c, s_end))
        hold = (sc.s >= lo) & (sc.s <= hi)
        if np.all(steep[hold] >= -FLANK_HOLD_TOLERANCE):
            return s_c
    return None


def rail_cant(profile: Profile) -> float:
    """Cant of a rail head from the asymmetry of its two flanks [rad].

    Each side's flank angle from the horizontal is the median of the curve's angle
    between :data:`FLANK_WINDOW` (16-24 mm) below the highest point.  An upright EN 13674
    head has equal angles on both sides; a head leaning towards the track centre by ``a``
    has its gauge flank steeper by ``a`` and its field flank flatter by ``a``, so
    ``a = (angle_gauge - angle_field) / 2``, in the sign convention of
    :meth:`Profile.rotated` (``profile.rotated(-rail_cant(profile))`` stands it upright).
    ``MBench_UIC60_v3`` (UIC60 canted 1:40): 88.570° and 85.706°, a = 0.02499 rad =
    atan(1/40.0).

    Raises
    ------
    ProfileError
        A side does not reach 24 mm below the top.
    """
    _need_kind(profile, "rail", "rail_cant")
    sc = _Scan(profile)
    s_top = _top(sc)
    i_top = sc.index(s_top)
    z_top = sc.point(s_top)[1]
    depth = sc.z - z_top
    ang = _side_angle(sc)
    d0, d1 = FLANK_WINDOW
    out = []
    for side, part in (("gauge", slice(0, i_top + 1)), ("field", slice(i_top, sc.s.size))):
        d = depth[part]
        sel = (d >= d0) & (d <= d1)
        if not sel.any() or d.max() < d1:
            raise ProfileError(
                f"{profile.label}: the {side} side of the head does not reach {d1:g} mm below the top; the flank "
                f"angle between {d0:g} and {d1:g} mm, and so the cant, cannot be measured"
            )
        out.append(float(np.median(ang[part][sel])))
    return 0.5 * (out[0] - out[1])


def head_width(
    profile: Profile,
    *,
    flank_inclination: float | None = None,
    angle_tolerance: float = FLANK_ANGLE_TOLERANCE,
    level: bool = False,
) -> float:
    """Nominal head width of an upright rail [mm].

    The lateral distance between the two points, one on each side of the highest
    point, where the side of the head first becomes as steep as the head flank
    inclination 1:n (``|dz/dy| = n``, to within ``angle_tolerance``) going outwards
    from the top, and then holds it: the side stays within ``FLANK_HOLD_TOLERANCE``
    (0.5°) of it over the next ``FLANK_HOLD_LENGTH`` (1 mm) of arc inside the data, so
    a steep spot at the end of the data or a spike is not taken for the flank.  On an
    EN 13674-1 head these are the tangency points of the last arc with the straight
    flank, so the result is the nominal head width (60E1: 71.99962 for the nominal
    72 mm; 54E1 70.00012; 49E1 with its 1:17.2 flank 66.9998, ``docs/standards.md`` §1.2).
    On a measured rail it is the width where the flank proper begins.

    Parameters
    ----------
    profile : Profile
        Rail in the canonical frame.
    flank_inclination : float or None
        ``n`` of the flank inclination 1:n [-].  None: the standard's own for a standard
        rail (:func:`standard_flank_inclination`: 20 for 60E1, 54E1, 60E2, 56E1; 17.2 for
        49E1), else :data:`FLANK_INCLINATION` (1:20, the EN 13674-1 flank, for measured rails).
    angle_tolerance : float
        A side counts as having reached 1:n where its angle from the horizontal is at
        least ``atan(n) - angle_tolerance`` [rad] (:data:`FLANK_ANGLE_TOLERANCE`).
    level : bool
        False (default): the slope is measured in the profile's own frame, so an inclined
        rail must be stood upright first (``Profile.rotated(-a)``).  True: the profile is
        first rotated by ``-rail_cant(profile)`` (flank symmetry, :func:`rail_cant`), so an
        inclined or canted rail gives its head width (``MBench_UIC60_v3``, UIC60 canted 1:40,
        .ban and .prr: both 72.031; the 21/52 UIC60 variant it follows has 72.020 at its
        tangency, ``docs/standards.md`` §1.2).

    Raises
    ------
    ProfileError
        A side never reaches and holds that steepness (an inclined or worn rail, data
        ending above the flank, or a wrong ``flank_inclination``); the message gives both
        flank angles and the cant they imply.
    """
    _need_kind(profile, "rail", "head_width")
    n, _ = _flank_inclination(profile, flank_inclination)
    if not (isinstance(angle_tolerance, (int, float)) and 0 <= angle_tolerance < 0.1):
        raise ProfileError(f"angle_tolerance must be a number of radians in [0, 0.1), got {angle_tolerance!r}")
    if level:
        a = rail_cant(profile)
        if abs(a) > 1e-9:
            profile = profile.rotated(-a, step=f"levelled by {-a:+.6f} rad (flank symmetry, rail_cant)")
    sc = _Scan(profile)
    s_top = _top(sc)
    i_top = sc.index(s_top)
    target = math.atan(n) - angle_tolerance
    steep = _side_angle(sc) - target

    def f(t):
        dy, dz = sc.tangent(t)
        return math.atan2(abs(dz), dy) - target

    sg = _flank_reached(sc, steep, f, i_top, outward=-1)
    sf = _flank_reached(sc, steep, f, i_top, outward=+1)
    if sg is None or sf is None:
        side = "gauge" if sg is None else "field"
        try:
            a = rail_cant(profile)
        except ProfileError:
            hint = "is the rail inclined (rotate it upright, or level=True), worn, or is flank_inclination wrong?"
        else:
            hint = (f"its flank angles imply a cant of {math.degrees(a):+.3f}° (1:{1 / math.tan(abs(a)):.1f}): "
                    "stand it upright (Profile.rotated(-a)) or pass level=True"
                    if abs(a) > math.radians(0.2) else "is the rail worn, or is flank_inclination wrong?")
        raise ProfileError(
            f"{profile.label}: the {side} side of the head never reaches and holds the flank inclination 1:{n:g} "
            f"({math.degrees(math.atan(n)):.2f}°); {hint}"
        )
    return sc.point(sf)[0] - sc.point(sg)[0]


@dataclass(frozen=True)
class RailMeasures(Display):
    """Head measures of a rail profile.

    Attributes
    ----------
    head_width : float
        Width between the points where the sides reach the flank inclination [mm]
        (:func:`head_width`).
    head_width_14mm : float
        Width 14 mm below the highest point [mm] (:func:`head_width_at_depth`).
    gauge_point_y, gauge_point_z : float
        Gauge point at ``depth`` [mm] (:func:`gauge_point`).
    top_y, top_z : float
        Highest point [mm] (:func:`highest_point`).
    depth : float
        Gauge measuring depth used [mm].
    flank_inclination : float
        ``n`` of 1:n used for ``head_width`` [-].
    """

    __repr__ = Display.__repr__  # short, whatever the array sizes (wrprofile._display)

    head_width: float
    head_width_14mm: float
    gauge_point_y: float
    gauge_point_z: float
    top_y: float
    top_z: float
    depth: float
    flank_inclination: float

    def as_dict(self) -> dict[str, float]:
        """Values keyed with unit suffixes (``head_width_mm`` ...)."""
        out = {f"{k}_mm": v for k, v in asdict(self).items() if k != "flank_inclination"}
        out["flank_inclination_1_to_n"] = self.flank_inclination
        return out


def rail_measures(
    profile: Profile, *, depth: float = GAUGE_DEPTH, flank_inclination: float | None = None, level: bool = False
) -> RailMeasures:
    """Head width, width 14 mm below the top, gauge point and highest point of a rail.

    Parameters
    ----------
    profile : Profile
        Upright rail in the canonical frame.
    depth : float
        Gauge measuring depth [mm] (14 mm).
    flank_inclination : float or None
        ``n`` of the flank inclination 1:n for :func:`head_width` [-]; None: the
        standard's own for a standard rail, else 1:20.
    level : bool
        Level the rail by its flank symmetry before the head width (:func:`head_width`).
    """
    profile = _profile_arg(profile, "rail")
    n, _ = _flank_inclination(profile, flank_inclination)
    yt, zt = highest_point(profile)
    yg, zg = gauge_point(profile, depth)
    return RailMeasures(
        head_width=head_width(profile, flank_inclination=n, level=level),
        head_width_14mm=head_width_at_depth(profile, 14.0),
        gauge_point_y=yg,
        gauge_point_z=zg,
        top_y=yt,
        top_z=zt,
        depth=float(depth),
        flank_inclination=n,
    )


# ============================================================================ comparison
FitMode = Literal["none", "translation", "rigid"]
#: Best-fit modes of :func:`compare_profiles`.
FIT_MODES: tuple[str, ...] = ("none", "translation", "rigid")
_FIT_MAXITER = 60


@dataclass(frozen=True, eq=False)
class ProfileComparison(Display):
    """Differences between a profile ``a`` and a profile ``b`` (:func:`compare_profiles`).

    Attributes
    ----------
    overlap : (float, float)
        Common lateral range of the running bands of ``a`` and ``b`` [mm].
    y, z : numpy.ndarray
        The points of ``a`` inside the overlap [mm].
    distance : numpy.ndarray
        Signed normal distance of each point to the smooth curve of ``b`` [mm]:
        positive where ``a`` lies outside the material of ``b`` (above a rail, below a
        wheel in the canonical frame, where ``z`` is down).
    max_distance, rms_distance : float
        Largest and root-mean-square ``|distance|`` [mm].
    area : float
        Area between the two curves over the overlap [mm²].
    area_a_only, area_b_only : float
        Parts of ``area`` where only ``a`` (only ``b``) has material [mm²]; for a worn
        ``a`` and a new ``b``, ``area_b_only`` is the worn area.
    fit : {"none", "translation", "rigid"}
        The best fit that was computed.
    fitted_translation : (float, float)
        ``(dy, dz)`` [mm] of the motion of ``b`` that best matches ``a`` (least squares
        of the normal distances); NaN with ``fit="none"``.  For ``a = b.translated(dy,
        dz)`` it is ``(dy, dz)``.
    fitted_rotation : float
        Rotation of ``b`` about the origin [rad], applied before the translation, in the
        convention of :meth:`Profile.rotated` (positive leans a right rail's head
        towards the track centre); 0 with ``fit="translation"``, NaN with ``"none"``.
    fitted_max_distance, fitted_rms_distance : float
        ``max`` and rms of ``|distance|`` after the fit [mm] (NaN with ``"none"``).
    """

    __repr__ = Display.__repr__  # short, whatever the array sizes (wrprofile._display)

    overlap: tuple[float, float]
    y: np.ndarray
    z: np.ndarray
    distance: np.ndarray
    max_distance: float
    rms_distance: float
    area: float
    area_a_only: float
    area_b_only: float
    fit: str = "none"
    fitted_translation: tuple[float, float] = (math.nan, math.nan)
    fitted_rotation: float = math.nan
    fitted_max_distance: float = math.nan
    fitted_rms_distance: float = math.nan

    def to_dataframe(self):
        """Per-point table: ``y_mm``, ``z_mm``, ``normal_distance_mm`` (pandas imported here)."""
        import pandas as pd

        return pd.DataFrame({"y_mm": self.y, "z_mm": self.z, "normal_distance_mm": self.distance})


class _Projector:
    """Signed normal distance of points to the smooth curve of a profile."""

    def __init__(self, b: Profile):
        self.b = b
        self.sc = _Scan(b)
        self.tree = cKDTree(np.column_stack((self.sc.y, self.sc.z)))
        self.air = 1.0 if b.kind == "wheel" else -1.0  # air side: +z for a wheel, -z for a rail

    def __call__(self, py: np.ndarray, pz: np.ndarray, s0: np.ndarray | None = None):
        """Foot parameter ``s``, foot point, unit air-side normal and signed distance.

        ``s0``: foot parameters of nearby points (the previous iteration of a fit) to start
        Newton's method from instead of the nearest point of the dense scan.
        """
        b, sc = self.b, self.sc
        if s0 is None:
            _, k = self.tree.query(np.column_stack((py, pz)))
            s = sc.s[k].copy()
        else:
            s = np.array(s0, dtype=float)
        for _ in range(8):  # Newton on g(s) = (C(s) - P) . C'(s) = 0
            cy, cz, d1y, d1z, d2y, d2z = b.curve_jet(s)
            ey, ez = cy - py, cz - pz
            g = ey * d1y + ez * d1z
            h = d1y**2 + d1z**2 + ey * d2y + ez * d2z
            step = np.where(h > 0, g / np.where(h > 0, h, 1.0), 0.0)
            step = np.clip(step, -2 * _SCAN_DS, 2 * _SCAN_DS)
            s = np.clip(s - step, 0.0, sc.length)
            if np.max(np.abs(step), initial=0.0) < 1e-13:
                break
        cy, cz, ty, tz, _, _ = b.curve_jet(s)
        tn = np.hypot(ty, tz)
        # unit normal towards the air side: (-t_z, t_y) for a wheel, (t_z, -t_y) for a rail
        ny, nz = -self.air * tz / tn, self.air * ty / tn
        return s, cy, cz, ny, nz, (py - cy) * ny + (pz - cz) * nz


def _rot(angle: float, y, z):
    """The rotation of :meth:`Profile.rotated` about the origin."""
    c, s = math.cos(angle), math.sin(angle)
    return y * c + z * s, -y * s + z * c


def _fit(proj: _Projector, py: np.ndarray, pz: np.ndarray, mode: str, label: str, tol: float = 1e-11):
    """Gauss-Newton fit of the motion ``X -> R(theta) X + t`` of ``b`` to the points of ``a``.

    The distance of ``P`` to the moved ``b`` equals the distance of ``R(theta)^-1 (P - t)``
    to ``b``.  A further small motion ``dX = dt + dtheta (X_z, -X_y)`` of the moved curve
    changes it by ``-n_m . dX`` (``n_m`` the moved normal), which gives the Jacobian.
    Points whose foot is an end of ``b`` are left out.  Converged when a step moves by less
    than ``tol`` [mm, rad].
    """
    t = np.zeros(2)
    theta = 0.0
    s = None  # foot parameters of the last iteration: Newton starts there once the motion is small
    for _ in range(_FIT_MAXITER):
        qy, qz = _rot(-theta, py - t[0], pz - t[1])
        s, cy, cz, ny, nz, d = proj(qy, qz, s)
        inner = (s > 0.0) & (s < proj.sc.length)
        if inner.sum() < 3:
            raise ProfileError(f"{label}: the best fit moved the profiles apart (no overlapping points left)")
        nmy, nmz = _rot(theta, ny, nz)
        cmy, cmz = _rot(theta, cy, cz)
        cmy, cmz = cmy + t[0], cmz + t[1]
        cols = [nmy, nmz] + ([nmy * cmz - nmz * cmy] if mode == "rigid" else [])
        J = np.column_stack(cols)[inner]
        delta, _, rank, _ = np.linalg.lstsq(J, d[inner], rcond=None)
        if rank < J.shape[1]:
            raise ProfileError(f"{label}: the profiles have too little shape in the overlap for a {mode} fit")
        dth = float(delta[2]) if mode == "rigid" else 0.0
        ty, tz = _rot(dth, t[0], t[1])
        t = np.array([ty + delta[0], tz + delta[1]])
        theta += dth
        if np.max(np.abs(delta)) < tol:
            break
        if np.max(np.abs(delta)) > 0.25:  # a large step (Newton moves a foot by 8 x 0.04 mm at most): search afresh
            s = None
    else:
        raise ProfileError(f"{label}: the {mode} fit did not converge in {_FIT_MAXITER} iterations")
    qy, qz = _rot(-theta, py - t[0], pz - t[1])
    d = proj(qy, qz)[5]
    return (float(t[0]), float(t[1])), theta, d


def compare_profiles(a: Profile, b: Profile, *, fit: FitMode = "translation") -> ProfileComparison:
    """Normal distances and area between two profiles of the same kind.

    Parameters
    ----------
    a, b : Profile
        Two wheels or two rails in the canonical frame.  Distances are measured from
        the points of ``a`` to the smooth curve of ``b``.
    fit : {"none", "translation", "rigid"}
        Also find the motion of ``b`` (translation, or rotation about the origin and
        translation) that minimises the squared normal distances of the points of
        ``a`` (Gauss-Newton), and the distances after it.  The other results are for
        the profiles as given.

    Returns
    -------
    ProfileComparison
        Over the overlap of the two running bands (where both are graphs ``z(y)``).
        Each foot point is found on a dense scan of ``b`` and refined by Newton's
        method on the projection condition, exact to 1e-9 mm on the spline.  The area
        is that of the polygons enclosed by the two curves (sampled at 0.02 mm arc
        length) and the vertical closing lines at the ends of the overlap (shapely
        noding and polygonisation, so crossing curves give several lobes).

    Raises
    ------
    ProfileKindError
        A wheel compared with a rail.
    ProfileError
        The lateral ranges do not overlap; unknown ``fit``; a fit that cannot be
        determined (too little shape) or does not converge.
    """
    a, b = _profile_arg(a), _profile_arg(b)
    import shapely

    if fit not in FIT_MODES:
        raise ProfileError(f"fit must be one of {FIT_MODES}, got {fit!r}")
    if a.kind != b.kind:
        raise ProfileKindError(f"cannot compare the {a.kind} {a.label} with the {b.kind} {b.label}")
    (a0, a1), (b0, b1) = a.band, b.band
    y0, y1 = max(a0, b0), min(a1, b1)
    if not y1 - y0 > 1e-6:
        raise ProfileError(
            f"{a.label} (y {a0:.3f}..{a1:.3f} mm) and {b.label} (y {b0:.3f}..{b1:.3f} mm) have no common lateral range"
        )
    proj = _Projector(b)
    m = (a.y >= y0) & (a.y <= y1)
    py, pz = a.y[m], a.z[m]
    dist = proj(py, pz)[5]

    def piece(p: Profile, sc: _Scan) -> np.ndarray:
        s0, s1 = (float(v) for v in p.s_at(np.array([y0, y1])))
        inner = sc.s[(sc.s > s0) & (sc.s < s1)]
        ss = np.concatenate(([s0], inner, [s1]))
        yy, zz = p.curve(ss)
        return np.column_stack((yy, zz))

    ca, cb = piece(a, _Scan(a)), piece(b, proj.sc)
    lines = shapely.MultiLineString([ca, cb, np.array([ca[0], cb[0]]), np.array([ca[-1], cb[-1]])])
    faces = shapely.get_parts(shapely.polygonize(shapely.get_parts(shapely.node(lines))))
    area_a = area_b = 0.0
    for poly in faces:
        ar = float(poly.area)
        if ar <= 0.0:
            continue
        rp = shapely.get_coordinates(poly.point_on_surface())[0]
        # the material of a lies at z < z_a(y) for a wheel, at z > z_a(y) for a rail
        za = float(a.z_at(rp[0]))
        if (rp[1] < za) if a.kind == "wheel" else (rp[1] > za):
            area_a += ar
        else:
            area_b += ar
    absd = np.abs(dist)
    extra = {}
    if fit != "none" and py.size:
        tr, rot, dfit = _fit(proj, py, pz, fit, f"{a.label} vs {b.label}")
        extra = {
            "fitted_translation": tr,
            "fitted_rotation": rot,
            "fitted_max_distance": float(np.abs(dfit).max()),
            "fitted_rms_distance": float(np.sqrt(np.mean(dfit**2))),
        }
    return ProfileComparison(
        overlap=(float(y0), float(y1)),
        y=py.copy(),
        z=pz.copy(),
        distance=dist,
        max_distance=float(absd.max()) if absd.size else 0.0,
        rms_distance=float(np.sqrt(np.mean(dist**2))) if absd.size else 0.0,
        area=area_a + area_b,
        area_a_only=area_a,
        area_b_only=area_b,
        fit=fit,
        **extra,
    )


# ============================================================================ cant of a measured rail
#: Depth below the top of the head over which :func:`estimate_rail_cant` fits the nominal head [mm]
#: (the head proper: below it a measurement may reach the web or the gauge's own supports).
CANT_FIT_DEPTH = 30.0
#: Arc-length spacing of the points of the smooth rail curve fitted by :func:`estimate_rail_cant` [mm].
CANT_SAMPLE_SPACING = 0.4
#: Rail heads :func:`estimate_rail_cant` tries (EN 13674-1 and the UIC60 21/52 variant).
#: Largest rms distance [mm] of a head fit that still estimates a cant, and the largest cant
#: [deg] believed: a worse fit is not a rail head of the known family (a circular test head,
#: a badly worn or mis-scaled file), and its rotation says nothing about the data's cant.
#: The measured heads here fit to 0.16 mm (worn ``avg_HR.BAN``) and 1.3 mm (``uic60_true.prr``, the
#: older UIC 60 drawing against UIC60-21/52); the circular test head ``circ_r300.prr`` to 21 mm.
#: A project choice.
CANT_MAX_RMS_MM = 1.5
CANT_MAX_DEG = 10.0
CANT_REFERENCES: tuple[str, ...] = ("60E1", "UIC60-21/52", "54E1", "60E2", "49E1", "56E1")


@dataclass(frozen=True)
class CantEstimate(Display):
    """The cant of a measured rail read from a fit of a nominal head (:func:`estimate_rail_cant`).

    Attributes
    ----------
    angle : float
        Rotation of the upright nominal head that best matches the data [rad], in the
        convention of :meth:`Profile.rotated` (positive: the head leans towards the track
        centre; ``atan(1/40)`` for data measured in a 1:40 track position).
    reference : str
        The standard head that fits best.
    rms, max : float
        Normal distances of the points used after the fit [mm].
    n_points, n_used : int
        Points of the head sampled and points kept by the trimmed fit (worn parts, which no
        nominal head matches, are left out).
    """

    __repr__ = Display.__repr__  # short, whatever the array sizes (wrprofile._display)

    angle: float
    reference: str
    rms: float
    max: float
    n_points: int
    n_used: int

    @property
    def degrees(self) -> float:
        """:attr:`angle` in degrees."""
        return math.degrees(self.angle)

    def describe(self) -> str:
        """One line: the cant as an angle and a ratio, the head fitted and the residual."""
        ratio = f"1:{1.0 / math.tan(abs(self.angle)):.1f}" if abs(self.degrees) >= 0.01 else "upright"
        return (f"cant {self.degrees:+.3f}° ({ratio}) from a rigid fit of the nominal {self.reference} head "
                f"({self.n_used} of {self.n_points} points within {CANT_FIT_DEPTH:g} mm of the top, rms "
                f"{self.rms:.3f} mm)")


@functools.lru_cache(maxsize=None)
def _standard_projector(name: str) -> "_Projector":
    from wrprofile.standards import standard_profile

    return _Projector(standard_profile(name))


def estimate_rail_cant(profile: Profile, *, references: tuple[str, ...] = CANT_REFERENCES,
                       depth: float = CANT_FIT_DEPTH) -> CantEstimate:
    """Cant of a measured rail: the rotation of the closest nominal head that fits the data.

    Each upright standard head of ``references`` is fitted to the points of the smooth
    curve within ``depth`` below the top (0.4 mm apart) by a rigid motion — rotation about
    the origin and translation, least squares of the normal distances (the Gauss-Newton fit
    of :func:`compare_profiles`, ``fit="rigid"``) — trimmed twice: points further than
    3 robust standard deviations (1.4826 × the median absolute distance, at least 0.02 mm)
    from the fitted head are left out and the fit repeated, so a worn gauge corner does
    not tilt it.  The head with the smallest rms wins; its rotation is the cant.  This is
    the first of the two readings the literature uses for the inclination of a measured
    rail (the other, the line through the two head-width points, needs both flanks, which
    MiniProf rail measurements often do not reach on the field side).  Unlike
    :func:`rail_cant` (flank asymmetry 16-24 mm below the top) it works on data that
    stop near the top on one side (``avg_HR.BAN``).

    Raises
    ------
    ProfileError
        Fewer than 20 points within ``depth`` of the top, or no head could be fitted.
    """
    _need_kind(profile, "rail", "estimate_rail_cant")
    key = (profile.content_key, tuple(references), float(depth))
    if key not in _CANT_CACHE:
        if len(_CANT_CACHE) > 64:
            _CANT_CACHE.clear()
        _CANT_CACHE[key] = _estimate_rail_cant(profile, references, depth)
    return _CANT_CACHE[key]


_CANT_CACHE: dict = {}
#: Convergence of the head fits of :func:`estimate_rail_cant` [mm, rad]: 1e-7 rad is 6e-6°,
#: far below the 0.1° the decision needs.
_CANT_FIT_TOL = 1e-7
#: A head fit that turns the head beyond this is abandoned [deg]: no cant beyond
#: ``CANT_MAX_DEG`` is accepted, and a fit that has turned three times as far does not come back.
_CANT_GIVE_UP_DEG = 30.0
#: ... or moves it further than this from the data [mm] (the data are aligned on the rail's centre
#: line and top, ``wrprofile.convention.align_rail``).
_CANT_GIVE_UP_MM = 50.0
#: Newton's method for the foot points of the head fits stops at steps below this [mm].
_CANT_FOOT_TOL = 1e-10


def _estimate_rail_cant(profile: Profile, references: tuple[str, ...], depth: float) -> CantEstimate:
    _, z_top = highest_point(profile)
    total = profile.arc_length[-1]
    s = np.linspace(0.0, total, max(int(total / CANT_SAMPLE_SPACING) + 1, 50))
    py, pz = profile.curve(s)
    keep = pz - z_top <= depth
    py, pz = py[keep], pz[keep]
    if py.size < 20:
        raise ProfileError(f"{profile.label}: only {py.size} points within {depth:g} mm of the top; the cant cannot "
                           "be estimated")
    heads = _heads(tuple(references))
    K, n = len(references), py.size
    errors: list = [None] * K
    use = np.ones((K, n), dtype=bool)
    t = np.zeros((K, 2))
    theta = np.zeros(K)
    d = np.zeros((K, n))
    feet = None
    for rnd in range(2):
        t, theta, d, errors, feet = heads.fit(py, pz, use, t, theta, errors, profile.label, feet)
        if rnd == 1:
            break
        # trim: points further than 3 robust standard deviations from the fitted head are left out
        for k in range(K):
            if errors[k] is not None:
                continue
            scale = max(1.4826 * float(np.median(np.abs(d[k][use[k]]))), 0.02 / 3.0)
            use[k] = np.abs(d[k]) <= 3.0 * scale
            if use[k].sum() < 20:
                errors[k] = f"{profile.label}: too few points match the {references[k]} head"
    best = None
    for k, name in enumerate(references):
        if errors[k] is not None:
            continue
        dk = d[k][use[k]]
        rms = float(np.sqrt(np.mean(dk**2)))
        if best is None or rms < best.rms:
            best = CantEstimate(float(theta[k]), name, rms, float(np.abs(dk).max()), int(n), int(use[k].sum()))
    if best is None and any(e and ("beyond" in e or "apart (by" in e) for e in errors):
        raise ProfileError(f"{profile.label}: the head matches no nominal head (the fits turn or move it beyond "
                           f"{_CANT_GIVE_UP_DEG:g}° or {_CANT_GIVE_UP_MM:g} mm; a cant is estimated only for rms <= "
                           f"{CANT_MAX_RMS_MM:g} mm and |cant| <= {CANT_MAX_DEG:g}°)")
    if best is None:
        raise ProfileError(f"{profile.label}: no nominal head could be fitted to estimate the cant "
                           f"({next(e for e in errors if e)})")
    if best.rms > CANT_MAX_RMS_MM or abs(best.degrees) > CANT_MAX_DEG:
        raise ProfileError(
            f"{profile.label}: the head matches no nominal head (best {best.reference}: rms {best.rms:.3f} mm, "
            f"rotation {best.degrees:+.2f}°; a cant is estimated only for rms <= {CANT_MAX_RMS_MM:g} mm and "
            f"|cant| <= {CANT_MAX_DEG:g}°)")
    return best


_HEADS: dict = {}


def _heads(references: tuple[str, ...]) -> "_Heads":
    """The nominal heads of ``references``, prepared once per process."""
    if references not in _HEADS:
        _HEADS[references] = _Heads(references)
    return _HEADS[references]


class _Heads:
    """Several standard rail heads fitted to the same points at once (:func:`estimate_rail_cant`).

    The rigid Gauss-Newton fit of :func:`_fit` (foot points by Newton's method on the
    projection condition from the nearest point of a dense scan, normal distances, the
    motion ``X -> R(θ) X + t``) run for every head in the same array operations: the heads'
    spline pieces are stacked, so one evaluation serves all of them.
    """

    def __init__(self, references: tuple[str, ...]):
        self.names = references
        self.projs = [_standard_projector(name) for name in references]
        starts, coefs, first, last, offset, length = [], [], [], [], [], []
        off = 0.0
        count = 0
        for p in self.projs:
            x, _, c = p.b._pp
            starts.append(x[:-1] + off)
            coefs.append(c)
            first.append(count)
            count += x.size - 1
            last.append(count - 1)
            offset.append(off)
            length.append(p.sc.length)
            off += float(x[-1]) + 1000.0
        self.starts = np.concatenate(starts)
        self.c = np.concatenate(coefs)
        self.first, self.last = np.array(first)[:, None], np.array(last)[:, None]
        self.offset = np.array(offset)[:, None]
        self.length = np.array(length)[:, None]
        self.air = -1.0  # rails: the air side is -z

    def jet(self, s, rows):
        """``(y, z, y', z', y'', z'')`` of the heads ``rows`` at their own arc lengths ``s`` (k, n)."""
        g = s + self.offset[rows]
        i = np.clip(np.searchsorted(self.starts, g, side="right") - 1, self.first[rows], self.last[rows])
        u = g - self.starts[i]
        k = self.c[i]
        y3, y2, y1, y0, z3, z2, z1, z0 = (k[..., j] for j in range(8))
        return (((y3 * u + y2) * u + y1) * u + y0, ((z3 * u + z2) * u + z1) * u + z0,
                (3.0 * y3 * u + 2.0 * y2) * u + y1, (3.0 * z3 * u + 2.0 * z2) * u + z1,
                6.0 * y3 * u + 2.0 * y2, 6.0 * z3 * u + 2.0 * z2)

    def project(self, qy, qz, rows, s=None, cold=None, reach=None):
        """Foot ``s``, foot point, unit air-side normal and signed distance of ``(qy, qz)`` (k, n)
        on the heads ``rows``; Newton's method from ``s`` or, where ``s`` is None or ``cold`` (k,)
        is True, from the nearest scan point.  ``reach`` (k,): how far a foot may have moved
        since ``s`` [mm] (the Newton steps are limited to it, at least 2 scan steps)."""
        s = np.empty(qy.shape) if s is None else np.array(s, dtype=float)
        for m, k in enumerate(rows):
            if cold is None or cold[m]:
                p = self.projs[k]
                _, idx = p.tree.query(np.column_stack((qy[m], qz[m])))
                s[m] = p.sc.s[idx]
        length = self.length[rows]
        clip = np.full((len(rows), 1), 2 * _SCAN_DS)
        if reach is not None:
            clip = np.maximum(clip, np.where(cold, 0.0, reach)[:, None] if cold is not None else reach[:, None])
        for _ in range(8):  # Newton on g(s) = (C(s) - P) . C'(s) = 0
            cy, cz, d1y, d1z, d2y, d2z = self.jet(s, rows)
            ey, ez = cy - qy, cz - qz
            g = ey * d1y + ez * d1z
            h = d1y**2 + d1z**2 + ey * d2y + ez * d2z
            step = np.where(h > 0, g / np.where(h > 0, h, 1.0), 0.0)
            step = np.clip(step, -clip, clip)
            s = np.clip(s - step, 0.0, length)
            if np.max(np.abs(step), initial=0.0) < _CANT_FOOT_TOL:
                break
        cy, cz, ty, tz, _, _ = self.jet(s, rows)
        tn = np.hypot(ty, tz)
        ny, nz = -self.air * tz / tn, self.air * ty / tn
        return s, cy, cz, ny, nz, (qy - cy) * ny + (qz - cz) * nz

    def fit(self, py, pz, use, t, theta, errors, label, feet=None):
        """Rigid fits of all heads (those without an error) to the points ``use`` (K, n), from
        the motions ``t`` (K, 2), ``theta`` (K,) and the foot parameters ``feet`` (K, n; None:
        search them); returns the motions, the normal distances of all points, the errors and
        the feet.  A head whose step is below ``_CANT_FIT_TOL`` stops."""
        K, n = len(self.names), py.size
        t, theta, errors = t.copy(), theta.copy(), list(errors)
        active = np.array([e is None for e in errors])
        cold = np.full(K, feet is None)
        feet = np.zeros((K, n)) if feet is None else feet.copy()
        reach = np.zeros(K)
        extent = float(np.max(np.hypot(py, pz)))  # a rotation dθ moves a point by at most extent·dθ
        for _ in range(_FIT_MAXITER):
            rows = np.flatnonzero(active)
            if rows.size == 0:
                break
            c, sn = np.cos(theta[rows])[:, None], np.sin(theta[rows])[:, None]
            dy, dz = py[None, :] - t[rows, :1], pz[None, :] - t[rows, 1:]
            qy, qz = dy * c - dz * sn, dy * sn + dz * c  # _rot(-theta, P - t)
            s, cy, cz, ny, nz, d = self.project(qy, qz, rows, feet[rows], cold[rows], reach[rows])
            feet[rows] = s
            cold[rows] = False
            inner = (s > 0.0) & (s < self.length[rows]) & use[rows]
            nmy, nmz = ny * c + nz * sn, -ny * sn + nz * c  # _rot(theta, n)
            cmy, cmz = cy * c + cz * sn + t[rows, :1], -cy * sn + cz * c + t[rows, 1:]
            J = np.stack((nmy, nmz, nmy * cmz - nmz * cmy), axis=-1)
            # the least-squares steps of all heads from their normal equations (J well conditioned:
            # cond(JᵀJ) = cond(J)², about 1e6 for a head); a rank-deficient J as in numpy's lstsq
            Jw = J * inner[..., None]
            A = np.einsum("kni,knj->kij", Jw, J)
            b = np.einsum("kni,kn->ki", Jw, d)
            ev = np.linalg.eigvalsh(A)
            ok = ev[:, 0] > ev[:, -1] * (np.finfo(float).eps * n) ** 2
            steps = np.zeros((rows.size, 3))
            if ok.any():
                steps[ok] = np.linalg.solve(A[ok], b[ok][..., None])[..., 0]
            counts = inner.sum(axis=1)
            for m, k in enumerate(rows):
                name = self.names[k]
                if counts[m] < 3:
                    errors[k] = f"{label} vs {name}: the best fit moved the profiles apart (no overlapping points left)"
                    active[k] = False
                    continue
                delta = steps[m]
                if not ok[m]:
                    errors[k] = f"{label} vs {name}: the profiles have too little shape in the overlap for a rigid fit"
                    active[k] = False
                    continue
                dth = float(delta[2])
                ty, tz = _rot(dth, t[k, 0], t[k, 1])
                t[k] = (ty + delta[0], tz + delta[1])
                theta[k] += dth
                step = float(np.max(np.abs(delta)))
                if step < _CANT_FIT_TOL:
                    active[k] = False
                elif float(np.hypot(*t[k])) > _CANT_GIVE_UP_MM:
                    errors[k] = f"{label} vs {name}: the best fit moved the profiles apart (by {np.hypot(*t[k]):.0f} mm)"
                    active[k] = False
                elif abs(theta[k]) > math.radians(_CANT_GIVE_UP_DEG):
                    errors[k] = (f"{label} vs {name}: the fit turned the head by {math.degrees(theta[k]):+.0f}°, beyond "
                                 f"{_CANT_GIVE_UP_DEG:g}°")
                    active[k] = False
                # how far the feet can move with this step: Newton may go as far
                reach[k] = 2.0 * (math.hypot(delta[0], delta[1]) + extent * abs(dth))
        else:
            for k in np.flatnonzero(active):
                errors[k] = f"{label} vs {self.names[k]}: the rigid fit did not converge in {_FIT_MAXITER} iterations"
        rows = np.arange(K)
        c, sn = np.cos(theta)[:, None], np.sin(theta)[:, None]
        dy, dz = py[None, :] - t[:, :1], pz[None, :] - t[:, 1:]
        feet, *_, d = self.project(dy * c - dz * sn, dy * sn + dz * c, rows, feet, cold, reach)
        return t, theta, d, errors, feet


