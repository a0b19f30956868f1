"""The drop-test estimator of postproc/critical_speed.py (drop_estimates): a
smooth step of zeta in Fr. On synthetic rows with a known step it recovers
Fr_c; it gives no estimate where the damping rises, where the step lies
outside the drops, or with fewer than 5 drops. Standard library, numpy and
scipy (Debian's python3-scipy)."""
import math
import pathlib
import sys

sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[2] / "postproc"))
import critical_speed  # noqa: E402


def rows(frs, zetas, fill=90.0, g=9.81, certified=None):
    certified = certified or [1] * len(frs)
    return [{"status": "completed", "zeta": repr(z), "pia_certified": str(c), "_fill": fill, "_g": g, "_fr": fr}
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


def test_a_rising_step_is_not_the_thesiss_transition():
    zetas = [step(fr, 0.30, 0.05, 0.6, 0.08) for fr in FRS]  # zeta rises with speed
    (e,) = critical_speed.drop_estimates(rows(FRS, zetas))
    assert e["status"].startswith("no estimate: zeta rises"), e


def test_a_step_beyond_the_drops_is_not_an_estimate():
    zetas = [step(fr, 0.05, 0.30, 9.0, 0.5) for fr in FRS]  # the fall beyond the fastest drop (Fr 5.8)
    (e,) = critical_speed.drop_estimates(rows(FRS, zetas))
    assert e["status"] != "estimated", e


def test_zetas_outside_the_pias_certified_range_are_left_out():
    # The step of the first test, with four drops the PIA does not certify
    # given absurd zetas: the estimate is the same as without them.
    zetas = [step(fr, 0.05, 0.30, 0.6, 0.08) + 0.01 * (-1) ** i for i, fr in enumerate(FRS)]
    bad = [0.9 if i in (1, 3, 7, 9) else z for i, z in enumerate(zetas)]
    flags = [0 if i in (1, 3, 7, 9) else 1 for i in range(len(FRS))]
    (e,) = critical_speed.drop_estimates(rows(FRS, bad, certified=flags))
    assert e["points"] == 6 and e["uncertified_left_out"] == 4, e
    assert e["uncertified_froude"] == [FRS[i] for i in (1, 3, 7, 9)]
    assert e["status"] == "estimated" and abs(e["froude_critical"] - 0.6) < e["froude_critical_uncertainty"], e
    # With only four certified, no estimate, and the message says why.
    flags = [0 if i < 6 else 1 for i in range(len(FRS))]
    (e,) = critical_speed.drop_estimates(rows(FRS, zetas, certified=flags))
    assert e["status"] == "no estimate: fewer than 5 drop tests inside the PIA's certified range (6 outside it left out)"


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
    # the estimator must not use; each drop is a point with its own flag.
    # The drops scatter +-0.01 about the step; one drop per ensemble at Fr
    # 0.1 and 1.5 is uncertified and given an absurd zeta (and the rows' mean
    # an absurd value too), so the estimate equals that of the certified
    # drops alone.
    ens = []
    for i, fr in enumerate(FRS):
        z = step(fr, 0.05, 0.30, 0.6, 0.08)
        drops = [(z - 0.01, True), (z + 0.01, True), (0.9, False) if fr in (0.1, 1.5) else (z, True)]
        row = rows([fr], [5.0])[0]
        row.update({"drops": "3", "pia_certified": "", "_drops": drops})
        ens.append(row)
    (e,) = critical_speed.drop_estimates(ens)
    assert e["points"] == 28 and e["uncertified_left_out"] == 2, e
    assert e["uncertified_froude"] == [0.1, 1.5]
    assert e["status"] == "estimated", e
    assert abs(e["froude_critical"] - 0.6) < e["froude_critical_uncertainty"], e
    assert abs(e["zeta_below"] - 0.30) < 0.02 and abs(e["zeta_above"] - 0.05) < 0.02, e
