"""Benchmark of the command line as a process: start-up and one contact run (issue 9).

Run:  PYTHONPATH=. python benchmarks/bench_startup.py [--repeat 9] [--source]

Each command runs as a fresh process, the commands alternating, ``--repeat`` rounds
(default 9, after one warm-up round); the figures are medians of the wall time
(``time.perf_counter`` around the process) and of the process CPU time (user + system
of the child, ``os.times``):

* ``python -c pass``: the interpreter alone;
* the floor ``python -c "import numpy, scipy.interpolate"``: what any command that fits a
  spline has to load;
* ``wrprofile --version`` and ``wrprofile --help`` (no numeric library may be imported);
* ``wrprofile contact -o out.csv``: S1002 on 60E1 at 1:40, 201 shifts (the defaults).

The commands run as ``python -m wrprofile`` of this checkout.  By default the children
run with the bytecode cached, as after ``pip install`` (which compiles it): a private
``PYTHONPYCACHEPREFIX`` in the temporary folder, filled by the warm-up round.  With
``--source`` the environment is kept as it is; with ``PYTHONDONTWRITEBYTECODE=1`` (the
development setup here) the package is then compiled from source in every run.

Then the breakdown of the contact run, medians of ``--repeat`` child processes that run
the command in-process, with thread CPU (``time.thread_time``) and wall time per step:
the floor imports, the imports of ``wrprofile`` beyond them (per top-level package), the
argument parsing, the setup (the four standard profiles and the assembly), the
``contact_table`` sweep itself, writing the CSV and its sidecar, and the rest (summary
lines).  It also lists the modules the run imports beyond the floor, and whether
``--version`` imports numpy.
"""

from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

#: Run in a child process: one contact run in-process, timed per step; prints one JSON line.
_STEPS = r"""
import json, sys, time
out_path = sys.argv[1]
marks = []
def mark(step):
    marks.append((step, time.perf_counter(), time.thread_time()))
mark("start")
import numpy, scipy.interpolate
mark("floor imports (numpy, scipy.interpolate)")
floor = set(sys.modules)
import wrprofile.cli
import wrprofile.cli.contact
import wrprofile.contact
mark("wrprofile imports (cli, contact command, engine)")
import wrprofile.cli.contact as cc
import wrprofile.contact as engine
steps = {}
def timed(module, name, step):
    fn = getattr(module, name)
    def wrapper(*a, **k):
        c0, w0 = time.thread_time(), time.perf_counter()
        before = set(sys.modules)
        try:
            return fn(*a, **k)
        finally:
            w, c = time.perf_counter() - w0, time.thread_time() - c0
            old = steps.get(step, (0.0, 0.0, []))
            steps[step] = (old[0] + w, old[1] + c, old[2] + sorted(set(sys.modules) - before))
    setattr(module, name, wrapper)
timed(cc, "setup_from_args", "setup (profiles, assembly)")
timed(engine, "contact_table", "contact_table (the sweep)")
timed(cc, "write_output", "write CSV + sidecar")
import contextlib, io
c0, w0 = time.thread_time(), time.perf_counter()
with contextlib.redirect_stdout(io.StringIO()):
    status = wrprofile.cli.main(["contact", "-o", out_path])
total = (time.perf_counter() - w0, time.thread_time() - c0)
mark("end")
res = {}
for (_, w0, c0), (step, w1, c1) in zip(marks, marks[1:-1]):
    res[step] = [w1 - w0, c1 - c0, []]
inner_w, inner_c = 0.0, 0.0
for step, (w, c, mods) in steps.items():
    res[step] = [w, c, sorted({m.split(".")[0] for m in mods})]
    inner_w += w
    inner_c += c
res["parsing, summary lines, rest"] = [total[0] - inner_w, total[1] - inner_c, []]
beyond = sorted(set(sys.modules) - floor)
groups = {}
for m in beyond:
    groups.setdefault(m.split(".")[0], []).append(m)
print(json.dumps({"status": status, "steps": res, "beyond_floor": {k: len(v) for k, v in groups.items()}}))
"""


def _env(bytecode_dir: str | None, root: Path = ROOT) -> dict:
    env = dict(os.environ)
    env["PYTHONPATH"] = str(root) + os.pathsep + env.get("PYTHONPATH", "")
    for v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
        env.setdefault(v, "1")
    if bytecode_dir is not None:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        env["PYTHONPYCACHEPREFIX"] = bytecode_dir
    return env


def _run(cmd, env) -> tuple[float, float]:
    """Wall and CPU (user + system) time [s] of one child process."""
    t0, c0 = time.perf_counter(), os.times()
    subprocess.run(cmd, check=True, env=env, stdout=subprocess.DEVNULL)
    c1 = os.times()
    return time.perf_counter() - t0, (c1.children_user - c0.children_user) + (c1.children_system - c0.children_system)


def process_times(cmds: dict, envs: dict, repeat: int) -> dict:
    """Wall and CPU [s] per (tree, command) and round: ``repeat`` rounds after a warm-up, each
    running every tree's commands in turn (``python -c pass`` and the floor once per tree, right
    before its commands, so that each wrprofile command has its references in the same round)."""
    jobs = {(tree, k): (c, env) for tree, env in envs.items() for k, c in cmds.items()}
    for c, env in jobs.values():
        _run(c, env)
    times = {k: [] for k in jobs}
    for _ in range(repeat):
        for k, (c, env) in jobs.items():
            times[k].append(_run(c, env))
    return times


def _median_pair(values) -> tuple[float, float]:
    return statistics.median(w for w, _ in values), statistics.median(c for _, c in values)


def _above(times: dict, key, ref) -> tuple[float, float]:
    """Median over the rounds of the command's time minus its reference's in the same round."""
    return _median_pair([(w - rw, c - rc) for (w, c), (rw, rc) in zip(times[key], times[ref])])


def breakdown(envs: dict, repeat: int, out: str) -> dict:
    """Medians per step [s] of the contact run in-process, over ``repeat`` child processes per tree
    (the trees alternating): ``{tree: (steps, modules beyond the floor)}``."""
    runs = {tree: [] for tree in envs}
    for _ in range(repeat):
        for tree, env in envs.items():
            text = subprocess.run([sys.executable, "-c", _STEPS, out], check=True, env=env,
                                  capture_output=True, text=True).stdout
            runs[tree].append(json.loads(text.strip().splitlines()[-1]))
    result = {}
    for tree, rs in runs.items():
        steps = {}
        for step in rs[0]["steps"]:
            steps[step] = (statistics.median(r["steps"][step][0] for r in rs),
                           statistics.median(r["steps"][step][1] for r in rs),
                           rs[0]["steps"][step][2])
        result[tree] = (steps, rs[0]["beyond_floor"])
    return result


def numeric_imports(cmd, env) -> list[str]:
    """The numeric libraries a command imports (``-X importtime``)."""
    err = subprocess.run([cmd[0], "-X", "importtime", *cmd[1:]], env=env, capture_output=True,
                         text=True).stderr
    names = {line.split("|")[-1].strip().split(".")[0] for line in err.splitlines() if line.startswith("import time:")}
    return sorted(names & {"numpy", "scipy", "pandas", "matplotlib", "shapely", "pyarrow"})


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=9, help="rounds per figure (median), default 9")
    ap.add_argument("--source", action="store_true",
                    help="keep the environment's bytecode setting (PYTHONDONTWRITEBYTECODE=1: compile from source)")
    ap.add_argument("--baseline", metavar="CHECKOUT",
                    help="another checkout of wrprofile (e.g. a worktree of an older commit) measured in the same "
                         "rounds, alternating, with the ratios")
    args = ap.parse_args(argv)
    here = os.getcwd()
    with tempfile.TemporaryDirectory() as tmp:
        # the children run in the temporary folder: ``python -m``/``-c`` put the working folder first on sys.path
        os.chdir(tmp)
        try:
            return _measure(args, tmp)
        finally:
            os.chdir(here)


def _measure(args, tmp: str) -> int:
    r = args.repeat
    py = sys.executable
    out = str(Path(tmp) / "out.csv")
    cache = None if args.source else str(Path(tmp) / "pycache")
    envs = {"this": _env(cache, ROOT)}
    if args.baseline:
        envs["baseline"] = _env(cache, Path(args.baseline).resolve())
    cmds = {
        "python -c pass": [py, "-c", "pass"],
        "floor: python -c 'import numpy, scipy.interpolate'": [py, "-c", "import numpy, scipy.interpolate"],
        "wrprofile --version": [py, "-m", "wrprofile", "--version"],
        "wrprofile --help": [py, "-m", "wrprofile", "--help"],
        "wrprofile contact -o out.csv (201 shifts)": [py, "-m", "wrprofile", "contact", "-o", out],
    }
    mode = ("environment as is" + (" (PYTHONDONTWRITEBYTECODE=1: the package compiled from source each run)"
                                   if os.environ.get("PYTHONDONTWRITEBYTECODE") else "")
            if args.source else "bytecode cached (as installed)")
    trees = " and ".join(f"{t} = {Path(e['PYTHONPATH'].split(os.pathsep)[0])}" for t, e in envs.items())
    print(f"CLI processes, {mode}; {trees}; medians of {r} alternating rounds: wall / CPU (user + system) [s]")
    times = process_times(cmds, envs, r)
    print("  (above: the median over the rounds of the command minus its reference in the same round)")
    for (tree, k), values in times.items():
        w, c = _median_pair(values)
        label = k if len(envs) == 1 else f"[{tree}] {k}"
        extra = ""
        if "wrprofile" in k:
            ref = "floor: python -c 'import numpy, scipy.interpolate'" if "contact" in k else "python -c pass"
            aw, ac = _above(times, (tree, k), (tree, ref))
            extra = f"   {aw:+.3f} / {ac:+.3f} s above {'the floor' if 'contact' in k else 'python -c pass'}"
            if tree != "this":
                tw, tc = _above(times, ("this", k), ("this", ref))
                extra += f"; this/baseline above it: wall {tw / aw:.2f}, CPU {tc / ac:.2f}" if aw > 0 and ac > 0 else ""
        elif tree != "this":
            continue  # the same command as this tree's
        print(f"  {label:61s} {w:6.3f} / {c:6.3f}{extra}")
    for tree, env in envs.items():
        v, h = (numeric_imports(cmds[k], env) for k in ("wrprofile --version", "wrprofile --help"))
        print(f"  [{tree}] numeric libraries imported by --version: {', '.join(v) or 'none'}; "
              f"by --help: {', '.join(h) or 'none'}")
    result = breakdown(envs, r, out)
    print(f"breakdown of the contact run in-process, medians of {r} processes: wall / thread CPU [ms]")
    for tree, (steps, beyond) in result.items():
        for step, (w, c, mods) in steps.items():
            new = f"   (imports {', '.join(mods)})" if mods else ""
            ratio = ""
            if tree != "this" and step in result["this"][0]:
                ratio = f"   this/baseline CPU {result['this'][0][step][1] / c:.2f}" if c > 0 else ""
            label = step if len(envs) == 1 else f"[{tree}] {step}"
            print(f"  {label:61s} {w * 1e3:7.1f} / {c * 1e3:7.1f}{new}{ratio}")
        above = sum(c for step, (w, c, _) in steps.items() if not step.startswith("floor"))
        print(f"  [{tree}] total above the floor imports: {above * 1e3:.1f} ms thread CPU; modules imported "
              "beyond the floor: " + ", ".join(f"{k} {v}" for k, v in sorted(beyond.items())))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
