"""Benchmark of the cant estimate of measured rails (issue 8, ``wrprofile.measures.estimate_rail_cant``).

Run:  .venv/bin/python benchmarks/bench_cant.py [--repeat 7]

Reports the median of ``--repeat`` runs, thread CPU time (``time.thread_time``) beside wall
time (one core: the numpy/BLAS thread count is pinned to 1 before numpy is imported), of

* **new**: the six nominal heads fitted in one batched Gauss-Newton iteration
  (``wrprofile.measures._Heads``), what :func:`~wrprofile.measures.estimate_rail_cant` does;
* **old** (baseline, in the same process): the former implementation, one Gauss-Newton fit per
  head and trimming round with the feet searched afresh in every iteration, converged to
  1e-11, kept here verbatim for the comparison only;

on the measured rails of ``../shared/data/contact`` (the estimate is not cached between runs:
the private function is timed).  Both must give the same head and cant (printed).
"""

from __future__ import annotations

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _timing import timed  # noqa: E402

from wrprofile import measures as M  # noqa: E402

DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "contact"
FILES = ("avg_HR.BAN", "MBench_UIC60_v3.prr", "MBench_UIC60_v3.ban", "uic60_true.prr")


def old_fit(proj, py, pz, mode, label):
    """Gauss-Newton fit of the motion ``X -> R(theta) X + t`` of ``b`` to the points of ``a``.

    The distance of ``P`` to the moved ``b`` equals the distance of ``R(theta)^-1 (P - t)``
    to ``b``.  A further small motion ``dX = dt + dtheta (X_z, -X_y)`` of the moved curve
    changes it by ``-n_m . dX`` (``n_m`` the moved normal), which gives the Jacobian.
    Points whose foot is an end of ``b`` are left out.
    """
    t = np.zeros(2)
    theta = 0.0
    for _ in range(M._FIT_MAXITER):
        qy, qz = M._rot(-theta, py - t[0], pz - t[1])
        s, cy, cz, ny, nz, d = proj(qy, qz)  # the feet searched afresh every iteration
        inner = (s > 0.0) & (s < proj.sc.length)
        if inner.sum() < 3:
            raise M.ProfileError(f"{label}: the best fit moved the profiles apart (no overlapping points left)")
        nmy, nmz = M._rot(theta, ny, nz)
        cmy, cmz = M._rot(theta, cy, cz)
        cmy, cmz = cmy + t[0], cmz + t[1]
        cols = [nmy, nmz] + ([nmy * cmz - nmz * cmy] if mode == "rigid" else [])
        J = np.column_stack(cols)[inner]
        delta, _, rank, _ = np.linalg.lstsq(J, d[inner], rcond=None)
        if rank < J.shape[1]:
            raise M.ProfileError(f"{label}: the profiles have too little shape in the overlap for a {mode} fit")
        dth = float(delta[2]) if mode == "rigid" else 0.0
        ty, tz = M._rot(dth, t[0], t[1])
        t = np.array([ty + delta[0], tz + delta[1]])
        theta += dth
        if np.max(np.abs(delta)) < 1e-11:
            break
    else:
        raise M.ProfileError(f"{label}: the {mode} fit did not converge in {M._FIT_MAXITER} iterations")
    qy, qz = M._rot(-theta, py - t[0], pz - t[1])
    d = proj(qy, qz)[5]
    return (float(t[0]), float(t[1])), theta, d


def old_estimate(profile, references=M.CANT_REFERENCES, depth=M.CANT_FIT_DEPTH):
    """The former loop: one rigid fit per head and round (returns head, cant [rad], rms [mm])."""
    _, z_top = M.highest_point(profile)
    total = profile.arc_length[-1]
    s = np.linspace(0.0, total, max(int(total / 0.4) + 1, 50))
    py, pz = profile.curve(s)
    keep = pz - z_top <= depth
    py, pz = py[keep], pz[keep]
    best = None
    for name in references:
        proj = M._standard_projector(name)
        use = np.ones(py.size, dtype=bool)
        try:
            for rnd in range(2):
                tr, theta, d = old_fit(proj, py[use], pz[use], "rigid", name)
                if rnd == 1:
                    break
                qy, qz = M._rot(-theta, py - tr[0], pz - tr[1])
                dall = proj(qy, qz)[5]
                scale = max(1.4826 * float(np.median(np.abs(dall[use]))), 0.02 / 3.0)
                use = np.abs(dall) <= 3.0 * scale
        except M.ProfileError:
            continue
        rms = float(np.sqrt(np.mean(d**2)))
        if best is None or rms < best[2]:
            best = (name, float(theta), rms)
    return best


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=7)
    args = ap.parse_args(argv)
    if not DATA.is_dir():
        print(f"no data folder {DATA}")
        return 0
    from wrprofile.io import read_profile

    print(f"{'rail':<22} {'new cpu':>8} {'new wall':>9} {'old cpu':>8} {'old wall':>9} {'ratio':>6}  head, cant new | old")
    for name in FILES:
        r = read_profile(DATA / name)
        new = M._estimate_rail_cant(r, M.CANT_REFERENCES, M.CANT_FIT_DEPTH)
        old = old_estimate(r)
        nc, nw = timed(lambda: M._estimate_rail_cant(r, M.CANT_REFERENCES, M.CANT_FIT_DEPTH), args.repeat)
        oc, ow = timed(lambda: old_estimate(r), args.repeat)
        print(f"{name:<22} {nc:7.1f}ms {nw:8.1f}ms {oc:7.1f}ms {ow:8.1f}ms {oc / nc:5.1f}x  "
              f"{new.reference} {new.degrees:+.4f}° | {old[0]} {np.degrees(old[1]):+.4f}°")
    return 0


if __name__ == "__main__":
    sys.exit(main())
