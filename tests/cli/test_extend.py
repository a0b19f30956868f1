"""pfwheel extend (issue 12, part 4) end to end on the tiny wheel.

tests/wheel/tiny_wheel.yaml (200 spheres, a few seconds a drop) is the base;
two candidates: `same_physics` sets a key to the base's own value (its runs
are the baseline's bit for bit, so its gain is exactly 0 and never
significant) and `stiff_spheres` quadruples the sphere modulus. The first
extend is scored against a table of the baseline's own means; the second,
in the same folder, against a table of the stiff candidate's means: it
reruns nothing (the sweep resumes: every run is done) and must name
stiff_spheres with a significant gain. Bad candidates files stop with exit 2
and write nothing. Run by ctest with PFWHEEL set (label cli).
"""
import json
import os
import subprocess

import pytest

PFWHEEL = os.environ.get("PFWHEEL", "pfwheel")
SRC = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
TINY = os.path.join(SRC, "tests", "wheel", "tiny_wheel.yaml")
ENV = dict(os.environ, OMP_WAIT_POLICY="passive")
CONDITIONS = [(50, 0), (50, 131)]

CANDIDATES = """\
- name: same_physics
  set: ["materials[0].restitution=0.6"]     # the base's own value
- name: stiff_spheres
  set: ["materials[0].youngs_modulus_pa=4.0e7"]
"""


def extend(args):
    return subprocess.run([PFWHEEL, "extend", *args], capture_output=True, text=True, env=ENV)


def write_table(path, rows):
    """rows: (fill, rpm, zeta, fd_hz, k_N_per_m) in the measured table's format."""
    lines = ["fill_pct,rpm,zeta,fd_hz,k_kN_per_m"]
    lines += [f"{f},{r},{z!r},{fd!r},{k / 1e3!r}" for f, r, z, fd, k in rows]
    path.write_text("\n".join(lines) + "\n")


def means(model):
    return [(c["fill_pct"], c["rpm"], c["zeta"], c["fd_hz"], c["k_N_per_m"]) for c in model]


@pytest.fixture(scope="module")
def first(tmp_path_factory):
    d = tmp_path_factory.mktemp("extend")
    (d / "cands.yaml").write_text(CANDIDATES)
    # A placeholder table: what it holds does not change the runs.
    write_table(d / "placeholder.csv", [(f, r, 0.3, 5.0, 3e4) for f, r in CONDITIONS])
    r = extend([TINY, "--candidates", str(d / "cands.yaml"), "--measured", str(d / "placeholder.csv"), "--out",
                str(d / "out"), "--drops", "3", "--jobs", "2", "--json"])
    assert r.returncode == 0, r.stdout + r.stderr
    return d, json.loads(r.stdout)


def test_the_report_has_the_contracted_keys(first):
    d, j = first
    for key in ("baseline_score", "candidates", "named_cause", "gain"):
        assert key in j, key
    assert [c["name"] for c in j["candidates"]] == ["same_physics", "stiff_spheres"]
    for c in j["candidates"]:
        for key in ("name", "score", "gain", "significant", "score_per_condition"):
            assert key in c, key
        assert len(c["score_per_condition"]) == len(CONDITIONS)
    # The same report in the folder, and one run folder per model and condition.
    assert json.loads((d / "out" / "extend.json").read_text()) == j
    assert len(list((d / "out" / "points").iterdir())) == 3 * len(CONDITIONS)
    for row in j["baseline_score_per_condition"]:
        assert row["drops"] == 3 and row["score_sd"] is not None


def test_a_candidate_with_the_base_physics_gains_exactly_nothing(first):
    _, j = first
    same = j["candidates"][0]
    # The same config, seed and thread count: the same runs bit for bit
    # (the core is deterministic), so the same score.
    assert same["score"] == j["baseline_score"]
    assert same["gain"] == 0.0 and same["significant"] is False


def test_scored_against_the_baseline_itself_nothing_is_named(first, tmp_path):
    d, j = first
    write_table(tmp_path / "baseline.csv", means(j["baseline_score_per_condition"]))
    r = extend([TINY, "--candidates", str(d / "cands.yaml"), "--measured", str(tmp_path / "baseline.csv"), "--out",
                str(d / "out"), "--drops", "3", "--json"])
    assert r.returncode == 0, r.stderr
    k = json.loads(r.stdout)
    # The table is the baseline's own mean: its score is 0 to rounding.
    assert k["baseline_score"] < 1e-9
    assert k["named_cause"] is None and k["gain"] is None
    assert all(not c["significant"] for c in k["candidates"])


def test_scored_against_the_stiff_candidate_it_is_named_and_nothing_reruns(first, tmp_path):
    d, j = first
    stiff = j["candidates"][1]
    write_table(tmp_path / "stiff.csv", means(stiff["score_per_condition"]))
    r = extend([TINY, "--candidates", str(d / "cands.yaml"), "--measured", str(tmp_path / "stiff.csv"), "--out",
                str(d / "out"), "--drops", "3"])
    assert r.returncode == 0, r.stderr
    # The runs do not depend on the table: all done before, none run again.
    assert "6 done before" in r.stdout, r.stdout
    assert "named cause: stiff_spheres" in r.stdout, r.stdout
    k = json.loads((d / "out" / "extend.json").read_text())
    assert k["named_cause"] == "stiff_spheres"
    s = k["candidates"][1]
    assert s["score"] < 1e-9 and s["significant"] and k["gain"] == s["gain"] > 0


@pytest.mark.parametrize("text,where,rule", [
    ("- {name: x, set: [fill.fill_pct=80]}\n", "[0].set[0] (candidate 'x', line 1)", "extend sets fill.fill_pct itself"),
    ("- {name: x, set: [time.seed=3]}\n", "[0].set[0]", "extend sets time.seed itself"),
    ("- {name: x, set: [carcass.nonsense=1]}\n", "[0].set (candidate 'x', line 1)", "no key 'carcass.nonsense'"),
    ("- {name: x, set: [\"materials[0].restitution=2\"]}\n", "[0].set", "must be in (0, 1]"),
    ("- {name: baseline, set: [a=1]}\n", "[0].name (line 1)", "reserved"),
    ("- {name: x, set: [contact.rolling=epsd]}\n- {name: x, set: [contact.rolling=none]}\n", "[1].name (line 2)",
     "a second candidate of this name"),
    ("- {name: x}\n", "[0].set", "required"),
    ("- {name: x, set: []}\n", "[0].set", "non-empty list"),
    ("- {name: x, set: [novalue]}\n", "[0].set[0]", "KEY.PATH=VALUE"),
    ("- {name: \"a b\", set: [a=1]}\n", "[0].name", "letters, digits"),
    ("- {name: x, set: [a=1], extra: 1}\n", "[0].extra", "unknown key"),
    ("name: x\n", "", "non-empty YAML list"),
    ("- [unclosed\n", "line", "not valid YAML"),
])
def test_a_bad_candidates_file_stops_with_exit_2_and_writes_nothing(tmp_path, text, where, rule):
    f = tmp_path / "bad.yaml"
    f.write_text(text)
    write_table(tmp_path / "m.csv", [(50, 0, 0.3, 5.0, 3e4)])
    out = tmp_path / "out"
    r = extend([TINY, "--candidates", str(f), "--measured", str(tmp_path / "m.csv"), "--out", str(out)])
    assert r.returncode == 2, r.stdout + r.stderr
    assert str(f) in r.stderr and where in r.stderr and rule in r.stderr, r.stderr
    assert not out.exists()


def test_a_bad_base_or_table_stops_with_exit_2(tmp_path):
    (tmp_path / "c.yaml").write_text("- {name: x, set: [contact.rolling=epsd]}\n")
    (tmp_path / "m.csv").write_text("fill_pct,rpm,zeta\n50,0,0.3\n")
    r = extend([TINY, "--candidates", str(tmp_path / "c.yaml"), "--measured", str(tmp_path / "m.csv"), "--out",
                str(tmp_path / "out")])
    assert r.returncode == 2 and "must name the column fd_hz" in r.stderr, r.stderr
    r = extend([str(tmp_path / "none.yaml"), "--candidates", str(tmp_path / "c.yaml")])
    assert r.returncode == 2 and "no such config file" in r.stderr, r.stderr
    assert not (tmp_path / "out").exists()
