"""The rigid annular drum (configs/drum_annulus.yaml; issue 14, item 6) end to
end through the binary: the charge measures on a scene run, either side of the
critical speed, resumed inside the window, and the configs it refuses. Run by
ctest with PFWHEEL set to the binary and Debian's /usr/bin/python3.

A small bed (600 spheres, 9 % of the annulus' 6,502) keeps each run to seconds.
"""
import math
import os
import shutil
import signal
import subprocess
import time

import h5py
import numpy as np
import pytest

from pfw_runs import ENV, PFWHEEL, SRC, run, summary

DRUM = os.path.join(SRC, "configs", "drum_annulus.yaml")
R_M, G = 0.3048, 9.81
DAVIS_RPM = 30.0 / math.pi * math.sqrt(G / R_M)  # 54.2 rpm


def small(rpm, spin_up=2, revolutions=2, settle_s=0.3):
    """Overrides for a 600-sphere bed at rpm, with its run just long enough."""
    end_s = settle_s + (spin_up + revolutions) * 60.0 / rpm
    args = ["--set", "particles.count=600", "--set", f"time.duration_s={end_s + 1e-3}",
            "--set", f"charge_measures.spin_up_revolutions={spin_up}",
            "--set", f"charge_measures.revolutions={revolutions}",
            "--set", "output.snapshot_every_steps=20000"]
    for w in (0, 1):
        args += ["--set", f"walls[{w}].motion.rpm={rpm}", "--set", f"walls[{w}].motion.start_s={settle_s}"]
    return args


ROLLING = ["--set", "contact.rolling=epsd", "--set", "materials[0].rolling_friction=0.2"]


def test_centrifuged_charge_above_the_critical_speed(tmp_path):
    # 131 rpm: Fr = 5.9, with rolling resistance. A thin bed (about 1.3
    # layers on the outer wall) started in rigid rotation is pressed against
    # the drum and rides with it as a rigid body: every sphere co-rotates,
    # moves hardly at all relative to the drum, and the lopsided charge's
    # lab-frame centre, which goes round with the drum, averages to the axis.
    out = str(tmp_path / "fast")
    run(DRUM, *small(131), *ROLLING, "--out", out, "--threads", "2", "--quiet")
    s = summary(out)
    c = s["charge"]
    assert s["status"] == "completed"
    assert s["periodic"] == {"axis": "z", "min_m": -0.0254, "max_m": 0.0254}
    for k in ("com_offset_mm", "granular_temperature_frac", "fraction_near_wall", "fraction_corotating",
              "revolutions_measured", "com_drift_mm"):
        assert isinstance(c[k], float), k
    assert abs(c["revolutions_measured"] - 2.0) <= 5.0 / 360.0 + 1e-9
    assert abs(c["mean_rpm"] - 131) < 1e-9  # a prescribed wall: exactly its rate
    fr = (131 * math.pi / 30) ** 2 * R_M / G
    assert abs(c["froude_number"] - fr) < 1e-9
    assert abs(c["davis_rpm"] - DAVIS_RPM) < 1e-9
    assert c["fraction_corotating"] == 1.0, c
    assert c["granular_temperature_frac"] < 0.02, c
    assert c["com_offset_mm"] < 5.0 and c["steady"], c  # a bed at rest at the bottom: ~250 mm
    # Every sphere between the walls and (to a skin) in the periodic slab.
    with h5py.File(os.path.join(out, "run.h5")) as f:
        last = sorted(f["snapshots"])[-1]
        x = f["snapshots"][last]["position_m"][:]
    rho = np.hypot(x[:, 0], x[:, 1])
    assert rho.min() > 0.127 and rho.max() < 0.3048
    assert x[:, 2].min() >= -0.0254 - 0.0016 and x[:, 2].max() < 0.0254 + 0.0016


def test_spheres_free_to_roll_swing_relative_to_the_drum(tmp_path):
    # The same without rolling resistance: the spheres stay on the wall, but
    # in the drum's frame gravity turns at omega, and a sphere rolling without
    # slipping on the wall takes (5/7) of its tangential component, so its
    # velocity relative to the wall swings with amplitude (5/7) g / omega
    # (centrifugal and Coriolis forces are radial and do not enter): an rms
    # over a turn, over omega R, of (5/7) / (sqrt(2) Fr) = 0.086. That swing is
    # a floor: a free-rolling layer can also creep round the drum as a whole
    # (measured: 0.074-0.106 after 3-12 turns), so only the floor is checked,
    # at 10 % below it for the second layer rolling on the first and
    # (R - r) / R = 0.98.
    out = str(tmp_path / "rolling")
    run(DRUM, *small(131), "--out", out, "--threads", "2", "--quiet")
    c = summary(out)["charge"]
    fr = (131 * math.pi / 30) ** 2 * R_M / G
    floor = (5.0 / 7.0) / (math.sqrt(2.0) * fr)
    assert c["fraction_near_wall"] > 0.95, c
    assert 0.9 * floor < c["granular_temperature_frac"] < 0.25, (c["granular_temperature_frac"], floor)


def test_cascading_charge_below_the_critical_speed(tmp_path):
    # 25 rpm: Fr = 0.21. The bed stays at the bottom, turning over within
    # itself: no sphere keeps up with the drum, the charge's centre stays far
    # off the axis (a bed at the bottom of the annulus: ~250 mm), and the
    # spheres move fast relative to the drum's rigid rotation.
    out = str(tmp_path / "slow")
    run(DRUM, *small(25, spin_up=1, revolutions=2), "--out", out, "--threads", "2", "--quiet")
    c = summary(out)["charge"]
    assert c["fraction_corotating"] < 0.2, c
    assert c["com_offset_mm"] > 200.0, c
    assert c["granular_temperature_frac"] > 0.5, c


def test_stopped_and_resumed_inside_the_window_measures_the_same(tmp_path):
    common = [DRUM, *small(131), *ROLLING, "--threads", "1", "--quiet"]
    whole = str(tmp_path / "whole")
    t0 = time.time()
    run(*common, "--out", whole)
    wall = time.time() - t0
    out = str(tmp_path / "stopped")
    # The window is the last 2 of 4 revolutions after the settle: a stop at
    # 0.8 of the whole run's wall time falls in it. On a machine that got
    # faster since (the whole run shared the cores with other tests), the run
    # can finish first; then it is stopped again, earlier.
    delay_s = 0.8 * wall
    for _ in range(4):
        shutil.rmtree(out, ignore_errors=True)
        p = subprocess.Popen([PFWHEEL, "run", *common, "--out", out], env=ENV)
        time.sleep(delay_s)
        p.send_signal(signal.SIGTERM)
        rc = p.wait(timeout=120)
        if rc == 130:
            break
        assert rc == 0, rc  # finished before the signal
        delay_s *= 0.6
    else:
        pytest.fail("the run finished before each of four SIGTERMs")
    run("--resume", out, "--threads", "1", "--quiet")
    assert summary(out)["charge"] == summary(whole)["charge"]


def test_same_bits_at_one_and_two_threads(tmp_path):
    # Above the size at which the loops go parallel (2,048): a periodic bed at
    # 1 and 2 threads ends in the same state, bit for bit.
    outs = []
    for t in (1, 2):
        out = str(tmp_path / f"t{t}")
        run(DRUM, "--set", "particles.count=2500", "--set", "time.duration_s=0.1", "--set",
            "walls[0].motion.start_s=0.05", "--set", "walls[1].motion.start_s=0.05",
            "--set", "charge_measures.revolutions=0", "--out", out, "--threads", str(t), "--quiet")
        with h5py.File(os.path.join(out, "run.h5")) as f:
            last = sorted(f["snapshots"])[-1]
            outs.append((f["snapshots"][last]["position_m"][:], f["snapshots"][last]["velocity_mps"][:]))
    assert np.array_equal(outs[0][0], outs[1][0]) and np.array_equal(outs[0][1], outs[1][1])


def refused(tmp_path, *sets):
    out = tmp_path / "bad"
    args = [DRUM, "--out", str(out), "--quiet"]
    for s in sets:
        args += ["--set", s]
    p = run(*args, check=False)
    assert p.returncode == 2, p.stderr
    assert not out.exists()  # nothing written
    return p.stderr


def test_bad_configs_are_refused_before_anything_is_written(tmp_path):
    e = refused(tmp_path, "periodic.axis=x")
    assert "drum_annulus.yaml" in e and "walls[0].axis" in e and "same all along its axis x" in e
    e = refused(tmp_path, "walls[0].length_m=0.3")
    assert "walls[0].length_m" in e and "0.3" in e
    e = refused(tmp_path, "gravity_mps2=[0, -9.81, 1]")
    assert "gravity_mps2" in e and "periodic axis z" in e
    e = refused(tmp_path, "periodic.max_m=0.02")
    assert "periodic.max_m" in e and "3 neighbour cells" in e
    e = refused(tmp_path, "time.duration_s=2")
    assert "time.duration_s" in e and "charge window" in e
    e = refused(tmp_path, "walls[0].facing=outward")
    assert "charge_measures.revolutions" in e and "vessel" in e
