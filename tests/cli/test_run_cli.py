"""End-to-end checks of `pfwheel run` and `pfwheel bench` through the binary.

Run by ctest (tests/cli/CMakeLists.txt) with PFWHEEL set to the binary and
Debian's /usr/bin/python3 (h5py, numpy).
"""
import json
import os
import re
import signal
import subprocess
import time

import h5py
import numpy as np
import pytest

PFWHEEL = os.environ.get("PFWHEEL", "pfwheel")
SRC = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SMALL = os.path.join(SRC, "configs", "drum_small.yaml")
ENV = dict(os.environ, OMP_WAIT_POLICY="passive")


def run(args, **kw):
    return subprocess.run([PFWHEEL] + args, capture_output=True, text=True, env=ENV, **kw)


def last_snapshot(path):
    with h5py.File(path) as f:
        names = sorted(f["snapshots"])
        g = f["snapshots"][names[-1]]
        return g["id"][:], g["position_m"][:], g["velocity_mps"][:]


def test_cadences_in_simulated_time_write_the_same_rows_at_two_steps(tmp_path):
    # output.series_every_s and snapshot_every_s: a row at the first step that
    # reaches each multiple of the period, so the count is the same at any
    # step (counted in steps, the half step would write twice as many).
    series_s, snapshot_s, duration_s = 0.001, 0.005, 0.02
    counts = []
    for fraction in (0.1, 0.05):
        out = tmp_path / f"fraction_{fraction}"
        r = run(["run", SMALL, "--out", str(out), "--quiet", "--threads", "2",
                 "--set", f"time.duration_s={duration_s}", "--set", f"time.rayleigh_fraction={fraction}",
                 "--set", f"output.series_every_s={series_s}", "--set", f"output.snapshot_every_s={snapshot_s}"])
        assert r.returncode == 0, r.stderr
        s = json.loads((out / "summary.json").read_text())
        dt = s["time_step_s"]
        with h5py.File(out / "run.h5") as f:
            t = f["series/time_s"][:]
            snaps = np.array([f["snapshots"][k].attrs["time_s"] for k in sorted(f["snapshots"])])
        for rows, period in ((t, series_s), (snaps, snapshot_s)):
            assert rows[0] == 0.0 and abs(rows[-1] - s["simulated_seconds"]) < 1e-12
            # Each row between the first and the last: its step reached a
            # multiple that the step before had not (the loop's own rule).
            for ti in rows[1:-1]:
                assert np.floor(ti / period + 1e-9) > np.floor((ti - dt) / period + 1e-9), (ti, dt, period)
        counts.append((len(t), len(snaps)))
    # 0, then one a period up to and including the end (its row is the
    # closing one); the snapshot at the end is the closing snapshot.
    assert counts == [(21, 5), (21, 5)], counts


def test_both_cadence_keys_in_one_file_are_refused_and_a_set_of_either_replaces_the_other(tmp_path):
    cfg = tmp_path / "both.yaml"
    text = open(SMALL).read()
    assert "\noutput:" in text
    cfg.write_text(text.replace("\noutput:", "\noutput:\n  snapshot_every_s: 0.01", 1))
    out = tmp_path / "refused"
    r = run(["run", str(cfg), "--out", str(out), "--quiet", "--set", "time.duration_s=0.002"])
    assert r.returncode == 2, r.stderr
    assert str(cfg) in r.stderr and "output.snapshot_every_steps" in r.stderr
    assert "cannot be given beside output.snapshot_every_s = 0.01" in r.stderr
    assert not out.exists()
    # A --set of the steps key replaces the file's time key, and the other way round.
    # The stored config (what --resume reloads) keeps the one given by --set.
    for key, other, value in (("snapshot_every_steps", "snapshot_every_s", "7"),
                              ("snapshot_every_s", "snapshot_every_steps", "0.0005")):
        out = tmp_path / key
        r = run(["run", str(cfg), "--out", str(out), "--quiet", "--threads", "1",
                 "--set", "time.duration_s=0.002", "--set", f"output.{key}={value}"])
        assert r.returncode == 0, r.stderr
        with h5py.File(out / "run.h5") as f:
            text = f.attrs["config_text"]
            text = text.decode() if isinstance(text, bytes) else str(text)
        text = text.split("# --- original text")[0]  # the effective config, not the file quoted after it
        assert f"{key}: {value}" in text and f"{other}:" not in text, text


def test_a_run_whose_stdout_is_not_a_terminal_prints_a_progress_line_now_and_then(tmp_path):
    # Every minute by default; PFWHEEL_PROGRESS_EVERY_S shortens it here.
    args = ["run", SMALL, "--threads", "1", "--set", "time.duration_s=0.05"]
    env = dict(ENV, PFWHEEL_PROGRESS_EVERY_S="0.01")
    r = subprocess.run([PFWHEEL] + args + ["--out", str(tmp_path / "a")], capture_output=True, text=True, env=env)
    assert r.returncode == 0, r.stderr
    lines = [l for l in r.stdout.splitlines() if l.startswith("  t = ")]
    assert lines and all("/ 0.0500 s simulated" in l and "steps/s" in l and "ETA" in l for l in lines), r.stdout
    assert "t = " not in r.stderr  # stderr is for errors
    r = subprocess.run([PFWHEEL] + args + ["--out", str(tmp_path / "b"), "--quiet"], capture_output=True, text=True,
                       env=env)
    assert r.returncode == 0 and r.stdout == "", r.stdout


def test_a_drops_progress_says_at_most_until_the_impact_and_then_gives_the_end(tmp_path):
    # A short drop of the reduced wheel (about 5 s): before the impact the
    # end is a bound (a steady hold or an early impact ends it sooner), and
    # it falls as the drop goes; after, it is the impact plus after_impact_s.
    rdt_small = os.path.join(SRC, "configs", "rdt", "small.yaml")
    out = tmp_path / "drop"
    args = ["run", rdt_small, "--out", str(out), "--threads", "2", "--set", "fill.fill_pct=30",
            "--set", "wheel_test.spin_min_s=0.05", "--set", "wheel_test.spin_max_s=0.1",
            "--set", "wheel_test.drop_height_m=0.01", "--set", "wheel_test.after_impact_s=0.3"]
    r = subprocess.run([PFWHEEL] + args, capture_output=True, text=True,
                       env=dict(ENV, PFWHEEL_PROGRESS_EVERY_S="0.001"))
    assert r.returncode == 0, r.stderr
    impact_s = json.loads((out / "summary.json").read_text())["impact_time_s"]
    rows = []
    for l in r.stdout.splitlines():
        m = re.match(r"  t = ([0-9.]+) / (at most )?([0-9.]+) s simulated, .* ETA (at most )?[0-9]+ s$", l)
        if m:
            assert bool(m.group(2)) == bool(m.group(4)), l
            rows.append((float(m.group(1)), bool(m.group(2)), float(m.group(3))))
    before = [x for x in rows if x[0] < impact_s - 1e-3]
    after = [x for x in rows if x[0] > impact_s + 1e-3]
    assert before and after, r.stdout
    assert all(bound for _, bound, _ in before), r.stdout
    assert all(not bound and abs(end - (impact_s + 0.3)) < 1e-4 for _, bound, end in after), r.stdout
    ends = [end for _, _, end in rows]
    assert all(b <= a for a, b in zip(ends, ends[1:])), ends  # the bound only tightens


def test_run_writes_the_documented_outputs(tmp_path):
    out = tmp_path / "run"
    r = run(["run", SMALL, "--out", str(out), "--quiet", "--threads", "2",
             "--set", "time.duration_s=0.02", "--set", "output.snapshot_every_steps=100",
             "--set", "output.series_every_steps=10"])
    assert r.returncode == 0, r.stderr
    assert r.stdout == ""  # --quiet
    assert sorted(p.name for p in out.iterdir()) == ["run.h5", "run.xdmf", "summary.json"]
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "completed"
    assert s["particles"] == 2000 and s["threads"] == 2
    steps = s["steps"]
    assert steps == int(np.ceil(0.02 / s["time_step_s"] - 1e-9))
    with h5py.File(out / "run.h5") as f:
        for key in ("config_text", "code_version", "threads", "wall_seconds", "time_step_s"):
            assert key in f.attrs, key
        assert "duration_s" in str(f.attrs["config_text"])
        # The whole command as given, --out and --threads included, quoted
        # where a shell would need it.
        cmd = f.attrs["command_line"]
        cmd = cmd.decode() if isinstance(cmd, bytes) else str(cmd)
        assert cmd == " ".join([PFWHEEL, "run", SMALL, "--out", str(out), "--quiet", "--threads", "2",
                                "--set", "time.duration_s=0.02", "--set", "output.snapshot_every_steps=100",
                                "--set", "output.series_every_steps=10"])
        t = f["series/time_s"][:]
        assert np.all(np.diff(t) > 0) and abs(t[-1] - s["simulated_seconds"]) < 1e-12
        assert len(t) == steps // 10 + 1 + (1 if steps % 10 else 0)
        for name in ("kinetic_translational_j", "dissipated_sliding_friction_j", "work_by_walls_j"):
            assert f["series/energy/" + name].shape == t.shape
        assert f["series/walls/drum/force_n"].shape == (len(t), 3)
        snaps = sorted(f["snapshots"])
        # Step 0, every 100th step before the last, and the last step.
        assert len(snaps) == 1 + (steps - 1) // 100 + 1
        ids = f["snapshots"][snaps[-1]]["id"][:]
        assert np.array_equal(ids, np.arange(1, 2001))  # sorted by id
    assert "<Xdmf" in (out / "run.xdmf").read_text()


# A drum big enough for 3,000 spheres: above the 2,048 particles below which
# the core's loops run on one thread (Simulation::kParallelMinParticles).
BIGGER = ["--set", "walls[0].radius_m=0.2", "--set", "walls[1].disc_radius_m=0.2",
          "--set", "walls[2].disc_radius_m=0.2", "--set", "particles.count=3000"]


def test_same_run_is_bitwise_identical_at_one_and_two_threads(tmp_path):
    finals = []
    for threads in ("1", "2", "2"):
        out = tmp_path / ("t" + threads + str(len(finals)))
        r = run(["run", SMALL, "--out", str(out), "--quiet", "--threads", threads,
                 "--set", "time.duration_s=0.01"] + BIGGER)
        assert r.returncode == 0, r.stderr
        finals.append(last_snapshot(out / "run.h5"))
    for other in finals[1:]:
        for a, b in zip(finals[0], other):
            assert np.array_equal(a, b)  # bitwise: == on every double


def test_interrupted_run_keeps_its_output(tmp_path):
    out = tmp_path / "long"
    p = subprocess.Popen([PFWHEEL, "run", SMALL, "--out", str(out), "--quiet", "--threads", "1",
                          "--set", "time.duration_s=60"], env=ENV,
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    deadline = time.time() + 60
    while not (out / "run.h5.partial").exists() and time.time() < deadline:
        time.sleep(0.1)
    time.sleep(1.0)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=60)
    assert p.returncode == 130, err
    s = json.loads((out / "summary.json").read_text())
    assert s["status"] == "interrupted"
    assert 0 < s["simulated_seconds"] < 60
    ids, x, _ = last_snapshot(out / "run.h5")  # the file is whole and readable
    assert len(ids) == 2000 and np.all(np.isfinite(x))
    assert not (out / "run.h5.partial").exists()


def test_bench_json_has_the_documented_keys():
    r = run(["bench", SMALL, "--steps", "50", "--settle-steps", "10", "--threads", "1", "--json"])
    assert r.returncode == 0, r.stderr
    j = json.loads(r.stdout)
    for key in ("particles", "steps", "threads", "seconds", "particle_steps_per_s", "contacts_per_particle"):
        assert key in j, key
    assert j["particles"] == 2000 and j["steps"] == 50 and j["threads"] == 1
    assert j["particle_steps_per_s"] > 0


def test_misuse_is_named_in_one_short_line(tmp_path):
    # A bad count names the option and the rule (not the double's range); a
    # misspelt option is reported as such, before the config is looked for;
    # a missing config is named. All exit 2 and write nothing.
    for args, words in ((["run", SMALL, "--threads", "0"], ["--threads", ">= 1"]),
                        (["bench", SMALL, "--steps", "-3"], ["--steps", ">= 1"]),
                        (["run", "--frobnicate", "x"], ["--frobnicate"]),
                        (["run", str(tmp_path / "none.yaml")], ["none.yaml", "no such config file"])):
        r = run(args + ["--out", str(tmp_path / "out")])
        assert r.returncode == 2, (args, r.stderr)
        first = r.stderr.strip().splitlines()[0]
        assert len(first) < 160 and all(w in first for w in words), (args, r.stderr)
        assert not (tmp_path / "out").exists()


def test_version_and_help():
    r = run(["--version"])
    assert r.returncode == 0 and r.stdout.startswith("pfwheel v")
    for sub in ("run", "bench", "identify", "diagnose"):
        h = run([sub, "--help"])
        assert h.returncode == 0 and "Usage" in h.stdout, sub


def test_a_drop_that_fails_ends_with_exit_3_and_a_summary_that_says_why(tmp_path):
    """The wheel cannot reach the pad in 0.02 s from 6 in: the run stops
    itself (exit 3, not an internal error) and still writes its file and a
    summary with the reason."""
    out = tmp_path / "drop"
    drop = os.path.join(SRC, "configs", "rdt", "small.yaml")
    r = run(["run", drop, "--out", str(out), "--quiet", "--threads", "2", "--set", "fill.fill_pct=30",
             "--set", "wheel_test.spin_min_s=0.05", "--set", "wheel_test.spin_max_s=0.1",
             "--set", "wheel_test.max_fall_s=0.02"])
    assert r.returncode == 3, r.stderr
    assert "did not reach the pad" in r.stderr
    s = json.loads((out / "summary.json").read_text())
    assert s["status"].startswith("failed: ") and "max_fall_s" in s["status"]
    assert (out / "run.h5").exists() and not (out / "run.h5.partial").exists()


def test_the_instability_guard_stops_a_run_whose_state_breaks_down(tmp_path):
    """Gravity of 1e5 m/s^2 in the drum: in about 11 steps a sphere falls faster than
    half the spheres' elastic wave speed. The run stops there (exit 3), names
    the step, the particle and the likely causes, points to its last
    checkpoint, and keeps its outputs; no row of the broken state is
    written."""
    out = tmp_path / "run"
    r = run(["run", SMALL, "--out", str(out), "--quiet", "--threads", "2", "--set", "gravity_mps2=[0,-1e5,0]",
             "--set", "time.duration_s=0.05", "--set", "output.checkpoint_every_s=0.0001",
             "--set", "output.series_every_steps=1"])
    assert r.returncode == 3, r.stderr
    s = json.loads((out / "summary.json").read_text())
    status = s["status"]
    assert status.startswith("unstable: step ") and "particle id" in status and "above the bound" in status
    assert "time step" in status and "checkpoint.pfwstate" in status
    assert status in r.stderr
    with h5py.File(out / "run.h5") as f:
        assert f.attrs["status"] == status
        v = np.abs(f["series/energy/kinetic_translational_j"][:])
        assert np.all(np.isfinite(v))


def test_the_energy_guard_stops_a_run_that_creates_energy(tmp_path):
    """At 0.8 of the Rayleigh time (a step the loader accepts) the drum's
    contacts are no longer resolved and the run creates energy: 22.6 % of
    what it handles over 0.5 s, where 0.15 T_R creates 0.86 %, and no sphere
    gets fast or deep enough for the other guards. The energy guard (10 %)
    stops it (exit 3) with the figures, the cause and the last checkpoint;
    the same scene at 0.15 T_R completes."""
    out = tmp_path / "run"
    r = run(["run", SMALL, "--out", str(out), "--quiet", "--threads", "2", "--set", "time.rayleigh_fraction=0.8",
             "--set", "time.duration_s=0.5", "--set", "output.checkpoint_every_s=0.01"])
    assert r.returncode == 3, r.stderr
    status = json.loads((out / "summary.json").read_text())["status"]
    assert status.startswith("unstable: step ") and "the run has created" in status, status
    assert "(the bound is 10.000000 %)" in status and "Rayleigh limit" in status
    assert "checkpoint.pfwstate" in status and status in r.stderr
    with h5py.File(out / "run.h5") as f:
        assert f.attrs["status"] == status
    ok = tmp_path / "ok"
    r = run(["run", SMALL, "--out", str(ok), "--quiet", "--threads", "2", "--set", "time.duration_s=0.5"])
    assert r.returncode == 0, r.stderr


def test_the_link_guard_stops_a_drop_whose_carcass_tears(tmp_path):
    """Links of 200 N/m (step_limited, four orders below the rings' own
    stiffness) let the carcass stretch under its own weight and the charge:
    within a few hundred steps a link is 5 % over its rest length, ten times
    what the mail's rings ever stretch. The run stops (exit 3) naming the
    link, its nodes, the bound and the causes, and writes its summary."""
    out = tmp_path / "drop"
    drop = os.path.join(SRC, "configs", "rdt", "small.yaml")
    r = run(["run", drop, "--out", str(out), "--quiet", "--threads", "2", "--set", "carcass.link_law=step_limited",
             "--set", "carcass.link_stiffness_n_per_m=200"])
    assert r.returncode == 3, r.stderr
    s = json.loads((out / "summary.json").read_text())
    status = s["status"]
    assert status.startswith("unstable: step ") and "carcass link " in status and "(nodes " in status, status
    assert "(the bound is 5.000000 %)" in status and "link_stiffness_n_per_m" in status
    assert (out / "run.h5").exists() and not (out / "run.h5.partial").exists()


def test_snapshot_compression_on_by_default_and_off_when_asked(tmp_path):
    # The same short run twice: gzip snapshots by default, raw with
    # output.compress_snapshots false; the data are the same, the file's
    # size and the time spent writing are in summary.json.
    runs = {}
    for name, extra in (("gz", []), ("raw", ["--set", "output.compress_snapshots=false"])):
        out = tmp_path / name
        r = run(["run", SMALL, "--out", str(out), "--quiet", "--threads", "1", "--set", "time.duration_s=0.01",
                 "--set", "output.snapshot_every_steps=50", *extra])
        assert r.returncode == 0, r.stderr
        s = json.loads((out / "summary.json").read_text())
        assert s["run_h5_bytes"] == (out / "run.h5").stat().st_size
        assert s["output_seconds"]["snapshots_s"] > 0 and s["output_seconds"]["series_s"] > 0
        with h5py.File(out / "run.h5") as f:
            ds = f["snapshots"][sorted(f["snapshots"])[-1]]["position_m"]
            runs[name] = (s, ds.compression, ds[:], f.attrs["snapshot_compression"])
    assert runs["gz"][1] == "gzip" and runs["gz"][0]["snapshot_compression"] == "gzip"
    assert runs["raw"][1] is None and runs["raw"][0]["snapshot_compression"] == "none"
    assert runs["raw"][3] == "none"
    assert np.array_equal(runs["gz"][2], runs["raw"][2])
    assert runs["gz"][0]["run_h5_bytes"] < runs["raw"][0]["run_h5_bytes"]
