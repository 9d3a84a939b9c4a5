"""Equivalent conicity ``tan γe(ŷ)`` of a wheelset from its Δr function (EN 15302).

The equivalent conicity at amplitude ``ŷ`` is the conicity of the cone whose
creep-free (Klingel) oscillation has the same wavelength as the actual wheelset at that
amplitude (``docs/methods.md`` §3.1).  Five methods are provided, named by the
tuple :data:`METHODS`:

``"reference"``
    Wavelength by integration of the kinematic equation (EN 15302:2008 Annex B;
    EN 15302:2021 Annexes D/E; ``docs/methods.md`` §3.2).  The standard's definition.
``"harmonic"``
    Harmonic linearisation (EN 15302:2021 Annex G; ``docs/methods.md`` §3.3).
``"regression"``
    Half the slope of the unweighted least-squares line through Δr over the
    oscillation (EN 15302:2008 Annex C; EN 15302:2021 Annex F; ``docs/methods.md`` §3.4).
    The standard's weighting is **unconfirmed**; this is the plain unweighted fit.
``"regression-weighted"``
    The same fit with the arcsine weight ``1/√(ŷ² − (y − y_c)²)`` (the density of
    time a sinusoid spends at ``y``); **unconfirmed** as the standard's weighting.
``"quick"``
    ``(Δr(y+) − Δr(y−)) / (4 ŷ)`` (``docs/methods.md`` §3.5); wrong near contact jumps.

Every method works on the piecewise-linear Δr with explicit jumps of
:class:`wrprofile.deltar.DeltaRFunction` and is evaluated **exactly** for that
function (closed-form integrals segment by segment, no sampling), so a cone gives its
own slope to rounding error and a jump is honoured wherever it lies.

Amplitude and centre (turning-point definition, ``docs/methods.md`` §3.2)
--------------------------------------------------------------------
For every amplitude the turning points ``y− < y+`` satisfy ``y+ − y− = 2 ŷ`` and
``S(y−) = S(y+)`` with ``S(y) = ∫ Δr dy`` (the lateral velocity vanishes at both);
the oscillation is centred at ``y_c = (y+ + y−)/2``, which is not 0 for an
asymmetric Δr (unequal wheel radii, different left and right profiles).  All methods
use this centre and these turning points, so they compare the same oscillation.
An amplitude whose turning points would lie outside the Δr table gives NaN and an
:class:`~wrprofile.errors.OutsideValidityWarning`; nothing is extrapolated.

Closed form of the reference integral
-------------------------------------
``tan γe = π² / I²`` with ``I = ∫_{y−}^{y+} dy / √Q(y)`` and ``Q(y) = S(y+) − S(y)``.
On a segment of length ``h`` where Δr is linear with slope ``s``, ``Q`` is the
quadratic ``Q(t) = Qa(1 − t) + Qb t + D t(1 − t)`` in ``t ∈ [0, 1]`` with
``D = s h² / 2``, and (``σ = √Qa + √Qb``)::

    ∫ dy/√Q = (2h/√D) · atan(√D / σ)       (D > 0)
            = 2h / σ                        (D = 0)
            = (2h/√−D) · atanh(√−D / σ)     (D < 0)

i.e. ``(2h/σ) · F(D/σ²)`` with ``F(z) = Σ (−z)^n/(2n+1)``.  This is the exact
integral; the inverse-square-root singularity at the turning points (``σ → 0``) is
integrable in closed form.  The substitution ``y = y_c + ŷ sin θ`` recommended by
``docs/methods.md`` §3.2 is available as ``integration="sine-substitution"`` (midpoint
rule in θ) for cross-checking.

References
----------
EN 15302:2008+A1:2010, Railway applications — Method for determining the equivalent
conicity, Annexes B, C.  EN 15302:2021, Annexes D–G, §9.3 (nonlinearity).
Klingel, W. (1883) Über den Lauf der Eisenbahnwagen auf gerader Bahn.
Polach, O. (2006) On non-linear methods of bogie stability assessment using
computer simulations. Proc. IMechE Part F 220, 13–27.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from typing import Literal

import numpy as np

from wrprofile._display import Display
from wrprofile.curving import klingel_frequency, klingel_wavelength
from wrprofile.deltar import DeltaRFunction
from wrprofile.errors import ConicityError, OutsideValidityWarning, UnconfirmedMethodWarning
from wrprofile._units import renamed

__all__ = [
    "conicity_of",
    "setup_lateral_play",
    "METHODS",
    "INTEGRATIONS",
    "NONLINEARITY_DEFINITIONS",
    "REFERENCE_AMPLITUDE_RULE",
    "NONLINEARITY_AMPLITUDES",
    "Method",
    "Integration",
    "ConicityResult",
    "turning_points",
    "max_supported_amplitude",
    "equivalent_conicity",
    "reference_amplitude",
    "nonlinearity_parameters",
    "default_amplitudes",
    "conicity_function",
]

Method = Literal["reference", "harmonic", "regression", "regression-weighted", "quick"]
#: Valid values of ``method`` (source of truth).
METHODS: tuple[str, ...] = ("reference", "harmonic", "regression", "regression-weighted", "quick")

Integration = Literal["closed-form", "sine-substitution"]
#: Valid values of ``integration`` for the reference method.
INTEGRATIONS: tuple[str, ...] = ("closed-form", "sine-substitution")

#: The two candidate definitions of the nonlinearity parameter (``docs/methods.md`` §3.6,
#: EN 15302:2021 §9.3, exact definition unconfirmed).
NONLINEARITY_DEFINITIONS: tuple[str, ...] = ("two-point", "regression")

#: Amplitudes over which the nonlinearity parameter is taken [mm] (``docs/methods.md`` §3.6).
NONLINEARITY_AMPLITUDES: tuple[float, float] = (2.0, 4.0)
#: Amplitude step of the regression candidate of the nonlinearity parameter [mm]
#: (the 0.1 mm grid of the EN 15302 benchmark tables).
NONLINEARITY_STEP = 0.1

#: Name of the reference-amplitude rule implemented by :func:`reference_amplitude`.
REFERENCE_AMPLITUDE_RULE = "EN 14363/TSI TG-SR rule (docs/methods.md §3.6, wording unconfirmed)"

_UNCONFIRMED_METHODS = {
    "regression": "the weighting of the EN 15302 regression is unconfirmed; 'regression' is the plain unweighted "
    "least-squares fit (docs/methods.md §3.4)",
    "regression-weighted": "the weighting of the EN 15302 regression is unconfirmed; 'regression-weighted' uses the "
    "arcsine weight 1/sqrt(yhat^2 - (y - y_c)^2) (docs/methods.md §3.4); in this continuous form it equals the harmonic "
    "linearisation (EN 15302:2021 Annex G) identically",
}
_BISECTION_STEPS = 64
#: Δr values within this fraction of max|Δr| of zero are taken as exactly zero (rounding
#: noise of the contact search on a Δr = 0 plateau) [-].
SNAP_ZERO = 1e-12


def _check_choice(value, valid: tuple[str, ...], name: str) -> str:
    if value not in valid:
        raise ConicityError(f"unknown {name} {value!r}; valid values are: {', '.join(valid)}")
    return value


# --------------------------------------------------------------------------- pieces
class _Pieces:
    """Segment-wise description of a DeltaRFunction, built once per call.

    Segment ``k`` runs from ``x[k]`` to ``x[k+1]`` with Δr linear from ``v0[k]`` to
    ``v1[k]``; a jump is a segment of zero length.
    """

    __slots__ = ("x", "v0", "v1", "dx", "slope", "cum", "cum1", "nseg", "source", "scale", "amax")

    def __init__(self, delta_r: DeltaRFunction):
        x, left, right = delta_r.breakpoints()
        # Rounding noise of a contact search (|Δr| ~ 1e-13 mm on a Δr = 0 plateau, E4)
        # is set to exactly 0, so that plateaus are recognised: |Δr| <= SNAP_ZERO * max|Δr|.
        vmax = max(float(np.max(np.abs(left))), float(np.max(np.abs(right))), 1e-300)
        left = np.where(np.abs(left) <= SNAP_ZERO * vmax, 0.0, left)
        right = np.where(np.abs(right) <= SNAP_ZERO * vmax, 0.0, right)
        self.x = x
        self.v0 = right[:-1]
        self.v1 = left[1:]
        self.dx = np.diff(x)
        with np.errstate(invalid="ignore", divide="ignore"):
            self.slope = np.where(self.dx > 0, (self.v1 - self.v0) / np.where(self.dx > 0, self.dx, 1.0), 0.0)
        self.cum = np.concatenate(([0.0], np.cumsum(0.5 * (self.v0 + self.v1) * self.dx)))
        # ∫ Δr y dy per segment: h (v0 (2 x0 + x1) + v1 (x0 + 2 x1)) / 6
        x0, x1 = x[:-1], x[1:]
        self.cum1 = np.concatenate(
            ([0.0], np.cumsum(self.dx * (self.v0 * (2 * x0 + x1) + self.v1 * (x0 + 2 * x1)) / 6.0))
        )
        self.nseg = x.size - 1
        self.source = delta_r.source
        self.scale = vmax * float(x[-1] - x[0])
        self.amax = None  # _max_amplitude, once computed

    def seg_right(self, y):
        """Segment with ``x[k] <= y < x[k+1]`` (the one starting at a breakpoint)."""
        return np.clip(np.searchsorted(self.x, y, side="right") - 1, 0, self.nseg - 1)

    def seg_left(self, y):
        """Segment with ``x[k] < y <= x[k+1]`` (the one ending at a breakpoint)."""
        return np.clip(np.searchsorted(self.x, y, side="left") - 1, 0, self.nseg - 1)

    def S(self, y, k=None):
        """``∫_{x0}^{y} Δr`` [mm²] (exact; continuous, so either segment choice works)."""
        if k is None:
            k = self.seg_right(y)
        h = y - self.x[k]
        return self.cum[k] + h * (self.v0[k] + 0.5 * self.slope[k] * h)

    def value(self, y, k):
        """Δr at ``y`` on the line of segment ``k`` [mm]."""
        return self.v0[k] + self.slope[k] * (y - self.x[k])


#: The last Δr function's pieces: a fleet row asks for the supported range, the conicity
#: function and its derived values of the same (immutable) Δr one after another.
_LAST_PIECES: list = [None, None]


def _as_pieces(delta_r) -> _Pieces:
    if _LAST_PIECES[0] is delta_r:
        return _LAST_PIECES[1]
    p = _checked_pieces(delta_r)
    _LAST_PIECES[:] = [delta_r, p]
    return p


def _checked_pieces(delta_r) -> _Pieces:
    if not isinstance(delta_r, DeltaRFunction):
        raise ConicityError(
            f"delta_r must be a wrprofile.deltar.DeltaRFunction, got {type(delta_r).__name__}; "
            "build one with DeltaRFunction(y, delta_r) or ContactTable.delta_r_function()"
        )
    p = _Pieces(delta_r)
    lo = min(float(p.v0.min()), float(p.v1.min()))
    hi = max(float(p.v0.max()), float(p.v1.max()))
    where = f" ({delta_r.source})" if delta_r.source else ""
    if lo == 0.0 and hi == 0.0:
        raise ConicityError(f"Δr{where} is zero everywhere: the wheelset has no restoring rolling-radius difference, "
                            "so no equivalent conicity exists")
    if float(p.v1[-1]) < float(p.v0[0]):
        raise ConicityError(
            f"Δr{where} falls with y (from {float(p.v0[0]):.6g} mm at y = {float(p.x[0]):g} to {float(p.v1[-1]):.6g} mm "
            f"at y = {float(p.x[-1]):g}): the convention is Δr = r_right - r_left with y towards the right rail "
            "(docs/methods.md §1.2); this table looks like r_left - r_right or y mirrored: negate Δr or y"
        )
    if lo > 0.0 or hi < 0.0:
        where = f" ({delta_r.source})" if delta_r.source else ""
        raise ConicityError(
            f"Δr{where} never changes sign (it runs from {lo:.6g} to {hi:.6g} mm): the wheelset has no "
            "centre to oscillate about; check the sign convention (Δr = r_right - r_left, rising with y) "
            "or the rolling-radius offset"
        )
    return p


def _amplitudes(amplitude) -> np.ndarray:
    a = np.asarray(amplitude, dtype=float)
    if a.size == 0:
        raise ConicityError("no amplitude given; pass one or more amplitudes [mm]")
    if not np.all(np.isfinite(a)) or np.any(a <= 0):
        bad = a[~(np.isfinite(a) & (a > 0))].ravel()[0]
        raise ConicityError(f"amplitude must be finite and positive [mm], got {float(bad)!r}")
    return a


# --------------------------------------------------------------------------- turning points
def _turning(p: _Pieces, a: np.ndarray):
    """Centre and support mask for 1-D amplitudes ``a``.

    Solves ``F(c) = S(c + ŷ) − S(c − ŷ) = 0`` by Newton's method safeguarded with a
    bracket (``F' = Δr(c + ŷ) − Δr(c − ŷ)``; ``F`` is piecewise quadratic, so Newton
    lands in a few steps).  Where ``F`` vanishes over an interval (Δr = 0 at both
    turning points, e.g. a flat Δr plateau) the centre is the middle of that interval,
    found by two bisections.
    """
    x0, xn = float(p.x[0]), float(p.x[-1])
    span = max(xn - x0, 1.0)
    lo = x0 + a
    hi = xn - a
    fits = hi >= lo - 1e-9 * span
    mid0 = 0.5 * (lo + hi)
    lo = np.where(fits, np.minimum(lo, mid0), mid0)
    hi = np.where(fits, np.maximum(hi, mid0), mid0)

    def F(c, aa):
        yp = np.minimum(c + aa, xn)
        ym = np.maximum(c - aa, x0)
        kp = p.seg_right(yp)
        km = p.seg_right(ym)
        return p.S(yp, kp) - p.S(ym, km), p.value(yp, kp) - p.value(ym, km)

    tol = 1e-12 * p.scale
    f_lo, _ = F(lo, a)
    f_hi, _ = F(hi, a)
    supported = fits & (f_lo <= tol) & (f_hi >= -tol)
    L, H = lo.copy(), hi.copy()
    c = 0.5 * (L + H)
    todo = np.flatnonzero(supported)
    ctol = 1e-13 * span
    for _ in range(200):
        if todo.size == 0:
            break
        f, df = F(c[todo], a[todo])
        neg = f < 0.0
        L[todo] = np.where(neg, c[todo], L[todo])
        H[todo] = np.where(neg, H[todo], c[todo])
        with np.errstate(divide="ignore", invalid="ignore"):
            cn = c[todo] - f / df
        inside = (df > 0) & (cn > L[todo]) & (cn < H[todo])
        cn = np.where(inside, cn, 0.5 * (L[todo] + H[todo]))
        cn = np.where(f == 0.0, c[todo], cn)
        done = (f == 0.0) | (np.abs(cn - c[todo]) <= ctol) | (H[todo] - L[todo] <= ctol)
        c[todo] = cn
        todo = todo[~done]
    # Plateaus: where Δr = 0 over an interval (E4 below 1.7 mm), F = 0 may hold over an
    # interval of centres; take its middle (two bisections: smallest and largest root).
    # Only tables with such a plateau pay for this.
    if np.any((p.v0 == 0.0) & (p.v1 == 0.0) & (p.dx > 0)):
        flat = np.flatnonzero(supported)
    else:
        flat = np.empty(0, dtype=int)
    if flat.size:
        af = np.concatenate((a[flat], a[flat]))
        Lf = np.concatenate((lo[flat], lo[flat]))
        Hf = np.concatenate((hi[flat], hi[flat]))
        n = flat.size
        for _ in range(_BISECTION_STEPS):
            cm = 0.5 * (Lf + Hf)
            fm, _ = F(cm, af)
            up = np.concatenate((fm[:n] < 0.0, fm[n:] <= 0.0))
            Lf = np.where(up, cm, Lf)
            Hf = np.where(up, Hf, cm)
        c[flat] = 0.25 * (Lf[:n] + Hf[:n] + Lf[n:] + Hf[n:])
    return np.clip(c, lo, hi), supported


def _warn_unsupported(p: _Pieces, a: np.ndarray, supported: np.ndarray, what: str) -> None:
    if supported.all():
        return
    bad = np.sort(a[~supported])
    where = f" ({p.source})" if p.source else ""
    amax = _max_amplitude(p)
    listed = f"{bad[0]:g} mm" if bad.size == 1 else f"{bad.size} amplitudes from {bad[0]:g} to {bad[-1]:g} mm"
    warnings.warn(
        f"{what}: {listed} not supported by the Δr table{where} (y from {p.x[0]:g} to {p.x[-1]:g} mm; "
        f"largest supported amplitude {amax:.4g} mm); NaN returned, nothing extrapolated",
        OutsideValidityWarning,
        stacklevel=3,
    )


def _max_amplitude(p: _Pieces) -> float:
    """Largest amplitude whose turning points lie inside the table [mm] (computed once per pieces)."""
    if p.amax is None:
        p.amax = _max_amplitude_bisection(p)
    return p.amax


def _max_amplitude_bisection(p: _Pieces) -> float:
    # the bisection on S runs on Python floats (the arithmetic of _Pieces.S, element by
    # element): the same result as the array form, without an array call per step
    import bisect

    xs, cum, v0, slope = p.x.tolist(), p.cum.tolist(), p.v0.tolist(), p.slope.tolist()
    last = p.nseg - 1

    def S(y: float) -> float:
        k = min(max(bisect.bisect_right(xs, y) - 1, 0), last)
        h = y - xs[k]
        return cum[k] + h * (v0[k] + 0.5 * slope[k] * h)

    x0, xn = xs[0], xs[-1]
    s_end = cum[-1]
    m = int(np.argmin(p.cum))
    xm = xs[m]
    if s_end >= 0.0:
        # the left end limits: y- = x0, y+ where S returns to S(x0) = 0 on the right
        lo, hi = xm, xn
        for _ in range(_BISECTION_STEPS):
            c = 0.5 * (lo + hi)
            if S(c) < 0.0:
                lo = c
            else:
                hi = c
        return 0.5 * (0.5 * (lo + hi) - x0)
    lo, hi = x0, xm
    for _ in range(_BISECTION_STEPS):
        c = 0.5 * (lo + hi)
        if S(c) > s_end:
            lo = c
        else:
            hi = c
    return 0.5 * (xn - 0.5 * (lo + hi))


def max_supported_amplitude(delta_r: DeltaRFunction) -> float:
    """Largest amplitude the Δr table supports [mm].

    At that amplitude one turning point sits at an end of the table; above it the
    oscillation would need Δr beyond the data (``docs/methods.md`` §3.2).

    Parameters
    ----------
    delta_r : DeltaRFunction
        Δr(y) [mm].

    Returns
    -------
    float
        Amplitude [mm].

    Raises
    ------
    ConicityError
        Δr never changes sign.
    """
    return _max_amplitude(_as_pieces(delta_r))


@renamed(amplitude="amplitude_mm [mm]")
def turning_points(delta_r: DeltaRFunction, amplitude_mm) -> tuple[np.ndarray, np.ndarray]:
    """Turning points ``y− < y+`` of the oscillation of amplitude ``ŷ``.

    ``y+ − y− = 2ŷ`` and ``S(y−) = S(y+)`` with ``S = ∫ Δr dy`` (``docs/methods.md``
    §3.2, EN 15302:2008 Annex B): the energy integral of the kinematic equation
    vanishes at both.  Where ``Δr = 0`` over an interval the centre is the middle of the
    admissible interval.

    Parameters
    ----------
    delta_r : DeltaRFunction
        Δr(y) = r_right − r_left [mm].
    amplitude_mm : array_like
        Amplitudes ``ŷ`` [mm], positive.

    Returns
    -------
    y_minus, y_plus : ndarray
        Turning points [mm], shaped like ``amplitude_mm``; NaN (with an
        :class:`~wrprofile.errors.OutsideValidityWarning`) where the table does not
        support the amplitude.
    """
    p = _as_pieces(delta_r)
    a = _amplitudes(amplitude_mm)
    flat = a.ravel()
    c, ok = _turning(p, flat)
    _warn_unsupported(p, flat, ok, "turning points")
    c = np.where(ok, c, np.nan)
    return (c - flat).reshape(a.shape), (c + flat).reshape(a.shape)


# --------------------------------------------------------------------------- segment integrals
class _Ragged:
    """The segments covering ``[y−_i, y+_i]`` of every oscillation ``i``, flattened.

    ``k`` are segment indices, ``owner`` the oscillation of each, ``first``/``last``
    the positions of each oscillation's first and last segment; ``ya``/``yb`` the
    segment ends clipped to the oscillation.  Consecutive entries of one oscillation
    share their ends (``yb[j] = ya[j + 1]``), so node values are computed once and
    shifted with :meth:`ends`.
    """

    __slots__ = ("k", "owner", "first", "last", "ya", "yb")

    def __init__(self, p: _Pieces, ym: np.ndarray, yp: np.ndarray):
        k0 = p.seg_right(ym)
        k1 = np.maximum(p.seg_left(yp), k0)
        counts = k1 - k0 + 1
        self.owner = np.repeat(np.arange(ym.size), counts)
        self.last = np.cumsum(counts) - 1
        self.first = self.last - counts + 1
        self.k = np.arange(int(counts.sum())) - np.repeat(self.first - k0, counts)
        self.ya = p.x[self.k]
        self.ya[self.first] = ym
        self.yb = p.x[self.k + 1]
        self.yb[self.last] = yp
        np.maximum(self.yb, self.ya, out=self.yb)

    def ends(self, at_a: np.ndarray, at_top: np.ndarray) -> np.ndarray:
        """Values at ``yb`` from the values at ``ya`` and at each ``y+``."""
        out = np.empty_like(at_a)
        out[:-1] = at_a[1:]
        out[self.last] = at_top
        return out

    def total(self, part: np.ndarray, n: int) -> np.ndarray:
        """Sum of ``part`` per oscillation."""
        return np.bincount(self.owner, weights=part, minlength=n)


def _segment_time(h, qa, qb, d, tol):
    """``∫ dy / √Q`` over segments (closed form, see the module docstring).

    ``(2h/√D) atan(√D/σ)`` for ``D > 0``, ``2h/σ`` for ``D = 0``,
    ``(2h/√−D) atanh(√−D/σ)`` for ``D < 0`` with ``σ = √Qa + √Qb``; ``atan2`` and
    ``atanh`` of a small argument keep full relative precision, so no series is needed
    as ``D → 0``.  For ``D < 0`` (Δr falling) ``Q`` is convex; if ``√−D ≥ σ`` it
    touches or crosses zero inside: below ``−tol`` [mm²] there is no valid oscillation
    (flagged), otherwise the wheelset creeps through a point of zero velocity and the
    time is ``+inf``.  ``+inf`` also where ``Q ≡ 0`` (Δr = 0 over the segment).
    """
    sig = np.sqrt(qa)
    sig += np.sqrt(qb)
    r = np.sqrt(np.abs(d))
    bad = np.zeros(h.shape, dtype=bool)
    with np.errstate(divide="ignore", invalid="ignore"):
        out = np.arctan2(r, sig)
        out /= r
        out *= 2.0 * h
        rest = np.flatnonzero(d <= 0)
        if rest.size:
            rn, sn, hn, dn = r[rest], sig[rest], h[rest], d[rest]
            ratio = rn / sn
            t_neg = 2.0 * hn * np.arctanh(np.where(ratio < 1.0, ratio, 0.0)) / rn
            # minimum of the convex Q(t) = Qa + β t − D t², β = Qb − Qa + D
            qa_n, qb_n = qa[rest], qb[rest]
            beta = qb_n - qa_n + dn
            t_star = np.clip(beta / (2.0 * dn), 0.0, 1.0)
            q_min = qa_n + beta * t_star - dn * t_star * t_star
            dips = ~(ratio < 1.0) & (dn < 0)
            invalid = dips & (q_min < -tol)
            out[rest] = np.where(dn == 0, 2.0 * hn / sn, np.where(dips, np.inf, t_neg))
            out[rest[invalid]] = np.nan
            bad[rest] = invalid
    out[h <= 0] = 0.0
    return out, bad


def _reference_closed_form(p: _Pieces, c, a, ym, yp):
    r = _Ragged(p, ym, yp)
    k, first, last = r.k, r.first, r.last
    kl = k[last]
    kf = k[first]
    s_top = p.S(yp, kl)
    # Q = S(y+) − S(y) at the segment starts (breakpoints inside the oscillation: the
    # cumulative sum of S).  Next to a turning point Q comes from the segment itself
    # (exact zero at the turning point plus the segment's own area): a difference of
    # the global S would lose the tiny Q of a segment only a few ulp long, and a
    # segment with Q = 0 at both ends would count as a whole extra half-oscillation.
    qa = s_top[r.owner] - p.cum[k]
    qa[last] = 0.5 * (yp - r.ya[last]) * (p.value(r.ya[last], kl) + p.value(yp, kl))
    qa[first] = 0.0
    q_second = -0.5 * (r.yb[first] - ym) * (p.value(ym, kf) + p.value(r.yb[first], kf))
    multi = last > first
    qa[first[multi] + 1] = q_second[multi]
    qb = r.ends(qa, np.zeros(a.size))
    qb[first] = q_second
    qb[last] = 0.0
    tol = 1e-11 * p.scale
    neg = (qa < -tol) | (qb < -tol)
    h = r.yb - r.ya
    d = 0.5 * p.slope[k] * h * h
    t, bad = _segment_time(h, np.maximum(qa, 0.0), np.maximum(qb, 0.0), d, tol)
    integral = r.total(t, a.size)
    invalid = np.zeros(a.size, dtype=bool)
    invalid[r.owner[bad | neg]] = True
    with np.errstate(divide="ignore"):
        tg = np.pi**2 / integral**2
    return np.where(invalid, np.nan, tg), invalid


def _reference_sine(p: _Pieces, c, a, ym, yp, n_theta: int):
    theta = -0.5 * np.pi + (np.arange(n_theta) + 0.5) * (np.pi / n_theta)
    y = c[:, None] + a[:, None] * np.sin(theta)[None, :]
    s_top = p.S(yp, p.seg_left(yp))
    q = s_top[:, None] - p.S(y)
    invalid = np.any(q < -1e-11 * p.scale, axis=1)
    with np.errstate(divide="ignore"):
        f = a[:, None] * np.cos(theta)[None, :] / np.sqrt(np.maximum(q, 0.0))
    integral = f.sum(axis=1) * (np.pi / n_theta)
    with np.errstate(divide="ignore"):
        tg = np.pi**2 / integral**2
    return np.where(invalid, np.nan, tg), invalid


def _sine_coordinates(r: _Ragged, c, ym, yp):
    """``v = y − y_c`` and ``w = √(ŷ² − v²)`` at the segment starts ``y = ya``.

    ``ŷ² − v² = (y+ − y)(y − y−)`` keeps full precision next to the turning points,
    where the textbook form cancels (an error of 1 ulp in ``v`` would give ~1e-8 in
    ``w``).
    """
    o = r.owner
    ya = r.ya
    w = np.sqrt(np.maximum((yp[o] - ya) * (ya - ym[o]), 0.0))
    return ya - c[o], w


def _harmonic(p: _Pieces, c, a, ym, yp):
    """(1/(2πŷ)) ∫₀^{2π} Δr(y_c + ŷ sin φ) sin φ dφ (EN 15302:2021 Annex G), exact.

    ``∫₀^{2π} = 2 ∫_{−π/2}^{π/2}`` (``sin(π − φ) = sin φ``).  On a segment
    ``Δr = α + β sin φ`` with ``α`` the segment's line at ``y_c`` and ``β = s ŷ``, so
    ``∫ Δr sin φ dφ = α [−cos φ] + β [(φ − sin φ cos φ)/2]``.
    """
    r = _Ragged(p, ym, yp)
    k, o = r.k, r.owner
    aa = a[o]
    v, w = _sine_coordinates(r, c, ym, yp)
    th = np.arctan2(v, w)
    u = v / aa
    co = w / aa
    g_a = 0.5 * (th - u * co)  # ∫ sin² dφ from 0
    co_b = r.ends(co, np.zeros(a.size))
    g_b = r.ends(g_a, np.full(a.size, 0.25 * np.pi))
    sk = p.slope[k]
    alpha = p.v0[k] + sk * (c[o] - p.x[k])
    part = alpha * (co - co_b) + sk * a[o] * (g_b - g_a)
    return r.total(part, a.size) / (np.pi * a)


def _regression(p: _Pieces, c, a, ym, yp):
    """Half the slope of the unweighted least-squares line through Δr over [y−, y+].

    Continuous fit: slope ``= ∫ Δr (y − y_c) dy / ∫ (y − y_c)² dy = 3/(2ŷ³) ∫ Δr
    (y − y_c) dy`` (the intercept decouples on the symmetric interval).  The moments
    ``∫ Δr dy`` and ``∫ Δr y dy`` are prefix sums over whole segments plus the two
    partial end segments, so the cost does not grow with the table size.
    """

    def moments(y, k):
        t = y - p.x[k]
        v0, sk, xk = p.v0[k], p.slope[k], p.x[k]
        m0 = p.cum[k] + t * (v0 + 0.5 * sk * t)
        m1 = p.cum1[k] + v0 * xk * t + 0.5 * (v0 + sk * xk) * t * t + sk * t**3 / 3.0
        return m0, m1

    m0p, m1p = moments(yp, p.seg_left(yp))
    m0m, m1m = moments(ym, p.seg_right(ym))
    first_moment = (m1p - m1m) - c * (m0p - m0m)
    return 0.75 * first_moment / a**3


def _regression_weighted(p: _Pieces, c, a, ym, yp):
    """Half the slope of the arcsine-weighted least-squares line (weight ``1/√(ŷ² − v²)``).

    General weighted least squares with intercept, ``v = y − y_c``:
    ``slope = (W0 Wvd − W1 Wd)/(W0 W2 − W1²)`` with the weighted moments
    ``W0 = ∫w``, ``W1 = ∫wv``, ``W2 = ∫wv²``, ``Wd = ∫wΔr``, ``Wvd = ∫wvΔr`` in closed
    form (``∫w = asin(v/ŷ)``, ``∫wv = −√(ŷ² − v²)``, ``∫wv² = ŷ²/2 asin(v/ŷ) + v/2 ∫wv``).
    """
    r = _Ragged(p, ym, yp)
    k, o = r.k, r.owner
    aa = a[o]
    v, w = _sine_coordinates(r, c, ym, yp)
    P0 = np.arctan2(v, w)
    P1 = -w
    P2 = 0.5 * aa * aa * P0 + 0.5 * v * P1
    d0 = r.ends(P0, np.full(a.size, 0.5 * np.pi)) - P0
    d1 = r.ends(P1, np.zeros(a.size)) - P1
    d2 = r.ends(P2, 0.25 * np.pi * a * a) - P2
    sk = p.slope[k]
    alpha = p.v0[k] + sk * (c[o] - p.x[k])  # Δr = α + s v on the segment
    wd = r.total(alpha * d0 + sk * d1, a.size)
    wvd = r.total(alpha * d1 + sk * d2, a.size)
    w0, w1, w2 = np.pi, 0.0, 0.5 * np.pi * a * a
    return 0.5 * (w0 * wvd - w1 * wd) / (w0 * w2 - w1 * w1)


def _quick(p: _Pieces, c, a, ym, yp):
    """(Δr(y+) − Δr(y−)) / (4ŷ), Δr taken on the oscillation's side of any jump."""
    kp = p.seg_left(yp)
    km = p.seg_right(ym)
    return (p.value(yp, kp) - p.value(ym, km)) / (4.0 * a)


def _regression_sampled(p: _Pieces, c, a, step: float):
    """Unweighted least-squares fit through Δr sampled at ``y_c + j·step`` in the oscillation.

    The way a table of Δr values is fitted point by point; on the 0.1 mm benchmark grid it
    gives E1 at 3 mm 0.1785 (``docs/methods.md`` §3.4) where the continuous fit gives 0.1771.
    Δr is taken from the right at a jump (as :meth:`DeltaRFunction.__call__`).
    """
    jmax = int(np.floor(np.max(a) / step + 1e-9))
    j = np.arange(-jmax, jmax + 1, dtype=float)
    v = j[None, :] * step
    use = np.abs(v) <= a[:, None] * (1 + 1e-12)
    y = c[:, None] + v
    y = np.clip(y, p.x[0], p.x[-1])
    d = p.value(y, p.seg_right(y))
    n = use.sum(axis=1)
    vm = np.where(use, v, 0.0).sum(axis=1) / n
    dm = np.where(use, d, 0.0).sum(axis=1) / n
    dv = np.where(use, v - vm[:, None], 0.0)
    slope = (dv * (d - dm[:, None])).sum(axis=1) / (dv * dv).sum(axis=1)
    out = 0.5 * slope
    return np.where(n >= 2, out, np.nan)


@dataclass(frozen=True)
class _Options:
    method: str
    integration: str = "closed-form"
    n_theta: int = 4000
    regression_step: float | None = None


def _options(method, integration, n_theta, regression_step) -> _Options:
    _check_choice(method, METHODS, "conicity method")
    _check_choice(integration, INTEGRATIONS, "integration")
    if isinstance(n_theta, bool) or not (isinstance(n_theta, (int, np.integer)) and n_theta >= 16):
        raise ConicityError(f"n_theta must be an integer >= 16, got {n_theta!r}")
    if regression_step is not None:
        if method != "regression":
            raise ConicityError(
                f"regression_step applies to method='regression' only (the arcsine weight is infinite at the "
                f"turning points, so there is no sampled weighted fit), got method={method!r}"
            )
        step = float(regression_step)
        if not (np.isfinite(step) and step > 0):
            raise ConicityError(f"regression_step must be a positive step [mm], got {regression_step!r}")
        regression_step = step
    return _Options(method, integration, int(n_theta), regression_step)


def _evaluate(p: _Pieces, a: np.ndarray, opt: _Options):
    """All-amplitude evaluation on 1-D ``a``; returns tan γe, centre, support mask, invalid mask."""
    c, ok = _turning(p, a)
    out = np.full(a.shape, np.nan)
    invalid = np.zeros(a.shape, dtype=bool)
    idx = np.flatnonzero(ok)
    if idx.size:
        cs, as_ = c[idx], a[idx]
        ym, yp = cs - as_, cs + as_
        m = opt.method
        if m == "reference":
            if opt.integration == "closed-form":
                val, inv = _reference_closed_form(p, cs, as_, ym, yp)
            else:
                val, inv = _reference_sine(p, cs, as_, ym, yp, opt.n_theta)
            invalid[idx] = inv
        elif m == "harmonic":
            val = _harmonic(p, cs, as_, ym, yp)
        elif m == "regression":
            if opt.regression_step is None:
                val = _regression(p, cs, as_, ym, yp)
            else:
                val = _regression_sampled(p, cs, as_, opt.regression_step)
        elif m == "regression-weighted":
            val = _regression_weighted(p, cs, as_, ym, yp)
        else:
            val = _quick(p, cs, as_, ym, yp)
        out[idx] = val
    return out, c, ok, invalid


@renamed(amplitude="amplitude_mm [mm]", regression_step="regression_step_mm [mm]")
def equivalent_conicity(
    delta_r: DeltaRFunction,
    amplitude_mm,
    *,
    method: Method = "reference",
    integration: Integration = "closed-form",
    n_theta: int = 4000,
    regression_step_mm: float | None = None,
) -> np.ndarray:
    """Equivalent conicity ``tan γe(ŷ)`` [-] of a Δr function.

    Parameters
    ----------
    delta_r : DeltaRFunction
        Rolling-radius difference ``Δr(y) = r_right − r_left`` [mm] with explicit
        jumps (``docs/methods.md`` §1.2 sign convention: rising with ``y``).
    amplitude_mm : array_like
        Amplitudes ``ŷ`` [mm] (turning-point definition, ``docs/methods.md`` §3.2).
    method : {"reference", "harmonic", "regression", "regression-weighted", "quick"}
        See :data:`METHODS` and the module docstring.  The two regression variants
        emit an :class:`~wrprofile.errors.UnconfirmedMethodWarning` (the standard's
        weighting is unconfirmed, ``docs/methods.md`` §3.4).
    integration : {"closed-form", "sine-substitution"}
        Reference method only: the exact segment-wise closed form (default) or the
        midpoint rule in θ after ``y = y_c + ŷ sin θ`` with ``n_theta`` points
        (``docs/methods.md`` §3.2: about 4000 points give 1e-4).
    n_theta : int
        Number of θ points of ``"sine-substitution"``.
    regression_step_mm : float, optional
        ``"regression"`` only: fit through Δr sampled every ``regression_step_mm`` [mm]
        from the centre instead of the continuous least-squares fit (default).

    Returns
    -------
    ndarray
        ``tan γe`` shaped like ``amplitude_mm``; NaN with an
        :class:`~wrprofile.errors.OutsideValidityWarning` where the table does not
        support the amplitude or no oscillation of that amplitude exists (Δr so
        non-monotone that the wheelset turns back earlier).  0 where Δr vanishes over
        the whole oscillation (infinite wavelength).

    Raises
    ------
    ConicityError
        Unknown ``method``/``integration``, non-positive amplitudes, Δr that never
        changes sign, ``delta_r`` not a DeltaRFunction.

    Examples
    --------
    >>> import numpy as np
    >>> from wrprofile.deltar import DeltaRFunction
    >>> y = np.linspace(-10, 10, 201)
    >>> cone = DeltaRFunction(y, 2 * 0.15 * y)
    >>> round(float(equivalent_conicity(cone, 3.0)), 12)
    0.15
    """
    opt = _options(method, integration, n_theta, regression_step_mm)
    if method in _UNCONFIRMED_METHODS:
        warnings.warn(_UNCONFIRMED_METHODS[method], UnconfirmedMethodWarning, stacklevel=2)
    p = _as_pieces(delta_r)
    a = _amplitudes(amplitude_mm)
    flat = a.ravel()
    out, _, ok, invalid = _evaluate(p, flat, opt)
    _warn_unsupported(p, flat, ok, f"equivalent conicity ({method})")
    _warn_invalid(p, flat, invalid)
    return out.reshape(a.shape)


def _warn_invalid(p: _Pieces, a, invalid) -> None:
    if invalid.any():
        where = f" ({p.source})" if p.source else ""
        bad = a[invalid]
        warnings.warn(
            f"equivalent conicity: no oscillation of amplitude {bad[0]:g} mm"
            + (f" (and {bad.size - 1} more)" if bad.size > 1 else "")
            + f" exists for Δr{where}: S(y) exceeds S(y+) between the turning points "
            "(Δr decreases too much); NaN returned",
            OutsideValidityWarning,
            stacklevel=3,
        )


# --------------------------------------------------------------------------- derived values
@renamed(tg_minus_sr="tg_minus_sr_mm [mm]")
def reference_amplitude(tg_minus_sr_mm: float) -> float:
    """Reference amplitude ``ŷ`` [mm] of EN 14363 / the TSIs from the lateral play.

    ``ŷ = 3`` if ``TG − SR ≥ 7``; ``ŷ = ((TG − SR) − 1)/2`` if ``5 ≤ TG − SR < 7``;
    ``ŷ = 2`` if ``TG − SR < 5`` (``docs/methods.md`` §3.6, wording **unconfirmed**, see
    :data:`REFERENCE_AMPLITUDE_RULE`).  The rule is continuous at 5 and 7 mm.

    Parameters
    ----------
    tg_minus_sr_mm : float
        Track gauge minus the distance between the active faces,
        ``SR = B + Sd_left + Sd_right`` [mm] (``docs/methods.md`` §1.4).

    Returns
    -------
    float
        Amplitude [mm].

    Raises
    ------
    ConicityError
        Non-finite or negative play.
    """
    try:
        g = float(tg_minus_sr_mm)
    except (TypeError, ValueError):
        g = float("nan")
    if not np.isfinite(g) or g < 0:
        raise ConicityError(
            f"TG - SR must be a finite, non-negative lateral play [mm], got "
            f"{g if np.isfinite(g) or isinstance(tg_minus_sr_mm, (int, float, np.floating)) else tg_minus_sr_mm!r}; "
            "check the gauge and the flange thicknesses"
        )
    if g >= 7.0:
        return 3.0
    if g >= 5.0:
        return 0.5 * (g - 1.0)
    return 2.0


def nonlinearity_parameters(
    delta_r: DeltaRFunction,
    *,
    method: Method = "reference",
    integration: Integration = "closed-form",
) -> dict[str, float]:
    """Both candidate nonlinearity parameters [1/mm] (``docs/methods.md`` §3.6).

    The slope of ``tan γe(ŷ)`` between ŷ = 2 and 4 mm (Polach; EN 15302:2021 §9.3,
    exact definition **unconfirmed**, so both candidates are given, named by
    :data:`NONLINEARITY_DEFINITIONS`):

    ``"two-point"``
        ``(tan γe(4) − tan γe(2)) / (2 mm)``;
    ``"regression"``
        slope of the least-squares line through ``tan γe`` at ŷ = 2.0, 2.1, …, 4.0 mm.

    A negative slope (conicity falling with amplitude) is associated with subcritical
    hunting (limit cycles below the linear critical speed).

    Parameters
    ----------
    delta_r : DeltaRFunction
        Δr(y) [mm].
    method, integration
        As for :func:`equivalent_conicity`.

    Returns
    -------
    dict
        ``{"two-point": float, "regression": float}`` [1/mm]; NaN if the table does not
        support 4 mm.
    """
    opt = _options(method, integration, 4000, None)
    return _nonlinearity(_as_pieces(delta_r), opt)


def _nonlinearity_amplitudes() -> np.ndarray:
    a0, a1 = NONLINEARITY_AMPLITUDES
    return np.round(np.arange(a0, a1 + 0.5 * NONLINEARITY_STEP, NONLINEARITY_STEP), 10)


def _nonlinearity(p: _Pieces, opt: _Options) -> dict[str, float]:
    amps = _nonlinearity_amplitudes()
    tg, _, _, _ = _evaluate(p, amps, opt)
    return _nonlinearity_values(amps, tg)


def _nonlinearity_values(amps: np.ndarray, tg: np.ndarray) -> dict[str, float]:
    """The two candidate nonlinearity parameters from tan γe at :func:`_nonlinearity_amplitudes`."""
    a0, a1 = NONLINEARITY_AMPLITUDES
    two = float((tg[-1] - tg[0]) / (a1 - a0))
    reg = float(np.polyfit(amps, tg, 1)[0]) if np.all(np.isfinite(tg)) else float("nan")
    return {"two-point": two, "regression": reg}


def _wavelength(tan_gamma_e: np.ndarray, r0: float, e0: float) -> np.ndarray:
    """Klingel wavelength per amplitude [mm] via :func:`wrprofile.curving.klingel_wavelength`.

    Only positive conicities are passed on; where ``tan γe ≤ 0`` (Δr = 0 over the whole
    oscillation, e.g. E4 below 1.7 mm) or NaN there is no kinematic oscillation and the
    wavelength is NaN, without the per-call warning of the curving function.
    """
    tg = np.asarray(tan_gamma_e, dtype=float)
    out = np.full(tg.shape, np.nan)
    pos = np.isfinite(tg) & (tg > 0)
    if pos.any():
        out[pos] = klingel_wavelength(tg[pos], r0, e0)
    return out


@dataclass(frozen=True, eq=False)
class ConicityResult(Display):
    """The equivalent-conicity function of one wheelset and the values derived from it.

    Attributes
    ----------
    amplitude : ndarray
        Amplitudes ``ŷ`` [mm].
    tan_gamma_e : ndarray
        Equivalent conicity [-] (NaN where unsupported).
    method : str
        One of :data:`METHODS`.
    y_centre, y_minus, y_plus : ndarray
        Centre and turning points of each oscillation [mm] (NaN where unsupported).
    reference_amplitude : float
        Amplitude of the EN 14363/TSI rule [mm] (:func:`reference_amplitude`).
    reference_amplitude_basis : str
        How it was obtained (from ``TG − SR``, given, or assumed).
    tan_gamma_e_reference : float
        Conicity at the reference amplitude [-].
    nonlinearity : dict
        Both candidates of :func:`nonlinearity_parameters` [1/mm].
    jump_y : ndarray
        Explicit Δr jump positions [mm].
    jump_step : ndarray
        Δr step of each jump, ``Δr(y_j⁺) − Δr(y_j⁻)`` [mm].
    max_amplitude : float
        Largest amplitude the Δr table supports [mm].
    r0, e0 : float
        Radii used for the Klingel values [mm].
    wavelength : ndarray
        Klingel wavelength ``L = 2π √(e0 r0 / tan γe)`` per amplitude [mm]
        (:func:`wrprofile.curving.klingel_wavelength`, ``docs/methods.md`` §3.6); NaN where
        ``tan γe ≤ 0``.
    unconfirmed : tuple of str
        The unconfirmed choices this result depends on.
    source : str
        Where the Δr came from.
    conformal : ndarray of bool
        Per amplitude: the oscillation ``[y_minus, y_plus]`` crosses shifts of
        near-conformal contact (``DeltaRFunction.conformal``), so the value depends on
        µm-level shape detail; all False when the Δr carries no flags.
    """

    __repr__ = Display.__repr__  # short, whatever the array sizes (wrprofile._display)

    amplitude: np.ndarray
    tan_gamma_e: np.ndarray
    method: str
    y_centre: np.ndarray
    y_minus: np.ndarray
    y_plus: np.ndarray
    reference_amplitude: float
    reference_amplitude_basis: str
    tan_gamma_e_reference: float
    nonlinearity: dict
    jump_y: np.ndarray
    max_amplitude: float
    r0: float
    e0: float
    wavelength: np.ndarray
    unconfirmed: tuple[str, ...] = ()
    source: str = ""
    jump_step: np.ndarray = ()
    conformal: np.ndarray = ()

    def __post_init__(self):
        for name in ("amplitude", "tan_gamma_e", "y_centre", "y_minus", "y_plus", "jump_y", "wavelength", "jump_step"):
            arr = np.array(getattr(self, name), dtype=float, copy=True)
            arr.setflags(write=False)
            object.__setattr__(self, name, arr)
        object.__setattr__(self, "nonlinearity", dict(self.nonlinearity))
        conf = np.array(self.conformal, dtype=bool, copy=True).ravel()
        conf.setflags(write=False)
        object.__setattr__(self, "conformal", conf)

    @renamed(speed="speed_mm_s [mm/s]")
    def frequency(self, speed_mm_s) -> np.ndarray:
        """Klingel frequency ``f = v / L`` per amplitude [Hz] at ``speed_mm_s`` [mm/s]
        (:func:`wrprofile.curving.klingel_frequency`; 1 km/h = 1000/3.6 mm/s)."""
        return klingel_frequency(self.wavelength, speed_mm_s)

    def to_dataframe(self):
        """One row per amplitude, unit-suffixed columns (pandas imported here, at the edge)."""
        import pandas as pd

        return pd.DataFrame(
            {
                "amplitude_mm": self.amplitude,
                "tan_gamma_e": self.tan_gamma_e,
                "y_centre_mm": self.y_centre,
                "y_minus_mm": self.y_minus,
                "y_plus_mm": self.y_plus,
                "wavelength_mm": self.wavelength,
            }
        )


def default_amplitudes() -> np.ndarray:
    """0.5 … 8.0 mm in 0.1 mm steps (the CLI default) [mm]."""
    return np.round(np.arange(0.5, 8.0 + 0.05, 0.1), 10)


@renamed(amplitudes="amplitudes_mm [mm]", regression_step="regression_step_mm [mm]",
         tg_minus_sr="tg_minus_sr_mm [mm]", r0="r0_mm [mm]", e0="e0_mm [mm]")
def conicity_function(
    delta_r: DeltaRFunction,
    amplitudes_mm=None,
    *,
    method: Method = "reference",
    integration: Integration = "closed-form",
    regression_step_mm: float | None = None,
    tg_minus_sr_mm: float | None = None,
    reference_amplitude_mm: float | None = None,
    r0_mm: float = 460.0,
    e0_mm: float = 750.0,
) -> ConicityResult:
    """The conicity function over ``amplitudes_mm`` and the values derived from it (``docs/methods.md`` §3.6).

    Parameters
    ----------
    delta_r : DeltaRFunction
        Δr(y) [mm].
    amplitudes_mm : array_like, optional
        Amplitudes [mm]; default :func:`default_amplitudes` (0.5 … 8.0 mm, 0.1 mm).
    method, integration, regression_step_mm
        As for :func:`equivalent_conicity`.
    tg_minus_sr_mm : float, optional
        Lateral play ``TG − SR`` [mm] for :func:`reference_amplitude`.
    reference_amplitude_mm : float, optional
        Reference amplitude given directly [mm] (overrides ``tg_minus_sr_mm``); one larger
        than the table supports (:func:`max_supported_amplitude`) raises
        ``ConicityError`` (its value would be NaN).  With neither, 3 mm is assumed (the rule's value for ``TG − SR ≥ 7 mm``) and
        ``reference_amplitude_basis`` says so.
    r0_mm, e0_mm : float
        Nominal rolling radius and half contact distance for Klingel [mm]; for unequal
        wheels pass the mean radius.

    Returns
    -------
    ConicityResult
    """
    opt = _options(method, integration, 4000, regression_step_mm)
    amplitudes_mm = default_amplitudes() if amplitudes_mm is None else amplitudes_mm
    p = _as_pieces(delta_r)
    a = _amplitudes(amplitudes_mm).ravel()
    unconfirmed = []
    if method in _UNCONFIRMED_METHODS:
        warnings.warn(_UNCONFIRMED_METHODS[method], UnconfirmedMethodWarning, stacklevel=2)
        unconfirmed.append(_UNCONFIRMED_METHODS[method])
    ref_error = None
    if reference_amplitude_mm is not None:
        ref = float(_amplitudes(reference_amplitude_mm).ravel()[0])
        amax = _max_amplitude(p)
        if ref > amax:  # the value would be NaN: a given reference amplitude must be one the table supports
            ref_error = ConicityError(
                f"reference amplitude {ref:g} mm is larger than the largest amplitude the Δr table supports "
                f"({amax:.4g} mm); EN 15302 reference amplitudes are 2-3 mm (from TG - SR): give a smaller value, "
                "or widen the lateral shifts of the Δr table"
            )
        basis = f"given: {ref:g} mm"
    elif tg_minus_sr_mm is not None:
        ref = reference_amplitude(tg_minus_sr_mm)
        basis = f"TG - SR = {float(tg_minus_sr_mm):.3f} mm -> {ref:g} mm ({REFERENCE_AMPLITUDE_RULE})"
        unconfirmed.append(f"reference amplitude: {REFERENCE_AMPLITUDE_RULE}")
    else:
        ref = 3.0
        basis = "TG - SR unknown: 3 mm assumed (the rule's value for TG - SR >= 7 mm)"
    # one evaluation for the amplitudes, the reference amplitude and the nonlinearity's
    # amplitudes (each amplitude is solved on its own, so the values are those of three calls)
    amps_nl = _nonlinearity_amplitudes()
    tg_all, c_all, ok_all, invalid_all = _evaluate(p, np.concatenate((a, [ref], amps_nl)), opt)
    n = a.size
    tg, c, ok, invalid = tg_all[:n], c_all[:n], ok_all[:n], invalid_all[:n]
    _warn_unsupported(p, a, ok, f"equivalent conicity ({method})")
    _warn_invalid(p, a, invalid)
    if ref_error is not None:
        raise ref_error
    tref, ok_ref = tg_all[n:n + 1], ok_all[n:n + 1]
    _warn_unsupported(p, np.array([ref]), ok_ref, "equivalent conicity at the reference amplitude")
    nl = _nonlinearity_values(amps_nl, tg_all[n + 1:])
    unconfirmed.append(
        "nonlinearity parameter: definition unconfirmed (EN 15302:2021 9.3); both candidates given: "
        "'two-point' (tan ge(4) - tan ge(2))/2 mm and 'regression' slope over 2.0..4.0 mm"
    )
    centre = np.where(ok, c, np.nan)
    return ConicityResult(
        amplitude=a,
        tan_gamma_e=tg,
        method=method,
        y_centre=centre,
        y_minus=centre - a,
        y_plus=centre + a,
        reference_amplitude=ref,
        reference_amplitude_basis=basis,
        tan_gamma_e_reference=float(tref[0]),
        nonlinearity=nl,
        jump_y=delta_r.jump_y,
        jump_step=np.asarray(delta_r.jump_after, dtype=float) - np.asarray(delta_r.jump_before, dtype=float),
        max_amplitude=_max_amplitude(p),
        r0=float(r0_mm),
        e0=float(e0_mm),
        wavelength=_wavelength(tg, r0_mm, e0_mm),
        unconfirmed=tuple(unconfirmed),
        source=delta_r.source,
        conformal=_conformal_amplitudes(delta_r, centre - a, centre + a),
    )


def setup_lateral_play(setup) -> tuple[float | None, str | None]:
    """``TG − SR`` of a setup for the reference-amplitude rule, or why it is unknown.

    Returns
    -------
    (float or None, str or None)
        The lateral play [mm] (:func:`wrprofile.assembly.lateral_play`), or ``None`` and
        the reason (a rail without a gauge point, a wheel without a flange): the rule then
        assumes 3 mm, as :func:`conicity_function` does without ``tg_minus_sr``.
    """
    from wrprofile.assembly import lateral_play
    from wrprofile.errors import WrProfileError

    try:
        return float(lateral_play(setup)), None
    except WrProfileError as exc:
        return None, f"TG - SR could not be measured ({exc}); 3 mm assumed"


@renamed(amplitudes="amplitudes_mm [mm]", tg_minus_sr="tg_minus_sr_mm [mm]",
         regression_step="regression_step_mm [mm]", e0="e0_mm [mm]")
def conicity_of(
    pair,
    amplitudes_mm=None,
    *,
    method: Method = "reference",
    y=None,
    roll: bool = True,
    tg_minus_sr_mm: float | None = None,
    reference_amplitude_mm: float | None = None,
    regression_step_mm: float | None = None,
    e0_mm: float | None = None,
) -> ConicityResult:
    """The equivalent-conicity function of a wheel/rail pair in one call (EN 15302).

    The contact table of the setup (unless one is given), its Δr function with the jumps,
    :func:`conicity_function`, and the reference amplitude of the EN 14363 / TSI rule
    from the pair's own lateral play ``TG − SR`` (:func:`reference_amplitude`,
    ``docs/methods.md`` §3.6), so nothing needs to be looked up by hand.

    Parameters
    ----------
    pair : Setup or ContactTable
        A setup (``Setup.from_profiles("S1002", "60E1")``) or its contact table.
    amplitudes_mm : array_like, optional
        Amplitudes [mm] (default :func:`default_amplitudes`).
    method : str
        One of :data:`METHODS` (default the reference method of EN 15302).
    y : array_like, optional
        Lateral shifts of the contact table for a setup [mm] (default -10 … 10 mm, 0.1 mm).
    roll : bool
        Solve the wheelset roll (default) or lower each wheel alone.
    tg_minus_sr_mm : float, optional
        Lateral play [mm]; default: measured from the setup (gauge points and flange
        thicknesses).  Where it cannot be measured 3 mm is assumed and the result's
        ``reference_amplitude_basis`` says why.
    reference_amplitude_mm : float, optional
        Reference amplitude given directly [mm] (overrides the rule).
    regression_step_mm : float, optional
        ``method="regression"`` only: see :func:`equivalent_conicity` [mm].
    e0_mm : float, optional
        Half distance of the nominal contact points for Klingel [mm] (default the setup's).

    Returns
    -------
    ConicityResult
        With ``r0`` the mean nominal rolling radius and ``e0`` of the setup.

    Examples
    --------
    >>> import wrprofile
    >>> r = wrprofile.conicity_of(wrprofile.Setup.from_profiles("S1002", "60E1"))   # doctest: +SKIP
    >>> round(r.tan_gamma_e_reference, 4), r.reference_amplitude                    # doctest: +SKIP
    (0.1771, 3.0)
    """
    from dataclasses import replace

    from wrprofile.assembly import Setup
    from wrprofile.contact import DEFAULT_SHIFTS, contact_table

    if isinstance(pair, Setup):
        table = contact_table(pair, DEFAULT_SHIFTS if y is None else y, roll=roll)
    elif hasattr(pair, "delta_r_function") and hasattr(pair, "setup"):
        if y is not None:
            raise ConicityError("y applies to a Setup; a contact table has its own shifts")
        table = pair
    else:
        raise ConicityError(f"conicity_of() takes a Setup or a ContactTable, got {type(pair).__name__}; for a Δr "
                            "function use conicity_function()")
    setup = table.setup
    note = None
    if tg_minus_sr_mm is None and reference_amplitude_mm is None and setup is not None:
        tg_minus_sr_mm, note = setup_lateral_play(setup)
    r0 = setup.r0 if setup is not None else 460.0
    e0_mm = (setup.e0 if setup is not None else 750.0) if e0_mm is None else e0_mm
    res = conicity_function(table.delta_r_function(), amplitudes_mm, method=method, tg_minus_sr_mm=tg_minus_sr_mm,
                            reference_amplitude_mm=reference_amplitude_mm, regression_step_mm=regression_step_mm,
                            r0_mm=r0, e0_mm=e0_mm)
    if note:
        res = replace(res, reference_amplitude_basis=f"{res.reference_amplitude_basis}; {note}")
    return res
def _conformal_amplitudes(delta_r: DeltaRFunction, ym, yp) -> np.ndarray:
    """Per oscillation ``[ym, yp]``: whether it crosses a near-conformal shift of the Δr table."""
    conf = getattr(delta_r, "conformal", np.zeros(0, dtype=bool))
    if conf.size == 0:
        return np.zeros(np.size(ym), dtype=bool)
    c = np.concatenate(([0], np.cumsum(conf)))
    with np.errstate(invalid="ignore"):
        i0 = np.searchsorted(delta_r.y, np.where(np.isfinite(ym), ym, np.inf), side="left")
        i1 = np.searchsorted(delta_r.y, np.where(np.isfinite(yp), yp, -np.inf), side="right")
    return (c[np.maximum(i1, i0)] - c[i0]) > 0
