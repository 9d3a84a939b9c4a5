"""Readers on the real files of ../shared/data (read in place) and on synthetic files.

Sources: ../shared/data/contact/README.md (what each CONTACT file is),
docs/formats.md §3 (formats and their conventions), §2.4 (MBench S1002 is S1002
after its own options), §3.6 (MBench UIC60 .ban and .prr are the same data);
../shared/data/en15302_2008/README.md (profiles with z up).
"""

from __future__ import annotations

import re

import numpy as np
import pytest

from wrprofile import measures
from wrprofile.errors import ConventionError, ProfileKindError
from wrprofile.io import load_profile, read_profile, read_profiles
from wrprofile.standards import standard_profile

#: Kind of every file of ../shared/data/contact (README there; SNX00500.mpt inspected: two rail-head parts).
CONTACT_KINDS = {
    "Car7216_0001r.whl": ["wheel"],
    "MBench_S1002_v3.prw": ["wheel"],
    "MBench_UIC60_v3.ban": ["rail"],
    "MBench_UIC60_v3.prr": ["rail"],
    "SNX00500.mpt": ["rail", "rail"],
    "avg_HR.BAN": ["rail"],
    "avg_wheel.whl": ["wheel"],
    "circ_r100.prw": ["wheel"],
    "circ_r300.prr": ["rail"],
    "left-wheel-v1-pre-dry.whl": ["wheel"],
    "uic60_true.prr": ["rail"],
}


@pytest.fixture(scope="module")
def contact(shared_data):
    return shared_data / "contact"


def test_contact_folder_has_exactly_the_listed_profile_files(contact):
    found = {p.name for p in contact.iterdir() if p.suffix.lower() not in (".md",)}
    assert found == set(CONTACT_KINDS)


@pytest.mark.parametrize("name", sorted(n for n in CONTACT_KINDS if n != "SNX00500.mpt"))
def test_contact_file_read_and_classified(contact, name):
    p = read_profile(contact / name)
    assert p.kind == CONTACT_KINDS[name][0]
    assert p.n_points >= 100
    assert np.all(np.diff(p.y[[0, -1]]) > 0)  # canonical order
    steps = " | ".join(p.provenance.steps)
    assert "kind:" in steps and "vertical:" in steps and "lateral:" in steps
    if p.kind == "wheel":
        assert float(p.z_at(0.0)) == pytest.approx(0.0, abs=1e-6)  # tread reference
    else:
        assert float(p.z.min()) >= -0.01 and measures.highest_point(p)[1] == pytest.approx(0.0, abs=1e-6)


def test_snx00500_mpt_two_rail_parts_classified_without_alignment(contact):
    parts = read_profiles(contact / "SNX00500.mpt", align=False)
    assert [p.kind for p in parts] == CONTACT_KINDS["SNX00500.mpt"]
    assert [p.n_points for p in parts] == [4285, 4598]
    # MiniProf rail convention (Y up) confirmed by the shape of both parts
    assert all("z = -Y" in " ".join(p.provenance.steps) for p in parts)
    first = read_profile(contact / "SNX00500.mpt", align=False)
    assert np.array_equal(first.y, parts[0].y) and "part 1" in " ".join(first.provenance.steps)
    second = read_profile(contact / "SNX00500.mpt", align=False, part=2)
    assert np.array_equal(second.y, parts[1].y)


@pytest.mark.slow
def test_snx00500_mpt_aligned(contact):
    parts = read_profiles(contact / "SNX00500.mpt")
    for p in parts:
        assert measures.highest_point(p)[1] == pytest.approx(0.0, abs=1e-6)


def test_mpt_cad_lines_used_when_points_are_missing(contact, tmp_path):
    """MPDn=L x1 y1 x2 y2 entities chained into points agree with the file's own points (4 decimals)."""
    text = (contact / "SNX00500.mpt").read_text()
    info = text.split("[Profile1Info]")[1].split("[Profile1Points]")[0]
    f = tmp_path / "cad.mpt"
    f.write_text("[FileInfo]\nProgramName=test\n\n[Profile1Info]" + info)
    cad = read_profile(f, align=False)
    pts = read_profile(contact / "SNX00500.mpt", align=False)
    assert "CAD line entities chained" in " ".join(cad.provenance.steps)
    n_lines = len(re.findall(r"^MPD\d+=L", info, flags=re.M))
    assert cad.n_points == n_lines + 1
    from shapely import LineString, Point

    line = LineString(np.column_stack((cad.y, cad.z)))
    d = max(line.distance(Point(a, b)) for a, b in zip(pts.y[::10], pts.z[::10]))
    assert d < 5e-4  # the points are the CAD outline rounded to 1e-4 mm


def test_measured_wheels_plausible_measures_recomputed_from_points(contact):
    """docs/formats.md §3.2: header Sd/Sh/qR are metadata; the points give Sh ~ 28, Sd ~ 30.1 / 33.1."""
    expected_sd = {"avg_wheel.whl": 30.1, "Car7216_0001r.whl": 33.1, "left-wheel-v1-pre-dry.whl": 36.14}
    for name, sd in expected_sd.items():
        m = measures.wheel_measures(read_profile(contact / name))
        assert 25.0 <= m.flange_height <= 38.0, name
        assert 20.0 <= m.flange_thickness <= 37.0, name
        assert m.flange_thickness == pytest.approx(sd, abs=0.15), name
        assert math_deg(m.max_flange_angle) < 90.0, name


def math_deg(a):
    return float(np.degrees(a))


def test_car7216_header_measures_are_not_used(contact):
    p = read_profile(contact / "Car7216_0001r.whl")
    m = measures.wheel_measures(p)
    steps = " ".join(p.provenance.steps)
    assert "32.58/37.11/14.71" in steps and "metadata only" in steps
    assert abs(m.flange_height - 37.11) > 5 and abs(m.flange_thickness - 32.58) > 0.3
    assert m.flange_height == pytest.approx(27.8, abs=0.3) and m.flange_thickness == pytest.approx(33.1, abs=0.15)
    assert "stitch repair" in steps  # the seam at the flange tip (rows 212-214) is repaired and reported


def test_mbench_s1002_after_its_options_is_s1002(contact):
    """docs/standards.md §1.1: mirror.y = 1, inversion = 1, units.len.f = 1000 give S1002 (max 4.7e-6 mm)."""
    p = read_profile(contact / "MBench_S1002_v3.prw")
    steps = " ".join(p.provenance.steps)
    assert "mirror.y = 1" in steps and "inversion = 1" in steps
    s = standard_profile("S1002")
    # normal distance of the file's points to the exact S1002 definition (first order in the offset)
    from wrprofile.standards import s1002_slope, s1002_z

    d = np.abs(p.z - s1002_z(p.y)) / np.sqrt(1.0 + s1002_slope(p.y) ** 2)
    assert d.max() <= 1e-4
    assert measures.compare_profiles(p, s).max_distance <= 1e-4


def test_mbench_uic60_ban_equals_prr(contact):
    """docs/standards.md §1.2: the .ban is the .prr written by CONTACT (X -> -y, 19 points masked with ")."""
    ban = read_profile(contact / "MBench_UIC60_v3.ban")
    prr = read_profile(contact / "MBench_UIC60_v3.prr")
    assert ban.n_points == 476 and prr.n_points == 495
    from scipy.spatial import cKDTree

    d, _ = cKDTree(np.column_stack((prr.y, prr.z))).query(np.column_stack((ban.y, ban.z)))
    assert d.max() < 1e-6  # every .ban point is a .prr point, after both conversions and alignments
    assert "contrary to the MiniProf rail convention" in " ".join(ban.provenance.steps)  # Y down in this file
    assert measures.compare_profiles(ban, prr).max_distance < 1e-6


@pytest.mark.parametrize("name,radius,half", [("circ_r100.prw", 100.0, 45.0), ("circ_r300.prr", 300.0, 200.0)])
def test_circular_profiles_lateral_radius(contact, name, radius, half):
    """CONTACT's circular test profiles: convex lateral radius 100 / 300 mm over the interior.

    The points carry 6 decimals; pointwise, an interpolating spline (the file's
    approx.smooth = 0) turns that rounding into a 3.5 % curvature noise at 0.1 mm spacing.
    The default curvature of point data is taken over a 4 mm window (Profile.curvature),
    which meets 0.5 % with the file read as it is; an explicit smoothing does too.
    """
    p = read_profile(contact / name)
    y = np.linspace(-half, half, 401)
    r = p.lateral_radius(y)
    assert np.abs(r / radius - 1).max() < 0.005
    p = read_profile(contact / name, smoothing=1.0)
    y = np.linspace(-half, half, 401)
    r = p.lateral_radius(y)
    assert np.abs(r / radius - 1).max() < 0.005


def test_en15302_profiles_z_up_detected_and_converted(shared_data):
    folder = shared_data / "en15302_2008" / "profiles"
    for f in sorted(folder.glob("wheel_*.csv")):
        p = read_profile(f)
        steps = " ".join(p.provenance.steps)
        assert p.kind == "wheel" and "z = -z" in steps and "contrary to the CSV default" in steps
        m = measures.wheel_measures(p)
        assert m.flange_height == pytest.approx(28.0, abs=0.01)  # S1002-like wheels (README there)
        assert 32.4 < m.flange_thickness < 33.1
    rail = read_profile(folder / "rail_A.csv", align=False)
    assert rail.kind == "rail" and "z = -z" in " ".join(rail.provenance.steps)
    assert rail.y[0] == pytest.approx(-32.5) and rail.z[0] == pytest.approx(14.0)  # origin kept with align=False


def test_left_wheel_side_from_the_miniprof_header(contact):
    p = read_profile(contact / "left-wheel-v1-pre-dry.whl")
    assert p.side == "left" and "Side=L" in " ".join(p.provenance.steps)
    assert read_profile(contact / "left-wheel-v1-pre-dry.whl", side="right").side == "right"


def test_load_profile_kind_check(contact):
    with pytest.raises(ProfileKindError, match="a rail given where a wheel is expected"):
        load_profile(str(contact / "avg_HR.BAN"), kind="wheel")
    with pytest.raises(ProfileKindError, match="a wheel given where a rail is expected"):
        load_profile("S1002", kind="rail")
    assert load_profile("UIC60", kind="rail").name == "60E1"
    assert load_profile(str(contact / "avg_wheel.whl"), kind="wheel").kind == "wheel"


# ---------------------------------------------------------------------------- synthetic formats
def _write_rows(path, header, rows):
    path.write_text(header + "".join(" ".join(f"{v:.10f}" for v in r) + "\n" for r in rows))
    return path


def test_gensys_kpf_wheel_convention(tmp_path):
    """docs/formats.md §3.4: GENSYS Y towards the track centre (flange at +Y), Z down: y = -Y."""
    s = standard_profile("S1002")
    f = _write_rows(tmp_path / "s1002.wheel", "# S1002 in GENSYS axes, field side first\n",
                    zip(-s.y[::-1], s.z[::-1]))
    p = read_profile(f)
    assert p.kind == "wheel" and "y = -Y" in " ".join(p.provenance.steps)
    assert np.abs(p.y - s.y).max() < 1e-9 and np.abs(p.z - s.z).max() < 1e-9


def test_vampire_both_sides(tmp_path):
    """docs/formats.md §3.5 (medium-low confidence): four columns, left = (-col1, col2), right = (col3, col4),
    wheel y from the wheelset centre: y_local = y - FLANGEBACK/2 - tread datum."""
    s = standard_profile("S1002")
    ys, zs = s.y[::4], s.z[::4]
    rows = zip(-(ys + 750.0), -zs, ys + 750.0, -zs)  # z written upwards: the flange decides
    head = "WHEELPROFILE\nS1002 test wheel pair\nTREADDATUM EUROPEAN\nFLANGEBACK 1360\n"
    f = _write_rows(tmp_path / "pair.whe", head, rows)
    left, right = read_profiles(f)
    assert (left.side, right.side) == ("left", "right")
    for p in (left, right):
        assert p.kind == "wheel"
        assert np.abs(p.y - ys).max() < 1e-6 and np.abs(p.z - zs).max() < 1e-6
    assert read_profile(f).side == "right" and read_profile(f, side="left").name.endswith("left")


def test_vampire_rail_z_up(tmp_path):
    r = standard_profile("60E1")
    y, z = r.y[::3], r.z[::3]
    rows = zip(-(y + 753.5), -z, y + 753.5, -z)
    f = _write_rows(tmp_path / "r.rai", "RAILPROFILE\n60E1 test\nGAUGEPOINT EUROPEAN\nGAUGE 1435\n", rows)
    p = read_profile(f)
    assert p.kind == "rail" and np.abs(p.y - y).max() < 1e-5 and np.abs(p.z - z).max() < 1e-6


def test_simpack_all_options_in_the_documented_order(tmp_path):
    """read_simpack.m order: min distance, shifts, rotation, y-bounds, z-clip, mirror y, mirror z, inversion, units."""
    s = standard_profile("S1002")
    y, z = s.y[::5] / 1000.0, s.z[::5] / 1000.0  # metres
    a = 0.01
    # build the raw data so that the options bring it back: raw = R(-a) (mirror(S1002) - shift)
    ym, zm = -y[::-1], -z[::-1]  # undo inversion, mirror y, mirror z (applied last, in reverse)
    c, sn = np.cos(-a), np.sin(-a)  # undo the rotation (applied after the shifts), then the shifts
    yr, zr = ym * c - zm * sn, ym * sn + zm * c
    rows = list(zip(yr - 0.002, zr + 0.001))
    rows.insert(3, (rows[2][0] + 1e-9, rows[2][1]))  # too close in y: removed by point.dist.min
    far = 0.09  # a point at y = 0.09 m after shift and rotation: removed by bound.y.max = 0.075
    rows.append((far * np.cos(-a) - 0.002, far * np.sin(-a) + 0.001))
    body = "\n".join(f"    {u:.12e} {w:.12e}" for u, w in rows)
    text = f"""header.begin
  version = 1
  type = 1
header.end
spline.begin
  point.dist.min = 1e-7
  shift.y = 0.002
  shift.z = -0.001
  rotate = {a * 1000}
  units.ang.f = 1000
  bound.y.min = -1
  bound.y.max = 0.075
  bound.z.min = -1
  bound.z.max = 1
  mirror.y = 1
  mirror.z = 1
  inversion = 1
  units.len.f = 1
  point.begin
{body}
  point.end
spline.end
"""
    f = tmp_path / "opts.prw"
    f.write_text(text)
    p = read_profile(f, align=False)
    steps = " ".join(p.provenance.steps)
    for key in ("point.dist.min", "shift.y", "rotate", "bound.y", "mirror.y", "mirror.z", "inversion",
                "units.len.f = 1 per metre"):
        assert key in steps, key
    assert p.n_points == y.size
    assert np.abs(p.y - y * 1000).max() < 1e-6 and np.abs(p.z - z * 1000).max() < 1e-6


def test_csv_header_declares_the_convention(tmp_path):
    s = standard_profile("S1002")
    f = tmp_path / "up.csv"
    f.write_text("# kind: wheel\n# convention: +y field side, +z up\ny_mm,z_mm\n"
                 + "".join(f"{a:.8f},{-b:.8f}\n" for a, b in zip(s.y[::4], s.z[::4])))
    p = read_profile(f)
    assert "as the CSV header (+z up) says" in " ".join(p.provenance.steps)
    assert p.z.max() == pytest.approx(28.0, abs=1e-3)


def test_csv_header_contradicted_by_the_points_is_a_convention_error(tmp_path):
    s = standard_profile("S1002")
    f = tmp_path / "wrong.csv"
    f.write_text("# convention: +y field side, +z down\ny_mm,z_mm\n"
                 + "".join(f"{a:.8f},{-b:.8f}\n" for a, b in zip(s.y[::4], s.z[::4])))
    with pytest.raises(ConventionError, match="upside down"):
        read_profile(f)


def test_simpack_z_bounds_clip_and_inactive_bounds_are_ignored():
    from wrprofile.io.simpack import apply_spline_options

    y = np.linspace(-1, 1, 11)
    z = np.linspace(-2, 2, 11)
    w = np.ones(11)
    _, zc, _, steps, _ = apply_spline_options(y, z, w, {"bound.z.min": -1.0, "bound.z.max": 1.5})
    assert zc.min() == -1.0 and zc.max() == 1.5 and "clipped" in steps[0]
    # CONTACT's files carry min > max (1 / 0): no bound
    y2, z2, _, steps, _ = apply_spline_options(y, z, w, {"bound.y.min": 1.0, "bound.y.max": 0.0,
                                                         "bound.z.min": 1.0, "bound.z.max": 0.0})
    assert np.array_equal(y2, y) and np.array_equal(z2, z) and steps == []


def test_csv_semicolons_with_decimal_commas(tmp_path):
    s = standard_profile("S1002")
    f = tmp_path / "excel.csv"
    f.write_text("y;z\n" + "".join(f"{a:.6f};{b:.6f}\n".replace(".", ",") for a, b in zip(s.y[::4], s.z[::4])))
    p = read_profile(f)
    assert np.abs(p.y - s.y[::4]).max() < 1e-5 and p.kind == "wheel"


def test_review_13_csv_step_names_a_column_header_without_metadata(tmp_path):
    """Review defect 13: a file with a ``y_mm,z_mm`` line was reported as "plain columns without header"."""
    s = standard_profile("S1002")
    rows = "".join(f"{a:.10f},{b:.10f}\n" for a, b in zip(s.y[::4], s.z[::4]))
    named, plain, meta = tmp_path / "named.csv", tmp_path / "plain.csv", tmp_path / "meta.csv"
    named.write_text("y_mm,z_mm\n" + rows)
    plain.write_text(rows)
    meta.write_text("# kind: wheel\ny_mm,z_mm\n" + rows)
    assert read_profile(named).provenance.steps[1].startswith("read column header y_mm,z_mm, no '#' metadata, ")
    assert read_profile(plain).provenance.steps[1].startswith("read plain columns without header, ")
    assert read_profile(meta).provenance.steps[1].startswith("read canonical CSV with '# key: value' header, ")


# ---------------------------------------------------------------------------- header facts
def test_measurement_date_is_read_day_first():
    from wrprofile.io.miniprof import measured_at

    assert measured_at("08/07/2015", "10:01:22") == "2015-07-08T10:01:22"  # MiniProf: dd/mm/yyyy
    assert measured_at("26/08/2014") == "2014-08-26"
    assert measured_at("8.7.2015", "9:05") == "2015-07-08T09:05:00"
    assert measured_at("2015-07-08", "10:01") == "2015-07-08T10:01:00"
    assert measured_at("08/07/2015 10:01:22") == measured_at("2015-07-08T10:01:22") == "2015-07-08T10:01:22"
    for bad in ("07/13/2015", "31/06/2015", "2015", "", None, "08/07/15", "08/07.2015", "٠٨/٠٧/٢٠١٥"):
        assert measured_at(bad) is None
    for bad_time in ("25:00", "10:01:22 PM", "10.01.22", "bad", "10:61"):  # the date kept, without a time
        assert measured_at("08/07/2015", bad_time) == "2015-07-08"


def test_a_date_that_is_not_one_is_left_out_with_a_warning(tmp_path, shared_data):
    text = (shared_data / "contact" / "left-wheel-v1-pre-dry.whl").read_text(encoding="latin-1")
    assert "Date=08/07/2015" in text
    f = tmp_path / "w.whl"
    f.write_text(text.replace("Date=08/07/2015", "Date=07/13/2015"), encoding="latin-1")
    p = read_profile(f)
    assert p.provenance.fact("measured_at") is None and p.provenance.fact("stock") == "Talent"
    warn = [s for s in p.provenance.steps if s.startswith("warning: header Date=")]
    assert len(warn) == 1 and "'07/13/2015'" in warn[0] and "dd/mm/yyyy" in warn[0]
    f.write_text(text.replace("Time=10:01:22", "Time=10:01:22 PM"), encoding="latin-1")
    p = read_profile(f)
    assert p.provenance.fact("measured_at") == "2015-07-08"
    assert any(s.startswith("warning: header Time='10:01:22 PM' is not hh:mm[:ss]") for s in p.provenance.steps)


def test_files_written_by_older_wrprofile_carry_no_measurement_date(tmp_path, shared_data):
    # wrprofile before MeasuredAt= stamped the time of writing as Date/Time: not a measurement date
    text = (shared_data / "contact" / "left-wheel-v1-pre-dry.whl").read_text(encoding="latin-1")
    f = tmp_path / "old.whl"
    f.write_text(text.replace("ProgramName=MiniProf for Windows", "ProgramName=wrprofile"), encoding="latin-1")
    p = read_profile(f)
    assert p.provenance.fact("measured_at") is None and p.provenance.fact("stock") == "Talent"
    assert any("the time of writing, not of a measurement" in s for s in p.provenance.steps)


def test_a_measured_at_key_that_is_not_iso_falls_back_to_date_and_time(tmp_path, shared_data):
    text = (shared_data / "contact" / "left-wheel-v1-pre-dry.whl").read_text(encoding="latin-1")
    f = tmp_path / "m.whl"
    f.write_text(text.replace("Time=10:01:22", "Time=10:01:22\nMeasuredAt=09/07/2015"), encoding="latin-1")
    p = read_profile(f)
    assert p.provenance.fact("measured_at") == "2015-07-08T10:01:22"
    assert any("MeasuredAt='09/07/2015' is not an ISO 8601 date" in s for s in p.provenance.steps)


def test_the_parts_of_a_multi_part_file_carry_its_date(shared_data):
    parts = read_profiles(shared_data / "contact" / "SNX00500.mpt")
    assert [p.provenance.fact("measured_at")[:10] for p in parts] == ["2022-09-18"] * 2


def test_a_fact_with_a_line_break_cannot_add_lines_to_a_written_file(tmp_path, shared_data):
    from dataclasses import replace

    from wrprofile.io import write_profile

    w = read_profile(shared_data / "contact" / "left-wheel-v1-pre-dry.whl")
    bad = (("stock", "x\n1.0 2.0"), ("wheel_id", "y\nDate=01/01/2000"), ("vehicle", "z\n! side: right\n# side: right"),
           ("measured_at", "2015-07-08T10:01:22"))
    w = replace(w, provenance=replace(w.provenance, facts=bad, steps=w.provenance.steps + ("a\nb",)))
    for ext in (".whl", ".prw", ".wheel", ".csv"):
        back = read_profile(write_profile(w, tmp_path / f"w{ext}"))
        assert back.n_points == w.n_points and back.side == "left", ext
        assert back.provenance.fact("measured_at") == "2015-07-08T10:01:22", ext
        assert back.provenance.fact("stock") == "x 1.0 2.0", ext
