"""Benchmark of the rigid contact search (issue 3).

Run:  .venv/bin/python benchmarks/bench_contact.py [--repeat 7]

Reports medians of several runs (one core: the numpy/BLAS thread count is pinned to 1
before numpy is imported) for

* S1002 on 60E1 at 1:40 with roll, 2,001 shifts (-10 ... 10 mm in 0.01 mm steps), with
  and without jump refinement, and without roll;
* the same case against a baseline in the same process: a brute-force no-roll search that
  evaluates the gap at every 0.01 mm wheel point for every shift (the textbook method);
* scaling with the number of shifts (201 ... 8,001) and with the number of profile points
  (profiles resampled at 2x and 4x the point density);
* peak memory (tracemalloc) of one 2,001-shift run.
"""

from __future__ import annotations

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402
import tracemalloc  # noqa: E402

import numpy as np  # noqa: E402

from wrprofile.assembly import Setup  # noqa: E402
from wrprofile import contact as _contact  # noqa: E402
from wrprofile.contact import _prepare_side, contact_table  # noqa: E402
from wrprofile.standards import standard_profile  # noqa: E402


def median_time(fn, repeat: int) -> float:
    fn()  # warm-up (imports, caches of the profile splines)
    ts = []
    for _ in range(repeat):
        t0 = time.perf_counter()
        fn()
        ts.append(time.perf_counter() - t0)
    return statistics.median(ts)


def brute_force_no_roll(setup: Setup, y: np.ndarray) -> np.ndarray:
    """Baseline: gap at every 0.01 mm wheel point for every shift, no roll, no refinement."""
    out = []
    for side in ("left", "right"):
        sd = _prepare_side(setup, side)
        u, zw = sd.u_tab, sd.zw_tab
        yt = y[:, None] + sd.sign * (sd.e + u)[None, :]
        zr = np.interp(sd.sign * yt, sd.yr_tab, sd.zr_tab, left=np.inf, right=np.inf)
        g = zr - (sd.r0 + zw)[None, :]
        k = np.argmin(g, axis=1)
        out.append(sd.r0 + zw[k])
    return out[1] - out[0]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args(argv)
    setup = Setup.default()
    y = np.round(np.arange(-1000, 1001) * 0.01, 10)
    r = args.repeat

    t_roll = median_time(lambda: contact_table(setup, y), r)

    def cold():  # without the lookup tables of the profiles cached from an earlier call
        _contact._TABLE_CACHE.clear()
        contact_table(setup, y)

    t_cold = median_time(cold, r)
    t_roll_nj = median_time(lambda: contact_table(setup, y, refine_jumps=False), r)
    t_noroll = median_time(lambda: contact_table(setup, y, roll=False), r)
    t_brute = median_time(lambda: brute_force_no_roll(setup, y), r)
    print("S1002 on 60E1 at 1:40, 2,001 shifts (-10..10 mm, 0.01 mm), median of", r, "runs, one core")
    print(f"  with roll, jumps refined      {t_roll * 1e3:8.1f} ms  ({t_roll / y.size * 1e3:.4f} ms per shift)")
    print(f"  same, tables not cached (cold) {t_cold * 1e3:8.1f} ms")
    print(f"  with roll, no jump refinement {t_roll_nj * 1e3:8.1f} ms")
    print(f"  no roll, jumps refined        {t_noroll * 1e3:8.1f} ms")
    print(f"  baseline brute force, no roll {t_brute * 1e3:8.1f} ms  (ratio with-roll / baseline = {t_roll / t_brute:.2f})")

    print("scaling with the number of shifts (with roll, jumps refined):")
    for n in (201, 1001, 2001, 4001, 8001):
        yy = np.linspace(-10, 10, n)
        t = median_time(lambda: contact_table(setup, yy), max(3, r // 2))
        print(f"  {n:5d} shifts  {t * 1e3:8.1f} ms   {t / n * 1e6:7.1f} us per shift")

    print("scaling with the number of profile points (2,001 shifts, with roll):")
    w, rl = standard_profile("S1002"), standard_profile("60E1")
    base = None
    for factor in (1, 2, 4):
        if factor == 1:
            s = setup
        else:
            sw = float(np.median(np.diff(w.arc_length))) / factor
            sr = float(np.median(np.diff(rl.arc_length))) / factor
            s = Setup.from_profiles(w.resample(sw), rl.resample(sr))
        t = median_time(lambda: contact_table(s, y), max(3, r // 2))
        base = base or t
        print(f"  {s.wheel_right.n_points:6d} wheel / {s.rail_right.n_points:6d} rail points  {t * 1e3:8.1f} ms  "
              f"(x{t / base:.2f})")

    tracemalloc.start()
    contact_table(setup, y)
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    print(f"peak memory of one 2,001-shift run (tracemalloc): {peak / 2**20:.1f} MiB")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
