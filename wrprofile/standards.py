"""The standard profile library: exact definitions, sampling and the shipped point data.

Every profile here is defined exactly, in the **canonical frame** of
``docs/conventions.md`` (``docs/methods.md`` §1.1): ``y`` [mm] lateral,
positive towards the field side; ``z`` [mm] positive downwards.

* **S1002** (EN 13715, UIC 510-2): the zone equations A-H of ``docs/standards.md`` §1.1,
  ``z = F(y)`` on ``-70 <= y <= 60`` (origin at the taping line, 70 mm from the
  flange back; flange tip at ``(-55, 28)``).  The 45° outer chamfer 60 -> 65 mm of the
  GENSYS file is not part of the definition; it is available only on request
  (``chamfer=True``).
* **Rail heads** of EN 13674-1 (60E1, 54E1, 60E2, 49E1, 56E1) and the circulated
  variant "UIC60-21/52" (60E1 arcs with break widths 21.0 / 52.0 mm, ``docs/standards.md``
  §1.2): a tangent chain of circular arcs that ends where its tangent reaches the head
  flank inclination 1:n, then the straight flank down to the start of the fillet
  (``docs/standards.md`` §1.2, §3.2), mirrored for the gauge side.  Upright rail, origin at
  the top of the head on the centre line, points gauge side -> field side.

Each definition is a :class:`PiecewiseCurve` of :class:`CircularArc`,
:class:`StraightLine` and :class:`Polynomial` elements, a graph ``z(y)`` with exact
value, slope and curvature.  :func:`standard_profile_exact` samples it (the exact joint
and tangency points plus an arc-length spacing of at most :data:`DEFAULT_SPACING`) into
an analytic :class:`~wrprofile.profile.Profile`.  ``tools/generate_profiles.py`` writes
the same samples to the top-level ``profiles/<name>.csv``, which :func:`standard_profile`
loads (shipped as the package ``wrprofile.profiles``; :mod:`wrprofile._resources`).  The CSV layout is
described in ``docs/standards.md``.

References
----------
EN 13715:2006+A1:2010 / EN 13715:2020, Railway applications - Wheelsets and bogies -
Wheels - Tread profile (S1002 annex); UIC 510-2 (4th ed. 2004).
EN 13674-1:2011+A1:2017, Railway applications - Track - Rail - Part 1: Vignole railway
rails 46 kg/m and above (rail head geometry as implemented by rohrbecka/EN13674).
``docs/standards.md`` §1.1 (S1002), §3 (rail heads), §5.7 (CSV).
"""

from __future__ import annotations

import io
import json
import math
from dataclasses import dataclass
from functools import cache, cached_property
from typing import Protocol

import numpy as np

from wrprofile._resources import resource_text
from wrprofile.errors import ProfileError, ProfileFormatError
from wrprofile.profile import SIDES, Profile, Provenance, check_kind

__all__ = [
    "GENERATOR_VERSION",
    "DEFAULT_SPACING",
    "STANDARD_NAMES",
    "standard_name_of",
    "load_standard",
    "ALIASES",
    "CSV_COLUMNS",
    "Element",
    "CircularArc",
    "StraightLine",
    "Polynomial",
    "PiecewiseCurve",
    "S1002_RANGE",
    "S1002_CHAMFER_END",
    "S1002_CURVE",
    "S1002_SOURCE",
    "s1002_curve",
    "s1002_z",
    "s1002_slope",
    "s1002_second_derivative",
    "s1002_curvature",
    "RailHeadDefinition",
    "RailHeadGeometry",
    "RAIL_HEADS",
    "rail_head_geometry",
    "standard_definition",
    "standard_profile_exact",
    "standard_profile",
    "canonical_name",
    "csv_filename",
    "format_csv",
    "generated_csv",
    "generated_sidecar",
    "sidecar_filename",
    "sidecar_text",
    "parse_csv",
    "parse_sidecar",
    "PROFILE_TABLE",
]

#: Version of the generator written into the sidecars; bump when the sampling or the layout changes
#: (2: plain CSV + JSON sidecar; 1 had `# key: value` lines in the CSV).
GENERATOR_VERSION = "2"
#: Largest arc-length distance between consecutive generated points [mm].  At this
#: spacing the interpolating spline of :class:`~wrprofile.profile.Profile` reproduces
#: ``z(y)`` of the definition to 1e-6 mm and the curvature of the arcs to 1e-4
#: relative away from the joints (tests/test_standards.py).
DEFAULT_SPACING = 0.05
#: First arc-length step next to a joint in the generated samples [mm].
DEFAULT_JOINT_SPACING = 0.002
#: Growth ratio of consecutive steps away from a joint [-].
GRADING_RATIO = 1.25
#: Joints whose elements differ in value by more than this are sampled without the fine
#: grading (S1002 C/D and B/C, ``docs/standards.md`` §1.1) [mm].
CONTINUITY_TOL = 1e-7
#: Half-width of the point-free bridge around a discontinuous joint [mm].
DEFAULT_BRIDGE = 0.25
#: Column header line of the canonical CSV.
CSV_COLUMNS = "y_mm,z_mm"


# ============================================================================ elements
class Element(Protocol):
    """One element of a piecewise definition, a graph ``z(y)`` on ``[y0, y1]``."""

    name: str
    y0: float
    y1: float

    def z(self, y: np.ndarray) -> np.ndarray: ...

    def slope(self, y: np.ndarray) -> np.ndarray: ...

    def second_derivative(self, y: np.ndarray) -> np.ndarray: ...

    def length(self) -> float: ...

    def at_arc_length(self, t: np.ndarray) -> tuple[np.ndarray, np.ndarray]: ...

    def mirrored(self) -> Element: ...


@dataclass(frozen=True)
class CircularArc:
    """Arc ``z = cz + sign * sqrt(R^2 - (y - cy)^2)`` on ``y0 <= y <= y1``.

    Parameters
    ----------
    name : str
        Label (section letter of EN 13715 or ``"R300"`` of a rail).
    y0, y1 : float
        Lateral range [mm].
    cy, cz : float
        Centre [mm].
    radius : float
        Radius [mm].
    sign : {+1, -1}
        ``+1``: the arc lies below its centre (larger ``z``), ``-1``: above it.
    """

    name: str
    y0: float
    y1: float
    cy: float
    cz: float
    radius: float
    sign: int

    def _root(self, y):
        u = np.asarray(y, dtype=float) - self.cy
        return u, np.sqrt(np.maximum(self.radius**2 - u**2, 0.0))

    def z(self, y):
        _, w = self._root(y)
        return self.cz + self.sign * w

    def slope(self, y):
        u, w = self._root(y)
        with np.errstate(divide="ignore", invalid="ignore"):
            return -self.sign * u / w

    def second_derivative(self, y):
        _, w = self._root(y)
        with np.errstate(divide="ignore"):
            return -self.sign * self.radius**2 / w**3

    def _angles(self):
        # y = cy + R sin(phi); sampling uniform in phi is uniform in arc length
        return (
            math.asin(max(-1.0, min(1.0, (self.y0 - self.cy) / self.radius))),
            math.asin(max(-1.0, min(1.0, (self.y1 - self.cy) / self.radius))),
        )

    def at_arc_length(self, t):
        a0, _ = self._angles()
        phi = a0 + np.asarray(t, dtype=float) / self.radius
        return self.cy + self.radius * np.sin(phi), self.cz + self.sign * self.radius * np.cos(phi)

    def length(self) -> float:
        """Arc length [mm]."""
        a0, a1 = self._angles()
        return self.radius * (a1 - a0)

    def mirrored(self):
        return CircularArc(self.name, -self.y1, -self.y0, -self.cy, self.cz, self.radius, self.sign)


@dataclass(frozen=True)
class StraightLine:
    """Line ``z = intercept + gradient * y`` on ``y0 <= y <= y1`` [mm]."""

    name: str
    y0: float
    y1: float
    intercept: float
    gradient: float

    def z(self, y):
        return self.intercept + self.gradient * np.asarray(y, dtype=float)

    def slope(self, y):
        return np.full(np.shape(y), self.gradient, dtype=float)

    def second_derivative(self, y):
        return np.zeros(np.shape(y), dtype=float)

    def at_arc_length(self, t):
        y = self.y0 + np.asarray(t, dtype=float) / math.hypot(1.0, self.gradient)
        return y, self.z(y)

    def length(self) -> float:
        """Length [mm]."""
        return (self.y1 - self.y0) * math.hypot(1.0, self.gradient)

    def mirrored(self):
        return StraightLine(self.name, -self.y1, -self.y0, self.intercept, -self.gradient)


@dataclass(frozen=True)
class Polynomial:
    """Polynomial ``z = sum_k c_k y^k`` (ascending ``coefficients``) on ``y0 <= y <= y1`` [mm]."""

    name: str
    y0: float
    y1: float
    coefficients: tuple[float, ...]

    def _poly(self, nu=0):
        p = np.polynomial.Polynomial(self.coefficients)
        return p.deriv(nu) if nu else p

    def z(self, y):
        return self._poly()(np.asarray(y, dtype=float))

    def slope(self, y):
        return self._poly(1)(np.asarray(y, dtype=float))

    def second_derivative(self, y):
        return self._poly(2)(np.asarray(y, dtype=float))

    @cached_property
    def _arc_table(self):
        yf = np.linspace(self.y0, self.y1, 20001)
        g = np.hypot(1.0, self.slope(yf))
        s = np.concatenate(([0.0], np.cumsum(0.5 * (g[1:] + g[:-1]) * np.diff(yf))))
        return yf, s

    def at_arc_length(self, t):
        yf, s = self._arc_table
        y = np.interp(t, s, yf)
        return y, self.z(y)

    def length(self) -> float:
        """Arc length [mm] (trapezoidal rule on 20000 intervals)."""
        return float(self._arc_table[1][-1])

    def mirrored(self):
        c = tuple(ck * (-1.0) ** k for k, ck in enumerate(self.coefficients))
        return Polynomial(self.name, -self.y1, -self.y0, c)


AnyElement = CircularArc | StraightLine | Polynomial


@dataclass(frozen=True)
class PiecewiseCurve:
    """An exact profile definition: consecutive elements, a graph ``z(y)`` [mm].

    At a joint the element that ends there (on the gauge / flange-back side, smaller
    ``y``) is used, in evaluation and in sampling; this reproduces the joint values of
    ``docs/standards.md`` §1.1 (e.g. ``F(-35) = 6.8675`` from section D).  The elements of
    S1002 meet with value jumps of up to 1.2e-4 mm (rounding of the published
    coefficients, ``docs/standards.md`` §1.1).
    """

    name: str
    elements: tuple[AnyElement, ...]

    def __post_init__(self):
        for a, b in zip(self.elements[:-1], self.elements[1:]):
            if not math.isclose(a.y1, b.y0, rel_tol=0.0, abs_tol=1e-9):
                raise ProfileError(f"{self.name}: element {a.name} ends at y={a.y1} but {b.name} starts at y={b.y0}")

    @property
    def y_range(self) -> tuple[float, float]:
        """Lateral range of the definition [mm]."""
        return self.elements[0].y0, self.elements[-1].y1

    @property
    def joints(self) -> np.ndarray:
        """Lateral positions of the inner joints between elements [mm]."""
        return np.array([e.y0 for e in self.elements[1:]])

    def joint_jumps(self) -> tuple[np.ndarray, np.ndarray]:
        """Value jump [mm] and tangent-angle jump [rad] at each inner joint (field side minus gauge side)."""
        a, b = self.elements[:-1], self.elements[1:]
        dz = np.array([float(e2.z(e2.y0) - e1.z(e1.y1)) for e1, e2 in zip(a, b)])
        da = np.array([math.atan(float(e2.slope(e2.y0))) - math.atan(float(e1.slope(e1.y1))) for e1, e2 in zip(a, b)])
        return dz, da

    def continuous_joints(self, tol: float = CONTINUITY_TOL) -> np.ndarray:
        """True at the inner joints whose value jump is at most ``tol`` [mm]."""
        return np.abs(self.joint_jumps()[0]) <= tol

    def element_index(self, y) -> np.ndarray:
        """Index of the element that defines ``z`` at ``y``; ProfileError outside the range."""
        y = np.asarray(y, dtype=float)
        lo, hi = self.y_range
        bad = ~np.isfinite(y) | (y < lo) | (y > hi)
        if bad.any():
            v = y[bad].ravel()[0]
            raise ProfileError(f"{self.name}: y = {v!r} mm is outside the definition range [{lo:g}, {hi:g}] mm")
        ends = np.array([e.y1 for e in self.elements])
        return np.clip(np.searchsorted(ends, y, side="left"), 0, len(self.elements) - 1)

    def _evaluate(self, y, what: str) -> np.ndarray:
        y = np.asarray(y, dtype=float)
        idx = self.element_index(y)
        out = np.empty(y.shape, dtype=float)
        for i, e in enumerate(self.elements):
            m = idx == i
            if m.any():
                out[m] = getattr(e, what)(y[m])
        return out

    def z(self, y) -> np.ndarray:
        """``z(y)`` [mm]."""
        return self._evaluate(y, "z")

    def slope(self, y) -> np.ndarray:
        """``dz/dy`` [-] (infinite at a vertical tangent)."""
        return self._evaluate(y, "slope")

    def second_derivative(self, y) -> np.ndarray:
        """``d2z/dy2`` [1/mm]."""
        return self._evaluate(y, "second_derivative")

    def curvature(self, y) -> np.ndarray:
        """Curvature ``z'' / (1 + z'^2)^(3/2)`` [1/mm], the sign convention of ``Profile.curvature``."""
        d1 = self.slope(y)
        d2 = self.second_derivative(y)
        with np.errstate(invalid="ignore", over="ignore"):
            return d2 / (1.0 + d1**2) ** 1.5

    def sample(
        self,
        spacing: float = DEFAULT_SPACING,
        *,
        joint_spacing: float = DEFAULT_JOINT_SPACING,
        bridge: float = DEFAULT_BRIDGE,
    ) -> tuple[np.ndarray, np.ndarray]:
        """Points on the curve: the joints exactly, arc-length steps ``<= spacing`` [mm].

        Each element is sampled in its arc length: the steps start at ``joint_spacing``
        at both ends of the element and grow geometrically (ratio
        :data:`GRADING_RATIO`) to ``spacing``.  The fine steps at the joints keep the
        interpolating spline close to the definition where the curvature jumps (a jump
        ``dk`` makes a cubic spline ring with an amplitude of order ``dk h^2``).  Arcs are
        stepped in angle, lines in ``y``, polynomials through their numerically
        integrated arc length; every point lies exactly on its element.

        Where two elements do not meet (value jump above :data:`CONTINUITY_TOL`: the
        S1002 joints C/D at -35 mm, 1.2e-4 mm, and B/C at -26 mm, 3.7e-5 mm, from the
        rounding of the published coefficients, ``docs/standards.md`` §1.1) no point is
        placed within ``bridge`` of the joint, so an interpolating spline blends across
        the jump instead of stepping within one sample interval (which would put a
        spurious slope of 0.1° and a curvature spike of the size of 1/13 mm⁻¹ there).

        Parameters
        ----------
        spacing : float
            Largest step [mm] (outside the bridges).
        joint_spacing : float
            First step next to a joint [mm]; ``joint_spacing >= spacing`` gives uniform
            steps.
        bridge : float
            Half-width of the point-free interval around a discontinuous joint [mm]; 0
            keeps the joint point (from the element that ends there).
        """
        if not (isinstance(bridge, (int, float)) and bridge >= 0 and math.isfinite(bridge)):
            raise ProfileError(f"{self.name}: sampling bridge must be a non-negative number of mm, got {bridge!r}")
        for what, v in (("spacing", spacing), ("joint_spacing", joint_spacing)):
            if not (isinstance(v, (int, float)) and v > 0 and math.isfinite(v)):
                raise ProfileError(f"{self.name}: sampling {what} must be a positive number of mm, got {v!r}")
        ys, zs = [], []
        last = len(self.elements) - 1
        smooth = self.continuous_joints()
        for i, e in enumerate(self.elements):
            fine_start = joint_spacing if i == 0 or smooth[i - 1] else None
            fine_end = joint_spacing if i == last or smooth[i] else None
            t = _graded_steps(e.length(), spacing, fine_start, fine_end)
            y, z = e.at_arc_length(t)
            y[0], y[-1] = e.y0, e.y1  # the joints exactly
            z[0], z[-1] = e.z(e.y0), e.z(e.y1)
            if i > 0:  # the joint belongs to the element that ends there
                y, z = y[1:], z[1:]
            ys.append(y)
            zs.append(z)
        y, z = np.concatenate(ys), np.concatenate(zs)
        if bridge > 0:
            keep = np.ones(y.shape, dtype=bool)
            for yj in self.joints[~smooth]:
                keep &= np.abs(y - yj) >= bridge
            y, z = y[keep], z[keep]
        return y + 0.0, z + 0.0  # + 0.0 turns -0.0 (mirrored joints) into 0.0

    def bridges(self, bridge: float = DEFAULT_BRIDGE) -> tuple[tuple[float, float], ...]:
        """The point-free intervals ``(y_joint - bridge, y_joint + bridge)`` of :meth:`sample` [mm]."""
        return tuple((float(yj - bridge), float(yj + bridge)) for yj in self.joints[~self.continuous_joints()])


def _ramp(first: float, spacing: float) -> np.ndarray:
    steps = [first]
    while steps[-1] * GRADING_RATIO < spacing:
        steps.append(steps[-1] * GRADING_RATIO)
    return np.cumsum(steps)


def _graded_steps(length: float, spacing: float, first_start: float | None, first_end: float | None) -> np.ndarray:
    """Parameters ``0 = t_0 < ... < t_n = length``: steps ``<= spacing``, growing from
    ``first_start`` / ``first_end`` at the two ends (``None``: no grading at that end)."""
    left = _ramp(first_start, spacing) if first_start is not None and first_start < spacing else np.empty(0)
    right = _ramp(first_end, spacing) if first_end is not None and first_end < spacing else np.empty(0)
    a = left[-1] if left.size else 0.0
    b = length - (right[-1] if right.size else 0.0)
    if b - a <= 0.0:  # shorter than its ramps: uniform steps of the finest size
        finest = min(x for x in (first_start, first_end, spacing) if x is not None)
        return np.linspace(0.0, length, max(1, math.ceil(length / finest)) + 1)
    middle = np.linspace(a, b, max(1, math.ceil((b - a) / spacing)) + 1)
    t = np.concatenate(([0.0], left[:-1], middle, length - right[-2::-1], [length]))
    return np.unique(t)


# ============================================================================ S1002
#: Citation of the S1002 definition.
S1002_SOURCE = (
    "EN 13715:2006+A1:2010 (and 2020), S1002 tread profile annex, and UIC 510-2 (4th ed. 2004): "
    "zone equations A-H as published by H. Netter (DLR), docs/standards.md §1.1"
)
#: Range of the S1002 zone equations: flange back to the outer end of section A [mm].
S1002_RANGE = (-70.0, 60.0)
#: Outer end of the optional 45° chamfer (GENSYS ``S1002.wheel``, not EN 13715) [mm].
S1002_CHAMFER_END = 65.0

_S1002_B = (
    0.0,
    -3.358537058e-02,
    +1.565681624e-03,
    -2.810427944e-05,
    +5.844240864e-08,
    -1.562379023e-08,
    +5.309217349e-15,
    -5.957839843e-12,
    +2.646656573e-13,
)
_S1002_C = (
    4.320221063e03,
    1.038384026e03,
    1.065501873e02,
    6.051367875e00,
    2.054332446e-01,
    4.169739389e-03,
    4.687195829e-05,
    2.252755540e-07,
)

_S1002_ELEMENTS = (
    # docs/standards.md §1.1, ordered from the flange back to the field side
    CircularArc("H", -70.0, -62.764705882, -49.5, 9.519259302, 20.5, +1),
    CircularArc("G", -62.764705882, -49.662510381, -55.0, 16.0, 12.0, +1),
    CircularArc("F", -49.662510381, -39.764473993, -58.558326413, 8.834924130, 20.0, +1),
    StraightLine("E", -39.764473993, -38.426669071, -93.576667419, -2.747477419),
    CircularArc("D", -38.426669071, -35.0, -26.210665, 16.446, 13.0, -1),
    Polynomial("C", -35.0, -26.0, tuple(-c for c in _S1002_C)),
    Polynomial("B", -26.0, 32.15796, _S1002_B),
    StraightLine("A", 32.15796, 60.0, 1.364323640, -0.066666667),
)
#: The S1002 definition (sections H ... A, flange back to field side).
S1002_CURVE = PiecewiseCurve("S1002", _S1002_ELEMENTS)
_S1002_CHAMFER = StraightLine("chamfer 45°", 60.0, S1002_CHAMFER_END, float(_S1002_ELEMENTS[-1].z(60.0)) + 60.0, -1.0)
_S1002_CURVE_CHAMFER = PiecewiseCurve("S1002 with 45° chamfer", _S1002_ELEMENTS + (_S1002_CHAMFER,))


def s1002_curve(*, chamfer: bool = False) -> PiecewiseCurve:
    """The S1002 definition as a :class:`PiecewiseCurve`.

    Parameters
    ----------
    chamfer : bool
        Append the 45° outer chamfer from ``y = 60`` to ``65`` mm (``z`` from -2.636 to
        -7.636 mm) of the GENSYS file ``S1002.wheel`` ("nominal S1002 with added
        corner").  It is **not** part of EN 13715 (``docs/standards.md`` §1.1); off by default.
    """
    return _S1002_CURVE_CHAMFER if chamfer else S1002_CURVE


def s1002_z(y, *, chamfer: bool = False) -> np.ndarray:
    """S1002 profile function ``z = F(y)`` [mm] (EN 13715, sections A-H).

    Parameters
    ----------
    y : array_like
        Lateral position [mm], 0 at the taping line, positive towards the field side,
        within ``[-70, 60]`` (``[-70, 65]`` with ``chamfer``).
    chamfer : bool
        Include the optional 45° chamfer 60 -> 65 mm (not EN 13715).

    Returns
    -------
    numpy.ndarray
        ``z`` [mm], positive downwards (towards a larger radius): ``r = r0 + z``.
        ``F(0) = 0``, ``F(-55) = 28`` (flange tip).  At a joint, the section that
        ends there (flange-back side) is used.

    Raises
    ------
    ProfileError
        ``y`` outside the definition range or not finite.

    References
    ----------
    ``docs/standards.md`` §1.1 (zone equations with folded-in signs); EN 13715 S1002 annex.
    """
    return s1002_curve(chamfer=chamfer).z(y)


def s1002_slope(y, *, chamfer: bool = False) -> np.ndarray:
    """Exact ``dF/dy`` of S1002 [-] (``+inf`` at the vertical tangent ``y = -70``)."""
    return s1002_curve(chamfer=chamfer).slope(y)


def s1002_second_derivative(y, *, chamfer: bool = False) -> np.ndarray:
    """Exact ``d2F/dy2`` of S1002 [1/mm]."""
    return s1002_curve(chamfer=chamfer).second_derivative(y)


def s1002_curvature(y, *, chamfer: bool = False) -> np.ndarray:
    """Exact curvature ``F'' / (1 + F'^2)^(3/2)`` of S1002 [1/mm].

    Same sign convention as :meth:`Profile.curvature`: positive where ``z`` (down) is
    locally minimal, i.e. where the wheel tread is laterally hollow.  At the taping line
    ``F''(0) = 3.13136e-3`` mm⁻¹: radius 319.9 mm, hollow (``docs/standards.md`` §1.1), so
    ``Profile.lateral_radius`` (convex positive) gives -319.9 mm there.
    """
    return s1002_curve(chamfer=chamfer).curvature(y)


# ============================================================================ rail heads
_EN13674_SOURCE = (
    "EN 13674-1:2011+A1:2017 rail head ({name}): tangent chain {chain}, flank 1:{n:g} "
    "(as implemented by rohrbecka/EN13674 P{name}.swift), docs/standards.md §1.2"
)


@dataclass(frozen=True)
class RailHeadDefinition:
    """Parameters of an EN 13674-1 rail head (``docs/standards.md`` §1.2, §3.2).

    Parameters
    ----------
    name : str
        Designation (``"60E1"``).
    radii : tuple of float
        Radii of the tangent chain from the crown outwards [mm].
    break_widths : tuple of float
        Full widths ``2 y_i`` at which each arc but the last ends [mm].
    flank_inclination : float
        ``n`` of the head flank inclination 1:n (n vertical : 1 horizontal) [-].
    fillet_radius : float
        Radius of the fillet between flank and underside of the head [mm].
    underside_depth : float
        Depth ``d`` of the underside line on the centre line [mm].
    underside_slope : float
        ``m`` of the underside slope 1:m, rising outwards [-].
    source : str
        Citation.
    """

    name: str
    radii: tuple[float, ...]
    break_widths: tuple[float, ...]
    flank_inclination: float
    fillet_radius: float
    underside_depth: float
    underside_slope: float
    source: str

    def __post_init__(self):
        if len(self.break_widths) != len(self.radii) - 1:
            raise ProfileError(
                f"rail head {self.name}: {len(self.radii)} radii need {len(self.radii) - 1} break widths, "
                f"got {len(self.break_widths)}"
            )


def _en13674(name, radii, widths, n, rf, d, m, *, source=None):
    chain = " -> ".join(f"R{r:g}" for r in radii) + " (break widths " + " / ".join(f"{w:g}" for w in widths) + " mm)"
    return RailHeadDefinition(
        name, tuple(radii), tuple(widths), n, rf, d, m, source or _EN13674_SOURCE.format(name=name, chain=chain, n=n)
    )


#: The rail heads of the library (``docs/standards.md`` §1.2 and §3.6).
RAIL_HEADS: dict[str, RailHeadDefinition] = {
    "60E1": _en13674("60E1", (300.0, 80.0, 13.0), (20.456, 52.053), 20.0, 3.0, 51.0, 2.75),
    "UIC60-21/52": _en13674(
        "UIC60-21/52",
        (300.0, 80.0, 13.0),
        (21.0, 52.0),
        20.0,
        3.0,
        51.0,
        2.75,
        source=(
            "circulated 'UIC60' variant: 60E1 (EN 13674-1) arcs R300 -> R80 -> R13 with break widths 21.0 / 52.0 mm "
            "instead of 20.456 / 52.053, fitted to the Manchester benchmark rail, GENSYS uic60i00.rail and the "
            "EN 15302 benchmark rail (docs/standards.md §1.2)"
        ),
    ),
    "54E1": _en13674("54E1", (300.0, 80.0, 13.0), (20.024, 49.727), 20.0, 3.0, 49.4, 2.75),
    "60E2": _en13674("60E2", (200.0, 70.0, 16.0, 8.0), (23.778, 48.913, 70.774), 20.0, 3.0, 51.0, 2.75),
    "49E1": _en13674("49E1", (300.0, 80.0, 13.0), (15.267, 46.835), 17.2, 2.0, 51.5, 3.0),
    "56E1": _en13674("56E1", (305.0, 80.0, 12.7), (11.787, 51.235), 20.0, 3.0, 49.21, 2.75),
}


@dataclass(frozen=True)
class RailHeadGeometry:
    """Derived geometry of a rail head in the canonical frame (field-side values, y >= 0).

    Attributes
    ----------
    definition : RailHeadDefinition
    centres : tuple of (float, float)
        Centres of the arcs of the tangent chain, crown first [mm].
    tangency : (float, float)
        Point where the last arc meets the straight flank [mm].
    flank_bottom : (float, float)
        End of the straight flank, start of the fillet [mm].
    fillet_centre : (float, float)
        Centre of the fillet [mm].
    underside_point : (float, float)
        Point where the fillet meets the underside of the head [mm].
    curve : PiecewiseCurve
        Both halves from the gauge-side flank bottom to the field-side flank bottom.
    """

    definition: RailHeadDefinition
    centres: tuple[tuple[float, float], ...]
    tangency: tuple[float, float]
    flank_bottom: tuple[float, float]
    fillet_centre: tuple[float, float]
    underside_point: tuple[float, float]
    curve: PiecewiseCurve

    @property
    def head_width_at_tangency(self) -> float:
        """``2 y`` of the arc -> flank tangency [mm] (``docs/standards.md`` §1.2)."""
        return 2.0 * self.tangency[0]


def rail_head_geometry(definition: RailHeadDefinition | str) -> RailHeadGeometry:
    """Construct the tangent chain of a rail head (``docs/standards.md`` §1.2).

    The crown arc ``R1`` has its centre at ``(0, R1)``.  A point of arc ``i`` is
    ``(cy + R sin t, cz - R cos t)`` with tangent slope ``dz/dy = tan t``; the next arc
    continues with the same ``t`` at the joint, so its centre lies on the common
    normal.  Arc ``i`` ends at the half-width ``y_i = w_i / 2``; the last arc ends at
    ``t = atan(n)`` (flank 1:n).  The straight flank continues to the fillet ``R_f``,
    which is tangent to the flank and to the underside line ``z = d - y / m`` (its centre
    lies ``R_f`` inside the head from both lines).

    Parameters
    ----------
    definition : RailHeadDefinition or str
        A definition or a name of :data:`RAIL_HEADS`.

    Returns
    -------
    RailHeadGeometry
    """
    if isinstance(definition, str):
        definition = RAIL_HEADS[_canonical_rail(definition)]
    R = definition.radii
    half = [w / 2.0 for w in definition.break_widths]
    t_flank = math.atan(definition.flank_inclination)
    cy, cz = 0.0, R[0]
    t = 0.0
    centres = []
    field = []
    y_start = 0.0
    for i, r in enumerate(R):
        if i > 0:  # centre on the common normal at the joint
            py, pz = cy + R[i - 1] * math.sin(t), cz - R[i - 1] * math.cos(t)
            cy, cz = py - r * math.sin(t), pz + r * math.cos(t)
        centres.append((cy, cz))
        if i < len(R) - 1:
            s = (half[i] - cy) / r
            if not (-1.0 < s < 1.0):
                raise ProfileError(f"rail head {definition.name}: arc R{r:g} cannot reach half-width {half[i]:g} mm")
            t_end = math.asin(s)
        else:
            t_end = t_flank
        if t_end <= t:
            raise ProfileError(f"rail head {definition.name}: the tangent chain turns back at arc R{r:g}")
        y_end = cy + r * math.sin(t_end)
        field.append(CircularArc(f"R{r:g}", y_start, y_end, cy, cz, r, -1))
        y_start, t = y_end, t_end
    ty, tz = cy + R[-1] * math.sin(t_flank), cz - R[-1] * math.cos(t_flank)
    # straight flank from the tangency, direction (cos tf, sin tf); fillet centre
    # C(L) = T + L (cos tf, sin tf) - rf (sin tf, -cos tf); its signed distance to the
    # underside line y + m z - m d = 0 (negative inside the head) must be -rf.
    m, d, rf = definition.underside_slope, definition.underside_depth, definition.fillet_radius
    ct, st = math.cos(t_flank), math.sin(t_flank)
    norm = math.hypot(1.0, m)
    c0y, c0z = ty - rf * st, tz + rf * ct
    L = (-rf * norm - (c0y + m * c0z - m * d)) / (ct + m * st)
    if L <= 0:
        raise ProfileError(f"rail head {definition.name}: the fillet does not fit below the flank")
    fy, fz = ty + L * ct, tz + L * st
    fcy, fcz = fy - rf * st, fz + rf * ct
    # foot of the perpendicular from the fillet centre on the underside line
    nu = (1.0 / norm, m / norm)
    dist = (fcy + m * fcz - m * d) / norm
    uy, uz = fcy - dist * nu[0], fcz - dist * nu[1]
    n = definition.flank_inclination
    field.append(StraightLine("flank", ty, fy, tz - n * ty, n))
    gauge = [e.mirrored() for e in reversed(field)]
    curve = PiecewiseCurve(definition.name, tuple(gauge + field))
    return RailHeadGeometry(
        definition=definition,
        centres=tuple(centres),
        tangency=(ty, tz),
        flank_bottom=(fy, fz),
        fillet_centre=(fcy, fcz),
        underside_point=(uy, uz),
        curve=curve,
    )


# ============================================================================ the library
#: Names of the shipped standard profiles.
STANDARD_NAMES: tuple[str, ...] = ("S1002", "60E1", "UIC60-21/52", "54E1", "60E2", "49E1", "56E1")
#: Accepted alternative names -> library name.  "UIC60" is the legacy name of 60E1
#: (``docs/standards.md`` naming note); "UIC60-21-52" is the file-name form of the variant.
ALIASES: dict[str, str] = {"UIC60": "60E1", "UIC60-21-52": "UIC60-21/52"}
_KINDS = {"S1002": "wheel"}


def canonical_name(name: str) -> str:
    """The library name for ``name`` (case-insensitive, aliases resolved).

    Raises
    ------
    ProfileError
        Unknown name; the message lists the known names and aliases.
    """
    if not isinstance(name, str):
        raise ProfileError(f"a standard profile name must be a string, got {name!r}")
    key = name.strip().upper()
    for n in STANDARD_NAMES:
        if n.upper() == key:
            return n
    for alias, n in ALIASES.items():
        if alias.upper() == key:
            return n
    raise ProfileError(
        f"unknown standard profile {name!r}; known: {', '.join(STANDARD_NAMES)} "
        f"(aliases: {', '.join(f'{a} = {n}' for a, n in ALIASES.items())})"
    )


def _canonical_rail(name: str) -> str:
    n = canonical_name(name)
    if n not in RAIL_HEADS:
        raise ProfileError(f"{name!r} is not a rail head; rail heads: {', '.join(RAIL_HEADS)}")
    return n


def csv_filename(name: str) -> str:
    """File name of the shipped CSV of a standard profile (``/`` replaced by ``-``)."""
    return canonical_name(name).replace("/", "-") + ".csv"


def _kind(name: str) -> str:
    return _KINDS.get(name, "rail")


def _source(name: str) -> str:
    return S1002_SOURCE if name == "S1002" else RAIL_HEADS[name].source


@cache
def standard_definition(name: str, *, chamfer: bool = False) -> PiecewiseCurve:
    """The exact definition of a standard profile as a :class:`PiecewiseCurve`.

    Parameters
    ----------
    name : str
        One of :data:`STANDARD_NAMES` or :data:`ALIASES` (case-insensitive).
    chamfer : bool
        S1002 only: include the optional 45° chamfer (not EN 13715).
    """
    n = canonical_name(name)
    if n == "S1002":
        return s1002_curve(chamfer=chamfer)
    if chamfer:
        raise ProfileError(f"chamfer=True applies to the S1002 wheel only, not to the rail {n}")
    return rail_head_geometry(n).curve


def _header_items(name: str, spacing: float, n_points: int, chamfer: bool = False) -> list[tuple[str, str]]:
    kind = _kind(name)
    if kind == "wheel":
        origin = "taping line (nominal rolling circle), 70 mm from the flange back; z = r - r0"
        inclination = "none"
    else:
        origin = "top of the head on the centre line"
        inclination = "upright"
    source = _source(name)
    if chamfer:
        source += "; with the optional 45° chamfer 60->65 mm (GENSYS S1002.wheel, not EN 13715)"
    return [
        ("profile", name),
        ("kind", kind),
        ("side", "right"),
        ("source", source),
        ("convention", "+y field side, +z down"),
        ("origin", origin),
        ("units", "mm"),
        ("inclination", inclination),
        ("points", f"{n_points} ({_sampling_note(name, spacing, chamfer)})"),
        ("generator", f"wrprofile.standards version {GENERATOR_VERSION}"),
    ]


def _sampling_note(name: str, spacing: float, chamfer: bool = False) -> str:
    note = f"exact joint and tangency points, arc-length spacing <= {spacing:g} mm"
    bridges = standard_definition(name, chamfer=chamfer).bridges()
    if bridges:
        where = ", ".join(f"{0.5 * (a + b):g}" for a, b in bridges)
        note += (
            f"; no points within {DEFAULT_BRIDGE:g} mm of the joints at y = {where} mm, where the published "
            "sections do not meet (jumps up to 1.2e-4 mm)"
        )
    return note


def standard_profile_exact(
    name: str, *, side: str = "right", spacing: float = DEFAULT_SPACING, chamfer: bool = False
) -> Profile:
    """Generate a standard profile in memory from its exact definition.

    Parameters
    ----------
    name : str
        One of :data:`STANDARD_NAMES` or :data:`ALIASES` (case-insensitive).
    side : {"right", "left"}
        Where the profile is used (coordinates stay canonical).
    spacing : float
        Largest arc-length step between points [mm]; the joints are always included.
    chamfer : bool
        S1002 only: include the optional 45° chamfer (not EN 13715).

    Returns
    -------
    Profile
        ``analytic=True``, provenance citing the standard.
    """
    n = canonical_name(name)
    _check_side(side)
    y, z = standard_definition(n, chamfer=chamfer).sample(spacing)
    steps = [f"generated from the exact definition ({_sampling_note(n, spacing, chamfer)})"]
    alias = _requested_alias(name)
    if alias is not None:
        steps.insert(0, _alias_step(alias, n))
    source = dict(_header_items(n, spacing, y.size, chamfer))["source"]
    return Profile(
        n, y, z, kind=_kind(n), side=side, provenance=Provenance(source=source, steps=tuple(steps)), analytic=True
    )


def _requested_alias(name: str) -> str | None:
    """``name`` (stripped) when it is one of :data:`ALIASES`, else None."""
    key = name.strip().upper()
    return name.strip() if any(a.upper() == key for a in ALIASES) else None


def _alias_step(requested: str, n: str) -> str:
    if n == "60E1":
        return f"requested as {requested!r}, the legacy name of 60E1 (EN 13674-1)"
    return f"requested as {requested!r}, an alias of {n}"


def _check_side(side: str) -> None:
    if side not in SIDES:
        raise ProfileError(f"side must be one of {SIDES}, got {side!r}")


# ---------------------------------------------------------------------------- CSV
#: The ``table`` value of a profile's sidecar (the same as ``wrprofile.io.csvfmt.PROFILE_TABLE``).
PROFILE_TABLE = "wrprofile profile"


def format_csv(profile: Profile) -> str:
    """The canonical CSV text of ``profile``: the column line and the rows (12 decimals, exact
    to 5e-13 mm), nothing else, so ``pandas.read_csv`` loads it as it is."""
    rows = "".join(f"{a:.12f},{b:.12f}\n" for a, b in zip(profile.y, profile.z))
    return CSV_COLUMNS + "\n" + rows


def sidecar_text(items: list[tuple[str, str]]) -> str:
    """The JSON sidecar ``<name>.csv.json`` of a shipped profile: ``table`` and the header items."""
    meta = {"table": PROFILE_TABLE, **dict(items), "analytic": True}
    return json.dumps(meta, indent=1, ensure_ascii=False) + "\n"


def generated_csv(name: str) -> str:
    """The CSV text the generator writes for a standard profile (its metadata: :func:`generated_sidecar`)."""
    return format_csv(standard_profile_exact(name))


def generated_sidecar(name: str) -> str:
    """The sidecar text the generator writes beside :func:`generated_csv`."""
    p = standard_profile_exact(name)
    return sidecar_text(_header_items(p.name, DEFAULT_SPACING, p.n_points))


def sidecar_filename(name: str) -> str:
    """File name of the shipped sidecar of a standard profile (``60E1.csv.json``)."""
    return csv_filename(name) + ".json"


def parse_csv(text: str, *, label: str = "<csv>") -> tuple[dict[str, str], np.ndarray, np.ndarray]:
    """Parse a canonical CSV: the column line ``y_mm,z_mm`` and rows, after optional
    ``# key: value`` lines (the layout of the generator's version 1 files).

    Returns
    -------
    header : dict
        Header values by key from the ``#`` lines ({} for a plain CSV: the metadata is in
        its sidecar).
    y, z : numpy.ndarray
        Coordinates [mm].

    Raises
    ------
    ProfileFormatError
        Missing column line or malformed rows.
    """
    header: dict[str, str] = {}
    lines = text.splitlines()
    i = 0
    while i < len(lines) and lines[i].startswith("#"):
        key, sep, value = lines[i][1:].partition(":")
        if sep:
            header[key.strip()] = value.strip()
        i += 1
    if i >= len(lines) or lines[i].strip().replace(" ", "") != CSV_COLUMNS:
        found = lines[i].strip() if i < len(lines) else "end of file"
        raise ProfileFormatError(f"{label}: expected the column line {CSV_COLUMNS!r} after the header, found {found!r}")
    rows = [row for row in lines[i + 1 :] if row.strip()]
    try:  # numpy's C reader (a third of the time of a list of split rows; the same numbers)
        data = (np.loadtxt(io.StringIO("\n".join(rows)), delimiter=",", comments=None, ndmin=2, dtype=float)
                if rows else np.empty((0, 2)))
        if data.shape[1] != 2:
            raise ValueError(f"{data.shape[1]} numbers per row")
    except ValueError as exc:
        raise ProfileFormatError(f"{label}: malformed data rows ({exc}); expected two numbers per row") from None
    return header, data[:, 0].copy(), data[:, 1].copy()


def parse_sidecar(text: str, *, label: str = "<sidecar>") -> dict[str, str]:
    """The header items of a shipped profile's sidecar (JSON) as ``{key: text}``."""
    try:
        meta = json.loads(text)
    except ValueError as exc:
        raise ProfileFormatError(f"{label}: not valid JSON ({exc}); regenerate it with tools/generate_profiles.py") \
            from None
    if not isinstance(meta, dict) or meta.get("table") != PROFILE_TABLE:
        raise ProfileFormatError(f"{label}: not a profile sidecar (no \"table\": \"{PROFILE_TABLE}\"); regenerate it "
                                 "with tools/generate_profiles.py")
    return {str(k): str(v) for k, v in meta.items() if k != "table"}


@cache
def _load(n: str, side: str, requested_alias: str | None) -> Profile:
    if side != "right":  # same points and curve (the spline fit is shared)
        return _load(n, "right", requested_alias).with_side(side)
    fname = csv_filename(n)
    try:
        text = resource_text("profiles", fname)
    except FileNotFoundError:
        raise ProfileFormatError(
            f"the shipped profile file profiles/{fname} is missing from the installation; "
            "regenerate it with tools/generate_profiles.py and reinstall"
        ) from None
    header, y, z = parse_csv(text, label=f"profiles/{fname}")
    try:
        side_text = resource_text("profiles", sidecar_filename(n))
    except FileNotFoundError:
        side_text = None
    if side_text is not None:
        header = {**parse_sidecar(side_text, label=f"profiles/{sidecar_filename(n)}"), **header}
    steps = [f"loaded from the shipped standard profiles profiles/{fname} ({header.get('generator', '?')})"]
    if requested_alias is not None:
        steps.insert(0, _alias_step(requested_alias, n))
    p = Profile(
        n,
        y,
        z,
        kind=header.get("kind", _kind(n)),
        side=side,
        provenance=Provenance(source=header.get("source", _source(n)), format="csv", steps=tuple(steps)),
        analytic=True,
    )
    _ = p.band  # build the spline and the z(y) table once, for the cached instance
    return p


def standard_name_of(spec: str) -> str:
    """The canonical standard name of ``spec`` (a name that is no existing file).

    Raises
    ------
    ProfileError
        ``spec`` is no standard name: "no such file" when it looks like a path (a suffix or a
        folder separator), else "neither a file nor a standard profile"; the message lists
        the standard names.
    """
    try:
        return canonical_name(str(spec))
    except ProfileError:
        from pathlib import Path

        text = str(spec)
        looks_like_path = Path(text).suffix != "" or "/" in text or "\\" in text
        what = f"no such file: {spec}" if looks_like_path else f"{spec!r} is neither a file nor a standard profile"
        raise ProfileError(f"{what} (standard profiles: {', '.join(STANDARD_NAMES)})") from None


def load_standard(spec: str, *, kind: str | None = None, side: str | None = "right", align: bool = True) -> Profile:
    """The standard profile named ``spec`` as a loader gives it (``wrprofile.load``,
    ``wrprofile.io.load_profile`` when no file of that name exists).

    Parameters
    ----------
    spec : str
        A standard name or alias (:func:`standard_name_of`).
    kind : {"wheel", "rail"} or None
        The kind expected (``ProfileKindError`` for the other).
    side : {"right", "left"} or None
        Where the profile is used (None: right).
    align : bool
        ``False`` (keep the profile's own origin) is a no-op for a standard profile, whose own
        origin is the canonical one; it is recorded in the provenance.

    Raises
    ------
    ProfileError, ProfileKindError
    """
    from dataclasses import replace

    from wrprofile.errors import ProfileKindError

    kind = check_kind(kind)
    standard_name_of(spec)  # the error naming the standard names
    profile = standard_profile(str(spec), side=side or "right")
    if kind is not None and profile.kind != kind:
        raise ProfileKindError(
            f"a {profile.kind} given where a {kind} is expected: {spec} is the standard {profile.kind} profile "
            f"{profile.name}"
        )
    if align is False:
        # meaningful, and a no-op: the definition's own origin is the canonical one
        origin = ("the flange back at y = -70, the taping line at y = 0, z(0) = 0" if profile.kind == "wheel" else
                  "the top of the head at z = 0 on its centre line y = 0")
        profile = replace(profile, provenance=profile.provenance.with_step(
            f"not aligned (align=False): the standard's own origin is kept - it is the canonical one ({origin}), "
            "so nothing moves"))
    return profile


def standard_profile(name: str, *, side: str = "right") -> Profile:
    """A standard profile from the shipped library.

    Parameters
    ----------
    name : str
        ``"S1002"``, ``"60E1"``, ``"UIC60-21/52"``, ``"54E1"``, ``"60E2"``, ``"49E1"``,
        ``"56E1"``, case-insensitive; ``"UIC60"`` is accepted as the legacy name of
        ``"60E1"`` (recorded in the provenance).
    side : {"right", "left"}
        Where the profile is used; the coordinates are the canonical right-hand
        description in both cases (``docs/methods.md`` §1.1).

    Returns
    -------
    Profile
        Immutable, ``analytic=True``; the same object for repeated calls.

    Raises
    ------
    ProfileError
        Unknown name (the message lists the known ones) or side.
    """
    n = canonical_name(name)
    _check_side(side)
    return _load(n, side, _requested_alias(name))
