"""Benchmark of ``wrprofile analyse`` (issue 10): where the time of the main job goes.

Run:  .venv/bin/python benchmarks/bench_analyse.py [--repeat 3]

Medians of several runs, thread CPU (``time.thread_time``) beside wall time, for the default
pair (S1002 on 60E1 at 1:40, 201 shifts): the contact table (the baseline), the analysis on it
(conicity by all methods, curving, Hertz), the eight figures (PNG + SVG each) and the whole
report folder; ratios against the contact table measured in the same process.
"""

from __future__ import annotations

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
from pathlib import Path  # noqa: E402

import matplotlib  # noqa: E402

matplotlib.use("Agg")

sys.path.insert(0, str(Path(__file__).resolve().parent))
from _timing import timed  # noqa: E402


def measure(fn, repeat: int):
    """Median wall and thread CPU time [s] of ``fn()`` (:func:`_timing.timed`, after one warm-up)."""
    cpu_ms, wall_ms = timed(fn, repeat)
    return wall_ms / 1e3, cpu_ms / 1e3


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--repeat", type=int, default=3)
    n = ap.parse_args().repeat

    from wrprofile import contact as _contact
    from wrprofile import plotting
    from wrprofile.analysis import analyse_pair
    from wrprofile.assembly import Setup
    from wrprofile.cli import main as cli
    from wrprofile.contact import contact_table
    from wrprofile.report import save_figure_pair

    setup = Setup.default()

    def table():
        _contact._TABLE_CACHE.clear()
        return contact_table(setup)

    t = contact_table(setup)
    a = analyse_pair(t)
    tmp = Path(tempfile.mkdtemp())

    def figures():
        for k, fig in enumerate((plotting.migration_figure(t), plotting.migration_figure(t, side="left"),
                                 plotting.delta_r_figure(t), plotting.contact_angle_figure(t),
                                 plotting.rolling_radii_figure(t), plotting.contact_position_figure(t),
                                 plotting.conicity_methods_figure(a.conicity, a.methods),
                                 plotting.hertz_figure(a.hertz))):
            save_figure_pair(fig, tmp, f"f{k}")

    def whole():
        _contact._TABLE_CACHE.clear()
        assert cli(["analyse", "--quiet", "-o", str(tmp / "r")]) == 0

    rows = [("contact table (baseline)", measure(table, n)), ("analyse_pair on it", measure(lambda: analyse_pair(t), n)),
            ("8 figures, PNG + SVG", measure(figures, n)), ("wrprofile analyse (whole folder)", measure(whole, n))]
    base = rows[0][1][1]
    print(f"{'step':34s} {'wall [s]':>9} {'thread CPU [s]':>15} {'CPU / table':>12}")
    for name, (w, c) in rows:
        print(f"{name:34s} {w:9.2f} {c:15.2f} {c / base:12.1f}")


if __name__ == "__main__":
    main()
