"""Benchmark of the automatic smoothing of measured profiles (issue 8).

Run:  .venv/bin/python benchmarks/bench_smoothing.py [--repeat 15]

Target: smoothing an 800-point measured wheel (noise estimate + fit) in <= 10 ms median.
Reports the median of ``--repeat`` runs, thread CPU time (``time.thread_time``) beside wall
time (one core: the numpy/BLAS thread count is pinned to 1 before numpy is imported), of

* **new**: :func:`wrprofile.profile.normal_noise_level` and
  :func:`wrprofile.profile.noise_level_fit` (knots at every point, least third-derivative
  jumps, normal residual ``τ σ̂`` by Newton's method on the multiplier, 4-6 banded Cholesky
  solves) — what :class:`~wrprofile.profile.Profile` does for a measured profile;
* **fitpack**: the noise estimate and the FITPACK knot search with the same condition
  (``scipy.interpolate.splprep`` with ``s = m (τ σ̂)²``), the previous implementation;
* **old** (baseline, in the same process): the discrepancy search this replaced — per
  coordinate, the noise of :func:`wrprofile.profile.noise_level` and Brent's method on
  ``log10 lam`` of ``scipy.interpolate.make_smoothing_spline`` until the rms residual equals
  it (kept here verbatim for the comparison only);

on S1002 sampled at 800 points with 0.01 mm noise in both coordinates (seed 0) and on the
measured wheels of ``../shared/data/contact`` when that folder is there.  The ratios are
fitpack / new and old / new.  Exit status 1 when the 800-point wheel misses the target.
"""

from __future__ import annotations

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse  # noqa: E402
import math  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _timing import timed  # noqa: E402
from scipy.interpolate import make_smoothing_spline  # noqa: E402
from scipy.optimize import brentq  # noqa: E402

from wrprofile.profile import DISCREPANCY_TAU, noise_level, noise_level_fit, normal_noise_level  # noqa: E402

TARGET_MS = 10.0
DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "contact"


def new_fit(s, y, z):
    return noise_level_fit(s, y, z, normal_noise_level(s, y, z))


def fitpack_fit(s, y, z):
    from scipy.interpolate import splprep

    sigma = normal_noise_level(s, y, z)
    return splprep([y, z], u=s, k=3, s=s.size * (DISCREPANCY_TAU * sigma) ** 2, nest=s.size + 4, quiet=1)


def _old_discrepancy(s, x):
    sigma = noise_level(s, x)
    if sigma < 1e-9:
        return make_smoothing_spline(s, x, lam=0.0)

    def excess(loglam):
        f = make_smoothing_spline(s, x, lam=10.0**loglam)
        return math.log(float(np.sqrt(np.mean((f(s) - x) ** 2))) + 1e-300) - math.log(sigma)

    lo, hi = -12.0, 8.0
    if excess(lo) >= 0:
        loglam = lo
    elif excess(hi) <= 0:
        loglam = hi
    else:
        loglam = brentq(excess, lo, hi, xtol=0.02)
    return make_smoothing_spline(s, x, lam=10.0**loglam)


def old_fit(s, y, z):
    return _old_discrepancy(s, y), _old_discrepancy(s, z)


def cases():
    from wrprofile.standards import standard_profile

    p = standard_profile("S1002")
    s = np.linspace(0.0, p.arc_length[-1], 800)
    y, z = p.curve(s)
    rng = np.random.default_rng(0)
    yield "S1002, 800 points, 0.01 mm noise", y + rng.normal(0, 0.01, 800), z + rng.normal(0, 0.01, 800)
    if DATA.is_dir():
        from wrprofile.io import read_profile

        for name in ("avg_wheel.whl", "Car7216_0001r.whl", "left-wheel-v1-pre-dry.whl"):
            w = read_profile(DATA / name)
            yield f"{name}, {w.n_points} points", w.y, w.z


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=15)
    ap.add_argument("--old-repeat", type=int, default=3, help="runs of the (slow) old search")
    args = ap.parse_args(argv)
    ok = True
    print(f"{'case':<42} {'new cpu':>8} {'new wall':>9} {'fitpack cpu':>11} {'ratio':>6} {'old cpu':>9} "
          f"{'old wall':>9} {'ratio':>6}")
    for k, (label, y, z) in enumerate(cases()):
        s = np.concatenate(([0.0], np.cumsum(np.hypot(np.diff(y), np.diff(z)))))
        nc, nw = timed(lambda: new_fit(s, y, z), args.repeat)
        fc, _ = timed(lambda: fitpack_fit(s, y, z), args.repeat)
        oc, ow = timed(lambda: old_fit(s, y, z), args.old_repeat)
        print(f"{label:<42} {nc:7.2f}ms {nw:8.2f}ms {fc:10.2f}ms {fc / nc:5.1f}x {oc:8.1f}ms {ow:8.1f}ms "
              f"{oc / nc:5.0f}x")
        if k == 0:
            ok = nc <= TARGET_MS
    print(f"target: the 800-point wheel in <= {TARGET_MS:g} ms thread CPU median: {'PASS' if ok else 'FAIL'}")
    return 0 if ok else 1


if __name__ == "__main__":
    sys.exit(main())
