"""Fleet faults (issue 14 items 3-6 and 9): signals, orphan workers, a broken pool, output checks, option errors,
spreadsheet formula injection.  Signals are sent to a real ``wrprofile fleet`` subprocess with ``os.kill``."""

from __future__ import annotations

import errno
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from wrprofile import batch
from wrprofile.batch import COLUMNS, FleetOptions, TableSink, analyse_fleet, escape_cell, read_table
from wrprofile.cli import main
from wrprofile.synthetic import wear_family, write_fleet

ROOT = Path(__file__).resolve().parents[1]
FAST = ["--y=-6:6:0.5", "--smoothing", "0", "--no-progress"]
QUICK = FleetOptions(shifts=(-6.0, 6.0, 0.5), smoothing=0)


@pytest.fixture(scope="module")
def wheels(tmp_path_factory):
    d = tmp_path_factory.mktemp("faultfleet")
    write_fleet(d, wear_family(14, hollow=(0.0, 1.2), noise_z=0.0, n_points=400, seed=5))
    return d


@pytest.fixture(scope="module")
def many_wheels(tmp_path_factory):
    # enough wheels that a run goes on well after its first chunk commit (200 rows or 2 s), with
    # the compiled contact search too: the signal tests interrupt it half-way, so the size costs
    # no time
    d = tmp_path_factory.mktemp("faultfleet_many")
    write_fleet(d, wear_family(400, hollow=(0.0, 1.2), noise_z=0.0, n_points=400, seed=5))
    return d


def _fleet(args, **kw):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    return subprocess.Popen([sys.executable, "-m", "wrprofile", "fleet", *args], cwd=kw.get("cwd"), env=env,
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True)


def _children(pid: int) -> list[int]:
    out = []
    for d in Path("/proc").iterdir():
        if d.name.isdigit():
            try:
                stat = (d / "stat").read_text()
            except OSError:
                continue
            if int(stat.rsplit(")", 1)[1].split()[1]) == pid:
                out.append(int(d.name))
    return out


def _alive(pid: int) -> bool:
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(")", 1)[1].split()[0]
    except OSError:
        return False
    return state != "Z"


def _wait_rows(path: Path, n: int, proc, timeout: float = 120.0) -> None:
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if path.exists() and path.read_text().count("\n") >= n + 1:
            return
        if proc.poll() is not None:
            pytest.fail(f"fleet ended early: {proc.stderr.read()}")
        time.sleep(0.1)
    pytest.fail("no rows appeared")


@pytest.mark.slow
def test_sigint_exits_130_within_2s_keeps_finished_rows(many_wheels, tmp_path):
    out = tmp_path / "f.csv"
    proc = _fleet([str(many_wheels), *FAST, "--jobs", "2", "-o", str(out)])
    _wait_rows(out, 1, proc)
    t0 = time.monotonic()
    proc.send_signal(signal.SIGINT)
    rc = proc.wait(timeout=10)
    dt = time.monotonic() - t0
    err = proc.stderr.read().strip().splitlines()
    assert rc == 130 and dt < 2.0, (rc, dt, err)
    assert len(err) == 1 and "interrupted (SIGINT)" in err[0] and "--resume" in err[0]
    df = read_table(out)
    assert 1 <= len(df) < len(list(many_wheels.glob("*.whl"))) and (df.status == "ok").all() and list(df.columns) == list(COLUMNS)


@pytest.mark.slow
@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL])
def test_no_worker_outlives_the_parent(many_wheels, tmp_path, sig):
    out = tmp_path / "f.csv"
    proc = _fleet([str(many_wheels), *FAST, "--jobs", "2", "-o", str(out)])
    _wait_rows(out, 1, proc)
    kids = _children(proc.pid)
    assert len(kids) >= 2  # the workers
    os.kill(proc.pid, sig)
    proc.wait(timeout=10)
    time.sleep(2.0)
    assert [k for k in kids if _alive(k)] == []
    assert read_table(out).status.eq("ok").all()  # the finished rows are a valid table


@pytest.mark.slow
def test_no_dask_worker_outlives_a_killed_parent(many_wheels, tmp_path):
    # the local Dask cluster's worker processes end with the fleet process that started them
    # (distributed's own watch of its parent; the local pool's PR_SET_PDEATHSIG does not reach them)
    out = tmp_path / "f.csv"
    proc = _fleet([str(many_wheels), *FAST, "--scheduler", "dask", "--jobs", "2", "-o", str(out)])
    _wait_rows(out, 1, proc)
    kids = _children(proc.pid)
    kids += [g for k in kids for g in _children(k)]
    workers = [k for k in kids if b"spawn_main" in Path(f"/proc/{k}/cmdline").read_bytes()]
    assert len(workers) == 2, kids  # the cluster's two worker processes (beside multiprocessing's tracker)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait(timeout=10)
    t0 = time.monotonic()
    while [k for k in kids if _alive(k)] and time.monotonic() - t0 < 10.0:  # about 1 s here; CI may be slower
        time.sleep(0.1)
    assert [k for k in kids if _alive(k)] == []
    assert read_table(out).status.eq("ok").all()  # the finished rows are a valid table


def _die_on(marker: str, once_file: Path | None = None):
    real = batch._wheel

    def wheel(spec, side, smoothing):
        if marker in str(spec) and (once_file is None or not once_file.exists()):
            if once_file is not None:
                once_file.write_text("killed once")
            os.kill(os.getpid(), signal.SIGKILL)
        return real(spec, side, smoothing)

    return wheel


def test_a_dead_worker_costs_no_other_file(wheels, tmp_path, monkeypatch, capsys):
    # the forked workers inherit the patch: the worker analysing wheel00003 is SIGKILLed once (as by kill -9);
    # the pool is restarted, the unfinished files resubmitted, and every row is the same as without the kill
    paths = sorted(wheels.glob("*.whl"))[:6]
    expected = analyse_fleet(paths, QUICK, jobs=1)
    monkeypatch.setattr(batch, "_wheel", _die_on("wheel00003", tmp_path / "once"))
    logs = []
    rows = []
    batch.run_fleet(batch.iter_pairs([str(p) for p in paths]), QUICK, jobs=2, on_rows=rows.extend, log=logs.append)
    assert (tmp_path / "once").exists() and any("worker process died" in m for m in logs)
    assert rows == expected


def test_the_file_that_kills_its_worker_is_named(wheels, monkeypatch):
    paths = sorted(wheels.glob("*.whl"))[:5]
    monkeypatch.setattr(batch, "_wheel", _die_on("wheel00002"))  # kills every worker that reads it
    rows = analyse_fleet(paths, QUICK, jobs=2)
    bad = [r for r in rows if r["status"] != "ok"]
    assert len(bad) == 1 and "wheel00002" in bad[0]["file"] and bad[0]["error_type"] == "WorkerDied"
    assert "died while analysing this file" in bad[0]["error"]
    assert [r["file"] for r in rows] == [str(p) for p in paths]


@pytest.mark.parametrize("args, what", [
    (["--gauge", "-1"], "gauge"),
    (["--rail", "S1002"], "S1002"),
    (["--rails", "60E1", "nope.ban"], "nope.ban"),
    (["--jobs", "0"], "--jobs"),
    (["--jobs", "-3"], "--jobs"),
    (["--y=-6:6:0"], "--y"),
    (["--smoothing", "-2"], "--smoothing"),
    (["--conicity-limit", "-0.4"], "conicity limit"),
    (["--limits", "EN99999"], "EN99999"),
    (["--pairing", "zip", "--rails", "60E1", "54E1"], "zip"),
    (["--pairing", "file"], "--pairing"),
    (["--resume"], "--resume"),
    (["--scheduler", "localhost:8786"], "--scheduler"),
])
def test_option_errors_exit_2_up_front(wheels, capsys, monkeypatch, args, what):
    calls = []
    monkeypatch.setattr(batch, "analyse_task", lambda *a, **k: calls.append(a))
    try:
        rc = main(["fleet", str(sorted(wheels.glob("*.whl"))[0]), *FAST, *args])
    except SystemExit as exc:  # argparse's own one-line usage errors
        rc = exc.code
    assert rc == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and what in err[0], err
    assert calls == []  # nothing analysed


@pytest.mark.parametrize("pattern", ["*.nothing", "empty-folder"])
def test_nothing_matched_exits_2(tmp_path, capsys, pattern):
    (tmp_path / "empty-folder").mkdir()
    assert main(["fleet", str(tmp_path / pattern), *FAST]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and ("matches no file" in err[0] or "holds no wheel" in err[0])


def test_unwritable_output_is_refused_before_any_work(wheels, tmp_path, capsys, monkeypatch):
    calls = []
    monkeypatch.setattr(batch, "analyse_task", lambda *a, **k: calls.append(a))
    one = str(sorted(wheels.glob("*.whl"))[0])
    fifo = tmp_path / "pipe.csv"
    os.mkfifo(fifo)
    targets = [str(fifo), str(tmp_path), str(tmp_path / "no" / "f.csv"), str(tmp_path / "f.xlsx")]
    if Path("/dev/full").exists():
        targets.append("/dev/full")
    if os.geteuid() != 0:  # root writes into a mode-555 folder anyway
        ro = tmp_path / "ro"
        ro.mkdir()
        ro.chmod(0o555)
        targets.append(str(ro / "f.csv"))
    for t in targets:
        assert main(["fleet", one, *FAST, "-o", t]) == 2, t
        err = capsys.readouterr().err.strip().splitlines()
        assert len(err) == 1 and err[0].startswith("wrprofile: error:"), (t, err)
    assert calls == []
    assert fifo.exists() and not fifo.is_file()  # the pipe is left alone


def test_full_disk_keeps_the_committed_rows(tmp_path, monkeypatch):
    out = tmp_path / "f.csv"
    sink = TableSink(out, chunk_rows=1)
    row = dict.fromkeys(COLUMNS) | {"file": "a.whl", "rail_file": "60E1", "pair_side": "", "setup": "", "status": "ok"}
    sink.append([row])
    size = out.stat().st_size

    def full(fd, data):
        os.ftruncate(fd, os.fstat(fd).st_size)  # pretend part of the chunk went out
        raise OSError(errno.ENOSPC, "No space left on device")

    real = os.write
    monkeypatch.setattr(os, "write", lambda fd, data: (real(fd, bytes(data)[:10]), full(fd, data))[1])
    with pytest.raises(OSError) as exc:
        sink.append([row | {"file": "b.whl"}])
    monkeypatch.setattr(os, "write", real)
    assert exc.value.errno == errno.ENOSPC and str(out) in str(exc.value)
    assert out.stat().st_size == size and read_table(out).file.tolist() == ["a.whl"]


@pytest.mark.parametrize("name", ["=HYPERLINK(1).whl", "+cmd.whl", "-2+3.whl", "@SUM(1).whl", "'=x.whl"])
def test_formula_cells_from_file_names_are_escaped(wheels, tmp_path, name, capsys, monkeypatch):
    import csv

    src = sorted(wheels.glob("*.whl"))[0]
    (tmp_path / name).write_bytes(src.read_bytes())
    monkeypatch.chdir(tmp_path)
    assert main(["fleet", *FAST, "-o", "f.csv", "--jobs", "1", "--", name]) == 0
    with open(tmp_path / "f.csv", newline="") as fh:
        rows = list(csv.DictReader(fh))
    assert rows[0]["file"] == "'" + name and rows[0]["status"] == "ok"  # ('=x.whl: ''=x.whl)
    for row in rows:
        for col in batch.TEXT_COLUMNS:
            assert not row[col].startswith(("=", "+", "@")), (col, row[col])
    assert read_table(tmp_path / "f.csv").file.tolist() == [name]  # unescaped on reading back
    assert escape_cell("=1+1") == "'=1+1" and escape_cell("S1002") == "S1002"
    assert main(["fleet", *FAST, "-o", "f.csv", "--jobs", "1", "--resume", "--", name]) == 0  # the same key
