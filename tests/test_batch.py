"""Fleet runs: error rows instead of crashes, atomic output, the same rows in parallel."""

from __future__ import annotations

import json
import shutil

import pandas as pd
import pytest

from wrprofile.batch import COLUMNS, FleetOptions, analyse_fleet, analyse_wheel, expand_paths, write_rows
from wrprofile.cli import main

WHEELS = ("Car7216_0001r.whl", "avg_wheel.whl", "left-wheel-v1-pre-dry.whl", "MBench_S1002_v3.prw")


@pytest.fixture(scope="module")
def fleet_dir(shared_data, tmp_path_factory):
    d = tmp_path_factory.mktemp("fleet")
    for name in WHEELS:
        shutil.copy(shared_data / "contact" / name, d / name)
    shutil.copy(shared_data / "contact" / "avg_HR.BAN", d / "avg_HR.BAN")  # a rail among the wheels
    (d / "empty.csv").write_text("")
    (d / "metres.csv").write_text("y_mm,z_mm\n" + "".join(f"{0.001 * i:.4f},{0.0001 * i * i:.6f}\n" for i in range(20)))
    return d


QUICK = FleetOptions(shifts=(-8.0, 8.0, 0.4))


def test_bad_files_become_error_rows(fleet_dir):
    # a directory contributes its wheel files (the .BAN rail is left out); named files are all taken
    assert "avg_HR.BAN" not in {p.name for p in expand_paths([fleet_dir])}
    rows = analyse_fleet(expand_paths([fleet_dir]) + [fleet_dir / "avg_HR.BAN"], QUICK)
    by = {r["file"].rsplit("/", 1)[-1]: r for r in rows}
    assert set(by) == set(WHEELS) | {"avg_HR.BAN", "empty.csv", "metres.csv"}
    for name in WHEELS:
        r = by[name]
        assert r["status"] == "ok", r["error"]
        assert 25 < r["flange_height_mm"] < 38 and 20 < r["flange_thickness_mm"] < 37
        assert r["reference_amplitude_mm"] in (2.0, 3.0) or 2.0 <= r["reference_amplitude_mm"] <= 3.0
        assert r["tan_gamma_e_reference"] > 0
    assert by["avg_HR.BAN"]["error_type"] == "ProfileKindError"
    assert by["empty.csv"]["status"] == "error" and "empty" in by["empty.csv"]["error"].lower()
    assert by["metres.csv"]["error_type"] == "UnitError"
    # the Manchester S1002 on 60E1 1:40: TG - SR = 10 mm -> 3 mm, the jump near the centre
    # the Sd 36 mm wheel (issue 8): flagged, not refused
    flags = by["left-wheel-v1-pre-dry.whl"]["flags"]
    assert "Sd 36.16 mm outside" in flags and "EN 15313" in flags and "unconfirmed" in flags
    assert "equivalent conicity" in flags and "above 1" in flags
    assert by["avg_wheel.whl"]["flags"] is None
    # the header facts for trends: the measurement date (MiniProf Date/Time, day first) and the stock
    assert by["left-wheel-v1-pre-dry.whl"]["measured_at"] == "2015-07-08T10:01:22"
    assert by["left-wheel-v1-pre-dry.whl"]["stock"] == "Talent"
    assert by["Car7216_0001r.whl"]["measured_at"] is None  # the old layout has no date
    m = by["MBench_S1002_v3.prw"]
    assert m["reference_amplitude_mm"] == 3.0 and 0.12 < m["tan_gamma_e_reference"] < 0.25


def test_missing_file_is_an_error_row(tmp_path):
    r = analyse_wheel(tmp_path / "nope.whl", QUICK)
    assert r["status"] == "error" and "nope.whl" in r["error"]


def test_parallel_gives_the_same_rows(fleet_dir):
    paths = expand_paths([fleet_dir / "*.whl"])
    assert len(paths) == 3
    assert analyse_fleet(paths, QUICK, jobs=2) == analyse_fleet(paths, QUICK, jobs=1)


def test_write_rows_is_atomic_and_complete(tmp_path):
    rows = [analyse_wheel(tmp_path / "nope.whl", QUICK)]
    out = tmp_path / "fleet.csv"
    write_rows(rows, out)
    df = pd.read_csv(out)
    assert list(df.columns) == list(COLUMNS) and df.status.tolist() == ["error"]
    assert sorted(p.name for p in tmp_path.iterdir()) == ["fleet.csv"]


def test_cli_fleet_exit_status_and_json(fleet_dir, tmp_path, capsys):
    out = tmp_path / "f.csv"
    assert main(["fleet", str(fleet_dir / "*.whl"), "--y=-8:8:0.4", "-o", str(out), "--jobs", "1"]) == 0
    assert "3 ok, 0 error(s)" in capsys.readouterr().out
    # error rows: exit 0 with the summary; --strict makes them exit 1
    assert main(["fleet", str(fleet_dir), "--y=-8:8:0.4", "--json", "--jobs", "2", "--strict"]) == 1
    captured = capsys.readouterr()
    assert "4 ok, 2 error(s)" in captured.err
    rows = json.loads(captured.out)
    assert sum(r["status"] == "error" for r in rows) == 2  # empty.csv and metres.csv
    left = [r for r in rows if r["file"].endswith("left-wheel-v1-pre-dry.whl")][0]
    assert left["side"] == "left"  # the side the MiniProf file declares (Side=L)


# ----------------------------------------------------------------------------- pairs, limits, output, resume
import os  # noqa: E402
import signal  # noqa: E402
import subprocess  # noqa: E402
import sys  # noqa: E402
import time  # noqa: E402
from pathlib import Path  # noqa: E402

from wrprofile import batch  # noqa: E402
from wrprofile.batch import Pair, fleet_table, iter_pairs, read_table, run_fleet  # noqa: E402
from wrprofile.tables import read_metadata  # noqa: E402
from wrprofile.synthetic import Wear, wear_family, worn_wheel, write_fleet  # noqa: E402

FAST = FleetOptions(shifts=(-6.0, 6.0, 0.5), smoothing=0)
FAST_ARGS = ["--y=-6:6:0.5", "--smoothing", "0", "--no-progress"]


@pytest.fixture(scope="module")
def synth(tmp_path_factory):
    d = tmp_path_factory.mktemp("synth")
    write_fleet(d, wear_family(6, hollow=(0.0, 1.5), flange_wear=(0.0, 2.5), noise_z=0.0, n_points=400, seed=2))
    return sorted(d.glob("*.whl"))


def test_every_wheel_with_every_rail(synth):
    rows = analyse_fleet(synth[:2], FAST, rails=["60E1", "54E1"])
    assert [(Path(r["file"]).name, r["rail"]) for r in rows] == [
        (synth[0].name, "60E1"), (synth[0].name, "54E1"), (synth[1].name, "60E1"), (synth[1].name, "54E1")]
    assert all(r["status"] == "ok" for r in rows)
    r = rows[0]
    assert 60 < r["rail_head_width_mm"] < 80 and r["wheel_diameter_mm"] == 920.0
    for a in (1, 2, 3, 4):
        assert 0 < r[f"tan_gamma_e_{a}mm"] < 1
    assert r["tan_gamma_e_3mm"] == pytest.approx(r["tan_gamma_e_reference"]) if r["reference_amplitude_mm"] == 3 \
        else True
    assert r["delta_r_before_flange_mm"] is None or r["delta_r_before_flange_mm"] > 0
    assert rows[0]["tan_gamma_e_reference"] != rows[1]["tan_gamma_e_reference"]  # the rail matters


def test_pairs_take_paths_like_file_names(synth):
    # pathlib.Path wheels and rails in iter_pairs / run_fleet: the same rows as str (was an internal error)
    rows_p, rows_s = [], []
    run_fleet(iter_pairs(synth[:1], ["60E1"]), FAST, jobs=1, on_rows=rows_p.extend)
    run_fleet(iter_pairs([str(synth[0])], ["60E1"]), FAST, jobs=1, on_rows=rows_s.extend)
    assert rows_p[0]["status"] == "ok", rows_p[0]["error"]
    assert rows_p == rows_s
    assert Pair(synth[0], Path("60E1")).key() == (str(synth[0]), "60E1", "", "")


def test_zip_and_pairs_file(synth, tmp_path):
    z = list(iter_pairs([str(p) for p in synth[:2]], ["60E1", "54E1"], "zip"))
    assert [(Path(p.wheel).name, p.rail) for p in z] == [(synth[0].name, "60E1"), (synth[1].name, "54E1")]
    with pytest.raises(batch.SetupError, match="as many rails as wheels"):
        list(iter_pairs([str(synth[0])], ["60E1", "54E1"], "zip"))
    pf = tmp_path / "pairs.csv"
    pf.write_text(f"wheel,rail,side,setup\n{synth[0]},60E1,left,\n{synth[0]},60E1,left,gauge=1440\n"
                  f"{synth[1].name},54E1,,inclination=1:20\n")
    (tmp_path / synth[1].name).write_bytes(synth[1].read_bytes())  # relative to the pairs file
    rows = []
    run_fleet(iter_pairs([], pairing="file", pairs_file=pf), FAST, jobs=1, on_rows=rows.extend)
    assert [r["status"] for r in rows] == ["ok"] * 3
    assert rows[0]["side"] == "left" and rows[1]["setup"] == "gauge=1440"
    assert rows[1]["tg_minus_sr_mm"] == pytest.approx(rows[0]["tg_minus_sr_mm"] + 5.0)
    assert rows[2]["inclination"] == "1:20" and rows[2]["file"] == str(tmp_path / synth[1].name)
    pf.write_text("wheel,rail,setup\na.whl,60E1,gauge=wide\n")
    with pytest.raises(batch.SetupError, match="data row 1"):
        batch.read_pairs(pf)


def test_limit_columns_and_summary(synth, tmp_path, capsys):
    lim = tmp_path / "lim.csv"
    lim.write_text("# house limits\nmeasure,lower,upper,d_min,d_max,clause\nSd,31.0,33.5,,,house rule 7\n"
                   "Sh,27.5,36,,,house rule 8\nqR,6.5,,,,house rule 9\n")
    out = tmp_path / "f.csv"
    args = ["fleet", *map(str, synth), *FAST_ARGS, "--limits", str(lim), "--conicity-limit", "0.4", "-o", str(out),
            "--jobs", "1"]
    assert main(args) == 0
    text = capsys.readouterr().out
    df = read_table(out)
    sd_fail = df.flange_thickness_mm < 31.0
    assert sd_fail.any() and (~sd_fail).any()  # the family spans the limit
    assert (df.sd_within_limits == ~sd_fail).all()
    assert (df.conicity_within_limit == (df.tan_gamma_e_reference <= 0.4)).all()
    assert (df.limits_pass == (df.sd_within_limits & df.sh_within_limits & df.qr_within_limits
                               & df.conicity_within_limit)).all()
    n_over = int((~df.limits_pass).sum())
    assert f"pairs over a limit ({n_over})" in text and f"{n_over} over a limit" in text
    assert df.limits.str.contains("lim").all() and not df.limits.str.contains("unconfirmed").any()


def test_yaml_limits_that_bound_one_measure(synth, tmp_path):
    # a user set in YAML that bounds Sd only: Sh and qR are no checks, so they neither fail nor
    # leave the verdict unknown
    pytest.importorskip("yaml")
    lim = tmp_path / "house.yaml"
    lim.write_text("name: house\nlimits:\n  - {measure: Sd, lower: 31.0, upper: 33.5, clause: house rule 7}\n")
    out = tmp_path / "f.csv"
    assert main(["fleet", *map(str, synth), *FAST_ARGS, "--limits", str(lim), "-o", str(out), "--jobs", "1"]) == 0
    df = read_table(out)
    assert df.sh_within_limits.isna().all() and df.qr_within_limits.isna().all()
    assert df.limits_pass.tolist() == df.sd_within_limits.tolist() == (df.flange_thickness_mm >= 31.0).tolist()
    assert (df.limits == "house").all()
    # bounded, but not at these wheels' diameter (920 mm): the verdict stays open, however conicity reads
    lim.write_text("limits:\n  - {measure: Sd, lower: 31.0, d_min: 1000}\n")
    assert main(["fleet", *map(str, synth[:2]), *FAST_ARGS, "--limits", str(lim), "--conicity-limit", "5",
                 "-o", str(out), "--jobs", "1"]) == 0
    df = read_table(out)
    assert df.sd_within_limits.isna().all() and df.conicity_within_limit.all() and df.limits_pass.isna().all()
    meta = json.loads((tmp_path / "f.csv.json").read_text())
    assert meta["methods"]["limits"] == "house: user limits house.yaml"  # a user set: no 'unconfirmed'


def test_csv_and_parquet_hold_the_same_numbers(synth, tmp_path):
    a = fleet_table(synth[:3], ["60E1"], options=FAST, output=tmp_path / "f.csv")
    b = fleet_table(synth[:3], ["60E1"], options=FAST, output=tmp_path / "f.parquet")
    ca, cb = read_table(tmp_path / "f.csv"), read_table(tmp_path / "f.parquet")
    pd.testing.assert_frame_equal(ca, cb)
    assert ca.tan_gamma_e_reference.tolist() == a.tan_gamma_e_reference.tolist() == b.tan_gamma_e_reference.tolist()
    assert not (tmp_path / "f.parquet.partial.csv").exists()


def test_resume_finishes_with_the_same_table(synth, tmp_path):
    full = tmp_path / "full.csv"
    fleet_table(synth[:4], ["60E1"], options=FAST, output=full)
    part = tmp_path / "part.csv"
    lines = full.read_text().splitlines(keepends=True)
    part.write_text("".join(lines[:3]) + lines[3][:25])  # two rows and a chunk cut by a kill mid-write
    df = fleet_table(synth[:4], ["60E1"], options=FAST, output=part, resume=True)
    assert part.read_bytes() == full.read_bytes() and len(df) == 4
    with pytest.raises(batch.SetupError, match="not the same inputs"):
        fleet_table(synth[1:4], ["60E1"], options=FAST, output=part, resume=True)


def test_python_api_takes_profiles(tmp_path):
    wheels = [worn_wheel(Wear(hollow=h, n_points=400), name=f"w{h}") for h in (0.0, 0.8)]
    df = fleet_table(wheels, ["60E1"], options=FAST, jobs=2)
    assert df.wheel.tolist() == ["w0.0", "w0.8"] and (df.status == "ok").all()
    assert df.flange_height_mm[1] == pytest.approx(28.8, abs=0.05)
    pd.testing.assert_frame_equal(df, fleet_table(wheels, ["60E1"], options=FAST, jobs=1))


ROOT = Path(__file__).resolve().parents[1]


@pytest.mark.slow
def test_sigkill_half_way_then_resume_gives_the_uninterrupted_table(tmp_path):
    d = tmp_path / "w"
    # enough wheels that the run outlasts its first chunk commit (200 rows or 2 s) on an idle
    # machine with the compiled contact search too
    n = 300
    write_fleet(d, wear_family(n, hollow=(0.0, 1.5), noise_z=0.0, n_points=400, seed=9))
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    cmd = [sys.executable, "-m", "wrprofile", "fleet", str(d), *FAST_ARGS, "--jobs", "2"]
    full, part = tmp_path / "full.csv", tmp_path / "part.csv"
    subprocess.run(cmd + ["-o", str(full)], env=env, check=True, capture_output=True)
    proc = subprocess.Popen(cmd + ["-o", str(part)], env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
    t0 = time.monotonic()
    while not (part.exists() and part.read_text().count("\n") >= 4):
        assert proc.poll() is None and time.monotonic() - t0 < 120
        time.sleep(0.05)
    os.kill(proc.pid, signal.SIGKILL)
    proc.wait()
    n_done = part.read_text().count("\n") - 1
    assert 3 <= n_done < n
    r = subprocess.run(cmd + ["-o", str(part), "--resume"], env=env, capture_output=True, text=True)
    assert r.returncode == 0 and f"({n_done} from the earlier run)" in r.stdout
    assert part.read_bytes() == full.read_bytes()


@pytest.mark.slow
def test_dask_gives_the_local_numbers(synth, tmp_path):
    import logging

    from distributed import LocalCluster

    local = analyse_fleet(synth[:4], FAST, jobs=1, rails=["60E1", "54E1"])
    with LocalCluster(n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1", dashboard_address=None,
                      silence_logs=logging.ERROR) as cluster:
        assert cluster.scheduler_address.startswith("tcp://127.0.0.1:")
        remote = analyse_fleet(synth[:4], FAST, rails=["60E1", "54E1"], scheduler=cluster.scheduler_address)
    assert remote == local  # number for number
    # --scheduler dask: the command starts (and stops) its own local cluster
    out = tmp_path / "d.csv"
    assert main(["fleet", *map(str, synth[:2]), *FAST_ARGS, "--scheduler", "dask", "--jobs", "2", "-o", str(out)]) == 0
    assert read_table(out).tan_gamma_e_reference.tolist() == [r["tan_gamma_e_reference"] for r in local[:4:2]]


def test_corrupt_files_are_error_rows_on_every_rail_exit_0_unless_strict(synth, tmp_path, capsys):
    # the acceptance run in small: wheels plus two corrupt files on 60E1 and 54E1
    d = tmp_path / "w"
    d.mkdir()
    for p in synth[:2]:
        (d / p.name).write_bytes(p.read_bytes())
    (d / "corrupt1.whl").write_bytes(b"\x00\x01\x02 binary junk")
    (d / "corrupt2.whl").write_text("FileName=x\nXYPoints=3\n\n 1.0 2.0\n 1.5\n")
    out = tmp_path / "f.csv"
    args = ["fleet", str(d), "--rails", "60E1", "54E1", *FAST_ARGS, "-o", str(out), "--jobs", "2"]
    assert main(args) == 0
    assert "8 pair(s): 4 ok, 4 error(s)" in capsys.readouterr().out
    df = read_table(out)
    assert len(df) == 8 and (df.status == "error").sum() == 4
    assert set(df[df.status == "error"].file.map(lambda f: Path(f).name)) == {"corrupt1.whl", "corrupt2.whl"}
    # an error row still says which rail it was paired with
    assert sorted(df[df.status == "error"].rail.astype(str)) == ["54E1", "54E1", "60E1", "60E1"]
    assert main(["fleet", str(d / "corrupt1.whl"), *FAST_ARGS, "--strict"]) == 1


def test_fleet_csv_is_plain_with_its_setup_in_a_sidecar(synth, tmp_path):
    out = tmp_path / "f.csv"
    fleet_table(synth[:2], ["60E1", "54E1"], options=FAST, output=out)
    bare = pd.read_csv(out)  # no comment lines, no quoting tricks: a bare read gives the table
    assert list(bare.columns) == list(COLUMNS) and len(bare) == 4
    assert bare.tan_gamma_e_reference.dtype == float and (bare.status == "ok").all()
    assert not bare.jump_y_mm.str.startswith("'").any()  # a list of numbers holds no formula: not escaped
    meta = json.loads((tmp_path / "f.csv.json").read_text())
    assert meta["wrprofile_version"] and meta["rails"] == ["60E1", "54E1"]
    assert meta["options"]["shifts_mm"] == {"start": -6.0, "stop": 6.0, "step": 0.5}
    assert meta["run"] == meta["run"] | {"pairs": 4, "errors": 0, "complete": True}
    assert read_table(out).attrs["options"] == meta["options"]
    typed = pd.read_csv(out, dtype=meta["dtypes"])  # the sidecar's dtypes: rail names stay text
    assert typed.rail.tolist() == ["60E1", "54E1"] * 2 and bare.rail.tolist() == [600.0, 540.0] * 2
    assert typed.tan_gamma_e_reference.tolist() == read_table(out).tan_gamma_e_reference.tolist()
    pq = tmp_path / "f.parquet"
    fleet_table(synth[:2], ["60E1"], options=FAST, output=pq)
    from wrprofile.tables import read_metadata

    assert read_metadata(pq)["options"] == meta["options"] and read_metadata(pq)["run"]["pairs"] == 2
    assert not (tmp_path / "f.parquet.partial.csv").exists() and not (tmp_path / "f.parquet.partial.csv.json").exists()


@pytest.mark.parametrize("name", ["f.csv", "f.parquet"])
def test_resume_with_other_options_is_refused(synth, tmp_path, name):
    # a finished Parquet table too (its journal is rebuilt from the file, with the file's metadata)
    out = tmp_path / name
    fleet_table(synth[:2], ["60E1"], options=FAST, output=out)
    with pytest.raises(batch.SetupError, match="other options.*shifts_mm"):
        fleet_table(synth[:3], ["60E1"], options=FleetOptions(shifts=(-5.0, 5.0, 0.5), smoothing=0), output=out,
                    resume=True)
    df = fleet_table(synth[:3], ["60E1"], options=FAST, output=out, resume=True)
    assert len(df) == 3 and read_metadata(out)["run"]["resumed"] == 2


def test_a_resumed_run_summarises_the_whole_table(synth, tmp_path, capsys):
    lim = tmp_path / "lim.csv"
    lim.write_text("measure,lower,upper\nSd,31.0,33.5\n")
    out = tmp_path / "f.csv"
    args = ["fleet", *map(str, synth), *FAST_ARGS, "--limits", str(lim), "-o", str(out), "--jobs", "1"]
    assert main(args) == 0
    first = capsys.readouterr().out.splitlines()
    assert main(args + ["--resume"]) == 0  # nothing left to do: every row comes from the table
    again = capsys.readouterr().out.splitlines()
    summary = [ln for ln in first if ln.startswith(f"{len(synth)} pair(s)")][0]
    assert "over a limit" in summary
    resumed = [ln for ln in again if ln.startswith(f"{len(synth)} pair(s)")][0]
    assert f"({len(synth)} from the earlier run)" in resumed
    # the counts and the listed pairs are the uninterrupted run's
    counts = lambda ln: ln.split(":", 1)[1].split(";")[0]  # noqa: E731
    assert counts(resumed) == counts(summary)
    assert [ln for ln in again if ln.startswith("  ")] == [ln for ln in first if ln.startswith("  ")]


def test_an_interruption_while_reading_a_rail_is_not_remembered(synth, monkeypatch):
    from wrprofile import io as wio

    real = wio.load_profile
    calls = []

    def interrupted_once(spec, **kw):
        calls.append(spec)
        if spec == "54E1" and calls.count("54E1") == 1:
            try:
                raise batch.FleetInterrupted(2)
            except batch.FleetInterrupted as exc:
                raise SystemError("returned a result with an exception set") from exc
        return real(spec, **kw)

    monkeypatch.setattr(wio, "load_profile", interrupted_once)
    batch._RAIL_CACHE.clear()
    task = next(batch.iter_tasks(iter_pairs([str(synth[0])], ["54E1"])))
    with pytest.raises(batch.FleetInterrupted):
        batch.analyse_task(task, FAST)
    (row,) = batch.analyse_task(task, FAST)  # the next run reads the rail again
    assert row["status"] == "ok", row["error"]
    assert calls.count("54E1") == 2
    batch._RAIL_CACHE.clear()


def test_resume_of_a_table_of_another_version_names_the_columns(synth, tmp_path):
    out = tmp_path / "f.csv"
    fleet_table(synth[:1], ["60E1"], options=FAST, output=out)
    old = read_table(out).drop(columns=["measured_at"])  # the previous version's columns
    old.to_csv(out, index=False)
    (tmp_path / "f.csv.json").unlink()
    with pytest.raises(batch.SetupError, match="other columns \\(without measured_at: written by another version"):
        fleet_table(synth[:2], ["60E1"], options=FAST, output=out, resume=True)


def test_a_signal_inside_a_compiled_kernel_stops_the_run(synth, monkeypatch):
    # a SIGINT landing in a numba kernel comes out as SystemError caused by the interruption: it must
    # stop the run (exit 130 in the CLI), not become an error row of the pair
    def interrupted(*a, **k):
        try:
            raise batch.FleetInterrupted(2)
        except batch.FleetInterrupted as exc:
            raise SystemError("CPUDispatcher(...) returned a result with an exception set") from exc

    monkeypatch.setattr(batch, "_analyse_pair", interrupted)
    task = next(batch.iter_tasks(iter_pairs([str(synth[0])], ["60E1"])))
    with pytest.raises(batch.FleetInterrupted):
        batch.analyse_task(task, FAST)
    monkeypatch.setattr(batch, "_analyse_pair", lambda *a, **k: (_ for _ in ()).throw(SystemError("plain")))
    (row,) = batch.analyse_task(task, FAST)  # any other SystemError is the pair's error, as before
    assert row["status"] == "error" and row["error_type"] == "internal SystemError"


@pytest.mark.slow
def test_acceptance_generated_gauge_noise_wheels_and_two_corrupt_files_on_two_rails(tmp_path, capsys):
    # the acceptance run, smaller: N generated MiniProf wheels with gauge noise 0.01 mm in both
    # coordinates (automatic smoothing, as measured data) plus two corrupt files on 60E1 and 54E1 at 1:40;
    # benchmarks/bench_fleet.py --acceptance runs the full 300 with the default 201 shifts
    n = 12
    d = tmp_path / "w"
    write_fleet(d, wear_family(n, hollow=(0.0, 1.5), noise_y=0.01, noise_z=0.01, n_points=800, seed=12))
    (d / "corrupt1.whl").write_bytes(b"\x00\x01\x02 binary junk")
    (d / "corrupt2.whl").write_text("FileName=x\nXYPoints=3\n\n 1.0 2.0\n 1.5\n")
    out = tmp_path / "f.csv"
    args = ["fleet", str(d), "--rails", "60E1", "54E1", "--inclination", "1:40", "--y=-6:6:0.5", "--no-progress",
            "-o", str(out), "--jobs", "2"]
    assert main(args) == 0
    text = capsys.readouterr().out
    total = 2 * (n + 2)
    assert f"{total} pair(s): {total - 4} ok, 4 error(s)" in text
    df = pd.read_csv(out)
    assert len(df) == total and (df.status == "error").sum() == 4
    assert set(df[df.status == "error"].file.map(lambda f: Path(f).name)) == {"corrupt1.whl", "corrupt2.whl"}
    ok = df[df.status == "ok"]
    assert ok.noise_mm.between(0.005, 0.02).all() and ok.smoothing.str.contains("noise level").all()
    strict = ["fleet", str(d / "corrupt1.whl"), str(d / "corrupt2.whl"), str(sorted(d.glob("wheel*.whl"))[0]),
              "--rails", "60E1", "54E1", "--y=-6:6:0.5", "--no-progress", "--jobs", "1", "--strict"]
    assert main(strict) == 1
