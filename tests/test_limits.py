"""EN 15313 maintenance limits and plausibility flags (issue 8 item 6, issue 12 item 2)."""

from __future__ import annotations

import json
import math

import pytest

from wrprofile.cli import main
from wrprofile.errors import SetupError
from wrprofile.limits import EN15313, Limit, check_measures, limit_set, plausibility_flags, read_limits

S1002 = {"Sh": 28.0, "Sd": 32.5, "qR": 10.794}


@pytest.mark.parametrize("diameter, sd_lower, sh_lower", [(920, 22.0, 27.5), (840, 22.0, 27.5), (800, 25.0, 27.5),
                                                          (719, 27.5, 29.5), (600, 27.5, 31.5), (330, 27.5, 31.5)])
def test_en15313_bands_by_diameter(diameter, sd_lower, sh_lower):
    c = check_measures(S1002, diameter)
    assert c["Sd"].limit.lower == sd_lower and c["Sd"].limit.upper == 33.0
    assert c["Sh"].limit.lower == sh_lower and c["Sh"].limit.upper == 36.0
    assert c["qR"].limit.lower == 6.5 and c["qR"].limit.upper is None
    assert all(lim.confirmed is False and "EN 15313" in lim.clause for lim in EN15313.limits)


def test_new_s1002_passes_and_worn_wheels_fail():
    assert all(c.ok for c in check_measures(S1002, 920).values())
    assert plausibility_flags(S1002, 920) == ()
    c = check_measures({"Sh": 36.5, "Sd": 21.9, "qR": 6.4}, 920)
    assert [c[m].ok for m in ("Sh", "Sd", "qR")] == [False, False, False]
    assert check_measures({"Sh": 36.0, "Sd": 22.0, "qR": 6.5}, 920)["Sd"].ok  # bounds inclusive
    # Sh 29 is fine on a 920 mm wheel, below the limit on a 700 mm one
    assert check_measures({"Sh": 29.0}, 920)["Sh"].ok and not check_measures({"Sh": 29.0}, 700)["Sh"].ok
    assert check_measures({"Sh": None}, 920)["Sh"].ok is None
    assert check_measures(S1002, 200)["Sd"].limit is None  # below the standard's 330 mm


def test_flags_name_value_limit_and_source():
    f = plausibility_flags({"Sh": 27.9, "Sd": 36.16, "qR": 9.1}, 920, tan_gamma_e=1.39, flange_contact_y=0.6)
    assert len(f) == 3
    assert f[0].startswith("Sd 36.16 mm outside 22 <= Sd <= 33 mm") and "EN 15313" in f[0] and "unconfirmed" in f[0]
    assert "equivalent conicity 1.390 above 1" in f[1]
    assert "flange contact from y = +0.60 mm" in f[2]
    assert plausibility_flags(S1002, 920, tan_gamma_e=0.99, flange_contact_y=1.01) == ()
    assert plausibility_flags(S1002, 920, tan_gamma_e=math.nan, flange_contact_y=math.nan) == ()


def test_user_limits_csv(tmp_path):
    p = tmp_path / "house.csv"
    p.write_text("measure,lower,upper,d_min,d_max,clause\nSd,30,33,,,rule 1\nqR,7,,,,rule 2\n")
    ls = limit_set(str(p))
    assert ls is not EN15313 and ls.name == "house"
    c = check_measures({"Sd": 29.9, "qR": 7.2, "Sh": 30}, 920, ls)
    assert c["Sd"].ok is False and c["qR"].ok is True and c["Sh"].limit is None
    assert "rule 1" in c["Sd"].message() and "unconfirmed" not in c["Sd"].message()
    assert limit_set("en15313") is EN15313
    for text, match in [("measure,lower\nSd,1\n", "measure,lower,upper"), ("measure,lower,upper\nXX,1,2\n", "XX"),
                        ("measure,lower,upper\nSd,a,2\n", "not a number"), ("measure,lower,upper\nSd,3,2\n", "lower 3"),
                        ("measure,lower,upper\n", "no limits"), ("measure,lower,upper\nSd,,\n", "lower or an upper")]:
        p.write_text(text)
        with pytest.raises(SetupError, match=match):
            read_limits(p)
    with pytest.raises(SetupError, match="neither a known set"):
        limit_set("EN99")
    with pytest.raises(SetupError):
        Limit("Sd", 1.0, 2.0, 500.0, 400.0)


def test_user_limits_yaml(tmp_path):
    pytest.importorskip("yaml")
    p = tmp_path / "house.yaml"
    p.write_text("name: house rules\nlimits:\n  - {measure: Sd, lower: 30, upper: 33, clause: rule 1}\n"
                 "  - measure: qR\n    lower: 7\n  - {measure: Sh, upper: 36, d_min: 840, d_max: .inf}\n")
    ls = limit_set(str(p))
    assert ls.name == "house rules" and len(ls.limits) == 3
    c = check_measures({"Sd": 29.9, "qR": 7.2, "Sh": 37}, 920, ls)
    assert c["Sd"].ok is False and c["qR"].ok is True and c["Sh"].ok is False
    assert "rule 1" in c["Sd"].message() and c["qR"].limit.clause == "user limits house.yaml"
    assert check_measures({"Sh": 37}, 700, ls)["Sh"].limit is None  # below d_min
    # the same set as the CSV of the same rules
    csv_ = tmp_path / "house.csv"
    csv_.write_text("measure,lower,upper,d_min,d_max,clause\nSd,30,33,,,rule 1\nqR,7,,,,\nSh,,36,840,inf,\n")
    assert [(x.measure, x.lower, x.upper, x.d_min, x.d_max) for x in read_limits(csv_).limits] == \
        [(x.measure, x.lower, x.upper, x.d_min, x.d_max) for x in ls.limits]
    (tmp_path / "list.yml").write_text("- {measure: Sd, lower: 22}\n")
    assert limit_set(str(tmp_path / "list.yml")).name == "list"
    for text, match in [("limits: [{measure: Sd, lower: a}]", "not a number"),
                        ("limits: [{measure: Sd, lower: 3, upper: 2}]", "lower 3"),
                        ("limits: [{measure: Sd, lowr: 3}]", "unknown key"),
                        ("limits: [{measure: XX, lower: 1}]", "XX"),
                        ("limits: []", "no limits"),
                        ("limit: [{measure: Sd, lower: 1}]", "'limits:'"),
                        ("limits: {measure: Sd}", "must be a list"),
                        ("limits: [{measure: Sd, lower: true}]", "not a number"),
                        ("limits: [measure: Sd\n  - x", "not valid YAML at line")]:
        p.write_text(text)
        with pytest.raises(SetupError, match=match):
            read_limits(p)


def test_limits_files_refuse_what_would_be_silently_wrong(tmp_path):
    pytest.importorskip("yaml")
    csv_, yml = tmp_path / "h.csv", tmp_path / "h.yaml"
    cases = [
        (csv_, "measure,lower,upper,dmin\nSd,22,33,840\n", r"unknown column\(s\) \['dmin'\]"),
        (csv_, "measure,lower,upper\nSd,22,33,840\n", "data row 1 has more cells than the header"),
        (csv_, "measure,lower,upper,d_min,d_max\nSd,22,33,,\nSd,25,33,760,840\n",
         "data rows 1 and 2 both bound Sd for wheel diameters 760-840 mm"),
        (yml, "limits:\n  - {measure: Sd, lower: 22}\n  - {measure: Sd, lower: 25, d_min: 760}\n",
         "entries 1 and 2 both bound Sd"),
        (yml, "limits:\n  - {measure: Sd, lower: 1, lower: 30}\n", "the key 'lower' appears twice"),
        (yml, "limits: []\nlimits: [{measure: Sd, lower: 1}]\n", "the key 'limits' appears twice"),
        (yml, "limits:\n  - {measure: Sd, lower: 1:40}\n", r"entry 1: lower '1:40' is not a number"),
        (yml, "limits:\n  - {measure: Sd, lower: 0x16}\n", "is not a number"),
        (yml, "limits:\n  - {lower: 22}\n", "entry 1 has no measure"),
        (yml, "limits:\n  - {measure: sd, lower: 22}\n", "did you mean Sd"),
        (yml, "limits:\n  - {measure: Sd, lower: 22, clause: [a, b]}\n", "clause must be one value"),
        (yml, "measure,lower,upper\nSd,22,33\n", r"name it \.csv"),
        (yml, "limits:\n  - 5\n", "entry 1 is '5', not a mapping"),
    ]
    for f, text, match in cases:
        f.write_text(text)
        with pytest.raises(SetupError, match=match):
            read_limits(f)
    # what is fine: a byte-order mark (Excel's CSV UTF-8), infinite bounds as no bound, YAML null
    csv_.write_bytes("\ufeffmeasure,lower,upper\nSd,22,inf\n".encode("utf-8"))
    (lim,) = read_limits(csv_).limits
    assert lim.measure == "Sd" and lim.lower == 22 and lim.upper is None
    yml.write_text("limits:\n  - {measure: Sd, lower: -.inf, upper: 33, d_max: .inf, clause: ~}\n")
    (lim,) = read_limits(yml).limits
    assert lim.lower is None and lim.upper == 33 and lim.d_max == math.inf and lim.clause == "user limits h.yaml"
    with pytest.raises(SetupError, match="no such file"):
        limit_set(str(tmp_path / "missing.yaml"))
    with pytest.raises(SetupError, match="cannot read the limits file"):
        read_limits(tmp_path)


def test_yaml_limits_without_pyyaml_say_what_to_install(tmp_path, monkeypatch):
    import builtins

    real = builtins.__import__

    def no_yaml(name, *a, **k):
        if name == "yaml":
            raise ImportError("no yaml")
        return real(name, *a, **k)

    monkeypatch.setattr(builtins, "__import__", no_yaml)
    p = tmp_path / "house.yaml"
    p.write_text("limits: [{measure: Sd, lower: 22}]\n")
    with pytest.raises(SetupError, match=r"needs PyYAML: pip install 'wrprofile\[yaml\]'.*or give the limits as CSV"):
        read_limits(p)


def test_the_sd_36_wheel_is_flagged_in_the_profile_summary(shared_data, capsys):
    f = str(shared_data / "contact" / "left-wheel-v1-pre-dry.whl")
    assert main(["profile", f]) == 0
    out = capsys.readouterr().out
    # the header's diameter (719 mm) chooses the band: Sd 27.5-33 and Sh 29.5-36 mm
    assert "flag: Sd 36.16 mm outside 27.5 <= Sd <= 33 mm" in out and "D = 719.192 mm" in out
    assert "flag: Sh 27.90 mm outside 29.5 <= Sh <= 36 mm" in out
    assert main(["profile", f, "--json"]) == 0
    d = json.loads(capsys.readouterr().out)
    assert len(d["flags"]) == 2 and all("EN 15313" in x for x in d["flags"])
    assert main(["profile", "S1002", "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["flags"] == []
