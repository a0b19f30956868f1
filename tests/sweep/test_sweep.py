"""`pfwheel sweep` end to end through the binary: a tiny sweep of a 400-sphere
drum (runs of a fraction of a second), its aggregate (sweep.csv, sweep.h5),
resuming after SIGTERM and SIGKILL, a failing point, bad sweep files, a drop
test sweep's identified columns, and (where Slurm runs here) the Slurm
executor against the local one. Run by ctest with PFWHEEL set to the binary
and Debian's /usr/bin/python3.
"""
import csv
import json
import os
import shutil
import signal
import subprocess
import time

import h5py
import pytest

PFWHEEL = os.environ.get("PFWHEEL", "pfwheel")
HERE = os.path.dirname(os.path.abspath(__file__))
SRC = os.path.dirname(os.path.dirname(HERE))
DATA = os.path.join(HERE, "data")
ENV = dict(os.environ, OMP_WAIT_POLICY="passive")

# Columns that describe a session (the machine, the wall clock), not results.
SESSION_COLUMNS = {"wall_s", "particle_steps_per_s", "peak_rss_mb"}


def sweep(*args, check=True, **kw):
    p = subprocess.run([PFWHEEL, "sweep", *args], capture_output=True, text=True, env=ENV, **kw)
    if check and p.returncode != 0:
        raise AssertionError(f"exit {p.returncode}\n{p.stdout}\n{p.stderr}")
    return p


def rows(out):
    with open(os.path.join(out, "sweep.csv"), newline="") as f:
        return list(csv.DictReader(f))


def results(out):
    """The aggregate without its session columns, row by row."""
    return [{k: v for k, v in r.items() if k not in SESSION_COLUMNS} for r in rows(out)]


def write(path, text):
    with open(path, "w") as f:
        f.write(text)
    return path


def tiny_sweep_file(tmp_path, body, name="s.yaml"):
    """A sweep file in tmp_path whose base is the tiny drum."""
    return write(tmp_path / name, f"base: {os.path.join(DATA, 'tiny_drum.yaml')}\n{body}")


def test_tiny_sweep_aggregates_every_point(tmp_path):
    out = tmp_path / "out"
    p = sweep(os.path.join(DATA, "tiny.yaml"), "--out", str(out), "--jobs", "2")
    assert "5 completed, 0 failed" in p.stdout
    r = rows(out)
    assert [x["task"] for x in r] == ["p0001", "p0002", "p0003", "p0004", "p0005"]
    # The grid is the full product, the first key slowest; then the points.
    assert [x["walls[0].motion.rpm"] for x in r] == ["60", "60", "131", "131", "90"]
    assert [x["gravity_mps2"] for x in r] == ["[0, -9.81, 0]", "[0, -1.62, 0]"] * 2 + ["[0, -9.81, 0]"]
    assert all(x["status"] == "completed" and x["exit_code"] == "0" for x in r)
    # A point that does not set a key shows the base's value; one the base
    # leaves to its default stays empty.
    assert r[4]["time.duration_s"] == "0.2" and r[0]["time.duration_s"] == "0.3"
    assert abs(float(r[4]["simulated_s"]) - 0.2) < 1e-3 and abs(float(r[0]["simulated_s"]) - 0.3) < 1e-3
    # Each point is an ordinary run with its own config stored.
    with h5py.File(out / "points" / "p0002" / "run.h5") as f:
        assert "gravity_mps2: [0, -1.62, 0]" in f.attrs["config_text"] or "-1.62" in f.attrs["config_text"]
    with h5py.File(out / "sweep.h5") as f:
        g = f["points"]
        assert list(g.attrs["column_order"]) == list(r[0].keys())
        assert g["walls[0].motion.rpm"].dtype.kind == "f" and g["status"].dtype.kind == "O"
        assert g["wall_s"].attrs["units"] == "s"
        assert f.attrs["code_version"] and "tiny_drum.yaml" in f.attrs["sweep_text"]
        assert "walls:" in f.attrs["config_text"]
    # The same command again runs nothing.
    p = sweep(os.path.join(DATA, "tiny.yaml"), "--out", str(out), "--jobs", "2")
    assert "5 done before" in p.stdout and "completed in" not in p.stdout
    # --collect aggregates the same table from the folder alone.
    before = (out / "sweep.csv").read_text()
    os.remove(out / "sweep.csv")
    sweep("--collect", str(out))
    assert (out / "sweep.csv").read_text() == before


def test_repeats_set_the_seed(tmp_path):
    f = tiny_sweep_file(tmp_path, "points:\n  - time.duration_s: 0.05\nrepeats: 3\n")
    out = tmp_path / "out"
    sweep(str(f), "--out", str(out))
    r = rows(out)
    assert [x["task"] for x in r] == ["p0001_r1", "p0001_r2", "p0001_r3"]
    assert [x["seed"] for x in r] == ["1", "2", "3"]
    # Different seeds, different jitter: the runs differ.
    ke = []
    for x in r:
        with h5py.File(out / "points" / x["task"] / "run.h5") as h:
            ke.append(h["series/energy/kinetic_translational_j"][-1])
    assert len(set(ke)) == 3


def test_a_failing_point_does_not_stop_the_others(tmp_path):
    # gravity 1e5 m/s^2 trips the instability guard within a few steps (exit 3).
    f = tiny_sweep_file(tmp_path, "grid:\n  gravity_mps2: [[0, -9.81, 0], [0, -1.0e5, 0], [0, -1.62, 0]]\n"
                                  "  time.duration_s: [0.05]\n")
    out = tmp_path / "out"
    p = sweep(str(f), "--out", str(out), check=False)
    assert p.returncode == 1, p.stdout + p.stderr
    r = rows(out)
    assert [x["status"] for x in r] == ["completed", "failed", "completed"]
    assert r[1]["exit_code"] == "3" and "unstable" in r[1]["error"] or "speed" in r[1]["error"], r[1]
    assert "FAILED (exit 3)" in p.stdout
    # Again: the finished points are kept, the failed one is run again (and fails again).
    p = sweep(str(f), "--out", str(out), check=False)
    assert p.returncode == 1 and "2 done before" in p.stdout and "1 failed before" in p.stdout


def slow_sweep(tmp_path):
    """Four runs of about 2-3 s each, one at a time, checkpointing often."""
    return tiny_sweep_file(tmp_path, "grid:\n  walls[0].motion.rpm: [60, 80, 100, 131]\n"
                                     "  time.duration_s: [2.0]\n  output.checkpoint_every_s: [0.1]\n",
                           name="slow.yaml")


def wait_for(pred, timeout_s=120):
    t0 = time.time()
    while not pred():
        if time.time() - t0 > timeout_s:
            raise AssertionError("timed out")
        time.sleep(0.05)


@pytest.mark.parametrize("sig", [signal.SIGTERM, signal.SIGKILL])
def test_a_killed_sweep_reruns_only_what_is_unfinished(tmp_path, sig):
    f = slow_sweep(tmp_path)
    whole = tmp_path / "whole"
    sweep(str(f), "--out", str(whole))
    out = tmp_path / "killed"
    p = subprocess.Popen([PFWHEEL, "sweep", str(f), "--out", str(out)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=ENV)
    # Kill it once the first run is done and the second has checkpointed.
    wait_for(lambda: (out / "points" / "p0002" / "checkpoint.pfwstate").exists()
             and (out / "points" / "p0001" / "summary.json").exists())
    p.send_signal(sig)
    stdout, _ = p.communicate(timeout=120)
    assert p.returncode == (130 if sig == signal.SIGTERM else -signal.SIGKILL), stdout
    # The second run, stopped by the sweep (or by its own death signal after
    # a SIGKILL of the sweep), left its checkpoint.
    wait_for(lambda: (out / "points" / "p0002" / "checkpoint.pfwstate").exists())
    again = sweep(str(f), "--out", str(out))
    assert "1 done before, 1 to resume" in again.stdout, again.stdout
    assert "p0001 completed" not in again.stdout
    with open(out / "points" / "p0002" / "task.json") as t:
        assert json.load(t)["resumed"] is True
    # The aggregate is the uninterrupted sweep's, but for the session columns.
    assert results(out) == results(whole)


def test_a_lost_node_loses_no_more_than_the_last_checkpoint(tmp_path):
    """A node that dies (power, a crash of the machine) takes the sweep and
    its running task down at once with no signal to act on: the kill -9 of
    the whole process group. The task resumes from its last periodic
    checkpoint, and the aggregate is the uninterrupted sweep's."""
    f = slow_sweep(tmp_path)
    whole = tmp_path / "whole"
    sweep(str(f), "--out", str(whole))
    out = tmp_path / "lost"
    p = subprocess.Popen([PFWHEEL, "sweep", str(f), "--out", str(out)], stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, text=True, env=ENV, start_new_session=True)
    wait_for(lambda: (out / "points" / "p0002" / "checkpoint.pfwstate").exists()
             and (out / "points" / "p0001" / "summary.json").exists())
    os.killpg(p.pid, signal.SIGKILL)  # the sweep and its run together, neither told
    p.communicate(timeout=120)
    assert p.returncode == -signal.SIGKILL
    assert not (out / "points" / "p0002" / "summary.json").exists()  # it died running
    again = sweep(str(f), "--out", str(out))
    assert "1 done before, 1 to resume" in again.stdout, again.stdout
    with open(out / "points" / "p0002" / "task.json") as t:
        assert json.load(t)["resumed"] is True
    assert results(out) == results(whole)


def test_two_sweeps_in_one_folder_refused(tmp_path):
    f = slow_sweep(tmp_path)
    out = tmp_path / "out"
    p = subprocess.Popen([PFWHEEL, "sweep", str(f), "--out", str(out)], stdout=subprocess.PIPE, text=True, env=ENV)
    wait_for(lambda: (out / "sweep_manifest.json").exists())
    q = sweep(str(f), "--out", str(out), check=False)
    p.send_signal(signal.SIGTERM)
    p.communicate(timeout=120)
    assert q.returncode == 2 and "another pfwheel sweep is running in this folder" in q.stderr


@pytest.mark.parametrize("body, where, rule", [
    ("grid:\n  fill.fill_pct: [80]\n", "grid.fill.fill_pct", "no key 'fill'"),
    ("grid: {}\n", "grid", "must be a map of key paths to non-empty lists"),
    ("grid:\n  walls[0].motion.rpm: []\n", "grid.walls[0].motion.rpm", "non-empty list"),
    ("grid:\n  walls[0].motion.rpm: [60, fast]\n", "grid.walls[0].motion.rpm: value 'fast'", "must be a number"),
    ("points:\n  - time.duration_s: -1\n", "points[0].time.duration_s: value '-1'", "must be > 0"),
    ("points:\n  - walls[7].motion.rpm: 60\n", "points[0].walls[7].motion.rpm", "no index 7"),
    ("points:\n  - time.seed: 4\nrepeats: 2\n", "points[0].time.seed", "set by repeats"),
    ("points:\n  - time.duration_s: 0.1\n  - time.duration_s: 0.1\n", "points[1]", "every point must differ"),
    ("repeats: 0\npoints:\n  - time.duration_s: 0.1\n", "repeats: value '0'", "whole number in [1, 100000]"),
    ("gird:\n  time.duration_s: [0.1]\n", "gird", "unknown sweep key"),
    ("repeats: 2\n", "", "needs grid: and/or points:"),
    ("slurm: {partition: debug, mem: 3}\npoints:\n  - time.duration_s: 0.1\n", "slurm.mem", "unknown key"),
    # Found by fuzzing (tests/fuzz/findings/fuzz_sweep_file): each was an internal error, a crash or all memory.
    ("grid: {[a, b]: [1]}\n", "grid: value '[a, b]'", "keys must be plain names"),
    ("repeats: 2147483648\npoints:\n  - time.duration_s: 0.1\n", "repeats", "whole number in [1, 100000]"),
    pytest.param("grid:\n" + "".join(f"  k{i}: [1, 2]\n" for i in range(17)), "grid", "more than 100000 points",
                 id="grid-of-2^17-points"),
    ("points:\n  - walls[99999999999999999999].motion.rpm: 1\n", "points[0].walls[99999999999999999999].motion.rpm",
     "list index too large"),
    pytest.param("points:\n  - ? " + "a" * 40000 + "\n    : 1\n", "points[0]." + "a" * 40 + "...",
                 "key path longer than 256", id="key-of-40000-characters"),
])
def test_bad_sweep_files_stop_before_any_run(tmp_path, body, where, rule):
    f = tiny_sweep_file(tmp_path, body)
    out = tmp_path / "out"
    p = sweep(str(f), "--out", str(out), check=False)
    assert p.returncode == 2, p.stdout + p.stderr
    assert str(f) in p.stderr and where in p.stderr and rule in p.stderr, p.stderr
    assert not out.exists()  # nothing written


def test_bad_base_config_named(tmp_path):
    base = write(tmp_path / "base.yaml", open(os.path.join(DATA, "tiny_drum.yaml")).read()
                 .replace("rayleigh_fraction: 0.15", "rayleigh_fraction: 7"))
    f = write(tmp_path / "s.yaml", "base: base.yaml\npoints:\n  - time.duration_s: 0.1\n")
    p = sweep(str(f), "--out", str(tmp_path / "out"), check=False)
    assert p.returncode == 2 and "base: value 'base.yaml': the base config has an error" in p.stderr, p.stderr
    assert "time.rayleigh_fraction" in p.stderr
    f = write(tmp_path / "t.yaml", "base: nowhere.yaml\npoints:\n  - time.duration_s: 0.1\n")
    p = sweep(str(f), check=False)
    assert p.returncode == 2 and "no such config file" in p.stderr
    assert not (tmp_path / "out").exists()


# A short drop of the reduced wheel (as tests/cli/test_resume.py's): a 30 %
# fill, a hold of one revolution, a 1 cm drop and a whole identification window.
SHORT_DROP = """  - wheel_test.rpm: {rpm}
    fill.fill_pct: 30
    wheel_test.spin_min_s: 0.05
    wheel_test.spin_max_s: 0.1
    wheel_test.drop_height_m: 0.01
    wheel_test.after_impact_s: 2.4
    output.snapshot_every_steps: 2000
"""


def test_a_drop_sweep_has_the_identified_model(tmp_path):
    f = write(tmp_path / "drop.yaml", f"base: {os.path.join(SRC, 'configs', 'rdt', 'small.yaml')}\npoints:\n"
              + SHORT_DROP.format(rpm=131) + SHORT_DROP.format(rpm=0))
    out = tmp_path / "out"
    sweep(str(f), "--out", str(out), "--jobs", "2")
    r = rows(out)
    for x in r:
        with open(out / "points" / x["task"] / "summary.json") as s:
            ident = json.load(s)["identified"]
        # The row holds the run's own identification, unrounded.
        assert float(x["zeta"]) == ident["zeta"] and float(x["k_N_per_m"]) == ident["k_N_per_m"]
        assert float(x["timefit_zeta"]) == ident["timefit"]["zeta"]
        assert x["pia_certified"] in ("0", "1")
        # The PIA-timefit cross-check: its own column, and no certification without it.
        agree = ident["pia"]["timefit_agreement"]["agree"]
        assert x["pia_agrees_with_timefit"] == str(int(agree))
        assert x["pia_certified"] == "0" or agree
    assert [x["wheel_test.rpm"] for x in r] == ["131", "0"]
    # zeta against rpm beside the measured table (postproc/plot_zeta_rpm.py).
    p = subprocess.run(["/usr/bin/python3", os.path.join(SRC, "postproc", "plot_zeta_rpm.py"), str(out)],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "2 simulated runs (2 drops), 8 measured conditions" in p.stdout
    assert (out / "zeta_vs_rpm.png").stat().st_size > 10000
    # --where keeps one model (or condition) of a sweep; a column the sweep lacks is exit 2, naming it.
    plot = ["/usr/bin/python3", os.path.join(SRC, "postproc", "plot_zeta_rpm.py"), str(out)]
    p = subprocess.run(plot + ["--where", "wheel_test.rpm=131", "--out", str(tmp_path / "one.png")],
                       capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "1 simulated runs (1 drops), 8 measured conditions" in p.stdout
    p = subprocess.run(plot + ["--where", "carcass.sizing=from_fill"], capture_output=True, text=True)
    assert p.returncode == 2 and "no column 'carcass.sizing'" in p.stderr, p.stderr


def slurm_up():
    if shutil.which("sbatch") is None:
        return False
    return subprocess.run(["sinfo", "-h", "-o", "%T"], capture_output=True, text=True).stdout.strip() in (
        "idle", "mixed", "allocated")


# .ci/run starts a cluster and sets PFW_REQUIRE_SLURM=1: there a missing
# cluster fails the test instead of skipping it.
@pytest.mark.skipif(not slurm_up() and os.environ.get("PFW_REQUIRE_SLURM") != "1",
                    reason="no Slurm cluster here (.ci/slurm/start-localhost.sh starts one)")
def test_slurm_executor_matches_local(tmp_path):
    assert slurm_up(), "PFW_REQUIRE_SLURM=1 but no Slurm node is up (sinfo)"
    f = tiny_sweep_file(tmp_path, "grid:\n  walls[0].motion.rpm: [60, 131]\n  time.duration_s: [0.1, 0.15]\n"
                                  "slurm: {mem_mb: 500, time_limit: '00:10:00'}\n")
    local, slurm = tmp_path / "local", tmp_path / "slurm"
    sweep(str(f), "--out", str(local), "--jobs", "2")
    p = sweep(str(f), "--out", str(slurm), "--executor", "slurm", timeout=600)
    assert "4 completed" in p.stdout, p.stdout
    script = (slurm / "slurm" / "sweep.sbatch").read_text()
    assert "#SBATCH --array=0,1,2,3" in script and "#SBATCH --mem=500M" in script
    assert results(slurm) == results(local)
    # Again: nothing left to submit.
    p = sweep(str(f), "--out", str(slurm), "--executor", "slurm")
    assert "as a Slurm job array" not in p.stdout and "4 completed" in p.stdout
