"""The drop-test estimators of postproc/critical_speed.py (drop_estimates):
a smooth step of the timefit's zeta in Fr, and the thesis's reading (the
speed at which the mean zeta per speed falls through 0.3). On synthetic drops
with a known step both recover it; there is no estimate where the damping
rises, where the step lies outside the drops, or with fewer than 5 drops;
drops outside the timefit's certified set are left out; each drop of an
ensemble is its own point. Standard library, numpy and scipy (Debian's
python3-scipy)."""
import math
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "postproc"))
import critical_speed  # noqa: E402

NAN = float("nan")
FN_HZ = 4.0  # inside the timefit's certified fn range (3-25 Hz)


def rows(frs, zetas, fill=90.0, g=9.81, certified=None):
    """One drop per row, its timefit zeta as given; an uncertified drop's
    timefit did not converge. The PIA's zeta is put at 0.9 (uncertified) to
    show that the estimators do not read it."""
    certified = certified or [1] * len(frs)
    return [{"status": "completed", "zeta": "0.9", "_fill": fill, "_g": g, "_fr": fr, "_rpm": 100.0 * fr,
             "_drops": [(0.9, False, z if c else NAN, FN_HZ if c else NAN)]}
            for fr, z, c in zip(frs, zetas, certified)]


def step(fr, z_lo, z_hi, fr_c, width):
    return z_hi + (z_lo - z_hi) / (1.0 + math.exp(-(fr - fr_c) / width))


FRS = [0.0, 0.1, 0.2, 0.35, 0.5, 0.66, 1.0, 1.5, 2.6, 5.8]


def test_a_falling_step_is_found_where_it_was_put():
    # zeta 0.3 below the transition, 0.05 above, Fr_c 0.6, width 0.08, with
    # a deterministic +-0.01 ripple (4 % of the step) standing in for scatter.
    zetas = [step(fr, 0.05, 0.30, 0.6, 0.08) + 0.01 * (-1) ** i for i, fr in enumerate(FRS)]
    (e,) = critical_speed.drop_estimates(rows(FRS, zetas))
    assert e["status"] == "estimated", e
    # Within its uncertainty of the true Fr_c; the uncertainty is at least
    # half the bracket of drops (0.5-0.66) and no more than the bracket.
    assert abs(e["froude_critical"] - 0.6) < e["froude_critical_uncertainty"], e
    assert 0.08 <= e["froude_critical_uncertainty"] < 0.16, e
    assert e["zeta_below"] > e["zeta_above"]
    assert e["pia_certified_drops"] == 0 and e["estimator"] == "timefit zeta"


def test_the_thesiss_heavy_to_light_fall_is_read_both_ways():
    # The thesis's transition: zeta 0.85 below, 0.03 above (Table 4-1), here
    # at Fr 1.2. The PIA cannot certify the heavy side; the timefit can.
    zetas = [step(fr, 0.03, 0.85, 1.2, 0.1) for fr in FRS]
    (e,) = critical_speed.drop_estimates(rows(FRS, zetas))
    assert e["status"] == "estimated" and abs(e["froude_critical"] - 1.2) < e["froude_critical_uncertainty"], e
    t = e["thesis_reading"]
    # Through 0.3 between Fr 1.0 (0.85 - 0.82 * 0.12 = 0.75) and 1.5 (0.08):
    # linear there, about Fr 1.34, and the uncertainty is half that bracket.
    assert t["status"] == "estimated", t
    assert 1.0 < t["froude_critical"] < 1.5 and t["froude_critical_uncertainty"] == 0.25, t
    assert abs(t["rpm"] - 100.0 * t["froude_critical"]) < 1e-9  # linear in rpm as in Fr here (rpm = 100 Fr)
    z1, z2 = zetas[6], zetas[7]
    assert abs(t["froude_critical"] - (1.0 + (z1 - 0.3) / (z1 - z2) * 0.5)) < 1e-12


def test_a_rising_step_is_not_the_thesiss_transition():
    zetas = [step(fr, 0.30, 0.05, 0.6, 0.08) for fr in FRS]  # zeta rises with speed
    (e,) = critical_speed.drop_estimates(rows(FRS, zetas))
    assert e["status"].startswith("no estimate: zeta rises"), e
    assert e["thesis_reading"]["status"].startswith("no estimate: the mean zeta rises through 0.3"), e


def test_the_thesiss_reading_needs_a_single_fall():
    # Scatter about 0.3 on the heavy side (0.35, 0.28, 0.34, ...) crosses the
    # level several times: no reading, though the step fit may still place it.
    zetas = [0.35, 0.28, 0.34, 0.36, 0.33, 0.05, 0.04, 0.05, 0.03, 0.04]
    t = critical_speed.drop_estimates(rows(FRS, zetas))[0]["thesis_reading"]
    assert t["status"] == "no estimate: the mean zeta crosses 0.3 3 times between the speeds, not once: no single fall", t
    zetas = [0.2] * len(FRS)
    t = critical_speed.drop_estimates(rows(FRS, zetas))[0]["thesis_reading"]
    assert t["status"].startswith("no estimate: the mean zeta does not fall through 0.3"), t


def test_a_step_beyond_the_drops_is_not_an_estimate():
    zetas = [step(fr, 0.05, 0.30, 9.0, 0.5) for fr in FRS]  # the fall beyond the fastest drop (Fr 5.8)
    (e,) = critical_speed.drop_estimates(rows(FRS, zetas))
    assert e["status"] != "estimated", e


def test_drops_outside_the_timefits_certified_set_are_left_out():
    # The step of the first test, with four drops whose timefit did not
    # converge: the estimate is the same as without them.
    zetas = [step(fr, 0.05, 0.30, 0.6, 0.08) + 0.01 * (-1) ** i for i, fr in enumerate(FRS)]
    flags = [0 if i in (1, 3, 7, 9) else 1 for i in range(len(FRS))]
    (e,) = critical_speed.drop_estimates(rows(FRS, zetas, certified=flags))
    assert e["points"] == 6 and e["uncertified_left_out"] == 4, e
    assert e["uncertified_froude"] == [FRS[i] for i in (1, 3, 7, 9)]
    assert e["status"] == "estimated" and abs(e["froude_critical"] - 0.6) < e["froude_critical_uncertainty"], e
    # A converged timefit outside the set (zeta 0.95 > 0.9; fn 2 Hz < 3 Hz) is left out too.
    r = rows(FRS, zetas)
    r[1]["_drops"] = [(0.9, False, 0.95, FN_HZ)]
    r[3]["_drops"] = [(0.9, False, 0.2, 2.0)]
    (e,) = critical_speed.drop_estimates(r)
    assert e["points"] == 8 and e["uncertified_froude"] == [FRS[1], FRS[3]], e
    # With only four certified, no estimate, and the message says why.
    flags = [0 if i < 6 else 1 for i in range(len(FRS))]
    (e,) = critical_speed.drop_estimates(rows(FRS, zetas, certified=flags))
    assert e["status"] == ("no estimate: fewer than 5 drop tests inside the timefit's certified range "
                           "(6 outside it left out)"), e


def test_fewer_than_five_drops_give_no_estimate():
    # The thesis's own four speeds (0, 44, 87, 131 rpm) are one short.
    (e,) = critical_speed.drop_estimates(rows([0.0, 0.66, 2.58, 5.84], [0.3, 0.2, 0.05, 0.03]))
    assert e["status"] == "no estimate: fewer than 5 drop tests", e


def test_groups_are_by_fill_and_gravity():
    zetas = [step(fr, 0.05, 0.30, 0.6, 0.08) for fr in FRS]
    out = critical_speed.drop_estimates(rows(FRS, zetas, g=9.81) + rows(FRS, zetas, g=1.62) + rows(FRS[:3], zetas[:3], fill=50.0))
    assert [(e["fill_pct"], e["gravity_mps2"]) for e in out] == [(50.0, 9.81), (90.0, 1.62), (90.0, 9.81)]
    assert [e["points"] for e in out] == [3, 10, 10]


def test_an_ensembles_drops_are_points_with_their_own_flags():
    # Ensembles of 3 drops at each speed: the row's zeta is their mean, which
    # the estimators must not use; each drop is a point with its own flags.
    # The drops scatter +-0.01 about the step; one drop per ensemble at Fr
    # 0.1 and 1.5 has a timefit that did not converge, so the estimate is that
    # of the certified drops alone.
    ens = []
    for fr in FRS:
        z = step(fr, 0.05, 0.30, 0.6, 0.08)
        third = (0.9, False, NAN, NAN) if fr in (0.1, 1.5) else (z, True, z, FN_HZ)
        row = rows([fr], [z])[0]
        row.update({"zeta": "5.0", "drops": "3",
                    "_drops": [(z, True, z - 0.01, FN_HZ), (z, True, z + 0.01, FN_HZ), third]})
        ens.append(row)
    (e,) = critical_speed.drop_estimates(ens)
    assert e["points"] == 28 and e["uncertified_left_out"] == 2 and e["pia_certified_drops"] == 28, e
    assert e["uncertified_froude"] == [0.1, 1.5]
    assert e["status"] == "estimated", e
    assert abs(e["froude_critical"] - 0.6) < e["froude_critical_uncertainty"], e
    assert abs(e["zeta_below"] - 0.30) < 0.02 and abs(e["zeta_above"] - 0.05) < 0.02, e
    assert e["thesis_reading"]["drops"] == [3, 2, 3, 3, 3, 3, 3, 2, 3, 3], e["thesis_reading"]


def test_a_sweep_folder_of_ensembles_is_read_drop_by_drop(tmp_path):
    # The files of a sweep whose points are ensembles (sweep.csv's row holds
    # the mean; ensemble.json each drop; the first drop's summary.json the
    # gravity and fill the sweep did not vary), as pfwheel writes them.
    import csv
    import json
    with open(tmp_path / "sweep.csv", "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(["task", "wheel_test.rpm", "status", "zeta", "drops"])
        for i, rpm in enumerate([0, 87]):
            w.writerow([f"p000{i + 1}", rpm, "completed", "0.5", "2"])
            folder = tmp_path / "points" / f"p000{i + 1}"
            (folder / "drop_01").mkdir(parents=True)
            ident = [{"zeta": 0.2, "fd_hz": 4.0, "pia": {"certified": True},
                      "timefit": {"zeta": z, "fn_hz": 5.0, "converged": c}}
                     for z, c in ((0.8 - 0.7 * i, True), (0.9, False))]
            (folder / "ensemble.json").write_text(json.dumps(
                {"drops": [{"folder": "drop_01", "identified": ident[0]}, {"folder": "drop_02", "identified": ident[1]}]}))
            (folder / "drop_01" / "summary.json").write_text(json.dumps(
                {"gravity_mps2": 9.81, "fill_pct": 90.0, "rpm": rpm, "identified": ident[0]}))
    r = critical_speed.read_rows(str(tmp_path))
    assert [(x["_fill"], x["_g"], x["_rpm"]) for x in r] == [(90.0, 9.81, 0.0), (90.0, 9.81, 87.0)]
    assert [x["_drops"][0][2] for x in r] == [0.8, 0.8 - 0.7] and all(math.isnan(x["_drops"][1][2]) for x in r)
    (e,) = critical_speed.drop_estimates(r)
    assert e["points"] == 2 and e["uncertified_left_out"] == 2 and e["pia_certified_drops"] == 4, e
    t = e["thesis_reading"]
    assert t["status"] == "estimated" and abs(t["rpm"] - 87.0 * 0.5 / 0.7) < 1e-9, t
    # plot_zeta_rpm.py draws the same folder drop by drop.
    import subprocess
    script = pathlib.Path(__file__).resolve().parents[2] / "postproc" / "plot_zeta_rpm.py"
    p = subprocess.run(["/usr/bin/python3", str(script), str(tmp_path)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert "2 simulated runs (4 drops)" in p.stdout, p.stdout
