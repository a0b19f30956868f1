"""The small rolling drop test end to end (configs/rdt/small.yaml): the
whole sequence through the binary on 2 threads, its outputs, no escapes,
the energy balance, and its record through `pfwheel identify`.

Run by ctest (tests/cli/CMakeLists.txt) with PFWHEEL set to the binary and
Debian's /usr/bin/python3 (h5py, numpy).
"""
import json
import os
import subprocess

import h5py
import numpy as np
import pytest

PFWHEEL = os.environ.get("PFWHEEL", "pfwheel")
SRC = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
SMALL = os.path.join(SRC, "configs", "rdt", "small.yaml")
ENV = dict(os.environ, OMP_WAIT_POLICY="passive")


def run(args):
    return subprocess.run([PFWHEEL] + args, capture_output=True, text=True, env=ENV)


@pytest.fixture(scope="module")
def drop(tmp_path_factory):
    out = tmp_path_factory.mktemp("drop") / "small"
    r = run(["run", SMALL, "--out", str(out), "--threads", "2"])
    assert r.returncode == 0, r.stdout + r.stderr
    return out, r.stdout


def test_outputs_and_summary(drop):
    out, stdout = drop
    assert sorted(p.name for p in out.iterdir()) == ["record.csv", "run.h5", "run.xdmf", "summary.json"]
    s = json.loads((out / "summary.json").read_text())
    for key in ("particles", "escaped", "wall_seconds", "simulated_seconds", "particle_steps_per_s", "identified"):
        assert key in s, key
    assert s["status"] == "completed" and s["escaped"] == 0
    assert s["particles"] == 1350
    for key in ("zeta", "fd_hz", "fn_hz", "k_N_per_m", "c_Ns_per_m"):
        assert np.isfinite(s["identified"][key]) and s["identified"][key] > 0, key
    # The sequence: released, landed, ran after_impact_s (2.2 s) after the
    # first contact, within one DEM step.
    assert 0 < s["release_time_s"] < s["impact_time_s"]
    assert abs(s["simulated_seconds"] - s["impact_time_s"] - 2.2) <= s["time_step_s"] * 1.0001
    assert "identified (pia)" in stdout
    # The rig's motor as configured (small.yaml: a hub motor on the arm).
    assert s["rig_motor"] == {"reaction": "arm", "max_torque_nm": 500.0}


def test_stage_times_cover_every_step(drop):
    # stage_seconds_by_phase: the phases that took steps, and "all"; their
    # step counts add up to the run's, each stage's time to the total.
    s = json.loads((drop[0] / "summary.json").read_text())
    by = s["stage_seconds_by_phase"]
    assert set(by) == {"hold", "fall", "contact", "all"}
    assert sum(by[p]["steps"] for p in ("hold", "fall", "contact")) == by["all"]["steps"] == s["steps"]
    # The first list is built with the wheel, before the first step.
    assert by["all"]["neighbour_builds"] == s["neighbour_builds"] - 1
    stages = ("rig", "carcass", "mesh_update", "dem", "sensors", "escapes", "sequence")
    for p in by.values():
        assert all(p[k] >= 0 for k in stages)
        assert p["total"] == pytest.approx(sum(p[k] for k in stages), rel=1e-9)
        assert 0 <= p["neighbour_builds_for_meshes"] <= p["neighbour_builds"]
    assert by["all"]["total"] <= s["wall_seconds"]


def test_bench_on_a_drop_test_reports_its_stages():
    r = run(["bench", SMALL, "--steps", "40", "--settle-steps", "10", "--threads", "1", "--json"])
    assert r.returncode == 0, r.stderr
    j = json.loads(r.stdout)
    assert j["particles"] == 1350 and j["steps"] == 40 and j["drop_phase"] == "hold"
    assert j["particle_steps_per_s"] > 0
    d = j["drop_stage_seconds"]
    assert d["steps"] == 40 and d["total"] <= j["seconds"]
    assert set(d["dem_split"]) == set(j["stage_seconds"])


def test_energy_balance_closes_within_one_percent(drop):
    # motor work + potential energy lost + the energy at the start = kinetic +
    # elastic + dissipated (by kind). The coupling of rig, net and spheres is
    # first order in the step; at small.yaml's step (0.075 T_R) the gap
    # measured 0.62 %, halving with the step: 1 % is the bound.
    s = json.loads((drop[0] / "summary.json").read_text())
    eb = s["energy_balance"]
    assert abs(eb["relative_error"]) < 0.01, eb
    assert eb["motor_work_j"] > 0 and eb["potential_lost_j"] > 0
    assert eb["dissipated_spheres_j"] > 0 and eb["dissipated_carcass_j"] > 0


def test_sensors_in_run_h5(drop):
    out, _ = drop
    s = json.loads((out / "summary.json").read_text())
    with h5py.File(out / "run.h5") as f:
        t = f["sensors/time_s"][:]
        assert np.allclose(np.diff(t), 1.0 / 500.0, rtol=0, atol=1e-9)  # 500 Hz
        n = len(t)
        for name in ("accel_arm_mps2", "accel_record_mps2", "accel_centre_mps2", "wheel_angle_rad",
                     "wheel_speed_rpm", "pad_force_n", "phase"):
            assert f["sensors/" + name].shape == (n,), name
        assert f["sensors/carcass_radius_m"].shape == (n, 4)
        ang = f["sensors/wheel_angle_rad"][:]
        assert ang.min() >= 0 and ang.max() < 2 * np.pi
        rpm = f["sensors/wheel_speed_rpm"][:]
        assert abs(np.median(rpm) - 131) < 2  # the motor holds the set speed
        accel = f["sensors/accel_record_mps2"][:]
        phase = f["sensors/phase"][:]
        fall = accel[phase == 1]
        # In the fall the record reads the hub's free fall on its arm: the
        # trailing arm's lumped mass gives 0.9-1.05 g (docs/rig.md), never 0.
        assert -11.0 < np.median(fall[len(fall) // 2:]) < -8.0
        assert "config_text" in f.attrs and "code_version" in f.attrs
        assert f["wheel/balance_j"].shape[0] == f["wheel/time_s"].shape[0]
        # Self-describing: every dataset says its unit; codes and counts are
        # integers, the codes explained; the probe angles a numeric array;
        # series and snapshots compressed.
        datasets = []
        f.visititems(lambda name, o: datasets.append(name) if isinstance(o, h5py.Dataset) else None)
        assert datasets and all("units" in f[d].attrs for d in datasets), [d for d in datasets
                                                                          if "units" not in f[d].attrs]
        assert f["sensors/time_s"].attrs["units"] == "s" and f["sensors/pad_force_n"].attrs["units"] == "N"
        assert f["series/walls/rim/torque_nm"].attrs["units"] == "N m"
        for code in ("sensors/phase", "wheel/phase", "wheel/escaped", "series/step"):
            assert f[code].dtype.kind == "i" and f[code].attrs["units"] == "1", code
        assert f["sensors/phase"].attrs["codes"] == "0 hold, 1 fall, 2 contact, 3 done"
        assert list(f.attrs["radius_probe_angles_deg"]) == [-90.0, 0.0, 90.0, 180.0]
        # Snapshots compressed; the series, truncated on resume, not (docs/output_format.md).
        assert f["series/time_s"].compression is None and f["sensors/time_s"].compression is None
        assert f["snapshots/0000000/position_m"].compression == "gzip"
        # The wheel beside the spheres: rim and carcass surfaces, the links with their tensions.
        assert f["meshes/carcass/cells"].shape[1] == 3 and f["meshes/carcass_links/cells"].shape[1] == 2
        last = sorted(f["snapshots"])[-1]
        m = f["snapshots"][last]["meshes"]
        n_nodes = f["snapshots"][last]["meshes/carcass/position_m"].shape[0]
        assert m["carcass_links/position_m"].shape == (n_nodes, 3)
        assert m["carcass_links/tension_n"].shape == (f["meshes/carcass_links/cells"].shape[0],)
        assert m["carcass_links/tension_n"][:].max() > 0 and m["carcass_links/tension_n"][:].min() >= 0
        assert m["rim/position_m"].shape[1] == 3
        # The pad at its height once placed.
        assert np.allclose(m["pad/position_m"][:, 1], s["pad_height_m"]) and f["meshes/pad/cells"].shape == (2, 3)
        # Denser snapshots in the 0.25 s after the impact.
        times = sorted(f["snapshots"][k].attrs["time_s"] for k in f["snapshots"])
        gaps = np.diff(times)
        impact = s["impact_time_s"]
        after = [g for t, g in zip(times[1:], gaps) if impact < t <= impact + 0.25]
        assert after and max(after) < 0.2 * np.median(gaps)
        assert s["identified"]["mass_kg"] == pytest.approx(s["wheel_mass_kg"])
    # Each object its own temporal collection in run.xdmf, the particles first.
    xdmf = (out / "run.xdmf").read_text()
    grids = [line.split('"')[1] for line in xdmf.splitlines() if 'CollectionType="Temporal"' in line]
    assert grids == ["particles", "rim", "carcass", "carcass_links", "pad"], grids
    assert 'Name="tension_n"' in xdmf


def test_record_goes_through_pfwheel_identify(drop):
    out, _ = drop
    s = json.loads((out / "summary.json").read_text())
    r = run(["identify", str(out / "record.csv"), "--json"])
    assert r.returncode == 0, r.stderr
    j = json.loads(r.stdout)
    rec = j["records"][0]
    for key in ("zeta", "fd_hz", "fn_hz", "k_N_per_m", "c_Ns_per_m"):
        assert rec[key] == pytest.approx(s["identified"][key], rel=1e-12), key


def test_plot_drop_writes_a_figure(drop):
    out, _ = drop
    png = out / "drop.png"
    r = subprocess.run(["/usr/bin/python3", os.path.join(SRC, "postproc", "plot_drop.py"), str(out), "-o", str(png)],
                       capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    assert png.stat().st_size > 10_000  # a real figure, not an empty canvas


def test_identify_json_survives_a_record_whose_metadata_is_not_utf8(drop, tmp_path):
    """A byte that is not UTF-8 in a record's metadata (here: Latin-1 'é' in
    the source) is written as U+FFFD in the JSON, not an internal error."""
    out, _ = drop
    data = (out / "record.csv").read_bytes().replace(b"# source = pfwheel", b"# source = caf\xe9 pfwheel", 1)
    bad = tmp_path / "latin1.csv"
    bad.write_bytes(data)
    r = run(["identify", str(bad), "--json"])
    assert r.returncode == 0, r.stderr
    j = json.loads(r.stdout)
    assert j["records"][0]["zeta"] > 0
    assert j["records"][0]["metadata"]["source"].startswith("caf\ufffd pfwheel")
