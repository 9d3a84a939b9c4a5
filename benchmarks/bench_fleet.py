"""Benchmark of fleet runs (issue 12): pairs per second end to end, the per-pair split, the fleet's own overheads.

Run:  PYTHONPATH=. python benchmarks/bench_fleet.py [--wheels 300] [--repeat 3] [--memory 1000,10000] [--no-dask]
          [--worker-profile N] [--acceptance]

Everything runs on files the project makes itself (:mod:`wrprofile.synthetic`): S1002 wheels with hollow
wear 0-1.5 mm, 800 points, gauge noise 0.01 mm in both coordinates, written as MiniProf, on 60E1 at
1:40 with roll and the default 201 shifts (-10 ... 10 mm in 0.1 mm).

Reports (medians of ``--repeat`` runs; wall time beside the CPU time of the processes):

1. **End to end**: ``wrprofile fleet DIR -o OUT.csv --jobs N`` as a subprocess, start-up included, for
   N = 1 and 2 (the speed-up 1 -> 2) and ``--scheduler dask`` with 2 workers: pairs/s.
2. **Per-pair split** (in process, median ``time.thread_time`` per pair of each stage, timed by plain
   wrappers - cProfile inflates numpy-heavy code): parse, alignment (smoothing, validation), measures,
   setup, contact sweep, Δr, TG - SR, conicity, limits, row assembly - and the projected rate with the
   contact sweep at its measured time and at 20 ms.  ``--worker-profile N``: cProfile inside the
   two local worker processes of a real run, merged.
3. **Start-up and fleet overheads**: the imports of a fresh interpreter by part (third-party; the project's
   modules as this environment runs them - ``PYTHONDONTWRITEBYTECODE`` compiles them at every start - and with
   cached bytecode, as installed), interpreter and import start-up (a one-file run), worker-pool start-up, IPC
   and scheduling per task (tasks that fail at once), and writing per row (``TableSink``).
4. **Memory**: peak resident memory of the whole process tree (parent + workers, sampled from /proc)
   for ``--memory`` file counts; the files are empty (each an error row at once), so the run exercises
   the fleet machinery - pairs, tasks, IPC, the table - at full count in seconds; the per-pair
   analysis memory is per worker and does not depend on the number of files.
"""

from __future__ import annotations

import os

for _v in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ.setdefault(_v, "1")

import argparse  # noqa: E402
import cProfile  # noqa: E402
import pstats  # noqa: E402
import resource  # noqa: E402
import statistics  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import tempfile  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def _env():
    return dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))


def _tree_rss(pid: int) -> int:
    """Resident memory of ``pid`` and all its descendants [bytes]."""
    kids: dict[int, list[int]] = {}
    rss: dict[int, int] = {}
    for d in Path("/proc").iterdir():
        if not d.name.isdigit():
            continue
        try:
            stat = (d / "stat").read_text().rsplit(")", 1)[1].split()
        except OSError:
            continue
        kids.setdefault(int(stat[1]), []).append(int(d.name))
        rss[int(d.name)] = int(stat[21]) * os.sysconf("SC_PAGE_SIZE")
    total, todo = 0, [pid]
    while todo:
        p = todo.pop()
        total += rss.get(p, 0)
        todo.extend(kids.get(p, []))
    return total


def run_cli(args: list[str]) -> dict:
    """One ``wrprofile fleet`` subprocess: wall time, CPU time of the process tree, peak tree RSS."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t0 = time.perf_counter()
    proc = subprocess.Popen([sys.executable, "-m", "wrprofile", "fleet", *args, "--no-progress"], env=_env(),
                            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True)
    peak = 0
    while proc.poll() is None:
        peak = max(peak, _tree_rss(proc.pid))
        time.sleep(0.05)
    wall = time.perf_counter() - t0
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if proc.returncode not in (0, 1):
        raise SystemExit(f"fleet failed ({proc.returncode}): {proc.stderr.read()}")
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return {"wall": wall, "cpu": cpu, "peak": peak}


def median_runs(args, repeat):
    runs = [run_cli(args) for _ in range(repeat)]
    return {k: statistics.median(r[k] for r in runs) for k in runs[0]}


def make_wheels(d: Path, n: int) -> list[Path]:
    from wrprofile.synthetic import wear_family, write_fleet

    return write_fleet(d, wear_family(n, hollow=(0.0, 1.5), noise_y=0.01, noise_z=0.01, n_points=800, seed=12))


#: Stages of a pair: (label, module, attribute).  Each is timed by a wrapper (thread time, outermost call
#: only); the indented ones are parts of a stage above them.  Plain wrappers, not cProfile, whose per-call
#: cost inflates numpy-heavy code several times.
STAGES = [
    ("parse file", "wrprofile.io.readers", "read_raw"),
    ("convention, alignment, checks", "wrprofile.io.readers", "build_profile"),
    ("  of which smoothing (spline fit)", "wrprofile.profile", "_fit_curve"),
    ("  of which noise estimate", "wrprofile.profile", "normal_noise_level"),
    ("  of which point validation", "wrprofile.profile", "Profile.__post_init__"),
    ("wheel measures", "wrprofile.batch", "_wheel_measures"),
    ("rail (per process) + head width", "wrprofile.batch", "_rail"),
    ("setup (placement, fit check)", "wrprofile.assembly", "Setup.from_profiles"),
    ("contact sweep", "wrprofile.contact", "contact_table"),
    ("delta-r function", "wrprofile.contact", "ContactTable.delta_r_function"),
    ("TG - SR", "wrprofile.assembly", "lateral_play"),
    ("conicity range", "wrprofile.conicity", "max_supported_amplitude"),
    ("conicity function", "wrprofile.conicity", "conicity_function"),
    ("limits and flags", "wrprofile.limits", "plausibility_flags"),
]
TOP = [label for label, *_ in STAGES if not label.startswith(" ")]


def _install_timers(acc: dict) -> list:
    """Wrap the :data:`STAGES` functions with thread-time accumulators; returns the undo list."""
    import importlib

    undo = []
    for label, mod, attr in STAGES:
        obj = importlib.import_module(mod)
        *owner, name = attr.split(".")
        for part in owner:
            obj = getattr(obj, part)
        raw = obj.__dict__[name] if isinstance(obj, type) else getattr(obj, name)
        fn = raw.__func__ if isinstance(raw, classmethod) else raw

        def timed(*a, _fn=fn, _label=label, **k):
            if acc.get(("depth", _label)):
                return _fn(*a, **k)
            acc[("depth", _label)] = 1
            t = time.thread_time()
            try:
                return _fn(*a, **k)
            finally:
                acc[_label] = acc.get(_label, 0.0) + time.thread_time() - t
                acc[("depth", _label)] = 0

        setattr(obj, name, classmethod(timed) if isinstance(raw, classmethod) else timed)
        undo.append((obj, name, raw))
    return undo


def per_pair_split(paths: list[Path]) -> dict:
    """Median thread time per pair of each stage [s], in process, over ``paths`` (the first warms up)."""
    from wrprofile import batch

    opts = batch.FleetOptions()
    batch.analyse_task(batch.Task(0, (batch.Pair(str(paths[0]), "60E1"),)), opts)  # imports, the rail, its tables
    acc: dict = {}
    undo = _install_timers(acc)
    per: dict = {label: [] for label, *_ in STAGES}
    per["whole pair"] = []
    try:
        for i, p in enumerate(paths[1:], start=1):
            acc.clear()
            t = time.thread_time()
            rows = batch.analyse_task(batch.Task(i, (batch.Pair(str(p), "60E1"),)), opts)
            whole = time.thread_time() - t
            if rows[0]["status"] != "ok":
                raise SystemExit(f"{p}: {rows[0]['error']}")
            for label, *_ in STAGES:
                per[label].append(acc.get(label, 0.0))
            per["whole pair"].append(whole)
    finally:
        for obj, name, raw in undo:
            setattr(obj, name, raw)
    n = len(per["whole pair"])
    per["fleet row assembly (the rest)"] = [per["whole pair"][i] - sum(per[t][i] for t in TOP) for i in range(n)]
    per["whole pair without contact sweep"] = [per["whole pair"][i] - per["contact sweep"][i] for i in range(n)]
    return {k: statistics.median(v) for k, v in per.items()}


_WORKER = {"original": None, "dir": None, "prof": None}


def _profiled_task(task, options):
    """analyse_task under cProfile in a worker (module level, so the pool can pickle it by name)."""
    if _WORKER["prof"] is None:
        _WORKER["prof"] = cProfile.Profile(time.thread_time)
    prof = _WORKER["prof"]
    prof.enable()
    try:
        return _WORKER["original"](task, options)
    finally:
        prof.disable()
        prof.dump_stats(str(_WORKER["dir"] / f"worker{os.getpid()}.prof"))


def worker_profile(paths: list[Path], jobs: int = 2, top: int = 30) -> str:
    """cProfile (thread time) inside the local worker processes of a real ``run_fleet``: the functions with
    the largest cumulative time, from the merged worker profiles."""
    import io

    from wrprofile import batch

    _WORKER.update(original=batch.analyse_task, dir=Path(tempfile.mkdtemp(prefix="wrprofile-prof-")), prof=None)
    batch.analyse_task = _profiled_task  # the forked workers run batch.analyse_task: this one
    try:
        batch.run_fleet(batch.iter_pairs([str(p) for p in paths]), batch.FleetOptions(), jobs=jobs)
    finally:
        batch.analyse_task = _WORKER["original"]
    files = sorted(_WORKER["dir"].glob("worker*.prof"))
    if not files:
        return "  (no worker profile: jobs must be >= 2)"
    buf = io.StringIO()
    pstats.Stats(*map(str, files), stream=buf).sort_stats("cumulative").print_stats(top)
    return f"  {len(files)} worker(s), {len(paths)} pairs (times for all pairs, cProfile-inflated)\n" + buf.getvalue()


def overheads(tmp: Path) -> dict:
    from wrprofile.batch import COLUMNS, TableSink, analyse_fleet

    out = {}
    empty = tmp / "empty.whl"
    empty.write_text("")
    out["start-up (one-file run, wall)"] = statistics.median(run_cli([str(empty)])["wall"] for _ in range(3))
    many = [str(empty)] * 400
    t0, c0 = time.perf_counter(), time.thread_time()
    analyse_fleet(many, jobs=1)
    serial = time.perf_counter() - t0
    t0 = time.perf_counter()
    analyse_fleet(many[:1] * 3, jobs=2)  # pool start-up dominates
    out["pool start-up, 2 workers (wall)"] = time.perf_counter() - t0
    t0, c0 = time.perf_counter(), time.thread_time()
    analyse_fleet(many, jobs=2)
    par, par_cpu = time.perf_counter() - t0, time.thread_time() - c0
    out["IPC + scheduling per task, 2 workers (wall)"] = max(0.0, par - out["pool start-up, 2 workers (wall)"]) / 400
    out["parent thread CPU per task, 2 workers"] = par_cpu / 400
    out["failing task in process (wall)"] = serial / 400
    row = dict.fromkeys(COLUMNS) | {"file": "x.whl", "status": "ok", "tan_gamma_e_reference": 0.123456789,
                                    "flags": "Sd 36.16 mm outside 22 <= Sd <= 33 mm", "n_jumps": 4}
    sink = TableSink(tmp / "w.csv", chunk_rows=200)
    t0, c0 = time.perf_counter(), time.thread_time()
    for _ in range(10_000):
        sink.append([row])
    sink.close(complete=True)
    out["writing per row (wall)"] = (time.perf_counter() - t0) / 10_000
    out["writing per row (thread CPU)"] = (time.thread_time() - c0) / 10_000
    return out


#: What a fleet process imports before its first pair: the third-party part, then the project's modules.
_THIRD_PARTY = "import numpy, scipy.interpolate, scipy.optimize, scipy.linalg, shapely"
_PROJECT = ("import wrprofile.cli, wrprofile.cli.fleet, wrprofile.batch, wrprofile.io, wrprofile.contact, "
            "wrprofile.conicity, wrprofile.limits, wrprofile.standards")


def startup(tmp: Path, repeat: int = 5) -> dict:
    """Start-up of a fleet process, by part (medians of ``repeat`` fresh interpreters, CPU of the child).

    The project's modules are timed twice: as this environment runs them (``PYTHONDONTWRITEBYTECODE`` set:
    every start compiles them again) and with their bytecode cached, as in an installed package
    (``PYTHONPYCACHEPREFIX`` in ``tmp``, warmed by one run first).
    """
    code = ("import time; c = time.process_time(); {a}; c1 = time.process_time(); {b}; "
            "print(c1 - c, time.process_time() - c1)").format(a=_THIRD_PARTY, b=_PROJECT)
    cached = dict(_env(), PYTHONPYCACHEPREFIX=str(tmp / "pycache"))
    cached.pop("PYTHONDONTWRITEBYTECODE", None)
    subprocess.run([sys.executable, "-c", code], env=cached, capture_output=True, check=True)  # warm the cache
    out = {}
    for label, env in (("as this environment runs", _env()), ("bytecode cached (installed)", cached)):
        runs = [tuple(map(float, subprocess.run([sys.executable, "-c", code], env=env, capture_output=True,
                                                text=True, check=True).stdout.split())) for _ in range(repeat)]
        out[f"NumPy, SciPy, Shapely imports ({label})"] = statistics.median(r[0] for r in runs)
        out[f"wrprofile modules ({label})"] = statistics.median(r[1] for r in runs)
    return out


def memory(tmp: Path, counts: list[int]) -> dict:
    out = {}
    for n in counts:
        d = tmp / f"mem{n}"
        d.mkdir()
        for i in range(n):
            (d / f"w{i:06d}.whl").write_text("")
        r = run_cli([str(d), "-o", str(tmp / f"mem{n}.csv"), "--jobs", "2"])
        out[n] = r
    return out


#: Fixed start-up of a fleet command for the projection [s] (interpreter, imports, worker fork; measured by
#: "start-up (one-file run, wall)" below on an idle machine).
STARTUP_S = 1.5


def acceptance(tmp: Path, n: int = 300) -> str:
    """The issue's acceptance run: ``n`` noisy wheels + 2 corrupt files on 60E1 and 54E1 at 1:40, jobs 2."""
    import pandas as pd

    from wrprofile.synthetic import wear_family, write_fleet

    d = tmp / "acceptance"
    write_fleet(d, wear_family(n, hollow=(0.0, 1.5), noise_y=0.01, noise_z=0.01, n_points=800, seed=12))
    (d / "corrupt1.whl").write_bytes(b"\x00\x01\x02 binary junk")
    (d / "corrupt2.whl").write_text("FileName=x\nXYPoints=3\n\n 1.0 2.0\n 1.5\n")
    out = tmp / "acceptance.csv"
    cmd = [sys.executable, "-m", "wrprofile", "fleet", str(d), "--rails", "60E1", "54E1", "--inclination", "1:40",
           "--jobs", "2", "--no-progress"]
    t0 = time.perf_counter()
    r = subprocess.run(cmd + ["-o", str(out)], env=_env(), capture_output=True, text=True)
    wall = time.perf_counter() - t0
    df = pd.read_csv(out)
    strict_cmd = [sys.executable, "-m", "wrprofile", "fleet", str(d / "corrupt1.whl"), str(d / "corrupt2.whl"),
                  "--rails", "60E1", "54E1", "--inclination", "1:40", "--jobs", "2", "--no-progress", "--strict",
                  "-o", str(tmp / "strict.csv")]
    strict = subprocess.run(strict_cmd, env=_env(), capture_output=True, text=True)
    last = r.stdout.strip().splitlines()[-1] if r.stdout.strip() else r.stderr.strip()
    return (f"  exit {r.returncode}, {len(df)} rows, {int((df.status == 'error').sum())} errors "
            f"({', '.join(sorted(set(Path(f).name for f in df[df.status == 'error'].file)))}); wall {wall:.1f} s, "
            f"{len(df) / wall:.1f} pairs/s\n  summary: {last}\n  --strict on the corrupt files: exit {strict.returncode} "
            f"(1 expected: error rows)")


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--wheels", type=int, default=300, help="generated wheels for the end-to-end runs (300)")
    ap.add_argument("--repeat", type=int, default=3, help="runs per configuration (median)")
    ap.add_argument("--split", type=int, default=6, help="wheels profiled for the per-pair split")
    ap.add_argument("--memory", default="1000,10000", help="file counts for the memory check ('' to skip)")
    ap.add_argument("--no-dask", action="store_true", help="skip the Dask engine")
    ap.add_argument("--skip-end-to-end", action="store_true", help="only the split, overheads and memory")
    ap.add_argument("--worker-profile", type=int, default=0, metavar="N",
                    help="also run N wheels on 2 local workers under cProfile and print the merged profile")
    ap.add_argument("--acceptance", action="store_true",
                    help="also the acceptance run: 300 noisy wheels + 2 corrupt files on 60E1 and 54E1 (604 rows)")
    a = ap.parse_args(argv)
    with tempfile.TemporaryDirectory() as td:
        tmp = Path(td)
        wheels = make_wheels(tmp / "wheels", max(a.wheels, a.split + 1))
        print(f"# fleet benchmark: {a.wheels} generated MiniProf wheels (800 points, noise 0.01 mm y and z) on 60E1 "
              f"1:40, 201 shifts with roll; {os.cpu_count()} cores; medians of {a.repeat}")
        split = per_pair_split(wheels[:a.split + 1])
        print(f"\n## per-pair split (median thread time per pair, in process, {a.split} wheels)")
        for k, v in split.items():
            print(f"  {k:40s} {v * 1000:9.2f} ms")
        rest = split["whole pair without contact sweep"]
        print(f"  => {1 / split['whole pair']:.2f} pairs/s per core from the analysis alone; without the contact "
              f"sweep {1 / rest:.1f} pairs/s per core")
        for contact_ms in (split["contact sweep"] * 1000, 20.0):
            t = rest + contact_ms / 1000
            print(f"  projection, contact sweep {contact_ms:6.1f} ms: {2 / t:6.1f} pairs/s on 2 workers (analysis only), "
                  f"{300 / (STARTUP_S + 300 * t / 2):6.1f} pairs/s for the issue's 300 pairs with {STARTUP_S:g} s "
                  "start-up")
        if a.worker_profile:
            print(f"\n## cProfile in the workers (2 local workers, {a.worker_profile} wheels)")
            print(worker_profile(wheels[1:a.worker_profile + 1]))
        if a.acceptance:
            print("\n## acceptance: 300 generated wheels (noise 0.01 mm y and z) + 2 corrupt files on 60E1 and 54E1")
            print(acceptance(tmp))
        if not a.skip_end_to_end:
            src = tmp / "wheels"
            if len(wheels) > a.wheels:
                for p in wheels[a.wheels:]:
                    p.unlink()
            print(f"\n## end to end: wrprofile fleet {a.wheels} wheels -o OUT.csv (start-up included)")
            res = {}
            for label, extra in [("--jobs 1", ["--jobs", "1"]), ("--jobs 2", ["--jobs", "2"])] + (
                    [] if a.no_dask else [("--scheduler dask --jobs 2", ["--scheduler", "dask", "--jobs", "2"])]):
                r = median_runs([str(src), "-o", str(tmp / "out.csv"), *extra], a.repeat)
                res[label] = r
                print(f"  {label:28s} wall {r['wall']:8.2f} s  CPU {r['cpu']:8.2f} s  "
                      f"{a.wheels / r['wall']:7.2f} pairs/s  peak RSS {r['peak'] / 2**20:7.1f} MiB")
            print(f"  speed-up 1 -> 2 workers: {res['--jobs 1']['wall'] / res['--jobs 2']['wall']:.2f}x")
        print("\n## start-up of a fleet process (CPU of a fresh interpreter, median of 5)")
        for k, v in startup(tmp).items():
            print(f"  {k:60s} {v * 1000:9.1f} ms")
        print("\n## fleet overheads")
        for k, v in overheads(tmp).items():
            print(f"  {k:44s} {v * 1000:9.3f} ms")
        counts = [int(c) for c in a.memory.split(",") if c.strip()]
        if counts:
            print("\n## memory (empty files: the fleet machinery at full count, 2 workers)")
            mem = memory(tmp, counts)
            for n, r in mem.items():
                print(f"  {n:7d} files: peak tree RSS {r['peak'] / 2**20:7.1f} MiB, wall {r['wall']:6.2f} s, "
                      f"{n / r['wall']:8.1f} rows/s")
            if len(counts) >= 2:
                print(f"  ratio {counts[-1]} / {counts[0]} files: {mem[counts[-1]]['peak'] / mem[counts[0]]['peak']:.3f}")


if __name__ == "__main__":
    main()
