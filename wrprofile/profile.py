"""The validated, immutable :class:`Profile` and its smooth curve.

A profile is a wheel or rail cross-section in the **canonical frame** of
``docs/conventions.md`` (``docs/methods.md`` §1.1):

* wheel (described as a right-hand wheel): ``y`` [mm] lateral, 0 at the taping line,
  positive towards the field side, flange at negative ``y``, flange back at ``y = -70``;
  ``z`` [mm] radial, positive downwards (towards a larger radius), ``r = r0 + z``;
* rail (described as a right-hand upright rail): ``y`` [mm] from the head centre line,
  positive towards the field side (gauge face at negative ``y``); ``z`` [mm] positive
  downwards, 0 at the top of the head.

Points run along the curve from the flange back (wheel) or the gauge side (rail)
towards the field side.  A left-hand profile is stored in the same canonical
(right-hand) description; its ``side`` only records where it is used.  The wheelset
assembly mirrors it (``y -> -y``) into the track frame.

The smooth curve is parametrised by arc length ``s`` (chord length of the points), so
fold-backs (a flange back that overhangs) are allowed.  Its two coordinate functions
``y(s)`` and ``z(s)`` are

* interpolating cubic splines for analytic (standard) profiles, which are sampled
  densely from their exact definition; and
* a parametric cubic smoothing spline for measured profiles at the **noise level** (the
  discrepancy principle, :func:`noise_level_fit`): a knot at every point, the least
  third-derivative jumps (Dierckx's smoothness measure) such that the squared normal
  distances between the points and the curve sum to ``m (τ σ̂)²``, with σ̂ =
  :attr:`Profile.noise_mm` the normal measurement noise estimated robustly from the points
  themselves (:func:`normal_noise_level`) and τ = ``DISCREPANCY_TAU`` = 1.1; clean data
  (noise below ``EXACT_NOISE`` = 1e-9 mm) are interpolated.
  Generalised cross-validation (``smoothing="gcv"``) and a fixed ``lam`` of
  ``scipy.interpolate.make_smoothing_spline`` are options.
  The strength, the residual and the noise are reported (``smoothing_description``,
  ``smoothing_info``).

Over the *running band* (the longest stretch of the curve on which ``y`` increases) the
profile is also a graph ``z(y)``; ``z_at``, ``slope`` and ``curvature`` evaluate it.
"""

from __future__ import annotations

import copy
import math
from dataclasses import dataclass, field, replace
from functools import cached_property
from typing import Literal

import numpy as np
from scipy.interpolate import BSpline, CubicSpline, make_smoothing_spline

from wrprofile._display import Display
from wrprofile.errors import ProfileError, UnitError
from wrprofile._arrays import readonly as _frozen

__all__ = [
    "Kind",
    "Side",
    "Provenance",
    "Profile",
    "KINDS",
    "SIDES",
    "MIN_POINTS",
    "noise_level",
    "normal_noise_level",
    "noise_level_fit",
    "EXACT_NOISE",
    "zigzag_points",
    "noise_reversals",
    "NOISE_REVERSAL_SIGMAS",
]

Kind = Literal["wheel", "rail"]
Side = Literal["right", "left"]
KINDS: tuple[str, ...] = ("wheel", "rail")
SIDES: tuple[str, ...] = ("right", "left")

#: Fewest points a profile may have.
MIN_POINTS = 10
#: Two consecutive points closer than this are "repeated" [mm].
REPEAT_TOL = 1e-6
#: Consecutive segments turning by more than this are a zig-zag [deg].
ZIGZAG_ANGLE_DEG = 150.0
#: A reversal of the point list (a zig-zag) is measurement noise when the displacement that
#: undoes it is within this many standard deviations of the noise difference of two points,
#: ``NOISE_REVERSAL_SIGMAS * sqrt(2) * noise`` (:func:`noise_reversals`).
NOISE_REVERSAL_SIGMAS = 5.0
#: Admissible overall size of a profile in millimetres (CONTACT's 5-500 mm check,
#: ``docs/formats.md`` §3.1 (iv)) [mm].
SIZE_RANGE_MM = (5.0, 500.0)
#: Arc-length step of the dense table behind ``z(y)`` [mm].
_DENSE_DS = 0.01


@dataclass(frozen=True)
class Provenance:
    """Where a profile came from and what was done to it.

    Parameters
    ----------
    source : str
        Citation of the definition or description of the data (standard clause,
        file comment, ...).
    file : str or None
        Path of the file it was read from.
    format : str or None
        File format name (``"csv"``, ``"miniprof"``, ``"simpack"``, ...).
    steps : tuple of str
        Every conversion applied on the way to the canonical frame, in order.
    facts : tuple of (str, str)
        What the file's header says about the measured object, as ``(key, value)``
        pairs: ``wheel_diameter_mm`` (the wheel diameter at the taping line, which sets
        r0 of that wheel in a wheelset, :func:`wrprofile.assembly.r0_from_header`),
        ``stock``, ``vehicle``, ``axle``, ``wheel_id``, ``side`` (identifiers, as written),
        ``measured_at`` (date and time of the measurement, ISO 8601).  Every writer writes
        them back (MiniProf under its keys, the CSV sidecar, SIMPACK and KPF as ``fact``
        comment lines), so they survive a round trip.
    """

    source: str = ""
    file: str | None = None
    format: str | None = None
    steps: tuple[str, ...] = ()
    facts: tuple[tuple[str, str], ...] = ()

    def fact(self, key: str, default: str | None = None) -> str | None:
        """The value of a header fact (:attr:`facts`), or ``default``."""
        for k, v in self.facts:
            if k == key:
                return v
        return default

    def with_step(self, *steps: str) -> "Provenance":
        """Return a copy with ``steps`` appended."""
        return replace(self, steps=self.steps + tuple(steps))

    def label(self) -> str:
        """Short human label: the file name or the source."""
        return self.file or self.source or "<profile>"


@dataclass(frozen=True, eq=False)
class Profile(Display):
    """A wheel or rail profile in the canonical frame, validated on construction.

    Parameters
    ----------
    name : str
        Profile name (``"S1002"``, ``"60E1"``, the file stem for measured data).
    y, z : array_like
        Point coordinates in the canonical frame [mm], ordered along the curve from the
        flange back (wheel) or gauge side (rail) to the field side.
    kind : {"wheel", "rail"}
    side : {"right", "left"}
        Where the profile is used; the coordinates are the canonical (right-hand)
        description in either case.
    provenance : Provenance
        Source and every conversion applied.
    smoothing : float, "gcv" or None
        Smoothing-spline parameter ``lam`` of ``make_smoothing_spline`` for both
        coordinate functions.  ``None`` (default) fits measured data at their noise
        level (:func:`noise_level_fit`: the squared normal distances between points and
        curve sum to ``m (τ σ̂)²``, σ̂ = :attr:`noise_mm`, τ = 1.1) and interpolates analytic
        profiles; ``"gcv"`` uses generalised cross-validation; ``0`` interpolates.
    analytic : bool
        True for points sampled from an exact definition (standards); such profiles
        are interpolated, never smoothed.

    Raises
    ------
    ProfileError
        Non-finite values, fewer than ``MIN_POINTS`` points, repeated or zig-zag
        points, a self-intersecting curve, or reversed point order.
    UnitError
        An overall size outside 5-500 mm (metres given for millimetres).
    """

    name: str
    y: np.ndarray
    z: np.ndarray
    kind: Kind = "wheel"
    side: Side = "right"
    provenance: Provenance = field(default_factory=Provenance)
    smoothing: float | None = None
    analytic: bool = False

    def __post_init__(self):
        object.__setattr__(self, "y", _frozen(self.y))
        object.__setattr__(self, "z", _frozen(self.z))
        _validate_points(self.y, self.z, self.kind, self.side, self.label, self.analytic)
        if self.smoothing not in (None, "gcv") and not (
            isinstance(self.smoothing, (int, float)) and np.isfinite(self.smoothing) and self.smoothing >= 0
        ):
            raise ProfileError(
                f"{self.label}: smoothing must be a non-negative number or None (automatic), got {self.smoothing!r}"
            )

    # ------------------------------------------------------------------ basics
    @property
    def label(self) -> str:
        """Name and file, for messages."""
        f = self.provenance.file
        return f"{self.name} ({f})" if f and f != self.name else self.name

    @property
    def n_points(self) -> int:
        """Number of points."""
        return int(self.y.size)

    def __repr__(self) -> str:
        return (
            f"Profile({self.name!r}, kind={self.kind!r}, side={self.side!r}, n_points={self.n_points}, "
            f"y=[{self.y.min():.3f}, {self.y.max():.3f}] mm)"
        )

    def with_side(self, side: Side) -> "Profile":
        """The same canonical profile used on the other side (no coordinate change)."""
        if side not in SIDES:
            raise ProfileError(f"side must be one of {SIDES}, got {side!r}")
        if side == self.side:
            return self
        # same points, same curve: no second validation of the points (2-3 ms for a measured
        # profile, twice per fleet pair), and the (possibly expensive) spline fit and every
        # cached property are shared - none depends on the side
        return self._copy(side=side)

    def _copy(self, **changes) -> "Profile":
        """A copy with ``changes`` that skips the validation of the points (internal).

        For points valid by construction only: the same points (other side, provenance or
        name), or the same points translated by a finite offset (every check of
        :func:`_validate_points` is invariant under a translation).  The cached properties
        are shared when the points are unchanged and dropped otherwise.
        """
        out = copy.copy(self)
        if "y" in changes or "z" in changes:
            for key in _CACHED_PROPERTIES:
                out.__dict__.pop(key, None)
        for key, value in changes.items():
            object.__setattr__(out, key, _frozen(value) if key in ("y", "z") else value)
        return out

    def with_points(self, y, z, *steps: str, name: str | None = None) -> "Profile":
        """A new profile with other points and ``steps`` added to the provenance."""
        return replace(
            self, y=y, z=z, name=name or self.name, provenance=self.provenance.with_step(*steps)
        )

    def translated(self, dy: float = 0.0, dz: float = 0.0) -> "Profile":
        """The profile shifted by ``(dy, dz)`` [mm] (recorded in the provenance)."""
        return self.with_points(self.y + dy, self.z + dz, f"translated by dy={dy:+.6g} mm, dz={dz:+.6g} mm")

    def rotated(self, angle: float, *, centre: tuple[float, float] = (0.0, 0.0), step: str | None = None) -> "Profile":
        """The profile rotated by ``angle`` [rad] about ``centre`` [mm].

        Positive ``angle`` maps ``(y, z)`` to ``(y cos a + z sin a, -y sin a + z cos a)``
        about the centre: for a right rail in the canonical frame this leans the head
        towards the track centre (``docs/methods.md`` §1.3).
        """
        c, s = math.cos(angle), math.sin(angle)
        y0, z0 = centre
        dy, dz = self.y - y0, self.z - z0
        yn = y0 + dy * c + dz * s
        zn = z0 - dy * s + dz * c
        return self.with_points(yn, zn, step or f"rotated by {angle:+.9g} rad about ({y0:g}, {z0:g})")

    # ------------------------------------------------------------------ the curve
    @cached_property
    def content_key(self) -> tuple:
        """Hashable identity of the curve (points, smoothing, analytic flag) for caches."""
        import hashlib

        return (hashlib.sha1(self.y.tobytes() + self.z.tobytes()).hexdigest(), self.smoothing, self.analytic)

    @cached_property
    def arc_length(self) -> np.ndarray:
        """Chord-length parameter ``s`` of the points [mm], starting at 0."""
        d = np.hypot(np.diff(self.y), np.diff(self.z))
        return np.concatenate(([0.0], np.cumsum(d)))

    @cached_property
    def _splines(self):
        noise = 0.0 if (self.analytic or self.smoothing is not None) else self.noise_mm
        return _fit_curve(self.arc_length, self.y, self.z, self.smoothing, self.analytic, noise)

    @cached_property
    def noise_mm(self) -> float:
        """Estimated measurement noise of the points normal to the curve [mm].

        0.0 for analytic (standard) profiles, which are sampled from an exact definition;
        the source's for a :meth:`resample`-d profile (a measured rail inclined in a
        wheelset is resampled first); otherwise :func:`normal_noise_level` of the points (robust: a median, so single bad
        points and the curve's own shape do not inflate it).  The automatic smoothing fits
        the curve at this level, and the contact search uses it to tell the jumps that
        noise alone can produce (``docs/contact.md``).
        """
        if self.analytic:
            return 0.0
        return normal_noise_level(self.arc_length, self.y, self.z)

    @property
    def smoothing_residual(self) -> tuple[float, float]:
        """RMS and maximum distance between the points and the smooth curve [mm] (0 when interpolating)."""
        info = self._splines[2]
        return info[0], info[1]

    @property
    def smoothing_info(self) -> dict:
        """How the curve was made, as plain values (for reports, JSON and fleet rows).

        Keys: ``method`` (``"analytic"``, ``"interpolation"``, ``"noise-level"``, ``"gcv"``,
        ``"lam"``), ``strength`` (the smoothing condition ``S = m (τ σ̂)²`` [mm²] for the
        noise-level fit, ``lam`` otherwise, None when interpolating), ``knots`` (interior
        knots of the spline pair, noise-level fit only), ``residual_rms_mm`` and
        ``residual_max_mm`` (normal distances of the points from the curve) and ``noise_mm``
        (:attr:`noise_mm`).
        """
        rms, mx, method, strength, knots = self._splines[2]
        return {"method": method, "strength": strength, "knots": knots, "residual_rms_mm": rms,
                "residual_max_mm": mx, "noise_mm": self.noise_mm}

    @property
    def smoothing_summary(self) -> str:
        """The smoothing in a few words with its strength, residual and estimated noise (one CLI line)."""
        if self.analytic:
            return "exact (analytic points, interpolated)"
        info = self.smoothing_info
        v = self.noise_mm
        noise = f"estimated noise {v:.4f} mm" if v >= 1e-4 or v == 0 else f"estimated noise {v:.1e} mm"
        if info["method"] == "interpolation":
            why = "smoothing=0" if self.smoothing == 0 else f"exact data: noise below {EXACT_NOISE:g} mm"
            return f"interpolated ({why}), residual rms 0 mm, {noise}"
        if info["method"] == "noise-level":
            how = f"at the noise level, S = {info['strength']:.4g} mm²"
        elif info["method"] == "gcv":
            how = "by generalised cross-validation"
        else:
            how = f"with lam = {info['strength']:g}"
        return f"smoothed {how}, residual rms {info['residual_rms_mm']:.4f} mm, {noise}"

    @property
    def smoothing_description(self) -> str:
        """One line saying how the curve was made, for reports and the CLI."""
        if self.analytic:
            return "interpolating cubic spline through points sampled from the exact definition"
        if self.smoothing == 0:
            return f"interpolating cubic spline (smoothing=0); estimated noise {self.noise_mm:.4f} mm"
        info = self.smoothing_info
        rms, mx = info["residual_rms_mm"], info["residual_max_mm"]
        if info["method"] == "interpolation":
            how = (f"interpolated: the estimated noise {self.noise_mm:.2g} mm is below {EXACT_NOISE:g} mm, the data "
                   "are exact")
            return f"interpolating cubic spline in arc length ({how})"
        if info["method"] == "noise-level":
            how = (f"at the noise level (discrepancy principle): normal distances with the sum of squares "
                   f"S = m·({DISCREPANCY_TAU:g}·noise)² = {info['strength']:.4g} mm² for the estimated noise "
                   f"{self.noise_mm:.4f} mm, least third-derivative jumps, a knot at every point")
        elif info["method"] == "gcv":
            how = "strength chosen by generalised cross-validation"
        else:
            how = f"lam={self.smoothing}"
        return (f"cubic smoothing spline in arc length ({how}); points to curve rms {rms:.4f} mm, max {mx:.4f} mm"
                + ("" if info["method"] == "noise-level" else f"; estimated noise {self.noise_mm:.4f} mm"))

    def curve(self, s, nu: int = 0) -> tuple[np.ndarray, np.ndarray]:
        """``(y(s), z(s))`` of the smooth curve, or their ``nu``-th derivative.

        Parameters
        ----------
        s : array_like
            Arc-length parameter [mm], within ``[0, arc_length[-1]]``.
        nu : int
            Derivative order (0, 1 or 2).
        """
        s = np.asarray(s, dtype=float)
        both = self._pair
        if both is None:
            sy, sz, _ = self._splines
            return sy(s, nu), sz(s, nu)
        out = _evaluate(both, s, nu)  # both coordinates in one evaluation: the same numbers, half the cost
        return out[..., 0].copy(), out[..., 1].copy()

    @cached_property
    def _pair(self):
        """``y(s)`` and ``z(s)`` as one two-column spline (same knots, same arithmetic per column), or None."""
        sy, sz, _ = self._splines
        pair = _spline_pair(sy, sz)
        if pair is not None:
            return pair
        if isinstance(sy, CubicSpline) and isinstance(sz, CubicSpline) and np.array_equal(sy.x, sz.x) \
                and sy.c.ndim == sz.c.ndim == 2 and sy.extrapolate == sz.extrapolate:
            from scipy.interpolate import PPoly

            return PPoly(np.stack((sy.c, sz.c), axis=-1), sy.x, extrapolate=sy.extrapolate)
        return None

    @cached_property
    def _pp(self):
        """Interior breakpoints and per-piece coefficients ``(n-1, 8)`` of ``(y(s), z(s))``:
        columns ``c3, c2, c1, c0`` of ``y`` then of ``z`` (one gather per evaluation)."""
        from scipy.interpolate import PPoly

        sy, sz, _ = self._splines
        # copies of a profile (the other side, another name) share their fitted splines
        # (_fit_curve's cache), and so these pieces: keyed by the spline objects, which the
        # entry holds (so their ids stay theirs)
        key = (id(sy), id(sz))
        hit = _PP_CACHE.get(key)
        if hit is not None:
            return hit[2]
        py = sy if isinstance(sy, PPoly) else PPoly.from_spline(sy)
        pz = sz if isinstance(sz, PPoly) else PPoly.from_spline(sz)
        if not np.array_equal(py.x, pz.x):  # pragma: no cover - both splines share the knots
            raise ProfileError(f"{self.label}: internal spline knots differ")
        x = np.ascontiguousarray(py.x)
        c = np.ascontiguousarray(np.concatenate((py.c.T, pz.c.T), axis=1))
        out = (x, x[1:-1].copy(), c)
        for a in out:
            a.setflags(write=False)  # shared between profiles
        if len(_PP_CACHE) >= _FIT_CACHE_SIZE:
            _PP_CACHE.pop(next(iter(_PP_CACHE)))
        _PP_CACHE[key] = (sy, sz, out)
        return out

    def curve_jet(self, s) -> tuple[np.ndarray, ...]:
        """``(y, z, y', z', y'', z'')`` at arc length ``s`` in one pass (fast path for the contact search)."""
        x, inner, c = self._pp
        s = np.asarray(s, dtype=float)
        i = np.searchsorted(inner, s, side="right")  # piece index 0 ... n-2, ends extrapolated
        t = s - x[i]
        k = c[i]
        y3, y2, y1, y0, z3, z2, z1, z0 = (k[..., j] for j in range(8))
        return (((y3 * t + y2) * t + y1) * t + y0, ((z3 * t + z2) * t + z1) * t + z0,
                (3.0 * y3 * t + 2.0 * y2) * t + y1, (3.0 * z3 * t + 2.0 * z2) * t + z1,
                6.0 * y3 * t + 2.0 * y2, 6.0 * z3 * t + 2.0 * z2)

    def _curve_yz(self, s) -> tuple[np.ndarray, np.ndarray]:
        """``(y, z)`` of :meth:`curve_jet` alone (the same pieces and arithmetic, so the same numbers)."""
        x, inner, c = self._pp
        s = np.asarray(s, dtype=float)
        i = np.searchsorted(inner, s, side="right")
        t = s - x[i]
        k = c[i]
        return (((k[..., 0] * t + k[..., 1]) * t + k[..., 2]) * t + k[..., 3],
                ((k[..., 4] * t + k[..., 5]) * t + k[..., 6]) * t + k[..., 7])

    def resample(self, spacing: float) -> "Profile":
        """Points on the smooth curve at equal arc-length ``spacing`` [mm].

        The result interpolates those points (``smoothing=0``; ``analytic`` kept), so a
        resampled smooth profile keeps its shape (tested to 1e-3 mm in ``z(y)``), and its
        :attr:`noise_mm` is that of the source (the measurement's, not the smooth points').
        """
        if not (spacing > 0 and np.isfinite(spacing)):
            raise ProfileError(f"{self.label}: resampling spacing must be positive, got {spacing!r}")
        total = self.arc_length[-1]
        n = max(int(math.ceil(total / spacing)) + 1, MIN_POINTS)
        s = np.linspace(0.0, total, n)
        y, z = self.curve(s)
        out = replace(
            self,
            y=y,
            z=z,
            smoothing=None if self.analytic else 0.0,
            provenance=self.provenance.with_step(f"resampled on the smooth curve at {total / (n - 1):.6g} mm arc length"),
        )
        # the points now lie on the smooth curve; the measurement behind them keeps its noise
        out.__dict__["noise_mm"] = self.noise_mm
        return out

    # ------------------------------------------------------------------ graph z(y)
    @cached_property
    def _dense(self):
        """Dense samples ``(s, y, z)`` of the whole curve, every :data:`_DENSE_DS` of arc (the graph's and
        the wheel alignment's, computed once)."""
        total = self.arc_length[-1]
        n = max(int(total / _DENSE_DS) + 1, 2 * self.n_points)
        s = np.linspace(0.0, total, n)
        y, z = self.curve(s)
        return s, y, z

    @cached_property
    def _graph(self):
        """Dense samples of the running band: (s, y, z) with y strictly increasing."""
        s, y, z = self._dense
        run = longest_increasing_run(y)
        return s[run], y[run], z[run]

    @property
    def band(self) -> tuple[float, float]:
        """Lateral range ``(y_min, y_max)`` of the running band, where ``z(y)`` exists [mm]."""
        _, y, _ = self._graph
        return float(y[0]), float(y[-1])

    def s_at(self, y) -> np.ndarray:
        """Arc-length parameter of the running-band point at lateral position ``y`` [mm].

        Raises ``ProfileError`` outside the band.
        """
        sg, yg, _ = self._graph
        y = np.asarray(y, dtype=float)
        lo, hi = yg[0], yg[-1]
        if np.any((y < lo - 1e-9) | (y > hi + 1e-9)) or np.any(~np.isfinite(y)):
            bad = y[(y < lo - 1e-9) | (y > hi + 1e-9) | ~np.isfinite(y)].ravel()[0]
            raise ProfileError(
                f"{self.label}: y = {bad:.4f} mm is outside the running band [{lo:.3f}, {hi:.3f}] mm of the profile"
            )
        s = np.interp(y, yg, sg)
        # one Newton step on y(s) = y removes the linear-interpolation error
        ys, _ = self.curve(s)
        dys, _ = self.curve(s, 1)
        return s - (ys - y) / dys

    def z_at(self, y) -> np.ndarray:
        """``z(y)`` on the running band [mm]."""
        _, z = self.curve(self.s_at(y))
        return z

    def slope(self, y) -> np.ndarray:
        """``dz/dy`` on the running band [-]."""
        s = self.s_at(y)
        dy, dz = self.curve(s, 1)
        return dz / dy

    @property
    def curvature_window(self) -> float:
        """Default window of :meth:`curvature` [mm]: 0 for analytic profiles (sampled from
        an exact definition), ``CURVATURE_WINDOW`` for point data from files, smoothed or
        interpolated (rounding of the digits alone makes pointwise curvature noisy)."""
        return 0.0 if self.analytic else CURVATURE_WINDOW

    def curvature(self, y, *, window: float | None = None) -> np.ndarray:
        """Curvature ``kappa = z'' / (1 + z'^2)^(3/2)`` of the graph ``z(y)`` [1/mm].

        With ``z`` downwards, ``kappa > 0`` where ``z`` has a local minimum: a convex
        rail head, a laterally hollow (concave) wheel tread (``docs/methods.md`` §2.3).

        Parameters
        ----------
        y : array_like
            Lateral positions on the running band [mm].
        window : float, optional
            ``0``: the pointwise curvature of the smooth curve,
            ``(y' z'' - z' y'') / (y'^2 + z'^2)^(3/2)``.  ``> 0``: the curvature of the
            least-squares parabola fitted to the smooth curve over an arc of this length
            [mm] centred on the point, in the local tangent frame — the curvature that a
            contact patch of that width sees, insensitive to residual measurement noise
            and single bad points (the quantisation noise of 1e-6 mm in CONTACT's
            ``circ_r100.prw`` alone gives 1-2 % pointwise errors at its 0.1 mm spacing).
            Default :attr:`curvature_window` (0 for analytic profiles,
            ``CURVATURE_WINDOW`` = 4 mm for point data from files).
        """
        return self.curvature_at_s(self.s_at(y), window=window)

    def curvature_at_s(self, s, *, window: float | None = None) -> np.ndarray:
        """:meth:`curvature` at arc-length positions ``s`` of the curve [1/mm]."""
        w = self.curvature_window if window is None else float(window)
        if w <= 0:
            _, _, dy, dz, ddy, ddz = self.curve_jet(s)
            return (dy * ddz - dz * ddy) / np.hypot(dy, dz) ** 3
        return _window_curvature(self, np.asarray(s, dtype=float), w)

    def lateral_radius(self, y, *, window: float | None = None) -> np.ndarray:
        """Signed lateral radius of curvature, convex positive, concave negative [mm].

        For a rail the material lies at larger ``z``, so convex means ``kappa > 0``; for a
        wheel it lies at smaller ``z`` (towards the axle), so convex means
        ``kappa < 0``.  Straight parts give ``inf``.  ``window`` as in :meth:`curvature`.
        """
        return self.lateral_radius_at_s(self.s_at(y), window=window)

    def lateral_radius_at_s(self, s, *, window: float | None = None) -> np.ndarray:
        """:meth:`lateral_radius` at arc-length positions ``s`` of the curve [mm]."""
        return self.radius_from_curvature(self.curvature_at_s(s, window=window))

    def radius_from_curvature(self, k) -> np.ndarray:
        """Signed lateral radius [mm] from the curvature ``k`` [1/mm] of this profile's curve
        (the sign convention of :meth:`lateral_radius`; ``inf`` where ``k == 0``)."""
        sign = 1.0 if self.kind == "rail" else -1.0
        with np.errstate(divide="ignore"):
            return np.where(k == 0.0, np.inf, sign / k)

    def tabulate(self, spacing: float = 0.01) -> tuple[np.ndarray, np.ndarray]:
        """``(y, z(y))`` on a uniform grid of ``spacing`` [mm] over the running band."""
        lo, hi = self.band
        n = int(math.floor((hi - lo) / spacing)) + 1
        y = lo + spacing * np.arange(n)
        return y, self.z_at(y)


#: Arc length over which the curvature of measured profiles is taken [mm] (see Profile.curvature).
CURVATURE_WINDOW = 4.0


#: Points of the curvature window's parabola fit (``_window_curvature``, ``_kernels.window_curvature``):
#: one every 0.1 mm over the 4 mm ``CURVATURE_WINDOW``, ends included.
WINDOW_POINTS = 41


def _window_curvature(profile: "Profile", s: np.ndarray, window: float, n: int = WINDOW_POINTS) -> np.ndarray:
    """Curvature of the least-squares parabola through the smooth curve around ``s`` [1/mm].

    ``n`` points every ``window / (n - 1)`` of arc length [mm] centred on ``s`` are taken into
    the tangent frame of the curve at ``s`` (``ξ`` along, ``η`` normal), ``η = a ξ² + b ξ + c``
    is fitted by least squares (the normal equations), and the curvature of that graph at
    ``ξ = 0`` is ``κ = η'' / (1 + η'²)^(3/2) = 2a / (1 + b²)^(3/2)`` (the curvature of a plane
    graph: M. P. do Carmo, *Differential Geometry of Curves and Surfaces*, 1976, §1-5, Exercise 12).
    """
    total = profile.arc_length[-1]
    s = np.asarray(s, dtype=float)
    t = np.linspace(-0.5 * window, 0.5 * window, n)
    sk = np.clip(s[..., None] + t, 0.0, total)
    y0, z0, ty, tz, _, _ = profile.curve_jet(s)
    norm = np.hypot(ty, tz)
    ty, tz = ty / norm, tz / norm
    yk, zk = profile._curve_yz(sk)
    dy, dz = yk - y0[..., None], zk - z0[..., None]
    xi = dy * ty[..., None] + dz * tz[..., None]
    eta = -dy * tz[..., None] + dz * ty[..., None]
    # normal equations of eta = a xi^2 + b xi + c
    X = np.stack((xi * xi, xi, np.ones_like(xi)), axis=-1)
    A = np.swapaxes(X, -1, -2) @ X  # (matmul: a fifth of einsum's time here)
    r = np.einsum("...ki,...k->...i", X, eta)
    a, b, _ = np.moveaxis(np.linalg.solve(A, r[..., None])[..., 0], -1, 0)
    return 2.0 * a / (1.0 + b * b) ** 1.5


#: Names of the cached properties of a Profile (all depend on the points only).
_CACHED_PROPERTIES = tuple(k for k, v in vars(Profile).items() if isinstance(v, cached_property))

_FIT_CACHE: dict = {}
_FIT_CACHE_SIZE = 64
_PP_CACHE: dict = {}  # Profile._pp of shared splines: (id(sy), id(sz)) -> (sy, sz, pieces)


def _fit_curve(s: np.ndarray, y: np.ndarray, z: np.ndarray, smoothing, analytic: bool, noise: float = 0.0):
    """Spline pair ``y(s), z(s)`` and the fit record ``(rms, max, method, strength, knots)``; cached by content.

    Copies of a profile (other side, other name) share the fit; the GCV choice of the
    smoothing strength costs about 0.5 s per coordinate for 1000 points.  ``noise`` is the
    estimated normal noise [mm] for the automatic (``smoothing=None``) fit.
    """
    import hashlib

    key = (hashlib.sha1(y.tobytes() + z.tobytes()).digest(), smoothing, analytic)
    hit = _FIT_CACHE.get(key)
    if hit is not None:
        return hit
    if analytic or smoothing == 0:
        method = "analytic" if analytic else "interpolation"
        out = CubicSpline(s, y), CubicSpline(s, z), (0.0, 0.0, method, None, None)
    elif smoothing is None and noise < EXACT_NOISE:
        out = CubicSpline(s, y), CubicSpline(s, z), (0.0, 0.0, "interpolation", None, None)
    else:
        if smoothing is None:
            sy, sz, strength, _ = noise_level_fit(s, y, z, noise)
            method, knots = "noise-level", int(sy.t.size - 8)
        else:
            lam = None if smoothing == "gcv" else float(smoothing)
            sy = make_smoothing_spline(s, y, lam=lam)
            sz = make_smoothing_spline(s, z, lam=lam)
            method, knots = ("gcv", None) if lam is None else ("lam", None)
            strength = lam  # make_smoothing_spline does not return the lam that GCV chose
        # distances to the curve: the residuals normal to it (the tangential part moves a point
        # along the curve, which the chord-length parameter follows)
        pair = _spline_pair(sy, sz)  # both coordinates in one evaluation (the same numbers per column)
        if pair is None:
            ty, tz, py, pz = sy(s, 1), sz(s, 1), sy(s), sz(s)
        else:
            (ty, tz), (py, pz) = _evaluate(pair, s, 1).T, _evaluate(pair, s, 0).T
        res = np.abs((pz - z) * ty - (py - y) * tz) / np.hypot(ty, tz)
        out = sy, sz, (float(np.sqrt(np.mean(res**2))), float(res.max()), method, strength, knots)
    if len(_FIT_CACHE) >= _FIT_CACHE_SIZE:
        _FIT_CACHE.pop(next(iter(_FIT_CACHE)))
    _FIT_CACHE[key] = out
    return out


def _bspline_kernel():
    """SciPy's C routine behind ``BSpline.__call__`` (``scipy.interpolate._dierckx.evaluate_spline``), or
    None when this SciPy has no such routine or it does not give ``BSpline.__call__``'s values."""
    try:
        from scipy.interpolate import _dierckx

        kernel = _dierckx.evaluate_spline
        t = np.array([0.0, 0.0, 0.0, 0.0, 0.4, 1.0, 1.0, 1.0, 1.0])
        c = np.arange(10.0).reshape(5, 2) ** 1.5
        x = np.array([0.0, 0.1, 0.55, 1.0])
        spline = BSpline(t, c, 3)
        for nu in (0, 1, 2):
            if not (np.array_equal(spline._t, t) and np.array_equal(spline._c, c)
                    and np.array_equal(kernel(spline._t, spline._c, 3, x, nu, True), spline(x, nu))):
                return None
        return kernel
    except Exception:  # noqa: BLE001 - a private routine: any failure means the public call
        return None


_KERNEL = _bspline_kernel()


def _evaluate(spline, s, nu: int = 0) -> np.ndarray:
    """``spline(s, nu)`` for the curve's splines; a BSpline through SciPy's C routine directly.

    The same routine and arguments as ``BSpline.__call__`` (so the same values, checked at import
    by :func:`_bspline_kernel`), without the per-call conversions of its array-API layer, which
    cost more than the evaluation itself at the few points of a root search (a fleet pair makes
    about 50 such calls).  Any other spline, or a SciPy without the routine, takes the public call.
    """
    if _KERNEL is None or type(spline) is not BSpline or spline.extrapolate is not True:
        return spline(s, nu)
    # the stored numpy arrays (the public .t and .c pass them through the array-API layer on every access)
    t, c = getattr(spline, "_t", None), getattr(spline, "_c", None)
    if not (isinstance(t, np.ndarray) and isinstance(c, np.ndarray) and c.dtype == float and c.flags.c_contiguous):
        return spline(s, nu)
    s = np.asarray(s, dtype=float)
    out = _KERNEL(t, c.reshape(c.shape[0], -1), spline.k, np.ascontiguousarray(s.ravel()), nu, True)
    return out.reshape(s.shape + c.shape[1:])


def _spline_pair(sy, sz):
    """``y(s)`` and ``z(s)`` B-splines on the same knots as one two-column BSpline (one evaluation gives
    both, with the same arithmetic per column), or None for other splines."""
    if type(sy) is BSpline and type(sz) is BSpline and sy.k == sz.k and np.array_equal(sy.t, sz.t) \
            and sy.c.ndim == sz.c.ndim == 1 and sy.extrapolate == sz.extrapolate:
        return BSpline.construct_fast(sy.t, np.column_stack((sy.c, sz.c)), sy.k, extrapolate=sy.extrapolate)
    return None


def noise_level_fit(s: np.ndarray, y: np.ndarray, z: np.ndarray, noise: float):
    """Parametric cubic smoothing spline of ``(y(s), z(s))`` at the noise level.

    The smoothest curve the points allow: among the cubic splines with a knot at every
    data site, the one with the least sum of squared jumps of the third derivative at the
    knots (Dierckx's smoothness measure, P. Dierckx, *Curve and Surface Fitting with
    Splines*, Oxford 1993, §5.2, eq. 5.5; the criterion of FITPACK's ``curfit``/``parcur``)
    whose squared distances from the points, normal to the curve, sum to
    ``S = m (τ σ̂)²`` (``m`` points, σ̂ = ``noise`` [mm], τ = ``DISCREPANCY_TAU`` = 1.1) —
    the discrepancy principle (Morozov 1966; Engl, Hanke & Neubauer 1996, §4.3, with its
    safety factor τ > 1; Wahba 1990, *Spline Models for Observational Data*, §4.2).  For
    a given multiplier ``λ`` the coefficients solve ``(BᵀB + λ JᵀJ) c = Bᵀ[y z]`` (``B``
    the B-spline collocation matrix at the chord-length parameters, ``J`` the
    third-derivative jumps; one banded Cholesky factorisation, LAPACK ``dpbtrf``); ``λ``
    is found as in Reinsch's algorithm (C. H. Reinsch, "Smoothing by spline functions",
    *Numer. Math.* 10, 1967, 177-183) by Newton's method on ``log R_n(log λ) = log S``,
    safeguarded by bisection, with the slope ``R_n'(λ)`` from ``dc/dλ = -(BᵀB + λJᵀJ)⁻¹ JᵀJ c``
    (normals held): 4-7 solves.  The normal distances are
    what σ̂ (:func:`normal_noise_level`) measures: the chord-length parameter follows the
    tangential part of the noise.  Unlike FITPACK's knot search (``splprep`` with that
    condition took 10-40 ms and placed knot clusters whose wiggles made contact jumps on
    noisy wheels), the knots are fixed, so the curve does not depend on where a search
    put them.

    Returns
    -------
    sy, sz : scipy.interpolate.BSpline
        The two coordinate functions on shared knots.
    S : float
        The smoothing condition used [mm²].
    lam : float
        The multiplier ``λ`` found (in units of the mean diagonal of ``BᵀB`` over that of
        ``JᵀJ``) [-].
    """
    s, y, z = (np.asarray(a, dtype=float) for a in (s, y, z))
    m = s.size
    target = m * (DISCREPANCY_TAU * noise) ** 2
    t = np.concatenate((np.full(4, s[0]), s[2:-2], np.full(4, s[-1])))
    # the degree-2 rows on the inner knots (for the tangents) come from the same recurrence
    N, j0, N2 = _bspline_rows(t, s, with_lower=True)
    j2 = j0
    n = t.size - 4
    # the banded normal matrix BᵀB (upper LAPACK storage, 5 rows) and the right-hand sides: each
    # product of two basis functions summed into its own bins (one bincount for all of them)
    pairs = [(a, b) for a in range(4) for b in range(a, 4)]
    offsets = np.arange(len(pairs) + 8)[:, None] * n
    prods = [N[:, a] * N[:, b] for a, b in pairs] + [N[:, a] * y for a in range(4)] + [N[:, a] * z for a in range(4)]
    cols = [j0 + b for _, b in pairs] + [j0 + a for a in range(4)] * 2
    sums = np.bincount((np.stack(cols) + offsets).ravel(), np.stack(prods).ravel(),
                       minlength=offsets.size * n).reshape(-1, n)
    ab = np.zeros((5, n))
    for g, (a, b) in enumerate(pairs):
        ab[4 - (b - a)] += sums[g]
    rhs = np.zeros((n, 2), order="F")
    for a in range(4):
        rhs[:, 0] += sums[len(pairs) + a]
        rhs[:, 1] += sums[len(pairs) + 4 + a]
    pb = _jump_penalty_bands(t)
    # the collocation matrix B (point values) and the tangent matrix D (first derivatives: degree-2
    # rows on the inner knots times the coefficient differences) in LAPACK general band storage,
    # so that each product with the coefficients is one BLAS dgbmv
    dt = 3.0 / (t[4:n + 3] - t[1:n])
    rows = np.arange(m)[:, None]
    w2 = N2 * dt[j2[:, None] + np.arange(3)]
    dcols = np.concatenate((j2[:, None] + np.arange(3), j2[:, None] + np.arange(1, 4)), axis=1)
    bmat = _GeneralBand(m, n, rows, j0[:, None] + np.arange(4), N)
    dmat = _GeneralBand(m, n, rows, dcols, np.concatenate((-w2, w2), axis=1))
    scale = float(np.mean(ab[4]) / np.mean(pb[4]))
    abf, pbf = np.asfortranarray(ab), np.asfortranarray(pb)  # LAPACK's layout: no copy per solve
    from scipy.linalg import blas, lapack

    def solve(L):
        lam = scale * 10.0**L
        cf, info = lapack.dpbtrf(abf + lam * pbf, lower=0, overwrite_ab=1)
        if info != 0:  # pragma: no cover - BᵀB + λJᵀJ is positive definite
            raise ProfileError(f"smoothing: the banded system is singular (LAPACK info {info})")
        c, _ = lapack.dpbtrs(cf, rhs, lower=0)
        cy, cz = c[:, 0], c[:, 1]
        ry, rz = bmat @ cy - y, bmat @ cz - z
        ty, tz = dmat @ cy, dmat @ cz
        h = np.hypot(ty, tz)
        rn = (rz * ty - ry * tz) / h
        Rn = float(rn @ rn)
        # dRn/dλ with the normals held: dc/dλ = -(BᵀB + λJᵀJ)⁻¹ JᵀJ c, one more banded solve
        pc = np.empty((n, 2), order="F")
        pc[:, 0] = blas.dsbmv(4, 1.0, pbf, cy)
        pc[:, 1] = blas.dsbmv(4, 1.0, pbf, cz)
        w, _ = lapack.dpbtrs(cf, pc, lower=0)
        dRn = -2.0 * float(rn @ (((bmat @ w[:, 1]) * ty - (bmat @ w[:, 0]) * tz) / h))
        Rn = max(Rn, 1e-300)
        # f = log Rn - log S and df/dlog10(λ) = ln 10 λ Rn'(λ) / Rn
        return c, math.log(Rn) - math.log(target), math.log(10.0) * lam * dRn / Rn

    # safeguarded Newton on f(log10 λ) = log Rn - log S (Rn grows with λ: f increasing); steps of at
    # most 4 decades, bisection once the root is bracketed and a step leaves the bracket
    lo, hi = -14.0, 14.0
    bracketed_lo = bracketed_hi = False
    L = 0.0
    c, f, df = solve(L)
    for _ in range(60):
        if abs(f) <= _NOISE_FIT_RTOL or hi - lo < 1e-9:
            break
        if f < 0:
            lo, bracketed_lo = L, True
        else:
            hi, bracketed_hi = L, True
        step = -f / df if df > 0 else (4.0 if f < 0 else -4.0)
        new = L + min(max(step, -4.0), 4.0)
        if not (lo < new < hi):
            new = 0.5 * (lo + hi) if (bracketed_lo and bracketed_hi) else min(max(new, lo), hi)
        if new == L:
            break
        L = new
        c, f, df = solve(L)
    # construct_fast: the knots and coefficients are valid by construction (no checks, no copies)
    return (BSpline.construct_fast(t, np.ascontiguousarray(c[:, 0]), 3),
            BSpline.construct_fast(t, np.ascontiguousarray(c[:, 1]), 3), float(target), float(10.0**L))


#: Safety factor τ of the discrepancy principle: the normal residual rms of the noise-level fit is
#: τ σ̂ (Morozov's principle ``‖residual‖ = τ δ`` with ``τ > 1``: H. W. Engl, M. Hanke, A. Neubauer,
#: *Regularization of Inverse Problems*, Kluwer 1996, §4.3, eq. 4.57).  1.1 covers the
#: uncertainty of the estimate σ̂ (about ±10 % on 800 points); with τ = 1 the curve keeps some of
#: the noise, and tan γe(3 mm) of noisy S1002 copies on 60E1 spreads by 0.010-0.013 over 10
#: seeds instead of 0.004-0.005 (``docs/measured.md`` §3).
DISCREPANCY_TAU = 1.1
#: Tolerance on ``log Rn - log S`` of the noise-level fit (1 %: the rms residual within 0.5 % of
#: ``τ σ̂``, far inside the uncertainty of σ̂) [-].
_NOISE_FIT_RTOL = 1e-2


class _GeneralBand:
    """An ``m x n`` band matrix from its non-zeros ``vals[i, q]`` at ``(rows[i], cols[i, q])``
    (repeated positions add up), in LAPACK general band storage; ``A @ x`` is one BLAS
    ``dgbmv`` (internal to :func:`noise_level_fit`)."""

    def __init__(self, m: int, n: int, rows: np.ndarray, cols: np.ndarray, vals: np.ndarray):
        rows = np.broadcast_to(rows, cols.shape)
        off = rows - cols
        self.m, self.n = m, n
        self.kl, self.ku = max(int(off.max()), 0), max(int(-off.min()), 0)
        width = self.kl + self.ku + 1
        flat = (cols * width + self.ku + off).ravel()  # column-major: Fortran order directly
        self.band = np.bincount(flat, vals.ravel(), minlength=width * n).reshape(n, width).T
        from scipy.linalg import blas

        self._gbmv = blas.dgbmv

    def __matmul__(self, x: np.ndarray) -> np.ndarray:
        return self._gbmv(self.m, self.n, self.kl, self.ku, 1.0, self.band, x)


def _bspline_rows(t: np.ndarray, x: np.ndarray, k: int = 3, *, with_lower: bool = False):
    """The ``k + 1`` non-zero B-spline values at each ``x`` and the index of the first
    (Cox-de Boor recurrence; de Boor, *A Practical Guide to Splines*, 1978, ch. X).

    ``with_lower``: also the ``k`` non-zero values of degree ``k - 1`` on the inner knots
    ``t[1:-1]``, the recurrence's step before the last (the same numbers as a second call
    ``_bspline_rows(t[1:-1], x, k - 1)``, whose first index is the same).
    """
    n = t.size - k - 1
    j = np.clip(np.searchsorted(t, x, side="right") - 1, k, n - 1)
    N = np.zeros((x.size, k + 1))
    N[:, 0] = 1.0
    left = np.empty((x.size, k + 1))
    right = np.empty((x.size, k + 1))
    lower = None
    for d in range(1, k + 1):
        if d == k and with_lower:
            lower = N[:, :k].copy()
        left[:, d] = x - t[j + 1 - d]
        right[:, d] = t[j + d] - x
        saved = np.zeros(x.size)
        for r in range(d):
            tmp = N[:, r] / (right[:, r + 1] + left[:, d - r])
            N[:, r] = saved + right[:, r + 1] * tmp
            saved = left[:, d - r] * tmp
        N[:, d] = saved
    return (N, j - k, lower) if with_lower else (N, j - k)


def _jump_penalty_bands(t: np.ndarray, k: int = 3) -> np.ndarray:
    """``JᵀJ`` in upper LAPACK band storage, ``J`` the jumps of the ``k``-th derivative of a
    spline on knots ``t`` at its interior knots as a function of its coefficients (the
    derivative's coefficients by differences, de Boor 1978, ch. X, eq. 15)."""
    n = t.size - k - 1
    R = np.ones((n, 1))  # row i acts on coefficients i ... i + width - 1
    tt = t
    for d in range(k, 0, -1):
        i = np.arange(R.shape[0] - 1)
        w = d / (tt[i + d + 1] - tt[i + 1])
        new = np.zeros((R.shape[0] - 1, R.shape[1] + 1))
        new[:, 1:] += R[1:]
        new[:, :-1] -= R[:-1]
        R = w[:, None] * new
        tt = tt[1:-1]
    J = np.zeros((R.shape[0] - 1, R.shape[1] + 1))
    J[:, 1:] += R[1:]
    J[:, :-1] -= R[:-1]
    rows = np.arange(J.shape[0])
    width = J.shape[1]
    pb = np.zeros((width, n))
    for d in range(width):
        for q in range(width - d):  # row r of J adds J[r, q] J[r, q + d] at column r + q + d: one term per column
            pb[width - 1 - d, q + d:q + d + rows.size] += J[:, q] * J[:, q + d]
    return pb


def longest_increasing_run(v: np.ndarray) -> slice:
    """The longest stretch of ``v`` that increases strictly (the running band of a curve)."""
    inc = np.diff(v) > 0
    edges = np.flatnonzero(np.diff(np.concatenate(([0], inc.astype(np.int8), [0]))))
    starts, stops = edges[::2], edges[1::2]
    if starts.size == 0:
        return slice(0, 1)
    k = int(np.argmax(stops - starts))
    return slice(int(starts[k]), int(stops[k]) + 1)


def noise_level(s: np.ndarray, x: np.ndarray) -> float:
    """Robust estimate of the measurement noise of ``x(s)`` [same unit as ``x``].

    Each interior point is compared with the cubic through its four neighbours
    (``i-2, i-1, i+1, i+2``, Lagrange form, any spacing).  For white noise of standard
    deviation σ the difference has variance ``σ² (1 + Σ L_k²)``; the smooth curve itself
    contributes only ``O(h⁴)`` (the fourth derivative), negligible at profile-gauge point
    spacings.  σ is the normalised median absolute difference times 1.4826 (consistent
    for Gaussian noise), so isolated outliers do not inflate it.
    """
    n = s.size
    if n < 7:
        return 0.0
    i = np.arange(2, n - 2)
    nb = np.stack((i - 2, i - 1, i + 1, i + 2))
    sk, si = s[nb], s[i]
    L = np.ones_like(sk)
    for k in range(4):
        for j in range(4):
            if j != k:
                L[k] *= (si - sk[j]) / (sk[k] - sk[j])
    d = x[i] - np.sum(L * x[nb], axis=0)
    w = np.sqrt(1.0 + np.sum(L * L, axis=0))
    return float(1.4826 * np.median(np.abs(d) / w))


def normal_noise_level(s: np.ndarray, y: np.ndarray, z: np.ndarray) -> float:
    """Robust estimate of the measurement noise of the points ``(y, z)`` normal to the curve [mm].

    Each interior point is compared with the cubic (Lagrange form, any spacing) through
    its four neighbours ``i-2, i-1, i+1, i+2`` in the chord-length parameter ``s``, as in
    :func:`noise_level`, and only the component of the difference normal to the chord
    ``p_{i-1} p_{i+1}`` is kept: noise along the curve moves a point along it, which the
    chord-length parameter follows and which no fit can or needs to remove.  For white
    noise of standard deviation σ normal to the curve the normal difference has variance
    ``σ² (1 + Σ L_k²)``; the curve contributes ``O(h⁴)``.  σ is the rms of the normalised
    differences within 3.5 robust standard deviations (1.4826 times their median, the
    consistent estimate for Gaussian noise; Rousseeuw & Croux 1993) of zero, corrected for
    that truncation of a Gaussian: isolated outliers and seams do not inflate it, and it
    scatters about half as much as the median alone.  Valid on
    vertical and overhanging parts alike (no graph ``z(y)`` is assumed).  0.0 for fewer than
    seven points.
    """
    s, y, z = (np.asarray(a, dtype=float) for a in (s, y, z))
    n = s.size
    if n < 7:
        return 0.0
    i = np.arange(2, n - 2)
    nb = np.stack((i - 2, i - 1, i + 1, i + 2))
    sk, si = s[nb], s[i]
    L = np.ones_like(sk)
    with np.errstate(divide="ignore", invalid="ignore"):
        for k in range(4):
            for j in range(4):
                if j != k:
                    L[k] *= (si - sk[j]) / (sk[k] - sk[j])
        dy = y[i] - np.sum(L * y[nb], axis=0)
        dz = z[i] - np.sum(L * z[nb], axis=0)
        ty, tz = y[i + 1] - y[i - 1], z[i + 1] - z[i - 1]
        h = np.hypot(ty, tz)
        dn = (dz * ty - dy * tz) / h
        w = np.sqrt(1.0 + np.sum(L * L, axis=0))
        r = np.abs(dn) / w
    r = r[np.isfinite(r)]
    if not r.size:
        return 0.0
    # robust start (1.4826 x median), then the rms of the values within 3.5 of it, corrected for
    # the truncation of a Gaussian there: outliers and seams still do not count, and the estimate
    # is about twice as efficient as the median alone (std ±3 % instead of ±6 % on 800 points)
    s0 = 1.4826 * float(np.median(r))
    if s0 <= 0.0:
        return s0
    keep = r[r <= _NOISE_TRIM * s0]
    return float(np.sqrt(np.mean(keep * keep)) / _NOISE_TRIM_FACTOR)


#: Truncation of the noise estimate of :func:`normal_noise_level` [robust standard deviations] and the
#: standard deviation of a unit Gaussian truncated there, ``sqrt(1 - 2aφ(a) / (2Φ(a) - 1))``.
_NOISE_TRIM = 3.5
_NOISE_TRIM_FACTOR = math.sqrt(1.0 - 2.0 * _NOISE_TRIM * math.exp(-0.5 * _NOISE_TRIM**2) / math.sqrt(2.0 * math.pi)
                               / math.erf(_NOISE_TRIM / math.sqrt(2.0)))


#: Below this estimated noise the data are treated as exact and interpolated [mm].
EXACT_NOISE = 1e-9


def check_kind(value: str | None) -> str | None:
    """Validate a kind option (``"wheel"``, ``"rail"``); ``None`` passes through (``ProfileError`` otherwise)."""
    if value is None:
        return None
    v = str(value).strip().lower()
    if v not in KINDS:
        raise ProfileError(f"kind must be one of {', '.join(KINDS)}, got {value!r}")
    return v


def _validate_points(y: np.ndarray, z: np.ndarray, kind: str, side: str, label: str, analytic: bool = False) -> None:
    if kind not in KINDS:
        raise ProfileError(f"{label}: kind must be one of {KINDS}, got {kind!r}")
    if side not in SIDES:
        raise ProfileError(f"{label}: side must be one of {SIDES}, got {side!r}")
    if y.ndim != 1 or z.ndim != 1 or y.shape != z.shape:
        raise ProfileError(f"{label}: y and z must be 1-D arrays of equal length, got shapes {y.shape} and {z.shape}")
    bad = ~(np.isfinite(y) & np.isfinite(z))
    if bad.any():
        i = int(np.flatnonzero(bad)[0])
        raise ProfileError(
            f"{label}: point {i} is not finite (y={y[i]}, z={z[i]}); {int(bad.sum())} non-finite point(s) - "
            "remove or mask them in the file"
        )
    if y.size < MIN_POINTS:
        raise ProfileError(f"{label}: {y.size} point(s), at least {MIN_POINTS} are needed for a profile curve")
    size = max(np.ptp(y), np.ptp(z))
    if not (SIZE_RANGE_MM[0] <= size <= SIZE_RANGE_MM[1]):
        hint = (
            "the values look like metres: multiply by 1000 (CLI: --units m)"
            if size < SIZE_RANGE_MM[0]
            else "the values look like micrometres or 1/100 mm: check the units"
        )
        raise UnitError(
            f"{label}: the profile spans {size:.6g} (largest of its width and height), outside the "
            f"{SIZE_RANGE_MM[0]:g}-{SIZE_RANGE_MM[1]:g} mm of a real profile; {hint}"
        )
    d = np.hypot(np.diff(y), np.diff(z))
    rep = d < REPEAT_TOL
    if rep.any():
        i = int(np.flatnonzero(rep)[0])
        raise ProfileError(
            f"{label}: points {i} and {i + 1} are repeated (y={y[i]:.6f}, z={z[i]:.6f}); "
            f"{int(rep.sum())} repeated pair(s) - remove duplicates (readers do this with --drop-duplicates)"
        )
    zig = zigzag_points(y, z)
    noise = 0.0
    if zig.size:
        noisy, noise, demand = noise_reversals(y, z, zig, analytic=analytic)
        if not noisy.all():
            i = int(zig[~noisy][0])
            why = (f" (undoing it needs {demand[~noisy][0]:.4f} mm, more than the {NOISE_REVERSAL_SIGMAS:g} "
                   f"standard deviations that noise of {noise:.4f} mm can explain)" if noise > 0 else "")
            raise ProfileError(
                f"{label}: the curve turns back on itself at point {i} (y={y[i]:.4f}, z={z[i]:.4f}){why}; "
                f"{int((~noisy).sum())} zig-zag point(s) - a stitched or unsorted point list; sort or clean the data"
            )
    if y[-1] <= y[0]:
        what = "flange back to field side" if kind == "wheel" else "gauge side to field side"
        raise ProfileError(
            f"{label}: points run from y={y[0]:.3f} to y={y[-1]:.3f} mm; canonical order is {what} "
            "(increasing y) - reverse the point order or let the reader detect the convention"
        )
    if advances_along_one_direction(y, z):
        return  # it cannot cross itself (every standard profile, also inclined): no shapely needed
    from shapely import LineString

    line = LineString(np.column_stack((y, z)))
    if not line.is_simple:
        if not analytic and zig.size == 0:
            noise = normal_noise_level(np.concatenate(([0.0], np.cumsum(d))), y, z)
        tol = NOISE_REVERSAL_SIGMAS * math.sqrt(2.0) * noise
        # crossings of the size of the noise (a zig-zag on a vertical or overhanging part) vanish when
        # the polyline is simplified within the noise (Douglas-Peucker); a real loop does not
        if not (tol > 0 and line.simplify(tol, preserve_topology=False).is_simple):
            raise ProfileError(f"{label}: the profile curve intersects itself (a loop in the point list)")


def advances_along_one_direction(y, z) -> bool:
    """Whether the polyline through the points advances strictly along some direction ``u``.

    True when the directions of all its segments lie in one open half-plane, i.e. their angles
    span less than 180° (the largest gap between the sorted angles, around the circle, exceeds
    180°): the projection on the bisecting direction ``u`` then increases strictly along the
    polyline, so two segments never meet except at a shared vertex and the polyline is simple
    (not self-intersecting) without a geometric intersection test.  A graph over increasing
    ``y`` (every standard profile) is the case ``u = (1, 0)``; a rotated copy of one (an
    inclined rail) is the same polyline turned, which the test sees as well.
    """
    ang = np.sort(np.arctan2(np.diff(np.asarray(z, dtype=float)), np.diff(np.asarray(y, dtype=float))))
    if ang.size == 0:
        return True
    gaps = np.diff(ang, append=ang[0] + 2.0 * math.pi)
    return bool(gaps.max() > math.pi + 1e-9)


def zigzag_points(y, z) -> np.ndarray:
    """Indices of the interior points where the polyline turns by more than ``ZIGZAG_ANGLE_DEG`` (150°)."""
    y = np.asarray(y, dtype=float)
    z = np.asarray(z, dtype=float)
    dy, dz = np.diff(y), np.diff(z)
    d = np.hypot(dy, dz)
    with np.errstate(invalid="ignore", divide="ignore"):
        ty, tz = dy / d, dz / d
        cosang = ty[:-1] * ty[1:] + tz[:-1] * tz[1:]
    return np.flatnonzero(cosang < math.cos(math.radians(ZIGZAG_ANGLE_DEG))) + 1


def noise_reversals(y, z, zig=None, *, analytic: bool = False, max_overlap: int = 10):
    """Which zig-zags of a point list measurement noise explains.

    A reversal at point ``k`` (the list turns back by more than 150°) needs a displacement
    ``h + b`` along the curve to be undone: ``h`` the local forward step (the chord from
    ``k - 6`` to ``k + 6`` over 12) and ``b`` how far the list steps back (the largest
    distance behind ``k``, along that chord, of the points that follow it); a spike needs
    its distance from the line through its neighbours across the curve.  Two points' noise
    differs with standard deviation ``sqrt(2) σ``; the reversal is noise when the larger of
    the two is at most ``NOISE_REVERSAL_SIGMAS sqrt(2) σ`` (5 standard deviations: a
    false call on noise has a probability of about 3e-7 per pair of points), with σ the
    normal noise :func:`normal_noise_level` of the points.  A seam between measurement
    passes steps back by a fraction of a millimetre where the points are 0.1-0.5 mm
    apart, far more than the micrometres of gauge noise, and stays a seam.

    Parameters
    ----------
    y, z : array_like
        Points [mm] (or the file's units: the test is scale-free).
    zig : array_like of int, optional
        The zig-zag points (default :func:`zigzag_points`).
    analytic : bool
        Points sampled from an exact definition have no noise: no reversal is noise.
    max_overlap : int
        Most points after ``k`` searched for the step back.

    Returns
    -------
    noisy : numpy.ndarray of bool
        Per zig-zag point, True when noise explains it.
    noise : float
        The estimated noise σ.
    demand : numpy.ndarray
        ``h + b`` per zig-zag point.
    """
    y = np.asarray(y, dtype=float)
    z = np.asarray(z, dtype=float)
    zig = zigzag_points(y, z) if zig is None else np.asarray(zig, dtype=int)
    d = np.hypot(np.diff(y), np.diff(z))
    noise = 0.0 if analytic else normal_noise_level(np.concatenate(([0.0], np.cumsum(d))), y, z)
    demand = np.empty(zig.size)
    n = y.size
    for m, k in enumerate(zig):
        # the local forward step and the direction of travel from a wider chord (the short
        # segments of a noisy list point anywhere, and their lengths are inflated by the noise)
        a, b = max(k - 6, 0), min(k + 6, n - 1)
        t = np.array([y[b] - y[a], z[b] - z[a]])
        h = float(np.hypot(*t)) / (b - a)
        t /= max(h * (b - a), 1e-300)
        back = 0.0
        for j in range(k + 1, min(k + 1 + max_overlap, n)):
            ahead = (y[j] - y[k]) * t[0] + (z[j] - z[k]) * t[1]
            if ahead > 0:
                break
            back = max(back, -ahead)
        # a spike: how far k lies off the line through its neighbours
        cy, cz = y[k + 1] - y[k - 1], z[k + 1] - z[k - 1]
        cl = math.hypot(cy, cz)
        lateral = abs((y[k] - y[k - 1]) * cz - (z[k] - z[k - 1]) * cy) / cl if cl > 0 else 0.0
        demand[m] = max(h + back, lateral)
    noisy = demand <= NOISE_REVERSAL_SIGMAS * math.sqrt(2.0) * noise
    return noisy, noise, demand
