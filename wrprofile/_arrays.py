"""Read-only array copies for the frozen value and result objects."""

from __future__ import annotations

import numpy as np

__all__ = ["readonly"]


def readonly(a, dtype=float) -> np.ndarray:
    """A write-protected copy of ``a`` (``dtype=None`` keeps the input's type)."""
    arr = np.array(a, dtype=dtype, copy=True)
    arr.setflags(write=False)
    return arr
