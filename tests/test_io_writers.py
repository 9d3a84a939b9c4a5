"""Writers: canonical CSV, SIMPACK, GENSYS KPF, MiniProf keyword layout.

A write-then-read round trip gives the same canonical points to 1e-6 mm for every writer
(``docs/formats.md``): the files carry 10 decimals, and reading re-detects the
convention and re-aligns, which must leave an aligned profile where it is.
"""

from __future__ import annotations

import numpy as np
import pytest

from wrprofile.errors import ProfileFormatError, ProfileKindError
from wrprofile.io import read_profile, write_profile
from wrprofile.io.writers import EXPORT_SPACING, WRITE_EXTENSIONS
from wrprofile.standards import standard_definition, standard_profile

WHEEL_EXT = [".csv", ".prw", ".wheel", ".whl"]
RAIL_EXT = [".csv", ".prr", ".rail", ".ban"]


@pytest.fixture(scope="module")
def measured(shared_data):
    c = shared_data / "contact"
    return {
        "wheel": read_profile(c / "Car7216_0001r.whl"),
        "rail": read_profile(c / "avg_HR.BAN"),
        "inclined rail": read_profile(c / "MBench_UIC60_v3.prr"),
    }


def _round_trip(profile, path, **options):
    write_profile(profile, path, **options)
    back = read_profile(path)
    assert back.kind == profile.kind and back.n_points == profile.n_points
    return max(np.abs(back.y - profile.y).max(), np.abs(back.z - profile.z).max())


@pytest.mark.parametrize("ext", WHEEL_EXT)
def test_round_trip_standard_wheel(tmp_path, ext):
    # a standard profile is exported evenly spaced (EXPORT_SPACING), those points come back exactly
    s = standard_profile("S1002")
    assert _round_trip(s.resample(EXPORT_SPACING), tmp_path / f"s1002{ext}", spacing=0) <= 1e-6
    assert _round_trip(s, tmp_path / f"s1002{ext}", spacing=0) <= 1e-6  # spacing=0: the library points


@pytest.mark.parametrize("ext", RAIL_EXT)
def test_round_trip_standard_rail(tmp_path, ext):
    r = standard_profile("60E1")
    assert _round_trip(r.resample(EXPORT_SPACING), tmp_path / f"60e1{ext}", spacing=0) <= 1e-6
    assert _round_trip(r, tmp_path / f"60e1{ext}", spacing=0) <= 1e-6


@pytest.mark.parametrize("name", ["S1002", "60E1", "54E1", "UIC60-21/52"])
def test_issue_8_standard_exports_are_evenly_spaced(tmp_path, name):
    # issue 8: no clusters of points micrometres apart at the joints of the definition
    p = standard_profile(name)
    back = read_profile(write_profile(p, tmp_path / "x.csv"))
    d = np.hypot(np.diff(back.y), np.diff(back.z))
    assert d.min() > 0.05 and d.max() <= 1.001 * EXPORT_SPACING
    assert d.max() - d.min() < 1e-3  # even along the arc length
    lo, hi = p.band
    yy = np.linspace(lo + 0.5, hi - 0.5, 4000)
    definition = standard_definition(name)
    assert np.abs(back.z_at(yy) - definition.z(yy)).max() < 5e-4
    assert any("resampled on the smooth curve" in s for s in back.provenance.steps)


def test_issue_8_noisy_export_reads_back(tmp_path):
    # issue 8: the export with 0.01 mm gauge noise in both coordinates reads (it did not: 0 of 10 copies)
    src = write_profile(standard_profile("S1002"), tmp_path / "s.csv")
    lines = src.read_text().splitlines()
    head = []  # the metadata is in the sidecar s.csv.json, not copied
    pts = np.array([ln.split(",") for ln in lines if ln[:1] not in ("#", "y")], dtype=float)
    for seed in range(10):
        rng = np.random.default_rng(seed)
        noisy = pts + rng.normal(0.0, 0.01, pts.shape)
        f = tmp_path / f"noisy{seed}.csv"
        f.write_text("\n".join(head + ["y_mm,z_mm"] + [f"{a:.4f},{b:.4f}" for a, b in noisy]) + "\n")
        p = read_profile(f)
        assert p.noise_mm == pytest.approx(0.01, rel=0.2)


@pytest.mark.parametrize("which,exts", [("wheel", WHEEL_EXT), ("rail", RAIL_EXT), ("inclined rail", RAIL_EXT)])
def test_round_trip_measured(tmp_path, measured, which, exts):
    for ext in exts:
        assert _round_trip(measured[which], tmp_path / f"m{ext}") <= 1e-6, ext


def test_canonical_csv_is_plain_with_the_metadata_in_the_sidecar(tmp_path):
    import json

    import pandas as pd

    f = write_profile(standard_profile("S1002"), tmp_path / "s.csv")
    lines = f.read_text().splitlines()
    assert lines[0] == "y_mm,z_mm" and not any(ln.startswith("#") for ln in lines)
    df = pd.read_csv(f)  # bare
    assert list(df.columns) == ["y_mm", "z_mm"]
    meta = json.loads((tmp_path / "s.csv.json").read_text())
    for k in ("profile", "kind", "side", "source", "convention", "origin", "units", "inclination", "steps"):
        assert k in meta
    assert meta["table"] == "wrprofile profile" and meta["convention"] == "+y field side, +z down"
    assert meta["analytic"] is True and meta["wrprofile_version"]


def test_the_reader_takes_the_facts_from_the_sidecar(tmp_path):
    """Side, kind, analytic flag and units come from PATH.json; without it the same points are measured."""
    from wrprofile.io import read_profile

    p = standard_profile("60E1", side="left")
    f = write_profile(p, tmp_path / "r.csv")
    back = read_profile(f)
    assert back.side == "left" and back.kind == "rail" and back.analytic
    assert any("sidecar r.csv.json" in s for s in back.provenance.steps)
    assert any(s.startswith("(recorded in the sidecar)") for s in back.provenance.steps)
    (tmp_path / "r.csv.json").unlink()
    bare = read_profile(f)
    assert bare.side == "right" and not bare.analytic


def test_the_sidecar_of_another_table_is_ignored_and_a_broken_one_named(tmp_path):
    from wrprofile.io import read_profile

    f = write_profile(standard_profile("60E1"), tmp_path / "r.csv", spacing=0)
    side = tmp_path / "r.csv.json"
    side.write_text('{"table": "wrprofile contact table", "side": "left"}')
    assert read_profile(f).side == "right"
    side.write_text("{not json")
    with pytest.raises(ProfileFormatError, match="r.csv.json: the sidecar of r.csv cannot be read"):
        read_profile(f)


def test_the_version_1_layout_with_hash_lines_is_still_read(tmp_path):
    from wrprofile.io import read_profile

    p = standard_profile("S1002").resample(EXPORT_SPACING)
    f = tmp_path / "old.csv"
    f.write_text("# profile: old\n# kind: wheel\n# side: left\n# analytic: true\ny_mm,z_mm\n"
                 + "".join(f"{a:.10f},{b:.10f}\n" for a, b in zip(p.y, p.z)))
    back = read_profile(f)
    assert back.name == "old" and back.side == "left" and back.analytic
    assert np.abs(back.z - p.z).max() < 1e-6


def test_no_sidecar_beside_a_device(capsys):
    from pathlib import Path

    write_profile(standard_profile("S1002"), "/dev/null", fmt="csv")
    assert not Path("/dev/null.json").exists()


def test_miniprof_writer_conventions(tmp_path):
    """docs/formats.md §3.2: wheels X = y + 70, Y = z; rails X = -y, Y = -z (Y up, gauge face at +X)."""
    s = standard_profile("S1002")
    f = write_profile(s, tmp_path / "s.whl", spacing=0)
    rows = np.array([r.split() for r in f.read_text().split("\n\n", 1)[1].splitlines()], dtype=float)
    assert np.allclose(rows[:, 0], s.y + 70, atol=1e-9) and np.allclose(rows[:, 1], s.z, atol=1e-9)
    assert "ColumnDef=X,Y" in f.read_text()
    r = standard_profile("60E1")
    f = write_profile(r, tmp_path / "r.ban", spacing=0)
    rows = np.array([x.split() for x in f.read_text().split("\n\n", 1)[1].splitlines()], dtype=float)
    assert np.allclose(rows[:, 0], -r.y, atol=1e-9) and np.allclose(rows[:, 1], -r.z, atol=1e-9)


def test_kpf_writer_convention(tmp_path):
    """docs/formats.md §3.4: Y towards the track centre, Z down, field side first."""
    s = standard_profile("S1002")
    f = write_profile(s, tmp_path / "s.wheel", spacing=0)
    rows = np.array([r.split() for r in f.read_text().splitlines() if not r.startswith("#")], dtype=float)
    assert rows[0, 0] == pytest.approx(-60.0, abs=1e-9) and rows[-1, 0] == pytest.approx(70.0, abs=1e-9)
    assert np.allclose(rows[:, 1], s.z[::-1], atol=1e-9)


def test_simpack_writer_header(tmp_path):
    f = write_profile(standard_profile("60E1"), tmp_path / "r.prr")
    text = f.read_text()
    assert "type    = 0" in text and "units.len.f    = 1000.0" in text and "approx.smooth  = 0.0" in text


def test_extension_of_the_other_kind_is_refused(tmp_path):
    with pytest.raises(ProfileKindError, match="use .whl"):
        write_profile(standard_profile("S1002"), tmp_path / "s.ban")
    with pytest.raises(ProfileKindError, match="use .prr"):
        write_profile(standard_profile("60E1"), tmp_path / "r.prw")


def test_unknown_extension_and_format(tmp_path):
    with pytest.raises(ProfileFormatError, match="extension"):
        write_profile(standard_profile("S1002"), tmp_path / "s.xyz")
    with pytest.raises(ProfileFormatError, match="csv, simpack, kpf, miniprof"):
        write_profile(standard_profile("S1002"), tmp_path / "s.csv", fmt="dxf")
    f = write_profile(standard_profile("S1002"), tmp_path / "s.txt", fmt="simpack")
    assert read_profile(f, fmt="simpack").kind == "wheel"
    assert set(WRITE_EXTENSIONS) == {".csv", ".prw", ".prr", ".wheel", ".rail", ".whl", ".ban"}


def test_write_is_atomic(tmp_path):
    target = tmp_path / "s.csv"
    target.write_text("old content\n")
    with pytest.raises(ProfileFormatError):
        write_profile(standard_profile("S1002"), target, fmt="nope")
    assert target.read_text() == "old content\n"  # untouched by a failed write
    write_profile(standard_profile("S1002"), target)
    assert target.read_text().startswith("y_mm,z_mm\n")
    assert sorted(p.name for p in tmp_path.iterdir()) == ["s.csv", "s.csv.json"]  # no temporary file left


@pytest.mark.parametrize("ext", WHEEL_EXT)
def test_review_11_side_survives_every_writer(tmp_path, shared_data, ext):
    """Review defect 11: ``convert left-wheel-v1-pre-dry.whl x.prw`` read back as a right wheel, no step.

    The side is written where the format has a place (CSV sidecar, MiniProf Side=) and as a
    comment line where it has none (SIMPACK '! side:', KPF '# side:'), and read back.
    """
    left = read_profile(shared_data / "contact" / "left-wheel-v1-pre-dry.whl")
    assert left.side == "left"
    f = write_profile(left, tmp_path / f"lw{ext}")
    back = read_profile(f)
    assert back.side == "left"
    assert any(s.startswith("side: left (") for s in back.provenance.steps)
    rail = write_profile(standard_profile("60E1", side="left"), tmp_path / f"r{RAIL_EXT[WHEEL_EXT.index(ext)]}")
    assert read_profile(rail).side == "left"


@pytest.mark.parametrize("ext", WHEEL_EXT)
def test_header_facts_survive_every_writer(tmp_path, shared_data, ext):
    # identifiers, diameter and the measurement date: under MiniProf's own keys, in the CSV
    # sidecar, and as '! fact NAME: VALUE' / '# fact NAME: VALUE' lines in SIMPACK and KPF
    w = read_profile(shared_data / "contact" / "left-wheel-v1-pre-dry.whl")
    facts = dict(w.provenance.facts)
    assert facts["measured_at"] == "2015-07-08T10:01:22" and facts["stock"] == "Talent"
    assert facts["wheel_diameter_mm"] == "719.1924"
    back = read_profile(write_profile(w, tmp_path / f"lw{ext}"))
    got = dict(back.provenance.facts)
    assert got.pop("side", "L") == "L"  # only MiniProf has a key for it; the others write the profile's side
    assert got == {k: v for k, v in facts.items() if k != "side"} and back.side == "left"
    # a date without a time stays one (no midnight added), and other ISO spellings come back as one
    from dataclasses import replace

    for given, kept in (("2015-07-08", "2015-07-08"), ("20150708", "2015-07-08"),
                        ("2015-07-08 10:01", "2015-07-08T10:01:00")):
        d = replace(w, provenance=replace(w.provenance, facts=(("measured_at", given),)))
        assert read_profile(write_profile(d, tmp_path / f"d{ext}")).provenance.fact("measured_at") == kept, given
    # a profile without facts writes none (a standard wheel: no measurement date invented)
    s = read_profile(write_profile(standard_profile("S1002"), tmp_path / f"s{ext}"))
    assert s.provenance.fact("measured_at") is None and s.provenance.fact("stock") is None


@pytest.mark.parametrize("ext", RAIL_EXT)
@pytest.mark.parametrize("lam", [0.0, 0.5, "gcv", None])
def test_review_11_smoothing_survives_every_writer(tmp_path, shared_data, ext, lam):
    """Review defect 11: an interpolated rail came back auto-smoothed through .ban and .rail.

    Every writer now records the smoothing (CSV header, SIMPACK approx.smooth = 0 or a
    '! smoothing:' comment, KPF '# smoothing:' comment, MiniProf Smoothing= key).
    """
    p = read_profile(shared_data / "contact" / "avg_HR.BAN", smoothing=lam)
    back = read_profile(write_profile(p, tmp_path / f"r{ext}"))
    assert back.smoothing == lam
    assert back.smoothing_description.split(";")[0] == p.smoothing_description.split(";")[0]


def test_review_11_standard_profiles_come_back_interpolated(tmp_path):
    """An analytic profile is interpolated; formats that cannot say "analytic" carry smoothing 0."""
    for ext in RAIL_EXT[1:]:
        back = read_profile(write_profile(standard_profile("60E1"), tmp_path / f"r{ext}"))
        assert back.smoothing == 0.0, ext


def test_review_11_a_file_without_side_says_the_default(tmp_path):
    s = standard_profile("S1002")
    f = tmp_path / "plain.csv"
    f.write_text("".join(f"{a:.10f},{b:.10f}\n" for a, b in zip(s.y[::4], s.z[::4])))
    p = read_profile(f)
    assert p.side == "right" and any(x.startswith("side: right (the default") for x in p.provenance.steps)
