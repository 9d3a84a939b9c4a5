"""Rigid wheel–rail contact for every lateral shift of the wheelset.

``../shared/spec/methods.md`` §2; conventions in ``docs/conventions.md``.

For each lateral shift ``y`` the rigid wheelset rests on both rails.  With the wheel
surfaces in the track frame and the rail surfaces ``z_r(s)``, the vertical gap on each
side is ``g(s) = z_r(s) - z_w(s)`` (``z`` down), and the contact conditions are
``min g_left = 0 = min g_right`` (§2.1).  The roll angle ``φ`` (exact rotation about the
wheelset centre) is the root of ``f(φ) = δ_right(φ) - δ_left(φ)``, where ``δ`` is the
minimum gap with the wheelset centre at ``z = 0``; the vertical position then closes
both gaps.  ``f`` is continuous (a minimum of continuous functions) and decreasing
(≈ ``-2 e0``); it is solved by a safeguarded Newton iteration (bisection fallback inside
a bracket) whose derivative comes from the envelope theorem,
``dδ/dφ = -tanθ (z_t - z_c) - (y_t - y)`` at the contact point (``θ`` the tangent
slope, ``(y, z_c)`` the wheelset centre).

The search on each side is vectorised over all shifts (no Python loop over points or
shifts):

1. coarse: the gap at wheel points every ``COARSE_STEP`` mm; local minima within
   ``tolerance + COARSE_MARGIN`` of the smallest are candidates (at most
   ``MAX_CANDIDATES``, closer than ``MERGE_DISTANCE`` merged);
2. fine: the gap on a ``FINE_STEP`` grid around each candidate, and a parabola through
   the smallest three values;
3. polish: Newton's method on the exact smooth curves of both profiles for the common
   tangent (equal lateral position and parallel tangents), which makes the contact
   point as exact as the splines.

Multiple contact points (§2.2): every candidate whose polished gap is within
``tolerance`` (default 0.01 mm) of the global minimum counts as a contact point; the
best other one is reported as the secondary point with its gap.  Contact jumps: where
the primary contact point moves by more than ``JUMP_DETECT`` mm between neighbouring
shifts, the cell is bisected until it is ``JUMP_RESOLUTION`` (1e-4 mm) wide; if the
position still differs by more than ``JUMP_CONFIRM`` mm across it, it is a jump.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, fields

import numpy as np

from wrprofile.assembly import RailPlacement, Setup, rail_placement
from wrprofile.deltar import DeltaRFunction
from wrprofile.errors import ContactError, NoContactError, ShiftRangeError

__all__ = [
    "contact_table",
    "ContactTable",
    "ContactJump",
    "DEFAULT_SHIFTS",
    "DEFAULT_TOLERANCE",
    "FLANGE_ANGLE_THRESHOLD",
]

#: Default lateral shifts: -10 ... 10 mm in 0.1 mm steps [mm].
DEFAULT_SHIFTS = np.round(np.arange(-100, 101) * 0.1, 10)
#: Tolerance on the gap for multiple contact points (``methods.md`` §2.2) [mm].
DEFAULT_TOLERANCE = 0.01
#: Contact angle above which a wheel is in flange contact (``methods.md`` §4) [rad].
FLANGE_ANGLE_THRESHOLD = math.radians(45.0)

COARSE_STEP = 0.5  # [mm] wheel-point spacing of the coarse search
COARSE_MARGIN = 0.05  # [mm] slack on the coarse gap (grid error of 0.5 mm at R = 13 mm is 2.4e-3)
FINE_STEP = 0.02  # [mm]
MAX_CANDIDATES = 3
MERGE_DISTANCE = 1.5  # [mm] candidates closer than this on the wheel are one basin
EDGE_MARGIN = 0.05  # [mm] contact closer than this to the end of the data is "at the edge"
JUMP_DETECT = 1.0  # [mm] primary wheel contact moving more than this between shifts
JUMP_CONFIRM = 0.5  # [mm] ... and still more than this across a JUMP_RESOLUTION cell
JUMP_RESOLUTION = 1e-4  # [mm]
ROLL_TOL = 1e-10  # [mm] |δ_R - δ_L| at convergence
_DENSE = 0.01  # [mm] spacing of the lookup tables
_SIDES = ("left", "right")


# ---------------------------------------------------------------------- geometry per side
@dataclass(frozen=True, eq=False)
class _Side:
    """Precomputed tables of one wheel and its rail (internal)."""

    name: str
    sign: float
    wheel: object
    rail: object
    placement: RailPlacement
    e: float  # wheel origin offset from the wheelset centre [mm]
    r0: float
    u_tab: np.ndarray  # wheel canonical y, dense uniform
    zw_tab: np.ndarray
    sw_tab: np.ndarray  # wheel arc length at u_tab
    u_coarse: np.ndarray
    zw_coarse: np.ndarray
    yr_tab: np.ndarray  # rail surface in the track frame, y increasing
    zr_tab: np.ndarray
    sr_tab: np.ndarray  # rail arc length at yr_tab


def _monotone_run(v: np.ndarray) -> slice:
    inc = np.diff(v) > 0
    edges = np.flatnonzero(np.diff(np.concatenate(([0], inc.astype(np.int8), [0]))))
    starts, stops = edges[::2], edges[1::2]
    if starts.size == 0:
        return slice(0, 1)
    k = int(np.argmax(stops - starts))
    return slice(starts[k], stops[k] + 1)


def _prepare_side(setup: Setup, side: str) -> _Side:
    sign = 1.0 if side == "right" else -1.0
    wheel, rail = setup.wheel(side), setup.rail(side)
    lo, hi = wheel.band
    n = int(math.floor((hi - lo) / _DENSE)) + 1
    u_tab = lo + _DENSE * np.arange(n)
    sw_tab = wheel.s_at(u_tab)
    _, zw_tab = wheel.curve(sw_tab)
    step = max(1, int(round(COARSE_STEP / _DENSE)))
    u_coarse, zw_coarse = u_tab[::step], zw_tab[::step]

    placement = rail_placement(setup, side)
    total = rail.arc_length[-1]
    s = np.linspace(0.0, total, max(int(total / _DENSE) + 1, 4 * rail.n_points))
    yc, zc = rail.curve(s)
    yt, zt = placement.to_track(yc, zc, sign)
    if sign < 0:
        yt, zt, s = yt[::-1], zt[::-1], s[::-1]
    run = _monotone_run(yt)
    return _Side(side, sign, wheel, rail, placement, setup.wheel_origin_offset, setup.r0_of(side),
                 u_tab, zw_tab, sw_tab, u_coarse, zw_coarse, yt[run], zt[run], s[run])


# ---------------------------------------------------------------------- one side, many shifts
def _gap(sd: _Side, u, zw, y, c, s):
    """Vertical gap at wheel points ``u`` (canonical, with radial offsets ``zw``) [mm].

    ``y``, ``c``, ``s`` broadcast against ``u``: shift and cos/sin of the roll angle.
    The wheelset centre is at ``z = 0``; +inf where there is no rail below the point.
    """
    Y = sd.sign * (sd.e + u)
    Z = sd.r0 + zw
    yt = y + Y * c - Z * s
    zt = Y * s + Z * c
    zr = np.interp(yt, sd.yr_tab, sd.zr_tab, left=np.inf, right=np.inf)
    return zr - zt


def _candidates(sd: _Side, y, c, s, tolerance):
    """Coarse search: indices into ``u_coarse`` of up to MAX_CANDIDATES local minima, (n, K)."""
    g = _gap(sd, sd.u_coarse[None, :], sd.zw_coarse[None, :], y[:, None], c[:, None], s[:, None])
    n, m = g.shape
    pad = np.full((n, 1), np.inf)
    left = np.concatenate((pad, g[:, :-1]), axis=1)
    right = np.concatenate((g[:, 1:], pad), axis=1)
    finite = np.isfinite(g)
    local = finite & (g < left) & (g <= right)
    gmin = np.min(np.where(finite, g, np.inf), axis=1)
    if not np.all(np.isfinite(gmin)):
        i = int(np.flatnonzero(~np.isfinite(gmin))[0])
        raise NoContactError(
            f"{sd.name} wheel {sd.wheel.label} and rail {sd.rail.label} never touch at shift y = {y[i]:.4f} mm: "
            "no rail lies below the wheel; check the gauge, flange-back spacing and rail origin offset"
        )
    cand = np.where(local & (g <= gmin[:, None] + tolerance + COARSE_MARGIN), g, np.inf)
    k = min(MAX_CANDIDATES * 2, m)
    idx = np.argpartition(cand, k - 1, axis=1)[:, :k] if k < m else np.tile(np.arange(m), (n, 1))
    val = np.take_along_axis(cand, idx, axis=1)
    order = np.argsort(val, axis=1)
    idx, val = np.take_along_axis(idx, order, axis=1), np.take_along_axis(val, order, axis=1)
    # merge candidates in the same basin (closer than MERGE_DISTANCE to a better one)
    keep = np.isfinite(val)
    upos = sd.u_coarse[idx]
    for j in range(1, idx.shape[1]):
        close = np.zeros(n, dtype=bool)
        for i in range(j):
            close |= keep[:, i] & (np.abs(upos[:, j] - upos[:, i]) < MERGE_DISTANCE)
        keep[:, j] &= ~close
    # compact the kept candidates to the front, at most MAX_CANDIDATES
    order = np.argsort(~keep, axis=1, kind="stable")
    idx = np.take_along_axis(idx, order, axis=1)[:, :MAX_CANDIDATES]
    keep = np.take_along_axis(keep, order, axis=1)[:, :MAX_CANDIDATES]
    # a row whose every local minimum vanished (minimum on the data edge) keeps its argmin
    none = ~keep[:, 0]
    if none.any():
        idx[none, 0] = np.argmin(np.where(finite, g, np.inf), axis=1)[none]
        keep[none, 0] = True
    return idx, keep


def _fine(sd: _Side, idx, y, c, s):
    """Fine grid around each candidate plus a parabola: wheel canonical ``u`` (n, K)."""
    w = int(round(COARSE_STEP / FINE_STEP))
    off = FINE_STEP * np.arange(-w, w + 1)
    u = sd.u_coarse[idx][..., None] + off  # (n, K, F)
    u = np.clip(u, sd.u_tab[0], sd.u_tab[-1])
    zw = np.interp(u, sd.u_tab, sd.zw_tab)
    g = _gap(sd, u, zw, y[:, None, None], c[:, None, None], s[:, None, None])
    j = np.argmin(g, axis=2)
    j = np.clip(j, 1, off.size - 2)
    g0 = np.take_along_axis(g, (j - 1)[..., None], 2)[..., 0]
    g1 = np.take_along_axis(g, j[..., None], 2)[..., 0]
    g2 = np.take_along_axis(g, (j + 1)[..., None], 2)[..., 0]
    with np.errstate(invalid="ignore", divide="ignore"):
        den = g0 - 2 * g1 + g2
        t = np.where(np.isfinite(den) & (den > 0), 0.5 * (g0 - g2) / den, 0.0)
    t = np.clip(t, -1.0, 1.0)
    uj = np.take_along_axis(u, j[..., None], 2)[..., 0]
    return np.clip(uj + t * FINE_STEP, sd.u_tab[0], sd.u_tab[-1])


def _wheel_track(sd: _Side, sw, y, c, s, nu=0):
    """Wheel curve point (nu=0) or derivative vector (nu>0) at arc length ``sw`` in the track frame."""
    yw, zw = sd.wheel.curve(sw, nu)
    if nu == 0:
        Y, Z = sd.sign * (sd.e + yw), sd.r0 + zw
        return y + Y * c - Z * s, Y * s + Z * c
    Y, Z = sd.sign * yw, zw
    return Y * c - Z * s, Y * s + Z * c


def _rail_track(sd: _Side, sr, nu=0):
    yr, zr = sd.rail.curve(sr, nu)
    if nu == 0:
        return sd.placement.to_track(yr, zr, sd.sign)
    return sd.placement.direction_to_track(yr, zr, sd.sign)


def _polish(sd: _Side, u, y, c, s, iterations=4):
    """Newton's method for the common tangent on the exact curves.

    Unknowns: wheel and rail arc lengths.  Equations: equal lateral position in the
    track frame, and parallel tangents (zero cross product).
    """
    sw = np.interp(u, sd.u_tab, sd.sw_tab)
    wy, wz = _wheel_track(sd, sw, y, c, s)
    sr = np.interp(wy, sd.yr_tab, sd.sr_tab)
    sw_max, sr_max = sd.wheel.arc_length[-1], sd.rail.arc_length[-1]
    sw0, sr0 = sw, sr
    for _ in range(iterations):
        wy, wz = _wheel_track(sd, sw, y, c, s)
        ty_w, tz_w = _wheel_track(sd, sw, y, c, s, 1)
        ay_w, az_w = _wheel_track(sd, sw, y, c, s, 2)
        ry, rz = _rail_track(sd, sr)
        ty_r, tz_r = _rail_track(sd, sr, 1)
        ay_r, az_r = _rail_track(sd, sr, 2)
        f1 = wy - ry
        f2 = ty_w * tz_r - tz_w * ty_r
        j11, j12 = ty_w, -ty_r
        j21 = ay_w * tz_r - az_w * ty_r
        j22 = ty_w * az_r - tz_w * ay_r
        det = j11 * j22 - j12 * j21
        with np.errstate(invalid="ignore", divide="ignore"):
            dsw = (f1 * j22 - f2 * j12) / det
            dsr = (j11 * f2 - j21 * f1) / det
        ok = np.isfinite(dsw) & np.isfinite(dsr)
        sw = np.where(ok, np.clip(sw - np.where(ok, dsw, 0), 0.0, sw_max), sw)
        sr = np.where(ok, np.clip(sr - np.where(ok, dsr, 0), 0.0, sr_max), sr)
    # fall back to the grid estimate where Newton wandered off (more than a fine cell away)
    bad = (np.abs(sw - sw0) > 2 * COARSE_STEP) | ~np.isfinite(sw) | ~np.isfinite(sr)
    sw = np.where(bad, sw0, sw)
    sr = np.where(bad, np.interp(_wheel_track(sd, sw0, y, c, s)[0], sd.yr_tab, sd.sr_tab), sr)
    return sw, sr


@dataclass
class _SideState:
    """Contact on one side for n shifts (internal; arrays of shape (n,) or (n, K))."""

    delta: np.ndarray  # min gap with the wheelset centre at z = 0
    ddelta: np.ndarray  # d delta / d roll
    sw: np.ndarray  # (n, K) wheel arc length of each candidate
    sr: np.ndarray
    gap: np.ndarray  # (n, K), inf where no candidate
    primary: np.ndarray  # (n,) index of the primary candidate
    edge: np.ndarray  # (n,) primary contact at the end of the data


def _solve_side(sd: _Side, y, phi, tolerance) -> _SideState:
    c, s = np.cos(phi), np.sin(phi)
    idx, keep = _candidates(sd, y, c, s, tolerance)
    u = _fine(sd, idx, y, c, s)
    yy, cc, ss = y[:, None], c[:, None], s[:, None]
    sw, sr = _polish(sd, u, yy, cc, ss)
    wy, wz = _wheel_track(sd, sw, yy, cc, ss)
    ry, rz = _rail_track(sd, sr)
    gap = np.where(keep, rz - wz, np.inf)
    prim = np.argmin(gap, axis=1)
    take = lambda a: np.take_along_axis(a, prim[:, None], 1)[:, 0]  # noqa: E731
    delta = take(gap)
    ty, tz = _wheel_track(sd, take(sw), y, c, s, 1)
    slope = tz / ty
    ddelta = -slope * take(wz) - (take(wy) - y)
    # contact at the end of the wheel data or of the rail data is not a real contact
    swp, srp = take(sw), take(sr)
    wlo, whi = sd.wheel.s_at(np.array([sd.u_tab[0], sd.u_tab[-1]]))
    edge = (swp <= wlo + EDGE_MARGIN) | (swp >= whi - EDGE_MARGIN)
    rlo, rhi = np.min(sd.sr_tab), np.max(sd.sr_tab)
    edge |= (srp <= rlo + EDGE_MARGIN) | (srp >= rhi - EDGE_MARGIN)
    return _SideState(delta, ddelta, sw, sr, gap, prim, edge)


def _solve(sides, y, roll: bool, tolerance):
    """Both sides for shifts ``y``: roll angle and side states."""
    L, R = sides
    n = y.size
    phi = np.zeros(n)
    if not roll:
        return phi, _solve_side(L, y, phi, tolerance), _solve_side(R, y, phi, tolerance)
    lo = np.full(n, -0.1)
    hi = np.full(n, 0.1)
    active = np.arange(n)
    for _ in range(60):
        ya, pa = y[active], phi[active]
        sl = _solve_side(L, ya, pa, tolerance)
        sr_ = _solve_side(R, ya, pa, tolerance)
        f = sr_.delta - sl.delta
        fp = sr_.ddelta - sl.ddelta
        done = np.abs(f) < ROLL_TOL
        # f decreases with phi: f > 0 means the root is at larger phi
        lo[active] = np.where(f > 0, np.maximum(lo[active], pa), lo[active])
        hi[active] = np.where(f < 0, np.minimum(hi[active], pa), hi[active])
        with np.errstate(invalid="ignore", divide="ignore"):
            step = np.where(fp < 0, pa - f / fp, np.nan)
        la, ha = lo[active], hi[active]
        bisect = ~np.isfinite(step) | (step <= la) | (step >= ha)
        new = np.where(bisect, 0.5 * (la + ha), step)
        done |= np.abs(new - pa) < 1e-14
        phi[active] = np.where(done, pa, new)
        if np.all(done):
            break
        active = active[~done]
    else:  # pragma: no cover - Newton with bisection always converges in 60 steps
        raise ContactError(f"the roll angle did not converge at {active.size} shift(s), e.g. y = {y[active[0]]:.4f} mm")
    return phi, _solve_side(L, y, phi, tolerance), _solve_side(R, y, phi, tolerance)


# ---------------------------------------------------------------------- result
@dataclass(frozen=True)
class ContactJump:
    """A discontinuity of the contact point position as the shift varies.

    Attributes
    ----------
    y : float  shift at the jump (middle of the final bracket) [mm]
    side : str  wheel whose contact point jumps
    wheel_y_before, wheel_y_after : float  its wheel contact position below/above the jump [mm]
    delta_r_before, delta_r_after : float  Δr just below and just above the jump [mm]
    bracket : float  width of the final bracket [mm]
    """

    y: float
    side: str
    wheel_y_before: float
    wheel_y_after: float
    delta_r_before: float
    delta_r_after: float
    bracket: float


_PER_SIDE = (
    "r", "contact_angle", "contact_angle_track", "wheel_contact_y", "wheel_contact_z", "rail_contact_y",
    "rail_contact_z", "track_contact_y", "track_contact_z", "wheel_lateral_radius", "rail_lateral_radius",
    "wheel_longitudinal_radius", "n_contacts", "secondary_wheel_contact_y", "secondary_rail_contact_y",
    "secondary_contact_angle", "secondary_r", "secondary_gap", "secondary_wheel_lateral_radius",
    "secondary_rail_lateral_radius", "secondary_wheel_longitudinal_radius",
)

_UNITS = {
    "y": "mm", "delta_r": "mm", "roll": "rad", "z_ws": "mm", "delta_tan_gamma": "",
    "r": "mm", "contact_angle": "rad", "contact_angle_track": "rad", "wheel_contact_y": "mm",
    "wheel_contact_z": "mm", "rail_contact_y": "mm", "rail_contact_z": "mm", "track_contact_y": "mm",
    "track_contact_z": "mm", "wheel_lateral_radius": "mm", "rail_lateral_radius": "mm",
    "wheel_longitudinal_radius": "mm", "n_contacts": "", "secondary_wheel_contact_y": "mm",
    "secondary_rail_contact_y": "mm", "secondary_contact_angle": "rad", "secondary_r": "mm",
    "secondary_gap": "mm", "secondary_wheel_lateral_radius": "mm", "secondary_rail_lateral_radius": "mm",
    "secondary_wheel_longitudinal_radius": "mm",
}


@dataclass(frozen=True, eq=False)
class ContactTable:
    """Contact geometry per lateral shift and side (``methods.md`` §2.3).

    All arrays have one value per shift ``y``.  Per-side quantities have the suffixes
    ``_left`` and ``_right``.  Positions ``wheel_contact_*`` and ``rail_contact_*`` are
    in each profile's own canonical frame (the rail as supplied: upright, or inclined for
    data already inclined); ``track_contact_*`` in the track frame.

    Attributes
    ----------
    y : lateral shift of the wheelset, positive towards the right rail [mm]
    delta_r : rolling-radius difference ``r_right - r_left`` [mm]
    roll : roll angle, positive when the right wheel is lower [rad]
    z_ws : vertical position of the wheelset centre (z down) [mm]
    delta_tan_gamma : ``tan γ_right - tan γ_left`` [-]
    r_* : rolling radius, distance from the axle to the contact point [mm]
    contact_angle_* : angle of the contact tangent to the axle line, positive when the
        normal leans towards the track centre [rad]
    contact_angle_track_* : the same against the track plane [rad]
    wheel_lateral_radius_*, rail_lateral_radius_* : signed lateral radii of curvature of
        the smoothed profiles at the contact point, convex positive [mm]
    wheel_longitudinal_radius_* : radius in the rolling direction, ``r / cos γ`` [mm]
    n_contacts_* : number of contact points (gap within ``tolerance`` of the minimum)
    secondary_* : the best other contact candidate (NaN where none); ``secondary_gap_*``
        is its gap above the primary point [mm] (it is a contact point when within
        ``tolerance``)
    jumps : tuple of ContactJump
    """

    y: np.ndarray
    delta_r: np.ndarray
    roll: np.ndarray
    z_ws: np.ndarray
    delta_tan_gamma: np.ndarray
    r_left: np.ndarray
    r_right: np.ndarray
    contact_angle_left: np.ndarray
    contact_angle_right: np.ndarray
    contact_angle_track_left: np.ndarray
    contact_angle_track_right: np.ndarray
    wheel_contact_y_left: np.ndarray
    wheel_contact_y_right: np.ndarray
    wheel_contact_z_left: np.ndarray
    wheel_contact_z_right: np.ndarray
    rail_contact_y_left: np.ndarray
    rail_contact_y_right: np.ndarray
    rail_contact_z_left: np.ndarray
    rail_contact_z_right: np.ndarray
    track_contact_y_left: np.ndarray
    track_contact_y_right: np.ndarray
    track_contact_z_left: np.ndarray
    track_contact_z_right: np.ndarray
    wheel_lateral_radius_left: np.ndarray
    wheel_lateral_radius_right: np.ndarray
    rail_lateral_radius_left: np.ndarray
    rail_lateral_radius_right: np.ndarray
    wheel_longitudinal_radius_left: np.ndarray
    wheel_longitudinal_radius_right: np.ndarray
    n_contacts_left: np.ndarray
    n_contacts_right: np.ndarray
    secondary_wheel_contact_y_left: np.ndarray
    secondary_wheel_contact_y_right: np.ndarray
    secondary_rail_contact_y_left: np.ndarray
    secondary_rail_contact_y_right: np.ndarray
    secondary_contact_angle_left: np.ndarray
    secondary_contact_angle_right: np.ndarray
    secondary_r_left: np.ndarray
    secondary_r_right: np.ndarray
    secondary_gap_left: np.ndarray
    secondary_gap_right: np.ndarray
    secondary_wheel_lateral_radius_left: np.ndarray
    secondary_wheel_lateral_radius_right: np.ndarray
    secondary_rail_lateral_radius_left: np.ndarray
    secondary_rail_lateral_radius_right: np.ndarray
    secondary_wheel_longitudinal_radius_left: np.ndarray
    secondary_wheel_longitudinal_radius_right: np.ndarray
    jumps: tuple = ()
    setup: Setup | None = field(default=None, repr=False)
    roll_used: bool = True
    tolerance: float = DEFAULT_TOLERANCE
    rail_gauge_points: tuple = ()

    def __post_init__(self):
        for f in fields(self):
            v = getattr(self, f.name)
            if isinstance(v, np.ndarray):
                v.setflags(write=False)

    @property
    def columns(self) -> list[str]:
        """Names of the per-shift array fields."""
        return [f.name for f in fields(self) if isinstance(getattr(self, f.name), np.ndarray)]

    def side(self, name: str, side: str) -> np.ndarray:
        """Per-side quantity ``name`` (e.g. ``"r"``) of ``side``."""
        return getattr(self, f"{name}_{side}")

    def delta_r_function(self) -> DeltaRFunction:
        """Δr(y) with the jumps explicit (``methods.md`` §2.2), for the conicity integration."""
        jy = np.array([j.y for j in self.jumps])
        jb = np.array([j.delta_r_before for j in self.jumps])
        ja = np.array([j.delta_r_after for j in self.jumps])
        label = "contact table" if self.setup is None else (
            f"contact table {self.setup.wheel_right.name} on {self.setup.rail_right.name}")
        return DeltaRFunction(self.y, self.delta_r, jy, jb, ja, source=label)

    def flange_contact_y(self, side: str = "right", threshold: float = FLANGE_ANGLE_THRESHOLD) -> float:
        """First shift at which ``side``'s contact angle exceeds ``threshold`` [mm] (NaN if never).

        For the right wheel the shifts are scanned upwards from the centre, for the left
        wheel downwards (the flanging direction of each wheel).
        """
        a = self.side("contact_angle", side)
        hit = a > threshold
        if not hit.any():
            return float("nan")
        if side == "right":
            cand = np.flatnonzero(hit & (self.y >= self.y.min()))
            return float(self.y[cand[0]])
        cand = np.flatnonzero(hit)
        return float(self.y[cand[-1]])

    def to_dataframe(self):
        """The table as a pandas DataFrame with unit-suffixed columns (``delta_r_mm``, ...)."""
        import pandas as pd

        data = {}
        for name in self.columns:
            base = name
            for suffix in ("_left", "_right"):
                if name.endswith(suffix):
                    base = name[: -len(suffix)]
            unit = _UNITS.get(base, "")
            if base.startswith("n_contacts"):
                col = name
            else:
                col = f"{base}_{unit}{name[len(base):]}" if unit and base != name else (f"{name}_{unit}" if unit else name)
            data[col] = getattr(self, name)
        return pd.DataFrame(data)

    def to_csv(self, path, *, header: dict | None = None) -> None:
        """Write the table as CSV with a ``#`` header (setup, method, jumps), atomically."""
        from wrprofile._atomic import atomic_write_text

        df = self.to_dataframe()
        lines = ["# wrprofile contact table"]
        if self.setup is not None:
            for k, v in self.setup.describe().items():
                lines.append(f"# {k}: {v}")
        lines.append(f"# roll: {'solved (rigid, exact rotation)' if self.roll_used else 'none (each wheel lowered onto its rail)'}")
        lines.append(f"# multiple_contact_tolerance_mm: {self.tolerance:g}")
        for j in self.jumps:
            lines.append(
                f"# jump: y_mm={j.y:.5f} side={j.side} wheel_y_mm={j.wheel_y_before:.4f}->{j.wheel_y_after:.4f} "
                f"delta_r_mm={j.delta_r_before:.5f}->{j.delta_r_after:.5f}"
            )
        for (k, v) in (header or {}).items():
            lines.append(f"# {k}: {v}")
        text = "\n".join(lines) + "\n" + df.to_csv(index=False, float_format="%.9g", lineterminator="\n")
        atomic_write_text(path, text)


# ---------------------------------------------------------------------- the procedure
def _quantities(sd: _Side, st: _SideState, y, phi, tolerance) -> dict:
    """Per-side table columns from the solved state."""
    n = y.size
    rows = np.arange(n)
    c, s = np.cos(phi), np.sin(phi)
    p = st.primary
    sw, sr = st.sw[rows, p], st.sr[rows, p]
    out = {}
    yw, zw = sd.wheel.curve(sw)
    dyw, dzw = sd.wheel.curve(sw, 1)
    yr, zr = sd.rail.curve(sr)
    wy, wz = _wheel_track(sd, sw, y, c, s)
    gamma = -np.arctan2(dzw, dyw)
    r = sd.r0 + zw
    out["r"] = r
    out["contact_angle"] = gamma
    out["contact_angle_track"] = gamma - sd.sign * phi
    out["wheel_contact_y"], out["wheel_contact_z"] = yw, zw
    out["rail_contact_y"], out["rail_contact_z"] = yr, zr
    out["track_contact_y"] = wy
    out["track_contact_z"] = wz + st.delta  # wheelset centre moved from z = 0 to z = delta
    out["wheel_lateral_radius"] = sd.wheel.lateral_radius(yw)
    out["rail_lateral_radius"] = sd.rail.lateral_radius(yr)
    out["wheel_longitudinal_radius"] = r / np.cos(gamma)
    # secondary point: the best other candidate
    gap = st.gap.copy()
    gap[rows, p] = np.inf
    q = np.argmin(gap, axis=1)
    g2 = gap[rows, q]
    has = np.isfinite(g2)
    out["n_contacts"] = 1 + np.sum(np.isfinite(gap) & (gap - st.delta[:, None] <= tolerance), axis=1)
    sw2 = np.where(has, st.sw[rows, q], sw)
    sr2 = np.where(has, st.sr[rows, q], sr)
    yw2, zw2 = sd.wheel.curve(sw2)
    dyw2, dzw2 = sd.wheel.curve(sw2, 1)
    yr2, _ = sd.rail.curve(sr2)
    g_2 = -np.arctan2(dzw2, dyw2)
    nan = np.where(has, 1.0, np.nan)
    out["secondary_wheel_contact_y"] = yw2 * nan
    out["secondary_rail_contact_y"] = yr2 * nan
    out["secondary_contact_angle"] = g_2 * nan
    out["secondary_r"] = (sd.r0 + zw2) * nan
    out["secondary_gap"] = np.where(has, g2 - st.delta, np.nan)
    out["secondary_wheel_lateral_radius"] = sd.wheel.lateral_radius(yw2) * nan
    out["secondary_rail_lateral_radius"] = sd.rail.lateral_radius(yr2) * nan
    out["secondary_wheel_longitudinal_radius"] = (sd.r0 + zw2) / np.cos(g_2) * nan
    return out


def _evaluate(sides, y, roll, tolerance):
    phi, sl, sr = _solve(sides, y, roll, tolerance)
    ql = _quantities(sides[0], sl, y, phi, tolerance)
    qr = _quantities(sides[1], sr, y, phi, tolerance)
    return phi, sl, sr, ql, qr


def _find_jumps(sides, y, ql, qr, roll, tolerance):
    """Locate contact jumps by bisection (vectorised over all suspicious cells)."""
    jumps = []
    for side_name, q, k in (("left", ql, 0), ("right", qr, 1)):
        u = q["wheel_contact_y"]
        cells = np.flatnonzero(np.abs(np.diff(u)) > JUMP_DETECT)
        if cells.size == 0:
            continue
        a, b = y[cells].astype(float), y[cells + 1].astype(float)
        ua, ub = u[cells], u[cells + 1]
        while np.max(b - a) > JUMP_RESOLUTION:
            mid = 0.5 * (a + b)
            _, *_, qlm, qrm = _evaluate(sides, mid, roll, tolerance)
            um = (qlm if k == 0 else qrm)["wheel_contact_y"]
            to_a = np.abs(um - ua) < np.abs(um - ub)
            a = np.where(to_a, mid, a)
            ua = np.where(to_a, um, ua)
            b = np.where(to_a, b, mid)
            ub = np.where(to_a, ub, um)
        real = np.abs(ub - ua) > JUMP_CONFIRM
        if not real.any():
            continue
        a, b, ua, ub = a[real], b[real], ua[real], ub[real]
        _, *_, qla, qra = _evaluate(sides, a, roll, tolerance)
        _, *_, qlb, qrb = _evaluate(sides, b, roll, tolerance)
        dra = qra["r"] - qla["r"]
        drb = qrb["r"] - qlb["r"]
        for i in range(a.size):
            jumps.append(ContactJump(float(0.5 * (a[i] + b[i])), side_name, float(ua[i]), float(ub[i]),
                                     float(dra[i]), float(drb[i]), float(b[i] - a[i])))
    jumps.sort(key=lambda j: j.y)
    return tuple(jumps)


def contact_table(setup: Setup, y=None, *, roll: bool = True, tolerance: float = DEFAULT_TOLERANCE,
                  refine_jumps: bool = True) -> ContactTable:
    """Contact points of a wheelset on a track for every lateral shift.

    Parameters
    ----------
    setup : Setup
        Wheels, rails and the assembly dimensions.
    y : array_like, optional
        Lateral shifts of the wheelset, positive towards the right rail [mm]; strictly
        increasing.  Default ``DEFAULT_SHIFTS`` (-10 ... 10 mm in 0.1 mm steps).
    roll : bool
        Solve the roll angle so that both wheels touch (rigid wheelset, exact rotation,
        ``methods.md`` §2.1); ``False`` keeps ``φ = 0`` and lowers each wheel onto its
        rail independently (the way the EN 15302:2008 Δr tables are made).
    tolerance : float
        Gap tolerance for multiple contact points (§2.2) [mm].
    refine_jumps : bool
        Locate contact jumps to 1e-4 mm by bisection.

    Returns
    -------
    ContactTable

    Raises
    ------
    NoContactError
        Wheel and rail never touch (no rail below the wheel).
    ShiftRangeError
        A shift moves the contact point to the end of a profile's data.
    ContactError
        Bad shifts or tolerance.

    References
    ----------
    ``methods.md`` §2.1–2.3; EN 15302:2008 §6 (contact geometry for the Δr function).
    """
    y = DEFAULT_SHIFTS if y is None else np.asarray(y, dtype=float).ravel()
    if y.size == 0 or not np.all(np.isfinite(y)):
        raise ContactError(f"the lateral shifts must be finite numbers, got {y!r}")
    if y.size > 1 and np.any(np.diff(y) <= 0):
        raise ContactError("the lateral shifts must be strictly increasing")
    if not (np.isfinite(tolerance) and tolerance >= 0):
        raise ContactError(f"the multiple-contact tolerance must be >= 0 mm, got {tolerance!r}")
    sides = (_prepare_side(setup, "left"), _prepare_side(setup, "right"))
    phi, sl, sr, ql, qr = _evaluate(sides, y, roll, tolerance)
    for st, sd in ((sl, sides[0]), (sr, sides[1])):
        if st.edge.any():
            i = int(np.flatnonzero(st.edge)[0])
            raise ShiftRangeError(
                f"at shift y = {y[i]:.4f} mm the {sd.name} contact point reaches the end of the profile data "
                f"({sd.wheel.label} on {sd.rail.label}); reduce the shift range (--y) or supply wider profiles"
            )
    jumps = _find_jumps(sides, y, ql, qr, roll, tolerance) if (refine_jumps and y.size > 1) else ()
    cols = {}
    for side_name, q in (("left", ql), ("right", qr)):
        for k, v in q.items():
            cols[f"{k}_{side_name}"] = np.asarray(v, dtype=float) if not k.startswith("n_contacts") else v.astype(int)
    delta_r = cols["r_right"] - cols["r_left"]
    dtg = np.tan(cols["contact_angle_right"]) - np.tan(cols["contact_angle_left"])
    z_ws = sr.delta if roll else 0.5 * (sl.delta + sr.delta)
    gps = (sides[0].placement.gauge_point_y, sides[1].placement.gauge_point_y)
    return ContactTable(y=y.copy(), delta_r=delta_r, roll=phi, z_ws=z_ws, delta_tan_gamma=dtg, jumps=jumps,
                        setup=setup, roll_used=roll, tolerance=tolerance, rail_gauge_points=gps, **cols)
