"""Spin runs (wheel_test.mode spin), their charge measures, and the critical
speed from a sweep of them (postproc/critical_speed.py), end to end on the
reduced wheel of configs/sweeps/spin_small.yaml. Run by ctest with PFWHEEL
set to the binary and Debian's /usr/bin/python3.
"""
import json
import math
import os
import signal
import subprocess
import time

import pytest

from pfw_runs import ENV, PFWHEEL, SRC, run, summary

SPIN = os.path.join(SRC, "configs", "sweeps", "spin_small.yaml")
SCRIPT = os.path.join(SRC, "postproc", "critical_speed.py")
R_M = 0.3048


def davis_rpm(g):
    return 30.0 / math.pi * math.sqrt(g / R_M)


# A quick spin run: half fill, one revolution measured.
QUICK = ["--set", "fill.fill_pct=50", "--set", "wheel_test.charge_revolutions=1"]


def test_a_spin_run_measures_the_charge(tmp_path):
    out = str(tmp_path / "spin")
    rpm = davis_rpm(9.81) * math.sqrt(1.1)
    p = run(SPIN, *QUICK, "--set", f"wheel_test.rpm={rpm}", "--out", out, "--threads", "1")
    assert "spin run" in p.stdout and "co-rotating" in p.stdout
    s = summary(out)
    c = s["charge"]
    assert s["mode"] == "spin" and s["status"] == "completed" and s["identified"] is None
    assert s["release_time_s"] < 0 and not os.path.exists(os.path.join(out, "record.csv"))
    # The keys of issue 14, and more.
    for k in ("com_offset_mm", "granular_temperature_frac", "fraction_near_wall", "fraction_corotating",
              "revolutions_measured"):
        assert isinstance(c[k], float), k
    # The drift compares the window's first and last whole revolutions: one
    # revolution has no two, so it is null and the window is not called steady.
    assert "com_drift_mm" in c and c["com_drift_mm"] is None and c["steady"] is False
    # One revolution, to within one sample (5 degrees of wheel turn).
    assert abs(c["revolutions_measured"] - 1.0) <= 5.0 / 360.0 + 1e-9
    assert abs(c["mean_rpm"] - rpm) < 0.02 * rpm  # the motor holds its speed
    assert abs(c["froude_number"] - 1.1) < 0.05 and abs(c["davis_rpm"] - davis_rpm(9.81)) < 1e-9
    assert 0.0 <= c["fraction_near_wall"] <= 1.0 and 0.0 <= c["fraction_corotating"] <= 1.0
    assert c["com_offset_mm"] < 1e3 * R_M and c["granular_temperature_frac"] > 0.0


def test_a_spin_run_stopped_and_resumed_measures_the_same(tmp_path):
    rpm = davis_rpm(9.81) * math.sqrt(0.6)
    common = [SPIN, *QUICK, "--set", f"wheel_test.rpm={rpm}", "--threads", "1", "--quiet"]
    whole = str(tmp_path / "whole")
    t0 = time.time()
    run(*common, "--out", whole)
    wall = time.time() - t0
    out = str(tmp_path / "stopped")
    p = subprocess.Popen([PFWHEEL, "run", *common, "--out", out], env=ENV)
    time.sleep(0.7 * wall)  # within the measuring window (the hold takes about half)
    p.send_signal(signal.SIGTERM)
    assert p.wait(timeout=120) == 130
    run("--resume", out, "--threads", "1", "--quiet")
    # Bit for bit: every charge measure, and the hold's end.
    assert summary(out)["charge"] == summary(whole)["charge"]


def test_a_spin_run_has_no_ensemble(tmp_path):
    p = run(SPIN, "--set", "wheel_test.ensemble_drops=3", "--out", str(tmp_path / "x"), check=False)
    assert p.returncode == 2 and "wheel_test.ensemble_drops" in p.stderr and "spin run" in p.stderr
    assert not (tmp_path / "x").exists()


def test_critical_speed_from_a_tiny_sweep(tmp_path):
    g = 9.81
    f = tmp_path / "tiny_map.yaml"
    # The grid sets the fill, the points the speeds: give every point both.
    f.write_text(f"base: {SPIN}\npoints:\n" + "".join(
        f"  - wheel_test.rpm: {davis_rpm(g) * math.sqrt(fr):.4f}\n    fill.fill_pct: 50\n"
        f"    wheel_test.charge_revolutions: 1\n" for fr in (0.15, 0.45, 0.8, 1.1)))
    out = tmp_path / "out"
    subprocess.run([PFWHEEL, "sweep", str(f), "--out", str(out), "--jobs", "2", "--quiet"], check=True, env=ENV)
    p = subprocess.run(["/usr/bin/python3", SCRIPT, str(out), "--out", str(tmp_path / "fig")], capture_output=True,
                       text=True)
    assert p.returncode == 0, p.stderr
    with open(tmp_path / "fig" / "critical_speed.json") as j:
        res = json.load(j)
    (e,) = res["charge"]
    assert e["fill_pct"] == 50 and e["gravity_mps2"] == pytest.approx(g)
    assert e["davis_rpm"] == pytest.approx(davis_rpm(g))
    # Watanabe's speed is above Davis' (sin(theta) sqrt(1 - J) < 1).
    assert e["watanabe_rpm"] > e["davis_rpm"]
    if e["status"] == "estimated":
        # Inside the grid, with the grid's resolution as its uncertainty.
        assert 0.15 <= e["froude_critical"] <= 1.1
        assert e["froude_critical_uncertainty"] <= (0.8 - 0.15) / 2 + 1e-9
        assert e["critical_rpm"] == pytest.approx(davis_rpm(g) * math.sqrt(e["froude_critical"]))
    else:  # never an extrapolated number
        assert "critical_rpm" not in e and ("below" in e["status"] or "above" in e["status"])
    for png in ("critical_map.png", "charge_vs_froude.png"):
        assert (tmp_path / "fig" / png).stat().st_size > 10000
    h = subprocess.run(["/usr/bin/python3", SCRIPT, "--help"], capture_output=True, text=True)
    assert h.returncode == 0 and "Watanabe (1999)" in h.stdout and "--repose-deg" in h.stdout


def test_the_charge_scales_with_gravity_as_davis_predicts(tmp_path):
    """Davis' scaling (critical speed proportional to sqrt(g)) is dynamic
    similarity at equal Froude number: with rigid spheres of constant
    restitution and friction, the motion at g and omega is the motion at g'
    and omega sqrt(g'/g) with time stretched. Hertz spheres break it only
    through their overlaps (delta / r ~ (rho g r / E)^(2/3): 2e-3 on Earth,
    7e-4 on the Moon for the softened PP here), so the charge measures at
    equal Fr must agree between Moon and Earth within the noise of one
    measured revolution: the reduced map (docs/critical_speed.md) showed
    granular temperatures and centre-of-mass offsets within 3 % and 2 % at
    every fill and Fr, co-rotating fractions within 0.15. The critical speed
    from the co-rotating crossing then scales with exponent 1/2 within its
    own bracket uncertainty."""
    # 0.08 as well: the co-rotating fraction at 0.15 lies near the 0.5 of the
    # criterion (0.40 on Earth, 0.52 on the Moon, 2026-12-20), so the grid
    # must reach below it for both crossings to be bracketed.
    froudes = (0.08, 0.15, 0.3, 0.9)
    gravities = {"moon": 1.62, "earth": 9.81}
    pts = ""
    for g in gravities.values():
        for fr in froudes:
            pts += (f"  - wheel_test.rpm: {davis_rpm(g) * math.sqrt(fr):.4f}\n    gravity_mps2: [0, -{g}, 0]\n"
                    f"    fill.fill_pct: 65\n    wheel_test.charge_revolutions: 1\n")
    f = tmp_path / "davis.yaml"
    f.write_text(f"base: {SPIN}\npoints:\n{pts}")
    out = tmp_path / "out"
    subprocess.run([PFWHEEL, "sweep", str(f), "--out", str(out), "--jobs", "2", "--quiet"], check=True, env=ENV)
    charge = {}
    for k, name in enumerate(sorted(os.listdir(out / "points"))):
        g = list(gravities.values())[k // len(froudes)]
        charge[(g, froudes[k % len(froudes)])] = summary(out / "points" / name)["charge"]
    for fr in froudes:
        m, e = charge[(1.62, fr)], charge[(9.81, fr)]
        assert abs(m["froude_number"] - e["froude_number"]) < 0.01 * fr
        # 5 %: the 3 % seen over the reduced map, with a margin for one revolution instead of two.
        assert abs(m["granular_temperature_frac"] / e["granular_temperature_frac"] - 1) < 0.05, (fr, m, e)
        assert abs(m["com_offset_mm"] / e["com_offset_mm"] - 1) < 0.05, (fr, m, e)
        assert abs(m["fraction_corotating"] - e["fraction_corotating"]) < 0.2, (fr, m, e)
    # The critical speed of each gravity from the co-rotating crossing.
    p = subprocess.run(["/usr/bin/python3", SCRIPT, str(out), "--no-plots"], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    with open(out / "critical_speed.json") as j:
        est = {round(e["gravity_mps2"], 2): e for e in json.load(j)["charge"]}
    assert all(e["status"] == "estimated" for e in est.values()), est
    n_m, n_e = est[1.62]["critical_rpm"], est[9.81]["critical_rpm"]
    exponent = math.log(n_e / n_m) / math.log(9.81 / 1.62)
    # Its uncertainty from each estimate's (half its bracket), propagated.
    u = math.hypot(est[1.62]["critical_rpm_uncertainty"] / n_m,
                   est[9.81]["critical_rpm_uncertainty"] / n_e) / math.log(9.81 / 1.62)
    print(f"critical speed Moon {n_m:.3g} rpm, Earth {n_e:.3g} rpm: exponent {exponent:.3f} +- {u:.3f} (Davis 0.5)")
    assert abs(exponent - 0.5) <= 2 * u
