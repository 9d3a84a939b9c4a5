"""Δr(y) as a function with explicit discontinuities.

The rolling-radius difference of a wheel/rail pair is piecewise smooth with jumps where
the contact point jumps (``docs/contact.md``).  Smearing a jump over a
grid cell changes the equivalent conicity of several EN 15302 benchmark cases, so the
jumps are kept explicit:

* between grid points that contain no jump, Δr is linear;
* in a grid cell ``[y_i, y_{i+1}]`` that contains a jump at ``y_j``, Δr is linear from
  ``(y_i, Δr_i)`` to ``(y_j, Δr_j^-)``, steps to ``Δr_j^+`` and is linear on to
  ``(y_{i+1}, Δr_{i+1})``; several jumps in one cell are joined the same way (linear
  from ``Δr^+`` of one jump to ``Δr^-`` of the next).

With this definition ``S(y) = ∫ Δr dy`` is piecewise quadratic and exact, which the
reference method of EN 15302 uses (EN 15302:2008 Annex B; ``docs/conicity.md``).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from wrprofile.errors import ConicityError
from wrprofile._display import Display

__all__ = ["DeltaRFunction"]


def _frozen(a) -> np.ndarray:
    arr = np.array(a, dtype=float, copy=True).ravel()
    arr.setflags(write=False)
    return arr


@dataclass(frozen=True, eq=False)
class DeltaRFunction(Display):
    """Piecewise-linear Δr(y) with explicit jumps.

    Parameters
    ----------
    y : array_like
        Lateral shifts of the wheelset, strictly increasing [mm].
    delta_r : array_like
        Rolling-radius difference ``r_right - r_left`` at ``y`` [mm].
    jump_y : array_like, optional
        Positions of the jumps [mm], each strictly inside a grid cell (not on a grid
        point), all distinct.
    jump_before, jump_after : array_like, optional
        Δr just below and just above each jump [mm].
    source : str
        Where the function came from (a contact table, a file).
    conformal : array_like of bool, optional
        Per shift: the contact is near-conformal there (``ContactTable.conformal_*``),
        so Δr depends on µm-level shape detail; empty when unknown.

    Raises
    ------
    ConicityError
        Non-finite values, fewer than 3 points, ``y`` not strictly increasing, or
        jumps on grid points, outside the table or repeated.
    """

    __repr__ = Display.__repr__  # short, whatever the array sizes (wrprofile._display)

    y: np.ndarray
    delta_r: np.ndarray
    jump_y: np.ndarray = ()
    jump_before: np.ndarray = ()
    jump_after: np.ndarray = ()
    source: str = ""
    conformal: np.ndarray = ()

    def __post_init__(self):
        for name in ("y", "delta_r", "jump_y", "jump_before", "jump_after"):
            object.__setattr__(self, name, _frozen(getattr(self, name)))
        conf = np.array(self.conformal, dtype=bool, copy=True).ravel()
        conf.setflags(write=False)
        object.__setattr__(self, "conformal", conf)
        if conf.size not in (0, self.y.size):
            raise ConicityError(f"Δr table ({self.source}): conformal has {conf.size} flags for {self.y.size} shifts")
        y, d = self.y, self.delta_r
        where = f" ({self.source})" if self.source else ""
        if y.shape != d.shape:
            raise ConicityError(f"Δr table{where}: y has {y.size} values but delta_r has {d.size}")
        if y.size < 3:
            raise ConicityError(f"Δr table{where}: {y.size} point(s); at least 3 are needed")
        bad = ~(np.isfinite(y) & np.isfinite(d))
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise ConicityError(
                f"Δr table{where}: row {i} is not finite (y={y[i]}, delta_r={d[i]}); remove NaN rows"
            )
        dy = np.diff(y)
        if np.any(dy <= 0):
            i = int(np.flatnonzero(dy <= 0)[0])
            raise ConicityError(
                f"Δr table{where}: y is not strictly increasing at row {i + 1} (y={y[i]} then {y[i + 1]}); "
                "sort the table and remove repeated y values"
            )
        n = self.jump_y.size
        if not (self.jump_before.size == n and self.jump_after.size == n):
            raise ConicityError(f"Δr table{where}: jump_y, jump_before and jump_after differ in length")
        if n:
            if not (np.all(np.isfinite(self.jump_y)) and np.all(np.isfinite(self.jump_before)) and np.all(np.isfinite(self.jump_after))):
                raise ConicityError(f"Δr table{where}: non-finite jump data")
            cell = np.searchsorted(y, self.jump_y) - 1
            cc = np.clip(cell, 0, y.size - 2)
            inside = (cell >= 0) & (cell < y.size - 1) & (self.jump_y > y[cc]) & (self.jump_y < y[cc + 1])
            if not inside.all():
                j = int(np.flatnonzero(~inside)[0])
                raise ConicityError(
                    f"Δr table{where}: jump at y={self.jump_y[j]} is not strictly inside the table range"
                )
            order = np.argsort(self.jump_y)
            if np.any(np.diff(self.jump_y[order]) <= 0):
                raise ConicityError(f"Δr table{where}: two jumps at the same position")
            for name in ("jump_y", "jump_before", "jump_after"):
                object.__setattr__(self, name, _frozen(getattr(self, name)[order]))

    @property
    def y_range(self) -> tuple[float, float]:
        """``(y_min, y_max)`` of the table [mm]."""
        return float(self.y[0]), float(self.y[-1])

    def breakpoints(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Vertices of the piecewise-linear function.

        Returns
        -------
        x : ndarray
            Abscissae, non-decreasing; a jump appears twice [mm].
        left, right : ndarray
            Δr at ``x`` approached from the left and from the right [mm]; they differ
            only at jumps.  Between ``x[k]`` and ``x[k+1]`` Δr is linear from
            ``right[k]`` to ``left[k+1]``.
        """
        x = np.concatenate((self.y, self.jump_y))
        left = np.concatenate((self.delta_r, self.jump_before))
        right = np.concatenate((self.delta_r, self.jump_after))
        order = np.argsort(x, kind="stable")
        return x[order], left[order], right[order]

    def __call__(self, y) -> np.ndarray:
        """Δr at ``y`` [mm]; at a jump the value from the right.  NaN outside the table."""
        y = np.asarray(y, dtype=float)
        x, left, right = self.breakpoints()
        k = np.searchsorted(x, y, side="right") - 1
        inside = (y >= x[0]) & (y <= x[-1])
        k = np.clip(k, 0, x.size - 2)
        x0, x1 = x[k], x[k + 1]
        v0, v1 = right[k], left[k + 1]
        with np.errstate(invalid="ignore", divide="ignore"):
            t = np.where(x1 > x0, (y - x0) / (x1 - x0), 0.0)
        out = v0 + t * (v1 - v0)
        out = np.where(y == x[-1], left[-1], out)
        return np.where(inside, out, np.nan)

    def integral(self, y) -> np.ndarray:
        """``S(y) = ∫_{y_0}^{y} Δr dy'`` [mm²], exact for the piecewise-linear function."""
        y = np.asarray(y, dtype=float)
        x, left, right = self.breakpoints()
        seg = 0.5 * (right[:-1] + left[1:]) * np.diff(x)
        cum = np.concatenate(([0.0], np.cumsum(seg)))
        k = np.clip(np.searchsorted(x, y, side="right") - 1, 0, x.size - 2)
        x0, x1 = x[k], x[k + 1]
        v0, v1 = right[k], left[k + 1]
        h = y - x0
        with np.errstate(invalid="ignore", divide="ignore"):
            slope = np.where(x1 > x0, (v1 - v0) / (x1 - x0), 0.0)
        out = cum[k] + v0 * h + 0.5 * slope * h * h
        inside = (y >= x[0]) & (y <= x[-1])
        return np.where(inside, out, np.nan)

    def shifted(self, offset: float) -> "DeltaRFunction":
        """Δr + ``offset`` [mm] (e.g. unequal wheel radii)."""
        return DeltaRFunction(
            self.y, self.delta_r + offset, self.jump_y, self.jump_before + offset, self.jump_after + offset,
            source=f"{self.source} + {offset:g} mm" if self.source else f"+ {offset:g} mm",
        )
