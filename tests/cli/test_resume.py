"""Checkpoints and `pfwheel run --resume OUT`, end to end through the binary.

A run stopped by SIGTERM, or killed with SIGKILL at random moments and
resumed each time, must end with the outputs of the run that was never
stopped: record.csv byte for byte, every dataset of run.h5 bit for bit, and
the identified model of summary.json. Only the facts of the sessions differ
(wall times, command lines, thread counts). Run by ctest with PFWHEEL set to
the binary and Debian's /usr/bin/python3.
"""
import json
import os
import random
import signal
import subprocess
import time

import h5py
import pytest

PFWHEEL = os.environ.get("PFWHEEL", "pfwheel")
SRC = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
DROP = os.path.join(SRC, "configs", "rdt", "small.yaml")
DRUM = os.path.join(SRC, "configs", "drum_small.yaml")
ENV = dict(os.environ, OMP_WAIT_POLICY="passive")
CHECKPOINT = "checkpoint.pfwstate"

# A short drop of the reduced wheel (about 5 s on 2 cores): a 30 % fill, the
# hold cut to one revolution, a 1 cm drop and 2.4 s after impact (a full
# identification window and its impact detection), a checkpoint every 0.05 s simulated.
SHORT_DROP = ["--set", "fill.fill_pct=30", "--set", "wheel_test.spin_min_s=0.05",
              "--set", "wheel_test.spin_max_s=0.1", "--set", "wheel_test.drop_height_m=0.01",
              "--set", "wheel_test.after_impact_s=2.4", "--set", "output.checkpoint_every_s=0.05",
              "--set", "output.snapshot_every_steps=500"]
# The same with the outputs' cadences in simulated time (about the same
# rates): a resumed run must write the rows the whole one does.
SHORT_DROP_IN_TIME = SHORT_DROP[:-2] + ["--set", "output.snapshot_every_s=0.03",
                                        "--set", "output.series_every_s=0.003"]
SHORT_DRUM = ["--set", "time.duration_s=0.3", "--set", "output.checkpoint_every_s=0.02",
              "--set", "output.snapshot_every_steps=400", "--set", "output.series_every_steps=10"]

# Root attributes that describe a session, not the run's results.
SESSION_ATTRS = {"wall_seconds", "particle_steps_per_s", "command_line", "resumed_command_line", "threads", "resumes"}


def run(args, **kw):
    return subprocess.run([PFWHEEL] + args, capture_output=True, text=True, env=ENV, **kw)


def h5_contents(path):
    """Every dataset's bytes and every attribute but the session's, by path."""
    out = {}
    with h5py.File(path) as f:
        for k, v in f.attrs.items():
            if k not in SESSION_ATTRS:
                out["@" + k] = str(v)

        def visit(name, obj):
            for k, v in obj.attrs.items():
                out[name + "@" + k] = str(v)
            if isinstance(obj, h5py.Dataset):
                out[name] = (obj.dtype.str, obj.shape, obj[()].tobytes())
        f.visititems(visit)
    return out


def assert_same_outputs(a, b, drop):
    ha, hb = h5_contents(a / "run.h5"), h5_contents(b / "run.h5")
    assert sorted(ha) == sorted(hb)
    differ = [k for k in ha if ha[k] != hb[k]]
    assert not differ, differ[:10]
    assert (a / "run.xdmf").read_text() == (b / "run.xdmf").read_text()
    sa, sb = (json.loads((d / "summary.json").read_text()) for d in (a, b))
    keys = ["status", "steps", "simulated_seconds", "series_rows", "snapshots", "final_energies"]
    if drop:
        assert (a / "record.csv").read_bytes() == (b / "record.csv").read_bytes()
        keys += ["identified", "release_time_s", "impact_time_s", "energy_balance", "neighbour_builds", "escaped"]
    for k in keys:
        assert sa[k] == sb[k], k
    assert not (b / CHECKPOINT).exists()  # a finished run keeps no checkpoint


def start(args):
    return subprocess.Popen([PFWHEEL] + args, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, env=ENV)


def wait_for(path, timeout_s):
    deadline = time.time() + timeout_s
    while not path.exists() and time.time() < deadline:
        time.sleep(0.02)
    assert path.exists(), f"no {path} after {timeout_s} s"


def uninterrupted_drop(tmp_path_factory, name, args):
    out = tmp_path_factory.mktemp(name) / "drop"
    r = run(["run", DROP, "--out", str(out), "--quiet", "--threads", "2"] + args)
    assert r.returncode == 0, r.stderr
    return out


@pytest.fixture(scope="module")
def whole_drop(tmp_path_factory):
    return uninterrupted_drop(tmp_path_factory, "whole", SHORT_DROP)


@pytest.fixture(scope="module")
def whole_drop_in_time(tmp_path_factory):
    return uninterrupted_drop(tmp_path_factory, "whole_in_time", SHORT_DROP_IN_TIME)


@pytest.mark.parametrize("cadence", ["steps", "time"])
def test_a_drop_stopped_by_sigterm_and_resumed_equals_the_uninterrupted_run(whole_drop, whole_drop_in_time, cadence,
                                                                            tmp_path):
    whole_drop, args = (whole_drop, SHORT_DROP) if cadence == "steps" else (whole_drop_in_time, SHORT_DROP_IN_TIME)
    out = tmp_path / "drop"
    p = start(["run", DROP, "--out", str(out), "--quiet", "--threads", "2"] + args)
    wait_for(out / CHECKPOINT, 60)
    time.sleep(0.5)
    p.send_signal(signal.SIGTERM)
    assert p.wait(60) == 130
    # Stopped: the interrupted run's outputs, and the checkpoint to go on from.
    assert (out / CHECKPOINT).exists()
    assert json.loads((out / "summary.json").read_text())["status"] == "interrupted"
    # Resumed on another thread count: results do not depend on it.
    r = run(["run", "--resume", str(out), "--threads", "1"])
    assert r.returncode == 0, r.stderr
    assert "resuming" in r.stdout
    assert_same_outputs(whole_drop, out, drop=True)


def test_a_drop_killed_at_random_moments_and_resumed_each_time_equals_the_uninterrupted_run(whole_drop, tmp_path):
    """kill -9 12 times, at random moments: during the build, the hold, the
    fall, the contact, a snapshot or a checkpoint being written. Each time
    the run is resumed (or begun again when killed before its first
    checkpoint), until it completes, and its outputs must be the whole
    run's. A run that completes before the twelfth kill (a fast machine
    gets further between kills) is compared, and the kills go on in a new
    run folder, so that the count does not depend on the machine's speed."""
    seed = int(os.environ.get("PFW_KILL_SEED", "20261218"))
    rng = random.Random(seed)
    runs = 0
    out = tmp_path / "drop0"
    kills = resumes = restarts = 0
    while True:
        if (out / CHECKPOINT).exists():
            args = ["run", "--resume", str(out), "--quiet", "--threads", "2"]
            resumes += 1
        else:
            args = ["run", DROP, "--out", str(out), "--quiet", "--threads", "2"] + SHORT_DROP
            restarts += 1
        p = start(args)
        if kills < 12:
            try:
                p.wait(rng.uniform(0.2, 1.5))
            except subprocess.TimeoutExpired:
                p.kill()
                p.wait()
                kills += 1
                # Whatever the moment, the checkpoint left is whole (or absent).
                if (out / CHECKPOINT).exists():
                    assert (out / CHECKPOINT).read_bytes().startswith(b"pfwheel checkpoint\n")
                continue
        rc = p.wait(120)
        err = p.stderr.read().decode()
        assert rc == 0, f"seed {seed}: exit {rc} after {kills} kills: {err}"
        assert_same_outputs(whole_drop, out, drop=True)
        runs += 1
        if kills >= 12:
            break
        out = tmp_path / f"drop{runs}"
    print(f"seed {seed}: {kills} kills, {resumes} resumes, {restarts} starts, {runs} runs completed")
    assert resumes >= 5, "too few kills came after a checkpoint to test the resume"


def test_a_scene_run_stopped_by_sigint_and_resumed_equals_the_uninterrupted_run(tmp_path):
    whole, cut = tmp_path / "whole", tmp_path / "cut"
    r = run(["run", DRUM, "--out", str(whole), "--quiet", "--threads", "2"] + SHORT_DRUM)
    assert r.returncode == 0, r.stderr
    p = start(["run", DRUM, "--out", str(cut), "--quiet", "--threads", "2"] + SHORT_DRUM)
    wait_for(cut / CHECKPOINT, 60)
    p.send_signal(signal.SIGINT)
    assert p.wait(60) == 130
    r = run(["run", "--resume", str(cut), "--quiet", "--threads", "2"])
    assert r.returncode == 0, r.stderr
    assert_same_outputs(whole, cut, drop=False)


def test_resume_refuses_what_it_cannot_continue(tmp_path, whole_drop):
    # A folder without a checkpoint (here: a finished run's).
    r = run(["run", "--resume", str(whole_drop)])
    assert r.returncode == 2 and "no checkpoint" in r.stderr, r.stderr
    # A config beside --resume.
    r = run(["run", DROP, "--resume", str(whole_drop)])
    assert r.returncode == 2 and "--resume" in r.stderr, r.stderr
    # A damaged checkpoint: one byte flipped in the middle.
    out = tmp_path / "drum"
    p = start(["run", DRUM, "--out", str(out), "--quiet", "--threads", "2"] + SHORT_DRUM)
    wait_for(out / CHECKPOINT, 60)
    p.send_signal(signal.SIGTERM)
    assert p.wait(60) == 130
    data = bytearray((out / CHECKPOINT).read_bytes())
    data[len(data) // 2] ^= 0xFF
    (out / CHECKPOINT).write_bytes(bytes(data))
    before = sorted(x.name for x in out.iterdir())
    r = run(["run", "--resume", str(out)])
    assert r.returncode == 2 and "checksum" in r.stderr, r.stderr
    assert sorted(x.name for x in out.iterdir()) == before  # nothing touched


def test_an_ensemble_spins_up_once_and_drops_from_the_saved_state(whole_drop, tmp_path):
    """wheel_test.ensemble_drops = 3: one hold, saved; three drops released
    0, 1/3 and 2/3 of a revolution after it. The first is the plain run's
    drop bit for bit; the others meet the pad at other phases and differ.
    Run again, nothing is recomputed; killed in a drop, run again, that drop
    goes on from its checkpoint and ends as it would have."""
    out = tmp_path / "ens"
    args = ["run", DROP, "--out", str(out), "--quiet", "--threads", "2"] + SHORT_DROP + \
        ["--set", "wheel_test.ensemble_drops=3"]
    r = run(args)
    assert r.returncode == 0, r.stderr
    e = json.loads((out / "ensemble.json").read_text())
    assert e["status"] == "completed" and not e["spun_up"]["reused"]
    assert (out / "spun_up.pfwstate").exists()
    assert [d["release_phase_deg"] for d in e["drops"]] == pytest.approx([0, 120, 240])
    records = [(out / d["folder"] / "record.csv").read_bytes() for d in e["drops"]]
    assert records[0] == (whole_drop / "record.csv").read_bytes()
    assert records[1] != records[0] and records[2] != records[0]
    # Each later drop is released where the earlier one was still held.
    rel = [d["release_time_s"] for d in e["drops"]]
    assert rel[0] < rel[1] < rel[2]
    zeta = [d["identified"]["zeta"] for d in e["drops"]]
    stats = e["identified"]["zeta"]
    assert stats["n"] == 3 and stats["mean"] == pytest.approx(sum(zeta) / 3, rel=1e-12)
    assert stats["ci95"][0] < stats["mean"] < stats["ci95"][1]

    # Again: the spun-up state and every drop reused.
    t0 = time.time()
    r = run(args)
    assert r.returncode == 0, r.stderr
    e2 = json.loads((out / "ensemble.json").read_text())
    assert e2["spun_up"]["reused"] and all(d["reused"] for d in e2["drops"])
    assert e2["identified"] == e["identified"]
    assert time.time() - t0 < 10

    # Killed in the second drop: the next run goes on from its checkpoint.
    second = out / "drop_02"
    reference = (second / "record.csv").read_bytes()
    for f in second.iterdir():
        f.unlink()
    p = start(args)
    wait_for(second / CHECKPOINT, 120)
    time.sleep(0.3)
    p.kill()
    p.wait()
    r = run(args)
    assert r.returncode == 0, r.stderr
    e3 = json.loads((out / "ensemble.json").read_text())
    assert [d["reused"] for d in e3["drops"]] == [True, False, True]
    assert (second / "record.csv").read_bytes() == reference
    assert e3["identified"] == e["identified"]


def test_a_full_disk_stops_before_writing_and_the_run_resumes_once_there_is_room(tmp_path):
    # The file size limit (ulimit -f, with SIGXFSZ ignored so that a write
    # past it fails with EFBIG as on a full disk) of 8 MB, under which this
    # run cannot finish: the writer wants room for the next snapshot and
    # 4 MiB besides. The run must stop before the snapshot that would not
    # fit (exit 1, the reason and the checkpoint named), leave run.h5.partial
    # whole, and resume to the uninterrupted run's outputs once the limit is gone.
    import resource

    def small_disk():
        resource.setrlimit(resource.RLIMIT_FSIZE, (8_000_000, 8_000_000))
        signal.signal(signal.SIGXFSZ, signal.SIG_IGN)

    args = ["--quiet", "--threads", "1", "--set", "time.duration_s=0.1", "--set", "output.snapshot_every_steps=50",
            "--set", "output.checkpoint_every_s=0.01"]
    whole, cut = tmp_path / "whole", tmp_path / "cut"
    r = run(["run", DRUM, "--out", str(whole)] + args)
    assert r.returncode == 0, r.stderr
    assert (whole / "run.h5").stat().st_size + (4 << 20) > 8_000_000  # the limit does bite
    r = run(["run", DRUM, "--out", str(cut)] + args, preexec_fn=small_disk)
    assert r.returncode == 1, r.stderr
    assert "output failed" in r.stderr and "file size limit" in r.stderr and "stopped before writing" in r.stderr
    assert "--resume " + str(cut) in r.stderr and "HDF5-DIAG" not in r.stderr
    assert (cut / CHECKPOINT).exists() and (cut / "run.h5.partial").exists() and not (cut / "summary.json").exists()
    with h5py.File(cut / "run.h5.partial") as f:  # whole: it opens and reads
        assert f.attrs["status"] == "running" and len(f["snapshots"]) > 0
    r = run(["run", "--resume", str(cut), "--quiet", "--threads", "1"])
    assert r.returncode == 0, r.stderr
    assert_same_outputs(whole, cut, drop=False)


def test_an_output_folder_that_cannot_be_made_is_refused(tmp_path):
    blocker = tmp_path / "a_file"
    blocker.write_text("")
    r = run(["run", DRUM, "--out", str(blocker / "out"), "--quiet", "--set", "time.duration_s=0.01"])
    assert r.returncode == 2, r.stderr
    assert str(blocker / "out") in r.stderr and "cannot create the output folder" in r.stderr
