"""Benchmark of the rigid contact search at the working point (issue 9).

Run:  PYTHONPATH=. python benchmarks/bench_contact.py [--repeat 9] [--pairs S1002/60E1,...]

One core (the BLAS thread count is pinned to 1 before numpy is imported).  Reports, as
medians of ``--repeat`` runs, thread CPU time (``time.thread_time``) and wall time per
``contact_table`` call with roll and jump refinement:

* on S1002/60E1 at 1:40, on the Manchester pair (MBench S1002 on MBench UIC60, 1:40 in
  the data) and on CONTACT's measured ``Car7216_0001r.whl`` on 60E1 (the last two read in
  place from ``../shared/data/contact``);
* at 141 shifts (-7 ... 7 mm) and 201 shifts (-10 ... 10 mm, 0.1 mm);
* warm (the per-profile lookup tables cached by an earlier call) and cold (the cache
  cleared before each call, so the tables are built inside it);
* with both contact engines: numba (compiled kernels, ``wrprofile[fast]``; compiled once
  and cached on disk before the timings start) and numpy, and their ratio;
* beside the previous implementation (commit 3ca673d, kept as ``benchmarks/_contact_v0.py``)
  measured alternately in the same process, with the ratio;
* with ``--baseline REV``, also beside ``wrprofile/contact.py`` as it was at the git revision
  ``REV`` (loaded from ``git show`` as a second module, with that revision's compiled kernels
  where it has them, the rest of the package current), on the first engine, for the ratio
  against an earlier state of this engine in the same run.

Then the CLI as a process: ``wrprofile --version`` and ``wrprofile contact -o out.csv``
(201 shifts) against the floor ``python -c "import numpy, scipy.interpolate"``, medians
of wall time.
"""

from __future__ import annotations

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))

import _contact_v0 as v0  # noqa: E402

from wrprofile import contact as new  # noqa: E402
from wrprofile.assembly import Setup  # noqa: E402
from wrprofile.io import read_profile  # noqa: E402
from wrprofile.standards import standard_profile  # noqa: E402

DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "contact"


def pairs() -> dict:
    out = {"S1002/60E1 1:40": Setup.default()}
    if DATA.is_dir():
        w, r = read_profile(DATA / "MBench_S1002_v3.prw"), read_profile(DATA / "MBench_UIC60_v3.prr")
        out["Manchester (MBench)"] = Setup.from_profiles(w, r, inclination="inclined", gauge=1435.0,
                                                         flange_back=1360.0)
        out["Car7216 on 60E1"] = Setup.from_profiles(read_profile(DATA / "Car7216_0001r.whl"),
                                                     standard_profile("60E1"))
    return out


def measure(fns: dict, repeat: int) -> dict:
    """Medians of thread CPU and wall time [s] per function, the functions run alternately."""
    cpu = {k: [] for k in fns}
    wall = {k: [] for k in fns}
    for k, fn in fns.items():  # warm-up: imports, spline fits, caches
        fn()
    for _ in range(repeat):
        for k, fn in fns.items():
            t0, w0 = time.thread_time(), time.perf_counter()
            fn()
            cpu[k].append(time.thread_time() - t0)
            wall[k].append(time.perf_counter() - w0)
    return {k: (statistics.median(cpu[k]), statistics.median(wall[k])) for k in fns}


def call(module, setup, y, cold: bool, **kw):
    def run():
        if cold:
            module._TABLE_CACHE.clear()
        module.contact_table(setup, y, **kw)
    return run


def baseline_module(rev: str):
    """``wrprofile/contact.py`` at git revision ``rev`` as a module of its own, with that
    revision's compiled kernels (``wrprofile/_kernels.py``) where it has them.

    The files are written to a directory kept between runs (``$TMPDIR/wrprofile-bench-REV``),
    so numba compiles the revision's kernels once and then loads them from its cache.
    """
    import importlib.util

    root = Path(__file__).resolve().parents[1]
    tmp = Path(tempfile.gettempdir()) / f"wrprofile-bench-{rev}"
    tmp.mkdir(exist_ok=True)

    def load(path_in_repo: str, name: str, patch=lambda text: text):
        done = subprocess.run(["git", "-C", str(root), "show", f"{rev}:{path_in_repo}"], capture_output=True,
                              text=True)
        if done.returncode != 0:
            return None
        path = tmp / f"{name}.py"
        text = patch(done.stdout)
        if not path.exists() or path.read_text() != text:
            path.write_text(text)
        spec = importlib.util.spec_from_file_location(name, path)
        mod = importlib.util.module_from_spec(spec)
        sys.modules[spec.name] = mod  # dataclasses look their module up
        spec.loader.exec_module(mod)
        return mod

    name = f"_kernels_{rev}"
    if new._engine.resolve("auto") != "numba" or load("wrprofile/_kernels.py", name) is None:
        return load("wrprofile/contact.py", f"_contact_{rev}")

    def own_kernels(text):  # the revision's contact code on the revision's kernels, or no baseline at all
        if "from wrprofile import _kernels" not in text:
            raise SystemExit(f"--baseline {rev}: its contact.py does not import wrprofile._kernels as this script "
                             "expects; cannot pair it with its own kernels")
        return text.replace("from wrprofile import _kernels", f"import {name} as _kernels")

    return load("wrprofile/contact.py", f"_contact_{rev}", own_kernels)


def process_times(repeat: int) -> dict:
    py = sys.executable
    env = dict(os.environ)
    env["PYTHONPATH"] = str(Path(__file__).resolve().parents[1]) + os.pathsep + env.get("PYTHONPATH", "")
    with tempfile.TemporaryDirectory() as tmp:
        out = str(Path(tmp) / "out.csv")
        cmds = {
            "floor: python -c 'import numpy, scipy.interpolate'": [py, "-c", "import numpy, scipy.interpolate"],
            "wrprofile --version": [py, "-m", "wrprofile", "--version"],
            "wrprofile --help": [py, "-m", "wrprofile", "--help"],
            "wrprofile contact -o out.csv (201 shifts)": [py, "-m", "wrprofile", "contact", "-o", out],
        }
        if new._engine.have_numba():
            cmds["  ... --contact-engine numba"] = [py, "-m", "wrprofile", "contact", "--contact-engine", "numba",
                                                   "-o", out]
        times = {k: [] for k in cmds}
        for _ in range(repeat):
            for k, c in cmds.items():
                t0 = time.perf_counter()
                subprocess.run(c, check=True, env=env, stdout=subprocess.DEVNULL)
                times[k].append(time.perf_counter() - t0)
    return {k: statistics.median(v) for k, v in times.items()}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=9, help="runs per figure (median), default 9")
    ap.add_argument("--no-cli", action="store_true", help="skip the process timings")
    ap.add_argument("--baseline", metavar="REV", help="also time wrprofile/contact.py of this git revision")
    args = ap.parse_args(argv)
    r = args.repeat
    base = baseline_module(args.baseline) if args.baseline else None
    bname = args.baseline[:7] if args.baseline else ""
    grids = {141: np.round(np.arange(-70, 71) * 0.1, 10), 201: new.DEFAULT_SHIFTS}
    engines = ["numba", "numpy"] if new._engine.have_numba() else ["numpy"]
    print(f"contact_table with roll and jump refinement; medians of {r} alternating runs, one core; "
          "thread CPU / wall [ms]; engines numba (compiled, wrprofile[fast]) and numpy; v0 = commit 3ca673d")
    head = "".join(f" {e + ' CPU':>9s} {e + ' wall':>9s}" for e in engines)
    extra = f" {bname + ' CPU':>12s} {bname + '/' + engines[0]:>12s}" if base else ""
    ratio = f" {'numpy/numba':>11s}" if len(engines) > 1 else ""
    print(f"{'pair':22s} {'shifts':>6s} {'':5s}" + head + f" {'v0 CPU':>8s}" + ratio
          + f" {'v0/' + engines[0]:>9s}" + extra)
    for name, setup in pairs().items():
        for n, y in grids.items():
            for cold in (False, True):
                fns = {e: call(new, setup, y, cold, engine=e) for e in engines}
                fns["v0"] = call(v0, setup, y, cold)
                if base:
                    fns["base"] = call(base, setup, y, cold, engine=engines[0])
                res = measure(fns, r)
                best = res[engines[0]][0]
                line = f"{name:22s} {n:6d} {'cold' if cold else 'warm':5s}"
                line += "".join(f" {res[e][0] * 1e3:9.1f} {res[e][1] * 1e3:9.1f}" for e in engines)
                line += f" {res['v0'][0] * 1e3:8.1f}"
                if len(engines) > 1:
                    line += f" {res['numpy'][0] / best:11.2f}"
                line += f" {res['v0'][0] / best:9.2f}"
                if base:
                    line += f" {res['base'][0] * 1e3:12.1f} {res['base'][0] / best:12.2f}"
                print(line, flush=True)
    if not args.no_cli:
        print(f"CLI processes, wall [s], medians of {r} alternating runs:")
        pt = process_times(r)
        floor = next(iter(pt.values()))
        for k, v in pt.items():
            print(f"  {k:52s} {v:6.3f} s  ({v - floor:+.3f} s above the floor)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
