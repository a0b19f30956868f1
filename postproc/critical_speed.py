#!/usr/bin/python3
"""Critical speed of the wheel's charge from a sweep of spin runs (and of
drop tests), with Davis' and Watanabe's speeds beside every estimate.

Reads SWEEP_OUT/sweep.csv (pfwheel sweep; docs/sweeps.md), groups its
completed rows by fill and gravity, and writes to --out (default SWEEP_OUT):

  critical_speed.json     one entry per (fill, gravity): the estimate, its
                          uncertainty, the grid it came from, Davis, Watanabe
  critical_map.png        critical speed (rpm, and as Froude number) against
                          fill per gravity, with Davis and Watanabe
  charge_vs_froude.png    the charge measures against Fr = omega^2 R / g per
                          gravity: whether they collapse onto one curve

The charge estimator (spin runs, wheel_test.mode spin): the critical speed is
the lowest speed at which half of the charge co-rotates with the wheel
(charge_fraction_corotating = 0.5; a sphere co-rotates when its mean angular
velocity about the axle over the window is within 5 % of the wheel's),
interpolated linearly in Fr between the two grid speeds that bracket the
first crossing. Its uncertainty is half that bracket (the grid's
resolution), combined in quadrature with the spread of the crossing over
repeats when the sweep has them. A group whose charge does not cross inside
its grid gets no estimate, only "below the grid" or "above the grid":
never an extrapolated number. Rows whose charge was still drifting
(charge_steady 0) are flagged.

The drop estimators (drop tests with an identified zeta, if the sweep has
them), per fill and gravity, on one point per drop (each drop of an ensemble
with its own flags, from its ensemble.json): the timefit's zeta of every drop
whose timefit converged inside its certified set (zeta 0.02-0.9, fn 3-25 Hz;
the others are left out and counted). Not the PIA's: it is certified only up
to zeta 0.3, so it cannot see the heavy side of the thesis's fall (0.8-0.9
down to 0.03); how many drops the PIA certifies is given beside.
  - The thesis's reading: the speed at which the mean zeta per speed falls
    through 0.3 (the level of pfwheel compare's transition), linear between
    the two speeds that bracket the fall, +- half that bracket; only where the
    mean crosses 0.3 once, and falling.
  - A smooth step zeta(Fr) = z_hi + (z_lo - z_hi) / (1 + exp(-(Fr - Fr_c) / w))
    fitted by least squares (scipy's curve_fit); Fr_c and its uncertainty (the
    fit's standard error combined with half the interval between the two drops
    that bracket Fr_c, which the data cannot resolve), where there are at
    least 5 drops, Fr_c lies inside them, the fit determines it, and zeta
    falls through the step (z_lo < z_hi: the thesis's transition); otherwise
    the entry says which of these failed, and gives no estimate.
The charge estimator is the one reported as the critical speed: it looks at
the charge itself, needs no drop and no identification, and its uncertainty
is the grid's, stated. The drop estimators read the transition as the thesis
did (zeta falls) and are printed beside it as a cross-check: the damping
can fall for other reasons than the charge's co-rotation (issue 12).

Davis: N_D = (30 / pi) sqrt(g / R), R the carcass's outer radius
(reference_radius_m, 0.3048 m). Watanabe (1999):
N_W = N_D / sqrt(sin(theta_c) sqrt(1 - J)), theta_c the dynamic angle of
repose (--repose-deg, default 30: ASSUMED for polypropylene spheres) and,
beside it, with theta_c measured from the charge (watanabe_measured_rpm):
the angle of its centre of mass from straight down at the group's slowest
cascading speed (charge_com_angle_from_down_deg: for a plane free surface
the bed is a segment symmetric about that radius, so the angle is the
surface's tilt; a curved surface makes it an estimate), and J the bed's fraction of the vessel's volume, taken as
fill_pct / 100 x --bed-fraction-at-full (default 0.85: the spheres' solid
fraction at 100 % fill, 0.53, over a random close pack's 0.62; ASSUMED).

Scene runs with charge_measures (the annular drum, configs/drum_annulus.yaml)
work too: their speed is the charge's measured mean_rpm, their gravity the one
their Froude number implies, and with --max-pack N their fill is
particles / N x 100 % (N: the vessel's maximum pack; 6,502 for the annulus,
docs/critical_speed.md) and Watanabe's J = particles / N.

Usage:
  /usr/bin/python3 postproc/critical_speed.py out/critical_map_small
  /usr/bin/python3 postproc/critical_speed.py out/drum_annulus_speeds --max-pack 6502
  /usr/bin/python3 postproc/critical_speed.py OUT --repose-deg 28 --out figs/
"""
import argparse
import csv
import json
import math
import os
import sys

R_DEFAULT_M = 0.3048
CROSSING = 0.5  # fraction of the charge co-rotating at the critical speed


def davis_rpm(g, r_m):
    return 30.0 / math.pi * math.sqrt(g / r_m)


def watanabe_rpm(g, r_m, repose_deg, bed_fraction):
    if not 0.0 <= bed_fraction < 1.0:
        return float("nan")
    return davis_rpm(g, r_m) / math.sqrt(math.sin(math.radians(repose_deg)) * math.sqrt(1.0 - bed_fraction))


def number(row, key):
    v = row.get(key, "")
    try:
        return float(v)
    except ValueError:
        return float("nan")


def gravity_of(row):
    """|g| from the gravity_mps2 column ("[0, -1.62, 0]"), or from the run's summary."""
    text = row.get("gravity_mps2", "")
    if text.startswith("["):
        parts = [float(x) for x in text.strip("[]").split(",")]
        return math.sqrt(sum(p * p for p in parts))
    return float("nan")


def drop_point(identified):
    """One drop from its summary's "identified": (PIA zeta, PIA certified,
    timefit zeta, timefit fn in Hz), the timefit's nan where it did not converge."""
    tf = identified.get("timefit") or {}
    ok = bool(tf.get("converged")) and all(isinstance(tf.get(k), (int, float)) for k in ("zeta", "fn_hz"))
    return (float(identified["zeta"]), bool(identified["pia"]["certified"]),
            float(tf["zeta"]) if ok else float("nan"), float(tf["fn_hz"]) if ok else float("nan"))


def ensemble_identified(folder):
    """Each drop's "identified" (summary.json's) of an ensemble point, from its
    ensemble.json, in drop order; drops that were not identified are skipped."""
    with open(os.path.join(folder, "ensemble.json")) as f:
        return [d["identified"] for d in json.load(f).get("drops", []) if isinstance(d.get("identified"), dict)]


def run_summary(folder):
    """A point's summary.json; an ensemble's (which has ensemble.json) is its first drop's."""
    path = os.path.join(folder, "summary.json")
    if not os.path.isfile(path) and os.path.isfile(os.path.join(folder, "ensemble.json")):
        with open(os.path.join(folder, "ensemble.json")) as f:
            path = os.path.join(folder, json.load(f)["drops"][0]["folder"], "summary.json")
    with open(path) as f:
        return json.load(f)


def read_rows(sweep_out, max_pack=None):
    path = os.path.join(sweep_out, "sweep.csv")
    if not os.path.isfile(path):
        sys.exit(f"critical_speed.py: {path}: no such file (give the --out folder of a pfwheel sweep)")
    with open(path, newline="") as f:
        rows = list(csv.DictReader(f))
    for r in rows:
        r["_g"] = gravity_of(r)
        r["_fill"] = number(r, "fill.fill_pct")
        r["_rpm"] = number(r, "wheel_test.rpm")
        if r.get("status") == "completed" and not all(math.isfinite(r[k]) for k in ("_g", "_fill", "_rpm")):
            # A key the sweep did not vary has no column: the run's own summary has it.
            s = run_summary(os.path.join(sweep_out, "points", r["task"]))
            for k, key in (("_g", "gravity_mps2"), ("_fill", "fill_pct"), ("_rpm", "rpm")):
                if not math.isfinite(r[k]) and isinstance(s.get(key), (int, float)):
                    r[k] = float(s[key])
            # A scene run (the annular drum): its charge's speed and Froude
            # number give rpm and g; its particle count over the pack, the fill.
            c = s.get("charge") or {}
            if not math.isfinite(r["_rpm"]) and isinstance(c.get("mean_rpm"), (int, float)):
                r["_rpm"] = float(c["mean_rpm"])
            fr, rr = c.get("froude_number"), c.get("reference_radius_m")
            if not math.isfinite(r["_g"]) and isinstance(fr, (int, float)) and fr > 0 and rr:
                w = r["_rpm"] * math.pi / 30.0
                r["_g"] = round(w * w * rr / fr, 6)
            if not math.isfinite(r["_fill"]) and max_pack and isinstance(s.get("particles"), int):
                r["_fill"] = round(100.0 * s["particles"] / max_pack, 3)
        # The drop estimators take each drop with its own flags: a drop run's
        # from its summary.json, an ensemble's (wheel_test.ensemble_drops; its
        # row holds the drops' mean, which has no flags) from ensemble.json.
        if r.get("status") == "completed" and math.isfinite(number(r, "zeta")):
            folder = os.path.join(sweep_out, "points", r["task"])
            if math.isfinite(number(r, "drops")):
                r["_drops"] = [drop_point(i) for i in ensemble_identified(folder)]
            else:
                r["_drops"] = [drop_point(run_summary(folder)["identified"])]
        r["_R"] = number(r, "charge_reference_radius_m")
        if not math.isfinite(r["_R"]):
            r["_R"] = R_DEFAULT_M
        w = r["_rpm"] * math.pi / 30.0
        r["_fr"] = w * w * r["_R"] / r["_g"] if r["_g"] > 0 else float("nan")
    return rows


def first_crossing(points, level):
    """points: sorted [(fr, value)]; the first upward crossing of level, linear
    in fr, and its bracket; or ('below'|'above'|None, None)."""
    pts = [(x, y) for x, y in points if math.isfinite(y)]
    if len(pts) < 2:
        return None, None
    if pts[0][1] >= level:
        return "below", None
    for (x0, y0), (x1, y1) in zip(pts, pts[1:]):
        if y0 < level <= y1:
            return x0 + (level - y0) * (x1 - x0) / (y1 - y0), (x0, x1)
    return "above", None


def charge_estimates(rows, args):
    groups = {}
    for r in rows:
        if r.get("status") != "completed" or not math.isfinite(number(r, "charge_fraction_corotating")):
            continue
        groups.setdefault((r["_fill"], r["_g"]), []).append(r)
    out = []
    for (fill, g), rs in sorted(groups.items()):
        r_m = rs[0]["_R"]
        by_repeat = {}
        for r in rs:
            by_repeat.setdefault(r.get("repeat", "1"), []).append((r["_fr"], number(r, "charge_fraction_corotating")))
        crossings, brackets, where = [], [], None
        for pts in by_repeat.values():
            x, bracket = first_crossing(sorted(pts), CROSSING)
            if isinstance(x, float):
                crossings.append(x)
                brackets.append(bracket)
            else:
                where = x
        entry = {"fill_pct": fill, "gravity_mps2": g, "reference_radius_m": r_m,
                 "froude_grid": sorted({round(r["_fr"], 6) for r in rs}),
                 "davis_rpm": davis_rpm(g, r_m),
                 "watanabe_rpm": watanabe_rpm(g, r_m, args.repose_deg, fill / 100.0 * args.bed_fraction_at_full),
                 "unsteady_points": sum(1 for r in rs if number(r, "charge_steady") == 0.0),
                 "criterion": f"charge_fraction_corotating = {CROSSING}, first crossing, linear in Fr"}
        # The dynamic angle of repose measured from the charge: the angle of
        # its centre from straight down at the group's slowest speed, where it
        # still cascades (fraction co-rotating under the crossing); Watanabe's
        # speed with it beside the one with the stated angle.
        slow = sorted((r for r in rs if math.isfinite(number(r, "charge_com_angle_from_down_deg"))),
                      key=lambda r: r["_fr"])
        if slow and number(slow[0], "charge_fraction_corotating") < CROSSING:
            theta = number(slow[0], "charge_com_angle_from_down_deg")
            entry.update({"repose_measured_deg": theta, "repose_measured_at_froude": slow[0]["_fr"],
                          "watanabe_measured_rpm": watanabe_rpm(g, r_m, theta,
                                                                fill / 100.0 * args.bed_fraction_at_full)})
        if crossings and len(crossings) == len(by_repeat):
            fr_c = sum(crossings) / len(crossings)
            half_bracket = max((b[1] - b[0]) / 2.0 for b in brackets)
            spread = (math.sqrt(sum((c - fr_c) ** 2 for c in crossings) / (len(crossings) - 1))
                      if len(crossings) > 1 else 0.0)
            u_fr = math.hypot(half_bracket, spread)
            n_c = davis_rpm(g, r_m) * math.sqrt(fr_c)
            entry.update({"froude_critical": fr_c, "froude_critical_uncertainty": u_fr,
                          "critical_rpm": n_c,
                          # N = N_D sqrt(Fr): dN / N = dFr / (2 Fr)
                          "critical_rpm_uncertainty": n_c * u_fr / (2.0 * fr_c),
                          "repeats": len(crossings), "status": "estimated"})
        else:
            entry.update({"status": f"no estimate: the charge crosses {CROSSING} "
                                    + ("below the grid's lowest Fr" if where == "below" else
                                       "above the grid's highest Fr" if where == "above" else
                                       "in some repeats only" if crossings else "nowhere (too few points)")})
        out.append(entry)
    return out


def smooth_step(fr, z_lo, z_hi, fr_c, width):
    import numpy as np
    with np.errstate(over="ignore"):  # far from the step exp overflows to inf and the term to 0, as it should
        return z_hi + (z_lo - z_hi) / (1.0 + np.exp(-(fr - fr_c) / width))


# The timefit's certified set (docs/identification.md): zeta within 5 % and fn
# within 2 % over zeta 0.02-0.9 and fn 3-25 Hz. The PIA's ends at zeta 0.3, so
# it cannot see the heavy side of the thesis's fall (0.8-0.9 to 0.03).
TIMEFIT_ZETA_RANGE = (0.02, 0.9)
TIMEFIT_FN_RANGE_HZ = (3.0, 25.0)


def timefit_certified(tf_zeta, tf_fn_hz):
    return (TIMEFIT_ZETA_RANGE[0] <= tf_zeta <= TIMEFIT_ZETA_RANGE[1]
            and TIMEFIT_FN_RANGE_HZ[0] <= tf_fn_hz <= TIMEFIT_FN_RANGE_HZ[1])


def drop_estimates(rows):
    """The drop tests' transition per (fill, gravity): the smooth step of the
    timefit's zeta in Fr, and the thesis's reading (thesis_reading)."""
    import numpy as np
    import warnings
    from scipy.optimize import OptimizeWarning, curve_fit
    groups, uncertified, pia_certified, rpm_of = {}, {}, {}, {}
    for r in rows:
        if r.get("status") == "completed" and math.isfinite(number(r, "zeta")) and not math.isfinite(
                number(r, "charge_fraction_corotating")):
            key = (r["_fill"], r["_g"])
            groups.setdefault(key, [])
            rpm_of[(key, r["_fr"])] = r["_rpm"]
            # One point per drop (read_rows): a plain drop's, or each drop of an ensemble.
            for _, pia_ok, tf_zeta, tf_fn in r["_drops"]:
                pia_certified[key] = pia_certified.get(key, 0) + int(pia_ok)
                # A timefit that did not converge, or lies outside its
                # certified set, is not a result: left out, and counted.
                if timefit_certified(tf_zeta, tf_fn):
                    groups[key].append((r["_fr"], tf_zeta))
                else:
                    uncertified.setdefault(key, []).append(r["_fr"])
    out = []
    for (fill, g), pts in sorted(groups.items()):
        pts.sort()
        fr = np.array([p[0] for p in pts])
        z = np.array([p[1] for p in pts])
        left_out = sorted(uncertified.get((fill, g), []))
        entry = {"fill_pct": fill, "gravity_mps2": g, "estimator": "timefit zeta",
                 "points": len(pts), "uncertified_left_out": len(left_out), "uncertified_froude": left_out,
                 "pia_certified_drops": pia_certified.get((fill, g), 0)}
        if len(pts) < 5:  # four parameters: a fit needs at least one spare point
            entry["status"] = "no estimate: fewer than 5 drop tests" + (
                f" inside the timefit's certified range ({len(left_out)} outside it left out)" if left_out else "")
        else:
            try:
                with warnings.catch_warnings():  # an undetermined Fr_c is reported below, not warned about
                    warnings.simplefilter("ignore", OptimizeWarning)
                    p, cov = curve_fit(smooth_step, fr, z, p0=[z.min(), z.max(), float(np.median(fr)), 0.1 * np.ptp(fr)],
                                       maxfev=20000)
                se = math.sqrt(cov[2, 2]) if np.isfinite(cov[2, 2]) else float("nan")
                inside = fr.min() <= p[2] <= fr.max()
                # Between two drops the data cannot place the step: half the
                # bracketing interval (as the charge estimator's), combined
                # with the fit's standard error, which alone can be tiny when
                # few points fit the step's four parameters nearly exactly.
                lo = fr[fr <= p[2]].max() if inside else float("nan")
                hi = fr[fr >= p[2]].min() if inside else float("nan")
                unc = math.hypot(se, 0.5 * (hi - lo)) if inside else float("nan")
                falls = p[0] < p[1]  # zeta above Fr_c below zeta below it: the thesis's transition
                entry.update({"froude_critical": float(p[2]), "froude_critical_se": se,
                              "froude_critical_uncertainty": unc,
                              "zeta_below": float(p[1]), "zeta_above": float(p[0]), "width": float(p[3]),
                              "status": ("estimated" if inside and falls and math.isfinite(se) else
                                         "outside the grid: not an estimate" if not inside else
                                         "no estimate: zeta rises through the step, not the fall of the "
                                         "thesis's transition" if not falls else
                                         "no estimate: the fit leaves Fr_c undetermined")})
            except RuntimeError as e:
                entry["status"] = f"no estimate: the fit failed ({e})"
        by_fr = {}
        for f_, z_ in pts:
            by_fr.setdefault(f_, []).append(z_)
        entry["thesis_reading"] = thesis_reading({f_: (rpm_of[((fill, g), f_)], v) for f_, v in by_fr.items()})
        out.append(entry)
    return out


THESIS_LEVEL = 0.3  # the zeta that compare's transition uses too (docs/compare.md, item 5)


def thesis_reading(by_fr):
    """The transition as the thesis read it: the speed at which the mean zeta
    per speed falls through 0.3, linear between the two speeds that bracket
    the fall, with half that bracket as its uncertainty; only where the mean
    crosses 0.3 once. by_fr maps Fr to (rpm, [zeta of each certified drop])."""
    pts = sorted((fr, sum(v) / len(v), rpm, len(v)) for fr, (rpm, v) in by_fr.items())
    out = {"level": THESIS_LEVEL, "speeds": len(pts), "froude": [p[0] for p in pts],
           "mean_zeta": [p[1] for p in pts], "drops": [p[3] for p in pts]}
    # The reading needs one fall and nothing else: a mean that crosses the
    # level several times (scatter, or no single regime change) gives none.
    crossings = [(a, b) for a, b in zip(pts, pts[1:]) if (a[1] >= THESIS_LEVEL) != (b[1] >= THESIS_LEVEL)]
    if len(pts) < 2:
        out["status"] = "no estimate: fewer than two speeds with a certified drop"
    elif not crossings:
        out["status"] = f"no estimate: the mean zeta does not fall through {THESIS_LEVEL:g} between the speeds"
    elif len(crossings) > 1:
        out["status"] = (f"no estimate: the mean zeta crosses {THESIS_LEVEL:g} {len(crossings)} times between the "
                         "speeds, not once: no single fall")
    elif crossings[0][0][1] < THESIS_LEVEL:
        out["status"] = f"no estimate: the mean zeta rises through {THESIS_LEVEL:g}, not the thesis's fall"
    else:
        (a, b), = crossings
        f = (a[1] - THESIS_LEVEL) / (a[1] - b[1])
        out.update({"status": "estimated", "rpm": a[2] + f * (b[2] - a[2]),
                    "rpm_uncertainty": 0.5 * (b[2] - a[2]), "froude_critical": a[0] + f * (b[0] - a[0]),
                    "froude_critical_uncertainty": 0.5 * (b[0] - a[0])})
    return out


def plot(rows, charge, args, out_dir):
    import matplotlib
    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    gravities = sorted({e["gravity_mps2"] for e in charge})
    # The same colour for a gravity in every figure, whichever gravities a sweep has.
    known = {1.62: "tab:grey", 3.71: "tab:red", 9.81: "tab:blue"}
    others = iter(["tab:green", "tab:purple", "tab:orange", "tab:brown", "tab:pink"])
    colours = {g: known.get(round(g, 2)) or next(others, "k") for g in gravities}
    names = {1.62: "Moon", 3.71: "Mars", 9.81: "Earth"}

    fig, (ax_n, ax_fr) = plt.subplots(1, 2, figsize=(13, 5.5))
    for g in gravities:
        es = [e for e in charge if e["gravity_mps2"] == g]
        label = f"{names.get(round(g, 2), '')} g = {g:g} m/s²"
        es = sorted(es, key=lambda e: e["fill_pct"])
        c = colours[g]
        # Lines join neighbouring fills that both have an estimate: none is
        # drawn across a fill without one.
        runs, run_ = [], []
        for e in es:
            if e["status"] == "estimated":
                run_.append(e)
            elif run_:
                runs.append(run_)
                run_ = []
        if run_:
            runs.append(run_)
        for i, ok in enumerate(runs):
            ax_n.errorbar([e["fill_pct"] for e in ok], [e["critical_rpm"] for e in ok],
                          yerr=[e["critical_rpm_uncertainty"] for e in ok], fmt="o-", color=c, capsize=3,
                          label=f"{label}: simulated (charge co-rotating)" if i == 0 else None)
            ax_fr.errorbar([e["fill_pct"] for e in ok], [e["froude_critical"] for e in ok],
                           yerr=[e["froude_critical_uncertainty"] for e in ok], fmt="o-", color=c, capsize=3,
                           label=label if i == 0 else None)
        measured = [e for e in es if "watanabe_measured_rpm" in e]
        if measured:
            ax_n.plot([e["fill_pct"] for e in measured], [e["watanabe_measured_rpm"] for e in measured], "x",
                      color=c, ms=8, mew=1.5, label=f"{label}: Watanabe (θc measured)")
        fills = [e["fill_pct"] for e in es]
        ax_n.plot(fills, [es[0]["davis_rpm"]] * len(fills), "--", color=c, lw=1, label=f"{label}: Davis")
        ax_n.plot(fills, [e["watanabe_rpm"] for e in es], ":", color=c, lw=1.5,
                  label=f"{label}: Watanabe (θc {args.repose_deg:g}°)")
        for e in es:
            if e["status"] != "estimated":
                where = "above" if "above" in e["status"] else "below" if "below" in e["status"] else "not"
                ax_fr.annotate(f"crosses {where}\nthe grid", (e["fill_pct"], 0.05), color=c, fontsize=7, ha="center")
    ax_n.set_xlabel("fill (% of the 100 % fill)")
    ax_n.set_ylabel("critical speed (rpm)")
    ax_n.set_title("Critical speed against fill and gravity")
    ax_n.legend(fontsize=7, loc="upper left", bbox_to_anchor=(0, -0.13), ncol=2)
    ax_fr.axhline(1.0, color="k", lw=1, ls="--", label="Davis (Fr = 1)")
    ax_fr.set_xlabel("fill (% of the 100 % fill)")
    ax_fr.set_ylabel("critical Froude number ω²R/g")
    ax_fr.set_ylim(bottom=0)
    ax_fr.set_title("The same as Froude number: one curve if Davis' scaling holds")
    ax_fr.legend(fontsize=8, loc="upper left", bbox_to_anchor=(0, -0.13), ncol=2)
    fig.text(0.5, 0.005, "Error bars: half the bracketing Froude interval of the grid (and the repeats' spread). "
             "Davis, Watanabe: no particles.\nWatanabe dotted with an ASSUMED angle of repose θc, "
             "crosses with θc measured from the charge at its slowest cascading speed; its bed fraction ASSUMED.",
             ha="center", fontsize=8)
    fig.tight_layout(rect=(0, 0.05, 1, 1))
    fig.savefig(os.path.join(out_dir, "critical_map.png"), dpi=120)
    plt.close(fig)

    measures = [("charge_fraction_corotating", "fraction co-rotating (within 5 %)"),
                ("charge_fraction_near_wall", "fraction within 2 d of the carcass throughout"),
                ("charge_granular_temperature_frac", "granular temperature / ωR"),
                ("charge_com_offset_mm", "centre-of-mass offset from the axle (mm)")]
    fills = sorted({r["_fill"] for r in rows if math.isfinite(number(r, "charge_fraction_corotating"))})
    fig, axes = plt.subplots(2, 2, figsize=(13, 9))
    markers = ["o", "s", "^", "v", "D", "P"]
    for ax, (key, label) in zip(axes.flat, measures):
        for g in gravities:
            for fi, fill in enumerate(fills):
                pts = sorted((r["_fr"], number(r, key)) for r in rows
                             if r["_g"] == g and r["_fill"] == fill and r.get("status") == "completed")
                pts = [p for p in pts if math.isfinite(p[1])]
                if pts:
                    ax.plot([p[0] for p in pts], [p[1] for p in pts], marker=markers[fi % len(markers)],
                            color=colours[g], lw=1, ms=4,
                            label=f"g {g:g}, fill {fill:g} %" if key == measures[0][0] else None)
        ax.axvline(1.0, color="k", lw=0.8, ls="--")
        ax.set_xlabel("Froude number ω²R/g")
        ax.set_ylabel(label)
        if key == measures[0][0]:
            ax.axhline(CROSSING, color="k", lw=0.8, ls=":")
    fig.legend(loc="lower center", ncol=min(6, len(gravities) * len(fills)), fontsize=8)
    fig.suptitle("Charge measures against Froude number (colour: gravity, marker: fill; dashed: Davis, Fr = 1)")
    fig.tight_layout(rect=(0, 0.07, 1, 0.97))
    fig.savefig(os.path.join(out_dir, "charge_vs_froude.png"), dpi=120)
    plt.close(fig)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("sweep_out", help="the --out folder of a pfwheel sweep (holds sweep.csv)")
    ap.add_argument("--out", help="folder for critical_speed.json and the PNGs (default: SWEEP_OUT)")
    ap.add_argument("--repose-deg", type=float, default=30.0,
                    help="dynamic angle of repose for Watanabe's speed, degrees (default 30, ASSUMED)")
    ap.add_argument("--bed-fraction-at-full", type=float, default=0.85,
                    help="the bed's fraction of the vessel at 100 %% fill, for Watanabe's J (default 0.85, ASSUMED)")
    ap.add_argument("--max-pack", type=int,
                    help="scene runs (the annular drum): the vessel's maximum pack in spheres, so that fill %% = "
                         "particles / N x 100 and Watanabe's J = particles / N (the drum at full is full)")
    ap.add_argument("--no-plots", action="store_true", help="write critical_speed.json only")
    args = ap.parse_args(argv)
    out_dir = args.out or args.sweep_out
    os.makedirs(out_dir, exist_ok=True)
    if args.max_pack is not None and args.max_pack < 1:
        sys.exit(f"critical_speed.py: --max-pack {args.max_pack}: must be a sphere count >= 1")
    if args.max_pack:
        args.bed_fraction_at_full = 1.0  # a drum at its maximum pack is full
    rows = read_rows(args.sweep_out, args.max_pack)
    charge = charge_estimates(rows, args)
    drop = drop_estimates(rows)
    result = {"sweep": os.path.abspath(args.sweep_out), "repose_deg": args.repose_deg,
              "bed_fraction_at_full": args.bed_fraction_at_full,
              "reported": "charge (fraction co-rotating); the drop estimator is a cross-check",
              "charge": charge, "drop": drop}
    tmp = os.path.join(out_dir, ".critical_speed.json.partial")
    with open(tmp, "w") as f:
        json.dump(result, f, indent=1)
    os.replace(tmp, os.path.join(out_dir, "critical_speed.json"))
    for e in charge:
        what = (f"{e['critical_rpm']:.3g} ± {e['critical_rpm_uncertainty']:.2g} rpm (Fr {e['froude_critical']:.3g} "
                f"± {e['froude_critical_uncertainty']:.2g})" if e["status"] == "estimated" else e["status"])
        print(f"fill {e['fill_pct']:g} %, g {e['gravity_mps2']:g} m/s²: {what}; Davis {e['davis_rpm']:.3g} rpm, "
              f"Watanabe {e['watanabe_rpm']:.3g} rpm (theta_c {args.repose_deg:g} deg, stated)"
              + (f", {e['watanabe_measured_rpm']:.3g} rpm (theta_c {e['repose_measured_deg']:.3g} deg, measured at "
                 f"Fr {e['repose_measured_at_froude']:.2g})" if "watanabe_measured_rpm" in e else "")
              + (f"; {e['unsteady_points']} unsteady point(s)" if e["unsteady_points"] else ""))
    for e in drop:
        t = e["thesis_reading"]
        print(f"drop tests, fill {e['fill_pct']:g} %, g {e['gravity_mps2']:g}, the thesis's reading (timefit zeta "
              f"through {t['level']:g}): " + (f"{t['rpm']:.3g} ± {t['rpm_uncertainty']:.2g} rpm (Fr "
                                              f"{t['froude_critical']:.3g} ± {t['froude_critical_uncertainty']:.2g})"
                                              if t["status"] == "estimated" else t["status"]))
        print(f"drop tests, fill {e['fill_pct']:g} %, g {e['gravity_mps2']:g}, the smooth step (timefit zeta): " +
              (f"Fr_c {e['froude_critical']:.3g} ± {e['froude_critical_uncertainty']:.2g}" if e["status"] == "estimated"
               else e["status"]) + f" ({e['points']} drops in the timefit's certified range" +
              (f"; {e['uncertified_left_out']} outside it left out, at Fr "
               + ", ".join(f"{x:.2g}" for x in e["uncertified_froude"]) if e["uncertified_left_out"] else "") + ")")
    if not args.no_plots and charge:
        plot(rows, charge, args, out_dir)
    print(f"wrote {os.path.join(out_dir, 'critical_speed.json')}" +
          ("" if args.no_plots or not charge else ", critical_map.png, charge_vs_froude.png"))
    return 0


if __name__ == "__main__":
    sys.exit(main())
