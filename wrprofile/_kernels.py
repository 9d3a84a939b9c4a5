"""Compiled one-side contact search (numba), the optional fast engine of ``wrprofile.contact``.

The functions here are the loops of :func:`wrprofile.contact._solve_side` and
:func:`wrprofile.contact._polish` written per row and compiled by numba (``pip install
wrprofile[fast]``).  They repeat the numpy implementation step for step — the same
coarse grid, local minima, basin merging, fine grid and parabola, the same Newton steps
on the same cubic pieces, the same interpolation (``np.interp``) — so both engines give
the same numbers (``tests/test_kernels.py`` compares them to 1e-8 mm and radii to 1e-7
relative; they differ in the last bits of the arithmetic).  What changes is the cost: the numpy engine makes one pass over
all rows per array operation (a few microseconds each, about 2 ms per one-side search
whatever the row count), this one runs each row's search and polish in one loop.

Which engine runs is chosen in :mod:`wrprofile.contact` (``engine=`` /
``WRPROFILE_CONTACT_ENGINE``, ``docs/contact.md`` "Engines").  Nothing here is imported unless the
compiled engine is asked for: importing numba costs about 0.3 s, loading the cached kernels about 0.2 s more.

Sources: the method is that of ``wrprofile.contact`` (``docs/contact.md`` §2); nothing
here is a new formula.
"""

from __future__ import annotations

import numpy as np
from numba import njit

# Arguments.  ``T``, the tables of one side (``contact._kernel_tables``): 0 sign, 1 e, 2 r0 [mm],
# 3 rail table spacing [mm], 4/5 wheel/rail arc length [mm], 6 coarse step [mm], 7 sr_lo [mm],
# 8-10 coarse u, zw, s, 11-13 wheel table sw, u, zw, 14/15 rail table y, s, 16/17 padded rail z
# and its differences, 18-20 and 21-23 the wheel's and the rail's jet tables (breakpoints, inner
# breakpoints, complex coefficients), 24 sr_hi [mm].  ``P``, the constants of wrprofile.contact
# (passed in, not imported, so that contact.py stays the one place they are set;
# ``contact._KERNEL_PARAMS``): 0 COARSE_MARGIN, 1 MERGE_DISTANCE, 2 COARSE_STEP, 3 FINE_STEP,
# 4 fine half-width in steps, 5 POLISH_TOL, 6 POLISH_STEP_TOL, 7 LOCAL_COARSE, 8 EDGE_MARGIN,
# 9 MAX_CANDIDATES, 10 SLICE_SLACK, 11 SLICE_LEVER, 12 SCAN_SLACK.
_OPTS = dict(cache=True, error_model="numpy", nogil=True)


@njit(**_OPTS)
def _piece(inner, s):
    """``np.searchsorted(inner, s, side="right")`` for a scalar ``s``."""
    lo, hi = 0, inner.size
    while lo < hi:
        mid = (lo + hi) >> 1
        if s < inner[mid]:
            hi = mid
        else:
            lo = mid + 1
    return lo


@njit(**_OPTS)
def _find(x, xp):
    """The index ``j`` of ``np.interp``: -1 left of ``xp``, ``xp.size`` right of it, else
    ``xp[j] <= x < xp[j + 1]`` (``xp.size - 1`` at the last point)."""
    n = xp.size
    if x < xp[0]:
        return -1
    if x > xp[n - 1]:
        return n
    if x == xp[n - 1]:
        return n - 1
    lo, hi = 0, n - 1
    while hi - lo > 1:
        mid = (lo + hi) >> 1
        if x < xp[mid]:
            hi = mid
        else:
            lo = mid
    return lo


@njit(**_OPTS)
def _walk(x, xp, j):
    """:func:`_find` for ``x`` at or above a point whose index was ``j``: the same index, found
    by stepping up from ``j`` (``xp`` strictly increasing; a few steps on the fine grid
    instead of a bisection).  Anything but ``xp[j] <= x < xp[-1]`` (NaN included) is left to
    :func:`_find`."""
    if j < 0 or not (xp[j] <= x < xp[xp.size - 1]):
        return _find(x, xp)
    while xp[j + 1] <= x:
        j += 1
    return j


@njit(**_OPTS)
def _at(j, x, xp, fp):
    """``np.interp(x, xp, fp)`` at the index ``j = _find(x, xp)`` (numpy's formula, NaN
    fallbacks included; numba's own ``np.interp`` costs 3.5 times more per scalar)."""
    if j < 0:
        return fp[0]
    if j >= xp.size - 1:
        return fp[xp.size - 1]
    if xp[j] == x:
        return fp[j]
    slope = (fp[j + 1] - fp[j]) / (xp[j + 1] - xp[j])
    r = slope * (x - xp[j]) + fp[j]
    if np.isnan(r):
        r = slope * (x - xp[j + 1]) + fp[j + 1]
        if np.isnan(r) and fp[j] == fp[j + 1]:
            r = fp[j]
    return r


@njit(**_OPTS)
def _interp(x, xp, fp):
    return _at(_find(x, xp), x, xp, fp)


@njit(**_OPTS)
def _jet(x, inner, K, s):
    """Point, tangent and second derivative at arc length ``s`` (``contact._jet``)."""
    i = _piece(inner, s)
    t = s - x[i]
    v = ((K[i, 0] * t + K[i, 1]) * t + K[i, 2]) * t + K[i, 3]
    d1 = (K[i, 4] * t + K[i, 5]) * t + K[i, 6]
    d2 = K[i, 7] * t + K[i, 8]
    return v, d1, d2


@njit(**_OPTS)
def _clip(a, lo, hi):
    return min(max(a, lo), hi)


@njit(**_OPTS)
def _gap(T, u, zw, y, c, s):
    """Vertical gap at one wheel point (``contact._gap``) [mm]."""
    sign, e, r0, dense = T[0], T[1], T[2], T[3]
    yr_tab, zr_pad, dzr_pad = T[14], T[16], T[17]
    Y = sign * (e + u)
    Z = r0 + zw
    x = (sign * (y + Y * c - Z * s) - yr_tab[0]) * (1.0 / dense)
    i = np.floor(x)
    j = int(_clip(i, -1.0, yr_tab.size - 1.0)) + 1
    return zr_pad[j] + (x - i) * dzr_pad[j] - (Y * s + Z * c)


@njit(**_OPTS)
def gaps(T, u, zw, y, c, s):
    """``contact._gap`` on 1-D arrays of one length."""
    out = np.empty(u.size)
    for k in range(u.size):
        out[k] = _gap(T, u[k], zw[k], y[k], c[k], s[k])
    return out


@njit(**_OPTS)
def _fine(T, P, sc, y, c, s):
    """``contact._fine`` for one candidate: the wheel arc length of the fine minimum."""
    sw_tab, u_tab, zw_tab = T[11], T[12], T[13]
    fine_step, w = P[3], int(P[4])
    m = 2 * w + 1
    g = np.empty(m)
    sw = np.empty(m)
    j = -1
    for k in range(m):
        a = _clip(sc + fine_step * (k - w), sw_tab[0], sw_tab[-1])
        sw[k] = a
        j = _find(a, sw_tab) if k == 0 else _walk(a, sw_tab, j)  # a rises with k
        g[k] = _gap(T, _at(j, a, sw_tab, u_tab), _at(j, a, sw_tab, zw_tab), y, c, s)
    # np.argmin: the first minimum (a NaN wins, as in numpy)
    jbest = 0
    for k in range(1, m):
        if g[k] < g[jbest] or (np.isnan(g[k]) and not np.isnan(g[jbest])):
            jbest = k
        if np.isnan(g[jbest]):
            break
    j = min(max(jbest, 1), m - 2)
    g0, g1, g2 = g[j - 1], g[j], g[j + 1]
    den = g0 - 2 * g1 + g2
    t = 0.5 * (g0 - g2) / den if (np.isfinite(den) and den > 0) else 0.0
    t = _clip(t, -1.0, 1.0)
    return _clip(sw[j] + t * fine_step, sw_tab[0], sw_tab[-1])


@njit(**_OPTS)
def _start(T, sw, y, c, s):
    """``contact._start``: the rail arc length below the wheel point at ``sw``."""
    sign, e, r0 = T[0], T[1], T[2]
    sw_tab, u_tab, zw_tab, yr_tab, sr_tab = T[11], T[12], T[13], T[14], T[15]
    j = _find(sw, sw_tab)
    u = _at(j, sw, sw_tab, u_tab)
    zw = _at(j, sw, sw_tab, zw_tab)
    Y, Z = sign * (e + u), r0 + zw
    return _interp(sign * (y + Y * c - Z * s), yr_tab, sr_tab)


@njit(**_OPTS)
def _polish1(T, P, sw, sr, y, c, s, iterations):
    """``contact._polish`` for one point: (sw, sr, gap, wy, wz, ty, tz, converged)."""
    sign = T[0]
    sw_max, sr_max = T[4], T[5]
    yr_tab, sr_tab = T[14], T[15]
    wx, wi, wK, rx, ri, rK = T[18], T[19], T[20], T[21], T[22], T[23]
    lim, polish_tol, step_tol = 2.0 * P[2], P[5], P[6]
    rot = complex(c, s)
    sw0 = sw
    for it in range(iterations):
        pw, tw, aw = _jet(wx, wi, wK, sw)
        tw = tw * rot
        pr, tr, ar = _jet(rx, ri, rK, sr)
        f1 = (pw * rot).real + y - pr.real
        ctw = tw.conjugate()
        f2 = (ctw * tr).imag
        j11, mj12 = tw.real, tr.real
        j21 = ((aw * rot).conjugate() * tr).imag
        j22 = (ctw * ar).imag
        det = j11 * j22 + mj12 * j21
        dsw = (f1 * j22 + f2 * mj12) / det
        dsr = (j11 * f2 - j21 * f1) / det
        if not (abs(dsw) < lim and np.isfinite(dsr)):
            break  # the step is not taken; the next would be the same
        sw = _clip(sw - dsw, 0.0, sw_max)
        sr = _clip(sr - dsr, 0.0, sr_max)
        if it < iterations - 1 and abs(dsw) < step_tol and abs(dsr) < step_tol:
            break  # converged: the row is left alone (contact._newton_tangent)
    bad = abs(sw - sw0) > lim
    if bad:
        sw = sw0
        wy = y + (_jet(wx, wi, wK, sw)[0] * rot).real
        sr = _interp(sign * wy, yr_tab, sr_tab)
    pw, tw, _ = _jet(wx, wi, wK, sw)
    pw, tw = pw * rot, tw * rot
    pr, tr, _ = _jet(rx, ri, rK, sr)
    wy, wz = y + pw.real, pw.imag
    conv = abs(wy - pr.real) < polish_tol and abs((tw.conjugate() * tr).imag) < polish_tol and not bad
    if not conv:
        sr = _interp(sign * wy, yr_tab, sr_tab)
        pr = _jet(rx, ri, rK, sr)[0]
    return sw, sr, pr.imag - wz, wy, wz, tw.real, tw.imag, conv


@njit(**_OPTS)
def polish(T, P, sw, sr, y, c, s, iterations):
    """``contact._polish`` on 1-D arrays (one entry per point)."""
    n = sw.size
    o_sw, o_sr, o_g = np.empty(n), np.empty(n), np.empty(n)
    o_wy, o_wz, o_ty, o_tz = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    o_c = np.empty(n, dtype=np.bool_)
    for k in range(n):
        (o_sw[k], o_sr[k], o_g[k], o_wy[k], o_wz[k], o_ty[k], o_tz[k],
         o_c[k]) = _polish1(T, P, sw[k], sr[k], y[k], c[k], s[k], iterations)
    return o_sw, o_sr, o_g, o_wy, o_wz, o_ty, o_tz, o_c


@njit(**_OPTS)
def _local_coarse(T, P, sw, y, c, s):
    """``contact._local_coarse`` for one point: the coarse arc length of the local minimum."""
    u_c, zw_c, s_c = T[8], T[9], T[10]
    step, reach = T[6], int(P[7])
    i0 = int(np.rint((sw - s_c[0]) / step))
    best, sbest = np.inf, 0.0
    first = True
    for k in range(-reach, reach + 1):
        i = min(max(i0 + k, 0), s_c.size - 1)
        g = _gap(T, u_c[i], zw_c[i], y, c, s)
        if first or g < best:
            best, sbest, first = g, s_c[i], False
    return sbest


@njit(**_OPTS)
def _ends(T, y, c, s):
    """Wheel lateral positions ``u`` above the two ends of the rail (``contact._coarse_slice``)."""
    sign, e, r0, yr_tab = T[0], T[1], T[2], T[14]
    a = sign * (sign * yr_tab[0] - y + r0 * s) / c - e
    b = sign * (sign * yr_tab[-1] - y + r0 * s) / c - e
    return min(a, b), max(a, b)


@njit(**_OPTS)
def _bounds(T, P, lo, hi, smax):
    """(start, stop) of the coarse points within ``lo ... hi`` plus the margin for the roll."""
    u_c = T[8]
    margin = P[10] + P[11] * smax
    lo -= margin
    hi += margin
    i0 = np.searchsorted(u_c, lo)
    i1 = np.searchsorted(u_c, hi, side="right")
    i0, i1 = max(0, i0 - 1), min(u_c.size, i1 + 1)
    if i1 - i0 < 3:
        i0, i1 = max(0, min(i0, u_c.size - 3)), min(u_c.size, max(i1, 3))
    return i0, i1


@njit(**_OPTS)
def _coarse_bounds(T, P, y, c, s):
    """``contact._coarse_slice``: (start, stop) of the coarse points that can touch at any row."""
    smax = 0.0
    lo, hi = np.inf, -np.inf
    for r in range(y.size):
        smax = max(smax, abs(s[r]))
        a, b = _ends(T, y[r], c[r], s[r])
        lo, hi = min(lo, a), max(hi, b)
    return _bounds(T, P, lo, hi, smax)


@njit(**_OPTS)
def _row_bounds(T, P, y, c, s):
    """:func:`_coarse_bounds` for one row: the coarse points outside lie off the rail (their
    gap is +inf), so the search over these finds what the search over the batch's finds."""
    a, b = _ends(T, y, c, s)
    return _bounds(T, P, a, b, abs(s))


@njit(**_OPTS)
def _candidates_row(T, P, i0, i1, y, c, s, tolerance, out_sc, out_keep):
    """``contact._candidates`` for one row: coarse arc lengths of up to 3 candidates.

    Returns False where no rail lies below the wheel (``NoContactError`` in the caller)."""
    u_c, zw_c, s_c = T[8], T[9], T[10]
    margin, merge = P[0], P[1]
    m = i1 - i0
    g = np.empty(m)
    gmin = np.inf
    for k in range(m):
        g[k] = _gap(T, u_c[i0 + k], zw_c[i0 + k], y, c, s)
        gmin = min(gmin, g[k])
    if not np.isfinite(gmin):
        return False
    thr = gmin + (tolerance + margin)
    # the best 2 K local minima, by value then by position (np.lexsort)
    kk = 2 * int(P[9])
    vals = np.full(kk, np.inf)
    cols = np.full(kk, -1)
    cnt = 0
    for k in range(m):
        gk = g[k]
        if m == 1:
            loc = True
        elif k == 0:
            loc = gk <= g[1]
        elif k == m - 1:
            loc = gk < g[m - 2]
        else:
            loc = gk < g[k - 1] and gk <= g[k + 1]
        if not (loc and np.isfinite(gk) and gk <= thr):
            continue
        # insert after the equal values (stable)
        pos = min(cnt, kk)
        while pos > 0 and vals[pos - 1] > gk:
            pos -= 1
        if pos >= kk:
            continue
        for q in range(min(cnt, kk - 1), pos, -1):
            vals[q], cols[q] = vals[q - 1], cols[q - 1]
        vals[pos], cols[pos] = gk, k
        cnt = min(cnt + 1, kk)
    # merge candidates in one basin, then the first 3 kept
    keep = np.zeros(kk, dtype=np.bool_)
    for j in range(cnt):
        keep[j] = True
        for i in range(j):
            if keep[i] and abs(s_c[i0 + cols[j]] - s_c[i0 + cols[i]]) < merge:
                keep[j] = False
                break
    q = 0
    for j in range(cnt):
        if keep[j] and q < out_sc.size:
            out_sc[q] = s_c[i0 + cols[j]]
            out_keep[q] = True
            q += 1
    return True


@njit(**_OPTS)
def _side_row(T, P, r, y, c, s, tolerance, mode, i0, i1, sw, sr, keep, gap, delta, ddelta, prim, edge):
    """One row of ``contact._solve_side``, in place: row ``r`` of the state arrays holds the
    previous candidates on entry (modes 1, 2) and the new state on return.

    ``mode`` 0: full search over the coarse points ``i0:i1``; 1: around the previous
    candidates (``research``); 2: the previous points polished, searched around where that
    does not converge.  Returns False where no rail lies below the wheel.
    """
    K = keep.shape[1]
    sw_tab = T[11]
    sr_lo, sr_hi, edge_margin = T[7], T[24], P[8]
    sc = np.zeros(K)
    kp = np.zeros(K, dtype=np.bool_)
    if mode == 0:
        if not _candidates_row(T, P, i0, i1, y, c, s, tolerance, sc, kp):
            return False
    else:
        for k in range(K):
            kp[k] = keep[r, k]
    wy_p = wz_p = ty_p = tz_p = 0.0
    best = np.inf
    bk = -1
    for k in range(K):
        keep[r, k] = kp[k]
        if not kp[k]:
            sw[r, k], sr[r, k], gap[r, k] = 0.0, 0.0, np.inf
            continue
        # mode 2 first polishes the previous point (3 steps), and searches around it only where
        # that does not converge; modes 0 and 1 search (full / around the previous point) and
        # polish (4 steps).  One call site per step function: each is compiled inline once.
        search = mode != 2
        while True:
            if search:
                sc0 = sc[k] if mode == 0 else _local_coarse(T, P, sw[r, k], y, c, s)
                a0 = _fine(T, P, sc0, y, c, s)
                b0 = _start(T, a0, y, c, s)
                steps = 4
            else:
                a0, b0, steps = sw[r, k], sr[r, k], 3
            a, b, g, wy, wz, ty, tz, conv = _polish1(T, P, a0, b0, y, c, s, steps)
            if search or conv:
                break
            search = True
        sw[r, k], sr[r, k], gap[r, k] = a, b, g
        if bk < 0 or g < best:  # np.argmin over the row (inf where no candidate)
            best, bk = g, k
            wy_p, wz_p, ty_p, tz_p = wy, wz, ty, tz
    if bk < 0:
        bk = 0
        wy_p, wz_p, ty_p, tz_p = 0.0, 0.0, 1.0, 0.0
    prim[r] = bk
    delta[r] = gap[r, bk]
    slope = tz_p / ty_p
    ddelta[r] = -slope * wz_p - (wy_p - y)
    swp, srp = sw[r, bk], sr[r, bk]
    edge[r] = (swp <= sw_tab[0] + edge_margin) or (swp >= sw_tab[-1] - edge_margin) or (
        srp <= sr_lo + edge_margin) or (srp >= sr_hi - edge_margin)
    return True


@njit(**_OPTS)
def solve_side(T, P, y, phi, tolerance, prev_sw, prev_sr, prev_keep, mode):
    """``contact._solve_side`` for rows ``y``, ``phi`` (``mode`` as in :func:`_side_row`).

    Returns (delta, ddelta, sw, sr, keep, gap, primary, edge, bad_row); ``bad_row`` >= 0
    is the first row with no rail below the wheel.
    """
    n = y.size
    K = prev_keep.shape[1]
    sw, sr = np.zeros((n, K)), np.zeros((n, K))
    gap = np.full((n, K), np.inf)
    keep = np.zeros((n, K), dtype=np.bool_)
    if mode != 0:
        sw[:, :], sr[:, :], keep[:, :] = prev_sw, prev_sr, prev_keep
    delta, ddelta = np.empty(n), np.empty(n)
    prim = np.zeros(n, dtype=np.intp)
    edge = np.zeros(n, dtype=np.bool_)
    i0 = i1 = 0
    if mode == 0:
        i0, i1 = _coarse_bounds(T, P, y, np.cos(phi), np.sin(phi))
    for r in range(n):
        c, s = np.cos(phi[r]), np.sin(phi[r])
        if not _side_row(T, P, r, y[r], c, s, tolerance, mode, i0, i1, sw, sr, keep, gap, delta, ddelta, prim, edge):
            return delta, ddelta, sw, sr, keep, gap, prim, edge, r
    return delta, ddelta, sw, sr, keep, gap, prim, edge, -1


@njit(**_OPTS)
def roll_solve(TL, TR, P, y, phi, lo, hi, tolerance, tol_f, first_rigid, mode_l, mode_r, unsearch, local,
               local_step, stall_ratio):
    """The roll iteration of ``contact._solve`` (its loop and the search at the converged roll;
    the re-solves after it stay in Python), row by row: safeguarded Newton on ``f(φ) = δ_R - δ_L`` with Illinois regula
    falsi inside the bracket ``[lo, hi]``, the same steps and decisions per row as the
    vectorised loop, so each row's iterates are the numpy engine's.

    ``phi``, ``lo``, ``hi`` (n,) are the start and bracket (changed in place into the
    result); ``first_rigid``: the first step with the rigid-rotation derivative only
    (no start given); ``mode_l``/``mode_r``: the :func:`_side_row` mode of the steps that
    only follow the candidates (1 or 2); ``unsearch``: those steps leave the row
    "not searched", and such a row is then searched around its candidates at its converged
    roll (mode 1, as ``contact._solve_after`` does for the numpy engine); ``local``: small
    steps follow the candidates at all.

    Returns the two side states (delta, ddelta, sw, sr, keep, gap, primary, edge each),
    ``searched``, ``phi_full`` (the roll of each row's last full search) and a status:
    -1 converged; ``r`` (left) or ``n + r`` (right) no rail below that wheel at row ``r``;
    ``-2 - r`` the iteration did not converge at row ``r``.
    """
    n = y.size
    K = int(P[9])
    swl, srl, gapl = np.zeros((n, K)), np.zeros((n, K)), np.full((n, K), np.inf)
    swr, srr, gapr = np.zeros((n, K)), np.zeros((n, K)), np.full((n, K), np.inf)
    keepl, keepr = np.zeros((n, K), dtype=np.bool_), np.zeros((n, K), dtype=np.bool_)
    dl, ddl, dr, ddr = np.empty(n), np.empty(n), np.empty(n), np.empty(n)
    priml, primr = np.zeros(n, dtype=np.intp), np.zeros(n, dtype=np.intp)
    edgel, edger = np.zeros(n, dtype=np.bool_), np.zeros(n, dtype=np.bool_)
    searched = np.ones(n, dtype=np.bool_)
    phi_full = phi.copy()
    # the first state: a full search of all rows at their start (bounds over all rows)
    c0, s0 = np.cos(phi), np.sin(phi)
    a0, a1 = _coarse_bounds(TL, P, y, c0, s0)
    b0, b1 = _coarse_bounds(TR, P, y, c0, s0)
    for r in range(n):
        if not _side_row(TL, P, r, y[r], c0[r], s0[r], tolerance, 0, a0, a1, swl, srl, keepl, gapl, dl, ddl, priml,
                         edgel):
            return dl, ddl, swl, srl, keepl, gapl, priml, edgel, dr, ddr, swr, srr, keepr, gapr, primr, edger, \
                searched, phi_full, r
    for r in range(n):
        if not _side_row(TR, P, r, y[r], c0[r], s0[r], tolerance, 0, b0, b1, swr, srr, keepr, gapr, dr, ddr, primr,
                         edger):
            return dl, ddl, swl, srl, keepl, gapl, priml, edgel, dr, ddr, swr, srr, keepr, gapr, primr, edger, \
                searched, phi_full, n + r
    e2 = TL[1] + TR[1]
    stl = (swl, srl, keepl, gapl, dl, ddl, priml, edgel)
    stt = (swr, srr, keepr, gapr, dr, ddr, primr, edger)
    for r in range(n):
        flo, fhi = np.nan, np.nan
        side_prev = 0
        f_prev = np.inf
        phi_last = np.nan
        la, ha = lo[r], hi[r]
        converged = False
        for it in range(120):
            pa = phi[r]
            f = dr[r] - dl[r]
            fp = ddr[r] - ddl[r]
            if it == 0 and first_rigid:
                fp = min(fp, -e2)
            done = abs(f) < tol_f
            up = f > 0
            if up and side_prev == 1:
                fhi = 0.5 * fhi
            if (not up) and side_prev == -1:
                flo = 0.5 * flo
            if up:
                la, flo = pa, f
            else:
                ha, fhi = pa, f
            side_prev = 1 if up else -1
            rigid = pa + f / e2
            newton = pa - f / fp if fp < 0 else rigid
            known = np.isfinite(flo) and np.isfinite(fhi)
            falsi = la - flo * (ha - la) / (fhi - flo) if known else rigid
            stall = known and abs(f) > stall_ratio * f_prev
            use_newton = np.isfinite(newton) and newton > la and newton < ha and not stall
            new = newton if use_newton else falsi
            if (not known) and abs(f) >= f_prev and abs(pa - phi_last) > 0:
                new = pa + 4.0 * (pa - phi_last)
            phi_last = pa
            if not (new > la and new < ha):
                new = 0.5 * (la + ha)
            if it >= 40:
                new = 0.5 * (la + ha)
            f_prev = abs(f)
            done = done or abs(new - pa) < 1e-15 or ha - la < 1e-14
            if done:
                converged = True
                break
            small = abs(new - pa) < local_step and local
            phi[r] = new
            c, s = np.cos(new), np.sin(new)
            if small:
                if unsearch:
                    searched[r] = False
            else:
                searched[r] = True
                phi_full[r] = new
            for side in range(2):  # left, then right (one call site: compiled inline once)
                T = TL if side == 0 else TR
                st = stl if side == 0 else stt
                mode = (mode_l if side == 0 else mode_r) if small else 0
                i0 = i1 = 0
                if mode == 0:
                    i0, i1 = _row_bounds(T, P, y[r], c, s)
                if not _side_row(T, P, r, y[r], c, s, tolerance, mode, i0, i1, st[0], st[1], st[2], st[3], st[4],
                                 st[5], st[6], st[7]):
                    return dl, ddl, swl, srl, keepl, gapl, priml, edgel, dr, ddr, swr, srr, keepr, gapr, primr, \
                        edger, searched, phi_full, r + side * n
        lo[r], hi[r] = la, ha
        if not converged:
            return dl, ddl, swl, srl, keepl, gapl, priml, edgel, dr, ddr, swr, srr, keepr, gapr, primr, edger, \
                searched, phi_full, -2 - r
        if unsearch and not searched[r]:
            # contact._solve_after's search around the candidates at the converged roll (mode 1
            # on both sides; ``searched`` is returned as the loop left it, for the caller's check)
            c, s = np.cos(phi[r]), np.sin(phi[r])
            for side in range(2):
                T = TL if side == 0 else TR
                st = stl if side == 0 else stt
                _side_row(T, P, r, y[r], c, s, tolerance, 1, 0, 0, st[0], st[1], st[2], st[3], st[4], st[5], st[6],
                          st[7])
    return dl, ddl, swl, srl, keepl, gapl, priml, edgel, dr, ddr, swr, srr, keepr, gapr, primr, edger, \
        searched, phi_full, -1


@njit(**_OPTS)
def _coarse_min(T, P, y, c, s):
    """The smallest coarse-grid gap of one row [mm]."""
    u_c, zw_c = T[8], T[9]
    i0, i1 = _row_bounds(T, P, y, c, s)
    g = np.inf
    for k in range(i0, i1):
        g = min(g, _gap(T, u_c[k], zw_c[k], y, c, s))
    return g


@njit(**_OPTS)
def coarse_delta(T, P, y, phi):
    """``contact._coarse_delta``: the smallest coarse-grid gap per row [mm]."""
    c, s = np.cos(phi), np.sin(phi)
    out = np.empty(y.size)
    for r in range(y.size):
        out[r] = _coarse_min(T, P, y[r], c[r], s[r])
    return out


@njit(**_OPTS)
def _descend(T, i, y, c, s):
    """From coarse point ``i``, step to a lower neighbour while there is one: (index, gap)."""
    u_c, zw_c = T[8], T[9]
    n = u_c.size
    g = _gap(T, u_c[i], zw_c[i], y, c, s)
    for _ in range(4 * n):
        if i > 0:
            gl = _gap(T, u_c[i - 1], zw_c[i - 1], y, c, s)
            if gl < g:
                i, g = i - 1, gl
                continue
        if i < n - 1:
            gr = _gap(T, u_c[i + 1], zw_c[i + 1], y, c, s)
            if gr < g:
                i, g = i + 1, gr
                continue
        break
    return i, g


@njit(**_OPTS)
def lowest_scan(TL, TR, P, y, phi, offsets, q0, kl, kr, thr):
    """The roll scan of ``contact._lowest_equilibrium`` with its bounds, per row.

    First a bound per roll angle, found by following each side's contact from its coarse
    point ``kl``/``kr`` at the scan's centre ``q0`` outwards one angle at a time, descending
    to the lowest neighbouring coarse point (:func:`_descend`; every gap found is that of a
    coarse point, so it bounds the coarse ``δ`` from above, and following the moving contact
    keeps it close; the descent is made only at the angles where the gaps at the points
    followed so far do not already lie below ``thr``), ``B_q >= min(δ_L, δ_R)`` at angle
    ``q``: a row whose ``max_q B_q`` stays at or below ``thr`` (``g_cur + 2 COARSE_MARGIN``)
    cannot move and is not scanned.  In the others only the cells ``[q, q + 1]`` with
    ``max(B_q, B_q+1) > thr`` are evaluated on the coarse grid: the wheelset height at a
    stable crossing, ``gc``, lies between ``g_q`` and ``g_q+1``, so no other cell can hold a
    crossing above ``thr``, and the highest such crossing (the only one the caller acts on)
    is that of the full scan, value and index.  A row where a bound is not finite (a wheel
    off its rail at some angle) is scanned in full; one where a scanned gap is not finite is
    returned as -2, for the caller's array scan (numpy's NaN rules).

    Returns per row the index of the cell with the highest stable crossing (-1 where the
    row was not scanned or has none, -2 see above) and its height ``gc`` [mm].
    """
    n, m = y.size, offsets.size
    slack = P[12]  # contact.SCAN_SLACK
    best = np.full(n, -1, dtype=np.intp)
    gbest = np.full(n, -np.inf)
    B = np.empty(m)
    dl = np.empty(m)
    dr = np.empty(m)
    done = np.zeros(m, dtype=np.bool_)
    for r in range(n):
        full = False
        top = -np.inf
        il0, ir0 = kl[r], kr[r]
        for d in range(2):  # from the centre up, then from below it down (from the centre's points)
            step = 1 if d == 0 else -1
            il, ir = il0, ir0
            q = q0 if d == 0 else q0 - 1
            while 0 <= q < m:
                p = phi[r] + offsets[q]
                c, s = np.cos(p), np.sin(p)
                # the gaps at the points followed so far; only where they do not settle the
                # angle (below thr) is the bound tightened by descending
                gl = _gap(TL, TL[8][il], TL[9][il], y[r], c, s)
                gr = _gap(TR, TR[8][ir], TR[9][ir], y[r], c, s)
                if not (np.isfinite(gl) and np.isfinite(gr)):
                    full = True  # (a wheel off its rail at this angle has every gap infinite)
                if not (min(gl, gr) + slack <= thr[r]):
                    il, gl = _descend(TL, il, y[r], c, s)
                    ir, gr = _descend(TR, ir, y[r], c, s)
                    if not (np.isfinite(gl) and np.isfinite(gr)):
                        full = True
                b = min(gl, gr)
                if np.isnan(b):
                    b = np.inf
                if q == q0:
                    il0, ir0 = il, ir
                B[q] = b
                top = max(top, b)
                q += step
        if top + slack <= thr[r]:
            continue
        done[:] = False
        bi, bg = -1, -np.inf
        for q in range(m - 1):
            if not (full or max(B[q], B[q + 1]) + slack > thr[r]):
                continue
            for j in range(q, q + 2):
                if not done[j]:
                    p = phi[r] + offsets[j]
                    c, s = np.cos(p), np.sin(p)
                    dl[j] = _coarse_min(TL, P, y[r], c, s)
                    dr[j] = _coarse_min(TR, P, y[r], c, s)
                    done[j] = True
                    if not (np.isfinite(dl[j]) and np.isfinite(dr[j])):
                        bi = -2
            if bi == -2:
                break
            f0, f1 = dr[q] - dl[q], dr[q + 1] - dl[q + 1]
            if not (f0 > 0 and f1 <= 0):
                continue
            g0, g1 = min(dl[q], dr[q]), min(dl[q + 1], dr[q + 1])
            t = _clip(f0 / (f0 - f1), 0.0, 1.0)
            gc = g0 + t * (g1 - g0)
            if gc > bg:  # np.argmax: the first of equal values (all finite here)
                bi, bg = q, gc
        best[r], gbest[r] = bi, bg
    return best, gbest


@njit(**_OPTS)
def window_curvature(x, inner, c, s, window, total, n):
    """``profile._window_curvature`` per point: the curvature of the least-squares parabola
    through the smooth curve over an arc of ``window`` [mm] around each ``s`` [mm].

    ``x, inner, c``: the profile's pieces (``Profile._pp``: breakpoints, inner breakpoints,
    coefficients ``c3 c2 c1 c0`` of ``y`` then of ``z``); ``n`` points on the window, the curve
    clipped to ``[0, total]``.  The same fit as the numpy function (its docstring gives the
    source), in the point's tangent frame, ``eta = a xi² + b xi + c``,
    ``κ = 2 a / (1 + b²)^1.5``; the normal equations are
    summed and solved (Gaussian elimination, partial pivoting) per point, so the values agree
    with LAPACK's to rounding (about 1e-12 relative) [1/mm].
    """
    out = np.empty(s.size)
    h = window / (n - 1)
    for r in range(s.size):
        s0 = s[r]
        i = _piece(inner, s0)
        tt = s0 - x[i]
        y0 = ((c[i, 0] * tt + c[i, 1]) * tt + c[i, 2]) * tt + c[i, 3]
        z0 = ((c[i, 4] * tt + c[i, 5]) * tt + c[i, 6]) * tt + c[i, 7]
        ty = (3.0 * c[i, 0] * tt + 2.0 * c[i, 1]) * tt + c[i, 2]
        tz = (3.0 * c[i, 4] * tt + 2.0 * c[i, 5]) * tt + c[i, 6]
        norm = np.hypot(ty, tz)
        ty, tz = ty / norm, tz / norm
        A = np.zeros((3, 4))  # the normal equations, augmented
        for k in range(n):
            sk = min(max(s0 + (-0.5 * window + h * k), 0.0), total)
            j = _piece(inner, sk)
            u = sk - x[j]
            dy = ((c[j, 0] * u + c[j, 1]) * u + c[j, 2]) * u + c[j, 3] - y0
            dz = ((c[j, 4] * u + c[j, 5]) * u + c[j, 6]) * u + c[j, 7] - z0
            xi = dy * ty + dz * tz
            eta = -dy * tz + dz * ty
            row = (xi * xi, xi, 1.0)
            for p in range(3):
                for q in range(3):
                    A[p, q] += row[p] * row[q]
                A[p, 3] += row[p] * eta
        for p in range(3):  # elimination with partial pivoting
            m = p
            for q in range(p + 1, 3):
                if abs(A[q, p]) > abs(A[m, p]):
                    m = q
            if m != p:
                for q in range(4):
                    A[p, q], A[m, q] = A[m, q], A[p, q]
            for q in range(p + 1, 3):
                f = A[q, p] / A[p, p]
                for w in range(p, 4):
                    A[q, w] -= f * A[p, w]
        sol = np.zeros(3)
        for p in range(2, -1, -1):
            v = A[p, 3]
            for q in range(p + 1, 3):
                v -= A[p, q] * sol[q]
            sol[p] = v / A[p, p]
        a, b = sol[0], sol[1]
        out[r] = 2.0 * a / (1.0 + b * b) ** 1.5
    return out


@njit(**_OPTS)
def band_scan(T, sw, delta, y, c, s, m, step, near_gap, separation):
    """``contact._band_scan`` per row: the near-contact band on ``2 m + 1`` wheel points every
    ``step`` [mm] of arc length around each contact point ``sw``.

    Returns the band's lateral extent [mm], whether it holds another local minimum of the gap
    at least ``separation`` [mm] from the contact point, and whether the run of points within
    ``near_gap`` [mm] of the contact's gap reaches the end of the window (the same steps as the
    numpy function, on the same gaps).
    """
    sw_tab, u_tab, zw_tab = T[11], T[12], T[13]
    n, w = sw.size, 2 * m + 1
    band = np.empty(n)
    wavy = np.zeros(n, dtype=np.bool_)
    edge = np.zeros(n, dtype=np.bool_)
    g = np.empty(w)
    u = np.empty(w)
    for r in range(n):
        j = -1
        for k in range(w):
            a = _clip(sw[r] + step * (k - m), sw_tab[0], sw_tab[-1])
            j = _find(a, sw_tab) if k == 0 else _walk(a, sw_tab, j)  # a rises with k
            u[k] = _at(j, a, sw_tab, u_tab)
            g[k] = _gap(T, u[k], _at(j, a, sw_tab, zw_tab), y[r], c[r], s[r]) - delta[r]
        # the unbroken run of near points through the centre (the centre counts as near)
        left = 0
        for k in range(m - 1, -1, -1):
            if not (g[k] <= near_gap):
                left = k + 1
                break
        right = w - 1
        for k in range(m + 1, w):
            if not (g[k] <= near_gap):
                right = k - 1
                break
        band[r] = abs(u[right] - u[left])
        for k in range(max(left, 1), min(right, w - 2) + 1):
            if g[k] < g[k - 1] and g[k] <= g[k + 1] and abs(k - m) * step >= separation:
                wavy[r] = True
                break
        edge[r] = left == 0 or right == w - 1
    return band, wavy, edge
