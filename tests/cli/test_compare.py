"""pfwheel compare (issue 12, part 2) on records of known models.

Synthetic drop records (pfw_ident_tool: an LSDOF impulse response after a
6 in fall, with noise and the engine's lines) stand for simulated drops:
ensembles of 5 at two measured conditions, laid out as a sweep's output
(points/NAME/drop_NN/record.csv). Their models are known, so what compare
reports can be checked against the thesis's table by hand: at 90 % and
131 rpm records of the table's own zeta and fd give a near-zero score, at
90 % and 0 rpm records of a lighter, stiffer model give the errors and the
score of that model. Run by ctest with PFWHEEL and PFW_IDENT_TOOL set.
"""
import json
import math
import os
import subprocess

import pytest

PFWHEEL = os.environ.get("PFWHEEL", "pfwheel")
TOOL = os.environ.get("PFW_IDENT_TOOL", "pfw_ident_tool")
SRC = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
MEASURED = os.path.join(SRC, "configs", "measured", "rdt_parameters.csv")


def make_record(path, fn_hz, zeta, seed, rpm, fill):
    path.parent.mkdir(parents=True, exist_ok=True)
    subprocess.run([TOOL, "make", str(path), str(fn_hz), str(zeta), str(seed), "3.0"], check=True)
    text = path.read_text()
    text = text.replace("# rpm = 0\n", f"# rpm = {rpm}\n").replace("# fill_pct = 90\n", f"# fill_pct = {fill}\n")
    path.write_text("# status = completed\n" + text)


def compare(args):
    return subprocess.run([PFWHEEL, "compare", *args], capture_output=True, text=True)


@pytest.fixture(scope="module")
def sweep(tmp_path_factory):
    out = tmp_path_factory.mktemp("cmp") / "sweep"
    # 90 % 131 rpm: the table's zeta 0.0269 and fd 3.9859 Hz (fn = fd / sqrt(1 - zeta^2)).
    fn131 = 3.9859 / math.sqrt(1 - 0.0269 ** 2)
    for i in range(5):
        make_record(out / "points" / "p131" / f"drop_{i:02d}" / "record.csv", fn131, 0.0269, 11 + i, 131, 90)
        # 90 % 0 rpm: zeta 0.2 at fn 6 Hz where the table has 0.9156 and 3.63 Hz.
        make_record(out / "points" / "p000" / f"drop_{i:02d}" / "record.csv", 6.0, 0.2, 21 + i, 0, 90)
    # A drop of no measured condition, and one that did not complete.
    make_record(out / "points" / "p_other" / "record.csv", 5.0, 0.1, 3, 60, 90)
    make_record(out / "points" / "p_cut" / "record.csv", 5.0, 0.1, 4, 131, 90)
    cut = out / "points" / "p_cut" / "record.csv"
    cut.write_text(cut.read_text().replace("# status = completed", "# status = interrupted"))
    return out


def test_the_conditions_errors_and_scores(sweep):
    r = compare([str(sweep), "--json"])
    assert r.returncode == 0, r.stderr
    j = json.loads(r.stdout)
    for key in ("conditions", "score", "score_per_condition", "transitions", "unmatched", "identification"):
        assert key in j
    assert j["identification"]["method"] == "pia" and j["identification"]["window_s"] == 2.0
    cond = {(c["fill_pct"], c["rpm"]): c for c in j["conditions"]}
    assert len(cond) == 8 and j["conditions_simulated"] == 2
    light, heavy = cond[(90, 131)], cond[(90, 0)]
    assert light["simulated"]["zeta"]["n"] == 5 and heavy["simulated"]["zeta"]["n"] == 5
    assert cond[(80, 131)]["simulated"] is None and cond[(80, 131)]["score"] is None
    # The PIA recovers a light, certified model to a few per cent
    # (docs/identification.md, the certified set): the table's own model
    # scores near zero. 0.1 is a 10 % error in every trusted column.
    assert abs(light["error"]["zeta"]) < 0.1 and abs(light["error"]["fd_hz"]) < 0.02, light["error"]
    assert light["score"] < 0.1
    assert light["measured"]["zeta"] == 0.0269 and light["measured"]["k_N_per_m"] == pytest.approx(21720)
    assert light["observations"]["fd_in_3_to_4_5_hz_fraction"] == 1.0
    # zeta 0.2 against 0.9156: the error and the score follow from the
    # identified mean (only zeta counts at 0 rpm: the weights say why).
    z = heavy["simulated"]["zeta"]["mean"]
    assert 0.15 < z < 0.25
    assert heavy["error"]["zeta"] == pytest.approx((z - 0.9156) / 0.9156)
    assert heavy["weights"]["fd_hz"]["weight"] == 0 and heavy["weights"]["zeta"]["weight"] == 1
    assert heavy["score"] == pytest.approx(abs(math.log(z / 0.9156)))
    lo, hi = heavy["simulated"]["zeta"]["lo95"], heavy["simulated"]["zeta"]["hi95"]
    assert lo < z < hi
    assert j["score"] == pytest.approx((light["score"] + heavy["score"]) / 2)
    per = {(p["fill_pct"], p["rpm"]): p["score"] for p in j["score_per_condition"]}
    assert per[(90, 0)] == heavy["score"] and per[(80, 44)] is None
    # The transition at 90 %: the table's zeta falls through 0.3 between 87
    # and 131 rpm (0.797 -> 0.0269): 87 + 44 (0.797 - 0.3) / (0.797 - 0.0269).
    t = {x["fill_pct"]: x for x in j["transitions"]}
    assert t[90]["measured_rpm"] == pytest.approx(87 + 44 * (0.7971 - 0.3) / (0.7971 - 0.0269))
    assert t[90]["simulated_rpm"] is None and "fall through" in t[90]["note"]
    assert any("is no measured condition" in u for u in j["unmatched"])
    assert any("'interrupted'" in u for u in j["unmatched"])
    # What the simulation lacks against the thesis, in words.
    assert any(d.startswith("too light: zeta") for d in heavy["differences"]), heavy["differences"]
    assert any(d.startswith("lacks the 3-4 Hz peak") for d in heavy["differences"])
    assert not any(d.startswith("too") for d in light["differences"]), light["differences"]
    # The diagnosis ran on each condition's pooled records.
    assert light["observations"]["named_cause"] != "" or light["observations"]["diagnosis_note"] != ""


def test_text_output_and_a_single_record(sweep):
    r = compare([str(sweep / "points" / "p131" / "drop_00" / "record.csv"), "--no-diagnose"])
    assert r.returncode == 0, r.stderr
    assert "90   131   1" in r.stdout and "score" in r.stdout
    assert "(not simulated" in r.stdout


def test_bad_input_names_the_file_line_and_rule(tmp_path, sweep):
    bad = tmp_path / "table.csv"
    bad.write_text(open(MEASURED).read().replace("iRings,90,34.55,131,21.72", "iRings,90,34.55,131,lots"))
    r = compare([str(sweep), "--measured", str(bad)])
    assert r.returncode == 2
    assert str(bad) in r.stderr and "line 9, column k_kN_per_m" in r.stderr and "'lots'" in r.stderr
    r = compare([str(tmp_path / "nothing_here")])
    assert r.returncode == 2 and "no such run folder or record" in r.stderr
    empty = tmp_path / "empty"
    empty.mkdir()
    r = compare([str(empty)])
    assert r.returncode == 2 and "holds no drop record" in r.stderr
    # A record that cannot be read is an error entry; the others are compared; exit 2.
    broken = tmp_path / "mixed"
    good = (sweep / "points" / "p131" / "drop_00" / "record.csv").read_text()
    (broken / "a").mkdir(parents=True)
    (broken / "a" / "record.csv").write_text(good)
    (broken / "b").mkdir()
    (broken / "b" / "record.csv").write_text(good.replace("time_s,accel_mps2", "time_s,accel"))
    r = compare([str(broken), "--json", "--no-diagnose"])
    assert r.returncode == 2, r.stderr
    j = json.loads(r.stdout)
    assert j["conditions_simulated"] == 1 and len(j["errors"]) == 1
    assert j["errors"][0]["file"].endswith("b/record.csv") and "pfwheel: error:" in r.stderr
    nohead = tmp_path / "nohead.csv"
    nohead.write_text("wheel,fill,rpm\niRings,90,131\n")
    r = compare([str(sweep), "--measured", str(nohead)])
    assert r.returncode == 2 and "must name the column fill_pct" in r.stderr


def test_weights_given_by_the_table_replace_the_rules(tmp_path, sweep):
    # A table with weight columns (a simulated "measured" table, whose columns
    # agree everywhere): fd counts at 0 rpm too.
    t = tmp_path / "weighted.csv"
    t.write_text("fill_pct,rpm,zeta,fd_hz,k_kN_per_m,weight_zeta,weight_fd_hz,weight_k\n90,0,0.9156,3.6292,762.2,1,1,0\n")
    r = compare([str(sweep / "points" / "p000"), "--measured", str(t), "--json", "--no-diagnose"])
    assert r.returncode == 0, r.stderr
    c = json.loads(r.stdout)["conditions"][0]
    assert c["weights"]["fd_hz"] == {"weight": 1.0, "why": "given by the table"}
    assert c["weights"]["c_Ns_per_m"]["weight"] == 0.0
    z, f = c["simulated"]["zeta"]["mean"], c["simulated"]["fd_hz"]["mean"]
    assert c["score"] == pytest.approx(math.sqrt((math.log(z / 0.9156) ** 2 + math.log(f / 3.6292) ** 2) / 2))
    t.write_text("fill_pct,rpm,zeta,fd_hz,k_kN_per_m,weight_zeta\n90,0,0.9,3.6,762.2,-1\n")
    r = compare([str(sweep), "--measured", str(t)])
    assert r.returncode == 2 and "line 2, column weight_zeta" in r.stderr and "must be >= 0" in r.stderr


def test_the_spread_is_resampled_over_runs_where_there_are_several(tmp_path, sweep):
    # Two runs holding the same five drops: resampled over runs, every
    # resample has the same mean (sd 0 but for the rounding of the mean of
    # 2,000 equal scores, ~1e-14); the same drops in one run are resampled
    # one by one (sd > 0). Drops of one run share a fill, so
    # their spread understates another fill's.
    for run in ("pA", "pB"):
        for i in range(5):
            src = sweep / "points" / "p000" / f"drop_{i:02d}" / "record.csv"
            dst = tmp_path / "two" / "points" / run / f"drop_{i:02d}" / "record.csv"
            dst.parent.mkdir(parents=True)
            dst.write_text(src.read_text())
    two = json.loads(compare([str(tmp_path / "two"), "--json", "--no-diagnose"]).stdout)
    one = json.loads(compare([str(sweep / "points" / "p000"), "--json", "--no-diagnose"]).stdout)
    sd_two = {(c["fill_pct"], c["rpm"]): c["score_sd"] for c in two["conditions"]}
    sd_one = {(c["fill_pct"], c["rpm"]): c["score_sd"] for c in one["conditions"]}
    assert sd_two[(90, 0)] < 1e-12 and sd_one[(90, 0)] > 1e-3
    assert sd_two[(80, 0)] is None  # not simulated
